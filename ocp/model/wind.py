"""Wind fields in the vertical x-h plane of a landing approach: the public names and the
``[wind]`` table.

Conventions (used by every model):

* ``x`` is the along-track position (m), positive in the direction of flight, towards the
  runway; ``h`` is the altitude above the ground (m), positive up.
* ``Wx`` is the horizontal wind (m/s) along ``+x``: a **tailwind is positive**, a headwind
  negative.  ``Wh`` is the vertical wind (m/s), positive up: a **downdraft is negative**.

Every model is a frozen dataclass deriving from :class:`WindField`; its parameters are
fields declared with :func:`ocp.config.tunable` (default, unit, range and doc written
once), which give both the ``[wind]`` keys (:func:`wind_schema`) and the range checks of
the constructor.  Its :meth:`WindField.wind` evaluates on Python floats, NumPy arrays
(broadcasting) and CasADi SX/MX symbols alike, and is smooth (C1 at least) so that IPOPT
can differentiate it.  :meth:`WindField.casadi_function` returns the field as a
``casadi.Function`` and :meth:`WindField.jacobian` its exact Jacobian at numeric points.

Models: :class:`NoWind`, :class:`KWMicroburst`, :class:`OsegueraBowles` and
:class:`MieleWindshear`, with the :class:`WindField` base, live in
:mod:`ocp.model.wind_models` and are re-exported here.  This module adds the model
registry (:data:`WIND_MODELS`) and :func:`wind_from_config`, which builds a model from a
TOML table.  Formulas, sources and figures: ``docs/reference/wind.md``.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from ocp.config import ConfigError, Key, parse_table, schema_of
from ocp.model.wind_models import (
    KWMicroburst,
    MieleWindshear,
    NoWind,
    OsegueraBowles,
    WindField,
    check_range,
)

__all__ = [
    "WindField",
    "NoWind",
    "KWMicroburst",
    "OsegueraBowles",
    "MieleWindshear",
    "WIND_MODELS",
    "DEFAULT_WIND_MODEL",
    "MODEL_KEY",
    "wind_model_class",
    "wind_schema",
    "wind_from_config",
    "check_range",
]

# The models of a [wind] table, by their ``name``; add a new model here.
_CLASSES: dict[str, type[WindField]] = {
    cls.name: cls for cls in (NoWind, KWMicroburst, OsegueraBowles, MieleWindshear)
}
DEFAULT_WIND_MODEL = "microburst"
WIND_MODELS: tuple[str, ...] = tuple(_CLASSES)  # ("none", "microburst", "oseguera_bowles", "miele")

#: The ``model`` key of a ``[wind]`` table.
MODEL_KEY = Key(DEFAULT_WIND_MODEL, None, choices=WIND_MODELS, kind="str", doc="wind model")


def wind_model_class(model: str) -> type[WindField]:
    """The :class:`WindField` subclass of a ``[wind]`` model name."""
    if model not in _CLASSES:
        raise ConfigError(f"unknown wind model {model!r}; allowed: {', '.join(WIND_MODELS)}")
    return _CLASSES[model]


def wind_schema(model: str) -> dict[str, Key]:
    """Config keys of one wind model (besides ``model``), with defaults, units and ranges:
    the tunables declared on its class."""
    return schema_of(wind_model_class(model))


def wind_from_config(table: Mapping[str, Any] | None, prefix: str = "wind") -> WindField:
    """Build a wind model from a TOML table such as ``{model = "microburst", KW = "30 kt"}``.

    ``model`` is one of :data:`WIND_MODELS` (default :data:`DEFAULT_WIND_MODEL`); the other
    keys are that model's (see :func:`wind_schema`) and may carry units.

    Raises
    ------
    ConfigError
        Unknown key or model, wrong unit, value out of range, inconsistent parameters;
        the one-line message names the key.
    """
    table = dict(table or {})
    model = parse_table(
        {"model": table["model"]} if "model" in table else {}, {"model": MODEL_KEY}, prefix
    )["model"]
    cls = wind_model_class(model)
    values = parse_table(table, {"model": MODEL_KEY, **schema_of(cls)}, prefix)
    values.pop("model")
    try:
        return cls(**values)
    except ValueError as exc:  # cross-parameter checks of the model constructors
        raise ConfigError(f"{prefix}: {exc}") from exc
