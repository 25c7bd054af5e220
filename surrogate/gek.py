"""Gradient-enhanced ordinary Kriging (GEK): values and exact input gradients as data.

A source that knows its derivatives (a DATCOM deck's PCHIP tables, an analytic model)
gives ``d + 1`` numbers per sample instead of one. GEK models the value and its partial
derivatives as one Gaussian process: with the profile ``k = f(s)`` of a stationary kernel,
``s = sum_l (u_l - v_l)^2 a_l`` and ``a_l = 1 / ell_l^2`` (normalized inputs ``u``),

    cov(y(u), y(v))                 = f(s)
    cov(y(u), dy(v)/dv_m)           = -2 a_m (u_m - v_m) f'(s)
    cov(dy(u)/du_l, dy(v)/dv_m)     = -4 a_l a_m (u_l - v_l)(u_m - v_m) f''(s)
                                      - 2 a_l delta_lm f'(s)

(``f''`` exists for the Gaussian and the Matern-5/2 kernel: both are at least twice
differentiable). The trend (a constant, or universal Kriging's linear trend) acts on
the values; a linear trend's slopes are the mean of the derivative observations. The
covariance matrix of the ``n (d + 1)`` observations is scaled to unit diagonal before
the nugget is chosen, so that cond(R) < ``max_condition`` holds for the scaled matrix
(the derivative rows have variance ``-2 a_l f'(0)``, not 1). Hyperparameters: the
concentrated likelihood maximized over the log length scales by L-BFGS-B (numerical
gradient: d parameters). The leave-one-out residual of sample ``i`` removes its value
*and* its gradient (the block ``B_i``): ``e_Bi = Q_BiBi^-1 (Q y)_Bi`` with
``Q = R^-1 - R^-1 F (F^T R^-1 F)^-1 F^T R^-1`` (``F``: the trend basis).
The exported CasADi mean (:func:`surrogate.export.to_casadi`, the export of every model
of the package) is ``sum_i f(s_i) w_i + sum_im -2 a_m (u_m - U_im) f'(s_i) v_im``: one
kernel evaluation per sample, like ordinary Kriging.
"""

from __future__ import annotations

import time
from typing import Literal

import casadi as ca
import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.linalg import cho_solve, solve_triangular
from scipy.optimize import minimize

from .export import to_casadi
from .fit_report import single_threaded_blas
from .kernels import GaussianKernel, Kernel, Matern52Kernel, make_kernel
from .likelihood import raise_nugget, safe_nugget
from .sampling import as_bounds

__all__ = ["GradientKriging"]


def _d2profile(kernel: Kernel, s: NDArray) -> NDArray:
    """Second derivative ``f''(s)`` of the kernel profile."""
    if isinstance(kernel, GaussianKernel):
        return 0.25 * np.exp(-0.5 * s)
    if isinstance(kernel, Matern52Kernel):
        a = np.sqrt(5.0 * s + 1e-10)
        return (25.0 / 12.0) * np.exp(-a)
    raise ValueError(f"GradientKriging: kernel {kernel.name!r} has no second derivative here")


class GradientKriging:
    """Gradient-enhanced ordinary Kriging, one model per output.

    Parameters
    ----------
    kernel : {"gaussian", "matern52", "auto"}
        ``"auto"``: per output, the kernel with the lower closed-form block-LOO RMSE.
    nugget : float
        Nugget floor on the unit-diagonal covariance matrix (>= 0).
    max_condition : float
        cond(R) of the scaled matrix is kept below this by raising the nugget.
    n_starts : int
        L-BFGS-B starts (the first at 3 x the median sample spacing).
    bounds : array_like of shape (d, 2) or None
        Input box of the normalization (default the training min/max).
    seed : int
        Seed of the extra starts.
    trend : {"constant", "linear", "auto"}
        Regression trend of the values: ordinary Kriging (a constant) or universal
        Kriging with ``beta_0 + sum_l beta_l u_l`` (the trend's gradient ``beta_l`` is
        the mean of the derivative observations); ``"auto"``: per output, the one with
        the lower block-LOO RMSE (with ``kernel="auto"``: over all four pairs).

    Attributes (after :meth:`fit`)
    ------------------------------
    length_scale_ (m, d), nugget_ (m,), condition_number_ (m,), kernels_, beta_ (trend
    coefficients per output, in standardized units), sigma2_,
    X_train_, y_train_, dy_train_ (n, m, d), y_range_, n_features_in_, n_outputs_.
    """

    def __init__(
        self,
        kernel: Literal["gaussian", "matern52", "auto"] = "auto",
        nugget: float = 1e-10,
        max_condition: float = 1e10,
        n_starts: int = 2,
        bounds: ArrayLike | None = None,
        seed: int = 0,
        trend: Literal["constant", "linear", "auto"] = "constant",
    ) -> None:
        self.kernel = kernel
        self.nugget = nugget
        self.max_condition = max_condition
        self.n_starts = n_starts
        self.bounds = bounds
        self.seed = seed
        self.trend = trend

    # ------------------------------------------------------------------ covariance
    def _cov(self, kernel: Kernel, ls: NDArray, u: NDArray, v: NDArray, grad_v: bool) -> NDArray:
        """Covariance of (values, gradients) at ``u`` (N) with those at ``v`` (n).

        Rows: N values then N*d derivatives (sample-major); columns the same for ``v``
        when ``grad_v``, else rows for ``u`` values only against all of ``v``'s data."""
        a = 1.0 / ls**2
        diff = u[:, None, :] - v[None, :, :]  # (N, n, d)
        s = np.einsum("ijl,l->ij", diff * diff, a)
        f0, f1 = kernel.profile(s), kernel.dprofile(s)
        N, n, d = diff.shape
        # cov(y(u_i), dy(v_j)/dv_m) = -2 a_m (u_im - v_jm) f'(s) ... with the sign of d/dv
        c_yg = (2.0 * a * diff) * f1[..., None]  # d f(s)/d v_m = f'(s) * (-2 a_m diff)(-1)
        c_yg = -c_yg  # = -2 a_m diff f'(s)
        top = np.concatenate([f0, c_yg.reshape(N, n * d)], axis=1)
        if not grad_v:
            return top
        f2 = _d2profile(kernel, s)
        # cov(dy(u)/du_l, y(v)) = d f(s)/d u_l = 2 a_l diff_l f'(s)
        c_gy = (2.0 * a * diff) * f1[..., None]  # (N, n, d)
        c_gg = -4.0 * np.einsum("ijl,ijm->ijlm", a * diff, a * diff) * f2[..., None, None]
        c_gg -= 2.0 * np.einsum("l,lm->lm", a, np.eye(d))[None, None] * f1[..., None, None]
        low_left = c_gy.transpose(0, 2, 1).reshape(N * d, n)
        low_right = c_gg.transpose(0, 2, 1, 3).reshape(N * d, n * d)
        return np.vstack([top, np.hstack([low_left, low_right])])

    # ------------------------------------------------------------------ fitting
    def _check_params(self) -> None:
        if self.kernel not in ("gaussian", "matern52", "auto"):
            raise ValueError(f"kernel={self.kernel!r}: allowed 'gaussian', 'matern52' or 'auto'")
        if self.trend not in ("constant", "linear", "auto"):
            raise ValueError(f"trend={self.trend!r}: allowed 'constant', 'linear' or 'auto'")
        if not (self.nugget >= 0.0 and self.max_condition > 1.0 and self.n_starts >= 1):
            raise ValueError(
                f"nugget={self.nugget!r} (>= 0), max_condition={self.max_condition!r} (> 1), "
                f"n_starts={self.n_starts!r} (>= 1)"
            )

    def fit(self, X: ArrayLike, y: ArrayLike, dy: ArrayLike) -> GradientKriging:
        """Fit on values ``y`` (n,) or (n, m) and gradients ``dy`` (n, d) or (n, m, d)
        (raw units: d output / d raw input)."""
        with single_threaded_blas():
            return self._fit(X, y, dy)

    def _fit(self, X: ArrayLike, y: ArrayLike, dy: ArrayLike) -> GradientKriging:
        t0 = time.perf_counter()
        self._check_params()
        x = np.asarray(X, float)
        yy = np.asarray(y, float)
        g = np.asarray(dy, float)
        if x.ndim != 2 or x.shape[0] < 2:
            raise ValueError(f"X must have shape (n >= 2, d); got {x.shape}")
        n, d = x.shape
        y2 = yy.reshape(n, -1)
        m = y2.shape[1]
        g3 = g.reshape(n, 1, d) if g.shape == (n, d) else g
        if g3.shape != (n, m, d):
            raise ValueError(f"dy must have shape ({n}, {d}) or ({n}, {m}, {d}); got {g.shape}")
        for name, arr in (("X", x), ("y", y2), ("dy", g3)):
            if not np.all(np.isfinite(arr)):
                raise ValueError(f"{name} contains NaN or inf")
        if self.bounds is not None:
            box = as_bounds(self.bounds, "bounds")
            lower, width = box[:, 0], box[:, 1] - box[:, 0]
        else:
            lower, width = x.min(axis=0), np.ptp(x, axis=0)
            if np.any(width <= 0.0):
                raise ValueError("an input column is constant; give bounds= explicitly")
        self.y_ndim_ = yy.ndim
        self.X_train_, self.y_train_, self.dy_train_ = x, y2, g3
        self.input_lower_, self.input_width_ = lower, width
        self.X_unit_ = (x - lower) / width
        self.n_features_in_, self.n_outputs_ = d, m
        self.y_mean_ = y2.mean(axis=0)
        self.y_scale_ = np.where(y2.std(axis=0) > 0.0, y2.std(axis=0), 1.0)
        self.y_range_ = np.ptp(y2, axis=0)
        dist = np.sqrt(((self.X_unit_[:, None] - self.X_unit_[None]) ** 2).sum(-1))
        dist[np.diag_indices(n)] = np.inf
        self.sample_spacing_ = float(np.median(dist.min(axis=1)))
        kernels = (
            (GaussianKernel(), Matern52Kernel())
            if self.kernel == "auto"
            else (make_kernel(self.kernel),)
        )
        rng = np.random.default_rng(self.seed)
        sols = []
        for k in range(m):
            trends = ("constant", "linear") if self.trend == "auto" else (self.trend,)
            cands = [self._fit_one(kern, k, rng, t) for kern in kernels for t in trends]
            sols.append(min(cands, key=lambda c: c["loo_rmse"]))
        self._store(sols)
        self.fit_time_ = time.perf_counter() - t0
        return self

    def _data(self, k: int) -> NDArray:
        """Standardized observations of output ``k``: values, then gradients in unit u."""
        yv = (self.y_train_[:, k] - self.y_mean_[k]) / self.y_scale_[k]
        gu = self.dy_train_[:, k, :] * self.input_width_ / self.y_scale_[k]
        return np.concatenate([yv, gu.ravel()])

    def _factor(self, kernel: Kernel, ls: NDArray, lam: float | None):
        u = self.X_unit_
        R = self._cov(kernel, ls, u, u, grad_v=True)
        scale = np.sqrt(np.diag(R))
        Rs = R / np.outer(scale, scale)
        if lam is None:
            lam_, cond0, cond, _, chol = raise_nugget(
                Rs, max(self.nugget, 1e-300), self.max_condition
            )
            return scale, chol, lam_, cond
        Rs[np.diag_indices_from(Rs)] += lam
        L = np.linalg.cholesky(Rs)
        return scale, (L, True), lam, np.nan

    @staticmethod
    def _trend_values(u: NDArray, trend: str) -> NDArray:
        """Trend basis at points ``u`` (N, d): (N, p) with p = 1 or 1 + d."""
        one = np.ones((u.shape[0], 1))
        return one if trend == "constant" else np.hstack([one, u])

    def _trend_matrix(self, trend: str) -> NDArray:
        """Trend basis of all observations (values, then gradients), (n (d + 1), p)."""
        n, d = self.X_unit_.shape
        top = self._trend_values(self.X_unit_, trend)
        if trend == "constant":
            return np.vstack([top, np.zeros((n * d, 1))])
        grad = np.zeros((n, d, 1 + d))
        grad[:, np.arange(d), 1 + np.arange(d)] = 1.0  # d(u_l)/du_l = 1
        return np.vstack([top, grad.reshape(n * d, 1 + d)])

    def _gls(self, scale: NDArray, chol, yk: NDArray, trend: str):  # noqa: ANN001
        F = self._trend_matrix(trend)
        rinv_f = cho_solve(chol, F / scale[:, None], check_finite=False) / scale[:, None]
        f_rinv_f = F.T @ rinv_f  # (p, p)
        beta = np.linalg.solve(f_rinv_f, rinv_f.T @ yk)
        resid = yk - F @ beta
        gamma = cho_solve(chol, resid / scale, check_finite=False) / scale
        sigma2 = max(float(resid @ gamma) / yk.size, 1e-300)
        return F, rinv_f, f_rinv_f, beta, gamma, sigma2

    def _nll(self, log_ls: NDArray, kernel: Kernel, yk: NDArray, lam: float, trend: str) -> float:
        try:
            scale, chol, _, _ = self._factor(kernel, np.exp(log_ls), lam)
        except np.linalg.LinAlgError:
            return 1e30
        *_, sigma2 = self._gls(scale, chol, yk, trend)
        logdet = 2.0 * np.sum(np.log(np.diag(chol[0]))) + 2.0 * np.sum(np.log(scale))
        return 0.5 * yk.size * np.log(sigma2) + 0.5 * logdet

    def _fit_one(self, kernel: Kernel, k: int, rng, trend: str) -> dict:  # noqa: ANN001
        n, d = self.X_unit_.shape
        yk = self._data(k)
        lo, hi = max(0.25 * self.sample_spacing_, 1e-3), 10.0
        lam = max(self.nugget, safe_nugget(yk.size, self.max_condition))
        starts = [np.full(d, np.log(np.clip(3.0 * self.sample_spacing_, lo, hi)))]
        starts += [rng.uniform(np.log(lo), np.log(hi), d) for _ in range(self.n_starts - 1)]
        best = None
        for p0 in starts:
            res = minimize(
                self._nll,
                p0,
                args=(kernel, yk, lam, trend),
                method="L-BFGS-B",
                bounds=[(np.log(lo), np.log(hi))] * d,
                options={"maxiter": 100},
            )
            if best is None or res.fun < best.fun:
                best = res
        ls = np.exp(best.x)
        scale, chol, lam_final, cond = self._factor(kernel, ls, None)
        F, rinv_f, f_rinv_f, beta, gamma, sigma2 = self._gls(scale, chol, yk, trend)
        # block leave-one-out of the values (sample i's value and gradient removed)
        S = np.diag(1.0 / scale)
        rinv = S @ cho_solve(chol, np.eye(yk.size), check_finite=False) @ S
        Q = rinv - rinv_f @ np.linalg.solve(f_rinv_f, rinv_f.T)
        qy = Q @ yk
        loo = np.empty(n)
        for i in range(n):
            b = np.concatenate([[i], n + i * d + np.arange(d)])
            loo[i] = np.linalg.solve(Q[np.ix_(b, b)], qy[b])[0]
        return {
            "kernel": kernel,
            "length_scale": ls,
            "nugget": lam_final,
            "cond": cond,
            "scale": scale,
            "chol": np.tril(chol[0]),
            "trend": trend,
            "beta": beta,
            "gamma": gamma,
            "sigma2": sigma2,
            "rinv_f": rinv_f,
            "f_rinv_f": f_rinv_f,
            "loo": loo * self.y_scale_[k],
            "loo_rmse": float(np.sqrt(np.mean((loo * self.y_scale_[k]) ** 2))),
        }

    def _store(self, sols: list[dict]) -> None:
        self._sols = sols
        self.kernels_ = tuple(s["kernel"] for s in sols)
        self.length_scale_ = np.array([s["length_scale"] for s in sols])
        self.nugget_ = np.array([s["nugget"] for s in sols])
        self.condition_number_ = np.array([s["cond"] for s in sols])
        self.beta_ = [s["beta"] for s in sols]
        self.trends_ = tuple(s["trend"] for s in sols)
        self.sigma2_ = np.array([s["sigma2"] for s in sols])
        self.loo_residuals_ = np.column_stack([s["loo"] for s in sols])

    # ------------------------------------------------------------------ prediction
    def _check_fitted(self) -> None:
        if not hasattr(self, "_sols"):
            raise RuntimeError("this GradientKriging model is not fitted yet; call fit first")

    def predict(self, X: ArrayLike, return_std: bool = False):  # noqa: ANN201
        """Mean (N,) or (N, m) [and standard deviation] at raw inputs ``X`` (N, d)."""
        self._check_fitted()
        x = np.atleast_2d(np.asarray(X, float))
        if x.shape[1] != self.n_features_in_:
            raise ValueError(f"X must have shape (N, {self.n_features_in_}); got {x.shape}")
        u = (x - self.input_lower_) / self.input_width_
        mean = np.empty((u.shape[0], self.n_outputs_))
        std = np.empty_like(mean)
        for k, s in enumerate(self._sols):
            c = self._cov(s["kernel"], s["length_scale"], u, self.X_unit_, grad_v=False)
            fu = self._trend_values(u, s["trend"])
            mean[:, k] = fu @ s["beta"] + c @ s["gamma"]
            if return_std:
                v = solve_triangular(s["chol"], (c / s["scale"]).T, lower=True)
                t = fu - c @ s["rinv_f"]  # (N, p)
                trend_var = np.sum(t * np.linalg.solve(s["f_rinv_f"], t.T).T, axis=1)
                var = 1.0 - np.sum(v * v, axis=0) + trend_var
                std[:, k] = self.y_scale_[k] * np.sqrt(s["sigma2"] * np.maximum(var, 0.0))
        mean = self.y_mean_ + self.y_scale_ * mean
        if self.y_ndim_ == 1:
            mean, std = mean[:, 0], std[:, 0]
        return (mean, std) if return_std else mean

    def loo_rmse_pct(self) -> NDArray:
        """Block leave-one-out RMSE of the values, percent of each output's range."""
        self._check_fitted()
        rng = np.where(self.y_range_ > 0.0, self.y_range_, 1.0)
        return 100.0 * np.sqrt(np.mean(self.loo_residuals_**2, axis=0)) / rng

    def loo_max_pct(self) -> NDArray:
        """Largest absolute block leave-one-out residual, percent of each output's range."""
        self._check_fitted()
        rng = np.where(self.y_range_ > 0.0, self.y_range_, 1.0)
        return 100.0 * np.max(np.abs(self.loo_residuals_), axis=0) / rng

    @property
    def solutions_(self) -> tuple[dict, ...]:
        """Per output, the fitted state: ``kernel``, ``length_scale``, ``trend``, ``beta``,
        the weights ``gamma`` (values, then gradients), ``chol``, ``scale``, ..."""
        self._check_fitted()
        return tuple(self._sols)

    # the raw input box (no input warping here): what the smoothness check samples
    @property
    def raw_lower_(self) -> NDArray:
        """Lower corner of the input box (raw units)."""
        return self.input_lower_

    @property
    def raw_width_(self) -> NDArray:
        """Widths of the input box (raw units)."""
        return self.input_width_

    @property
    def X_raw_unit_(self) -> NDArray:
        """Training inputs in the unit box."""
        return self.X_unit_

    def to_casadi(self, check_smoothness: bool = True, name: str = "gek") -> ca.Function:
        """The mean as an SX ``casadi.Function`` ``x (d, 1) raw -> mean (m, 1)``; see
        :func:`surrogate.export.to_casadi`."""
        return to_casadi(self, check_smoothness=check_smoothness, name=name)
