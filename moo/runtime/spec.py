"""The :class:`Spec` base: everything a worker needs to build its context, frozen and
named by a key derived from every one of its dataclass fields, recursively, so that two
specs share a cache entry (or a run folder's settings) only when they are equal."""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
from collections.abc import Mapping
from enum import Enum
from functools import cached_property
from pathlib import PurePath
from typing import Any

import numpy as np

__all__ = ["Spec", "canonical", "digest"]


def canonical(value: Any) -> Any:
    """``value`` as plain JSON data, the same for equal values: a dataclass as the mapping
    of all its fields (with its type name), a mapping with string keys, a sequence as a
    list, an array as its dtype, shape and the digest of its bytes, a non-finite float as
    its text.  Any other type raises ``TypeError`` (no field is silently left out)."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        out: dict[str, Any] = {"__type__": type(value).__name__}
        for f in dataclasses.fields(value):
            out[f.name] = canonical(getattr(value, f.name))
        return out
    if isinstance(value, Enum):
        return canonical(value.value)
    if isinstance(value, bool | int | str) or value is None:
        return value
    if isinstance(value, float):
        return value if math.isfinite(value) else repr(value)
    if isinstance(value, np.generic):
        return canonical(value.item())
    if isinstance(value, np.ndarray):
        a = np.ascontiguousarray(value)
        return {
            "__array__": str(a.dtype),
            "shape": list(a.shape),
            "sha1": hashlib.sha1(a.tobytes()).hexdigest(),
        }
    if isinstance(value, Mapping):
        return {str(k): canonical(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [canonical(v) for v in value]
    if isinstance(value, PurePath):
        return str(value)
    raise TypeError(f"no canonical form for a {type(value).__name__}: {value!r}")


def digest(value: Any) -> str:
    """16 hex digits of the SHA-1 of ``canonical(value)`` (keys sorted)."""
    blob = json.dumps(canonical(value), sort_keys=True, separators=(",", ":"))
    return hashlib.sha1(blob.encode()).hexdigest()[:16]


@dataclasses.dataclass(frozen=True)
class Spec:
    """Base of the frozen, picklable specs the executors ship to workers.

    Subclasses are frozen dataclasses; :attr:`key` covers all of their fields (nested
    dataclasses, mappings, arrays included), so a field added later is part of it
    without anyone listing it."""

    @cached_property
    def key(self) -> str:
        """Digest of every field (the per-process context cache key)."""
        return digest(self)
