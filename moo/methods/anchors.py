"""The scenario's anchor points, and the weighted objective normalized by them.

Three solves of the landing OCP at the scenario's trimmed approach, each measured on the
ruler (:mod:`ocp.landing.ruler`):

``anchor-J``
    J alone (``w = 1``): the utopia value of J and the nadir value of acc_max.
``anchor-acc``
    acc_max alone (``w = 0``): the utopia value of acc_max.
``anchor-nadir``
    J subject to ``acc <= 1.02 acc_min``: the nadir value of J (the J of the acc-only
    optimum is not unique: with ``w = 0`` J is anything, 1e3-1e4 here).  The 2 % are the
    ruler's tolerance: near the least acceleration the acceleration between the
    collocation points decides, and a tighter bound costs J for nothing measurable.

The weighted objective then trades ``J / J_range`` against ``acc_max / acc_range``, the
ranges being nadir minus utopia, so ``w`` in [0, 1] spans the front instead of acting
only above 0.99 (with the fixed ``J_ref = 1e4``, ``acc_ref = 1``).  The NLP receives the
same trade multiplied by a positive factor ``S(w)`` (which does not move the optimum of
any ``w``) chosen so that its two ends keep the objective scales IPOPT was tuned with:
``J / J_ref`` at ``w = 1`` and ``acc_max / acc_ref`` at ``w = 0``
(:func:`ocp.landing.weights.nlp_refs`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from moo.evaluations.problems import chained_task
from ocp.landing.objective import Objective
from ocp.landing.weights import nlp_refs

if TYPE_CHECKING:
    from moo.methods.driver import Session

__all__ = ["Anchors", "ANCHOR_KEYS", "run_anchors", "nlp_refs", "NADIR_EPS_FACTOR"]

ANCHOR_KEYS = ("anchor-J", "anchor-acc", "anchor-nadir")
NADIR_EPS_FACTOR = 1.02  # the nadir of J: acc <= acc_min * this (the ruler's tolerance)


@dataclass(frozen=True)
class Anchors:
    """Utopia and nadir of the scenario's front at its trimmed approach.

    Attributes
    ----------
    J_utopia, acc_nadir
        J and acc_max (m/s^2) of the J-only optimum.
    acc_utopia, J_nadir
        acc_max of the acc-only optimum and the least J at (about) that acceleration.
    """

    J_utopia: float
    acc_nadir: float
    acc_utopia: float
    J_nadir: float

    @property
    def J_range(self) -> float:
        """``J_nadir - J_utopia`` (at least 1e-6 of J_utopia)."""
        return max(self.J_nadir - self.J_utopia, 1e-6 * max(abs(self.J_utopia), 1e-9))

    @property
    def acc_range(self) -> float:
        """``acc_nadir - acc_utopia``, m/s^2 (at least 1e-6 m/s^2)."""
        return max(self.acc_nadir - self.acc_utopia, 1e-6)

    @property
    def eps_bounds(self) -> tuple[float, float]:
        """Range of the acceleration bound eps between the two ends, m/s^2."""
        lo = self.acc_utopia * NADIR_EPS_FACTOR
        return (lo, max(self.acc_nadir, lo * (1 + 1e-6)))

    def to_json(self) -> dict[str, float]:
        return {
            "J_utopia": self.J_utopia,
            "acc_nadir": self.acc_nadir,
            "acc_utopia": self.acc_utopia,
            "J_nadir": self.J_nadir,
        }


def run_anchors(session: Session, design: np.ndarray) -> Anchors | None:
    """Solve (or read back) the three anchors at ``design`` (the trimmed approach,
    ``(alpha0, mach0, theta0, delta_e0)``) in ``session``: ``anchor-J`` and ``anchor-acc``
    together from the default guess, then ``anchor-nadir`` warm from ``anchor-acc``;
    ``None`` if one failed (the run then keeps the fixed ``[ocp]`` normalizations, and says
    so in its summary)."""
    store = session.store
    x1 = np.append(np.asarray(design, float), 1.0)
    x0 = np.append(np.asarray(design, float), 0.0)
    # The two ends side by side, each from the default guess: from the J optimum (a weight
    # step of 1, which keeps only its primal point) the acc-only solve took more IPOPT
    # iterations than from the guess (112 against 72 on the default scenario, the same
    # optimum), and it kept one worker waiting for the other.
    aJ, aA = session.evaluate(
        [
            chained_task(ANCHOR_KEYS[0], -1, 0, x1, None, store, objective=Objective.j_only()),
            chained_task(ANCHOR_KEYS[1], -1, 1, x0, None, store, objective=Objective.acc_only()),
        ]
    )
    if not (aJ.success and aA.success):
        return None
    eps = aA.acc_max * NADIR_EPS_FACTOR
    (aN,) = session.evaluate(
        [chained_task(ANCHOR_KEYS[2], -1, 2, x1, aA, store, objective=Objective.bound(eps))]
    )
    if not aN.success:
        return None
    return Anchors(aJ.J, aJ.acc_max, aA.acc_max, aN.J)
