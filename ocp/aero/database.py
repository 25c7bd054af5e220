"""The Kriging aerodynamic database: exact source -> samples -> Kriging -> CasADi -> aircraft.

Data flow (``docs/guides/aero_database.md``)::

    exact source (JSBSim, DATCOM, CSV, callable)
      -> Latin hypercube of n_initial points over the source's box (free coordinates)
      -> ordinary Kriging of CL, CD, Cm (surrogate.Kriging, one model per output)
      -> adaptive infill (surrogate.AdaptiveSampler, "accuracy" criterion) until the LOO
         RMSE of every output is below target_loo_pct % of its range or n_max samples
      -> with the source's exact derivatives (DATCOM, a Python function with its
         derivatives; setting ``gradient``): gradient-enhanced Kriging on the same
         samples (surrogate.GradientKriging), kept per output where its leave-one-out
         RMSE is lower (surrogate.select_by_loo)
      -> AeroDatabase (samples, hyperparameters, CV figures) saved to a user cache file
      -> casadi.Function of the means (exact derivatives by AD)
      -> KrigingAero, the aircraft's symbolic aerodynamics (database_aircraft)

Coordinates of the box with ``lower == upper`` (a DATCOM case has one Mach) are fixed:
the models are fitted on the free coordinates only, the exported function still takes
``(alpha, mach, delta_e)`` and ignores the fixed ones.

This module holds the built database (:class:`AeroDatabase`: predictions, summary, the
``.npz`` file) and its build settings (:class:`DatabaseSettings`).  The other steps:

* :mod:`ocp.aero.build` -- :func:`~ocp.aero.build.build_database`,
  :func:`~ocp.aero.build.get_database` (cached), :func:`~ocp.aero.build.make_source`;
* :mod:`ocp.aero.cache` -- fingerprints, cache keys and the cache folder;
* :mod:`ocp.aero.kriging_aero` -- :class:`~ocp.aero.kriging_aero.KrigingAero` and
  :func:`~ocp.aero.kriging_aero.database_aircraft`;
* :mod:`ocp.aero.validation`, :mod:`ocp.aero.plots` -- accuracy against the exact source,
  figures.
"""

from __future__ import annotations

import json
import os
import tempfile
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ocp.aero.build_settings import DatabaseSettings
from ocp.aero.cache import FORMAT_VERSION, box_list
from ocp.aero.kriging_aero import KrigingAero
from ocp.model.aero_box import COEFFICIENTS, AeroBox
from surrogate import Kriging, OutputSelection, RoundRecord, load_model, save_model

__all__ = ["DatabaseSettings", "AeroDatabase"]


@dataclass(frozen=True, eq=False)
class AeroDatabase:
    """A built aerodynamic database.

    Attributes
    ----------
    source_name, source_description : str
        The exact source.
    fingerprint : str
        :func:`ocp.aero.cache.source_fingerprint` of the source (or the one given at build
        time).
    box : AeroBox
        Sampled box (rad, -, rad).
    X : ndarray of shape (n, 3)
        Samples (alpha rad, mach, delta_e rad).
    Y : ndarray of shape (n, 3)
        Exact (CL, CD, Cm about the CG) at the samples.
    model : surrogate.Kriging
        Ordinary Kriging fitted on the free columns of X (see ``free``); outputs CL, CD,
        Cm (the adaptive loop's model).
    dynamic : dict
        Source's dynamic derivatives ``CLq, Cmq, CLadot, Cmadot`` (per unit rate hat).
    rounds : tuple of surrogate.RoundRecord
        The adaptive loop, round 0 = initial design.
    stop_reason : str
        ``"target"``, ``"budget"`` or ``"no_candidates"``.
    loo_rmse_pct, loo_max_pct : tuple of 3 float
        Final LOO RMSE and max abs error, percent of the sample range of each output, of
        the model that predicts it (see ``selection``).
    condition_number, nugget : tuple of 3 float
        cond(R) and nugget of each output's model (gradient-enhanced: of its unit-diagonal
        matrix of values and derivatives).
    build_time_s : float
        Wall time of the build (source calls included), s.
    settings : DatabaseSettings
    key : str
        Cache key ("" when built outside the cache).
    selection : surrogate.OutputSelection or None
        With ``settings.gradient`` "auto" or "on": the ordinary (``"kriging"``, the same as
        ``model``) and the gradient-enhanced (``"gek"``) model, which one predicts each
        output (``choice``) and both leave-one-out figures (``loo_rmse_pct``,
        ``loo_max_pct``, percent of range); None: ordinary Kriging only.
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
    selection: OutputSelection | None = None

    @property
    def free(self) -> tuple[bool, bool, bool]:
        """Which of (alpha, mach, delta_e) vary in the box."""
        return tuple(bool(v) for v in self.box.free)

    @property
    def n_samples(self) -> int:
        """Number of samples."""
        return int(self.X.shape[0])

    @property
    def surrogate(self) -> Kriging | OutputSelection:
        """The model that predicts: ``selection`` when there is one, else ``model``."""
        return self.model if self.selection is None else self.selection

    @property
    def output_models(self) -> tuple[str, str, str]:
        """Per output (CL, CD, Cm), ``"kriging"`` or ``"gek"`` (gradient-enhanced)."""
        if self.selection is None:
            return ("kriging",) * len(COEFFICIENTS)
        return tuple(self.selection.choice)

    def predict(self, X: np.ndarray, return_std: bool = False):
        """Kriging mean (and std) at rows of ``X`` (N, 3); arrays of shape (N, 3)."""
        X = np.atleast_2d(np.asarray(X, dtype=float))
        if X.ndim != 2 or X.shape[1] != 3:
            raise ValueError(f"X must have shape (N, 3) = (alpha, mach, delta_e); got {X.shape}")
        return self.surrogate.predict(X[:, np.asarray(self.free)], return_std=return_std)

    def aero(self, ground_effect: Any = None) -> KrigingAero:
        """The :class:`KrigingAero` of this database (CLadot dropped, see there)."""
        return KrigingAero(
            self.surrogate,
            self.free,
            CLq=self.dynamic.get("CLq", 0.0),
            Cmq=self.dynamic.get("Cmq", 0.0),
            Cmadot=self.dynamic.get("Cmadot", 0.0),
            ground_effect=ground_effect,
        )

    def summary(self) -> str:
        """A few lines: source, samples, CV figures."""
        lines = [
            f"aero database of {self.source_name}: {self.n_samples} samples, "
            f"{len(self.rounds)} rounds ({self.stop_reason}), built in "
            f"{self.build_time_s:.1f} s"
        ]
        for i, c in enumerate(COEFFICIENTS):
            lines.append(
                f"  {c}: LOO RMSE {self.loo_rmse_pct[i]:.3g} %, max "
                f"{self.loo_max_pct[i]:.3g} % of range, cond(R) "
                f"{self.condition_number[i]:.2e}, nugget {self.nugget[i]:.1e}"
            )
            sel = self.selection
            if sel is not None:
                lines.append(
                    f"      model {sel.choice[i]} (gradient={self.settings.gradient}); LOO RMSE "
                    f"kriging {sel.loo_rmse_pct['kriging'][i]:.3g} %, "
                    f"gek {sel.loo_rmse_pct['gek'][i]:.3g} %"
                )
        if self.selection is not None:
            lines.extend(f"  note: {n}" for n in self.selection.notes)
        return "\n".join(lines)

    # ------------------------------------------------------------------ persistence
    def _meta(self) -> dict:
        return {
            "format_version": FORMAT_VERSION,
            "source_name": self.source_name,
            "source_description": self.source_description,
            "fingerprint": self.fingerprint,
            "box": box_list(self.box),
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
            "selection": None
            if self.selection is None
            else {
                "choice": list(self.selection.choice),
                "loo_rmse_pct": {k: list(v) for k, v in self.selection.loo_rmse_pct.items()},
                "loo_max_pct": {k: list(v) for k, v in self.selection.loo_max_pct.items()},
                "notes": list(self.selection.notes),
            },
        }

    def save(self, path: str | Path) -> Path:
        """Write ``path`` (``.npz``: samples, Kriging model, the gradient-enhanced one when
        there is a ``selection``, JSON metadata), atomically."""
        p = Path(path)
        if p.suffix != ".npz":
            p = p.with_suffix(".npz")
        p.parent.mkdir(parents=True, exist_ok=True)
        models = {"kriging": self.model}
        if self.selection is not None:
            models["gek"] = self.selection.models["gek"]
        with tempfile.TemporaryDirectory() as tmp:
            blobs = {
                name: np.frombuffer(
                    save_model(mod, Path(tmp) / f"{name}.npz").read_bytes(), dtype=np.uint8
                )
                for name, mod in models.items()
            }
        fd, tmp_name = tempfile.mkstemp(prefix=p.stem + ".", suffix=".tmp", dir=p.parent)
        try:
            with os.fdopen(fd, "wb") as fh:
                np.savez(fh, X=self.X, Y=self.Y, meta=np.array(json.dumps(self._meta())), **blobs)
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
                blobs = {n: data[n].tobytes() for n in ("kriging", "gek") if n in data.files}
                if "kriging" not in blobs:
                    raise KeyError("kriging")
        except (KeyError, OSError, ValueError, json.JSONDecodeError) as exc:
            raise ValueError(f"{p}: not an aero database file ({exc})") from None
        if meta.get("format_version") != FORMAT_VERSION:
            raise ValueError(
                f"{p}: database format {meta.get('format_version')!r}, "
                f"this landing-opt reads format {FORMAT_VERSION}"
            )
        models = {}
        with tempfile.TemporaryDirectory() as tmp:
            for name, raw in blobs.items():
                mp = Path(tmp) / f"{name}.npz"
                mp.write_bytes(raw)
                models[name] = load_model(mp)
        model = models["kriging"]
        sel = meta.get("selection")
        selection = None
        if sel is not None:
            selection = OutputSelection(
                models=models,
                choice=tuple(sel["choice"]),
                loo_rmse_pct={k: tuple(v) for k, v in sel["loo_rmse_pct"].items()},
                loo_max_pct={k: tuple(v) for k, v in sel["loo_max_pct"].items()},
                notes=tuple(sel["notes"]),
            )
        # files written before the gradient setting existed: ordinary Kriging only
        settings = {"gradient": "off", **meta["settings"]}
        return cls(
            source_name=meta["source_name"],
            source_description=meta["source_description"],
            fingerprint=meta["fingerprint"],
            box=AeroBox(*(tuple(v) for v in meta["box"])),
            X=X,
            Y=Y,
            model=model,
            dynamic={k: float(v) for k, v in meta["dynamic"].items()},
            rounds=tuple(
                RoundRecord(**{k: tuple(v) if isinstance(v, list) else v for k, v in r.items()})
                for r in meta["rounds"]
            ),
            stop_reason=meta["stop_reason"],
            loo_rmse_pct=tuple(meta["loo_rmse_pct"]),
            loo_max_pct=tuple(meta["loo_max_pct"]),
            condition_number=tuple(meta["condition_number"]),
            nugget=tuple(meta["nugget"]),
            build_time_s=float(meta["build_time_s"]),
            settings=DatabaseSettings(**settings),
            key=meta["key"],
            selection=selection,
        )
