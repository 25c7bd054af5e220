"""Kriging benchmark: surrogate.Kriging vs SMT KRG vs scikit-learn GPR, and its cost in CasADi.

Run::

    python benchmarks/bench_kriging.py [--quick] [--mach-3d] [--json-out FILE]

Data sets (exact sources, evaluated by the project's own readers at run time):

* ``datcom``: the B-737 Digital DATCOM output (Mach 0.2 case), inputs (alpha, delta_e),
  alpha -8..16 deg, delta_e -30..30 deg (``DatcomSource``, PCHIP over the tables);
* ``jsbsim``: the JSBSim 737 evaluated by JSBSim itself (``JSBSimAeroSource``), inputs
  (alpha, delta_e), alpha -8..16 deg, delta_e -0.3..0.3 rad, Mach 0.2;
* ``jsbsim3d`` (``--mach-3d``): the same with Mach free in 0.15..0.30.

For every data set and n in (15, 30, 60) one seeded Latin hypercube (the same for all
methods) is drawn; each output (CL, CD, Cm) is fitted separately by every method:

* ``ours``: ``surrogate.Kriging()`` with its defaults (Gaussian kernel, MLE, nugget
  raised until cond(R) < 1e10);
* ``sklearn-white`` / ``sklearn-fixed``: ``GaussianProcessRegressor`` with
  ``C * RBF(anisotropic) + WhiteKernel`` / ``C * RBF`` and ``alpha=1e-10``;
* ``smt-*``: SMT ``KRG`` (constant trend, squared exponential) with two settings;
* ``ours-gek*`` (DATCOM: the source's exact derivatives, ``DatcomSource.gradient``):
  ``surrogate.GradientKriging`` with the constant trend, the linear trend (universal
  Kriging), or the trend chosen per output by block-LOO; their verdicts compare the
  median over the Latin hypercubes with 0.8 x the best library setting's median, same
  run and samples, and with the library medians of an earlier run
  (``QUOTED_LIBRARY_MEDIAN``).

Measured: fit time per output (median of 3, one BLAS thread), prediction time of 10,000
points, RMSE and max error on a 50 x 50 grid (20^3 in 3-D) in percent of the output range
over that grid, and cond(R) rebuilt from each method's fitted hyperparameters. Then the
CasADi cost of the exported Kriging Function (values, Jacobian, Lagrangian Hessian) over
10,000 points, interpreted and JIT-compiled, against ``casadi.interpolant('bspline')`` on
the DATCOM table's own breakpoints. Results: ``docs/results/benchmarks_kriging.md``.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"  # before numpy is imported: one BLAS thread everywhere

import argparse  # noqa: E402
import io  # noqa: E402
import math  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
import warnings  # noqa: E402
from collections.abc import Callable  # noqa: E402
from contextlib import redirect_stdout  # noqa: E402
from dataclasses import asdict, dataclass  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
from numpy.typing import NDArray  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _results import add_json_out, at_least_one, save, start  # noqa: E402
from kriging_tables import (  # noqa: E402
    ANCHOR_RMSE,
    OUTPUTS,
    Row,
    all_gek_verdicts,
    format_casadi,
    format_spread,
    format_summary,
    format_table,
    verdicts,
)

__all__ = ["DataSet", "Row", "bspline_on_table", "load_datasets", "run_fits", "run_casadi", "main"]

REPO = Path(__file__).resolve().parents[1]
#: The B-737 DATCOM output beside the repository (``--datcom`` names another).
DATCOM_FILE = REPO.parent / "shared" / "data" / "datcom" / "B-737.out"
SAMPLE_SIZES = (15, 30, 60)
N_PREDICT = 10_000
REPEATS = 3
#: Package versions recorded with the figures (besides casadi, numpy, scipy).
PACKAGES = ("jsbsim", "smt", "scikit-learn")


# ----------------------------------------------------------------------------- data sets
@dataclass
class DataSet:
    """An exact source restricted to a box, with its free inputs.

    Attributes
    ----------
    name : str
        Short name ("datcom", "jsbsim", "jsbsim3d").
    lower, upper : ndarray of shape (d,)
        Box of the free inputs (rad, -, rad).
    fn : callable
        ``fn(X) -> (N, 3)`` CL, CD, Cm at rows ``X`` (N, d) of free inputs.
    grid_axes : list of ndarray
        Breakpoints of the source's own table (for the B-spline comparison), or None.
    grad_fn : callable or None
        ``grad_fn(X) -> (N, 3, d)``: exact d(CL, CD, Cm)/d(free inputs) (raw units), for
        the gradient-enhanced method; None where the source has no derivatives.
    """

    name: str
    input_names: tuple[str, ...]
    lower: NDArray
    upper: NDArray
    fn: Callable[[NDArray], NDArray]
    grid_axes: list[NDArray] | None = None
    grad_fn: Callable[[NDArray], NDArray] | None = None

    @property
    def d(self) -> int:
        return self.lower.size

    def grid(self) -> NDArray:
        """Full-factorial error grid: 50 x 50 in 2-D, 20^3 in 3-D, shape (N, d)."""
        m = 50 if self.d == 2 else 20
        axes = [np.linspace(lo, hi, m) for lo, hi in zip(self.lower, self.upper, strict=True)]
        mesh = np.meshgrid(*axes, indexing="ij")
        return np.column_stack([g.ravel() for g in mesh])


def _datcom(path: Path = DATCOM_FILE) -> DataSet | None:
    if not path.is_file():
        return None
    from ocp.aero.sources import DatcomSource

    src = DatcomSource.from_file(path, alpha_range_deg=(-8.0, 16.0))
    mach = src.mach
    lo = np.array([math.radians(-8.0), math.radians(-30.0)])
    hi = np.array([math.radians(16.0), math.radians(30.0)])

    def fn(X: NDArray) -> NDArray:
        full = np.column_stack([X[:, 0], np.full(len(X), mach), X[:, 1]])
        r = src.evaluate(full)
        return np.column_stack([r[k] for k in OUTPUTS])

    def grad_fn(X: NDArray) -> NDArray:
        full = np.column_stack([X[:, 0], np.full(len(X), mach), X[:, 1]])
        g = src.gradient(full)
        return np.stack([g[k][:, [0, 2]] for k in OUTPUTS], axis=1)

    a = np.radians(src.case.alpha_deg)
    dl = np.radians(src.flap.delta_deg)
    axes = [
        a[(a >= lo[0] - 1e-12) & (a <= hi[0] + 1e-12)],
        dl[(dl >= lo[1] - 1e-12) & (dl <= hi[1] + 1e-12)],
    ]
    return DataSet("datcom", ("alpha", "delta_e"), lo, hi, fn, axes, grad_fn)


def _jsbsim(mach_free: bool) -> DataSet:
    from ocp.aero.jsbsim_source import JSBSimAeroSource

    src = JSBSimAeroSource()
    a_lo, a_hi = math.radians(-8.0), math.radians(16.0)

    if mach_free:
        lo, hi = np.array([a_lo, 0.15, -0.3]), np.array([a_hi, 0.30, 0.3])

        def fn(X: NDArray) -> NDArray:
            r = src.evaluate(X)
            return np.column_stack([r[k] for k in OUTPUTS])

        return DataSet("jsbsim3d", ("alpha", "mach", "delta_e"), lo, hi, fn)

    lo, hi = np.array([a_lo, -0.3]), np.array([a_hi, 0.3])

    def fn2(X: NDArray) -> NDArray:
        r = src.evaluate(np.column_stack([X[:, 0], np.full(len(X), 0.2), X[:, 1]]))
        return np.column_stack([r[k] for k in OUTPUTS])

    return DataSet("jsbsim", ("alpha", "delta_e"), lo, hi, fn2)


def load_datasets(
    quick: bool, mach_3d: bool, datcom_only: bool = False, datcom: Path = DATCOM_FILE
) -> list[DataSet]:
    """The data sets to run (DATCOM is skipped, with a note, when its file is absent)."""
    out = []
    dat = _datcom(datcom)
    if dat is None:
        print(f"note: {datcom} not found; DATCOM data set skipped")
    else:
        out.append(dat)
    if not (quick or datcom_only):
        out.append(_jsbsim(False))
        if mach_3d:
            out.append(_jsbsim(True))
    return out


# ----------------------------------------------------------------------------- methods
@dataclass
class Fitted:
    """A fitted single-output model: predictor on unit inputs and cond(R)."""

    predict: Callable[[NDArray], NDArray]
    cond: float
    info: str
    model: object = None


def _sqexp_corr(u: NDArray, inv_len2: NDArray) -> NDArray:
    """exp(-sum_j (u_ij - u_kj)^2 * inv_len2_j), shape (n, n)."""
    diff = u[:, None, :] - u[None, :, :]
    return np.exp(-np.einsum("ikj,j->ik", diff * diff, inv_len2))


def _ours_cond(m, U: NDArray) -> float:  # noqa: ANN001
    """cond(R) rebuilt from a fitted surrogate.Kriging (one output)."""
    ls, lam = m.length_scale_[0], m.nugget_[0]
    s = np.einsum("ikj,j->ik", (U[:, None] - U[None]) ** 2, 1.0 / ls**2)
    return float(np.linalg.cond(m.kernel_.profile(s) + lam * np.eye(len(U))))


def _ours_fitted(m, U: NDArray, tag: str = "") -> Fitted:  # noqa: ANN001
    ls, lam = m.length_scale_[0], m.nugget_[0]
    ls_txt = ",".join(f"{v:.3g}" for v in ls)
    rep = m.fit_report_.outputs[0]
    mle = " (MLE)" if rep.nugget_optimized else ""
    info = f"{tag}{rep.kernel} ls=[{ls_txt}] nugget={lam:.1e}{mle}"
    return Fitted(m.predict, _ours_cond(m, U), info, m)


def fit_ours(U: NDArray, y: NDArray, setting: dict) -> Fitted:
    """surrogate.Kriging on unit inputs (bounds = unit box)."""
    from surrogate import Kriging

    m = Kriging(bounds=[[0.0, 1.0]] * U.shape[1], **setting).fit(U, y)
    return _ours_fitted(m, U)


#: Settings tried by ``ours-loo`` (also benchmarked one by one).
OURS_SETTINGS: dict[str, dict] = {
    "ours": {},
    "ours-nug": {"optimize_nugget": True},
    "ours-m52": {"kernel": "matern52"},
    "ours-m52-nug": {"kernel": "matern52", "optimize_nugget": True},
}


def fit_ours_loo(U: NDArray, y: NDArray, setting: dict) -> Fitted:
    """Fit every setting of OURS_SETTINGS and keep the lowest closed-form LOO RMSE.

    A selection that uses only the training data (no access to the truth on the grid);
    its fit time is the sum of all fits plus the LOO computations.
    """
    from surrogate import Kriging, loo_report

    best, best_loo, best_name = None, np.inf, ""
    for name, st in OURS_SETTINGS.items():
        m = Kriging(bounds=[[0.0, 1.0]] * U.shape[1], **st).fit(U, y)
        loo = float(loo_report(m).rmse_pct[0])
        if loo < best_loo:
            best, best_loo, best_name = m, loo, name
    return _ours_fitted(best, U, f"{best_name} (LOO {best_loo:.3g} %) ")


def fit_sklearn(U: NDArray, y: NDArray, setting: dict) -> Fitted:
    """scikit-learn GaussianProcessRegressor, C*RBF(anisotropic) [+ WhiteKernel]."""
    from sklearn.gaussian_process import GaussianProcessRegressor
    from sklearn.gaussian_process.kernels import RBF, ConstantKernel, WhiteKernel

    d = U.shape[1]
    kern = ConstantKernel(1.0, (1e-3, 1e3)) * RBF([0.3] * d, (1e-3, 1e2))
    if setting["white"]:
        kern = kern + WhiteKernel(1e-8, (1e-12, 1e-2))
    gpr = GaussianProcessRegressor(
        kern,
        alpha=setting["alpha"],
        normalize_y=True,
        n_restarts_optimizer=setting["restarts"],
        random_state=0,
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        gpr.fit(U, y)
    k = gpr.kernel_(gpr.X_train_) + gpr.alpha * np.eye(len(U))  # = C * (R + lambda I)
    p = gpr.kernel_.get_params()
    rbf = p["k1__k2"] if setting["white"] else p["k2"]
    ls = np.atleast_1d(rbf.length_scale)
    noise = p["k2"].noise_level if setting["white"] else 0.0
    info = "ls=[" + ",".join(f"{v:.3g}" for v in ls) + f"] noise={noise:.1e}"
    return Fitted(lambda X: gpr.predict(X), float(np.linalg.cond(k)), info, gpr)


def fit_smt(U: NDArray, y: NDArray, setting: dict) -> Fitted:
    """SMT KRG (constant trend, squared exponential), quiet."""
    from smt.surrogate_models import KRG

    d = U.shape[1]
    sm = KRG(
        theta0=[setting["theta0"]] * d,
        poly="constant",
        corr="squar_exp",
        nugget=setting["nugget"],
        n_start=setting["n_start"],
        hyper_opt=setting["opt"],
        print_global=False,
    )
    sm.set_training_values(U, y)
    if setting.get("eval_noise"):
        sm.options["eval_noise"] = True
        sm.options["noise0"] = [setting["noise0"]]
    with redirect_stdout(io.StringIO()), warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sm.train()
    theta = np.asarray(sm.optimal_theta, float)
    noise = float(np.sum(np.atleast_1d(sm.optimal_noise))) if sm.options["eval_noise"] else 0.0
    r = _sqexp_corr(sm.X_norma, theta) + (sm.options["nugget"] + noise) * np.eye(len(U))
    info = "theta=[" + ",".join(f"{v:.3g}" for v in theta) + "]"

    def predict(X: NDArray) -> NDArray:
        with redirect_stdout(io.StringIO()):
            return sm.predict_values(X).ravel()

    return Fitted(predict, float(np.linalg.cond(r)), info, sm)


def fit_gek(U: NDArray, y: NDArray, setting: dict, dy: NDArray | None = None) -> Fitted:
    """surrogate.GradientKriging on unit inputs, values and gradients ``dy`` (n, d), d y/d u."""
    from surrogate import GradientKriging

    if dy is None:
        raise ValueError("fit_gek needs the gradients dy")
    m = GradientKriging(bounds=[[0.0, 1.0]] * U.shape[1], **setting).fit(U, y, dy)
    ls_txt = ",".join(f"{v:.3g}" for v in m.length_scale_[0])
    info = (
        f"{m.kernels_[0].name} ls=[{ls_txt}] nugget={m.nugget_[0]:.1e} "
        f"(block LOO {m.loo_rmse_pct()[0]:.3g} %)"
    )
    return Fitted(m.predict, float(m.condition_number_[0]), info, m)


fit_gek.needs_gradient = True  # type: ignore[attr-defined]

#: (method label, fitting function, setting)
METHODS: list[tuple[str, Callable[..., Fitted], dict]] = [
    *[(name, fit_ours, st) for name, st in OURS_SETTINGS.items()],
    ("ours-loo", fit_ours_loo, {}),
    ("ours-auto", fit_ours, {"kernel": "auto", "optimize_nugget": "auto"}),
    ("sklearn-white", fit_sklearn, {"white": True, "alpha": 1e-10, "restarts": 3}),
    ("sklearn-fixed", fit_sklearn, {"white": False, "alpha": 1e-10, "restarts": 3}),
    ("smt-tnc", fit_smt, {"theta0": 1e-2, "nugget": 1e-10, "n_start": 10, "opt": "TNC"}),
    (
        "smt-noise",
        fit_smt,
        {
            "theta0": 1e-2,
            "nugget": 1e-10,
            "n_start": 10,
            "opt": "TNC",
            "eval_noise": True,
            "noise0": 1e-6,
        },
    ),
    ("ours-gek", fit_gek, {"kernel": "auto"}),
    ("ours-gek-lin", fit_gek, {"kernel": "auto", "trend": "linear"}),
    ("ours-gek-auto", fit_gek, {"kernel": "auto", "trend": "auto"}),
]


#: The gradient-enhanced methods (they need the source's derivatives).
GRADIENT_METHODS = [m for m, fit, _ in METHODS if getattr(fit, "needs_gradient", False)]


# ----------------------------------------------------------------------------- fits
def _median_time(fn: Callable[[], object], repeats: int) -> tuple[float, object]:
    times, out = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times)), out


def samples(ds: DataSet, n: int, replicate: int = 0) -> NDArray:
    """Seeded Latin hypercube in the unit box (same for every method), shape (n, d).

    The seed is ``1000 + n + 100 * replicate``: replicate 0 is the timed sample.
    """
    from surrogate import latin_hypercube

    return latin_hypercube(n, [[0.0, 1.0]] * ds.d, seed=1000 + n + 100 * replicate)


def run_fits(
    ds: DataSet, sizes: tuple[int, ...], repeats: int = REPEATS, replicates: int = 1
) -> list[Row]:
    """All methods, outputs and sample sizes on one data set.

    Replicate 0 is timed (median of ``repeats`` fits); replicates 1.. are other Latin
    hypercubes fitted once, for the sample-to-sample spread of the errors.
    """
    width = ds.upper - ds.lower
    Xg = ds.grid()
    Ug = (Xg - ds.lower) / width
    Yg = ds.fn(Xg)
    yrange = np.ptp(Yg, axis=0)
    Up = np.random.default_rng(7).uniform(size=(N_PREDICT, ds.d))
    rows = []
    for rep in range(replicates):
        for n in sizes:
            U = samples(ds, n, rep)
            Y = ds.fn(ds.lower + U * width)
            # exact gradients in unit inputs (chain rule: d y / d u = d y / d x * width)
            dU = None if ds.grad_fn is None else ds.grad_fn(ds.lower + U * width) * width
            for label, fit, st in METHODS:
                gek = getattr(fit, "needs_gradient", False)
                if gek and dU is None:
                    continue
                for k, out in enumerate(OUTPUTS):
                    kw = {"dy": dU[:, k, :]} if gek else {}
                    fit_s, fitted = _median_time(
                        lambda f=fit, y=Y[:, k], st=st, U=U, kw=kw: f(U, y, st, **kw),
                        repeats if rep == 0 else 1,
                    )
                    pred_s = _median_time(lambda f=fitted: f.predict(Up), 3)[0]
                    err = np.abs(fitted.predict(Ug) - Yg[:, k]) / yrange[k] * 100.0
                    r = Row(
                        ds.name,
                        n,
                        label,
                        out,
                        fit_s,
                        pred_s,
                        float(np.sqrt(np.mean(err**2))),
                        float(err.max()),
                        fitted.cond,
                        fitted.info,
                        rep,
                    )
                    rows.append(r)
                    if rep == 0:
                        print(
                            f"  {ds.name:8s} n={n:3d} {label:14s} {out:3s} fit {fit_s:7.3f} s"
                            f"  RMSE {r.rmse_pct:8.4f} %  max {r.max_pct:8.3f} %  "
                            f"cond {r.cond:8.1e}",
                            flush=True,
                        )
        if rep:
            print(f"  {ds.name}: replicate {rep} done", flush=True)
    return rows


# ----------------------------------------------------------------------------- CasADi
def _time_call(fn: Callable[[], object], repeats: int = 3) -> float:
    return _median_time(fn, repeats)[0]


def _eval_functions(f, d: int, m: int, jit: dict | None):  # noqa: ANN001, ANN202
    """Value, Jacobian and Lagrangian-Hessian Functions of ``f: x (d) -> y (m)``."""
    import casadi as ca

    opts = {} if jit is None else dict(jit)
    x = ca.MX.sym("x", d)
    lam = ca.MX.sym("lam", m)
    y = f(x)
    fv = ca.Function("f_val", [x], [y], opts)
    fj = ca.Function("f_jac", [x], [ca.jacobian(y, x)], opts)
    fh = ca.Function("f_hess", [x, lam], [ca.hessian(ca.dot(lam, y), x)[0]], opts)
    return fv, fj, fh


def _casadi_costs(label: str, f, d: int, m: int, Xp: NDArray, jit: dict | None) -> dict:  # noqa: ANN001
    lam = np.ones((m, Xp.shape[1]))
    t0 = time.perf_counter()
    fv, fj, fh = _eval_functions(f, d, m, jit)
    mv, mj, mh = (g.map(Xp.shape[1]) for g in (fv, fj, fh))
    mv(Xp), mj(Xp), mh(Xp, lam)  # first calls (also trigger any lazy compilation)
    build_s = time.perf_counter() - t0
    res = {
        "function": label,
        "mode": "jit" if jit else "interpreted",
        "build_s": build_s,
        "value_s": _time_call(lambda: mv(Xp)),
        "jacobian_s": _time_call(lambda: mj(Xp)),
        "hessian_s": _time_call(lambda: mh(Xp, lam)),
    }
    print(
        f"  {label:22s} {res['mode']:11s} build {build_s:7.2f} s  value {res['value_s']:.4f}"
        f"  jac {res['jacobian_s']:.4f}  hess {res['hessian_s']:.4f} s",
        flush=True,
    )
    return res


def bspline_on_table(ds: DataSet):  # noqa: ANN201
    """``casadi.interpolant('bspline')`` through the source at its own table breakpoints.

    Returns the Function ``x (d) -> (CL, CD, Cm)`` and the table points (N, d).
    """
    import casadi as ca

    axes = ds.grid_axes
    mesh = np.meshgrid(*axes, indexing="ij")
    pts = np.column_stack([g.ravel() for g in mesh])
    vals = ds.fn(pts).reshape(*[a.size for a in axes], 3)
    # CasADi layout: first grid dimension fastest, the output index fastest of all
    flat = vals.transpose(*reversed(range(ds.d)), ds.d).ravel()
    return ca.interpolant("bspline_table", "bspline", [list(a) for a in axes], flat), pts


def run_casadi(ds: DataSet, sizes: tuple[int, ...], jit: bool = True) -> tuple[list[dict], dict]:
    """CasADi evaluation cost of the exported Kriging vs a B-spline on the table grid.

    One Kriging Function with the three outputs per n (Gaussian kernel, the default), plus
    the Matern-5/2 kernel at the largest n; f.map(10000) of the value, the Jacobian
    (3 x d) and the Hessian of ``lam^T y`` (d x d, what IPOPT's Lagrangian Hessian needs).
    """
    from surrogate import Kriging, to_casadi

    width = ds.upper - ds.lower
    Xp = (ds.lower + np.random.default_rng(7).uniform(size=(N_PREDICT, ds.d)) * width).T
    jit_opts = {"jit": True, "compiler": "shell", "jit_options": {"flags": ["-O2"]}}
    modes = [None, jit_opts] if jit else [None]
    out = []
    cases = [(n, "gaussian") for n in sizes] + [(max(sizes), "matern52")]
    for n, kern in cases:
        U = samples(ds, n)
        X = ds.lower + U * width
        model = Kriging(kernel=kern, bounds=np.column_stack([ds.lower, ds.upper]))
        f = to_casadi(model.fit(X, ds.fn(X)))
        for mode in modes:
            label = f"kriging {kern[:3]} n={n}"
            out.append(_casadi_costs(label, f, ds.d, 3, Xp, mode) | {"n": n, "kernel": kern})
    extra: dict = {}
    if ds.grid_axes is not None:
        spl, pts = bspline_on_table(ds)
        axes = ds.grid_axes
        for mode in modes:
            out.append(
                _casadi_costs(
                    f"bspline {'x'.join(str(a.size) for a in axes)} grid", spl, ds.d, 3, Xp, mode
                )
                | {"n": int(pts.shape[0])}
            )
        Xg = ds.grid()
        Yg = ds.fn(Xg)
        err = np.abs(np.asarray(spl(Xg.T)).T - Yg) / np.ptp(Yg, axis=0) * 100.0
        extra = {
            "bspline_grid_points": int(pts.shape[0]),
            "bspline_rmse_pct": dict(
                zip(OUTPUTS, np.sqrt(np.mean(err**2, 0)).tolist(), strict=True)
            ),
            "bspline_max_pct": dict(zip(OUTPUTS, err.max(0).tolist(), strict=True)),
        }
    return out, extra


# ----------------------------------------------------------------------------- main
def parser() -> argparse.ArgumentParser:
    """The command line of the benchmark."""
    p = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    p.add_argument("--quick", action="store_true", help="DATCOM only, n = 15, 30 (smoke test)")
    p.add_argument("--mach-3d", action="store_true", help="also the JSBSim 3-D case (Mach free)")
    p.add_argument("--no-jit", action="store_true", help="skip the JIT-compiled CasADi runs")
    p.add_argument("--datcom-only", action="store_true", help="the DATCOM data set only")
    p.add_argument(
        "--replicates",
        type=at_least_one,
        default=None,
        help="Latin hypercubes per n for the error spread (default 5, quick 1)",
    )
    p.add_argument(
        "--datcom",
        type=Path,
        default=None,
        help=f"the B-737 DATCOM output (default {DATCOM_FILE}, skipped when absent)",
    )
    add_json_out(p)
    return p


def main(argv: list[str] | None = None) -> int:
    """Command-line entry point."""
    p = parser()
    a = p.parse_args(argv)
    if a.datcom is not None and not a.datcom.is_file():
        p.error(f"--datcom {a.datcom}: no such file")
    from threadpoolctl import threadpool_limits

    prov = start(PACKAGES, None if argv is None else ["benchmarks/bench_kriging.py", *argv])
    sizes = (15, 30) if a.quick else SAMPLE_SIZES
    t_start = time.perf_counter()
    rows: list[Row] = []
    cas: list[dict] = []
    extra: dict = {}
    json_out = None if a.json_out is None else a.json_out.resolve()
    cwd = Path.cwd()
    with threadpool_limits(limits=1), tempfile.TemporaryDirectory() as tmp:
        os.chdir(tmp)  # CasADi JIT writes its temporary sources to the working directory
        datcom = DATCOM_FILE if a.datcom is None else a.datcom.resolve()
        datasets = load_datasets(a.quick, a.mach_3d, a.datcom_only, datcom)
        for ds in datasets:
            print(f"fits on {ds.name} ({', '.join(ds.input_names)}):", flush=True)
            reps = a.replicates if a.replicates is not None else (1 if a.quick else 5)
            t_ds = time.perf_counter()
            rows += run_fits(ds, sizes, replicates=reps)
            print(f"  {ds.name}: {time.perf_counter() - t_ds:.1f} s", flush=True)
        dat = [ds for ds in datasets if ds.name == "datcom"]
        if dat:
            print("CasADi evaluation cost, 10,000 points (DATCOM models):", flush=True)
            cas, extra = run_casadi(dat[0], sizes, jit=not a.no_jit and not a.quick)
        os.chdir(cwd)
    print("\nAll fits (fit_s, pred10k_s: median of 3 per output; grid errors in % of range):")
    print(format_table(rows))
    print("\nSummary (best setting per library):")
    print(format_summary(rows))
    print()
    print(format_spread(rows))
    print("\nTargets:")
    for line in verdicts(rows) + all_gek_verdicts(rows, GRADIENT_METHODS):
        print("  " + line)
    if cas:
        print("\nCasADi evaluation of 10,000 points (f.map(10000)); Hessian = d2(lam^T y)/dx2:")
        print(format_casadi(cas, extra))
    total = time.perf_counter() - t_start
    print(f"\ntotal wall time {total:.1f} s")
    figures = {
        "total_s": total,
        "anchors_rmse_pct": ANCHOR_RMSE,
        "methods": {m: s for m, _, s in METHODS},
        "gradient_methods": GRADIENT_METHODS,
        "fits": [asdict(r) for r in rows],
        "casadi": cas,
        "bspline": extra,
        "verdicts": verdicts(rows) + all_gek_verdicts(rows, GRADIENT_METHODS),
    }
    save(json_out, "bench_kriging", prov, figures)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
