"""Prediction of a fitted Kriging model: mean, standard deviation, variance and input
gradient, evaluated block-wise.  :class:`surrogate.kriging.Kriging` inherits it; the fitted
attributes it reads (``X_unit_``, ``gamma_``, ``chol_``, ...) are set by ``Kriging.fit``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.linalg import solve_triangular
from scipy.spatial.distance import cdist

from .kernels import VAR_SMOOTH_EPS, Kernel

__all__ = ["KrigingPredictor"]

#: Points per block in vectorized prediction (bounds memory to ~ block * n * d doubles).
_BLOCK = 4096


class KrigingPredictor:
    """Prediction methods of a fitted ordinary Kriging model (see the module docstring)."""

    def _check_fitted(self) -> None:
        if not hasattr(self, "gamma_"):
            raise RuntimeError("this Kriging model is not fitted yet; call fit(X, y) first")

    def _unit(self, X: ArrayLike) -> NDArray:
        self._check_fitted()
        x = np.asarray(X, dtype=float)
        if x.ndim == 1 and x.size == self.n_features_in_:
            x = x[None, :]
        if x.ndim != 2 or x.shape[1] != self.n_features_in_:
            raise ValueError(f"X must have shape (n, {self.n_features_in_}); got {x.shape}")
        if self.warp is not None:
            x = self.warp.apply(x)
        return (x - self.input_lower_) / self.input_width_

    @property
    def X_raw_unit_(self) -> NDArray:
        """Training inputs in the unit box of the raw inputs (before any warping)."""
        return (self.X_train_ - self.raw_lower_) / self.raw_width_

    def _kernel(self, k: int) -> Kernel:
        """Kernel of output ``k``."""
        return self.kernels_[k]

    def _shape(self, a: NDArray) -> NDArray:
        return a[:, 0, ...] if self.y_ndim_ == 1 else a

    def _blocks(self, u: NDArray):  # noqa: ANN202
        for i0 in range(0, u.shape[0], _BLOCK):
            yield i0, u[i0 : i0 + _BLOCK]

    def _scaled_sq_dist(self, ub: NDArray, k: int) -> NDArray:
        """``s_ij = sum_l (ub_il - X_jl)^2 / ell_kl^2`` of shape (N, n), via ``cdist``."""
        inv = 1.0 / self.length_scale_[k]
        return cdist(ub * inv, self.X_unit_ * inv, "sqeuclidean")

    def predict(self, X: ArrayLike, return_std: bool = False) -> NDArray | tuple[NDArray, NDArray]:
        """Predicted mean (and optionally standard deviation).

        Parameters
        ----------
        X : array_like of shape (N, d)
            Raw inputs.
        return_std : bool
            Also return the predictive standard deviation.

        Returns
        -------
        mean : ndarray of shape (N,) for 1-D training y, else (N, m)
        std : ndarray of the same shape, only if ``return_std``
        """
        u = self._unit(X)
        mean = np.empty((u.shape[0], self.n_outputs_))
        var = np.empty_like(mean) if return_std else None
        for i0, ub in self._blocks(u):
            for k in range(self.n_outputs_):
                r = self._kernel(k).profile(self._scaled_sq_dist(ub, k))
                mean[i0 : i0 + len(ub), k] = self.mu_[k] + r @ self.gamma_[k]
                if var is not None:
                    var[i0 : i0 + len(ub), k] = self._var_norm(k, r)
        mean = self.y_mean_ + self.y_scale_ * mean
        if var is None:
            return self._shape(mean)
        std = self.y_scale_ * np.sqrt(self.sigma2_ * var)
        return self._shape(mean), self._shape(std)

    def _var_norm(self, k: int, r: NDArray) -> NDArray:
        """Smoothly clipped normalized OK variance for correlation rows ``r`` (N, n)."""
        v = solve_triangular(self.chol_[k], r.T, lower=True, check_finite=False)
        t = 1.0 - r @ self.rinv_one_[k]
        var = 1.0 - np.sum(v * v, axis=0) + t * t / self.one_rinv_one_[k]
        return 0.5 * (var + np.sqrt(var * var + VAR_SMOOTH_EPS**2))

    def predict_variance(self, X: ArrayLike) -> NDArray:
        """Predictive variance (raw output units squared), shape like :meth:`predict`.

        ``sigma^2 [1 - r^T R^-1 r + (1 - 1^T R^-1 r)^2 / (1^T R^-1 1)]``, smoothly clipped
        at zero (see ``VAR_SMOOTH_EPS``).
        """
        return self.predict(X, return_std=True)[1] ** 2

    def predict_gradient(self, X: ArrayLike) -> NDArray:
        """Gradient of the predicted mean w.r.t. the raw inputs.

        Returns
        -------
        ndarray of shape (N, d) for 1-D training y, else (N, m, d)
        """
        u = self._unit(X)
        grad = np.empty((u.shape[0], self.n_outputs_, u.shape[1]))
        for i0, ub in self._blocks(u):
            for k in range(self.n_outputs_):
                # d r_i / d u = 2 f'(s_i) (u - X_i) / ell^2, contracted with gamma:
                w = self._kernel(k).dprofile(self._scaled_sq_dist(ub, k)) * self.gamma_[k]
                g = ub * w.sum(axis=1)[:, None] - w @ self.X_unit_
                grad[i0 : i0 + len(ub), k] = 2.0 * g / self.length_scale_[k] ** 2
        grad *= self.y_scale_[None, :, None] / self.input_width_[None, None, :]
        if self.warp is not None:  # chain rule through the warped inputs
            x = np.atleast_2d(np.asarray(X, dtype=float))
            grad = np.einsum("nmz,nzd->nmd", grad, self.warp.jacobian(x))
        return self._shape(grad)
