"""Building the Kriging aerodynamic database of an exact source, and finding it again.

* :func:`build_database` samples the source adaptively (Latin hypercube, then
  ``surrogate.AdaptiveSampler`` infill) and fits the Kriging models, and, for a source
  with exact derivatives, gradient-enhanced Kriging on the same samples, kept per output
  where its leave-one-out error is lower (the data flow is in :mod:`ocp.aero.database`);
* :func:`get_database` reads it from the user cache (:mod:`ocp.aero.cache`), building and
  writing it when absent;
* :func:`make_source` makes the exact source and its box from command-line style options
  (the ``aero`` command, the ``[aero]`` table of a scenario).
"""

from __future__ import annotations

import math
import time
import warnings
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path
from typing import Any, Literal

import numpy as np

from ocp.aero.base import KINK_WIDTHS, gradient_use, source_breakpoints, source_gradient
from ocp.aero.cache import box_list, cache_key, database_path, source_dynamics, source_fingerprint
from ocp.aero.database import AeroDatabase, DatabaseSettings
from ocp.aero.jsbsim_source import DEFAULT_BOX, JSBSimAeroSource
from ocp.aero.sources import DatcomSource, TableSource
from ocp.model.aero_box import COEFFICIENTS, AeroBox
from surrogate import (
    AdaptiveSampler,
    GradientKriging,
    HingeWarp,
    Kriging,
    NotSmoothError,
    OutputSelection,
    RoundRecord,
    check_smoothness,
    select_by_loo,
)
from surrogate import to_casadi as _to_casadi

__all__ = [
    "GEK_MAX_CONDITION",
    "SOURCE_DECIMALS",
    "DATCOM_ALPHA_RANGE_DEG",
    "DATCOM_DELTA_RANGE_DEG",
    "build_database",
    "get_database",
    "make_source",
    "source_warp",
]

#: Source values are rounded to this many decimals (1e-10 absolute) before fitting.
SOURCE_DECIMALS = 10
#: cond() target of the gradient-enhanced models (``n (d + 1)`` rows, unit diagonal):
#: lower than ordinary Kriging's 1e10, whose rounding noise in a GEK mean reached the
#: export's smoothness tolerance on the 60-sample DATCOM database.
GEK_MAX_CONDITION = 1e8

_Progress = Callable[[RoundRecord], None]


def _describe(source: Any) -> str:
    kind = type(source).__name__
    if kind == "JSBSimAeroSource":
        return (
            f"JSBSim aircraft {source.aircraft!r} evaluated by JSBSim at h_agl = "
            f"{source.h_agl_m:.1f} m (out of ground effect)"
        )
    if kind == "DatcomSource":
        return f"Digital DATCOM case Mach {source.mach:g}, PCHIP of the printed tables"
    return f"{kind} {source.name}"


def _check_box(box: AeroBox, outer: AeroBox, name: str) -> None:
    if not isinstance(box, AeroBox):
        raise ValueError(f"box must be an AeroBox, got {type(box).__name__}")
    lo_ok = box.lower >= outer.lower - 1e-12
    hi_ok = box.upper <= outer.upper + 1e-12
    if not (np.all(lo_ok) and np.all(hi_ok)):
        raise ValueError(
            f"box {box_list(box)} is not inside the box of {name} {box_list(outer)} (rad, -, rad)"
        )


def source_warp(source: Any, box: AeroBox) -> HingeWarp | None:
    """Hinge features at the source's breakpoints strictly inside ``box``, in the
    columns of the free coordinates (what the Kriging models are fitted on); None if none."""
    free = np.flatnonzero(box.free)
    lower, upper = box.lower, box.upper
    inside: dict[int, list[float]] = {}
    for j, bps in source_breakpoints(source).items():
        if j in free:
            col = int(np.flatnonzero(free == j)[0])
            tol = 1e-9 * (upper[j] - lower[j])
            keep = [b for b in bps if lower[j] + tol < b < upper[j] - tol]
            if keep:
                inside[col] = keep
    if not inside:
        return None
    widths = {int(np.flatnonzero(free == j)[0]): KINK_WIDTHS[j] for j in free}
    return HingeWarp.from_breakpoints(inside, widths)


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
    warp: Literal["auto", "none"] = "auto",
    gradient: Literal["auto", "on", "off"] = "auto",
) -> AeroDatabase:
    """Sample an exact source adaptively and fit the Kriging database.

    Parameters
    ----------
    source : AeroSource
        Exact source (``evaluate``, ``box``, ``name``, ``dynamic_derivatives``; optional
        ``gradient`` for ``gradient="auto"/"on"``).
    n_initial, n_max, k_per_round, target_loo_pct, seed, kernel, warp, gradient
        See :class:`DatabaseSettings`.
    progress : callable or None
        Called with each :class:`surrogate.RoundRecord` (e.g. to advance a tqdm bar).
    box : AeroBox or None
        Sub-box of ``source.box`` to sample (default the whole box).
    fingerprint : str or None
        Stored with the database; default :func:`~ocp.aero.cache.source_fingerprint`.

    Returns
    -------
    AeroDatabase

    Raises
    ------
    ValueError
        Bad settings, a box outside the source's, no free coordinate, ``gradient="on"``
        for a source without exact derivatives.
    surrogate.NotSmoothError
        The fitted model cannot be exported smoothly (ill-conditioned).
    """
    settings = DatabaseSettings(
        n_initial, n_max, k_per_round, target_loo_pct, seed, kernel, warp, gradient
    )
    return _build(
        source, _resolved(source, settings), box=box, fingerprint=fingerprint, progress=progress
    )


def _resolved(source: Any, settings: DatabaseSettings) -> DatabaseSettings:
    """``settings`` with ``gradient`` resolved for ``source`` (``"auto"`` is ``"off"`` for
    a source without exact derivatives: what the database records)."""
    return replace(settings, gradient=gradient_use(source, settings.gradient))


def _fit_gradient(
    source: Any,
    settings: DatabaseSettings,
    model: Kriging,
    X: np.ndarray,
    Y: np.ndarray,
    free: np.ndarray,
    bounds: np.ndarray,
) -> OutputSelection:
    """Gradient-enhanced Kriging on the samples ``X`` (full (n, 3)) and values ``Y`` with
    the source's exact derivatives, and the per-output choice against ``model`` (ordinary
    Kriging on the same samples) by leave-one-out RMSE (``surrogate.select_by_loo``;
    every output GEK for ``gradient="on"``).

    The GEK model's trend (constant or linear) and kernel are chosen per output by its
    block leave-one-out error; its condition target is :data:`GEK_MAX_CONDITION`. An
    output whose exported GEK mean fails the smoothness check is left to ordinary
    Kriging (a note in the selection); with ``gradient="on"`` that is an error."""
    grad = source_gradient(source)(X)
    dY = np.stack([np.asarray(grad[c], dtype=float)[:, free] for c in COEFFICIENTS], axis=1)
    gek = GradientKriging(
        kernel=settings.kernel,
        trend="auto",
        bounds=bounds,
        seed=settings.seed,
        max_condition=GEK_MAX_CONDITION,
    ).fit(X[:, free], Y, dY)
    rep = check_smoothness(gek)
    rough = {
        k: f"its CasADi mean is not smooth: {rep.max_error[k]:.1e} of the range > {rep.tol:.0e}"
        for k in range(len(COEFFICIENTS))
        if rep.max_error[k] > rep.tol
    }
    if rough and settings.gradient == "on":
        k = next(iter(rough))
        raise NotSmoothError(f"gradient='on': {COEFFICIENTS[k]}: {rough[k]}; use 'auto'")
    force = "gek" if settings.gradient == "on" else None
    return select_by_loo({"kriging": model, "gek": gek}, force=force, excluded={"gek": rough})


def _build(
    source: Any,
    settings: DatabaseSettings,
    *,
    box: AeroBox | None,
    fingerprint: str | None,
    progress: _Progress | None,
) -> AeroDatabase:
    """:func:`build_database` from validated ``settings`` (shared with :func:`get_database`)."""
    box = source.box if box is None else box
    _check_box(box, source.box, str(source.name))
    free = box.free
    if not free.any():
        raise ValueError(f"box {box_list(box)} has no free coordinate: nothing to fit")
    lower, upper = box.lower, box.upper
    if settings.n_initial < int(free.sum()) + 1:
        raise ValueError(
            f"n_initial={settings.n_initial}: need >= {int(free.sum()) + 1} "
            f"samples for {int(free.sum())} free coordinates"
        )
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
        evaluate,
        np.column_stack([lower[free], upper[free]]),
        n_initial=settings.n_initial,
        batch_size=settings.k_per_round,
        max_samples=settings.n_max,
        target_loo_pct=settings.target_loo_pct,
        criterion="accuracy",
        kernel=settings.kernel,
        seed=settings.seed,
        model_options={"warp": source_warp(source, box) if settings.warp == "auto" else None},
    )
    res = sampler.run(progress=progress)
    last = res.rounds[-1]
    m = res.model
    X = full(res.X)
    Y = np.asarray(res.Y, dtype=float)
    selection = None
    loo_rmse, loo_max = last.loo_rmse_pct, last.loo_max_pct
    if settings.gradient != "off":
        bounds = np.column_stack([lower[free], upper[free]])
        selection = _fit_gradient(source, settings, m, X, Y, free, bounds)
        loo_rmse = [selection.loo_rmse_pct[c][k] for k, c in enumerate(selection.choice)]
        loo_max = [selection.loo_max_pct[c][k] for k, c in enumerate(selection.choice)]
    final = m if selection is None else selection
    _to_casadi(final, check_smoothness=True)  # refuse a non-smooth model now
    return AeroDatabase(
        source_name=str(source.name),
        source_description=_describe(source),
        fingerprint=fingerprint if fingerprint is not None else source_fingerprint(source),
        box=box,
        X=X,
        Y=Y,
        model=m,
        dynamic=source_dynamics(source),
        rounds=tuple(res.rounds),
        stop_reason=res.stop_reason,
        loo_rmse_pct=tuple(float(v) for v in loo_rmse),
        loo_max_pct=tuple(float(v) for v in loo_max),
        condition_number=tuple(float(v) for v in final.condition_number_),
        nugget=tuple(float(v) for v in final.nugget_),
        build_time_s=time.perf_counter() - t0,
        settings=settings,
        selection=selection,
    )


def get_database(
    source: Any,
    settings: DatabaseSettings | None = None,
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
    source : AeroSource
        See :func:`build_database`.
    settings : DatabaseSettings or None
        The build settings (default ``DatabaseSettings()``); part of the cache key.
    box, progress
        See :func:`build_database`.
    cache : bool
        Use the cache (read and write). False: always build, never write.
    rebuild : bool
        Build even if a cached file exists (and overwrite it).
    directory : str, Path or None
        Cache folder; default :func:`~ocp.aero.cache.cache_dir`.
    fingerprint : str or None
        Data fingerprint of the source (e.g. a file's sha256); default
        :func:`~ocp.aero.cache.source_fingerprint`.

    Returns
    -------
    AeroDatabase
        With ``key`` set. A cached file that cannot be read, or whose key differs, is
        rebuilt (with a warning).
    """
    if settings is None:
        settings = DatabaseSettings()
    elif not isinstance(settings, DatabaseSettings):
        raise TypeError(f"settings must be a DatabaseSettings, got {type(settings).__name__}")
    settings = _resolved(source, settings)
    fp = fingerprint if fingerprint is not None else source_fingerprint(source)
    key = cache_key(source, settings, box, fp)
    path = database_path(key, directory)
    if cache and not rebuild and path.is_file():
        try:
            db = AeroDatabase.load(path)
            if db.key == key:
                return db
            warnings.warn(f"{path}: key {db.key!r} differs from {key!r}; rebuilding", stacklevel=2)
        except ValueError as exc:
            warnings.warn(f"{exc}; rebuilding", stacklevel=2)
    db = _build(source, settings, box=box, fingerprint=fp, progress=progress)
    db = replace(db, key=key)
    if cache:
        db.save(path)
    return db


#: Default alpha range (deg) of a DATCOM source: the B-737 output's rows above 19 deg are
#: faulty (CM jumps); clipped to the table of other files.
DATCOM_ALPHA_RANGE_DEG = (-16.0, 19.0)
#: Default elevator range (deg) of a DATCOM source (clipped to the flap table).
DATCOM_DELTA_RANGE_DEG = (-30.0, 30.0)


def _sub_range(
    full: tuple[float, float], deg: tuple[float, float] | None, name: str
) -> tuple[float, float]:
    if deg is None:
        return full
    lo, hi = (math.radians(float(v)) for v in deg)
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise ValueError(f"{name} range {tuple(deg)} deg: need finite lower < upper")
    tol = 1e-9
    if lo < full[0] - tol or hi > full[1] + tol:
        raise ValueError(
            f"{name} range {tuple(deg)} deg outside the source's range "
            f"[{math.degrees(full[0]):g}, {math.degrees(full[1]):g}] deg"
        )
    return max(lo, full[0]), min(hi, full[1])


def _clip_deg(
    default: tuple[float, float], full: tuple[float, float]
) -> tuple[float, float] | None:
    lo = max(default[0], math.degrees(full[0]))
    hi = min(default[1], math.degrees(full[1]))
    return (lo, hi) if lo < hi else None


def make_source(
    kind: Literal["jsbsim", "datcom", "csv"] = "jsbsim",
    file: str | Path | None = None,
    *,
    mach: float | None = None,
    alpha_range_deg: tuple[float, float] | None = None,
    delta_range_deg: tuple[float, float] | None = None,
    aircraft: str = "737",
    root: str | Path | None = None,
) -> tuple[Any, AeroBox]:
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
    if kind == "jsbsim":
        box = AeroBox(
            _sub_range(DEFAULT_BOX.alpha, alpha_range_deg, "alpha"),
            DEFAULT_BOX.mach,
            _sub_range(DEFAULT_BOX.delta_e, delta_range_deg, "delta_e"),
        )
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
    box = AeroBox(
        _sub_range(src.box.alpha, alpha_range_deg, "alpha"),
        src.box.mach,
        _sub_range(src.box.delta_e, delta_range_deg, "delta_e")
        if src.box.free[2]
        else src.box.delta_e,
    )
    return src, box
