"""What every algorithm's hyperparameter model shares, and the sources most defaults cite."""

from __future__ import annotations

from typing import Annotated, Any

from pydantic import BaseModel, BeforeValidator, ConfigDict



HAARNOJA = "Haarnoja et al. 2018b, 'Soft Actor-Critic Algorithms and Applications' (arXiv:1812.05905), Table 1"
SOFTLEARNING = "softlearning (the authors' code), examples/development/variants.py"


def _list_to_tuple(value: Any) -> Any:
    return tuple(value) if isinstance(value, list) else value


# YAML has lists, not tuples; the items stay strictly typed.
IntTuple = Annotated[tuple[int, ...], BeforeValidator(_list_to_tuple)]
FloatPair = Annotated[tuple[float, float], BeforeValidator(_list_to_tuple)]
FloatTriple = Annotated[tuple[float, float, float], BeforeValidator(_list_to_tuple)]


class Hyperparameters(BaseModel):
    """Base: unknown keys are errors, types are strict (true is not 1), NaN/inf are refused, immutable."""

    model_config = ConfigDict(extra="forbid", frozen=True, strict=True, allow_inf_nan=False, validate_default=True)

    @property
    def reads_pretrained(self) -> bool:
        """Whether a run needs the policy its claim's data condition trained (LSP arms that continue or stack on
        it override this)."""
        return False
