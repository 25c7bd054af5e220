"""``landing-opt guidance fly``: one method flown in JSBSim, plotted over the others.

The wind is the scenario's own (default: perfect sensors in smooth air) or draw ``draw`` of
a Monte Carlo seed (:func:`ocp.guidance.draws.microburst_draw`, the same draw ``landing-opt
guidance montecarlo`` flies, with that draw's sensors and turbulence).  Every method starts
from the trimmed approach; the plans of ``open-loop-optimal`` and ``robust-plan`` are made
here when one of them is flown.
Writes ``OUT/flights.png`` (the chosen method first, the others over it, crashes marked),
``OUT/<method>.csv`` (the JSBSim trajectory of each flight) and ``OUT/summary.json``.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from moo.evaluations.guidance import (
    METHODS,
    FlightTask,
    GuidanceSpec,
    flight_context,
    make_plans,
    parse_methods,
    record_of,
)
from moo.figures.guidance import plot_guided_flights
from ocp.config import ConfigError
from ocp.guidance.draws import microburst_draw
from ocp.guidance.outcome import threshold_x_m
from ocp.scenario import Scenario

__all__ = ["FlyResult", "fly_methods"]


@dataclass(frozen=True)
class FlyResult:
    """The flights of ``guidance fly``; ``to_json()`` is its ``--json`` object."""

    method: str
    wind: dict[str, Any]
    flights: dict[str, dict[str, Any]]
    run_dir: Path
    files: tuple[str, ...]

    def to_json(self) -> dict[str, Any]:
        chosen = self.flights[self.method]
        return {
            "method": self.method,
            **{
                k: chosen[k]
                for k in (
                    "crashed",
                    "crash_reason",
                    "stabilized",
                    "h_margin_m",
                    "h_contact_min_m",
                    "h_cg_min_m",
                )
            },
            "J": chosen["J"],
            "acc_max": chosen["acc_max"],
            "wind": self.wind,
            "others": {m: f for m, f in self.flights.items() if m != self.method},
            "run_dir": str(self.run_dir),
            "files": list(self.files),
        }


def fly_methods(
    scenario: Scenario,
    method: str,
    out: str | Path,
    *,
    others: str | None = None,
    draw: int | None = None,
    seed: int = 0,
) -> FlyResult:
    """Fly ``method`` and ``others`` (default: every method) through the scenario's wind,
    or through Monte Carlo draw ``draw`` of ``seed``; write the figure and trajectories."""
    if method not in METHODS:
        raise ConfigError(f"--method {method!r}: unknown; allowed {', '.join(METHODS)}")
    if draw is not None and draw < 0:
        raise ConfigError(f"--draw {draw}: must be an integer >= 0")
    if seed < 0:
        raise ConfigError(f"--seed {seed}: must be an integer >= 0")
    rest = [m for m in parse_methods(others) if m != method]
    names = [method, *rest]
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise ValueError(f"--out {out}: is a file, not a folder")
    out.mkdir(parents=True, exist_ok=True)
    spec = GuidanceSpec(
        dict(scenario.raw), str(scenario.source), seed, plans=make_plans(scenario, names)
    )
    ctx = flight_context(spec)
    ap = scenario.approach
    if draw is None:
        wind = scenario.wind()
        wind_doc = {"source": "scenario", "model": wind.describe()}
    else:
        d = microburst_draw(draw, seed, ap.x0, threshold_x_m(ap.x0, ap.h0, ap.glide_slope))
        wind = d.wind()
        wind_doc = {"source": "draw", "seed": seed, **d.to_dict()}
    flights, records, files = {}, {}, []
    for m in names:
        f = ctx.fly(m, wind, None if draw is None else ctx.sensors(draw))
        flights[m] = f
        rec = record_of(FlightTask(draw or 0, m), f, ctx, 0.0).to_json()
        rec.pop("nmpc", None)
        records[m] = {k: rec[k] for k in rec if k not in ("key", "draw", "method", "time_s")}
        csv = out / f"{m}.csv"
        f.trajectory.to_csv(csv)
        files.append(str(csv))
    fig = out / "flights.png"
    st = ctx.start
    title = f"{method} over the others; wind: " + (
        "the scenario's" if draw is None else f"draw {draw} of seed {seed} ({wind_doc['family']})"
    )
    plot_guided_flights(
        flights,
        fig,
        (ap.x0, ap.h0, ap.glide_slope),
        st.x_threshold_m,
        st.reference.V_ref_mps,
        st.alpha_stall_rad,
        title=title,
    )
    result = FlyResult(method, wind_doc, records, out, (str(fig), *files))
    (out / "summary.json").write_text(json.dumps(result.to_json(), indent=2, default=str) + "\n")
    return result
