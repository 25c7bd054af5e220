"""The weighted objective of the landing OCP normalized by a front's ranges.

A user's trade is ``w J / J_range + (1 - w) acc_max / acc_range`` (ranges: nadir minus
utopia, :mod:`moo.methods.anchors`).  The NLP minimizes ``w J / J_ref + (1 - w) a_max / acc_ref``
plus a small rate regularization whose weight was tuned against the objective scales
``J / 1e4`` (``w = 1``) and ``acc_max / 1`` (``w = 0``); :func:`nlp_refs` gives the NLP the
user's trade times a positive factor ``S(w)`` that keeps those two scales at the ends
(a positive factor does not move the optimum of a given ``w``).
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["nlp_refs"]


def nlp_refs(
    w: float, J_range: float, acc_range: float, J_scale: float, acc_scale: float
) -> tuple[float, float]:
    """``(J_ref, acc_ref)`` NLP parameters of the normalized weighted objective.

    The NLP minimizes ``w J / J_ref + (1 - w) acc / acc_ref``; with ``J_ref = J_range / S``
    and ``acc_ref = acc_range / S`` that is ``S(w)`` times the normalized trade, and
    ``S(w) = (J_range / J_scale)^w (acc_range / acc_scale)^(1 - w)`` keeps ``J / J_scale``
    at ``w = 1`` and ``acc / acc_scale`` at ``w = 0`` (the tuned scales, ``[ocp] J_ref``
    and ``acc_ref``).
    """
    if not (J_range > 0 and acc_range > 0 and J_scale > 0 and acc_scale > 0):
        raise ValueError(
            f"anchor ranges and scales must be positive (J_range = {J_range!r}, "
            f"acc_range = {acc_range!r})"
        )
    w = float(np.clip(w, 0.0, 1.0))
    log_S = w * math.log(J_range / J_scale) + (1.0 - w) * math.log(acc_range / acc_scale)
    S = math.exp(log_S)
    return J_range / S, acc_range / S
