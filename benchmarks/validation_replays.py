"""JSBSim replays of the default optimum: the measured figures of ``docs/results/validation.md``.

Runs the public functions behind ``landing-opt solve`` and ``landing-opt validate`` and
writes what they give as one result file::

    python benchmarks/validation_replays.py [--work DIR] [--json-out FILE]

* For each aero database of :data:`DATABASES` (the default, inputs warped at the source's
  breakpoints, and the same build with ``warp = "none"``): the default scenario solved
  (:func:`moo.studies.solve.run_solve_study`, as ``landing-opt solve --out RUN``), then
  the run folder validated with each engine command
  (:func:`moo.studies.validate.validate_run`, as ``landing-opt validate RUN --closed-loop
  --breakdown --engine-command CMD``): open and closed loop against the plan, and the
  breakdown of the open-loop error into one model difference per row.
* What JSBSim's engine and elevator made of each open-loop replay's inputs (its N2norm
  and elevator position against the plan's), and the plan re-simulated in the
  optimizer's model with its control samples interpolated linearly instead of by
  :func:`ocp.validate.replay.plan_controls`.
* Which aerodynamic coefficient makes the database's error: the plan's controls flown by
  the symbolic model with one coefficient from the database (:class:`OneCoefficient`),
  and the database's coefficient errors along the plan.
* The closed loop (``n2`` feed-forward) around each database's solution with the gain
  sets of :data:`GAIN_SETS`.
* A trimmed still-air glide (:data:`GLIDE`) flown by the optimizer's symbolic model and by
  JSBSim at the latitudes of :data:`LATITUDES`, and JSBSim's apparent gravity there
  (:func:`ocp.validate.gravity.apparent_gravity`) and along the approach's heights.

Run folders go to ``--work`` (default: a temporary folder, removed afterwards).  The
tables below (:func:`replay_table`, :func:`breakdown_table`, ...) are printed at the end
and rendered into the page from the result file by ``render_results.py``.  Lengths m,
speeds m/s, angles deg, times s.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _results import add_json_out, provenance, save  # noqa: E402

#: The result file the page is rendered from (``--json-out`` it to renew the page).
SOURCE = "benchmarks/results/validation_replays.json"
#: Packages recorded beside ``_results.BASE_PACKAGES``.
PACKAGES = ("jsbsim",)
#: Aero databases solved and replayed: name -> ``[aero]`` keys set in the default scenario.
DATABASES: dict[str, dict[str, str]] = {"warped": {}, "unwarped": {"warp": "none"}}
#: What the page calls each database.
DATABASE_LABELS = {"warped": "warped inputs (default)", "unwarped": '`warp = "none"`'}
ENGINE_COMMANDS = ("n2", "throttle")
#: Validation targets: mode -> (max |dh| m, max |dV| m/s).
TARGETS = {"open_loop": (5.0, 1.0), "closed_loop": (1.0, 0.3)}
#: Closed-loop gain sets flown on each database's solution: label -> ``TrackingGains`` keys.
GAIN_SETS: dict[str, dict[str, float]] = {
    "default": {},
    "speed 0.15 / 0.03": {"k_V": 0.15, "k_Vi": 0.03},
    "speed 0.5 / 0.1": {"k_V": 0.5, "k_Vi": 0.1},
    "altitude 0.03 / 0.05": {"k_h": 0.03, "k_hdot": 0.05},
}
#: The trimmed still-air glide: airspeed (140 kt), path angle, height, duration.
GLIDE = {"V_mps": 140.0 * 1852.0 / 3600.0, "gamma_deg": -3.0, "h_m": 300.0, "duration_s": 20.0}
#: Replay latitudes of the glide and of the apparent gravity, deg.
LATITUDES = (0.0, 45.0, 47.0, 60.0)
#: Apparent gravity: height and airspeed of the table, and the heights along the approach.
GRAVITY_AT = {"h_m": 190.0, "V_mps": 72.0}
GRAVITY_HEIGHTS_M = (75.0, 190.0, 300.0)
#: Throttle below / above which the plan counts as at idle / at full throttle.
IDLE, FULL = 0.05, 0.95


# ------------------------------------------------------------------ measuring
def scenario_file(path: Path, aero: Mapping[str, str]) -> Path:
    """The default scenario with the ``[aero]`` keys ``aero`` set, written to ``path``."""
    from ocp.scenario import default_scenario_path

    text = default_scenario_path().read_text()
    head = "[aero]\n"
    if head not in text:
        raise ValueError(f"{default_scenario_path()}: no [aero] table")
    keys = "".join(f'{k} = "{v}"\n' for k, v in aero.items())
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text.replace(head, head + keys, 1))
    return path


def spans(t: Sequence[float], mask: Sequence[bool]) -> list[list[float]]:
    """``[[t_start, t_end], ...]`` of the runs of consecutive samples where ``mask`` holds."""
    out: list[list[float]] = []
    inside = False
    for ti, m in zip(t, mask, strict=True):
        if m and inside:
            out[-1][1] = float(ti)
        elif m:
            out.append([float(ti), float(ti)])
        inside = bool(m)
    return out


def solve(scenario_path: Path, run: Path) -> dict[str, Any]:
    """Solve the scenario into the run folder ``run``; its figures, lowest height, database
    and throttle."""
    from moo.studies.solve import run_solve_study
    from ocp.model.trajectory import Trajectory
    from ocp.scenario import load_scenario

    scenario = load_scenario(scenario_path)
    s = run_solve_study(scenario, run, plots=False)
    db = scenario.database()
    plan = Trajectory.from_csv(run / "solution.csv")
    th = plan["throttle"]
    return {
        "status": s.status,
        "J": s.J,
        "acc_max": s.acc_max,
        "iterations": s.iterations,
        "transcription": s.transcription,
        "resim_max_dh_m": s.resim_max_dh_m,
        "resim_max_dV_mps": s.resim_max_dV_mps,
        "h_min_m": float(plan["h"].min()),
        "database": {"n_samples": db.n_samples, "warp": scenario.aero.warp},
        "idle_spans_s": spans(plan.t, th < IDLE),
        "full_spans_s": spans(plan.t, th > FULL),
    }


def validate(run: Path, engine_command: str) -> dict[str, Any]:
    """``landing-opt validate RUN --closed-loop --breakdown --engine-command CMD``'s figures."""
    from moo.studies.validate import validate_run
    from ocp.validate.replay import ReplayOptions

    res = validate_run(
        run,
        closed_loop=True,
        with_breakdown=True,
        plots=False,
        out_dir=run / f"validation_{engine_command}",
        options=ReplayOptions(engine_command=engine_command),
    )
    out = res.to_json()
    del out["files"]
    return out


def engine_inputs(run: Path, engine_command: str) -> dict[str, Any]:
    """What JSBSim's engine and elevator made of the open-loop replay's inputs
    (``RUN/validation_CMD/jsbsim_solution.csv`` against the plan): the largest
    ``|N2norm_JSBSim - N2norm_plan|`` with its sign and time, and the largest
    ``|elevator position - plan's elevator|``, rad."""
    import numpy as np

    from ocp.model.trajectory import Trajectory
    from ocp.validate.replay import plan_controls

    plan = Trajectory.from_csv(run / "solution.csv")
    flown = Trajectory.from_csv(run / f"validation_{engine_command}" / "jsbsim_solution.csv")
    t = np.asarray(flown.t, float)
    t_plan = np.asarray(plan.t, float) - float(plan.t[0])
    dp = np.asarray(flown["power"], float) - np.interp(t, t_plan, np.asarray(plan["power"]))
    k = int(np.argmax(np.abs(dp)))
    de = np.asarray(flown["delta_e"], float) - plan_controls(plan)(t)[:, 0]
    return {
        "max_dpower": float(abs(dp[k])),
        "dpower_at_max": float(dp[k]),
        "t_max_dpower_s": float(t[k]),
        "max_delta_e_error_rad": float(np.max(np.abs(de))),
    }


def linear_controls(run: Path) -> dict[str, float]:
    """The plan re-simulated in the optimizer's own model (CVODES, the scenario's wind,
    every 0.1 s) with the solution CSV's control samples interpolated linearly, against
    the plan: what :func:`ocp.validate.replay.plan_controls`'s parabolas avoid (the
    breakdown's ``transcription`` row is the same with them)."""
    import numpy as np

    from ocp.model.dynamics import LongitudinalDynamics
    from ocp.model.simulate import ControlHistory, Simulator
    from ocp.model.trajectory import Trajectory
    from ocp.scenario import load_scenario
    from ocp.validate.compare import deviation

    plan = Trajectory.from_csv(run / "solution.csv")
    scenario = load_scenario(run / "scenario.toml")
    t = np.asarray(plan.t, float) - float(plan.t[0])
    keep = np.concatenate([[True], np.diff(t) > 1e-12])
    u = ControlHistory(t[keep], np.asarray(plan.controls, float)[keep], kind="linear")
    tg = np.linspace(0.0, t[-1], int(round(t[-1] / 0.1)) + 1)
    sim = Simulator(LongitudinalDynamics(scenario.aircraft(), wind=scenario.wind()))
    d = deviation(plan, sim.run(plan.states[0], tg, u))
    return {"max_dh_m": d.max_dh_m, "max_dV_mps": d.max_dV_mps}


#: The aerodynamic coefficients in the order an ``AeroModel`` returns them.
COEFFICIENTS = ("CL", "CD", "Cm")


@dataclass(frozen=True)
class OneCoefficient:
    """Aerodynamics with the coefficient ``COEFFICIENTS[index]`` from ``source`` and the
    others from ``base`` (an ``ocp.model.aircraft.AeroModel``; numbers and CasADi)."""

    base: Any
    source: Any
    index: int

    def __call__(self, alpha, mach, delta_e, q_hat, alpha_dot_hat, h_agl):  # noqa: ANN001, ANN204, D102
        a = self.base(alpha, mach, delta_e, q_hat, alpha_dot_hat, h_agl)
        b = self.source(alpha, mach, delta_e, q_hat, alpha_dot_hat, h_agl)
        return tuple(b[i] if i == self.index else a[i] for i in range(3))


def aero_coefficients(run: Path) -> dict[str, Any]:
    """Which coefficient of the aero database makes its error (the breakdown's
    ``aero_database`` row): the plan's controls (:func:`~ocp.validate.replay.plan_controls`)
    flown in the scenario's wind (CVODES, every 0.1 s) by the symbolic model with one
    coefficient from the database, against the symbolic model: max |dh|, |dV| and final dh
    per coefficient; and the database's coefficients minus the symbolic ones at the plan's
    states and controls (mean, and mean relative for CL and CD)."""
    import numpy as np

    from ocp.model.dynamics import LongitudinalDynamics
    from ocp.model.simulate import Simulator
    from ocp.model.trajectory import Trajectory
    from ocp.scenario import load_scenario
    from ocp.validate.compare import deviation
    from ocp.validate.replay import plan_controls

    plan = Trajectory.from_csv(run / "solution.csv")
    scenario = load_scenario(run / "scenario.toml")
    wind, db, exact = scenario.wind(), scenario.aircraft(), scenario.base_aircraft()
    t = np.asarray(plan.t, float) - float(plan.t[0])
    tg = np.linspace(0.0, t[-1], int(round(t[-1] / 0.1)) + 1)
    u, x0 = plan_controls(plan), plan.states[0]
    ref = Simulator(LongitudinalDynamics(exact, wind=wind)).run(x0, tg, u)
    flights = {}
    for i, name in enumerate(COEFFICIENTS):
        ac = exact.with_aero(OneCoefficient(exact.aero, db.aero, i))
        d = deviation(ref, Simulator(LongitudinalDynamics(ac, wind=wind)).run(x0, tg, u))
        flights[name] = {k: getattr(d, k) for k in ("max_dh_m", "max_dV_mps", "final_dh_m")}
    _, y_db = LongitudinalDynamics(db, wind=wind).evaluate(plan.states, plan.controls)
    _, y_ex = LongitudinalDynamics(exact, wind=wind).evaluate(plan.states, plan.controls)
    errors = {}
    for name in COEFFICIENTS:
        diff = np.asarray(y_db[name]) - np.asarray(y_ex[name])
        errors[name] = {"mean": float(np.mean(diff))}
        if name != "Cm":  # Cm crosses zero: no relative error
            errors[name]["mean_relative"] = float(np.mean(diff / np.asarray(y_ex[name])))
    return {"one_from_database": flights, "database_minus_symbolic": errors}


def gain_sweep(run: Path) -> list[dict[str, Any]]:
    """The closed loop around the run's solution (``n2`` feed-forward) per gain set."""
    from dataclasses import asdict

    from ocp.model.trajectory import Trajectory
    from ocp.scenario import load_scenario
    from ocp.validate.closed_loop import TrackingController, TrackingGains
    from ocp.validate.compare import deviation
    from ocp.validate.replay import replay

    plan = Trajectory.from_csv(run / "solution.csv")
    wind = load_scenario(run / "scenario.toml").wind()
    out = []
    for label, keys in GAIN_SETS.items():
        gains = TrackingGains(**keys)
        flown = replay(plan, wind, law=TrackingController(plan, gains)).trajectory
        d = deviation(plan, flown)
        out.append(
            {
                "label": label,
                "gains": asdict(gains),
                "max_dh_m": d.max_dh_m,
                "max_dV_mps": d.max_dV_mps,
                "max_dtheta_deg": d.max_dtheta_deg,
                "throttle_range": [float(flown["throttle"].min()), float(flown["throttle"].max())],
            }
        )
    return out


def still_air() -> dict[str, Any]:
    """The trimmed glide in the optimizer's model and in JSBSim at each latitude, and
    JSBSim's apparent gravity at each latitude and along the approach's heights."""
    import numpy as np

    from ocp.jsbsim.b737 import load_jsbsim_737
    from ocp.model.dynamics import LongitudinalDynamics
    from ocp.model.simulate import ControlHistory, Simulator
    from ocp.model.trim import trim_glide
    from ocp.validate.compare import deviation
    from ocp.validate.gravity import apparent_gravity
    from ocp.validate.replay import DEFAULT_LAT_DEG, ReplayOptions, replay

    ac = load_jsbsim_737()
    dyn = LongitudinalDynamics(ac)
    tr = trim_glide(dyn, GLIDE["V_mps"], np.radians(GLIDE["gamma_deg"]), GLIDE["h_m"])
    t = np.linspace(0.0, GLIDE["duration_s"], int(GLIDE["duration_s"] / 0.1) + 1)
    model = Simulator(dyn).run(tr.state, t, ControlHistory.constant(tr.control), wind_scale=0.0)
    rows = []
    for lat in LATITUDES:
        flown = replay(model, None, ReplayOptions(lat_deg=lat)).trajectory
        d = deviation(model, flown)
        g = apparent_gravity(lat, GRAVITY_AT["h_m"], GRAVITY_AT["V_mps"])
        rows.append({"lat_deg": lat, "apparent_gravity_mps2": g, **d.as_dict()})
    V = GRAVITY_AT["V_mps"]
    along = [
        {"h_m": h, "apparent_gravity_mps2": apparent_gravity(DEFAULT_LAT_DEG, h, V)}
        for h in GRAVITY_HEIGHTS_M
    ]
    return {
        "glide": GLIDE,
        "gravity_at": GRAVITY_AT,
        "g0_mps2": float(dyn.g0),
        "default_lat_deg": DEFAULT_LAT_DEG,
        "latitudes": rows,
        "along_approach": along,
    }


def measure(work: Path) -> dict[str, Any]:
    """Every figure of the page (see the module docstring); run folders under ``work``."""
    from ocp.validate.compare import BREAKDOWN_ROWS

    databases = {}
    for name, aero in DATABASES.items():
        run = work / name
        path = scenario_file(work / f"scenario_{name}.toml", aero)
        print(f"{name}: solving the default scenario into {run}", flush=True)
        entry = {"aero": aero, "solve": solve(path, run), "replays": {}}
        for cmd in ENGINE_COMMANDS:
            print(f"{name}: validating with engine command {cmd}", flush=True)
            entry["replays"][cmd] = validate(run, cmd)
            entry["replays"][cmd]["inputs"] = engine_inputs(run, cmd)
        entry["linear_controls"] = linear_controls(run)
        entry["coefficients"] = aero_coefficients(run)
        print(f"{name}: closed loop with each gain set", flush=True)
        entry["gain_sets"] = gain_sweep(run)
        databases[name] = entry
    print("still-air glide and apparent gravity", flush=True)
    return {
        "databases": databases,
        "breakdown_rows": dict(BREAKDOWN_ROWS),
        "targets": {k: {"max_dh_m": v[0], "max_dV_mps": v[1]} for k, v in TARGETS.items()},
        "still_air": still_air(),
    }


# ------------------------------------------------------------------ the tables
def _g(x: float, digits: int = 3) -> str:
    return f"{x:.{digits}g}"


def _db(result: Mapping[str, Any], name: str) -> str:
    d = result["databases"][name]["solve"]["database"]
    return f"{DATABASE_LABELS[name]}, {d['n_samples']} samples"


def _figures(r: Mapping[str, Any]) -> str:
    return (
        f"{_g(r['max_dh_m'])} m | {_g(r['max_dV_mps'])} m/s | {_g(r['max_dtheta_deg'])} deg | "
        f"{r['J_opt']:.4g} -> {r['J_jsbsim']:.4g} | "
        f"{r['acc_max_opt']:.3f} -> {r['acc_max_jsbsim']:.3f}"
    )


def _spans(s: Sequence[Sequence[float]]) -> str:
    return ", ".join(f"{a:.0f}-{b:.0f} s" for a, b in s) or "never"


def run_lines(result: Mapping[str, Any]) -> list[str]:
    """One line per database: the solve it was replayed from."""
    out = []
    for name, entry in result["databases"].items():
        s = entry["solve"]
        out.append(
            f"- {_db(result, name)}: {s['transcription']}, {s['status']} in "
            f"{s['iterations']} iterations; J = {s['J']:.4g}, acc_max = {s['acc_max']:.3f} "
            f"m/s^2; re-simulation {_g(s['resim_max_dh_m'])} m / "
            f"{_g(s['resim_max_dV_mps'])} m/s; lowest height {s['h_min_m']:.1f} m; throttle "
            f"below {IDLE:g} at t = {_spans(s['idle_spans_s'])}, above {FULL:g} at t = "
            f"{_spans(s['full_spans_s'])}."
        )
    return out


def replay_table(result: Mapping[str, Any]) -> list[str]:
    """Every replay of the solutions (open and closed loop, each engine command, each
    database), after the still-air glide at the default latitude."""
    sa = result["still_air"]
    glide = next(r for r in sa["latitudes"] if r["lat_deg"] == sa["default_lat_deg"])
    gl = sa["glide"]
    lines = [
        "| replay | database | max \\|dh\\| | max \\|dV\\| | max \\|dtheta\\| | J | acc_max |",
        "| --- | --- | --- | --- | --- | --- | --- |",
        f"| trimmed still-air glide, {gl['duration_s']:g} s, vs `ocp.model.simulate` | "
        f"symbolic | {_g(glide['max_dh_m'])} m | {_g(glide['max_dV_mps'])} m/s | "
        f"{_g(glide['max_dtheta_deg'])} deg | - | - |",
    ]
    for name, entry in result["databases"].items():
        for mode in ("open_loop", "closed_loop"):
            for cmd in ENGINE_COMMANDS:
                chosen = entry["replays"][cmd]["chosen"]
                r = chosen if mode == "open_loop" else chosen["closed_loop"]
                how = (
                    f"open loop, engine command `{cmd}`"
                    if mode == "open_loop"
                    else f"closed loop, `{cmd}` feed-forward"
                )
                lines.append(f"| {how} | {_db(result, name)} | {_figures(r)} |")
    return lines


def inputs_table(result: Mapping[str, Any]) -> list[str]:
    """Per database and engine command (open loop): JSBSim's N2norm against the plan's
    and its elevator position against the plan's elevator; then the re-simulation with
    the control samples interpolated linearly against the breakdown's transcription row."""
    lines = [
        "| database | engine command | max \\|N2norm JSBSim - plan\\| | at t | JSBSim minus "
        "plan there | max \\|elevator - plan\\| |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for name, entry in result["databases"].items():
        for cmd in ENGINE_COMMANDS:
            r = entry["replays"][cmd]["inputs"]
            lines.append(
                f"| {_db(result, name)} | `{cmd}` | {_g(r['max_dpower'], 2)} | "
                f"{r['t_max_dpower_s']:.1f} s | {r['dpower_at_max']:+.2g} | "
                f"{_g(r['max_delta_e_error_rad'], 2)} rad |"
            )
    lines.append("")
    for name, entry in result["databases"].items():
        lin = entry["linear_controls"]
        hs = entry["replays"][ENGINE_COMMANDS[0]]["breakdown"]["transcription"]
        lines.append(
            f"Re-simulated in the optimizer's model, {_db(result, name)}: max |dh| "
            f"{_g(lin['max_dh_m'])} m with the control samples interpolated linearly, "
            f"{_g(hs['max_dh_m'])} m with the parabola of each interval (transcription row)."
        )
    return lines


def coefficients_table(result: Mapping[str, Any]) -> list[str]:
    """Per database and coefficient: the symbolic model with that coefficient from the
    database against the symbolic model (the plan's controls), and the database's mean
    error of it along the plan."""
    lines = [
        "| database | coefficient | flown from the database: max \\|dh\\| / max \\|dV\\| "
        "(final dh) | database minus symbolic along the plan: mean |",
        "| --- | --- | --- | --- |",
    ]
    for name, entry in result["databases"].items():
        c = entry["coefficients"]
        for coef in COEFFICIENTS:
            f, e = c["one_from_database"][coef], c["database_minus_symbolic"][coef]
            rel = f" ({100 * e['mean_relative']:+.2g} %)" if "mean_relative" in e else ""
            lines.append(
                f"| {_db(result, name)} | {coef} | {_g(f['max_dh_m'])} m / "
                f"{_g(f['max_dV_mps'])} m/s (final {f['final_dh_m']:+.2f} m) | "
                f"{e['mean']:+.2g}{rel} |"
            )
    return lines


def verdict_lines(result: Mapping[str, Any]) -> list[str]:
    """Each replay of the solutions against the targets of its mode (met / not met)."""
    out = []
    for mode, tgt in result["targets"].items():
        what = mode.replace("_", " ")
        out.append(
            f"{what} target: max |dh| <= {tgt['max_dh_m']:g} m, max |dV| <= "
            f"{tgt['max_dV_mps']:g} m/s"
        )
        for name, entry in result["databases"].items():
            for cmd in ENGINE_COMMANDS:
                chosen = entry["replays"][cmd]["chosen"]
                r = chosen if mode == "open_loop" else chosen["closed_loop"]
                missed = [
                    k.split("_")[1]
                    for k in ("max_dh_m", "max_dV_mps")
                    if not r[k] <= tgt[k]  # a NaN misses too
                ]
                verdict = "met" if not missed else "NOT met (" + ", ".join(missed) + ")"
                out.append(
                    f"  {name:<9} {cmd:<8}: {_g(r['max_dh_m'])} m / "
                    f"{_g(r['max_dV_mps'])} m/s: {verdict}"
                )
    return out


def breakdown_table(result: Mapping[str, Any]) -> list[str]:
    """The breakdown rows (max |dh| / max |dV| and final dh) per database and engine
    command, and each column's sum of the final altitude errors against its total's."""
    cols = [(n, c) for n in result["databases"] for c in ENGINE_COMMANDS]
    parts = {(n, c): result["databases"][n]["replays"][c]["breakdown"] for n, c in cols}
    head = " | ".join(f"{n}, `{c}`" for n, c in cols)
    lines = [
        f"| row | what differs | {head} |",
        "| --- | --- |" + " --- |" * len(cols),
    ]
    for row, what in result["breakdown_rows"].items():
        cells = " | ".join(
            f"{_g(parts[k][row]['max_dh_m'])} m / {_g(parts[k][row]['max_dV_mps'])} m/s "
            f"(final {parts[k][row]['final_dh_m']:+.2f} m)"
            for k in cols
        )
        lines.append(f"| {row} | {what} | {cells} |")
    sums = " | ".join(
        f"{sum(v['final_dh_m'] for r, v in parts[k].items() if r != 'total'):+.2f} m" for k in cols
    )
    lines.append(f"| sum of the rows' final dh | | {sums} |")
    return lines


def gains_table(result: Mapping[str, Any]) -> list[str]:
    """The closed loop (``n2`` feed-forward) per database and gain set."""
    lines = [
        "| database | gains | k_V / k_Vi | k_h / k_hdot | max \\|dh\\| | max \\|dV\\| "
        "| max \\|dtheta\\| | throttle range |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for name, entry in result["databases"].items():
        for r in entry["gain_sets"]:
            g, (lo, hi) = r["gains"], r["throttle_range"]
            lines.append(
                f"| {_db(result, name)} | {r['label']} | {g['k_V']:g} / {g['k_Vi']:g} | "
                f"{g['k_h']:g} / {g['k_hdot']:g} | {_g(r['max_dh_m'])} m | "
                f"{_g(r['max_dV_mps'])} m/s | {_g(r['max_dtheta_deg'])} deg | {lo:.2f}-{hi:.2f} |"
            )
    return lines


def latitude_table(result: Mapping[str, Any]) -> list[str]:
    """JSBSim's apparent gravity and the still-air glide's error per replay latitude,
    then the apparent gravity along the approach's heights at the default latitude."""
    sa = result["still_air"]
    g0, at = sa["g0_mps2"], sa["gravity_at"]
    lines = [
        f"| latitude | apparent gravity at {at['h_m']:g} m, {at['V_mps']:g} m/s | vs g0 = "
        f"{g0:g} | glide max \\|dh\\| | glide max \\|dV\\| |",
        "| --- | --- | --- | --- | --- |",
    ]
    for r in sa["latitudes"]:
        g = r["apparent_gravity_mps2"]
        lines.append(
            f"| {r['lat_deg']:g} deg | {g:.6f} m/s^2 | {100 * (g - g0) / g0:+.3f} % | "
            f"{_g(r['max_dh_m'])} m | {_g(r['max_dV_mps'])} m/s |"
        )
    ref = next(r for r in sa["along_approach"] if r["h_m"] == at["h_m"])
    along = ", ".join(
        f"{r['h_m']:g} m {r['apparent_gravity_mps2'] - ref['apparent_gravity_mps2']:+.1e}"
        for r in sa["along_approach"]
        if r is not ref
    )
    lines += [
        "",
        f"Along the approach at {sa['default_lat_deg']:g} deg, against {at['h_m']:g} m: "
        f"{along} m/s^2.",
    ]
    return lines


def parser() -> argparse.ArgumentParser:
    """The command line of the script."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--work",
        type=Path,
        default=None,
        help="folder for the run folders (default: a temporary folder, removed)",
    )
    add_json_out(ap)
    return ap


def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    if args.work is not None and args.work.exists() and not args.work.is_dir():
        print(f"--work {args.work}: not a folder", file=sys.stderr)
        return 2
    prov = provenance(PACKAGES)
    if args.work is None:
        with tempfile.TemporaryDirectory(prefix="validation_replays_") as tmp:
            result = measure(Path(tmp))
    else:
        result = measure(args.work)
    for lines in (
        run_lines(result),
        replay_table(result),
        inputs_table(result),
        verdict_lines(result),
        breakdown_table(result),
        coefficients_table(result),
        gains_table(result),
        latitude_table(result),
    ):
        print("\n" + "\n".join(lines))
    save(args.json_out, "validation_replays", prov, result)
    return 0


if __name__ == "__main__":
    sys.exit(main())
