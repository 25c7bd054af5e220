"""Task functions that crash their worker on purpose, for the executor fault tests.

The design's first entry selects the behaviour (a real crash of a real worker process,
no mocks): 0 evaluates normally (objectives from the design), 1 exits the process
(``os._exit``), 2 kills it with SIGKILL (what the out-of-memory killer sends), 3 is a
segmentation fault, 4 raises an exception the evaluator does not catch, 5 crashes only on
its first attempt (a marker file next to the run remembers the attempt), 6 leaves a marker
file ``KEY.started`` there, sleeps 1 s and then evaluates.
"""

from __future__ import annotations

import ctypes
import os
import signal
import time
from pathlib import Path

import numpy as np

from moo.evaluations.problems import EvalResult, EvalTask, ProblemSpec

OK, EXIT, SIGKILL, SEGFAULT, RAISE, CRASH_ONCE, SLOW = range(7)


def faulty(spec: ProblemSpec, task: EvalTask) -> EvalResult:
    """Evaluate ``task`` or crash as its ``x[0]`` says (see the module docstring)."""
    mode = int(task.x[0])
    if mode == EXIT:
        os._exit(3)
    if mode == SIGKILL:
        os.kill(os.getpid(), signal.SIGKILL)
    if mode == SEGFAULT:
        ctypes.string_at(0)
    if mode == RAISE:
        raise MemoryError("no memory left for this design")
    if mode == CRASH_ONCE:
        marker = Path(spec.scenario_source) / f"{task.key}.attempted"
        if not marker.exists():
            marker.write_text("1")
            os._exit(4)
    if mode == SLOW:
        (Path(spec.scenario_source) / f"{task.key}.started").write_text("1")
        time.sleep(1.0)
    x = np.asarray(task.x, float)
    return EvalResult(
        task.key,
        task.generation,
        task.index,
        x,
        float(x[1]),
        float(x[2]),
        "simulated",
        True,
        0,
        0.0,
        None,
        {"pid": os.getpid()},
    )


def faulty_flight(spec, task):  # noqa: ANN001, ANN201 - GuidanceSpec, FlightTask
    """A guided flight (:func:`moo.evaluations.guidance.fly_task`) whose method ``"exit"``
    kills its worker instead."""
    from moo.evaluations.guidance import fly_task

    if task.method == "exit":
        os._exit(3)
    return fly_task(spec, task)
