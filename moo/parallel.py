"""Where evaluations run: in this process, a local process pool, or a Dask cluster.

Every executor runs :func:`moo.problems.run_task` and yields results *as they complete*
(the study stores each one at once).  Workers build the evaluator (the NLP, about 1-3 s)
on their first task and keep it for the rest of the run (``moo.problems.get_evaluator``
caches it per process), never per individual.

- ``workers == 1`` and no scheduler: :class:`SerialExecutor`, in this process.
- ``workers > 1``: :class:`PoolExecutor`, ``concurrent.futures.ProcessPoolExecutor`` with
  the ``spawn`` start method (no fork of a process holding CasADi/IPOPT state).  A crashed
  worker (``BrokenProcessPool``) is replaced and its unfinished tasks resubmitted, twice
  at most.
- ``scheduler="tcp://host:8786"``: :class:`DaskExecutor` on a ``dask.distributed``
  cluster (optional extra ``landing-opt[dask]``).  Start workers with ``--nthreads 1``
  (each evaluator also serializes its solves with a lock).

Results never depend on which worker ran what: every task carries its own warm start.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Protocol

from moo.problems import EvalResult, EvalTask, ProblemSpec, run_task

__all__ = ["Executor", "SerialExecutor", "PoolExecutor", "DaskExecutor", "make_executor"]


class Executor(Protocol):
    """Runs tasks and yields their results in completion order."""

    n_workers: int

    def run(self, spec: ProblemSpec, tasks: Iterable[EvalTask]) -> Iterator[EvalResult]: ...

    def close(self) -> None: ...


class SerialExecutor:
    """Evaluate in the calling process (``--workers 1``).

    IPOPT (through CasADi) swallows a Ctrl-C and returns ``NonIpopt_Exception_Thrown``; a
    SIGINT handler notes the interrupt so that the interrupted evaluation is discarded
    (not stored as failed) and ``KeyboardInterrupt`` reaches the caller.
    """

    n_workers = 1

    def run(self, spec: ProblemSpec, tasks: Iterable[EvalTask]) -> Iterator[EvalResult]:
        import signal
        import threading

        interrupted = []

        def handler(signum, frame):  # noqa: ANN001
            interrupted.append(signum)
            raise KeyboardInterrupt

        main = threading.current_thread() is threading.main_thread()
        old = signal.signal(signal.SIGINT, handler) if main else None
        try:
            for task in tasks:
                res = run_task(spec, task)
                if interrupted:
                    raise KeyboardInterrupt
                yield res
        finally:
            if main:
                signal.signal(signal.SIGINT, old)

    def close(self) -> None:
        pass


def _worker_init(parent: int) -> None:
    """Pool workers ignore Ctrl-C (the main process stops the run, and a solve cut short
    by IPOPT's interrupt handling is never reported as a failed design), and exit when
    the main process has died (killed runs leave no orphans)."""
    import signal
    import threading
    import time

    signal.signal(signal.SIGINT, signal.SIG_IGN)

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(1.0)
        os._exit(1)

    threading.Thread(target=watch, daemon=True).start()


class PoolExecutor:
    """A local pool of ``workers`` processes."""

    def __init__(self, workers: int, max_restarts: int = 2) -> None:
        if workers < 1:
            raise ValueError(f"workers = {workers!r} must be at least 1")
        self.n_workers = int(workers)
        self.max_restarts = max_restarts
        self._pool: ProcessPoolExecutor | None = None

    def _get_pool(self) -> ProcessPoolExecutor:
        if self._pool is None:
            import multiprocessing as mp

            self._pool = ProcessPoolExecutor(self.n_workers, mp_context=mp.get_context("spawn"),
                                             initializer=_worker_init,
                                             initargs=(os.getpid(),))
        return self._pool

    def run(self, spec: ProblemSpec, tasks: Iterable[EvalTask]) -> Iterator[EvalResult]:
        pending = {t.key: t for t in tasks}
        restarts = 0
        while pending:
            pool = self._get_pool()
            futs: dict[Future, str] = {pool.submit(run_task, spec, t): k
                                       for k, t in pending.items()}
            try:
                while futs:
                    done, _ = wait(futs, return_when=FIRST_COMPLETED)
                    for f in done:
                        key = futs.pop(f)
                        res = f.result()
                        pending.pop(key, None)
                        yield res
            except BrokenProcessPool:
                self._pool = None
                restarts += 1
                if restarts > self.max_restarts:
                    raise RuntimeError(
                        f"worker processes crashed {restarts} times; the finished "
                        "evaluations are stored, continue with --resume"
                    ) from None
            except BaseException:
                for f in futs:
                    f.cancel()
                raise

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None


class DaskExecutor:
    """Tasks on a ``dask.distributed`` cluster at ``address`` (or a given ``Client``)."""

    def __init__(self, address: str | None = None, client=None) -> None:  # noqa: ANN001
        try:
            from distributed import Client
        except ImportError as exc:  # pragma: no cover - depends on the optional extra
            raise ValueError(
                "--scheduler needs dask.distributed: pip install 'landing-opt[dask]'"
            ) from exc
        if client is None and not address:
            raise ValueError("DaskExecutor needs a scheduler address or a Client")
        self._own = client is None
        self.client = client if client is not None else Client(address)
        info = self.client.scheduler_info()
        self.n_workers = max(1, len(info.get("workers", {})))

    def run(self, spec: ProblemSpec, tasks: Iterable[EvalTask]) -> Iterator[EvalResult]:
        from distributed import as_completed

        tasks = list(tasks)
        if not tasks:
            return
        futs = [self.client.submit(run_task, spec, t, pure=False) for t in tasks]
        try:
            for f in as_completed(futs):
                yield f.result()
        except BaseException:
            self.client.cancel(futs)
            raise

    def close(self) -> None:
        if self._own:
            self.client.close()


def make_executor(workers: int | None = None, scheduler: str | None = None) -> Executor:
    """The executor for ``--workers`` / ``--scheduler`` (default: one per core)."""
    if scheduler:
        return DaskExecutor(scheduler)
    n = (os.cpu_count() or 1) if workers is None else int(workers)
    if n < 1:
        raise ValueError(f"--workers {n} must be at least 1")
    return SerialExecutor() if n == 1 else PoolExecutor(n)
