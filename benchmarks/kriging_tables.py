"""The text of the Kriging benchmark, from its rows: tables, summaries and verdicts.

``bench_kriging.py`` prints these while it runs and writes its rows as JSON
(``bench_gek_database.py`` likewise its medians, :func:`format_gek_database`);
``render_results.py`` renders the same text into ``docs/results/benchmarks_kriging.md``
from the JSON (:func:`rows_from`), with :func:`gek_table` beside it.  Errors are grid
RMSE and max error in percent of the output's range, times in seconds.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, fields
from typing import Any

import numpy as np

OUTPUTS = ("CL", "CD", "Cm")
#: Measured anchors on the DATCOM data: best RMSE (% of range) per n and output.
ANCHOR_RMSE = {30: {"CL": 0.085, "CD": 0.58, "Cm": 0.26}, 60: {"CL": 0.089, "CD": 0.34, "Cm": 0.12}}
COND_TARGET = 1e10


@dataclass
class Row:
    """One (data set, n, method, output) result."""

    dataset: str
    n: int
    method: str
    output: str
    fit_s: float
    predict_10k_s: float
    rmse_pct: float
    max_pct: float
    cond: float
    info: str
    seed: int = 0


def best_of(rows: list[Row], prefix: str, ds: str, n: int, out: str, seed: int = 0) -> Row | None:
    """The row of the setting of one library with the lowest RMSE (one replicate)."""
    cand = [
        r
        for r in rows
        if r.dataset == ds
        and r.n == n
        and r.output == out
        and r.method.startswith(prefix)
        and r.seed == seed
    ]
    return min(cand, key=lambda r: r.rmse_pct) if cand else None


def format_table(rows: list[Row]) -> str:
    """Plain-text table of replicate 0, with ratios vs scikit-learn and the anchors.

    ``fit/skl``: fit time over that of the most accurate scikit-learn setting;
    ``RMSE/anc``: grid RMSE over the best anchor RMSE at that n (DATCOM only).
    """
    head = (
        f"{'data':8s} {'n':>3s} {'method':14s} {'out':3s} {'fit_s':>8s} {'pred10k_s':>9s} "
        f"{'RMSE%':>8s} {'max%':>8s} {'cond':>8s} {'fit/skl':>7s} {'RMSE/anc':>8s}"
    )
    lines = [head, "-" * len(head)]
    for r in (r for r in rows if r.seed == 0):
        skl = best_of(rows, "sklearn", r.dataset, r.n, r.output)
        ours = r.method.startswith("ours")
        ratio = f"{r.fit_s / skl.fit_s:7.2f}" if (skl and ours) else " " * 7
        anc = ANCHOR_RMSE.get(r.n, {}).get(r.output) if r.dataset == "datcom" else None
        ar = f"{r.rmse_pct / anc:8.2f}" if (anc and ours) else " " * 8
        lines.append(
            f"{r.dataset:8s} {r.n:3d} {r.method:14s} {r.output:3s} {r.fit_s:8.3f} "
            f"{r.predict_10k_s:9.4f} {r.rmse_pct:8.4f} {r.max_pct:8.3f} "
            f"{r.cond:8.1e} {ratio} {ar}"
        )
    return "\n".join(lines)


def format_summary(rows: list[Row]) -> str:
    """Per (data set, n, output): ours vs the best setting of each library."""
    head = (
        f"{'data':8s} {'n':>3s} {'out':3s} | {'ours RMSE%':>10s} {'skl best':>9s} "
        f"{'smt best':>9s} {'anchor':>7s} | {'ours fit':>8s} {'skl fit':>8s} "
        f"{'smt fit':>8s} | {'ours cond':>9s}"
    )
    lines = [head, "-" * len(head)]
    for ds, n, out in _keys(rows):
        o = best_of(rows, "ours", ds, n, out)
        s = best_of(rows, "sklearn", ds, n, out)
        m = best_of(rows, "smt", ds, n, out)
        anc = ANCHOR_RMSE.get(n, {}).get(out) if ds == "datcom" else None
        lines.append(
            f"{ds:8s} {n:3d} {out:3s} | {o.rmse_pct:10.4f} {s.rmse_pct:9.4f} {m.rmse_pct:9.4f} "
            f"{(f'{anc:7.3f}' if anc else '      -')} | {o.fit_s:8.3f} {s.fit_s:8.3f} "
            f"{m.fit_s:8.3f} | {o.cond:9.1e}"
        )
    return "\n".join(lines)


def _keys(rows: list[Row]) -> list[tuple[str, int, str]]:
    order = {"datcom": 0, "jsbsim": 1, "jsbsim3d": 2}
    return sorted(
        {(r.dataset, r.n, r.output) for r in rows},
        key=lambda t: (order.get(t[0], 9), t[1], OUTPUTS.index(t[2])),
    )


def _method_names(rows: list[Row]) -> list[str]:
    return list(dict.fromkeys(r.method for r in rows))


def format_spread(rows: list[Row]) -> str:
    """Median (and max) grid RMSE % over the Latin-hypercube replicates, per method."""
    methods = _method_names(rows)
    n_rep = len({r.seed for r in rows})
    head = f"{'data':8s} {'n':>3s} {'out':3s} " + " ".join(f"{m:>14s}" for m in methods)
    lines = [f"median [max] grid RMSE % over {n_rep} Latin hypercubes", head, "-" * len(head)]
    for ds, n, out in _keys(rows):
        cells = []
        for m in methods:
            v = [r.rmse_pct for r in _select(rows, ds, n, out, m)]
            cells.append(f"{np.median(v):.3f} [{max(v):.2f}]".rjust(14))
        lines.append(f"{ds:8s} {n:3d} {out:3s} " + " ".join(cells))
    bad = {m: sum(r.cond >= COND_TARGET for r in rows if r.method == m) for m in methods}
    tot = {m: sum(r.method == m for r in rows) for m in methods}
    lines.append(
        "fits with cond(R) >= 1e10: " + ", ".join(f"{m} {bad[m]}/{tot[m]}" for m in methods)
    )
    return "\n".join(lines)


def _select(
    rows: list[Row], ds: str, n: int, out: str, method: str | None = None, seed: int | None = None
) -> list[Row]:
    return [
        r
        for r in rows
        if (r.dataset, r.n, r.output) == (ds, n, out)
        and (method is None or r.method == method)
        and (seed is None or r.seed == seed)
    ]


def verdicts(rows: list[Row]) -> list[str]:
    """Target checks: RMSE vs the best anchor, fit time vs scikit-learn, cond < 1e10."""
    out = []
    for label in ("ours", "ours-loo", "ours-auto"):
        for n, anchors in ANCHOR_RMSE.items():
            for o, anc in anchors.items():
                r = _select(rows, "datcom", n, o, label)
                if not r:
                    continue
                r0 = [x for x in r if x.seed == 0][0].rmse_pct
                med = float(np.median([x.rmse_pct for x in r]))
                out.append(
                    f"RMSE {label:8s} datcom n={n} {o:2s}: {r0:.3f} % (median over "
                    f"replicates {med:.3f} %) vs anchor {anc:.3f} % -> "
                    f"{'MET' if r0 <= anc else 'NOT MET'}"
                )
        slower = []
        for ds, n, o in _keys(rows):
            mine = _select(rows, ds, n, o, label, 0)
            skl = best_of(rows, "sklearn", ds, n, o)
            if mine and skl and mine[0].fit_s > skl.fit_s:
                slower.append(f"{ds} n={n} {o} ({mine[0].fit_s:.3f} s vs {skl.fit_s:.3f} s)")
        out.append(
            f"fit time {label} vs the most accurate sklearn setting: "
            + ("never slower -> MET" if not slower else "slower in " + "; ".join(slower))
        )
        worst = max((x for x in rows if x.method == label), key=lambda x: x.cond)
        out.append(
            f"cond {label}: max {worst.cond:.2e} over all fits and replicates -> "
            f"{'MET' if worst.cond < COND_TARGET else 'NOT MET'} (target < 1e10)"
        )
    return out


#: The gradient-enhanced target: at least this much below the best library's median.
GEK_MARGIN = 0.20
#: Best SMT / scikit-learn median grid RMSE (%) over 5 Latin hypercubes on DATCOM, as
#: quoted from an earlier run (this run's own library medians are the fair ruler).
QUOTED_LIBRARY_MEDIAN = {
    15: {"CL": 0.278, "CD": 1.289, "Cm": 0.334},
    30: {"CL": 0.123, "CD": 0.673, "Cm": 0.258},
    60: {"CL": 0.087, "CD": 0.354, "Cm": 0.116},
}
LIBRARIES = ("sklearn", "smt")


def gek_verdicts(rows: list[Row], label: str = "ours-gek") -> list[str]:
    """Median grid RMSE of ``label`` over the replicates against (1 - GEK_MARGIN) x the
    lowest median of any scikit-learn or SMT setting, same data and samples (DATCOM)."""
    out = []
    for ds, n, o in _keys(rows):
        mine = [r.rmse_pct for r in _select(rows, ds, n, o, label)]
        if not mine:
            continue
        lib = {
            m: float(np.median([r.rmse_pct for r in _select(rows, ds, n, o, m)]))
            for m in _method_names(rows)
            if m.startswith(LIBRARIES) and _select(rows, ds, n, o, m)
        }
        best_m = min(lib, key=lib.get)
        target = (1.0 - GEK_MARGIN) * lib[best_m]
        med = float(np.median(mine))
        out.append(
            f"GEK {label} {ds} n={n} {o:2s}: median {med:.3f} % [{min(mine):.3f}, "
            f"{max(mine):.3f}] vs best library median {lib[best_m]:.3f} % ({best_m}); "
            f"target <= {target:.3f} % -> {'MET' if med <= target else 'NOT MET'} "
            f"({100.0 * (1.0 - med / lib[best_m]):+.0f} % below)"
        )
        quoted = QUOTED_LIBRARY_MEDIAN.get(n, {}).get(o) if ds == "datcom" else None
        if quoted is not None:
            ok = med <= (1.0 - GEK_MARGIN) * quoted
            out.append(
                f"    vs the quoted library median {quoted:.3f} %: "
                f"{100.0 * (1.0 - med / quoted):+.0f} % below -> {'MET' if ok else 'NOT MET'}"
            )
    return out


def format_casadi(rows: list[dict], extra: dict) -> str:
    """Plain-text table of the CasADi evaluation costs."""
    head = (
        f"{'function':22s} {'mode':11s} {'build_s':>8s} {'value_s':>8s} {'jac_s':>8s} "
        f"{'hess_s':>8s}"
    )
    lines = [head, "-" * len(head)]
    for r in rows:
        lines.append(
            f"{r['function']:22s} {r['mode']:11s} {r['build_s']:8.2f} "
            f"{r['value_s']:8.4f} {r['jacobian_s']:8.4f} {r['hessian_s']:8.4f}"
        )
    if extra:
        rm = ", ".join(f"{k} {v:.3f}" for k, v in extra["bspline_rmse_pct"].items())
        mx = ", ".join(f"{k} {v:.3f}" for k, v in extra["bspline_max_pct"].items())
        lines.append(
            f"bspline on the {extra['bspline_grid_points']}-point table grid vs the "
            f"PCHIP source, 50x50 grid: RMSE % {rm}; max % {mx}"
        )
    return "\n".join(lines)


def all_gek_verdicts(rows: list[Row], labels: Iterable[str]) -> list[str]:
    """:func:`gek_verdicts` of each gradient-enhanced method in ``labels`` that ran."""
    return [line for m in labels for line in gek_verdicts(rows, m)]


def rows_from(fits: Sequence[Mapping[str, Any]]) -> list[Row]:
    """The :class:`Row` objects of a result file's ``"fits"``."""
    names = {f.name for f in fields(Row)}
    return [Row(**{k: v for k, v in f.items() if k in names}) for f in fits]


def _median(rows: list[Row], ds: str, n: int, out: str, method: str) -> list[float]:
    return [r.rmse_pct for r in _select(rows, ds, n, out, method)]


def gek_table(rows: list[Row], labels: Sequence[str], compare: str = "ours-auto") -> str:
    """Markdown table, DATCOM: per n and output the best library median (and its setting),
    the quoted library median and its target, ``compare``'s median and each
    gradient-enhanced method's median [max] over the Latin hypercubes; the lowest
    gradient-enhanced median in bold."""
    labels = [m for m in labels if any(r.method == m for r in rows)]
    head = ["n", "out", "best library (median)", "quoted library median", "target", f"`{compare}`"]
    lines = [
        "| " + " | ".join(head + [f"`{m}`" for m in labels]) + " |",
        "|" + "---|" * (len(head) + len(labels)),
    ]
    for ds, n, o in _keys(rows):
        if ds != "datcom" or not labels:
            continue
        lib = {
            m: float(np.median(_median(rows, ds, n, o, m)))
            for m in _method_names(rows)
            if m.startswith(LIBRARIES) and _select(rows, ds, n, o, m)
        }
        best = min(lib, key=lib.get)
        quoted = QUOTED_LIBRARY_MEDIAN.get(n, {}).get(o)
        mine = _median(rows, ds, n, o, compare)
        gek = {m: _median(rows, ds, n, o, m) for m in labels}
        low = min(float(np.median(v)) for v in gek.values())
        cells = [
            str(n),
            o,
            f"{lib[best]:.3f} ({best})",
            "-" if quoted is None else f"{quoted:.3f}",
            "-" if quoted is None else f"{(1.0 - GEK_MARGIN) * quoted:.3f}",
            f"{np.median(mine):.3f}" if mine else "-",
        ]
        for v in gek.values():
            med = float(np.median(v))
            txt = f"{med:.3f}"
            cells.append((f"**{txt}**" if med == low else txt) + f" [{max(v):.2f}]")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


#: The builds of ``bench_gek_database.py``: ordinary Kriging (``gradient="off"``), the
#: per-output leave-one-out choice (``"auto"``) and its gradient-enhanced model alone
#: (what ``"on"`` gives), with their column labels.
DATABASE_MODES = ("off", "auto", "gek")
_DATABASE_LABELS = {"off": "off (Kriging)", "auto": "auto (LOO)", "gek": "gek (on)"}


def format_gek_database(doc: Mapping[str, Any]) -> str:
    """Plain-text table of a ``bench_gek_database.py`` result: per n and output the median
    over the replicates of the RMSE / max error (percent of the output's range on the
    independent test points) of each of :data:`DATABASE_MODES`, the median ratio of the
    ``auto`` to the ``off`` RMSE, and in how many replicates the LOO choice was GEK."""
    reps = doc["replicates"]
    head = "".join(f"{_DATABASE_LABELS[m]:>17s}" for m in DATABASE_MODES)
    lines = [
        f"{doc['source']}: {doc['n_test']} independent test points, medians over "
        f"{reps} Latin hypercubes (RMSE / max, % of range)",
        f"{'n':>4} {'out':4}{head}{'auto/off':>10}{'GEK chosen':>12}",
    ]
    for n, per in doc["medians"].items():
        for c, e in per.items():
            cells = "".join(
                f"{e[m]['rmse_pct']:>9.3f} /{e[m]['max_pct']:>6.2f}" for m in DATABASE_MODES
            )
            lines.append(
                f"{n:>4} {c:4}{cells}{e['rmse_ratio_auto_off']:>10.2f}"
                f"{e['gek_chosen']:>8d} of {reps}"
            )
    return "\n".join(lines)
