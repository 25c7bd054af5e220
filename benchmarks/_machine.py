"""The machine line every benchmark prints (shared by the scripts in this folder)."""

from __future__ import annotations

import platform


def cpu_model() -> str:
    """CPU model name from /proc/cpuinfo (``platform.processor()`` elsewhere)."""
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def machine_anchor_ms(repeats: int = 5) -> float:
    """A fixed workload that no project code changes: one CasADi SX function (a chain of
    2000 elementary operations) evaluated at 2000 points through its virtual machine,
    median of ``repeats``, ms.  Benchmarks print it so that figures measured at different
    times or on different machines can be compared as ratios."""
    import statistics
    import time

    import casadi as ca
    import numpy as np

    x = ca.SX.sym("x", 4)
    y = x
    for k in range(500):
        y = ca.sin(y * (1.0 + 1e-3 * k)) + ca.exp(-(y**2)) * 0.5
    f = ca.Function("anchor", [x], [ca.sum1(y)]).map(2000)
    pts = np.linspace(0.0, 1.0, 8000).reshape(4, 2000)
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        f(pts)
        times.append(1e3 * (time.perf_counter() - t0))
    return statistics.median(times)
