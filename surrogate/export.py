"""Export a fitted Kriging model to a CasADi SX Function, and the smoothness check.

One export for every model of the package: ordinary Kriging (below), gradient-enhanced
Kriging (:class:`~surrogate.gek.GradientKriging`) and a per-output choice between models
fitted on the same samples (:class:`~surrogate.selection.OutputSelection`: each output's
row is that of the model it chose). The ordinary Kriging mean is
``y_mean + y_scale (mu + r(u)^T gamma)`` with the normalized input
``u = (x - lower) / width`` and the precomputed weights ``gamma = R^-1 (y - 1 mu)``.
The correlation vector is built with SX matrix operations (one ``repmat`` of ``u``,
elementwise squares, one matrix-vector product per output), so the expression graph
has O(n d) instructions per output. The optional std output uses

    s^2 = sigma^2 [1 - |L^-1 r|^2 + (1 - (R^-1 1)^T r)^2 / (1^T R^-1 1)],

smoothly clipped at zero exactly like :meth:`Kriging.predict` (``VAR_SMOOTH_EPS``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import casadi as ca
import numpy as np
from numpy.typing import NDArray
from scipy.linalg import solve_triangular

from .kernels import VAR_SMOOTH_EPS

__all__ = [
    "to_casadi",
    "SmoothnessReport",
    "check_smoothness",
    "NotSmoothError",
]

#: Default tolerance of the smoothness check (fraction of the output range).
SMOOTHNESS_TOL = 1e-8


class Exportable(Protocol):
    """What the export and the smoothness check read of a fitted model: ``Kriging``,
    ``GradientKriging`` or ``OutputSelection`` (this module imports none of them; the
    kind of model is told by :func:`_output_expressions`)."""

    n_features_in_: int
    n_outputs_: int
    X_unit_: NDArray
    X_raw_unit_: NDArray
    raw_lower_: NDArray
    raw_width_: NDArray
    y_range_: NDArray
    condition_number_: NDArray

    def _check_fitted(self) -> None: ...


class NotSmoothError(ValueError):
    """The model's predictions show floating-point noise above the tolerance."""


@dataclass(frozen=True)
class SmoothnessReport:
    """Result of :func:`check_smoothness`.

    Attributes
    ----------
    max_error : ndarray of shape (m,)
        ``max |f(x + h v) - f(x - h v) - 2 h J v| / 2`` over the test points and
        directions, divided by the output range (dimensionless).
    step : float
        Step ``h`` in normalized input units.
    n_points : int
        Number of test points.
    tol : float
        Tolerance the errors were compared with.
    """

    max_error: NDArray[np.float64]
    step: float
    n_points: int
    tol: float

    @property
    def ok(self) -> bool:
        """True if every output is smooth within ``tol``."""
        return bool(np.all(self.max_error <= self.tol))


def _kriging_expressions(
    model: Exportable, x: ca.SX, with_std: bool
) -> tuple[list[ca.SX], list[ca.SX] | None]:
    """Per-output mean (and std) expressions of an ordinary Kriging model."""
    n = model.X_unit_.shape[0]
    z = x if model.warp is None else model.warp.apply_casadi(x)
    u = (z - ca.DM(model.input_lower_)) / ca.DM(model.input_width_)  # (d_z, 1)
    diff = ca.repmat(u.T, n, 1) - ca.DM(model.X_unit_)  # (n, d)
    diff2 = diff * diff
    means, stds = [], []
    for k in range(model.n_outputs_):
        s = ca.mtimes(diff2, ca.DM(1.0 / model.length_scale_[k] ** 2))  # (n, 1)
        r = model.kernels_[k].profile(s, backend=ca)
        mean = model.mu_[k] + ca.dot(ca.DM(model.gamma_[k]), r)
        means.append(model.y_mean_[k] + model.y_scale_[k] * mean)
        if with_std:
            l_inv = solve_triangular(model.chol_[k], np.eye(n), lower=True)
            v = ca.mtimes(ca.DM(l_inv), r)
            t = 1.0 - ca.dot(ca.DM(model.rinv_one_[k]), r)
            var = 1.0 - ca.sumsqr(v) + t * t / model.one_rinv_one_[k]
            var_c = 0.5 * (var + ca.sqrt(var * var + VAR_SMOOTH_EPS**2))
            stds.append(model.y_scale_[k] * ca.sqrt(model.sigma2_[k] * var_c))
    return means, (stds if with_std else None)


def _gek_expressions(model: Exportable, x: ca.SX) -> list[ca.SX]:
    """Per-output mean expressions of a gradient-enhanced model (``surrogate.gek``):
    ``trend(u) + sum_i f(s_i) w_i + sum_i f'(s_i) sum_m -2 a_m (u_m - U_im) v_im``, one
    kernel evaluation per sample (``w``, ``v``: the value and gradient weights)."""
    n, d = model.X_unit_.shape
    u = (x - ca.DM(model.input_lower_)) / ca.DM(model.input_width_)
    diff = ca.repmat(u.T, n, 1) - ca.DM(model.X_unit_)  # (n, d)
    means = []
    for k, s in enumerate(model.solutions_):
        a = 1.0 / s["length_scale"] ** 2
        sq = ca.mtimes(diff * diff, ca.DM(a))  # (n, 1)
        kern = s["kernel"]
        f0, f1 = kern.profile(sq, backend=ca), kern.dprofile(sq, backend=ca)
        w = s["gamma"][:n]
        v = s["gamma"][n:].reshape(n, d)  # per sample and input
        grad_term = ca.sum2(diff * ca.DM(-2.0 * a[None, :] * v))  # (n, 1)
        beta = s["beta"]
        trend = beta[0] + (ca.dot(ca.DM(beta[1:]), u) if beta.size > 1 else 0.0)
        mean = trend + ca.dot(ca.DM(w), f0) + ca.dot(f1, grad_term)
        means.append(model.y_mean_[k] + model.y_scale_[k] * mean)
    return means


def _output_expressions(
    model: Exportable, x: ca.SX, with_std: bool
) -> tuple[list[ca.SX], list[ca.SX] | None]:
    """Per-output mean (and std) expressions of any exportable model: ordinary Kriging,
    :class:`~surrogate.gek.GradientKriging` (recognized by its gradient data ``dy_train_``)
    or :class:`~surrogate.selection.OutputSelection` (per output, the row of the model it
    chose)."""
    choice = getattr(model, "choice", None)
    if choice is not None:
        parts = {name: _output_expressions(model.models[name], x, with_std) for name in set(choice)}
        means = [parts[name][0][k] for k, name in enumerate(choice)]
        stds = [parts[name][1][k] for k, name in enumerate(choice)] if with_std else None
        return means, stds
    if hasattr(model, "dy_train_"):
        if with_std:
            raise ValueError(
                "with_std=True: the CasADi export of a gradient-enhanced model has the mean only"
            )
        return _gek_expressions(model, x), None
    return _kriging_expressions(model, x, with_std)


def to_casadi(
    model: Exportable,
    with_std: bool = False,
    check_smoothness: bool = True,
    tol: float = SMOOTHNESS_TOL,
    name: str = "kriging",
) -> ca.Function:
    """Export a fitted model as a ``casadi.Function`` built from SX.

    Parameters
    ----------
    model : Kriging, GradientKriging or OutputSelection
        Fitted model with d inputs and m outputs.
    with_std : bool
        Add a second output, the predictive standard deviation (m,) (ordinary Kriging
        outputs only: a ``ValueError`` for a gradient-enhanced one).
    check_smoothness : bool
        Run :func:`check_smoothness` on the exported mean and refuse to export a model
        whose predictions are not smooth to ``tol`` of the output range.
    tol : float
        Smoothness tolerance (fraction of the output range).
    name : str
        Function name.

    Returns
    -------
    casadi.Function
        ``x (d, 1) raw inputs -> mean (m, 1)`` [, ``std (m, 1)``]; input named "x",
        outputs "mean" and "std". Exact derivatives by CasADi AD.

    Raises
    ------
    NotSmoothError
        If the smoothness check fails.
    """
    model._check_fitted()
    x = ca.SX.sym("x", model.n_features_in_)
    means, stds = _output_expressions(model, x, with_std)
    mean = ca.vertcat(*means)
    std = ca.vertcat(*stds) if with_std else None
    if with_std:
        f = ca.Function(name, [x], [mean, std], ["x"], ["mean", "std"])
    else:
        f = ca.Function(name, [x], [mean], ["x"], ["mean"])
    if check_smoothness:
        rep = check_smoothness_fn(model, ca.Function("m", [x], [mean]), tol=tol)
        if not rep.ok:
            worst = int(np.argmax(rep.max_error))
            raise NotSmoothError(
                f"model is not exportable: predictions of output {worst} are not smooth; "
                f"finite differences with step {rep.step:g} (normalized inputs) deviate from "
                f"the exact gradient by {rep.max_error[worst]:.2e} of the output range "
                f"(tolerance {tol:.0e}). The fit is ill-conditioned (cond(R) = "
                f"{model.condition_number_[worst]:.2e}); refit with a lower max_condition "
                f"or a larger nugget."
            )
    return f


def check_smoothness_fn(
    model: Exportable,
    f: ca.Function,
    n_points: int = 32,
    step: float = 1e-6,
    tol: float = SMOOTHNESS_TOL,
    seed: int = 0,
) -> SmoothnessReport:
    """Smoothness check of a CasADi mean function ``f(x) -> (m,)``.

    At ``n_points`` points (half uniform in the box, half within 1e-3 of training
    samples) and one random unit direction each (normalized inputs), compares the
    central difference with step ``h`` to the exact AD directional derivative.
    The truncation error is O(h^3) and negligible; what remains is rounding noise.
    """
    rng = np.random.default_rng(seed)
    d, n = model.n_features_in_, model.X_unit_.shape[0]
    n_near = n_points // 2
    u = np.vstack(
        [
            rng.uniform(0.0, 1.0, size=(n_points - n_near, d)),
            model.X_raw_unit_[rng.integers(0, n, n_near)] + 1e-3 * rng.standard_normal((n_near, d)),
        ]
    )
    v = rng.standard_normal((n_points, d))
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    width = model.raw_width_
    x0 = model.raw_lower_ + u * width
    dx = step * v * width
    fm = f.map(3 * n_points)
    xs = np.vstack([x0 + dx, x0 - dx, x0]).T
    vals = np.asarray(fm(xs)).reshape(model.n_outputs_, 3 * n_points)
    xsym = ca.SX.sym("x", d)
    jac = ca.Function("j", [xsym], [ca.jacobian(f(xsym), xsym)]).map(n_points)
    j = np.asarray(jac(x0.T)).reshape(model.n_outputs_, n_points, d)
    dd = np.einsum("kpd,pd->kp", j, dx)
    fp, fmn = vals[:, :n_points], vals[:, n_points : 2 * n_points]
    err = np.abs(fp - fmn - 2.0 * dd) / 2.0
    y_range = np.where(model.y_range_ > 0.0, model.y_range_, 1.0)
    return SmoothnessReport(
        max_error=err.max(axis=1) / y_range, step=step, n_points=n_points, tol=tol
    )


def check_smoothness(
    model: Exportable,
    n_points: int = 32,
    step: float = 1e-6,
    tol: float = SMOOTHNESS_TOL,
    seed: int = 0,
) -> SmoothnessReport:
    """Smoothness check of the model's exported mean (see :func:`check_smoothness_fn`)."""
    f = to_casadi(model, check_smoothness=False)
    return check_smoothness_fn(model, f, n_points=n_points, step=step, tol=tol, seed=seed)


# ---------------------------------------------------------------------- persistence
