"""Multiobjective layer of landing-opt: the OCP-in-the-loop NSGA-II study, the paper's GA
baseline, sweeps, metrics, resumable parallel runs, reports and the ``landing-opt`` CLI.

Public entry points (imported lazily, so ``import moo`` stays cheap)::

    from moo import run_study, resume_study, run_comparison, write_report

    result = run_study(scenario, "ocp-nsga2", "runs/demo")  # a StudyResult
    result.X, result.F, result.front_F, result.records, result.run_dir
"""

from __future__ import annotations

from importlib import import_module
from typing import Any

__all__ = [
    "METHODS",
    "RunSettings",
    "make_settings",
    "run_study",
    "resume_study",
    "StudyResult",
    "run_summary",
    "run_status",
    "run_comparison",
    "comparison_metrics",
    "write_report",
    "RunStore",
    "EvalRecord",
    "ProblemSpec",
    "OCPEvaluator",
    "FixedControlEvaluator",
    "ControlGAEvaluator",
    "Normalization",
    "hypervolume",
    "igd",
    "pareto_mask",
    "sobol_indices",
    "design_sensitivity",
    "make_executor",
]

_WHERE = {
    "METHODS": "studies.runs",
    "RunSettings": "studies.runs",
    "make_settings": "studies.runs",
    "run_study": "studies.runs",
    "resume_study": "studies.runs",
    "StudyResult": "studies.study_result",
    "run_summary": "studies.runs",
    "run_status": "studies.runs",
    "run_comparison": "studies.compare",
    "comparison_metrics": "studies.compare",
    "write_report": "studies.report",
    "RunStore": "evaluations.run_store",
    "EvalRecord": "evaluations.run_store",
    "ProblemSpec": "evaluations.problems",
    "OCPEvaluator": "evaluations.problems",
    "FixedControlEvaluator": "evaluations.simulated",
    "ControlGAEvaluator": "evaluations.simulated",
    "Normalization": "metrics.fronts",
    "hypervolume": "metrics.fronts",
    "igd": "metrics.fronts",
    "pareto_mask": "metrics.fronts",
    "sobol_indices": "metrics.sensitivity",
    "design_sensitivity": "metrics.sensitivity",
    "make_executor": "runtime.executors",
}


def __getattr__(name: str) -> Any:
    if name in _WHERE:
        return getattr(import_module(f".{_WHERE[name]}", __name__), name)
    raise AttributeError(f"module 'moo' has no attribute {name!r}")
