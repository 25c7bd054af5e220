"""One thread for the BLAS under IPOPT's linear solver.

CasADi's IPOPT factorizes its KKT systems with MUMPS on CasADi's bundled OpenBLAS
(``libcasadi-tp-openblas``), which starts one thread per core.  On the landing OCP's KKT
systems (thousands of rows, fronts of a few dozen) the threads gain no wall time and
spin in ``sched_yield`` between BLAS calls: more CPU time than with one thread for the
same wall time, and two workers, each with its threads, compete for the same cores.  This module
sets that OpenBLAS to one thread once it is loaded (the first IPOPT solver loads it),
unless ``OPENBLAS_NUM_THREADS`` is set, which OpenBLAS itself obeys.  NumPy's own BLAS
is not touched.
"""

from __future__ import annotations

import ctypes
import os
from pathlib import Path

import casadi as ca

__all__ = ["limit_solver_blas_threads"]

_DONE: list[int] = []


def _casadi_openblas() -> ctypes.CDLL | None:
    """CasADi's OpenBLAS if this process has loaded it (never loads it)."""
    folder = Path(ca.__file__).resolve().parent
    for path in sorted(folder.glob("libcasadi-tp-openblas*")):
        try:
            return ctypes.CDLL(str(path), mode=os.RTLD_NOLOAD | os.RTLD_LAZY)
        except OSError:
            continue
    return None


def limit_solver_blas_threads(threads: int = 1) -> int | None:
    """Set CasADi's OpenBLAS to ``threads`` threads (once per process, after an IPOPT
    solver exists); return its thread count, or ``None`` when it is not loaded here or
    cannot be set.  ``OPENBLAS_NUM_THREADS`` in the environment wins."""
    lib = _casadi_openblas()
    if lib is None or not hasattr(lib, "openblas_set_num_threads"):
        return None
    if not _DONE and "OPENBLAS_NUM_THREADS" not in os.environ:
        lib.openblas_set_num_threads(int(threads))
        _DONE.append(int(threads))
    return int(lib.openblas_get_num_threads())
