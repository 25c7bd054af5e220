"""The ``landing-opt`` command line, stopped at a known evaluation, for the kill-and-resume
test (``tests/moo/studies/test_resume.py``).

``main([FD, N, *ARGS])`` runs ``moo.cli.main(ARGS)``.  After the
:meth:`~moo.evaluations.run_store.RunStore.put` that brings the run's ``evaluations``
table to ``N`` rows (as the run's own connection sees it, committed or not), it writes that
count to the file descriptor ``FD`` (a pipe the test reads) and sleeps until a signal
ends it.  The run, its store and its evaluations are the real ones; only the moment of the
interrupt is fixed (just after an evaluation is stored, as a Ctrl-C between two
evaluations), so that the test waits for an event of the run instead of polling the store
against the clock.
"""

from __future__ import annotations

import os
import sys
import time

import moo.cli
from moo.evaluations.run_store import RunStore


def pause_after(rows: int, fd: int) -> None:
    """Make :meth:`RunStore.put` report the row count on ``fd`` and sleep once the
    store's evaluations reach ``rows``."""
    put = RunStore.put

    def put_then_pause(self: RunStore, rec, commit: bool = True):  # noqa: ANN001, ANN202
        out = put(self, rec, commit)
        n = self._con.execute("SELECT COUNT(*) FROM evaluations").fetchone()[0]
        if n >= rows:
            os.write(fd, f"{n}\n".encode())
            os.close(fd)
            while True:  # until SIGINT (KeyboardInterrupt) or SIGKILL
                time.sleep(1.0)
        return out

    RunStore.put = put_then_pause


def main(argv: list[str]) -> int:
    """``argv`` = ``[FD, N, *ARGS]``: the command line ``ARGS``, paused at ``N`` rows."""
    pause_after(int(argv[1]), int(argv[0]))
    return moo.cli.main(argv[2:])


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
