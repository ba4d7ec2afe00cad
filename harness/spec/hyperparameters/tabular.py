"""The tabular lemma study's hyperparameters."""

from __future__ import annotations


from pydantic import Field, model_validator

from harness.spec.field_error import FieldError
from harness.spec.hyperparameters.base import IntTuple, Hyperparameters


LSP_LEMMA = "the latent-space-policy report, Sec. 3.5.2, Lemma 1"


class TabularLemmaHyperparameters(Hyperparameters):
    """One run of the tabular-lemma study (harness/experiments/tabular_lemma.py): `mdps` random deterministic MDPs,
    on each the exact and the empirical success probability of Monte-Carlo Q-learning for every D in `episodes`."""

    n_states: int = Field(
        8, ge=2, le=16, description=f"N, states of the `tabular-random-mdp` task. {LSP_LEMMA} leaves N free; harness "
        "choice: small enough that inclusion-exclusion over the reachable states (2^|reachable| subsets) is exact."
    )
    layer_width: int = Field(
        2, ge=1, le=8, description="States per time step of the `tabular-time-indexed` task (N = horizon x width). "
        "Harness choice (not in the report): a no-revisit MDP, where Eq. 13's p(s) is a probability."
    )
    n_actions: int = Field(3, ge=2, le=16, description=f"M, actions. {LSP_LEMMA} leaves M free; harness choice.")
    n_start_states: int = Field(
        2, ge=1, le=16, description="k, the support of rho0 (a Dirichlet(1) over k random states). The report leaves "
        "rho0 free; harness choice: a small support leaves states that pi* never reaches, which the lemma counts."
    )
    horizon: int = Field(
        8, ge=1, le=64, description=f"T, actions per episode (decisions at t = 0..T-1). {LSP_LEMMA} leaves T free; "
        "harness choice: several times the cycle length of a random 8-state map, so cycle states are revisited."
    )
    gamma: float = Field(
        0.95, ge=0, lt=1, description=f"Discount of pi* (value iteration) and of the Monte-Carlo returns. {LSP_LEMMA}: "
        "gamma in [0, 1]; harness choice 0.95 (< 1, so the discounted pi* is unique and stationary)."
    )
    reward_bound: float = Field(
        1.0, gt=0, description=f"R: rewards are uniform in [-R, R] ({LSP_LEMMA}: |r| <= R); the value is a harness "
        "choice and changes nothing but the scale of Q."
    )
    episodes: IntTuple = Field(
        (1, 2, 3, 4, 5, 6, 8, 10, 15, 20), min_length=1, description="The D sweep: episodes of pi* that Q is learned "
        "from (odd and even D, since (1 - p)^D flips sign with D's parity where p > 1). Harness choice."
    )
    mdps: int = Field(50, ge=1, le=100_000, description="Random MDPs per run (every scalar is a mean over them).")
    trials: int = Field(
        2000, ge=1, le=1_000_000, description="Independent learning runs per MDP for the empirical success rate "
        "(standard error <= 0.5 / sqrt(trials)). Harness choice."
    )

    @model_validator(mode="after")
    def _check_tabular(self) -> "TabularLemmaHyperparameters":
        if any(d < 1 for d in self.episodes) or list(self.episodes) != sorted(set(self.episodes)):
            raise FieldError("episodes", "strictly increasing positive episode counts")
        if self.n_start_states > min(self.n_states, self.layer_width):
            raise FieldError("n_start_states", "at most n_states and layer_width (start states are distinct)")
        return self
