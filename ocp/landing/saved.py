"""A solved landing OCP on disk, as a warm start: ``solution.npz`` of a run folder.

``landing-opt solve`` writes ``RUN/solution.npz`` (:func:`save_solution`): the NLP's scaled
primal point ``z``, its multipliers ``lam_x`` and ``lam_g``, the parameter vector (and its
names) it was solved for, and the transcription and mesh it was solved on.  That is all a
warm start needs; :func:`load_solution` reads it back as a :class:`SavedSolution` and
:func:`warm_result` turns it, a :class:`~ocp.landing.solution.LandingSolution` or an
:class:`~ocp.solver.nlp.NLPResult` into the start of another solve.

A start must come from the same NLP: same transcription, same mesh (to 1e-12), same
number of variables, constraints and parameters.  A mismatch is one
:class:`WarmStartError` naming both sides; nothing is interpolated (a refined run folder is
on its final mesh: build the OCP on :attr:`SavedSolution.transcription`, as
``landing-opt solve --warm`` does).  The start may come from another scenario of the same
size (a neighbouring wind, airspeed or design): only its point is reused, the parameters
of the new solve are the new problem's.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ocp.landing.problem import LandingOCP
from ocp.landing.refine import replace_transcription
from ocp.landing.solution import (
    SOLUTION_FILE,
    SOLUTION_FORMAT,
    LandingSolution,
    save_solution,
)
from ocp.solver.collocation import Transcription, make_transcription
from ocp.solver.nlp import NLPResult

__all__ = [
    "SOLUTION_FILE",
    "SavedSolution",
    "WarmSource",
    "WarmStartError",
    "load_solution",
    "save_solution",
    "warm_on_saved_mesh",
    "warm_result",
]

#: What :func:`warm_result` accepts: a solution, a raw NLP result, or a run folder or its
#: ``solution.npz``.
WarmSource = LandingSolution | NLPResult | str | Path


class WarmStartError(ValueError):
    """A warm start that cannot be used: a missing or foreign file, or another NLP."""


@dataclass(frozen=True, eq=False)
class SavedSolution:
    """A solution file read back (:func:`load_solution`).

    Attributes
    ----------
    path
        The file read.
    z, lam_x, lam_g
        Scaled primal point of the NLP and its multipliers (bounds, constraints).
    params
        The NLP parameter vector it was solved for.
    param_names
        Names of ``params`` (:attr:`~ocp.landing.problem.LandingOCP.param_names`).
    method, degree, mesh
        Transcription name (``"hermite-simpson"``, ``"trapezoidal"``, ``"radau"``), its
        degree (Radau) and the mesh as interval fractions of the horizon (sum 1).
    n_g
        Number of constraints of the NLP.
    status, iterations, J, acc_max
        IPOPT's status and iterations of the saved solve, J (-) and acc_max (m/s^2).
    """

    path: Path
    z: np.ndarray
    lam_x: np.ndarray
    lam_g: np.ndarray
    params: np.ndarray
    param_names: tuple[str, ...]
    method: str
    degree: int
    mesh: np.ndarray
    n_g: int
    status: str
    iterations: int
    J: float
    acc_max: float

    @property
    def transcription(self) -> Transcription:
        """The transcription and mesh the solution was solved on (build an OCP on it to
        warm-start from this file: ``build_landing_ocp(scenario, transcription=...)``)."""
        n = int(self.mesh.size)
        return make_transcription(self.method, n, self.degree).with_mesh(n, self.mesh)

    def describe(self) -> str:
        """Short label of its transcription, e.g. ``hermite-simpson(N=12)``."""
        return self.transcription.describe()

    def result_for(self, ocp: LandingOCP) -> NLPResult:
        """The saved point as an :class:`NLPResult` of ``ocp``'s NLP (a warm start for
        ``ocp.solve``); :class:`WarmStartError` when ``ocp`` is another NLP."""
        tr = ocp.transcription
        assert tr is not None
        mine = self.transcription
        same_mesh = (
            type(tr) is type(mine)
            and tr.describe() == mine.describe()
            and np.allclose(tr.mesh, self.mesh, rtol=0.0, atol=1e-12)
        )
        if not same_mesh:
            raise WarmStartError(
                f"{self.path}: solved on {self.describe()}, this OCP is {tr.describe()} "
                "(another transcription or mesh); build the OCP on the saved one "
                "(build_landing_ocp(scenario, transcription=load_solution(path).transcription))"
            )
        nlp = ocp.nlp
        sizes = (self.z.size, self.n_g, self.param_names)
        if sizes != (nlp.n_z, nlp.n_g, ocp.param_names):
            names = set(self.param_names) ^ set(ocp.param_names)
            differ = f"; parameters not in both: {', '.join(sorted(names))}" if names else ""
            raise WarmStartError(
                f"{self.path}: another problem ({self.z.size} variables, {self.n_g} "
                f"constraints, {len(self.param_names)} parameters; this OCP has {nlp.n_z}, "
                f"{nlp.n_g}, {len(ocp.param_names)}{differ})"
            )
        return nlp.result_of(self.z, self.params, self.lam_x, self.lam_g, self.status)


def load_solution(path: str | Path) -> SavedSolution:
    """Read a solution file, or :data:`SOLUTION_FILE` of the run folder ``path``.

    A missing path, a folder without the file or a file this package did not write is
    one :class:`WarmStartError`.
    """
    p = Path(path)
    if p.is_dir():
        if not (p / SOLUTION_FILE).is_file():
            raise WarmStartError(
                f"{p}: not a run folder of 'landing-opt solve' (no {SOLUTION_FILE})"
            )
        p = p / SOLUTION_FILE
    elif not p.exists():
        raise WarmStartError(f"{p}: no such file or folder")
    try:
        with np.load(p, allow_pickle=False) as d:
            if "format" not in d.files or str(d["format"]) != SOLUTION_FORMAT:
                raise WarmStartError(f"{p}: not a solution file of 'landing-opt solve'")
            return SavedSolution(
                path=p,
                z=np.asarray(d["z"], float),
                lam_x=np.asarray(d["lam_x"], float),
                lam_g=np.asarray(d["lam_g"], float),
                params=np.asarray(d["params"], float),
                param_names=tuple(str(n) for n in d["param_names"]),
                method=str(d["method"]),
                degree=int(d["degree"]),
                mesh=np.asarray(d["mesh"], float),
                n_g=int(d["n_g"]),
                status=str(d["status"]),
                iterations=int(d["iterations"]),
                J=float(d["J"]),
                acc_max=float(d["acc_max"]),
            )
    except (OSError, ValueError, KeyError) as exc:
        if isinstance(exc, WarmStartError):
            raise
        raise WarmStartError(f"{p}: not a solution file of 'landing-opt solve' ({exc})") from None


def warm_result(ocp: LandingOCP, warm: WarmSource) -> NLPResult:
    """The start of a solve of ``ocp`` from ``warm``: a solution's NLP result, the result
    itself, or the saved solution of a run folder or file; :class:`WarmStartError` when it
    comes from another NLP."""
    if isinstance(warm, LandingSolution):
        warm = warm.result
    if isinstance(warm, NLPResult):
        nlp = ocp.nlp
        if (warm.z.size, warm.lam_g.size, warm.params.size) != (nlp.n_z, nlp.n_g, nlp.problem.n_p):
            raise WarmStartError(
                f"warm start from another problem ({warm.z.size} variables, "
                f"{warm.lam_g.size} constraints; this OCP has {nlp.n_z}, {nlp.n_g})"
            )
        return warm
    return load_solution(warm).result_for(ocp)


def warm_on_saved_mesh(ocp: LandingOCP, warm: str | Path) -> tuple[LandingOCP, NLPResult]:
    """The OCP to solve and its start from the run folder or file ``warm``: ``ocp`` itself,
    or ``ocp`` rebuilt on the saved mesh when the saved solution differs from it only by
    its mesh (a refined run; ``landing-opt solve --warm``).  Another transcription or
    problem size is a :class:`WarmStartError`."""
    saved = load_solution(warm)
    tr, mine = ocp.transcription, saved.transcription
    assert tr is not None
    if type(mine) is not type(tr) or getattr(mine, "degree", 0) != getattr(tr, "degree", 0):
        raise WarmStartError(
            f"{saved.path}: solved on {saved.describe()}, this scenario's OCP is "
            f"{tr.describe()} (another transcription)"
        )
    if mine.describe() != tr.describe() or not np.allclose(mine.mesh, tr.mesh, atol=1e-12):
        ocp = replace_transcription(ocp, mine)
    return ocp, saved.result_for(ocp)
