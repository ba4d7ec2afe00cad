"""Hyperparameter models of every algorithm (torch-free, so claims validate and the DAG builds fast).

Every default cites its source; every departure from a paper is marked DEVIATION.

One module per algorithm or study; this package's namespace holds them all, as claims and the registry
(harness/spec/algorithms.py) name them.
"""

from harness.spec.hyperparameters.base import Hyperparameters  # noqa: F401
from harness.spec.hyperparameters.sac import SACHyperparameters, SB3SACHyperparameters  # noqa: F401
from harness.spec.hyperparameters.s2ac import S2ACHyperparameters  # noqa: F401
from harness.spec.hyperparameters.samplers import (  # noqa: F401
    DLDHyperparameters, HMCHyperparameters, SamplerHyperparameters, SGLDHyperparameters, SVGDSamplerHyperparameters,
)
from harness.spec.hyperparameters.model_fits import (  # noqa: F401
    ModelFitHyperparameters, SnapshotFitHyperparameters, VAMLRealizabilityHyperparameters,
)
from harness.spec.hyperparameters.mbac import MBACHyperparameters  # noqa: F401
from harness.spec.hyperparameters.lsp import LSPHyperparameters, StackedLSPHyperparameters  # noqa: F401
from harness.spec.hyperparameters.tabular import TabularLemmaHyperparameters  # noqa: F401
