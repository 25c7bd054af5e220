"""Adaptive refinement of a Kriging database from an exact source.

Loop: Latin hypercube of ``n_initial`` points -> fit -> closed-form LOO errors ->
stop if the LOO RMSE of every output is below ``target_loo_pct`` percent of its range,
or the budget ``max_samples`` is reached -> otherwise add ``batch_size`` points that
maximize an infill criterion and repeat. Each point of a batch is chosen on a large
random candidate set, the best candidates are polished by L-BFGS-B in the unit box,
and points closer than ``min_distance`` (normalized inputs) to existing samples are
rejected. Within a batch, the model is updated with the predicted value at the chosen
point ("Kriging believer", same hyperparameters) so the batch spreads out.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import minimize

from .infill import Criterion, expected_improvement_criterion, loo_weighted_variance, max_variance
from .kernels import Kernel
from .kriging import KernelChoice, Kriging, single_threaded_blas
from .sampling import as_bounds, latin_hypercube, scale_from_unit
from .validation import loo_report

__all__ = ["RoundRecord", "AdaptiveResult", "AdaptiveSampler", "CriterionName"]

CriterionName = Literal["accuracy", "variance", "ei"]
_CRITERIA: dict[str, Criterion] = {
    "accuracy": loo_weighted_variance,
    "variance": max_variance,
    "ei": expected_improvement_criterion,
}


@dataclass(frozen=True)
class RoundRecord:
    """State after one round of the adaptive loop.

    Attributes
    ----------
    round : int
        Round index (0 = initial design).
    n_samples : int
        Samples in the model of this round.
    n_added : int
        Samples added before this round's fit (0 in round 0).
    loo_rmse_pct, loo_max_pct : tuple of float
        LOO RMSE and max abs error per output, percent of the output range.
    condition_number : float
        Largest cond(R) over the outputs.
    nugget : float
        Largest nugget over the outputs.
    fit_time, round_time : float
        Wall time of the fit and of the whole round (source calls included), seconds.
    """

    round: int
    n_samples: int
    n_added: int
    loo_rmse_pct: tuple[float, ...]
    loo_max_pct: tuple[float, ...]
    condition_number: float
    nugget: float
    fit_time: float
    round_time: float


@dataclass(frozen=True)
class AdaptiveResult:
    """Outcome of :meth:`AdaptiveSampler.run`.

    Attributes
    ----------
    model : Kriging
        Model fitted on all samples.
    X : ndarray of shape (n, d)
    Y : ndarray of shape (n, m)
    rounds : tuple of RoundRecord
    stop_reason : {"target", "budget", "no_candidates"}
    """

    model: Kriging
    X: NDArray[np.float64]
    Y: NDArray[np.float64]
    rounds: tuple[RoundRecord, ...]
    stop_reason: Literal["target", "budget", "no_candidates"]


class AdaptiveSampler:
    """Adaptive sampling of an exact source over a box.

    Parameters
    ----------
    source : callable
        ``source(X) -> Y`` with X of shape (n, d) (raw units) and Y of shape (n, m) or (n,).
    bounds : array_like of shape (d, 2)
        Box of the inputs.
    n_initial : int
        Size of the initial Latin hypercube (>= 2).
    batch_size : int
        Points added per round (>= 1).
    max_samples : int
        Budget: total number of samples (>= n_initial).
    target_loo_pct : float or None
        Stop when the LOO RMSE of every output is <= this percent of its range.
    criterion : {"accuracy", "variance", "ei"} or callable
        Infill criterion ``(model, X) -> (N,)`` to maximize (see :mod:`surrogate.infill`).
    n_candidates : int
        Random candidates per chosen point.
    n_polish : int
        Best candidates polished by L-BFGS-B.
    min_distance : float
        Minimum Euclidean distance (normalized inputs) of a new point to all samples.
    kernel : Kernel or {"gaussian", "matern52", "auto"}
        Kernel of the fitted models (``"auto"``: chosen per output and per round by LOO,
        see :class:`Kriging`).
    model_options : dict or None
        Further keyword arguments of :class:`Kriging` (not ``bounds``/``kernel``/``seed``).
    seed : int
        Seed of the design, the candidates and the model multi-starts.
    """

    def __init__(
        self,
        source: Callable[[NDArray[np.float64]], ArrayLike],
        bounds: ArrayLike,
        n_initial: int = 10,
        batch_size: int = 1,
        max_samples: int = 50,
        target_loo_pct: float | None = None,
        criterion: CriterionName | Criterion = "accuracy",
        n_candidates: int = 2000,
        n_polish: int = 2,
        min_distance: float = 1e-2,
        kernel: Kernel | KernelChoice = "gaussian",
        model_options: dict | None = None,
        seed: int = 0,
    ) -> None:
        self.source = source
        self.bounds = bounds
        self.n_initial = n_initial
        self.batch_size = batch_size
        self.max_samples = max_samples
        self.target_loo_pct = target_loo_pct
        self.criterion = criterion
        self.n_candidates = n_candidates
        self.n_polish = n_polish
        self.min_distance = min_distance
        self.kernel = kernel
        self.model_options = model_options
        self.seed = seed

    def _check(self) -> tuple[NDArray, Criterion]:
        box = as_bounds(self.bounds)
        for name, lo in (("n_initial", 2), ("batch_size", 1), ("n_candidates", 1)):
            v = getattr(self, name)
            if int(v) != v or v < lo:
                raise ValueError(f"{name}={v!r} must be an integer >= {lo}")
        if int(self.max_samples) != self.max_samples or self.max_samples < self.n_initial:
            raise ValueError(
                f"max_samples={self.max_samples!r} must be an integer >= n_initial={self.n_initial}"
            )
        if self.target_loo_pct is not None and not self.target_loo_pct > 0.0:
            raise ValueError(f"target_loo_pct={self.target_loo_pct!r} must be > 0 or None")
        if not self.min_distance >= 0.0:
            raise ValueError(f"min_distance={self.min_distance!r} must be >= 0")
        opts = dict(self.model_options or {})
        bad = {"bounds", "kernel", "seed"} & set(opts)
        if bad:
            raise ValueError(f"model_options must not contain {sorted(bad)}")
        if callable(self.criterion):
            crit = self.criterion
        elif self.criterion in _CRITERIA:
            crit = _CRITERIA[self.criterion]
        else:
            raise ValueError(
                f"criterion={self.criterion!r} must be a callable or one of {sorted(_CRITERIA)}"
            )
        return box, crit

    def _evaluate(self, X: NDArray) -> NDArray:
        y = np.asarray(self.source(X), dtype=float)
        y = y.reshape(X.shape[0], -1) if y.ndim == 1 else y
        if y.ndim != 2 or y.shape[0] != X.shape[0]:
            raise ValueError(f"source returned shape {y.shape}; expected ({X.shape[0]}, m)")
        bad = np.flatnonzero(~np.all(np.isfinite(y), axis=1))
        if bad.size:
            raise ValueError(
                f"source returned NaN/inf for input(s) {X[bad[:5]].tolist()} (rows {bad.tolist()})"
            )
        return y

    def _fit(self, box: NDArray, X: NDArray, Y: NDArray) -> Kriging:
        opts = dict(self.model_options or {})
        return Kriging(kernel=self.kernel, bounds=box, seed=self.seed, **opts).fit(X, Y)

    def _select(self, model: Kriging, box: NDArray, crit: Criterion, k: int, rng) -> NDArray:  # noqa: ANN001
        d = box.shape[0]
        existing = model.X_raw_unit_.copy()
        temp = model
        chosen: list[NDArray] = []

        def neg(u: NDArray) -> float:
            return -float(crit(temp, scale_from_unit(np.clip(u, 0.0, 1.0)[None, :], box))[0])

        for j in range(k):
            cand = rng.uniform(0.0, 1.0, size=(int(self.n_candidates), d))
            score = crit(temp, scale_from_unit(cand, box))
            order = np.argsort(-score, kind="stable")
            best_u, best_val = None, -np.inf
            for idx in order[: int(self.n_polish)]:
                res = minimize(
                    neg,
                    cand[idx],
                    method="L-BFGS-B",
                    bounds=[(0.0, 1.0)] * d,
                    options={"maxiter": 30},
                )
                u = np.clip(res.x, 0.0, 1.0)
                ok = np.min(np.linalg.norm(existing - u, axis=1)) >= self.min_distance
                if ok and -res.fun > best_val:
                    best_u, best_val = u, -res.fun
            if best_u is None:  # polished points too close: best admissible raw candidate
                dmin = np.min(np.linalg.norm(cand[:, None, :] - existing[None], axis=2), axis=1)
                admissible = order[dmin[order] >= self.min_distance]
                if admissible.size == 0:
                    break
                best_u = cand[admissible[0]]
            chosen.append(best_u)
            existing = np.vstack([existing, best_u])
            if j < k - 1:  # Kriging believer: pretend the prediction is the data
                x_new = scale_from_unit(best_u[None, :], box)
                y_new = temp.predict(x_new).reshape(1, -1)
                temp = temp.with_data(
                    np.vstack([temp.X_train_, x_new]), np.vstack([temp.y_train_, y_new])
                )
        if not chosen:
            return np.empty((0, d))
        return scale_from_unit(np.array(chosen), box)

    def run(self, progress: Callable[[RoundRecord], None] | None = None) -> AdaptiveResult:
        """Run the loop.

        Parameters
        ----------
        progress : callable or None
            Called with every :class:`RoundRecord` (e.g. to update a tqdm bar).

        Returns
        -------
        AdaptiveResult
        """
        with single_threaded_blas():
            return self._run(progress)

    def _run(self, progress: Callable[[RoundRecord], None] | None) -> AdaptiveResult:
        box, crit = self._check()
        rng = np.random.default_rng(self.seed)
        t_round = time.perf_counter()
        X = latin_hypercube(int(self.n_initial), box, seed=rng, optimization="random-cd")
        Y = self._evaluate(X)
        rounds: list[RoundRecord] = []
        n_added = 0
        while True:
            t_fit = time.perf_counter()
            model = self._fit(box, X, Y)
            fit_time = time.perf_counter() - t_fit
            rep = loo_report(model)
            rec = RoundRecord(
                round=len(rounds),
                n_samples=X.shape[0],
                n_added=n_added,
                loo_rmse_pct=tuple(float(v) for v in rep.rmse_pct),
                loo_max_pct=tuple(float(v) for v in rep.max_pct),
                condition_number=float(np.max(model.condition_number_)),
                nugget=float(np.max(model.nugget_)),
                fit_time=fit_time,
                round_time=time.perf_counter() - t_round,
            )
            rounds.append(rec)
            if progress is not None:
                progress(rec)
            t_round = time.perf_counter()
            if self.target_loo_pct is not None and max(rec.loo_rmse_pct) <= self.target_loo_pct:
                reason = "target"
                break
            if X.shape[0] >= self.max_samples:
                reason = "budget"
                break
            k = min(int(self.batch_size), int(self.max_samples) - X.shape[0])
            X_new = self._select(model, box, crit, k, rng)
            if X_new.shape[0] == 0:
                reason = "no_candidates"
                break
            X = np.vstack([X, X_new])
            Y = np.vstack([Y, self._evaluate(X_new)])
            n_added = X_new.shape[0]
        return AdaptiveResult(model=model, X=X, Y=Y, rounds=tuple(rounds), stop_reason=reason)
