"""The single-car sweep across the cycle against the perfect-information fuel bound, and
the ``glosa-core sumo-bound`` command (``docs/sumo.md``, "Perfect-information bound").

For each departure time (every 5 s of the 70 s cycle by default) ONE car drives the
scenario's approach in SUMO, once per mode (glosa_core's advice, no advice, SUMO's device
held to the limit), with no other traffic. SUMO's emission output gives the car's state
and fuel rate at every step. The stretch runs from the first step at which the car is
inside the advice range (``range_m`` before the stop line) to ``after_line_m`` after the
line; its fuel is the sum of SUMO's per-step fuel over the steps that start in the
stretch. The bound (:func:`glosa_core.sumo.bound.fuel_bound`) starts from the same state
(SUMO time, position, speed) and counts the same steps, so the two are compared like for
like; each mode gets the bound of its own car's entry state.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import statistics
import sys
import tempfile
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Final, final
from xml.etree import ElementTree as ET

import numpy as np

from glosa_core._check import check_positive
from glosa_core._command import CliError, check_output_path, naming, run_command
from glosa_core.errors import InvalidInputError
from glosa_core.sumo.advisors import DEFAULT_RANGE_M
from glosa_core.sumo.bound import BoundProblem, FixedSignal, fuel_bound, profile_fuel_mg
from glosa_core.sumo.fuel import FuelTable, SpeedGrid, fuel_table
from glosa_core.sumo.run import Mode, RunConfig, run_mode
from glosa_core.sumo.scenario import (
    APPROACH_EDGE,
    APPROACH_LANE,
    EXIT_EDGE,
    PlanKind,
    Scenario,
    SignalPlan,
    fixed_40_scenario,
    fixed_time_scenario,
)
from glosa_core.sumo.scenario_files import ScenarioFiles, write_scenario

__all__ = [
    "DEFAULT_AFTER_LINE_M",
    "DEFAULT_DEPARTURES_S",
    "SweepRow",
    "Trajectory",
    "format_sweep",
    "model_fuel_g",
    "read_trajectory",
    "single_car_scenario",
    "stretch_fuel",
    "stretch_steps",
    "summarize_sweep",
    "sumo_bound_main",
    "sweep",
]

DEFAULT_AFTER_LINE_M: Final = 200.0
DEFAULT_DEPARTURES_S: Final = tuple(float(t) for t in range(0, 70, 5))
_DEFAULT_MODES: Final = (Mode.GLOSA_CORE, Mode.NONE, Mode.SUMO_GLOSA_LIMIT)
_PLANS: Final = {
    "fixed": fixed_time_scenario().plan,
    "fixed40": fixed_40_scenario().plan,
}
_CAR: Final = "m0000"
_MG_PER_G: Final = 1000.0
_EXIT_NO_SUMO: Final = 3
_TARGET_RATIO: Final = 1.03  # issue 16: within 3 % of the bound
_TRACE_MAX_STEPS: Final = 64


def single_car_scenario(plan: SignalPlan, depart_s: float, *, name: str = "bound") -> Scenario:
    """One car on the approach, departing at ``depart_s`` (SUMO time), nobody else.

    >>> s = single_car_scenario(SignalPlan(kind=PlanKind.FIXED), 15.0)
    >>> (s.main_vehicles, s.cross_vehicles, s.first_depart_s)
    (1, 0, 15.0)
    """
    return Scenario(
        name=name, plan=plan, main_vehicles=1, cross_vehicles=0, first_depart_s=depart_s
    )


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class Trajectory:
    """One car's steps from SUMO's emission output: time (s, the end of each step), route
    position (m from the start of the approach), speed (m/s) and fuel rate (mg/s)."""

    time_s: tuple[float, ...]
    position_m: tuple[float, ...]
    speed_mps: tuple[float, ...]
    fuel_mg_s: tuple[float, ...]


def _lane_offsets(net_file: Path) -> dict[str, float]:
    # Route position of the start of each lane the main route uses: the approach, the
    # junction's internal lane(s) of the approach's connection, the exit.
    root = ET.parse(net_file).getroot()
    lengths = {str(lane.get("id")): float(lane.get("length", "nan")) for lane in root.iter("lane")}
    offsets = {APPROACH_LANE: 0.0}
    at = lengths[APPROACH_LANE]
    lane = APPROACH_LANE
    for _ in range(8):  # the chain of internal lanes to the exit edge
        via = next(
            (
                c
                for c in root.iter("connection")
                if f"{c.get('from')}_{c.get('fromLane')}" == lane
                and c.get("via")
                and (c.get("from") == APPROACH_EDGE or str(c.get("from")).startswith(":"))
            ),
            None,
        )
        if via is None:
            break
        lane = str(via.get("via"))
        offsets[lane] = at
        at += lengths[lane]
    offsets[f"{EXIT_EDGE}_0"] = at
    return offsets


def read_trajectory(emission_file: Path, net_file: Path, vehicle_id: str = _CAR) -> Trajectory:
    """The car's steps from SUMO's ``--emission-output`` (see :class:`Trajectory`)."""
    offsets = _lane_offsets(net_file)
    ts: list[float] = []
    xs: list[float] = []
    vs: list[float] = []
    fs: list[float] = []
    for _, el in ET.iterparse(emission_file, events=("end",)):
        if el.tag != "timestep":
            continue
        for veh in el.iter("vehicle"):
            if veh.get("id") != vehicle_id:
                continue
            lane = str(veh.get("lane"))
            if lane not in offsets:
                raise RuntimeError(f"{emission_file}: {vehicle_id} on unexpected lane {lane}")
            ts.append(float(el.get("time", "nan")))
            xs.append(offsets[lane] + float(veh.get("pos", "nan")))
            vs.append(float(veh.get("speed", "nan")))
            fs.append(float(veh.get("fuel", "nan")))
        el.clear()
    if not ts:
        raise RuntimeError(f"{emission_file}: no steps of {vehicle_id}")
    return Trajectory(
        time_s=tuple(ts), position_m=tuple(xs), speed_mps=tuple(vs), fuel_mg_s=tuple(fs)
    )


def stretch_steps(trajectory: Trajectory, start_m: float, end_m: float) -> range:
    """The steps over the stretch: from the one after the first record inside ``[start_m,
    ...)`` to the one that ends at or beyond ``end_m`` (the steps the bound counts).

    >>> t = Trajectory(time_s=(0.0, 1.0, 2.0, 3.0), position_m=(0.0, 10.0, 20.0, 30.0),
    ...     speed_mps=(10.0,) * 4, fuel_mg_s=(1000.0, 2000.0, 3000.0, 4000.0))
    >>> stretch_steps(t, 5.0, 25.0)
    range(2, 4)
    """
    xs = trajectory.position_m
    first = next((i for i, x in enumerate(xs) if x >= start_m), None)
    last = next((i for i, x in enumerate(xs) if x >= end_m), None)
    if first is None or last is None:
        raise InvalidInputError("trajectory", f"a drive over [{start_m}, {end_m}] m", xs[-1])
    return range(first + 1, last + 1)


def stretch_fuel(
    trajectory: Trajectory, start_m: float, end_m: float, step_s: float
) -> tuple[int, float]:
    """The index of the first record inside the stretch and SUMO's fuel (g) over it
    (:func:`stretch_steps`).

    >>> t = Trajectory(time_s=(0.0, 1.0, 2.0, 3.0), position_m=(0.0, 10.0, 20.0, 30.0),
    ...     speed_mps=(10.0,) * 4, fuel_mg_s=(1000.0, 2000.0, 3000.0, 4000.0))
    >>> stretch_fuel(t, 5.0, 25.0, 1.0)
    (1, 7.0)
    """
    steps = stretch_steps(trajectory, start_m, end_m)
    total = math.fsum(trajectory.fuel_mg_s[i] * step_s for i in steps)
    return steps.start - 1, total / _MG_PER_G


def model_fuel_g(table: FuelTable, trajectory: Trajectory, steps: range) -> float:
    """The fuel (g) of the trajectory's steps in the table's fuel model, from its speeds
    (acceleration = speed change / step): SUMO's own figure again for SUMO's model."""
    v = np.asarray(trajectory.speed_mps, dtype=np.float64)
    idx = np.arange(steps.start, steps.stop)
    return profile_fuel_mg(table, float(v[idx[0] - 1]), v[idx]) / _MG_PER_G


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class SweepRow:
    """One car, one mode: its entry into the range, its fuel over the stretch, the bound
    from the same entry state, and the ratio."""

    depart_s: float
    mode: str
    entry_s: float
    entry_phase_s: float
    """Entry time within the cycle (0 = the approach's green starts)."""
    entry_speed_mps: float
    fuel_g: float
    """SUMO's fuel over the stretch (its emission output), g."""
    model_fuel_g: float
    """The same steps in the bound's fuel model, from the car's speeds: equal to
    ``fuel_g`` for SUMO's model (a check), the figure compared for another model."""
    bound_g: float
    ratio: float
    """``model_fuel_g / bound_g``."""
    stops: int
    crossing_s: float | None
    """SUMO time at which the car's front crossed the line (end of that step)."""
    bound_crossing_s: float | None
    """The bound's crossing time (grids of up to 64 steps; None on finer ones)."""
    travel_s: float
    bound_travel_s: float


def _crossing_s(trajectory: Trajectory, line_m: float) -> float | None:
    for t, x in zip(trajectory.time_s, trajectory.position_m, strict=True):
        if x > line_m:
            return t
    return None


def sweep(
    plan: SignalPlan,
    workdir: Path,
    *,
    departures_s: Sequence[float] = DEFAULT_DEPARTURES_S,
    modes: Sequence[Mode] = _DEFAULT_MODES,
    seed: int = 1,
    config: RunConfig | None = None,
    grid_steps: int = 50,
    after_line_m: float = DEFAULT_AFTER_LINE_M,
    fuel_model: str = "sumo",
    table: FuelTable | None = None,
) -> list[SweepRow]:
    """Run the sweep (see the module's description) and return one row per car and mode.

    ``fuel_model`` names the bound's fuel model (:data:`~glosa_core.sumo.fuel.FUEL_MODELS`:
    ``sumo``, SUMO's own, or ``no-cutoff``); ``table`` replaces it on the grid (tests).
    """
    check_positive("after_line_m", after_line_m)
    if plan.kind is not PlanKind.FIXED:
        raise InvalidInputError("plan", "a fixed-time plan", plan.kind)
    cfg = RunConfig() if config is None else config
    # run_mode switches to the plan at SUMO time 0, so its green starts at 0, 70, ...
    signal = FixedSignal(green_s=plan.green_s, cycle_s=plan.cycle_s)
    rows: list[SweepRow] = []
    tab = table
    for depart in departures_s:
        scenario = single_car_scenario(plan, depart, name=f"bound{round(depart * 10):05d}")
        files = write_scenario(scenario, seed, workdir)
        if tab is None:
            grid = SpeedGrid(limit_mps=scenario.speed_limit_mps, steps=grid_steps)
            tab = fuel_table(grid, model=fuel_model)
        rows.extend(_one(files, mode, cfg, tab, signal, after_line_m, depart) for mode in modes)
    return rows


def _one(
    files: ScenarioFiles,
    mode: Mode,
    cfg: RunConfig,
    table: FuelTable,
    signal: FixedSignal,
    after_line_m: float,
    depart_s: float,
) -> SweepRow:
    emission = files.directory / f"{files.scenario.name}-{mode.value}.emission.xml"
    run_cfg = dataclasses.replace(
        cfg,
        extra_sumo_args=(
            *cfg.extra_sumo_args,
            "--emission-output", str(emission),
            "--emission-output.precision", "6",
            "--precision", "6",
        ),
    )  # fmt: skip
    result = run_mode(files, mode, run_cfg)
    traj = read_trajectory(emission, files.net_file)
    offsets = _lane_offsets(files.net_file)
    line_m = min(x for lane, x in offsets.items() if lane != APPROACH_LANE)
    start_m = line_m - cfg.range_m
    end_m = line_m + after_line_m
    first, fuel_g = stretch_fuel(traj, start_m, end_m, cfg.step_length_s)
    in_model = model_fuel_g(table, traj, stretch_steps(traj, start_m, end_m))
    x0 = traj.position_m[first]
    problem = BoundProblem(
        t0_s=traj.time_s[first],
        v0_mps=traj.speed_mps[first],
        line_m=line_m - x0,
        end_m=end_m - x0,
        signal=signal,
    )
    # The traced profile gives the bound's crossing time; its memory grows with the grid
    # (about 100 MB at 50 steps, 800 MB at 100), so finer grids report the fuel only.
    bound = fuel_bound(problem, table, trace=table.grid.steps <= _TRACE_MAX_STEPS)
    last = next(i for i, x in enumerate(traj.position_m) if x >= end_m)
    return SweepRow(
        depart_s=depart_s,
        mode=mode.value,
        entry_s=traj.time_s[first],
        entry_phase_s=round(math.fmod(traj.time_s[first] - signal.offset_s, signal.cycle_s), 3),
        entry_speed_mps=round(traj.speed_mps[first], 3),
        fuel_g=round(fuel_g, 4),
        model_fuel_g=round(in_model, 4),
        bound_g=round(bound.fuel_g, 4),
        ratio=round(in_model / bound.fuel_g, 4),
        stops=result.vehicles[0].stops,
        crossing_s=_crossing_s(traj, line_m),
        bound_crossing_s=bound.crossing_s,
        travel_s=round(traj.time_s[last] - traj.time_s[first], 3),
        bound_travel_s=bound.travel_time_s,
    )


def summarize_sweep(rows: Sequence[SweepRow]) -> list[dict[str, str | float | int]]:
    """Per mode: the ratio of the summed fuel to the summed bound (every phase equally
    likely), the mean, largest and smallest ratio, and how many phases are within 3 %.

    >>> r = SweepRow(depart_s=0.0, mode="m", entry_s=1.0, entry_phase_s=1.0,
    ...     entry_speed_mps=13.0, fuel_g=31.0, model_fuel_g=31.0, bound_g=30.0,
    ...     ratio=31.0 / 30.0, stops=0,
    ...     crossing_s=None, bound_crossing_s=None, travel_s=50.0, bound_travel_s=50.0)
    >>> summarize_sweep([r])[0]["within_3_percent"]
    0
    """
    out: list[dict[str, str | float | int]] = []
    for mode in dict.fromkeys(r.mode for r in rows):
        group = [r for r in rows if r.mode == mode]
        ratios = [r.model_fuel_g / r.bound_g for r in group]
        out.append(
            {
                "mode": mode,
                "phases": len(group),
                "fuel_over_bound": round(
                    math.fsum(r.model_fuel_g for r in group) / math.fsum(r.bound_g for r in group),
                    4,
                ),
                "mean_ratio": round(statistics.fmean(ratios), 4),
                "max_ratio": round(max(ratios), 4),
                "min_ratio": round(min(ratios), 4),
                "within_3_percent": sum(1 for x in ratios if x <= _TARGET_RATIO),
                "stops": sum(r.stops for r in group),
            }
        )
    return out


def format_sweep(rows: Sequence[SweepRow]) -> str:
    """The sweep as a text table (one row per departure, the modes side by side) and the
    per-mode summary."""
    modes = list(dict.fromkeys(r.mode for r in rows))
    head = ["depart s", "entry phase s"]
    for m in modes:
        head += [f"{m} g", "bound g", "ratio"]
    body: list[list[str]] = []
    for depart in dict.fromkeys(r.depart_s for r in rows):
        by_mode = {r.mode: r for r in rows if r.depart_s == depart}
        first = by_mode[modes[0]]
        line = [f"{depart:.0f}", f"{first.entry_phase_s:.1f}"]
        for m in modes:
            r = by_mode[m]
            line += [f"{r.model_fuel_g:.2f}", f"{r.bound_g:.2f}", f"{r.ratio:.4f}"]
        body.append(line)
    widths = [max(len(h), *(len(b[i]) for b in body)) for i, h in enumerate(head)]
    lines = ["  ".join(h.rjust(w) for h, w in zip(head, widths, strict=True))]
    lines += ["  ".join(c.rjust(w) for c, w in zip(b, widths, strict=True)) for b in body]
    lines.append("")
    for s in summarize_sweep(rows):
        lines.append(
            f"{s['mode']}: sum(fuel)/sum(bound) {s['fuel_over_bound']:.4f}, mean ratio "
            f"{s['mean_ratio']:.4f}, max {s['max_ratio']:.4f}, min {s['min_ratio']:.4f}, "
            f"{s['within_3_percent']}/{s['phases']} phases within 3 %, stops {s['stops']}"
        )
    return "\n".join(lines)


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="glosa-core sumo-bound",
        description="One car at a time across the signal cycle in SUMO (glosa_core's "
        "advice, no advice, SUMO's device at the limit) against the perfect-information "
        "fuel bound (DP over time, position and speed in SUMO's fuel model).",
    )
    p.add_argument("--plan", choices=tuple(_PLANS), default="fixed", help="default fixed")
    p.add_argument(
        "--departures",
        type=float,
        nargs="+",
        default=list(DEFAULT_DEPARTURES_S),
        help="departure times, s (default 0 5 ... 65)",
    )
    p.add_argument(
        "--modes",
        nargs="+",
        choices=[m.value for m in Mode],
        default=[m.value for m in _DEFAULT_MODES],
        help="default: " + " ".join(m.value for m in _DEFAULT_MODES),
    )
    p.add_argument("--seed", type=int, default=1, help="SUMO's seed (default 1)")
    p.add_argument(
        "--grid-steps", type=int, default=50, help="speed steps from 0 to the limit (default 50)"
    )
    p.add_argument(
        "--after-line-m",
        type=float,
        default=DEFAULT_AFTER_LINE_M,
        help=f"where the stretch ends after the line, m (default {DEFAULT_AFTER_LINE_M})",
    )
    p.add_argument(
        "--fuel-model",
        choices=("sumo", "no-cutoff"),
        default="sumo",
        help="the bound's fuel model: SUMO's own (default), or SUMO's without the drop to 0"
        " at the coasting threshold (the runs' fuel recomputed in it)",
    )
    p.add_argument("--json", type=Path, default=None, help="write the rows and summary here")
    p.add_argument("--workdir", type=Path, default=None, help="keep SUMO's files here")
    return p


_FLAG_OF: Final = {
    "steps": "--grid-steps",
    "after_line_m": "--after-line-m",
    "first_depart_s": "--departures",
    "seed": "--seed",
}


def _evaluate(argv: Sequence[str]) -> int:
    args = _parser().parse_args(argv)
    plan = _PLANS[args.plan]
    with naming(_FLAG_OF):
        for d in args.departures:
            single_car_scenario(plan, d)
        SpeedGrid(limit_mps=single_car_scenario(plan, 0.0).speed_limit_mps, steps=args.grid_steps)
        check_positive("after_line_m", args.after_line_m)
        if not 0 <= args.seed < 2**31:
            raise CliError(f"--seed must be in 0..2147483647, got {args.seed}")
    if args.json is not None:
        check_output_path(args.json, "--json")
    try:
        import libsumo  # noqa: F401  (only to fail early and clearly)
    except ImportError:
        print("sumo-bound needs the 'sumo' extra: pip install 'glosa-core[sumo]'", file=sys.stderr)
        return _EXIT_NO_SUMO
    started = time.monotonic()
    with tempfile.TemporaryDirectory(prefix="glosa-bound-") as tmp:
        workdir = Path(tmp) if args.workdir is None else args.workdir
        if args.workdir is not None:
            try:
                workdir.mkdir(parents=True, exist_ok=True)
            except OSError as exc:
                raise CliError(f"--workdir {workdir}: {exc.strerror or exc}") from None
        rows = sweep(
            plan,
            workdir,
            departures_s=args.departures,
            modes=[Mode(m) for m in args.modes],
            seed=args.seed,
            grid_steps=args.grid_steps,
            after_line_m=args.after_line_m,
            fuel_model=args.fuel_model,
        )
    wall = time.monotonic() - started
    print(format_sweep(rows))
    print(f"wall time {wall:.1f} s")
    if args.json is not None:
        doc = {
            "config": {
                "plan": args.plan,
                "departures_s": list(args.departures),
                "modes": list(args.modes),
                "seed": args.seed,
                "grid_steps": args.grid_steps,
                "after_line_m": args.after_line_m,
                "fuel_model": args.fuel_model,
                "range_m": DEFAULT_RANGE_M,
                "wall_time_s": round(wall, 1),
            },
            "rows": [dataclasses.asdict(r) for r in rows],
            "summary": summarize_sweep(rows),
        }
        args.json.write_text(json.dumps(doc, indent=2) + "\n", encoding="utf-8")
    return 0


def sumo_bound_main(argv: Sequence[str] | None = None) -> int:
    """Run the sweep; returns the exit status (0; 2 for a flag that cannot be used, one
    line naming it; 3 without SUMO; 130 on ^C).

    Parameters
    ----------
    argv : sequence of str, optional
        Arguments without the program name (``sys.argv[1:]`` when ``None``).
    """
    arguments = list(sys.argv[1:] if argv is None else argv)
    return run_command("glosa-core sumo-bound", lambda: _evaluate(arguments))
