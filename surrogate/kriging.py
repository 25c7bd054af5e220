"""Ordinary Kriging with maximum-likelihood hyperparameters, scikit-learn style.

``Kriging(...)`` only stores its arguments; :meth:`Kriging.fit` validates the data,
normalizes inputs (unit box) and outputs (standardized), fits one model per output
column and returns ``self``. Learned state ends in ``_``. See ``docs/guides/kriging.md`` for
the equations and the conditioning strategy.
"""

from __future__ import annotations

import time
from typing import TYPE_CHECKING, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.linalg import cho_solve
from scipy.optimize import minimize
from scipy.spatial.distance import pdist

from .export import to_casadi
from .fit_report import FitReport, OutputFitReport, single_threaded_blas
from .kernels import VAR_SMOOTH_EPS, GaussianKernel, Kernel, Matern52Kernel, make_kernel
from .likelihood import LikelihoodData, concentrated_nll, raise_nugget, safe_nugget
from .prediction import KrigingPredictor
from .sampling import as_bounds
from .warping import HingeWarp

if TYPE_CHECKING:  # pragma: no cover
    import casadi as ca

__all__ = [
    "Kriging",
    "FitReport",
    "OutputFitReport",
    "VAR_SMOOTH_EPS",
    "KernelChoice",
    "single_threaded_blas",
]

#: Kernel argument of :class:`Kriging`: a kernel, a kernel name, or "auto" (selection by LOO).
KernelChoice = Literal["gaussian", "matern52", "auto"]


class Kriging(KrigingPredictor):
    """Ordinary Kriging (constant trend) with an anisotropic stationary kernel.

    Parameters
    ----------
    kernel : Kernel or {"gaussian", "matern52", "auto"}
        Correlation kernel. Its ``length_scale`` (normalized units) is the warm start
        of the likelihood maximization, or the fixed value when ``optimizer=None``.
        ``"auto"``: per output, fit the Gaussian and the Matern-5/2 kernel and keep the
        one with the lowest closed-form leave-one-out RMSE (see ``docs/guides/kriging.md``).
        The choice is in ``fit_report_`` and ``kernels_``.
    nugget : float
        Nugget floor (relative to the process variance), >= 0. Default 1e-10.
    optimize_nugget : bool or "auto"
        Also maximize the likelihood over the nugget (regression of noisy data).
        ``"auto"``: per output, fit both (fixed nugget floor, MLE nugget) and keep the
        lower LOO RMSE. ``kernel="auto", optimize_nugget="auto"`` compares four
        candidates (about 3x the cost of one default fit: the fixed-nugget fits use at
        most 2 starts, each MLE-nugget fit 1 start from the fixed-nugget optimum).
    nugget_bounds : (float, float)
        Bounds of the optimized nugget; the lower bound is raised to the value that
        guarantees ``cond(R) <= max_condition``.
    max_condition : float
        Target upper bound of cond(R); the final nugget is the smallest value >= the floor
        that meets it (closed form from the eigenvalues of the correlation matrix).
    n_starts : int
        Number of L-BFGS-B starts (the first at the heuristic/warm start). >= 1.
    optimizer : {"L-BFGS-B", None}
        ``None``: no optimization, use ``kernel.length_scale`` as is.
    bounds : array_like of shape (d, 2) or None
        Input box used for normalization; default: the min/max of the training inputs.
    normalize_y : bool
        Standardize every output column (mean 0, std 1) before fitting.
    duplicate_tol : float
        Two samples closer than this (Euclidean, normalized inputs) are duplicates.
    max_iter : int
        Maximum L-BFGS-B iterations per start.
    warp : HingeWarp or None
        Input warping: smoothed hinge features at known breakpoints of the inputs
        (:mod:`surrogate.warping`). The model is fitted on the warped inputs (one length
        scale per feature); every method still takes raw inputs.
    seed : int or None
        Seed of the random multi-starts.
    """

    def __init__(
        self,
        kernel: Kernel | KernelChoice = "gaussian",
        nugget: float = 1e-10,
        optimize_nugget: bool | Literal["auto"] = False,
        nugget_bounds: tuple[float, float] = (1e-10, 1e-1),
        max_condition: float = 1e10,
        n_starts: int = 3,
        optimizer: Literal["L-BFGS-B"] | None = "L-BFGS-B",
        bounds: ArrayLike | None = None,
        normalize_y: bool = True,
        duplicate_tol: float = 1e-8,
        max_iter: int = 200,
        seed: int | None = 0,
        warp: HingeWarp | None = None,
    ) -> None:
        self.kernel = kernel
        self.nugget = nugget
        self.optimize_nugget = optimize_nugget
        self.nugget_bounds = nugget_bounds
        self.max_condition = max_condition
        self.n_starts = n_starts
        self.optimizer = optimizer
        self.bounds = bounds
        self.normalize_y = normalize_y
        self.duplicate_tol = duplicate_tol
        self.max_iter = max_iter
        self.seed = seed
        self.warp = warp

    # ------------------------------------------------------------------ validation
    def _check_params(self) -> Kernel | None:
        """Validate the arguments; the kernel instance, or None for ``kernel="auto"``."""
        if isinstance(self.kernel, str) and self.kernel == "auto":
            if self.optimizer is None:
                raise ValueError("kernel='auto' needs optimizer='L-BFGS-B' (it compares fits)")
            kernel = None
        else:
            kernel = make_kernel(self.kernel)
        if not (np.isfinite(self.nugget) and self.nugget >= 0.0):
            raise ValueError(f"nugget={self.nugget!r} must be a finite number >= 0")
        if not (self.max_condition > 10.0):
            raise ValueError(f"max_condition={self.max_condition!r} must be > 10")
        if int(self.n_starts) != self.n_starts or self.n_starts < 1:
            raise ValueError(f"n_starts={self.n_starts!r} must be an integer >= 1")
        if self.optimizer not in ("L-BFGS-B", None):
            raise ValueError(f"optimizer={self.optimizer!r} must be 'L-BFGS-B' or None")
        if self.optimize_nugget not in (False, True, "auto"):
            raise ValueError(
                f"optimize_nugget={self.optimize_nugget!r} must be False, True or 'auto'"
            )
        if self.optimize_nugget == "auto" and self.optimizer is None:
            raise ValueError("optimize_nugget='auto' needs optimizer='L-BFGS-B'")
        if self.optimizer is None and kernel is not None and kernel.length_scale is None:
            raise ValueError("optimizer=None needs kernel.length_scale to be given")
        if self.warp is not None and not isinstance(self.warp, HingeWarp):
            raise ValueError(f"warp={self.warp!r} must be a HingeWarp or None")
        lo, hi = self.nugget_bounds
        if not (0.0 < lo < hi):
            raise ValueError(f"nugget_bounds={self.nugget_bounds!r} must satisfy 0 < lo < hi")
        return kernel

    @staticmethod
    def _check_finite(a: NDArray, name: str) -> None:
        bad = ~np.all(np.isfinite(a.reshape(a.shape[0], -1)), axis=1)
        if np.any(bad):
            rows = np.flatnonzero(bad)
            raise ValueError(
                f"{name} contains NaN or inf in row(s) {rows[:20].tolist()}"
                + (f" and {rows.size - 20} more" if rows.size > 20 else "")
            )

    def _check_duplicates(self, u: NDArray) -> None:
        n = u.shape[0]
        dist = pdist(u)
        close = np.flatnonzero(dist <= self.duplicate_tol)
        if close.size:
            # map condensed indices back to pairs (i, j)
            i_idx, j_idx = np.triu_indices(n, k=1)
            pairs = [(int(i_idx[c]), int(j_idx[c])) for c in close[:10]]
            more = f" and {close.size - 10} more" if close.size > 10 else ""
            raise ValueError(
                f"X has duplicate rows (distance <= duplicate_tol={self.duplicate_tol:g} in "
                f"normalized inputs): row pairs {pairs}{more}; remove or merge them"
            )

    def _validate(self, X: ArrayLike, y: ArrayLike) -> tuple[NDArray, NDArray]:
        x = np.asarray(X, dtype=float)
        yy = np.asarray(y, dtype=float)
        if x.ndim != 2:
            raise ValueError(f"X must have shape (n, d); got {x.shape}")
        if yy.ndim not in (1, 2) or yy.shape[0] != x.shape[0]:
            raise ValueError(
                f"y must have shape (n,) or (n, m) with n={x.shape[0]}; got {yy.shape}"
            )
        if x.shape[0] < 2:
            raise ValueError(f"need at least 2 samples; got {x.shape[0]}")
        self._check_finite(x, "X")
        self._check_finite(yy, "y")
        return x, yy

    # ------------------------------------------------------------------ fitting
    def fit(self, X: ArrayLike, y: ArrayLike) -> Kriging:
        """Fit the model.

        Parameters
        ----------
        X : array_like of shape (n, d)
            Training inputs (raw units).
        y : array_like of shape (n,) or (n, m)
            Training outputs; one independent model per column.

        Returns
        -------
        self
        """
        with single_threaded_blas():
            return self._fit(X, y)

    def _fit(self, X: ArrayLike, y: ArrayLike) -> Kriging:
        t0 = time.perf_counter()
        kernel = self._check_params()
        x, yy = self._validate(X, y)
        d = x.shape[1]
        if self.warp is not None:
            self.warp.check_inputs(d)
        if self.bounds is not None:
            box = as_bounds(self.bounds, "bounds")
            if box.shape[0] != d:
                raise ValueError(f"bounds has {box.shape[0]} rows but X has {d} columns")
            lower, width = box[:, 0].copy(), box[:, 1] - box[:, 0]
        else:
            lower, upper = x.min(axis=0), x.max(axis=0)
            width = upper - lower
            flat = np.flatnonzero(width <= 0.0)
            if flat.size:
                raise ValueError(
                    f"input column(s) {flat.tolist()} are constant; give bounds= explicitly"
                )
        y2 = yy.reshape(yy.shape[0], -1)
        if self.normalize_y:
            y_mean = y2.mean(axis=0)
            y_scale = y2.std(axis=0)
            y_scale[y_scale <= 0.0] = 1.0
        else:
            y_mean, y_scale = np.zeros(y2.shape[1]), np.ones(y2.shape[1])
        self._set_data(x, y2, yy.ndim, lower, width, y_mean, y_scale)
        rng = np.random.default_rng(self.seed)
        if kernel is None or self.optimize_nugget == "auto":
            kernels = (GaussianKernel(), Matern52Kernel()) if kernel is None else (kernel,)
            if kernel is not None and kernel.length_scale is not None:
                raise ValueError(
                    "optimize_nugget='auto' ignores kernel.length_scale; "
                    "give a kernel without length_scale"
                )
            modes = (False, True) if self.optimize_nugget == "auto" else (self.optimize_nugget,)
            sols = [self._select_auto(k, rng, kernels, modes) for k in range(y2.shape[1])]
        else:
            ls0 = None if kernel.length_scale is None else np.asarray(kernel.length_scale)
            dz = self.X_unit_.shape[1]
            if ls0 is not None and ls0.size not in (1, dz):
                raise ValueError(f"kernel.length_scale has {ls0.size} values; expected 1 or {dz}")
            sols = []
            for k in range(y2.shape[1]):
                info = self._optimize(kernel, k, ls0, rng, self.optimize_nugget, self.n_starts)
                sols.append(self._solve(kernel, k, info))
        self._finalize(sols, time.perf_counter() - t0)
        return self

    def _select_auto(  # noqa: ANN001
        self, k: int, rng, kernels: tuple[Kernel, ...], modes: tuple[bool, ...]
    ) -> dict:
        """Fit the candidate kernels/nugget modes of output ``k``; keep the lowest LOO RMSE.

        Cost control: the first fit of each kernel uses at most 2 starts; an MLE-nugget
        fit after a fixed-nugget one starts from that optimum (1 start), so it only
        refines that solution with one more parameter.
        """
        n_first = min(int(self.n_starts), 2)
        cands, n_eval = [], 0
        for kern in kernels:
            warm = None
            for mode in modes:
                if warm is None:
                    info = self._optimize(kern, k, None, rng, mode, n_first)
                else:
                    info = self._optimize(kern, k, None, rng, mode, 1, starts=warm)
                n_eval += info["n_eval"]
                warm = [np.log(info["length_scale"])]
                cands.append(self._solve(kern, k, info))
        y_range = self.y_range_[k] if self.y_range_[k] > 0.0 else 1.0
        scores = [100.0 * c["loo_rmse"] * self.y_scale_[k] / y_range for c in cands]
        best = int(np.argmin(scores))
        lines = tuple(
            f"{'*' if i == best else ' '} {c['kernel'].name:8s} "
            f"{'MLE nugget  ' if c['nugget_optimized'] else 'fixed nugget'} "
            f"LOO RMSE {s:.4g} % (nugget {c['nugget']:.1e})"
            for i, (c, s) in enumerate(zip(cands, scores, strict=True))
        )
        chosen = cands[best]
        chosen["selection"] = lines
        chosen["n_eval"] = n_eval
        return chosen

    def _warped(self, x: NDArray) -> NDArray:
        return x if self.warp is None else self.warp.apply(x)

    def _set_data(self, x, y2, y_ndim, lower, width, y_mean, y_scale) -> None:  # noqa: ANN001
        """Store the data; ``lower``, ``width``: the raw input box (warped here)."""
        self.raw_lower_ = np.asarray(lower, float)
        self.raw_width_ = np.asarray(width, float)
        z_lo = self._warped(self.raw_lower_[None, :])[0]
        z_hi = self._warped((self.raw_lower_ + self.raw_width_)[None, :])[0]
        lower, width = z_lo, z_hi - z_lo
        u = (self._warped(x) - lower) / width
        self._check_duplicates(u)
        self.X_train_ = x
        self.y_train_ = y2
        self.y_ndim_ = int(y_ndim)
        self.n_features_in_ = x.shape[1]
        self.n_outputs_ = y2.shape[1]
        self.input_lower_ = np.asarray(lower, float)
        self.input_width_ = np.asarray(width, float)
        self.X_unit_ = u
        self.y_mean_ = np.asarray(y_mean, float)
        self.y_scale_ = np.asarray(y_scale, float)
        self.y_range_ = np.ptp(y2, axis=0)
        self._lik = LikelihoodData.from_inputs(u)
        n = u.shape[0]
        dist = np.sqrt(self._lik.d2.sum(axis=1)).reshape(n, n)
        dist[np.diag_indices(n)] = np.inf
        self.sample_spacing_ = float(np.median(dist.min(axis=1)))

    def _length_scale_bounds(self, kernel: Kernel) -> tuple[float, float]:
        if not isinstance(kernel.length_scale_bounds, str):
            return kernel.length_scale_bounds
        # auto: lower = 1/4 of the median nearest-neighbour distance, upper = 10 box widths
        return (max(0.25 * self.sample_spacing_, 1e-4), 10.0)

    def _optimize(  # noqa: PLR0913
        self,
        kernel: Kernel,
        k: int,
        ls0: NDArray | None,
        rng,  # noqa: ANN001
        optimize_nugget: bool,
        n_starts: int,
        starts: list[NDArray] | None = None,
    ) -> dict:
        """Maximize the likelihood of output ``k``; ``starts``: log length scales to use."""
        n, d = self.X_unit_.shape
        yk = (self.y_train_[:, k] - self.y_mean_[k]) / self.y_scale_[k]
        lo, hi = self._length_scale_bounds(kernel)
        lam_safe = safe_nugget(n, self.max_condition)
        lam_mle = max(float(self.nugget), lam_safe)
        info = {
            "bounds": (lo, hi),
            "nugget_mle": lam_mle,
            "nugget_floor": float(self.nugget),
            "n_eval": 0,
            "messages": [],
            "nugget_optimized": bool(optimize_nugget),
        }
        if self.optimizer is None:
            info["length_scale"] = np.broadcast_to(ls0, (d,)).astype(float)
            info["nugget_mle"] = float(self.nugget)
            info["log_likelihood"] = np.nan
            return info
        if ls0 is None:
            start = np.full(d, np.clip(self.sample_spacing_ * 3.0, lo, hi))  # 3x the median spacing
        else:
            start = np.clip(np.broadcast_to(ls0, (d,)), lo, hi)
        if starts is None:
            starts = [np.log(start)]
        else:
            starts = [np.clip(s, np.log(lo), np.log(hi)) for s in starts]
        for _ in range(int(n_starts) - len(starts)):
            starts.append(rng.uniform(np.log(lo), np.log(hi), size=d))
        pb = [(np.log(lo), np.log(hi))] * d
        if optimize_nugget:
            nlo = max(self.nugget_bounds[0], lam_safe, float(self.nugget))
            nhi = max(self.nugget_bounds[1], 10.0 * nlo)
            pb.append((np.log(nlo), np.log(nhi)))
            starts = [np.append(s, np.log(np.sqrt(nlo * nhi))) for s in starts]
        best = None
        for p0 in starts:
            res = minimize(
                concentrated_nll,
                p0,
                args=(self._lik, yk, kernel, lam_mle, optimize_nugget),
                jac=True,
                method="L-BFGS-B",
                bounds=pb,
                options={"maxiter": int(self.max_iter)},
            )
            info["n_eval"] += int(res.nfev)
            if best is None or res.fun < best.fun:
                best = res
        info["length_scale"] = np.exp(best.x[:d])
        if optimize_nugget:
            info["nugget_mle"] = info["nugget_floor"] = float(np.exp(best.x[d]))
        info["log_likelihood"] = -float(best.fun)
        if not best.success:
            info["messages"].append(f"L-BFGS-B: {best.message}")
        return info

    def _solve(self, kernel: Kernel, k: int, info: dict) -> dict:
        """Final nugget, Cholesky factor, GLS mean and weights of output ``k``.

        Returns ``info`` completed with the fitted arrays, the report fields and the
        closed-form LOO RMSE ``loo_rmse`` (standardized output units).
        """
        n = self.X_unit_.shape[0]
        ls = np.asarray(info["length_scale"], float)
        yk = (self.y_train_[:, k] - self.y_mean_[k]) / self.y_scale_[k]
        kmat = kernel.profile(self._lik.scaled_distance(ls))
        floor = max(float(info["nugget_floor"]), 1e-300)
        lam, cond0, cond, steps, chol = raise_nugget(kmat, floor, self.max_condition)
        msgs = list(info["messages"])
        if steps:
            msgs.append(
                f"nugget raised from {floor:.1e} to {lam:.1e} because cond(R) was "
                f"{cond0:.2e} (target < {self.max_condition:.0e}); now {cond:.2e}"
            )
        lo, hi = info["bounds"]
        at_b = tuple(int(j) for j in np.flatnonzero((ls <= lo * 1.0001) | (ls >= hi * 0.9999)))
        if at_b and self.optimizer is not None:
            msgs.append(f"length scale(s) of input(s) {list(at_b)} at a bound [{lo:.3g}, {hi:.3g}]")
        rinv_one = cho_solve(chol, np.ones(n), check_finite=False)
        one_rinv_one = float(rinv_one.sum())
        mu = float(rinv_one @ yk) / one_rinv_one
        gamma = cho_solve(chol, yk - mu, check_finite=False)
        # closed-form LOO residuals gamma_i / Q_ii (see surrogate.validation)
        q_diag = np.diag(cho_solve(chol, np.eye(n), check_finite=False)) - rinv_one**2 / (
            one_rinv_one
        )
        out = dict(info)
        out.update(
            kernel=kernel.with_length_scale(np.ones(self.X_unit_.shape[1])),
            length_scale=ls,
            nugget=float(lam),
            cond0=float(cond0),
            cond=float(cond),
            steps=int(steps),
            chol=np.tril(chol[0]),
            mu=mu,
            sigma2=max(float((yk - mu) @ gamma) / n, 1e-300),
            gamma=gamma,
            rinv_one=rinv_one,
            one_rinv_one=one_rinv_one,
            loo_rmse=float(np.sqrt(np.mean((gamma / q_diag) ** 2))),
            messages=msgs,
            at_bounds=at_b,
        )
        return out

    def _finalize(self, sols: list[dict], fit_time: float) -> None:
        m, (n, d) = self.n_outputs_, self.X_unit_.shape
        self.__dict__.pop("_loo_cache", None)
        self.kernels_ = tuple(s["kernel"] for s in sols)
        self.length_scale_ = np.empty((m, d))
        self.nugget_ = np.empty(m)
        self.condition_number_ = np.empty(m)
        self.mu_ = np.empty(m)
        self.sigma2_ = np.empty(m)
        self.gamma_ = np.empty((m, n))
        self.chol_ = np.empty((m, n, n))
        self.rinv_one_ = np.empty((m, n))
        self.one_rinv_one_ = np.empty(m)
        reports = []
        for k, s in enumerate(sols):
            self.length_scale_[k] = s["length_scale"]
            self.nugget_[k] = s["nugget"]
            self.condition_number_[k] = s["cond"]
            self.mu_[k], self.sigma2_[k] = s["mu"], s["sigma2"]
            self.gamma_[k] = s["gamma"]
            self.chol_[k] = s["chol"]
            self.rinv_one_[k], self.one_rinv_one_[k] = s["rinv_one"], s["one_rinv_one"]
            lo, hi = s["bounds"]
            reports.append(
                OutputFitReport(
                    output=k,
                    length_scale=tuple(float(v) for v in s["length_scale"]),
                    length_scale_bounds=(float(lo), float(hi)),
                    at_bounds=s["at_bounds"],
                    nugget_floor=float(self.nugget),
                    nugget_mle=float(s["nugget_mle"]),
                    nugget=float(s["nugget"]),
                    condition_at_floor=float(s["cond0"]),
                    condition_number=float(s["cond"]),
                    nugget_steps=int(s["steps"]),
                    log_likelihood=float(s["log_likelihood"]),
                    n_evaluations=int(s["n_eval"]),
                    messages=tuple(s["messages"]),
                    kernel=s["kernel"].name,
                    nugget_optimized=bool(s.get("nugget_optimized", False)),
                    selection=tuple(s.get("selection", ())),
                )
            )
        self.fit_report_ = FitReport(outputs=tuple(reports), fit_time=float(fit_time))
        del self._lik

    @property
    def kernel_(self) -> Kernel:
        """The fitted kernel shared by all outputs (unit length scales; see ``kernels_``).

        Raises
        ------
        AttributeError
            If the outputs use different kernels (``kernel="auto"``): use ``kernels_``.
        """
        kernels = self.__dict__.get("kernels_")
        if kernels is None:
            raise AttributeError("this Kriging model is not fitted yet; call fit(X, y) first")
        names = {kern.name for kern in kernels}
        if len(names) != 1:
            raise AttributeError(
                f"the outputs use different kernels {[kern.name for kern in kernels]}; "
                "use kernels_[k]"
            )
        return kernels[0]

    def with_data(self, X: ArrayLike, y: ArrayLike) -> Kriging:
        """New model on other data with this model's hyperparameters and normalization.

        No likelihood maximization: the length scales and nuggets of every output are
        kept (the nugget is still raised if cond(R) would exceed ``max_condition``).
        Used for leave-one-out checks and "Kriging believer" batch infill.

        Parameters
        ----------
        X : array_like of shape (n', d)
        y : array_like of shape (n',) or (n', m)

        Returns
        -------
        Kriging
            A fitted model (``self`` is unchanged).
        """
        self._check_fitted()
        with single_threaded_blas():
            return self._with_data(X, y)

    def _with_data(self, X: ArrayLike, y: ArrayLike) -> Kriging:
        t0 = time.perf_counter()
        new = Kriging(**self.get_params())
        x, yy = new._validate(X, y)
        y2 = yy.reshape(yy.shape[0], -1)
        if x.shape[1] != self.n_features_in_ or y2.shape[1] != self.n_outputs_:
            raise ValueError(
                f"with_data expects X (n, {self.n_features_in_}) and y with "
                f"{self.n_outputs_} output(s); got {x.shape}, {yy.shape}"
            )
        new._set_data(x, y2, yy.ndim, self.raw_lower_, self.raw_width_, self.y_mean_, self.y_scale_)
        sols = []
        for k in range(self.n_outputs_):
            rep = self.fit_report_.outputs[k]
            info = {
                "length_scale": self.length_scale_[k],
                "nugget_mle": float(self.nugget_[k]),
                "nugget_floor": float(self.nugget_[k]),
                "bounds": rep.length_scale_bounds,
                "n_eval": 0,
                "log_likelihood": np.nan,
                "messages": [],
                "nugget_optimized": rep.nugget_optimized,
            }
            sols.append(new._solve(self.kernels_[k], k, info))
        new._finalize(sols, time.perf_counter() - t0)
        return new

    def get_params(self) -> dict:
        """Constructor arguments (scikit-learn convention)."""
        keys = (
            "kernel nugget optimize_nugget nugget_bounds max_condition n_starts optimizer "
            "bounds normalize_y duplicate_tol max_iter seed warp"
        ).split()
        return {k: getattr(self, k) for k in keys}

    def to_casadi(self, with_std: bool = False, check_smoothness: bool = True) -> ca.Function:
        """Export as a ``casadi.Function``; see :func:`surrogate.export.to_casadi`."""
        return to_casadi(self, with_std=with_std, check_smoothness=check_smoothness)
