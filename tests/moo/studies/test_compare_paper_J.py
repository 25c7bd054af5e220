"""The comparison reports the paper's J of the fixed-control methods (``J_paper_best``:
against each flight's held elevator) beside the smallest J on the common ruler
(``J_best``); the page shows both only when its JSON has them."""

from __future__ import annotations

import numpy as np

from moo.docs.comparison_page import render
from moo.evaluations.run_store import EvalRecord
from moo.studies.compare import METHOD_KEYS, _J_best, _J_paper_best
from tests.moo.docs.test_comparison_page import DATA


def _rec(i: int, J: float, ok: bool = True, **extra: object) -> EvalRecord:
    return EvalRecord(
        f"g0000-i{i:04d}", 0, i, np.zeros(4), J, 1.0, "simulated", ok, 0, 0.1, 0.0, None, extra
    )


def test_paper_J_is_the_best_held_J_on_the_ruler() -> None:
    recs = [
        _rec(0, 50.0, J_held=20.0, ruler=True),
        _rec(1, 40.0, J_held=30.0, ruler=True),
        _rec(2, 60.0, J_held=5.0),  # measured on the GA's step only
        _rec(3, 10.0, ok=False, J_held=1.0, ruler=True),  # infeasible
    ]
    assert _J_best(recs) == 40.0
    assert _J_paper_best(recs) == 20.0
    # an OCP run (no held elevator) and an older run have no paper's J
    assert _J_paper_best([_rec(0, 5.0, ruler=True)]) is None
    assert _J_best([_rec(0, 5.0, ok=False)]) is None
    assert {"J_best", "J_paper_best"} <= set(METHOD_KEYS)


def test_page_has_the_paper_J_column_only_with_the_key() -> None:
    old = render(DATA, "c.json", "c")
    assert "paper's J" not in old
    data = {"severities": DATA["severities"], "by_severity": {}}
    for key, c in DATA["by_severity"].items():
        methods = {}
        for name, m in c["methods"].items():
            paper = 123.5 if name.startswith("ga-") and name != "ga-control" else None
            methods[name] = {**m, "J_best": 456.25, "J_paper_best": paper}
        data["by_severity"][key] = {**c, "methods": methods}
    page = render(data, "c.json", "c")
    assert "| J best | J best, paper's J |" in page
    assert "The paper's J." in page
    rows = [line for line in page.splitlines() if line.count("|") == 14]  # strength tables
    assert any(r.startswith("| ga-baseline |") and r.endswith("| 456 | 124 |") for r in rows)
    assert any(r.startswith("| exact |") and r.endswith("| 456 | - |") for r in rows)
