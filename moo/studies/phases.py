"""Progress of a study's phases on stderr: a line per phase that lasts, with its elapsed
time, drawn only when stderr is a terminal (logs and pipes stay quiet).

A phase is shown once it has lasted :data:`SHOW_AFTER_S` (quick phases leave no line);
its clock ticks while the work runs in CasADi or IPOPT (a thread refreshes the line:
CasADi releases the interpreter during its calls).  ``landing-opt solve`` reports the
aerodynamic database build round by round, the NLP build, the compilation of the model
running beside the solves, the solves, the re-simulation and the figures.
"""

from __future__ import annotations

import sys
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

__all__ = ["Phases", "SHOW_AFTER_S"]

#: A phase's line appears after this many seconds (s).
SHOW_AFTER_S = 1.0


class Phases:
    """The phases of one command.

    Parameters
    ----------
    enabled
        Draw at all (still only on a terminal).
    """

    def __init__(self, enabled: bool = True) -> None:
        self.enabled = bool(enabled)

    def _bar(self, desc: str) -> Any:
        from tqdm import tqdm

        return tqdm(
            desc=desc,
            file=sys.stderr,
            disable=None,  # drawn only on a terminal
            delay=SHOW_AFTER_S,
            leave=True,
            dynamic_ncols=True,
            bar_format="{desc}: {elapsed}",
        )

    @contextmanager
    def phase(self, desc: str) -> Iterator[Any]:
        """A phase of unknown length: its line shows the elapsed time, refreshed twice a
        second; yields the bar (``set_description`` renames the phase)."""
        if not self.enabled:
            yield _Quiet()
            return
        bar = self._bar(desc)
        stop = threading.Event()

        def tick() -> None:
            while not stop.wait(0.5):
                bar.refresh()

        ticker = None
        if not bar.disable:
            ticker = threading.Thread(target=tick, name="phase-clock", daemon=True)
            ticker.start()
        try:
            yield bar
        finally:
            stop.set()
            if ticker is not None:
                ticker.join()
            bar.close()


class _Quiet:
    """The bar of a phase drawn nowhere."""

    def set_description_str(self, desc: str) -> None:
        pass
