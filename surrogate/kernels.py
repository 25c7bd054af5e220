"""Stationary anisotropic correlation kernels for ordinary Kriging.

Both kernels are functions of the scaled squared distance

.. math:: s(x, x') = \\sum_j \\left(\\frac{x_j - x'_j}{\\ell_j}\\right)^2 ,

with one length scale :math:`\\ell_j > 0` per input (in normalized input units).
A kernel implements the scalar profile :math:`f(s)` and its derivative
:math:`f'(s)`; every derivative the Kriging model needs follows by the chain rule:

* w.r.t. the log length scales: :math:`\\partial r/\\partial\\log\\ell_j
  = -2 f'(s)\\,(d_j/\\ell_j)^2`,
* w.r.t. the first argument: :math:`\\partial r/\\partial x_j = 2 f'(s)\\, d_j/\\ell_j^2`,

with :math:`d = x - x'`. The profile functions accept numpy arrays and CasADi
symbols alike (``backend`` is ``numpy`` or ``casadi``).

Kernels keep their hyperparameters in log space (``theta = log(length_scale)``)
together with log-space bounds; ``length_scale_bounds="auto"`` lets
:class:`surrogate.kriging.Kriging` derive the bounds from the sample spacing.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from types import ModuleType
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "Kernel",
    "GaussianKernel",
    "Matern52Kernel",
    "make_kernel",
    "KernelName",
    "VAR_SMOOTH_EPS",
]

#: Width of the smooth clipping of the normalized Kriging variance at zero (shared by
#: prediction and export): ``v_c = (v + sqrt(v^2 + eps^2)) / 2``; the error is <= eps/2
#: (relative to sigma^2).
VAR_SMOOTH_EPS = 1e-12

KernelName = Literal["gaussian", "matern52"]

#: Added under the square root of the Matern distance, ``a = sqrt(5 s + tiny)``: it keeps
#: CasADi derivatives finite and accurate at zero distance (the AD Hessian of a fitted
#: mean is within ~1e-8 of its largest entry at the samples, as
#: ``tests/surrogate/test_export.py`` checks; it grows like eps / sqrt(tiny)) and changes
#: the correlation by at most tiny / 6 ~ 1.7e-11 (numpy and CasADi use the same formula,
#: so fit, prediction and export agree exactly).
MATERN_SQRT_TINY = 1e-10


@dataclass(frozen=True)
class Kernel:
    """Base class of the correlation kernels.

    Parameters
    ----------
    length_scale : float, array_like of shape (d,) or None
        Initial (or, with a fixed-hyperparameter fit, final) length scales in normalized
        input units (the unit box). ``None`` lets the model pick a heuristic start.
    length_scale_bounds : (float, float) or "auto"
        Bounds of every length scale in normalized input units. ``"auto"``: derived from
        the sample spacing at fit time (see ``docs/guides/kriging.md``).
    """

    length_scale: float | tuple[float, ...] | None = None
    length_scale_bounds: tuple[float, float] | Literal["auto"] = "auto"
    name: str = field(default="kernel", init=False)

    def __post_init__(self) -> None:
        if self.length_scale is not None:
            ls = np.atleast_1d(np.asarray(self.length_scale, dtype=float))
            if ls.ndim != 1 or not np.all(np.isfinite(ls)) or np.any(ls <= 0.0):
                raise ValueError(
                    f"length_scale={self.length_scale!r} must be positive finite numbers"
                )
            object.__setattr__(self, "length_scale", tuple(float(v) for v in ls))
        b = self.length_scale_bounds
        if not (isinstance(b, str) and b == "auto"):
            lo, hi = (float(v) for v in b)
            if not (0.0 < lo < hi < np.inf):
                raise ValueError(f"length_scale_bounds={b!r} must satisfy 0 < lower < upper < inf")
            object.__setattr__(self, "length_scale_bounds", (lo, hi))

    # -- hyperparameters in log space -------------------------------------------------
    @property
    def theta(self) -> NDArray[np.float64] | None:
        """Log length scales, shape (d,), or None if not set."""
        if self.length_scale is None:
            return None
        return np.log(np.asarray(self.length_scale, dtype=float))

    @property
    def bounds(self) -> NDArray[np.float64] | None:
        """Log-space bounds, shape (2,), or None when ``"auto"``."""
        if isinstance(self.length_scale_bounds, str):
            return None
        return np.log(np.asarray(self.length_scale_bounds, dtype=float))

    def with_length_scale(self, length_scale: ArrayLike) -> Kernel:
        """Copy of the kernel with new length scales (the original is unchanged)."""
        return replace(self, length_scale=tuple(np.asarray(length_scale, float).ravel()))

    # -- profile -----------------------------------------------------------------------
    def profile(self, s, backend: ModuleType = np):
        """Correlation :math:`f(s)` for scaled squared distances ``s`` (any shape)."""
        raise NotImplementedError

    def dprofile(self, s, backend: ModuleType = np):
        """Derivative :math:`f'(s) = df/ds` (any shape)."""
        raise NotImplementedError

    # -- numpy helpers used by the model ----------------------------------------------
    def corr(self, diff: NDArray, length_scale: NDArray) -> NDArray:
        """Correlation for differences ``diff`` of shape (..., d)."""
        s = np.sum((diff / length_scale) ** 2, axis=-1)
        return self.profile(s)

    def grad_x(self, diff: NDArray, length_scale: NDArray) -> NDArray:
        """Gradient of the correlation w.r.t. ``x`` for ``diff = x - x'``, shape (..., d)."""
        s = np.sum((diff / length_scale) ** 2, axis=-1)
        return 2.0 * self.dprofile(s)[..., None] * diff / length_scale**2


@dataclass(frozen=True)
class GaussianKernel(Kernel):
    """Squared-exponential correlation :math:`r = \\exp(-s/2)` (infinitely smooth)."""

    name: str = field(default="gaussian", init=False)

    def profile(self, s, backend: ModuleType = np):
        return backend.exp(-0.5 * s)

    def dprofile(self, s, backend: ModuleType = np):
        return -0.5 * backend.exp(-0.5 * s)


@dataclass(frozen=True)
class Matern52Kernel(Kernel):
    """Matern-5/2 correlation :math:`r = (1 + a + a^2/3)\\,e^{-a}`, :math:`a = \\sqrt{5 s}`.

    Twice continuously differentiable. :math:`f'(s) = -\\tfrac56 (1 + a) e^{-a}` has no
    singularity at :math:`s = 0`.

    The distance is regularized, :math:`a = \\sqrt{5 s + \\tau}` with
    :math:`\\tau` = ``MATERN_SQRT_TINY`` = 1e-10, in the closed form only (no branch).
    Plain :math:`\\sqrt{5s}` would make the AD derivatives at a sample a difference of
    O(1) terms divided by :math:`a \\to 0` (the exported Hessian off by percents, still
    off for a much smaller :math:`\\tau`); with :math:`\\tau = 10^{-10}` the AD Hessian of
    a fitted mean is within ~1e-8 of its largest entry at the samples
    (``tests/surrogate/test_export.py``), and the kernel differs from the exact
    Matern-5/2 by at most :math:`\\tau/6`. It replaced a Taylor-series branch
    (``if_else``) that CasADi SX evaluated and differentiated along with the closed form
    (several times the Gaussian export's cost). ``f'(s)`` and ``f''(s) = (25/12) e^{-a}`` of the
    regularized profile are exact closed forms.
    """

    name: str = field(default="matern52", init=False)

    def profile(self, s, backend: ModuleType = np):
        a = backend.sqrt(5.0 * s + MATERN_SQRT_TINY)
        return (1.0 + a + a * a / 3.0) * backend.exp(-a)

    def dprofile(self, s, backend: ModuleType = np):
        a = backend.sqrt(5.0 * s + MATERN_SQRT_TINY)
        return -(5.0 / 6.0) * (1.0 + a) * backend.exp(-a)


_KERNELS: dict[str, type[Kernel]] = {"gaussian": GaussianKernel, "matern52": Matern52Kernel}


def make_kernel(kernel: Kernel | KernelName) -> Kernel:
    """Return a kernel instance from an instance or a name ("gaussian", "matern52")."""
    if isinstance(kernel, Kernel):
        return kernel
    if isinstance(kernel, str) and kernel in _KERNELS:
        return _KERNELS[kernel]()
    raise ValueError(f"kernel={kernel!r} is not supported; use one of {sorted(_KERNELS)}")
