"""Generic surrogate modelling: sampling, ordinary and gradient-enhanced Kriging, LOO,
the per-output choice between them, infill, input warping, CasADi export.

Knows nothing about aircraft; must not import ``ocp`` or ``moo``.
"""

from .adaptive import AdaptiveResult, AdaptiveSampler, RoundRecord
from .export import NotSmoothError, SmoothnessReport, check_smoothness, to_casadi
from .gek import GradientKriging
from .infill import (
    expected_improvement,
    expected_improvement_criterion,
    loo_weighted_variance,
    max_variance,
)
from .kernels import GaussianKernel, Kernel, Matern52Kernel
from .kriging import FitReport, Kriging, OutputFitReport
from .likelihood import concentrated_nll
from .persistence import load_function, load_model, save_model
from .plots import plot_loo
from .sampling import latin_hypercube, scale_from_unit, scale_to_unit
from .selection import OutputSelection, select_by_loo
from .validation import LOOReport, LOOResult, loo_errors, loo_report
from .warping import HingeWarp

__all__ = [
    "AdaptiveResult",
    "AdaptiveSampler",
    "FitReport",
    "GaussianKernel",
    "GradientKriging",
    "HingeWarp",
    "Kernel",
    "Kriging",
    "LOOReport",
    "LOOResult",
    "Matern52Kernel",
    "NotSmoothError",
    "OutputFitReport",
    "OutputSelection",
    "RoundRecord",
    "SmoothnessReport",
    "check_smoothness",
    "concentrated_nll",
    "expected_improvement",
    "expected_improvement_criterion",
    "latin_hypercube",
    "load_function",
    "load_model",
    "loo_errors",
    "loo_report",
    "loo_weighted_variance",
    "max_variance",
    "plot_loo",
    "save_model",
    "scale_from_unit",
    "scale_to_unit",
    "select_by_loo",
    "to_casadi",
]
