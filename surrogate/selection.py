"""Per output, the better of several models fitted on the same samples, by leave-one-out.

A source that gives exact input derivatives can be fitted twice on one design: ordinary
Kriging on the values (:class:`~surrogate.kriging.Kriging`) and gradient-enhanced Kriging
on values and gradients (:class:`~surrogate.gek.GradientKriging`). :func:`select_by_loo`
compares them output by output with one error measure and keeps the lower;
:class:`OutputSelection` predicts and exports (:func:`surrogate.export.to_casadi`) each
output with the model it chose.

The error measure is the leave-one-out RMSE of the values in percent of the output's
sample range ``max(y) - min(y)``: the residual ``y_i - y_hat_{-i}(x_i)`` of predicting
sample ``i`` from all the others, with the hyperparameters of the full fit and the trend
re-estimated. Ordinary Kriging drops the value ``y_i`` (closed form,
:func:`surrogate.validation.loo_errors`); gradient-enhanced Kriging drops the value *and*
the gradient at ``x_i`` (its block leave-one-out): in both, nothing is known at ``x_i``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .validation import loo_report

__all__ = ["OutputSelection", "loo_figures", "select_by_loo"]


def loo_figures(model: Any) -> tuple[NDArray, NDArray]:
    """Leave-one-out RMSE and max absolute residual per output, percent of the output's
    sample range, of a fitted Kriging or GradientKriging model (see the module docstring)."""
    if hasattr(model, "dy_train_"):
        return np.asarray(model.loo_rmse_pct()), np.asarray(model.loo_max_pct())
    rep = loo_report(model)
    return rep.rmse_pct, rep.max_pct


@dataclass(frozen=True, eq=False)
class OutputSelection:
    """Per output, one of several models fitted on the same inputs and outputs.

    Attributes
    ----------
    models : mapping of str to fitted model
        By name, e.g. ``{"kriging": Kriging, "gek": GradientKriging}``; all fitted on the
        same samples (same raw input box, same outputs). The first is the reference for
        the input box and the training data.
    choice : tuple of str
        Per output, the name of the model that predicts it.
    loo_rmse_pct, loo_max_pct : mapping of str to tuple of float
        Per model, per output: leave-one-out RMSE and max absolute residual, percent of
        the output's sample range (the figures the choice was made on).
    notes : tuple of str
        Why a model was not a candidate for an output (``select_by_loo(excluded=...)``).
    """

    models: Mapping[str, Any]
    choice: tuple[str, ...]
    loo_rmse_pct: Mapping[str, tuple[float, ...]] = field(default_factory=dict)
    loo_max_pct: Mapping[str, tuple[float, ...]] = field(default_factory=dict)
    notes: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        unknown = sorted(set(self.choice) - set(self.models))
        if unknown:
            raise ValueError(f"choice names model(s) {unknown}; models are {list(self.models)}")
        m = {int(mod.n_outputs_) for mod in self.models.values()}
        if m != {len(self.choice)}:
            raise ValueError(f"choice has {len(self.choice)} outputs; the models have {sorted(m)}")

    @property
    def reference(self) -> Any:
        """The first model: input box, training data, number of inputs."""
        return next(iter(self.models.values()))

    def _chosen(self, name: str) -> NDArray:
        """Per output, the attribute ``name`` (an (m,) array) of the chosen model."""
        return np.array(
            [getattr(self.models[c], name)[k] for k, c in enumerate(self.choice)], dtype=float
        )

    # what the prediction, the export and the smoothness check read
    @property
    def n_features_in_(self) -> int:
        return int(self.reference.n_features_in_)

    @property
    def n_outputs_(self) -> int:
        return len(self.choice)

    @property
    def X_train_(self) -> NDArray:
        return self.reference.X_train_

    @property
    def X_unit_(self) -> NDArray:
        return self.reference.X_unit_

    @property
    def X_raw_unit_(self) -> NDArray:
        return self.reference.X_raw_unit_

    @property
    def raw_lower_(self) -> NDArray:
        return self.reference.raw_lower_

    @property
    def raw_width_(self) -> NDArray:
        return self.reference.raw_width_

    @property
    def y_range_(self) -> NDArray:
        return self.reference.y_range_

    @property
    def condition_number_(self) -> NDArray:
        """cond(R) of each output's chosen model."""
        return self._chosen("condition_number_")

    @property
    def nugget_(self) -> NDArray:
        """Nugget of each output's chosen model."""
        return self._chosen("nugget_")

    def _check_fitted(self) -> None:
        for mod in self.models.values():
            mod._check_fitted()

    def predict(self, X: ArrayLike, return_std: bool = False) -> NDArray | tuple[NDArray, NDArray]:
        """Mean (N, m) [and standard deviation (N, m)] at raw inputs ``X`` (N, d), each
        output from its chosen model."""
        used = {name: self.models[name].predict(X, return_std=return_std) for name in self.choice}
        cols = [
            (used[c][0] if return_std else used[c]).reshape(-1, self.n_outputs_)[:, k]
            for k, c in enumerate(self.choice)
        ]
        mean = np.column_stack(cols)
        if not return_std:
            return mean
        std = np.column_stack(
            [used[c][1].reshape(-1, self.n_outputs_)[:, k] for k, c in enumerate(self.choice)]
        )
        return mean, std

    def summary(self) -> tuple[str, ...]:
        """One line per output: the chosen model and every model's LOO RMSE (%)."""
        lines = []
        for k, c in enumerate(self.choice):
            figs = ", ".join(
                f"{'*' if name == c else ''}{name} {self.loo_rmse_pct[name][k]:.4g} %"
                for name in self.models
                if name in self.loo_rmse_pct
            )
            lines.append(f"output {k}: {c} (LOO RMSE {figs})")
        return tuple(lines)


def select_by_loo(
    models: Mapping[str, Any],
    force: str | None = None,
    excluded: Mapping[str, Mapping[int, str]] | None = None,
) -> OutputSelection:
    """Per output, the model with the lower leave-one-out RMSE (ties: the first model).

    Parameters
    ----------
    models : mapping of str to fitted model
        Kriging / GradientKriging models fitted on the same samples; the first is the
        reference (and wins ties).
    force : str or None
        Use this model for every output (the LOO figures are still recorded).
    excluded : mapping or None
        ``{model name: {output: reason}}``: outputs a model may not predict (e.g. its
        export is not smooth there); the reasons become the selection's ``notes``. The
        reference model cannot be excluded.

    Returns
    -------
    OutputSelection
    """
    if not models:
        raise ValueError("select_by_loo needs at least one model")
    names = list(models)
    if force is not None and force not in models:
        raise ValueError(f"force={force!r}: not one of the models {names}")
    excluded = {n: dict(v) for n, v in (excluded or {}).items() if v}
    if names[0] in excluded:
        raise ValueError(f"the reference model {names[0]!r} cannot be excluded")
    if force is not None and force in excluded:
        raise ValueError(f"force={force!r}: excluded for output(s) {sorted(excluded[force])}")
    figs = {name: loo_figures(mod) for name, mod in models.items()}
    m = len(figs[names[0]][0])
    if force is not None:
        choice = (force,) * m
    else:
        choice = tuple(
            min(
                (n for n in names if k not in excluded.get(n, {})),
                key=lambda n: (figs[n][0][k], names.index(n)),
            )
            for k in range(m)
        )
    notes = tuple(
        f"output {k}: {n} not a candidate ({why})"
        for n, outs in excluded.items()
        for k, why in sorted(outs.items())
    )
    return OutputSelection(
        models=dict(models),
        choice=choice,
        loo_rmse_pct={n: tuple(float(v) for v in f[0]) for n, f in figs.items()},
        loo_max_pct={n: tuple(float(v) for v in f[1]) for n, f in figs.items()},
        notes=notes,
    )
