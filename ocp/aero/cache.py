"""Where built aerodynamic databases are cached, and under which key.

The cache (never in the repository: the JSBSim 737 data is GPL) is
``$LANDING_OPT_CACHE/aero/<key>.npz``, or ``$XDG_CACHE_HOME/landing-opt/aero/<key>.npz``
(default ``~/.cache``), the key being a hash of the source, its data fingerprint
(:func:`source_fingerprint`), the box, the build settings and :data:`FORMAT_VERSION`
(:func:`cache_key`; the ``gradient`` setting only when the build uses the source's
derivatives, so that the key of an ordinary-Kriging database does not depend on it).
The file itself is written and read by
:class:`ocp.aero.database.AeroDatabase`.
"""

from __future__ import annotations

import hashlib
import os
from collections.abc import Mapping
from dataclasses import asdict, fields, is_dataclass
from pathlib import Path
from typing import Any

import jsbsim
import numpy as np

from ocp.aero.base import gradient_use
from ocp.aero.build_settings import DatabaseSettings
from ocp.model.aero_box import AeroBox

__all__ = [
    "FORMAT_VERSION",
    "CACHE_ENV",
    "box_list",
    "cache_dir",
    "cache_key",
    "database_path",
    "source_dynamics",
    "source_fingerprint",
]

#: Version of the database file format and build recipe (part of the cache key).
FORMAT_VERSION = 2
#: Environment variable overriding the cache root (the database goes to ``<root>/aero``).
CACHE_ENV = "LANDING_OPT_CACHE"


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


def box_list(box: AeroBox) -> list[list[float]]:
    """``[[alpha lo, hi], [mach lo, hi], [delta_e lo, hi]]`` (rad, -, rad) as floats."""
    return [[float(v) for v in getattr(box, k)] for k in ("alpha", "mach", "delta_e")]


def source_dynamics(source: Any) -> dict[str, float]:
    """The source's ``CLq, Cmq, CLadot, Cmadot`` (per unit rate hat; 0 where absent)."""
    d = dict(source.dynamic_derivatives())
    return {k: float(d.get(k, 0.0)) for k in ("CLq", "Cmq", "CLadot", "Cmadot")}


def source_fingerprint(source: Any) -> str:
    """A hash of the data behind an exact source (changes when its data change).

    * ``source.fingerprint()`` (or a string attribute ``fingerprint``) when defined;
    * :class:`~ocp.aero.jsbsim_source.JSBSimAeroSource`: sha256 of the aircraft XML,
      the JSBSim version and the evaluation height;
    * :class:`~ocp.aero.sources.DatcomSource`: the parsed static, flap and dynamic pages;
    * :class:`~ocp.aero.sources.TableSource`: the interpolated table;
    * :class:`~ocp.aero.sources.CallableSource`: the function's name and byte code, and
      those of its gradient function when it has one (not the values they capture: pass
      ``fingerprint=`` to :func:`ocp.aero.build.get_database`).

    Every fingerprint also covers the name, the box and the dynamic derivatives.
    """
    h = hashlib.sha256()
    fp = getattr(source, "fingerprint", None)
    if callable(fp):
        fp = fp()
    _update(
        h, [type(source).__name__, str(source.name), box_list(source.box), source_dynamics(source)]
    )
    if isinstance(fp, str):
        _update(h, fp)
        return h.hexdigest()
    kind = type(source).__name__
    if kind == "JSBSimAeroSource":
        root = source.root if source.root is not None else jsbsim.get_default_root_dir()
        xml = Path(root) / "aircraft" / source.aircraft / f"{source.aircraft}.xml"
        _update(h, [jsbsim.__version__, _sha256_file(xml), float(source.h_agl_m)])
    elif kind == "DatcomSource":
        _update(h, [source.case, source.flap, source.dynamic_page])
    elif kind == "TableSource":
        it = source._interp
        if hasattr(it, "grid"):
            _update(
                h, [tuple(np.asarray(g) for g in it.grid), np.asarray(it.values), str(it.method)]
            )
        elif hasattr(it, "points"):
            _update(h, [np.asarray(it.points), np.asarray(it.values)])
    elif kind == "CallableSource":
        _update(h, _code_identity(source.fn))
        grad = getattr(source, "gradient_fn", None)
        if grad is not None:  # absent before sources had derivatives: keys unchanged
            _update(h, ["gradient", grad if isinstance(grad, str) else _code_identity(grad)])
    return h.hexdigest()


def _code_identity(fn: Any) -> list[Any]:
    """Module, qualified name, byte code and constants of a Python function."""
    code = getattr(fn, "__code__", None)
    return [
        getattr(fn, "__module__", "") or "",
        getattr(fn, "__qualname__", ""),
        code.co_code if code is not None else b"",
        repr(code.co_consts) if code is not None else "",
    ]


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


def cache_key(
    source: Any,
    settings: DatabaseSettings,
    box: AeroBox | None = None,
    fingerprint: str | None = None,
) -> str:
    """Hex key (24 characters) of a database: source, fingerprint, box, settings, format.

    The ``gradient`` setting enters only when the build uses the source's derivatives
    (:func:`~ocp.aero.base.gradient_use` is not ``"off"``): an ordinary-Kriging database
    has the key it had before the setting existed, whatever ``gradient`` says.

    Raises
    ------
    ValueError
        ``gradient="on"`` for a source without exact derivatives.
    """
    h = hashlib.sha256()
    hashed = asdict(settings)
    if gradient_use(source, settings.gradient) == "off":
        del hashed["gradient"]
    _update(
        h,
        {
            "format": FORMAT_VERSION,
            "source": str(source.name),
            "fingerprint": fingerprint if fingerprint is not None else source_fingerprint(source),
            "box": box_list(source.box if box is None else box),
            "settings": hashed,
        },
    )
    return h.hexdigest()[:24]
