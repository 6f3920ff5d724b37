"""Chapter 5: seismic prediction of reservoir parameters (Hampson-Russell's problem).

Predict a well log (velocity) from seismic attributes and judge every method by
leave-one-well-out cross-validation, with hyperparameters tuned inside the training wells.
"""

from ipsw9.reservoir.models import (
    GAM,
    GRNN,
    LocalLayerEstimator,
    MultilinearRegression,
    RBFNetwork,
    SplineInterpolant,
    StepwiseRegression,
)
from ipsw9.reservoir.validation import LOWOResult, WellSearch, leave_one_well_out

__all__ = [
    "GAM",
    "GRNN",
    "LOWOResult",
    "LocalLayerEstimator",
    "MultilinearRegression",
    "RBFNetwork",
    "SplineInterpolant",
    "StepwiseRegression",
    "WellSearch",
    "leave_one_well_out",
]
