"""Saving and loading fitted Kriging models (``.npz`` arrays + JSON metadata) and their
exported CasADi Functions (``.casadi``)."""

from __future__ import annotations

import json
from dataclasses import asdict
from pathlib import Path

import casadi as ca
import numpy as np

from .export import to_casadi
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
    model: Kriging, path: str | Path, with_function: bool = False, with_std: bool = False
) -> Path:
    """Save a fitted model to ``<path>.npz`` (and optionally ``<path>.casadi``).

    Parameters
    ----------
    model : Kriging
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


def load_model(path: str | Path) -> Kriging:
    """Load a model written by :func:`save_model` (predictions identical)."""
    p = Path(path).with_suffix(".npz")
    with np.load(p, allow_pickle=False) as data:
        meta = json.loads(str(data["meta"]))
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


def load_function(path: str | Path) -> ca.Function:
    """Load a CasADi Function saved by :func:`save_model` (``<path>.casadi``)."""
    return ca.Function.load(str(Path(path).with_suffix(".casadi")))
