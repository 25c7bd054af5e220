"""The phases of a study: drawn on a terminal only, so logs and pipes stay quiet."""

from __future__ import annotations

import io
import time

from moo.studies import phases as phases_mod
from moo.studies.phases import SHOW_AFTER_S, Phases


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_a_lasting_phase_is_drawn_on_a_terminal_only(monkeypatch):
    for stream, drawn in ((_Terminal(), True), (io.StringIO(), False)):
        monkeypatch.setattr(phases_mod.sys, "stderr", stream)
        with Phases(True).phase("long work") as bar:
            time.sleep(SHOW_AFTER_S + 0.7)
            bar.set_description_str("long work, renamed")
        with Phases(True).phase("quick work"):
            pass
        text = stream.getvalue()
        assert ("long work, renamed" in text) is drawn
        assert "quick work" not in text  # gone before it would show
    monkeypatch.setattr(phases_mod.sys, "stderr", _Terminal())
    with Phases(False).phase("off") as bar:
        bar.set_description_str("still off")
    assert phases_mod.sys.stderr.getvalue() == ""
