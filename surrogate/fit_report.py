"""What a Kriging fit reports (per output and in total), and the single-threaded BLAS
context the fits run in."""

from __future__ import annotations

from contextlib import AbstractContextManager, nullcontext
from dataclasses import dataclass

__all__ = ["FitReport", "OutputFitReport", "single_threaded_blas"]

try:  # small dense linear algebra is much faster single-threaded (no BLAS thread contention)
    from threadpoolctl import threadpool_limits as _threadpool_limits
except ImportError:  # pragma: no cover - optional
    _threadpool_limits = None


def single_threaded_blas() -> AbstractContextManager:
    """Context limiting BLAS to one thread (if threadpoolctl is installed).

    Matrices of a few hundred rows are factorized several times faster this way; with
    multi-threaded OpenBLAS on cores shared with other work a fit can otherwise be
    slower by orders of magnitude.
    """
    if _threadpool_limits is None:  # pragma: no cover
        return nullcontext()
    return _threadpool_limits(limits=1, user_api="blas")


@dataclass(frozen=True)
class OutputFitReport:
    """What the fit of one output did.

    Attributes
    ----------
    output : int
        Output column.
    length_scale : tuple of float
        Fitted length scales (normalized input units).
    length_scale_bounds : (float, float)
        Bounds used for every length scale (normalized input units).
    at_bounds : tuple of int
        Inputs whose length scale ended on a bound.
    nugget_floor, nugget_mle, nugget : float
        Smallest allowed nugget, nugget used while maximizing the likelihood, final nugget.
    condition_at_floor, condition_number : float
        cond(R) with the floor nugget and with the final nugget.
    nugget_steps : int
        0 if the floor was kept, 1 if the nugget was raised to the closed-form smallest
        value meeting ``max_condition``, more if Cholesky retries (x10) were needed.
    log_likelihood : float
        Concentrated log-likelihood at the optimum (constants dropped).
    n_evaluations : int
        Likelihood evaluations over all starts.
    messages : tuple of str
        Human-readable notes (nugget raised, bound hit, optimizer warnings).
    kernel : str
        Kernel of this output ("gaussian", "matern52").
    nugget_optimized : bool
        Whether the nugget was a likelihood parameter (regression) for this output.
    selection : tuple of str
        With ``kernel="auto"``: one line per candidate with its closed-form LOO RMSE
        (percent of the output range), the kept one marked ``*``; empty otherwise.
    """

    output: int
    length_scale: tuple[float, ...]
    length_scale_bounds: tuple[float, float]
    at_bounds: tuple[int, ...]
    nugget_floor: float
    nugget_mle: float
    nugget: float
    condition_at_floor: float
    condition_number: float
    nugget_steps: int
    log_likelihood: float
    n_evaluations: int
    messages: tuple[str, ...]
    kernel: str = ""
    nugget_optimized: bool = False
    selection: tuple[str, ...] = ()


@dataclass(frozen=True)
class FitReport:
    """Fit summary of all outputs, plus the wall time in seconds."""

    outputs: tuple[OutputFitReport, ...]
    fit_time: float

    def summary(self) -> str:
        """Multi-line text summary."""
        lines = [f"Kriging fit of {len(self.outputs)} output(s) in {self.fit_time:.3f} s"]
        for o in self.outputs:
            ls = ", ".join(f"{v:.3g}" for v in o.length_scale)
            lines.append(
                f"  output {o.output}: {o.kernel} kernel, length scales [{ls}], "
                f"nugget {o.nugget:.1e}{' (MLE)' if o.nugget_optimized else ''}, "
                f"cond(R) {o.condition_number:.2e}, logL {o.log_likelihood:.4g}"
            )
            lines.extend(f"    - {m}" for m in o.messages)
            lines.extend(f"    {s}" for s in o.selection)
        return "\n".join(lines)
