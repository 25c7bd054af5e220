"""Saving and loading fitted Kriging models (``.npz`` arrays + JSON metadata) and their
exported CasADi Functions (``.casadi``): ordinary Kriging and gradient-enhanced Kriging
(:class:`~surrogate.gek.GradientKriging`, marked ``"model": "gek"`` in the metadata)."""

from __future__ import annotations

import json
from dataclasses import asdict
from pathlib import Path

import casadi as ca
import numpy as np

from .export import to_casadi
from .gek import GradientKriging
from .kernels import make_kernel
from .kriging import FitReport, Kriging, OutputFitReport
from .warping import HingeWarp

__all__ = ["save_model", "load_model", "load_function"]

_ARRAYS = (
    "X_train_ y_train_ input_lower_ input_width_ X_unit_ y_mean_ y_scale_ y_range_ "
    "length_scale_ nugget_ condition_number_ mu_ sigma2_ gamma_ chol_ rinv_one_ "
    "one_rinv_one_ raw_lower_ raw_width_"
).split()
#: Arrays of files written before input warping existed (their raw box is the input box).
_OPTIONAL = {"raw_lower_": "input_lower_", "raw_width_": "input_width_"}


def save_model(
    model: Kriging | GradientKriging,
    path: str | Path,
    with_function: bool = False,
    with_std: bool = False,
) -> Path:
    """Save a fitted model to ``<path>.npz`` (and optionally ``<path>.casadi``).

    Parameters
    ----------
    model : Kriging or GradientKriging
        Fitted model.
    path : str or Path
        Target; the suffix is replaced by ``.npz``.
    with_function : bool
        Also serialize the exported CasADi Function (``Function.save``) next to it.
    with_std : bool
        Export the std output too (only with ``with_function``).

    Returns
    -------
    Path
        The ``.npz`` path written.
    """
    model._check_fitted()
    p = Path(path).with_suffix(".npz")
    if isinstance(model, GradientKriging):
        _save_gek(model, p)
        if with_function:
            to_casadi(model, with_std=with_std).save(str(p.with_suffix(".casadi")))
        return p
    names = [kern.name for kern in model.kernels_]
    meta = {
        "kernel": model.kernel if isinstance(model.kernel, str) else names[0],
        "kernels": names,
        "y_ndim": model.y_ndim_,
        "sample_spacing": model.sample_spacing_,
        "params": {
            k: v for k, v in model.get_params().items() if k not in ("kernel", "bounds", "warp")
        },
        "warp": None if model.warp is None else model.warp.to_dict(),
        "fit_report": asdict(model.fit_report_),
    }
    arrays = {k: getattr(model, k) for k in _ARRAYS}
    np.savez(p, meta=np.array(json.dumps(meta)), **arrays)
    if with_function:
        to_casadi(model, with_std=with_std).save(str(p.with_suffix(".casadi")))
    return p


def load_model(path: str | Path) -> Kriging | GradientKriging:
    """Load a model written by :func:`save_model` (predictions identical)."""
    p = Path(path).with_suffix(".npz")
    with np.load(p, allow_pickle=False) as data:
        meta = json.loads(str(data["meta"]))
        if meta.get("model") == "gek":
            return _load_gek(meta, data)
        warp = meta.get("warp")
        warp = None if warp is None else HingeWarp.from_dict(warp)
        model = Kriging(kernel=meta["kernel"], warp=warp, **meta["params"])
        for k in _ARRAYS:
            key = k if k in data.files else _OPTIONAL.get(k, k)
            setattr(model, k, np.array(data[key]))
    model.y_ndim_ = int(meta["y_ndim"])
    model.n_features_in_ = model.X_train_.shape[1]
    model.n_outputs_ = model.y_train_.shape[1]
    names = meta.get("kernels", [meta["kernel"]] * model.n_outputs_)  # older files: one name
    ones = np.ones(model.X_unit_.shape[1])
    model.kernels_ = tuple(make_kernel(nm).with_length_scale(ones) for nm in names)
    model.sample_spacing_ = float(meta["sample_spacing"])
    rep = meta["fit_report"]
    outs = []
    for o in rep["outputs"]:
        o = {k: tuple(v) if isinstance(v, list) else v for k, v in o.items()}
        outs.append(OutputFitReport(**o))
    model.fit_report_ = FitReport(outputs=tuple(outs), fit_time=float(rep["fit_time"]))
    return model


#: Arrays of a fitted GradientKriging (all outputs) and of each output's solution.
_GEK_ARRAYS = (
    "X_train_ y_train_ dy_train_ input_lower_ input_width_ X_unit_ y_mean_ y_scale_ y_range_"
).split()
_GEK_SOLUTION_ARRAYS = (
    "length_scale",
    "scale",
    "chol",
    "beta",
    "gamma",
    "rinv_f",
    "f_rinv_f",
    "loo",
)
_GEK_SOLUTION_SCALARS = ("trend", "nugget", "cond", "sigma2", "loo_rmse")
_GEK_PARAMS = ("kernel", "nugget", "max_condition", "n_starts", "seed", "trend")


def _save_gek(model: GradientKriging, p: Path) -> None:
    sols = model.solutions_
    meta = {
        "model": "gek",
        "y_ndim": model.y_ndim_,
        "sample_spacing": model.sample_spacing_,
        "fit_time": model.fit_time_,
        "params": {k: getattr(model, k) for k in _GEK_PARAMS},
        "bounds": None if model.bounds is None else np.asarray(model.bounds, float).tolist(),
        "solutions": [
            {"kernel": s["kernel"].name, **{k: s[k] for k in _GEK_SOLUTION_SCALARS}} for s in sols
        ],
    }
    arrays = {k: getattr(model, k) for k in _GEK_ARRAYS}
    for k, s in enumerate(sols):
        arrays.update({f"out{k}_{name}": np.asarray(s[name]) for name in _GEK_SOLUTION_ARRAYS})
    np.savez(p, meta=np.array(json.dumps(meta)), **arrays)


def _load_gek(meta: dict, data: np.lib.npyio.NpzFile) -> GradientKriging:
    model = GradientKriging(bounds=meta["bounds"], **meta["params"])
    for k in _GEK_ARRAYS:
        setattr(model, k, np.array(data[k]))
    model.y_ndim_ = int(meta["y_ndim"])
    model.n_features_in_ = model.X_train_.shape[1]
    model.n_outputs_ = model.y_train_.shape[1]
    model.sample_spacing_ = float(meta["sample_spacing"])
    sols = []
    for k, info in enumerate(meta["solutions"]):
        sol = {name: np.array(data[f"out{k}_{name}"]) for name in _GEK_SOLUTION_ARRAYS}
        sol.update({name: info[name] for name in _GEK_SOLUTION_SCALARS})
        sol["kernel"] = make_kernel(info["kernel"])
        sols.append(sol)
    model._store(sols)
    model.fit_time_ = float(meta["fit_time"])
    return model


def load_function(path: str | Path) -> ca.Function:
    """Load a CasADi Function saved by :func:`save_model` (``<path>.casadi``)."""
    return ca.Function.load(str(Path(path).with_suffix(".casadi")))
