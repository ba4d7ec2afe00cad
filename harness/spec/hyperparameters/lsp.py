"""The latent-space policy's hyperparameters (one level, and a level stacked on a pretrained one), each default
cited."""

from __future__ import annotations

from typing import Literal, Union

from pydantic import Field, model_validator

from harness.spec.field_error import FieldError
from harness.spec.hyperparameters.base import IntTuple
from harness.spec.hyperparameters.sac import SACHyperparameters


LSP_CODE = "haarnoja/sac@b23478e (the LSP authors' code), examples/mujoco_all_sac_real_nvp.py (renamed since)"
LSP_HIGH_LEVEL = ("the code's higher level, haarnoja/sac@8258e33 examples/mujoco_all_sac_lsp_hierarchy.py "
                  "(squash=False L320, action_prior 'normal' L51, scale_reward 3.0 L149, width, batch and tau L38-40)")
LSP_MAP_ACTION = ("haarnoja/sac@8258e33 sac/policies/latent_space_policy.py:29, 158-163 "
                  "(n_map_action_candidates=100, argmax of Q)")
LSP_REPORT = "the LSP report (10-708 Final Report, Investigating Max-Entropy Latent-Space Policies for HRL)"


class LSPHyperparameters(SACHyperparameters):
    """The latent space policy (Haarnoja et al. 2018a): a = tanh(f(h; s)), h ~ N(0, I), f a conditional RealNVP,
    trained with SAC's losses (harness/algorithms/lsp.py).

    Network and optimizer defaults are the authors' code's; the update rule is the harness's SAC (twin clipped
    critics and no separate V network, Haarnoja et al. 2018b), as the report states it follows SAC: DEVIATION
    from the code's SAC v1 (one Q and a V network). The code's fixed reward scale (Ant 10, Humanoid 3, i.e. a
    temperature of 0.1 / 0.33) is replaced by SAC's learned temperature so that one claim serves both tasks:
    DEVIATION; a claim sets `alpha: 0.1` for the code's Ant value.

    One algorithm serves the three one-level arms of the report's Sec. 4.2: a fresh policy (the low level, which
    the claim's data condition pretrains), the same policy continued from the pretrained run
    (`initialize_from_pretrained`), and the report's baseline, a fresh policy whose first `behaviour_steps`
    steps act, episode by episode, with the pretrained policy with probability `behaviour_probability`.
    """

    learning_rate: float = Field(3e-4, gt=0, description=f"Adam step size. {LSP_CODE}: lr = policy_lr = 3e-4.")
    tau: float = Field(0.01, gt=0, le=1, description=f"Polyak coefficient. {LSP_CODE}: tau = 1e-2.")
    batch_size: int = Field(128, ge=1, description=f"Minibatch size. {LSP_CODE}: batch_size = 128.")
    hidden_sizes: IntTuple = Field(
        (128, 128), min_length=1, description=f"Critic hidden layers. {LSP_CODE}: layer_size M = 128, [M, M]."
    )
    embedding_sizes: IntTuple = Field(
        (128, 128), min_length=1, description=f"State embedding MLP before its 2|A|-wide ReLU output (the "
        f"condition of every coupling). {LSP_CODE}: preprocessing_hidden_sizes (128, 128, 2|A|), output ReLU."
    )
    coupling_layers: int = Field(2, ge=1, le=16, description=f"RealNVP coupling layers. {LSP_CODE}: 2.")
    coupling_hidden_sizes: IntTuple | None = Field(
        None, description=f"Hidden layers (tanh) of each coupling's scale and shift nets; None = one layer of |A| "
        f"units. {LSP_CODE}: policy_s_t_layers 1, policy_s_t_units = |A|."
    )
    squash: bool = Field(True, description="a = tanh(f(h; s)), as the code's RealNVPPolicy(squash=True).")
    action_prior: Literal["uniform", "normal"] = Field(
        "uniform", description=f"The max-ent objective's action prior: 'uniform' (plain entropy) for an env's "
        f"bounded actions; 'normal' for a higher level whose actions are latents h ~ N(0, I) ({LSP_HIGH_LEVEL})."
    )
    identity_init: bool = Field(
        False, description=f"Start the flow as the identity (last layers of g and t zero): a higher level then "
        f"acts exactly as the level below. {LSP_REPORT}, Sec. 3.3 ('initialize the parameters of g and t to be "
        "all close to 0')."
    )
    deterministic_candidates: int = Field(
        100, ge=1, le=10_000, description=f"Evaluation action: of this many latent samples, the one the critics "
        f"rate highest. {LSP_MAP_ACTION}."
    )
    initialize_from_pretrained: bool = Field(
        False, description="Start from the data condition's final agent (networks, optimizers, temperature) and "
        "replay, and keep training: the 'continued one-level' arm. No random-action phase (the replay is full)."
    )
    behaviour_probability: float = Field(
        0.5, ge=0, le=1, description=f"Per-episode probability of acting with the pretrained policy during the "
        f"behaviour phase. Not stated in {LSP_REPORT} (Sec. 4.2 'sample a Bernoulli random variable'): 0.5 is a "
        "harness choice, a claim parameter."
    )
    behaviour_steps: int = Field(
        0, ge=0, description=f"Length of the behaviour phase in env steps (0: no behaviour policy). {LSP_REPORT}, "
        "Sec. 4.2: 1M. Its episodes replace the random-action phase."
    )

    @property
    def reads_pretrained(self) -> bool:
        """Whether a run needs the claim's data condition (the pretrained policy)."""
        return self.initialize_from_pretrained or self.behaviour_steps > 0

    @model_validator(mode="after")
    def _check_lsp(self) -> "LSPHyperparameters":
        if self.action_prior == "normal" and self.alpha == "auto":
            raise FieldError("alpha", "must be a number with a normal action prior (the entropy target of 'auto' "
                             "has no meaning for a KL to the prior)")
        if self.initialize_from_pretrained and self.behaviour_steps > 0:
            raise FieldError("behaviour_steps", "a continued policy has no behaviour phase (choose one arm)")
        if any(h < 1 for h in self.embedding_sizes + (self.coupling_hidden_sizes or ())):
            raise FieldError("embedding_sizes", "every layer must have ≥ 1 unit")
        return self


class StackedLSPHyperparameters(LSPHyperparameters):
    """A new LSP level trained on the env with the data condition's final policy frozen inside it: its action is
    the low level's latent h (the report's Sec. 3.3, harness/envs/latent_action.py).

    Defaults: the code's high level (haarnoja/sac@8258e33 examples/mujoco_all_sac_lsp_hierarchy.py:38-40, 51,
    149, 320: no squashing, normal action prior, width 128, batch 128, tau 0.01, reward scale 3 = a temperature
    of 1/3), started as the identity so that it first acts exactly as the low level; for the same reason it has
    no random-action phase."""

    squash: bool = Field(False, description=f"No tanh: latents are unbounded. {LSP_HIGH_LEVEL}.")
    action_prior: Literal["uniform", "normal"] = Field(
        "normal", description=f"The latents' own prior N(0, I). {LSP_HIGH_LEVEL}."
    )
    alpha: Union[Literal["auto"], float] = Field(
        1.0 / 3.0, description=f"Fixed temperature 1/3 = the code's reward scale 3 for a high level ({LSP_HIGH_LEVEL})."
    )
    identity_init: bool = Field(True, description=f"Start as the identity. {LSP_REPORT}, Sec. 3.3.")
    start_steps: int = Field(
        0, ge=0, description="No uniform-random phase: the identity-initialized level already acts as the "
        "pretrained low level (uniform latents in [-1, 1] would be a worse, narrower exploration)."
    )

    @property
    def reads_pretrained(self) -> bool:
        return True

    @model_validator(mode="after")
    def _check_stacked(self) -> "StackedLSPHyperparameters":
        if self.initialize_from_pretrained or self.behaviour_steps > 0:
            raise FieldError("initialize_from_pretrained", "a stacked level is always fresh and acts itself")
        return self
