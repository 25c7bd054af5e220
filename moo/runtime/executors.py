"""Where evaluations run: in this process, a local process pool, or a Dask cluster.

Every executor runs a task function ``fn(spec, task)`` of the runtime (:mod:`moo.runtime`:
an evaluation, a guided flight, an atlas line) and yields the records *as they complete*
(the study stores each one at once).  Workers build their context (the NLP, about 1-3 s)
on their first task and keep it for the rest of the run (:func:`moo.runtime.context`
caches it per process), never per task.  A task that cannot run is recorded by
:func:`moo.runtime.failed_result`.

- ``workers == 1`` and no scheduler: :class:`SerialExecutor`, in this process.
- ``workers > 1``: :class:`PoolExecutor`, ``concurrent.futures.ProcessPoolExecutor`` with
  the ``spawn`` start method (no fork of a process holding CasADi/IPOPT state).  A task
  that kills its worker is retried once, alone; if it kills it again it is recorded as
  failed with the exit code or signal, and the run goes on.
- ``scheduler="tcp://host:8786"``: :class:`DaskExecutor` on a ``dask.distributed``
  cluster (optional extra ``landing-opt[dask]``).  Start workers with ``--nthreads 1``
  (each evaluator also serializes its solves with a lock).

Results never depend on which worker ran what: every task carries its own warm start.

``tasks`` may be a queue (:class:`collections.deque`) that the caller keeps appending to
while it reads the records (a chain of warm starts: the next task needs the last
record): every executor takes the new tasks from it between records and runs them too,
until the queue is empty and nothing is in flight
(:meth:`moo.studies.session.Session.evaluate_chained`).
"""

from __future__ import annotations

import multiprocessing as mp
import os
import signal
import threading
import time
from collections import Counter, deque
from collections.abc import Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Protocol

from moo.runtime import Record, Spec, Task, TaskFunction, failed_result

__all__ = ["Executor", "SerialExecutor", "PoolExecutor", "DaskExecutor", "make_executor"]


def _queue(tasks: Iterable[Task]) -> deque[Task]:
    """``tasks`` as the queue an executor takes its tasks from: the caller's own deque
    (tasks it appends while reading the records are run too), else a new one."""
    return tasks if isinstance(tasks, deque) else deque(tasks)


class Executor(Protocol):
    """Runs ``fn(spec, task)`` for each task and yields the records in completion order
    (a task that cannot run: its :func:`~moo.runtime.failed_result`); a deque of tasks is
    read as a live queue (the module docstring)."""

    n_workers: int

    def run(self, spec: Spec, tasks: Iterable[Task], fn: TaskFunction) -> Iterator[Record]: ...

    def close(self) -> None: ...


class SerialExecutor:
    """Evaluate in the calling process (``--workers 1``).

    IPOPT (through CasADi) swallows a Ctrl-C and returns ``NonIpopt_Exception_Thrown``; a
    SIGINT handler notes the interrupt so that the interrupted evaluation is discarded
    (not stored as failed) and ``KeyboardInterrupt`` reaches the caller.
    """

    n_workers = 1

    def run(self, spec: Spec, tasks: Iterable[Task], fn: TaskFunction) -> Iterator[Record]:
        interrupted = []

        def handler(signum, frame):  # noqa: ANN001
            interrupted.append(signum)
            raise KeyboardInterrupt

        main = threading.current_thread() is threading.main_thread()
        old = signal.signal(signal.SIGINT, handler) if main else None
        queue = _queue(tasks)
        try:
            while queue:
                res = fn(spec, queue.popleft())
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
    signal.signal(signal.SIGINT, signal.SIG_IGN)

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(1.0)
        os._exit(1)

    threading.Thread(target=watch, daemon=True).start()


def _exit_codes(processes: Iterable[mp.process.BaseProcess]) -> list[int]:
    """Non-zero exit codes of dead worker processes (negative: killed by that signal)."""
    return sorted({p.exitcode for p in processes if p.exitcode not in (None, 0)})


def _dead_workers_codes(
    processes: Iterable[mp.process.BaseProcess], timeout_s: float = 10.0
) -> list[int]:
    """The exit codes of a broken pool's workers, waiting up to ``timeout_s`` for them.

    The pool's own manager thread reaps the same processes: when it wins the race for a
    process's status, this thread's poll sees no child and reads ``None`` until that
    thread has stored the code, so an empty answer is read again (otherwise a
    segfaulted worker can be reported without its signal)."""
    procs = list(processes)
    deadline = time.monotonic() + timeout_s
    for proc in procs:
        proc.join(timeout=max(0.0, deadline - time.monotonic()))
    codes = _exit_codes(procs)
    while not codes and time.monotonic() < deadline:
        time.sleep(0.05)
        codes = _exit_codes(procs)
    return codes


def _describe_exit(codes: list[int]) -> str:
    if not codes:
        return "worker process died"
    parts = []
    for c in codes:
        if c < 0:
            try:
                parts.append(f"killed by {signal.Signals(-c).name}")
            except ValueError:
                parts.append(f"killed by signal {-c}")
        else:
            parts.append(f"exit code {c}")
    return "worker process died (" + ", ".join(parts) + ")"


class PoolExecutor:
    """A local pool of ``workers`` processes that survives crashed workers.

    A task whose worker dies (segfault, ``os._exit``, the out-of-memory killer) breaks the
    whole ``ProcessPoolExecutor``; every task in flight at that moment is a suspect.  The
    pool is replaced and the suspects are run again *one at a time*; a task that kills its
    worker again, alone, is recorded as failed with the reason (exit code or signal), and
    the run goes on.  An innocent task in flight next to a crashing one is only re-run.
    """

    def __init__(self, workers: int, max_attempts: int = 2) -> None:
        if workers < 1:
            raise ValueError(f"workers = {workers!r} must be at least 1")
        if max_attempts < 1:
            raise ValueError(f"max_attempts = {max_attempts!r} must be at least 1")
        self.n_workers = int(workers)
        self.max_attempts = int(max_attempts)
        self.crashes = 0  # pool breakdowns seen over this executor's life
        self._pool: ProcessPoolExecutor | None = None
        self._workers: set[mp.process.BaseProcess] = set()  # of the current pool

    def _get_pool(self) -> ProcessPoolExecutor:
        if self._pool is None:
            self._pool = ProcessPoolExecutor(
                self.n_workers,
                mp_context=mp.get_context("spawn"),
                initializer=_worker_init,
                initargs=(os.getpid(),),
            )
            self._workers = set()
        return self._pool

    def _submit(self, spec: Spec, task: Task, fn: TaskFunction) -> Future:
        pool = self._get_pool()
        fut = pool.submit(fn, spec, task)
        # Remember the worker processes: a broken pool forgets them, and their exit codes
        # say why they died.  (``_processes`` is CPython's; without it the reason is vaguer.)
        self._workers.update((getattr(pool, "_processes", None) or {}).values())
        return fut

    def _discard_pool(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=False, cancel_futures=True)
            self._pool = None

    def run(self, spec: Spec, tasks: Iterable[Task], fn: TaskFunction) -> Iterator[Record]:
        fresh = _queue(tasks)
        suspects: deque[Task] = deque()
        attempts: Counter[str] = Counter()
        inflight: dict[Future, Task] = {}
        try:
            while fresh or suspects or inflight:
                if suspects:  # isolate: a suspect runs alone
                    if not inflight:
                        t = suspects.popleft()
                        inflight[self._submit(spec, t, fn)] = t
                else:
                    while fresh and len(inflight) < self.n_workers + 1:
                        t = fresh.popleft()
                        inflight[self._submit(spec, t, fn)] = t
                done, _ = wait(inflight, return_when=FIRST_COMPLETED)
                broken = False
                for f in done:
                    try:
                        res = f.result()
                    except BrokenProcessPool:
                        broken = True
                        continue
                    except Exception as exc:  # noqa: BLE001 - e.g. an unpicklable result
                        res = failed_result(inflight[f], f"error: {type(exc).__name__}: {exc}")
                    inflight.pop(f)
                    yield res
                if broken:
                    self.crashes += 1
                    self._discard_pool()
                    reason = _describe_exit(_dead_workers_codes(self._workers))
                    alone = len(inflight) == 1
                    for t in inflight.values():
                        attempts[t.key] += 1
                        if alone and attempts[t.key] >= self.max_attempts:
                            yield failed_result(
                                t, f"{reason}; {attempts[t.key]} attempts", crashes=attempts[t.key]
                            )
                        else:
                            suspects.append(t)
                    inflight.clear()
        except BaseException:
            for f in inflight:
                f.cancel()
            raise

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None


class DaskExecutor:
    """Tasks on a ``dask.distributed`` cluster at ``address`` (or a given ``Client``).

    A worker lost mid-task: the scheduler first moves the task to other workers, up to its
    ``distributed.scheduler.allowed-failures`` (default 3), then gives up on it
    (``KilledWorker``), and so on every task that was queued on the dying workers.  Those
    suspects are run again here after the rest of the batch, one at a time, alone on the
    cluster; one that loses its worker again is recorded as failed ("worker lost") and the
    run goes on.  Any other task error is recorded as failed with its text.  Stopping the
    iteration (Ctrl-C, an error in the caller) cancels the remaining futures; everything
    yielded before is already stored, so the run resumes.
    """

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

    def run(self, spec: Spec, tasks: Iterable[Task], fn: TaskFunction) -> Iterator[Record]:
        from distributed import as_completed
        from distributed.scheduler import KilledWorker

        queue = _queue(tasks)
        if not queue:
            return
        futs: dict = {}

        def submit_queued() -> list:
            new = []
            while queue:
                t = queue.popleft()
                f = self.client.submit(fn, spec, t, pure=False)
                futs[f] = t
                new.append(f)
            return new

        suspects: list[Task] = []
        try:
            running = as_completed(submit_queued())
            for f in running:
                try:
                    yield f.result()
                except KilledWorker:
                    suspects.append(futs[f])
                except Exception as exc:  # noqa: BLE001 - recorded, not fatal
                    yield failed_result(futs[f], f"error: {type(exc).__name__}: {exc}")
                running.update(submit_queued())  # what the caller queued meanwhile
            while suspects:  # alone, one after another (with what they queue)
                t = suspects.pop(0)
                f = self.client.submit(fn, spec, t, pure=False)
                futs[f] = t
                try:
                    yield f.result()
                except KilledWorker as exc:
                    yield failed_result(t, f"worker lost twice: {exc}")
                except Exception as exc:  # noqa: BLE001 - recorded, not fatal
                    yield failed_result(t, f"error: {type(exc).__name__}: {exc}")
                suspects.extend(queue)
                queue.clear()
        finally:
            self.client.cancel([f for f in futs if not f.done()])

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
