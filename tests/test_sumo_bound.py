"""The perfect-information fuel bound (glosa_core.sumo.bound, .fuel, .sweep): the DP on
small cases with known answers and against brute force, and SUMO's fuel model as the
table holds it against a libsumo run."""

from __future__ import annotations

import dataclasses
import itertools
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from glosa_core.errors import InvalidInputError
from glosa_core.sumo.bound import BoundProblem, FixedSignal, fuel_bound, profile_fuel_mg
from glosa_core.sumo.fuel import FloatArray, FuelTable, SpeedGrid
from glosa_core.sumo.sweep import (
    Trajectory,
    model_fuel_g,
    stretch_fuel,
    stretch_steps,
    summarize_sweep,
)
from tests._sumo import needs_sumo_emissions as needs_sumo

ALWAYS = FixedSignal(green_s=1.0, cycle_s=1.0)


def _constant(rate: float) -> FuelTable:
    # A fuel model linear in time: every step costs the same, whatever the speed.
    grid = SpeedGrid(limit_mps=10.0, steps=10, step_s=0.5, accel_mps2=100.0, decel_mps2=100.0)
    return FuelTable.build(grid, lambda v, a: np.full(v.shape, rate))


def _convex(v: FloatArray, a: FloatArray) -> FloatArray:
    # Convex in a, rate(v, 0) / v falling with v: cruising at the limit is the optimum.
    return np.maximum(0.0, 400.0 + 20.0 * v + 900.0 * a)


def _cutoff(v: FloatArray, a: FloatArray) -> FloatArray:
    # Like SUMO's: linear in a, but 0 below a coasting threshold (not convex).
    linear = 400.0 + 20.0 * v + 900.0 * a
    return np.where(a < -0.2, 0.0, np.maximum(0.0, linear))


def test_fuel_linear_in_time_gives_the_least_time() -> None:
    # Every step costs 2 mg/s x 0.5 s: the optimum is the fastest drive. At 10 m/s a step
    # covers 5 m; 123 m need 25 steps.
    table = _constant(2.0)
    p = BoundProblem(t0_s=0.0, v0_mps=10.0, line_m=60.0, end_m=123.0, signal=ALWAYS)
    r = fuel_bound(p, table)
    assert r.steps == 25
    assert r.fuel_g == pytest.approx(25 * 0.5 * 2.0 / 1000.0)
    # Red until t = 20 s: at the line (60 m) no earlier than the step that starts at 20 s,
    # then 63 m more at the limit = 13 steps; speed changes are free here (100 m/s²).
    red_first = FixedSignal(green_s=50.0, cycle_s=100.0, offset_s=20.0)
    r = fuel_bound(dataclasses.replace(p, signal=red_first), table, trace=True)
    assert r.steps == 40 + 13
    assert r.crossing_s is not None
    assert r.crossing_s >= 20.0 + 0.5


def test_always_green_with_a_convex_model_cruises_at_the_limit() -> None:
    grid = SpeedGrid(limit_mps=10.0, steps=10, step_s=0.5, accel_mps2=2.0, decel_mps2=4.0)
    table = FuelTable.build(grid, _convex)
    p = BoundProblem(t0_s=3.0, v0_mps=10.0, line_m=100.0, end_m=201.0, signal=ALWAYS)
    r = fuel_bound(p, table, trace=True)
    assert r.speeds_mps is not None
    assert set(r.speeds_mps) == {10.0}
    steps = math.ceil(201.0 / 5.0)
    assert r.fuel_g == pytest.approx(steps * 0.5 * (400.0 + 200.0) / 1000.0)


def _check_feasible(p: BoundProblem, table: FuelTable, speeds: tuple[float, ...]) -> None:
    # The profile obeys the grid's bounds, crosses the line in green and ends at the limit.
    g = table.grid
    v = np.array((p.v0_mps, *speeds))
    a = np.diff(v) / g.step_s
    assert np.all(v[1:] >= 0.0)
    assert np.all(v[1:] <= g.limit_mps + 1e-9)
    assert np.all(a <= g.accel_mps2 + 1e-9)
    assert np.all(a >= -g.decel_mps2 - 1e-9)
    x = np.concatenate(([0.0], np.cumsum(v[1:] * g.step_s)))
    over = int(np.flatnonzero(x > p.line_m + 1e-9)[0])  # the step that ends over the line
    start = p.t0_s + (over - 1) * g.step_s
    assert bool(p.signal.green_during(np.array([start]))[0])
    assert x[-1] >= p.end_m - 1e-9
    assert x[-2] < p.end_m
    assert v[-1] == pytest.approx(g.limit_mps)


def _stop_and_go(p: BoundProblem, table: FuelTable) -> tuple[float, ...]:
    # A hand-built feasible profile: brake to a stop before the line at the grid's
    # deceleration, wait for green, accelerate to the limit and hold it.
    g = table.grid
    dv, dt = g.dv_mps, g.step_s
    k, x, t = round(p.v0_mps / dv), 0.0, p.t0_s
    out: list[float] = []
    stop_dist = sum(i * dv * dt for i in range(k))  # braking one speed step per step
    while x + k * dv * dt + stop_dist <= p.line_m:  # cruise while braking still fits
        out.append(k * dv)
        x += k * dv * dt
        t += dt
    while k > 0:
        k -= 1
        out.append(k * dv)
        x += k * dv * dt
        t += dt
    while not p.signal.green_during(np.array([t]))[0]:
        out.append(0.0)
        t += dt
    while x < p.end_m:
        k = min(g.steps, k + g.j_max)
        out.append(k * dv)
        x += k * dv * dt
        t += dt
    while out[-1] < g.limit_mps:  # ends at the limit
        k = min(g.steps, k + g.j_max)
        out.append(k * dv)
    return tuple(out)


@pytest.mark.parametrize("model", [_convex, _cutoff])
def test_bound_never_exceeds_a_feasible_profile(model: object) -> None:
    grid = SpeedGrid(limit_mps=10.0, steps=10, step_s=0.5, accel_mps2=2.0, decel_mps2=4.0)
    table = FuelTable.build(grid, model)  # type: ignore[arg-type]
    red_arrival = FixedSignal(green_s=20.0, cycle_s=60.0, offset_s=25.0)
    p = BoundProblem(t0_s=0.0, v0_mps=10.0, line_m=150.0, end_m=220.0, signal=red_arrival)
    hand = _stop_and_go(p, table)
    _check_feasible(p, table, hand)
    r = fuel_bound(p, table, trace=True)
    assert r.speeds_mps is not None
    _check_feasible(p, table, r.speeds_mps)
    assert r.fuel_g * 1000.0 <= profile_fuel_mg(table, p.v0_mps, hand) + 1e-9
    # The traced profile costs what the bound says (rates evaluated afresh).
    assert profile_fuel_mg(table, p.v0_mps, r.speeds_mps) == pytest.approx(r.fuel_g * 1000.0)
    # A constraint never lowers the bound; without the red the limit is feasible and dearer.
    free = fuel_bound(dataclasses.replace(p, signal=ALWAYS), table)
    cruise = (10.0,) * math.ceil(220.0 / 5.0)
    assert free.fuel_g <= r.fuel_g
    assert free.fuel_g * 1000.0 <= profile_fuel_mg(table, p.v0_mps, cruise) + 1e-9


def test_the_cutoff_makes_pulse_and_glide_cheaper_than_cruising() -> None:
    # The reason the SUMO-model bound lies below steady driving (docs/sumo.md): a glide
    # at -0.5 m/s² (one speed step) costs nothing, 300 mg less than a cruising step, and
    # the pulse that regains the speed costs 225 mg more; the convex model has no such gain.
    # 200 m are 40 steps at the limit exactly (no slack in the last step to exploit).
    grid = SpeedGrid(limit_mps=10.0, steps=40, step_s=0.5, accel_mps2=2.0, decel_mps2=4.0)
    p = BoundProblem(t0_s=0.0, v0_mps=10.0, line_m=100.0, end_m=200.0, signal=ALWAYS)
    table = FuelTable.build(grid, _cutoff)
    r = fuel_bound(p, table, trace=True)
    cruise = profile_fuel_mg(table, 10.0, (10.0,) * 40)
    assert r.fuel_g * 1000.0 < 0.95 * cruise
    convex = fuel_bound(p, FuelTable.build(grid, _convex))
    assert convex.fuel_g * 1000.0 == pytest.approx(cruise)
    assert r.speeds_mps is not None
    assert min(r.speeds_mps) < 10.0


def _brute_force(p: BoundProblem, table: FuelTable, max_steps: int) -> float:
    # Every speed sequence of up to max_steps steps, by depth-first search.
    g = table.grid
    dv, dt = g.dv_mps, g.step_s
    best = math.inf

    def go(n: int, k: int, x: float, t: float, cost: float) -> None:
        nonlocal best
        if n == max_steps or cost >= best:
            return
        green = bool(p.signal.green_during(np.array([t]))[0])
        for j in range(g.j_min, g.j_max + 1):
            k2 = k + j
            if not 0 <= k2 <= g.steps:
                continue
            x2 = x + k2 * dv * dt
            if x <= p.line_m + 1e-9 < x2 and not green:
                continue
            c = cost + float(table.rates(np.array([k2 * dv]), np.array([j * dv / dt]))[0]) * dt
            if x2 >= p.end_m - 1e-9:
                if k2 == g.steps:
                    best = min(best, c)
                continue
            go(n + 1, k2, x2, t + dt, c)

    go(0, round(p.v0_mps / dv), 0.0, p.t0_s, 0.0)
    return best


@settings(max_examples=25, deadline=None)
@given(
    rates=st.lists(st.floats(0.0, 1000.0), min_size=4 * 4, max_size=4 * 4),
    v0=st.integers(0, 3),
    offset=st.floats(0.0, 6.0),
    green=st.floats(1.0, 6.0),
)
def test_dp_equals_brute_force_on_a_tiny_grid(
    rates: list[float], v0: int, offset: float, green: float
) -> None:
    """Property: for any nonnegative fuel table (speed x acceleration), start speed and
    signal timing, the DP's least fuel equals the least fuel over all speed sequences."""
    grid = SpeedGrid(limit_mps=3.0, steps=3, step_s=1.0, accel_mps2=1.0, decel_mps2=2.0)
    lookup = np.array(rates, dtype=np.float64).reshape(4, 4)  # [k, j + 2], j in -2..1

    def model(v: FloatArray, a: FloatArray) -> FloatArray:
        k = np.rint(v).astype(int)
        j = np.rint(a).astype(int)
        return np.asarray(lookup[k, j + 2], dtype=np.float64)

    table = FuelTable.build(grid, model)
    sig = FixedSignal(green_s=green, cycle_s=8.0, offset_s=offset)
    p = BoundProblem(t0_s=0.0, v0_mps=float(v0), line_m=4.0, end_m=9.0, signal=sig, max_time_s=9)
    expect = _brute_force(p, table, 9)
    if not math.isfinite(expect):
        with pytest.raises(InvalidInputError):
            fuel_bound(p, table)
        return
    got = fuel_bound(p, table, trace=True)
    assert got.fuel_g * 1000.0 == pytest.approx(expect, abs=1e-9)
    assert got.speeds_mps is not None
    assert profile_fuel_mg(table, p.v0_mps, got.speeds_mps) == pytest.approx(expect, abs=1e-9)


def test_fixed_signal_and_problem_refuse_bad_values() -> None:
    with pytest.raises(InvalidInputError, match="green_s"):
        FixedSignal(green_s=80.0, cycle_s=70.0)
    with pytest.raises(InvalidInputError, match="end_m"):
        BoundProblem(t0_s=0.0, v0_mps=10.0, line_m=100.0, end_m=50.0, signal=ALWAYS)
    with pytest.raises(InvalidInputError, match="steps"):
        SpeedGrid(limit_mps=10.0, steps=2, accel_mps2=0.1)


def test_stretch_counts_the_steps_the_bound_counts() -> None:
    t = Trajectory(
        time_s=(0.0, 0.5, 1.0, 1.5, 2.0),
        position_m=(0.0, 5.0, 10.0, 15.0, 20.0),
        speed_mps=(10.0, 10.0, 10.0, 10.0, 12.0),
        fuel_mg_s=(1.0, 2.0, 4.0, 8.0, 16.0),
    )
    # From the first record at or after 4 m (index 1) to the step ending at or after 14 m.
    assert stretch_steps(t, 4.0, 14.0) == range(2, 4)
    first, fuel = stretch_fuel(t, 4.0, 14.0, 0.5)
    assert first == 1
    assert fuel == pytest.approx((4.0 + 8.0) * 0.5 / 1000.0)
    table = _constant(2.0)
    assert model_fuel_g(table, t, range(2, 5)) == pytest.approx(3 * 2.0 * 0.5 / 1000.0)
    with pytest.raises(InvalidInputError):
        stretch_steps(t, 4.0, 30.0)
    assert summarize_sweep([])[:1] == []


@needs_sumo
def test_fuel_table_reproduces_sumo_on_a_driving_cycle(tmp_path: Path) -> None:
    # One car in libsumo driven exactly on the grid (setSpeed each step, far from the
    # signal): cruise at the limit, brake, cruise slow, accelerate back, cruise; SUMO's own
    # per-step fuel against the table's, step by step and in total.
    import libsumo

    from glosa_core.sumo.fuel import fuel_table
    from glosa_core.sumo.scenario import PlanKind, SignalPlan
    from glosa_core.sumo.scenario_files import write_scenario
    from glosa_core.sumo.sweep import single_car_scenario

    scenario = single_car_scenario(SignalPlan(kind=PlanKind.FIXED), 0.0, name="cycle")
    files = write_scenario(scenario, 1, tmp_path)
    grid = SpeedGrid(limit_mps=scenario.speed_limit_mps, steps=50)
    table = fuel_table(grid)
    plan = [0] * 6 + [-2] * 5 + [-1] * 4 + [0] * 6 + [1] * 6 + [2] * 4 + [0] * 6
    ks = list(itertools.accumulate(plan, initial=grid.steps))[1:]
    assert ks[-1] == grid.steps
    sim = libsumo
    sim.start(
        [
            "sumo",
            "--net-file", str(files.net_file),
            "--route-files", str(files.routes_file),
            "--step-length", str(grid.step_s),
            "--no-step-log", "true",
            "--no-warnings", "true",
        ]
    )  # fmt: skip
    got: list[float] = []
    speeds: list[float] = []
    try:
        sim.simulationStep()  # the car departs at the lane's limit (13.89 m/s, rounded)
        v0 = float(sim.vehicle.getSpeed("m0000"))
        sim.vehicle.setSpeedMode("m0000", 0)
        for k in ks:
            sim.vehicle.setSpeed("m0000", k * grid.dv_mps)
            sim.simulationStep()
            speeds.append(float(sim.vehicle.getSpeed("m0000")))
            got.append(float(sim.vehicle.getFuelConsumption("m0000")) * grid.step_s)
    finally:
        sim.close()
    assert speeds == pytest.approx([k * grid.dv_mps for k in ks], abs=1e-9)
    want = [table.step_mg[k, j - grid.j_min] for k, j in zip(ks, plan, strict=True)]
    want[0] = float(table.first_step_mg(v0)[ks[0]])  # from the off-grid departure speed
    assert got == pytest.approx(want, rel=1e-5, abs=1e-3)
    assert sum(got) == pytest.approx(sum(want), rel=1e-5)
    # The cycle both slows (fuel cut off) and accelerates: the table is tested on both.
    assert min(want) == 0.0
    assert max(want) > 2.0 * want[0]


@needs_sumo
def test_one_car_sweep_compares_like_for_like(tmp_path: Path) -> None:
    from glosa_core.sumo.run import Mode
    from glosa_core.sumo.scenario import PlanKind, SignalPlan
    from glosa_core.sumo.sweep import sweep

    rows = sweep(
        SignalPlan(kind=PlanKind.FIXED),
        tmp_path,
        departures_s=(30.0,),
        modes=(Mode.GLOSA_CORE,),
        grid_steps=25,
    )
    (row,) = rows
    # SUMO's model re-evaluated on the car's own speeds gives SUMO's figure again.
    assert row.model_fuel_g == pytest.approx(row.fuel_g, rel=2e-3)
    assert row.entry_s == pytest.approx(30.0 + 36.5, abs=2.0)  # 492.8 m at about the limit
    assert row.bound_crossing_s is not None
    assert FixedSignal(green_s=30.0, cycle_s=70.0).green_during(
        np.array([row.bound_crossing_s - 0.5])
    )[0]
    assert row.crossing_s is not None
    assert row.stops == 0
    assert 0.5 < row.ratio < 3.0


@pytest.mark.parametrize(
    ("flag", "value"),
    [
        ("--grid-steps", "1"),
        ("--departures", "-5"),
        ("--after-line-m", "0"),
        ("--seed", "-1"),
    ],
)
def test_sumo_bound_flags_are_named_and_refused_before_the_run(
    flag: str, value: str, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    from glosa_core._command import EXIT_USAGE
    from glosa_core.cli import main

    def ran(*_args: object, **_kw: object) -> object:
        raise AssertionError("sumo-bound ran before refusing its flags")

    monkeypatch.setattr("glosa_core.sumo.sweep.sweep", ran)
    code = main(["sumo-bound", flag, value])
    captured = capsys.readouterr()
    assert code == EXIT_USAGE, captured
    (line,) = captured.err.splitlines()
    assert line.startswith(f"glosa-core sumo-bound: {flag} must be "), line


def test_sweep_refuses_an_actuated_plan(tmp_path: Path) -> None:
    # The bound needs the signal's future exactly: only fixed-time plans.
    from glosa_core.sumo.scenario import PlanKind, SignalPlan
    from glosa_core.sumo.sweep import sweep

    with pytest.raises(InvalidInputError, match="plan"):
        sweep(SignalPlan(kind=PlanKind.ACTUATED), tmp_path)
