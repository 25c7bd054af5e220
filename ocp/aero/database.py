"""The Kriging aerodynamic database: exact source -> samples -> Kriging -> CasADi -> aircraft.

Data flow (``docs/aero_database.md``)::

    exact source (JSBSim, DATCOM, CSV, callable)
      -> Latin hypercube of n_initial points over the source's box (free coordinates)
      -> ordinary Kriging of CL, CD, Cm (surrogate.Kriging, one model per output)
      -> adaptive infill (surrogate.AdaptiveSampler, "accuracy" criterion) until the LOO
         RMSE of every output is below target_loo_pct % of its range or n_max samples
      -> AeroDatabase (samples, hyperparameters, CV figures) saved to a user cache file
      -> casadi.Function of the Kriging means (exact derivatives by AD)
      -> KrigingAero, the aircraft's symbolic aerodynamics (database_aircraft)

Coordinates of the box with ``lower == upper`` (a DATCOM case has one Mach) are fixed:
the models are fitted on the free coordinates only, the exported function still takes
``(alpha, mach, delta_e)`` and ignores the fixed ones.

The cache (never in the repository: the JSBSim 737 data is GPL) is
``$LANDING_OPT_CACHE/aero/<key>.npz``, or ``$XDG_CACHE_HOME/landing-opt/aero/<key>.npz``
(default ``~/.cache``), the key being a hash of the source, its data fingerprint, the
box, the build settings and :data:`FORMAT_VERSION`.

Validation against the exact source (:class:`ErrorMap`, :func:`error_map`,
:func:`validate_database`) lives in :mod:`ocp.aero.database_validation`, the figures
(:func:`plot_database_loo`, :func:`plot_error_map`, :func:`plot_coefficient_curves`) in
:mod:`ocp.aero.database_plots`; both are re-exported here and imported on first access
(they import this module, so importing them eagerly would be a cycle).
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import tempfile
import time
import warnings
from collections.abc import Callable, Mapping
from dataclasses import asdict, dataclass, field, fields, is_dataclass, replace
from importlib import import_module
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import casadi as ca
import numpy as np

from ocp.aero.base import COEFFICIENTS, AeroBox
from ocp.model.aircraft import Aircraft
from surrogate import AdaptiveSampler, Kriging, RoundRecord, load_model, save_model
from surrogate import to_casadi as _to_casadi

if TYPE_CHECKING:  # at run time: imported on first access (module __getattr__ below)
    from ocp.aero.plots import plot_coefficient_curves, plot_database_loo, plot_error_map
    from ocp.aero.validation import ErrorMap, error_map, validate_database

__all__ = [
    "FORMAT_VERSION",
    "CACHE_ENV",
    "SOURCE_DECIMALS",
    "DatabaseSettings",
    "AeroDatabase",
    "KrigingAero",
    "JSBSimGroundEffect",
    "ErrorMap",
    "build_database",
    "get_database",
    "cache_dir",
    "cache_key",
    "source_fingerprint",
    "database_path",
    "make_source",
    "DATCOM_ALPHA_RANGE_DEG",
    "DATCOM_DELTA_RANGE_DEG",
    "database_aircraft",
    "validate_database",
    "error_map",
    "plot_database_loo",
    "plot_error_map",
    "plot_coefficient_curves",
]

#: Version of the database file format and build recipe (part of the cache key).
FORMAT_VERSION = 1
#: Environment variable overriding the cache root (the database goes to ``<root>/aero``).
CACHE_ENV = "LANDING_OPT_CACHE"

#: Source values are rounded to this many decimals (1e-10 absolute) before fitting.
SOURCE_DECIMALS = 10

_Progress = Callable[[RoundRecord], None]


# ----------------------------------------------------------------------------------------
# settings, fingerprints, cache location
# ----------------------------------------------------------------------------------------


@dataclass(frozen=True)
class DatabaseSettings:
    """Build settings of a database (all part of the cache key).

    Attributes
    ----------
    n_initial : int
        Latin-hypercube size (>= 2, and >= number of free coordinates + 1).
    n_max : int
        Sample budget (>= n_initial).
    k_per_round : int
        Infill points per round (>= 1).
    target_loo_pct : float
        Stop when every output's LOO RMSE is <= this percent of its range (> 0).
    seed : int
        Seed of the design, the candidates and the fits.
    kernel : {"auto", "gaussian", "matern52"}
        Correlation kernel; ``"auto"`` (default): per output, Gaussian or Matern-5/2,
        whichever has the lower closed-form LOO RMSE (chosen again in every adaptive
        round; the nugget stays the interpolating floor). On the JSBSim 737 (60 samples,
        seeds 0-3, 50 x 50 grid) it gives grid RMSE CL 0.09-0.12 %, CD 0.85-0.96 %,
        Cm 0.08-0.12 %, against CL 0.24-0.44 %, CD 0.97-3.0 %, Cm 0.12-0.15 % with
        "gaussian" (most outputs end with Matern-5/2).
    """

    n_initial: int = 30
    n_max: int = 60
    k_per_round: int = 5
    target_loo_pct: float = 0.5
    seed: int = 0
    kernel: Literal["gaussian", "matern52", "auto"] = "auto"

    def __post_init__(self) -> None:
        for name, lo in (("n_initial", 2), ("k_per_round", 1), ("seed", 0)):
            v = getattr(self, name)
            if isinstance(v, bool) or int(v) != v or v < lo:
                raise ValueError(f"{name}={v!r}: must be an integer >= {lo}")
        if int(self.n_max) != self.n_max or self.n_max < self.n_initial:
            raise ValueError(f"n_max={self.n_max!r}: must be an integer >= n_initial="
                             f"{self.n_initial}")
        if not (math.isfinite(self.target_loo_pct) and self.target_loo_pct > 0.0):
            raise ValueError(f"target_loo_pct={self.target_loo_pct!r}: must be > 0 (percent)")
        if self.kernel not in ("gaussian", "matern52", "auto"):
            raise ValueError(f"kernel={self.kernel!r}: allowed 'gaussian', 'matern52' or "
                             "'auto' (per output by LOO, see surrogate.Kriging)")


def _update(h: Any, obj: Any) -> None:
    """Feed a deterministic serialization of ``obj`` to the hash ``h``."""
    if obj is None or isinstance(obj, bool | int | str):
        h.update(repr(obj).encode())
    elif isinstance(obj, float):
        h.update(float(obj).hex().encode())
    elif isinstance(obj, bytes):
        h.update(obj)
    elif isinstance(obj, np.ndarray):
        a = np.ascontiguousarray(obj)
        h.update(f"{a.dtype}{a.shape}".encode())
        h.update(a.tobytes())
    elif isinstance(obj, np.generic):
        _update(h, obj.item())
    elif isinstance(obj, Mapping):
        for k in sorted(obj, key=str):
            _update(h, str(k))
            _update(h, obj[k])
    elif isinstance(obj, list | tuple):
        h.update(b"(")
        for v in obj:
            _update(h, v)
        h.update(b")")
    elif is_dataclass(obj):
        h.update(type(obj).__name__.encode())
        for f in fields(obj):
            _update(h, f.name)
            _update(h, getattr(obj, f.name))
    else:
        raise TypeError(f"cannot fingerprint {type(obj).__name__}")


def _sha256_file(path: str | Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def source_fingerprint(source: Any) -> str:
    """A hash of the data behind an exact source (changes when its data change).

    * ``source.fingerprint()`` (or a string attribute ``fingerprint``) when defined;
    * :class:`~ocp.aero.jsbsim_source.JSBSimAeroSource`: sha256 of the aircraft XML,
      the JSBSim version and the evaluation height;
    * :class:`~ocp.aero.sources.DatcomSource`: the parsed static, flap and dynamic pages;
    * :class:`~ocp.aero.sources.TableSource`: the interpolated table;
    * :class:`~ocp.aero.sources.CallableSource`: the function's name and byte code
      (not the values it captures: pass ``fingerprint=`` to :func:`get_database`).

    Every fingerprint also covers the name, the box and the dynamic derivatives.
    """
    h = hashlib.sha256()
    fp = getattr(source, "fingerprint", None)
    if callable(fp):
        fp = fp()
    _update(h, [type(source).__name__, str(source.name), _box_list(source.box),
                _dynamic(source)])
    if isinstance(fp, str):
        _update(h, fp)
        return h.hexdigest()
    kind = type(source).__name__
    if kind == "JSBSimAeroSource":
        import jsbsim

        root = source.root if source.root is not None else jsbsim.get_default_root_dir()
        xml = Path(root) / "aircraft" / source.aircraft / f"{source.aircraft}.xml"
        _update(h, [jsbsim.__version__, _sha256_file(xml), float(source.h_agl_m)])
    elif kind == "DatcomSource":
        _update(h, [source.case, source.flap, source.dynamic_page])
    elif kind == "TableSource":
        it = source._interp
        if hasattr(it, "grid"):
            _update(h, [tuple(np.asarray(g) for g in it.grid), np.asarray(it.values),
                        str(it.method)])
        elif hasattr(it, "points"):
            _update(h, [np.asarray(it.points), np.asarray(it.values)])
    elif kind == "CallableSource":
        fn = source.fn
        code = getattr(fn, "__code__", None)
        _update(h, [getattr(fn, "__module__", "") or "", getattr(fn, "__qualname__", ""),
                    code.co_code if code is not None else b"",
                    repr(code.co_consts) if code is not None else ""])
    return h.hexdigest()


def _box_list(box: AeroBox) -> list[list[float]]:
    return [[float(v) for v in getattr(box, k)] for k in ("alpha", "mach", "delta_e")]


def _dynamic(source: Any) -> dict[str, float]:
    d = dict(source.dynamic_derivatives())
    return {k: float(d.get(k, 0.0)) for k in ("CLq", "Cmq", "CLadot", "Cmadot")}


def cache_dir() -> Path:
    """Folder of the database cache: ``$LANDING_OPT_CACHE/aero`` or the user cache."""
    root = os.environ.get(CACHE_ENV)
    if root:
        return Path(root).expanduser() / "aero"
    xdg = os.environ.get("XDG_CACHE_HOME")
    base = Path(xdg).expanduser() if xdg else Path.home() / ".cache"
    return base / "landing-opt" / "aero"


def database_path(key: str, directory: str | Path | None = None) -> Path:
    """Cache file of the database with ``key``: ``<directory or cache_dir()>/<key>.npz``."""
    return (Path(directory) if directory is not None else cache_dir()) / f"{key}.npz"


def cache_key(source: Any, settings: DatabaseSettings, box: AeroBox | None = None,
              fingerprint: str | None = None) -> str:
    """Hex key (24 characters) of a database: source, fingerprint, box, settings, format."""
    h = hashlib.sha256()
    _update(h, {
        "format": FORMAT_VERSION,
        "source": str(source.name),
        "fingerprint": fingerprint if fingerprint is not None else source_fingerprint(source),
        "box": _box_list(source.box if box is None else box),
        "settings": asdict(settings),
    })
    return h.hexdigest()[:24]


# ----------------------------------------------------------------------------------------
# the symbolic aerodynamics
# ----------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class JSBSimGroundEffect:
    """Ground-effect increments of a symbolic JSBSim model, added to the database.

    ``dC(alpha, mach, delta_e, h_agl) = C_model(h_agl) - C_model(out of ground effect)``
    at zero rates, for C in (CL, CD, Cm about the CG).  For the 737 this is
    ``dCL = (kCLge - 1) CL_wing``, ``dCD = k_i (kCDge CL_ge^2 - CL^2)`` and the CG transfer
    of these forces, taken from the symbolic model (the database itself is out of ground
    effect); zero above ``h/b`` of about 1.1 (32 m for the 737).
    """

    model: Any  # ocp.jsbsim_737.JSBSimAero

    def __call__(self, alpha: Any, mach: Any, delta_e: Any, h_agl: Any) -> tuple[Any, Any, Any]:
        """Increments (dCL, dCD, dCm); zeros when ``h_agl`` is None."""
        if h_agl is None:
            return 0.0, 0.0, 0.0
        ge = self.model(alpha, mach, delta_e, 0.0, 0.0, h_agl)
        oge = self.model(alpha, mach, delta_e, 0.0, 0.0, None)
        return tuple(a - b for a, b in zip(ge, oge, strict=True))


@dataclass(frozen=True, eq=False)
class KrigingAero:
    """Aerodynamics from a Kriging database (an :class:`ocp.aircraft.AeroModel`).

    ``CL = CL_K + CLq q_hat``, ``CD = CD_K``, ``Cm = Cm_K + Cmq q_hat + Cmadot alpha_dot_hat``
    (+ ground-effect increments), with ``C_K`` the Kriging means of the static source
    coefficients (Cm about the source's CG).  ``CLadot`` is dropped: the dynamics need
    CL and CD independent of ``alpha_dot_hat`` (an explicit ODE); for the JSBSim 737 it
    is 0 anyway; for the DATCOM 737 (CLadot = 2.0 per rad, cbar 4.36 m) the neglected
    lift at 70 m/s is ``0.062 alpha_dot`` (rad/s), 6e-3 at 0.1 rad/s.

    Works on floats, NumPy arrays (broadcast) and CasADi SX/MX: symbols call the
    exported :attr:`function` (inlined for SX, a call node for MX), numbers evaluate
    it.  Picklable: the CasADi Function is rebuilt lazily from the Kriging model.

    Parameters
    ----------
    model : surrogate.Kriging
        Fitted on the free coordinates of ``(alpha, mach, delta_e)``, outputs (CL, CD, Cm).
    free : tuple of 3 bool
        Which of (alpha, mach, delta_e) the model takes.
    CLq, Cmq, Cmadot : float
        Dynamic derivatives per unit ``q_hat`` / ``alpha_dot_hat``.
    ground_effect : callable or None
        ``(alpha, mach, delta_e, h_agl) -> (dCL, dCD, dCm)`` (e.g. :class:`JSBSimGroundEffect`);
        None: out of ground effect at every height.
    name : str
        Name of the exported function.
    """

    model: Kriging
    free: tuple[bool, bool, bool]
    CLq: float = 0.0
    Cmq: float = 0.0
    Cmadot: float = 0.0
    ground_effect: Any = None
    name: str = "aero_db"
    _fn: Any = field(default=None, init=False, repr=False)

    def __getstate__(self) -> dict:
        state = dict(self.__dict__)
        state.pop("_fn", None)  # casadi Functions are rebuilt after unpickling
        return state

    @property
    def function(self) -> ca.Function:
        """``casadi.Function(alpha, mach, delta_e) -> (CL, CD, Cm)`` of the Kriging means."""
        fn = self.__dict__.get("_fn")
        if fn is None:
            k = _to_casadi(self.model, check_smoothness=False)
            x = [ca.SX.sym(n) for n in ("alpha", "mach", "delta_e")]
            y = k(ca.vertcat(*[xi for xi, f in zip(x, self.free, strict=True) if f]))
            fn = ca.Function(self.name, x, [y[0], y[1], y[2]],
                             ["alpha", "mach", "delta_e"], list(COEFFICIENTS))
            object.__setattr__(self, "_fn", fn)
        return fn

    def static(self, alpha: Any, mach: Any, delta_e: Any) -> tuple[Any, Any, Any]:
        """Kriging means (CL, CD, Cm) at zero rates, out of ground effect."""
        if any(isinstance(v, ca.SX | ca.MX | ca.DM) for v in (alpha, mach, delta_e)):
            return tuple(self.function(alpha, mach, delta_e))
        a, m, d = np.broadcast_arrays(*(np.asarray(v, dtype=float)
                                        for v in (alpha, mach, delta_e)))
        shape = a.shape
        n = max(a.size, 1)
        fm = self.function if n == 1 else self.function.map(n)
        out = fm(a.reshape(1, -1), m.reshape(1, -1), d.reshape(1, -1))
        res = [np.asarray(o, dtype=float).reshape(shape) for o in out]
        if shape == ():
            return tuple(float(r) for r in res)
        return tuple(res)

    def __call__(self, alpha: Any, mach: Any, delta_e: Any, q_hat: Any, alpha_dot_hat: Any,
                 h_agl: Any = None) -> tuple[Any, Any, Any]:
        """``(CL, CD, Cm)``, Cm about the CG; ``h_agl=None``: out of ground effect."""
        CL, CD, Cm = self.static(alpha, mach, delta_e)
        CL = CL + self.CLq * q_hat
        Cm = Cm + self.Cmq * q_hat + self.Cmadot * alpha_dot_hat
        if self.ground_effect is not None and h_agl is not None:
            dCL, dCD, dCm = self.ground_effect(alpha, mach, delta_e, h_agl)
            CL, CD, Cm = CL + dCL, CD + dCD, Cm + dCm
        return CL, CD, Cm

    def dynamic_derivatives(self) -> dict[str, float]:
        """``CLq``, ``Cmq``, ``CLadot`` (always 0 here, dropped), ``Cmadot``."""
        return {"CLq": self.CLq, "Cmq": self.Cmq, "CLadot": 0.0, "Cmadot": self.Cmadot}


# ----------------------------------------------------------------------------------------
# the database
# ----------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class AeroDatabase:
    """A built aerodynamic database.

    Attributes
    ----------
    source_name, source_description : str
        The exact source.
    fingerprint : str
        :func:`source_fingerprint` of the source (or the one given at build time).
    box : AeroBox
        Sampled box (rad, -, rad).
    X : ndarray of shape (n, 3)
        Samples (alpha rad, mach, delta_e rad).
    Y : ndarray of shape (n, 3)
        Exact (CL, CD, Cm about the CG) at the samples.
    model : surrogate.Kriging
        Fitted on the free columns of X (see ``free``); outputs CL, CD, Cm.
    dynamic : dict
        Source's dynamic derivatives ``CLq, Cmq, CLadot, Cmadot`` (per unit rate hat).
    rounds : tuple of surrogate.RoundRecord
        The adaptive loop, round 0 = initial design.
    stop_reason : str
        ``"target"``, ``"budget"`` or ``"no_candidates"``.
    loo_rmse_pct, loo_max_pct : tuple of 3 float
        Final LOO RMSE and max abs error, percent of the sample range of each output.
    condition_number, nugget : tuple of 3 float
        cond(R) and nugget of each output's model.
    build_time_s : float
        Wall time of the build (source calls included), s.
    settings : DatabaseSettings
    key : str
        Cache key ("" when built outside the cache).
    """

    source_name: str
    source_description: str
    fingerprint: str
    box: AeroBox
    X: np.ndarray
    Y: np.ndarray
    model: Kriging
    dynamic: dict[str, float]
    rounds: tuple[RoundRecord, ...]
    stop_reason: str
    loo_rmse_pct: tuple[float, float, float]
    loo_max_pct: tuple[float, float, float]
    condition_number: tuple[float, float, float]
    nugget: tuple[float, float, float]
    build_time_s: float
    settings: DatabaseSettings
    key: str = ""

    @property
    def free(self) -> tuple[bool, bool, bool]:
        """Which of (alpha, mach, delta_e) vary in the box."""
        return tuple(bool(v) for v in self.box.free)

    @property
    def n_samples(self) -> int:
        """Number of samples."""
        return int(self.X.shape[0])

    def predict(self, X: np.ndarray, return_std: bool = False):
        """Kriging mean (and std) at rows of ``X`` (N, 3); arrays of shape (N, 3)."""
        X = np.atleast_2d(np.asarray(X, dtype=float))
        if X.ndim != 2 or X.shape[1] != 3:
            raise ValueError(f"X must have shape (N, 3) = (alpha, mach, delta_e); got {X.shape}")
        return self.model.predict(X[:, np.asarray(self.free)], return_std=return_std)

    def aero(self, ground_effect: Any = None) -> KrigingAero:
        """The :class:`KrigingAero` of this database (CLadot dropped, see there)."""
        return KrigingAero(self.model, self.free, CLq=self.dynamic.get("CLq", 0.0),
                           Cmq=self.dynamic.get("Cmq", 0.0),
                           Cmadot=self.dynamic.get("Cmadot", 0.0), ground_effect=ground_effect)

    def summary(self) -> str:
        """A few lines: source, samples, CV figures."""
        lines = [f"aero database of {self.source_name}: {self.n_samples} samples, "
                 f"{len(self.rounds)} rounds ({self.stop_reason}), built in "
                 f"{self.build_time_s:.1f} s"]
        for i, c in enumerate(COEFFICIENTS):
            lines.append(f"  {c}: LOO RMSE {self.loo_rmse_pct[i]:.3g} %, max "
                         f"{self.loo_max_pct[i]:.3g} % of range, cond(R) "
                         f"{self.condition_number[i]:.2e}, nugget {self.nugget[i]:.1e}")
        return "\n".join(lines)

    # ------------------------------------------------------------------ persistence
    def _meta(self) -> dict:
        return {
            "format_version": FORMAT_VERSION,
            "source_name": self.source_name,
            "source_description": self.source_description,
            "fingerprint": self.fingerprint,
            "box": _box_list(self.box),
            "dynamic": self.dynamic,
            "rounds": [asdict(r) for r in self.rounds],
            "stop_reason": self.stop_reason,
            "loo_rmse_pct": list(self.loo_rmse_pct),
            "loo_max_pct": list(self.loo_max_pct),
            "condition_number": list(self.condition_number),
            "nugget": list(self.nugget),
            "build_time_s": self.build_time_s,
            "settings": asdict(self.settings),
            "key": self.key,
        }

    def save(self, path: str | Path) -> Path:
        """Write ``path`` (``.npz``: samples, Kriging model, JSON metadata), atomically."""
        p = Path(path)
        if p.suffix != ".npz":
            p = p.with_suffix(".npz")
        p.parent.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryDirectory() as tmp:
            model_bytes = save_model(self.model, Path(tmp) / "kriging.npz").read_bytes()
        fd, tmp_name = tempfile.mkstemp(prefix=p.stem + ".", suffix=".tmp", dir=p.parent)
        try:
            with os.fdopen(fd, "wb") as fh:
                np.savez(fh, X=self.X, Y=self.Y, meta=np.array(json.dumps(self._meta())),
                         kriging=np.frombuffer(model_bytes, dtype=np.uint8))
            os.replace(tmp_name, p)
        except BaseException:
            Path(tmp_name).unlink(missing_ok=True)
            raise
        return p

    @classmethod
    def load(cls, path: str | Path) -> AeroDatabase:
        """Read a file written by :meth:`save` (predictions identical).

        Raises
        ------
        ValueError
            Not a database file, or another :data:`FORMAT_VERSION`.
        """
        p = Path(path)
        try:
            with np.load(p, allow_pickle=False) as data:
                meta = json.loads(str(data["meta"]))
                X, Y = np.array(data["X"]), np.array(data["Y"])
                model_bytes = data["kriging"].tobytes()
        except (KeyError, OSError, ValueError, json.JSONDecodeError) as exc:
            raise ValueError(f"{p}: not an aero database file ({exc})") from None
        if meta.get("format_version") != FORMAT_VERSION:
            raise ValueError(f"{p}: database format {meta.get('format_version')!r}, "
                             f"this landing-opt reads format {FORMAT_VERSION}")
        with tempfile.TemporaryDirectory() as tmp:
            mp = Path(tmp) / "kriging.npz"
            mp.write_bytes(model_bytes)
            model = load_model(mp)
        return cls(
            source_name=meta["source_name"],
            source_description=meta["source_description"],
            fingerprint=meta["fingerprint"],
            box=AeroBox(*(tuple(v) for v in meta["box"])),
            X=X, Y=Y, model=model,
            dynamic={k: float(v) for k, v in meta["dynamic"].items()},
            rounds=tuple(RoundRecord(**{k: tuple(v) if isinstance(v, list) else v
                                        for k, v in r.items()}) for r in meta["rounds"]),
            stop_reason=meta["stop_reason"],
            loo_rmse_pct=tuple(meta["loo_rmse_pct"]),
            loo_max_pct=tuple(meta["loo_max_pct"]),
            condition_number=tuple(meta["condition_number"]),
            nugget=tuple(meta["nugget"]),
            build_time_s=float(meta["build_time_s"]),
            settings=DatabaseSettings(**meta["settings"]),
            key=meta["key"],
        )


def _describe(source: Any) -> str:
    kind = type(source).__name__
    if kind == "JSBSimAeroSource":
        return (f"JSBSim aircraft {source.aircraft!r} evaluated by JSBSim at h_agl = "
                f"{source.h_agl_m:.1f} m (out of ground effect)")
    if kind == "DatcomSource":
        return f"Digital DATCOM case Mach {source.mach:g}, PCHIP of the printed tables"
    return f"{kind} {source.name}"


def _check_box(box: AeroBox, outer: AeroBox, name: str) -> None:
    if not isinstance(box, AeroBox):
        raise ValueError(f"box must be an AeroBox, got {type(box).__name__}")
    lo_ok = box.lower >= outer.lower - 1e-12
    hi_ok = box.upper <= outer.upper + 1e-12
    if not (np.all(lo_ok) and np.all(hi_ok)):
        raise ValueError(f"box {_box_list(box)} is not inside the box of {name} "
                         f"{_box_list(outer)} (rad, -, rad)")


def build_database(
    source: Any,
    n_initial: int = 30,
    n_max: int = 60,
    k_per_round: int = 5,
    target_loo_pct: float = 0.5,
    seed: int = 0,
    kernel: Literal["gaussian", "matern52", "auto"] = "auto",
    progress: _Progress | None = None,
    box: AeroBox | None = None,
    fingerprint: str | None = None,
) -> AeroDatabase:
    """Sample an exact source adaptively and fit the Kriging database.

    Parameters
    ----------
    source : AeroSource
        Exact source (``evaluate``, ``box``, ``name``, ``dynamic_derivatives``).
    n_initial, n_max, k_per_round, target_loo_pct, seed, kernel
        See :class:`DatabaseSettings`.
    progress : callable or None
        Called with each :class:`surrogate.RoundRecord` (e.g. to advance a tqdm bar).
    box : AeroBox or None
        Sub-box of ``source.box`` to sample (default the whole box).
    fingerprint : str or None
        Stored with the database; default :func:`source_fingerprint`.

    Returns
    -------
    AeroDatabase

    Raises
    ------
    ValueError
        Bad settings, a box outside the source's, no free coordinate.
    surrogate.NotSmoothError
        The fitted model cannot be exported smoothly (ill-conditioned).
    """
    settings = DatabaseSettings(n_initial, n_max, k_per_round, target_loo_pct, seed, kernel)
    return _build(source, settings, box=box, fingerprint=fingerprint, progress=progress)


def _build(source: Any, settings: DatabaseSettings, *, box: AeroBox | None,
           fingerprint: str | None, progress: _Progress | None) -> AeroDatabase:
    """:func:`build_database` from validated ``settings`` (shared with :func:`get_database`)."""
    box = source.box if box is None else box
    _check_box(box, source.box, str(source.name))
    free = box.free
    if not free.any():
        raise ValueError(f"box {_box_list(box)} has no free coordinate: nothing to fit")
    lower, upper = box.lower, box.upper
    if settings.n_initial < int(free.sum()) + 1:
        raise ValueError(f"n_initial={settings.n_initial}: need >= {int(free.sum()) + 1} "
                         f"samples for {int(free.sum())} free coordinates")
    t0 = time.perf_counter()

    def full(Xf: np.ndarray) -> np.ndarray:
        X = np.tile(lower, (Xf.shape[0], 1))
        X[:, free] = Xf
        return np.clip(X, lower, upper)

    def evaluate(Xf: np.ndarray) -> np.ndarray:
        out = source.evaluate(full(np.atleast_2d(Xf)))
        Y = np.column_stack([np.asarray(out[c], dtype=float) for c in COEFFICIENTS])
        # JSBSim's results depend on its previous state at the 1e-15 level; the adaptive
        # design amplifies such noise (different fits -> different infill points), so
        # values are rounded to SOURCE_DECIMALS to make builds reproducible.
        return np.round(Y, SOURCE_DECIMALS)

    sampler = AdaptiveSampler(
        evaluate, np.column_stack([lower[free], upper[free]]),
        n_initial=settings.n_initial, batch_size=settings.k_per_round,
        max_samples=settings.n_max, target_loo_pct=settings.target_loo_pct,
        criterion="accuracy", kernel=settings.kernel, seed=settings.seed,
    )
    res = sampler.run(progress=progress)
    _to_casadi(res.model, check_smoothness=True)  # refuse a non-smooth model now
    last = res.rounds[-1]
    m = res.model
    return AeroDatabase(
        source_name=str(source.name),
        source_description=_describe(source),
        fingerprint=fingerprint if fingerprint is not None else source_fingerprint(source),
        box=box,
        X=full(res.X),
        Y=np.asarray(res.Y, dtype=float),
        model=m,
        dynamic=_dynamic(source),
        rounds=tuple(res.rounds),
        stop_reason=res.stop_reason,
        loo_rmse_pct=tuple(float(v) for v in last.loo_rmse_pct),
        loo_max_pct=tuple(float(v) for v in last.loo_max_pct),
        condition_number=tuple(float(v) for v in m.condition_number_),
        nugget=tuple(float(v) for v in m.nugget_),
        build_time_s=time.perf_counter() - t0,
        settings=settings,
    )


def get_database(
    source: Any,
    n_initial: int = 30,
    n_max: int = 60,
    k_per_round: int = 5,
    target_loo_pct: float = 0.5,
    seed: int = 0,
    kernel: Literal["gaussian", "matern52", "auto"] = "auto",
    *,
    box: AeroBox | None = None,
    cache: bool = True,
    rebuild: bool = False,
    directory: str | Path | None = None,
    fingerprint: str | None = None,
    progress: _Progress | None = None,
) -> AeroDatabase:
    """The database of ``source`` from the cache, built and cached when absent.

    Parameters
    ----------
    source, n_initial, n_max, k_per_round, target_loo_pct, seed, kernel, box, progress
        See :func:`build_database`.
    cache : bool
        Use the cache (read and write). False: always build, never write.
    rebuild : bool
        Build even if a cached file exists (and overwrite it).
    directory : str, Path or None
        Cache folder; default :func:`cache_dir`.
    fingerprint : str or None
        Data fingerprint of the source (e.g. a file's sha256); default
        :func:`source_fingerprint`.

    Returns
    -------
    AeroDatabase
        With ``key`` set. A cached file that cannot be read, or whose key differs, is
        rebuilt (with a warning).
    """
    settings = DatabaseSettings(n_initial, n_max, k_per_round, target_loo_pct, seed, kernel)
    fp = fingerprint if fingerprint is not None else source_fingerprint(source)
    key = cache_key(source, settings, box, fp)
    path = database_path(key, directory)
    if cache and not rebuild and path.is_file():
        try:
            db = AeroDatabase.load(path)
            if db.key == key:
                return db
            warnings.warn(f"{path}: key {db.key!r} differs from {key!r}; rebuilding",
                          stacklevel=2)
        except ValueError as exc:
            warnings.warn(f"{exc}; rebuilding", stacklevel=2)
    db = _build(source, settings, box=box, fingerprint=fp, progress=progress)
    db = replace(db, key=key)
    if cache:
        db.save(path)
    return db


def database_aircraft(aircraft: Aircraft, database: AeroDatabase,
                      ground_effect: bool | Literal["auto"] = "auto") -> Aircraft:
    """``aircraft`` with the database as its aerodynamics (:class:`KrigingAero`).

    Parameters
    ----------
    aircraft : Aircraft
        Mass, inertia, geometry, thrust and limits are kept.
    database : AeroDatabase
    ground_effect : bool or "auto"
        Add the ground-effect increments of the aircraft's own symbolic JSBSim model
        (:class:`JSBSimGroundEffect`). "auto": when the aircraft's aero is a JSBSim model.
        False: out of ground effect at every height.
    """
    from ocp.jsbsim.b737 import JSBSimAero

    is_jsb = isinstance(aircraft.aero, JSBSimAero)
    if ground_effect is True and not is_jsb:
        raise ValueError(f"ground_effect=True needs a JSBSim aircraft model; "
                         f"{aircraft.name!r} has {type(aircraft.aero).__name__}")
    if ground_effect not in (True, False, "auto"):
        raise ValueError(f"ground_effect={ground_effect!r}: allowed True, False, 'auto'")
    ge = JSBSimGroundEffect(aircraft.aero) if (ground_effect and is_jsb) else None
    desc = (f"aero: Kriging database of {database.source_name} "
            f"({database.n_samples} samples)")
    return aircraft.with_aero(database.aero(ge), source=f"{aircraft.source}; {desc}")


#: Default alpha range (deg) of a DATCOM source: the B-737 output's rows above 19 deg are
#: faulty (CM jumps); clipped to the table of other files.
DATCOM_ALPHA_RANGE_DEG = (-16.0, 19.0)
#: Default elevator range (deg) of a DATCOM source (clipped to the flap table).
DATCOM_DELTA_RANGE_DEG = (-30.0, 30.0)


def _sub_range(full: tuple[float, float], deg: tuple[float, float] | None,
               name: str) -> tuple[float, float]:
    if deg is None:
        return full
    lo, hi = (math.radians(float(v)) for v in deg)
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise ValueError(f"{name} range {tuple(deg)} deg: need finite lower < upper")
    tol = 1e-9
    if lo < full[0] - tol or hi > full[1] + tol:
        raise ValueError(f"{name} range {tuple(deg)} deg outside the source's range "
                         f"[{math.degrees(full[0]):g}, {math.degrees(full[1]):g}] deg")
    return max(lo, full[0]), min(hi, full[1])


def _clip_deg(default: tuple[float, float],
              full: tuple[float, float]) -> tuple[float, float] | None:
    lo = max(default[0], math.degrees(full[0]))
    hi = min(default[1], math.degrees(full[1]))
    return (lo, hi) if lo < hi else None


def make_source(kind: Literal["jsbsim", "datcom", "csv"] = "jsbsim", file: str | Path | None = None,
                *, mach: float | None = None,
                alpha_range_deg: tuple[float, float] | None = None,
                delta_range_deg: tuple[float, float] | None = None,
                aircraft: str = "737", root: str | Path | None = None) -> tuple[Any, AeroBox]:
    """An exact source and the box to sample, from command-line style options.

    Parameters
    ----------
    kind : {"jsbsim", "datcom", "csv"}
        JSBSim aircraft (evaluated by JSBSim), Digital DATCOM output, CSV table.
    file : path or None
        The DATCOM output or CSV file (required for those kinds).
    mach : float or None
        DATCOM: Mach of the case (needed when the file has several); CSV: constant Mach
        when the file has no ``mach`` column.
    alpha_range_deg, delta_range_deg : (float, float) or None
        Sub-ranges (deg) of the source's box. Defaults: the whole box, except DATCOM:
        :data:`DATCOM_ALPHA_RANGE_DEG` and :data:`DATCOM_DELTA_RANGE_DEG`, clipped to the
        file's tables.
    aircraft, root : str, path
        JSBSim aircraft name and root folder (default: the ``jsbsim`` package's 737).

    Returns
    -------
    (source, AeroBox)
    """
    from ocp.aero.jsbsim_source import DEFAULT_BOX, JSBSimAeroSource
    from ocp.aero.sources import DatcomSource, TableSource

    if kind == "jsbsim":
        box = AeroBox(_sub_range(DEFAULT_BOX.alpha, alpha_range_deg, "alpha"), DEFAULT_BOX.mach,
                      _sub_range(DEFAULT_BOX.delta_e, delta_range_deg, "delta_e"))
        src = JSBSimAeroSource(aircraft=aircraft, root=root, box=box)
        return src, box
    if kind not in ("datcom", "csv"):
        raise ValueError(f"source kind {kind!r}: allowed 'jsbsim', 'datcom', 'csv'")
    if file is None:
        raise ValueError(f"source {kind!r} needs a file (--file PATH)")
    if not Path(file).is_file():
        raise ValueError(f"{kind} file {str(file)!r} does not exist")
    if kind == "datcom":
        src = DatcomSource.from_file(file, mach)
        if alpha_range_deg is None:
            alpha_range_deg = _clip_deg(DATCOM_ALPHA_RANGE_DEG, src.box.alpha)
        if alpha_range_deg is not None:
            src = DatcomSource.from_file(file, mach, alpha_range_deg=tuple(alpha_range_deg))
        if delta_range_deg is None and src.box.free[2]:
            delta_range_deg = _clip_deg(DATCOM_DELTA_RANGE_DEG, src.box.delta_e)
    else:
        src = TableSource.from_csv(file, mach=mach)
    box = AeroBox(_sub_range(src.box.alpha, alpha_range_deg, "alpha"), src.box.mach,
                  _sub_range(src.box.delta_e, delta_range_deg, "delta_e")
                  if src.box.free[2] else src.box.delta_e)
    return src, box


# ----------------------------------------------------------------------------------------
# lazy re-exports of the validation and figure modules (they import this module)
# ----------------------------------------------------------------------------------------

_LAZY = {
    "ErrorMap": "validation",
    "error_map": "validation",
    "validate_database": "validation",
    "plot_database_loo": "plots",
    "plot_error_map": "plots",
    "plot_coefficient_curves": "plots",
}


def __getattr__(name: str) -> Any:
    """Names of :data:`_LAZY`, imported from their module on first access (PEP 562)."""
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(import_module(f".{module}", __package__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))
