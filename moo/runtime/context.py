"""One per-process cache of the contexts workers build from a :class:`~moo.runtime.Spec`
(an evaluator with its NLP, a flight model, an atlas OCP): built on the first task of a
spec, kept for the rest of the run, found by the spec's key."""

from __future__ import annotations

import threading
from collections import OrderedDict
from collections.abc import Callable
from typing import Any, TypeVar

from moo.runtime.spec import Spec

__all__ = ["context", "clear_contexts", "KEEP"]

S = TypeVar("S", bound=Spec)
C = TypeVar("C")

#: Contexts kept per process, the most recently used first (a run and its exact front,
#: a spec refined by the anchors); older ones are dropped with their NLPs.
KEEP = 4

_CONTEXTS: OrderedDict[tuple[str, str], Any] = OrderedDict()
_LOCK = threading.Lock()


def context(spec: S, build: Callable[[S], C]) -> C:
    """The context ``build(spec)`` of this process, built on first use only (under a
    lock: the batch evaluators' threads share it)."""
    name = f"{build.__module__}.{build.__qualname__}"
    slot = (spec.key, name)
    with _LOCK:
        ctx = _CONTEXTS.get(slot)
        if ctx is None:
            ctx = build(spec)
            _CONTEXTS[slot] = ctx
            while len(_CONTEXTS) > KEEP:
                _CONTEXTS.popitem(last=False)
        else:
            _CONTEXTS.move_to_end(slot)
        return ctx


def clear_contexts() -> None:
    """Drop every context of this process."""
    with _LOCK:
        _CONTEXTS.clear()
