"""Software in the loop with SUMO (glosa_core.sumo).

The pure parts (signal-program prediction, TimeMark round trip, MAP geometry, demand,
advisors) run everywhere; the simulation tests need the ``sumo`` extra (libsumo and
netconvert) and are skipped without it.
"""

from __future__ import annotations

import itertools
import json
import math
from pathlib import Path
from xml.etree import ElementTree as ET

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from glosa_core.edition import J2735Edition
from glosa_core.glosa import AdviceReason, GlosaOptions
from glosa_core.mapdata import Position3D
from glosa_core.signal import MovementPhaseState, SignalColor, signal_color
from glosa_core.sumo.advisors import (
    BandTarget,
    GlosaCoreAdvisor,
    NoAdvice,
    SpeedLimitAdvisor,
    VehicleObservation,
    glosa_core_advice,
)
from glosa_core.sumo.geometry import (
    LaneShape,
    distance_to_stop_line_m,
    intersection_geometry,
    lane_points_m,
)
from glosa_core.sumo.scenario import (
    APPROACH_LANE,
    MIN_HEADWAY_S,
    PlanKind,
    SignalPlan,
    actuated_scenario,
    demand,
    fixed_time_scenario,
)
from glosa_core.sumo.scenario_files import ScenarioFiles, program_xml, write_scenario
from glosa_core.sumo.spat_adapter import (
    DecodedEvent,
    ProgramPhase,
    SignalRun,
    SignalTiming,
    decode_timing,
    movement_state,
    predict_runs,
)
from tests._sumo import HAVE_SUMO, needs_sumo

ED = J2735Edition.J2735_2016
LIMIT_MPS = 13.88
DECODE_TOL_S = 0.05  # TimeMarks are tenths: half a tenth of rounding
# Robust over [minEnd, maxEnd], constant speed: arrival times are d / u exactly.
ROBUST_CONSTANT_SPEED = GlosaOptions(use_acceleration=False)
GREEN, YELLOW, RED = "G", "y", "r"


def _phase(
    link_state: str, duration_s: float, lo: float | None = None, hi: float | None = None
) -> ProgramPhase:
    return ProgramPhase(
        link_state=link_state,
        duration_s=duration_s,
        min_duration_s=duration_s if lo is None else lo,
        max_duration_s=duration_s if hi is None else hi,
    )


# The approach's view of the fixed program: G 30, y 4, then red over 4 phases (36 s).
FIXED = (
    _phase(GREEN, 30.0),
    _phase(YELLOW, 4.0),
    _phase(RED, 1.0),
    _phase(RED, 30.0),
    _phase(RED, 4.0),
    _phase(RED, 1.0),
)
ACTUATED = (
    _phase(GREEN, 30.0, 10.0, 50.0),
    _phase(YELLOW, 4.0),
    _phase(RED, 1.0),
    _phase(RED, 30.0, 10.0, 50.0),
    _phase(RED, 4.0),
    _phase(RED, 1.0),
)


# --- signal program -> runs ----------------------------------------------------------


def test_fixed_program_runs_follow_the_cycle() -> None:
    runs = predict_runs(FIXED, 3, time_to_switch_s=12.0, spent_s=18.0, count=4)
    assert [signal_color(r.state) for r in runs] == [
        SignalColor.RED,
        SignalColor.GREEN,
        SignalColor.YELLOW,
        SignalColor.RED,
    ]
    # red ends after the rest of the cross green (12 s), cross yellow and all-red (5 s)
    assert runs[0].end_likely_s == pytest.approx(17.0)
    assert runs[1].end_likely_s == pytest.approx(47.0)
    assert runs[3].end_likely_s - runs[0].end_likely_s == pytest.approx(70.0)  # a cycle
    for r in runs:
        assert r.end_min_s == r.end_likely_s == r.end_max_s  # fixed time: no uncertainty


@settings(max_examples=60, deadline=None)
@given(
    index=st.integers(0, len(ACTUATED) - 1),
    to_switch=st.floats(0.0, 40.0),
    spent=st.floats(0.0, 40.0),
)
def test_actuated_runs_order_min_likely_max_and_uncertainty_grows(
    index: int, to_switch: float, spent: float
) -> None:
    """Property: every run has min <= likely <= max, end times increase run by run, and
    the spread max - min never shrinks along the runs."""
    runs = predict_runs(ACTUATED, index, time_to_switch_s=to_switch, spent_s=spent, count=6)
    spreads = []
    for a, b in itertools.pairwise(runs):
        assert b.end_min_s >= a.end_min_s
        assert b.end_max_s >= a.end_max_s
    for r in runs:
        assert r.end_min_s <= r.end_likely_s <= r.end_max_s
        spreads.append(r.end_max_s - r.end_min_s)
    assert all(b >= a - 1e-9 for a, b in itertools.pairwise(spreads))
    assert spreads[-1] > 0.0


@settings(max_examples=100, deadline=None)
@given(
    now_s=st.floats(0.0, 3599.9),
    ends=st.lists(st.floats(0.0, 600.0), min_size=1, max_size=8),
    spread=st.floats(0.0, 40.0),
)
def test_timemark_round_trip_through_spat(now_s: float, ends: list[float], spread: float) -> None:
    """Property: encoding runs as TimeMarks and decoding them with seconds_until gives the
    end times back within half a tenth, on both sides of the top of the hour."""
    ends.sort()
    runs = tuple(
        SignalRun(
            state=MovementPhaseState.STOP_AND_REMAIN
            if i % 2
            else MovementPhaseState.PROTECTED_MOVEMENT_ALLOWED,
            end_min_s=e,
            end_likely_s=e + spread / 2.0,
            end_max_s=e + spread,
        )
        for i, e in enumerate(ends)
    )
    decoded = decode_timing(
        movement_state(runs, now_s, signal_group=1, edition=ED), now_s, edition=ED
    )
    for run, event in zip(runs, decoded.events, strict=True):
        assert event.state is run.state
        assert event.end_min_s is not None
        assert event.end_max_s is not None
        assert event.end_likely_s is not None
        assert abs(event.end_min_s - run.end_min_s) <= DECODE_TOL_S + 1e-9
        assert abs(event.end_max_s - run.end_max_s) <= DECODE_TOL_S + 1e-9
        assert abs(event.end_likely_s - run.end_likely_s) <= DECODE_TOL_S + 1e-9


@settings(max_examples=60, deadline=None)
@given(
    unix_s=st.floats(1780300500.0, 1780300500.0 + 7200.0),
    end_s=st.floats(0.0, 120.0),
    spread_s=st.floats(0.0, 40.0),
)
def test_library_movement_timing_reads_the_adapter_spat(
    unix_s: float, end_s: float, spread_s: float
) -> None:
    """Property: the library's application-layer decode (movement_timing, with the message
    time in moy and timeStamp) and the adapter's per-event decode agree on the current
    phase's end times to a tenth, and the library trusts the message."""
    from glosa_core.mapdata import IntersectionReferenceId
    from glosa_core.spat import IntersectionState, IntersectionStatus
    from glosa_core.sumo.sites import moy_and_dsecond
    from glosa_core.timemark import seconds_of_hour
    from glosa_core.timing import TimingIssue, movement_timing

    now_s = seconds_of_hour(unix_s)
    runs = (
        SignalRun(state=R, end_min_s=end_s, end_likely_s=end_s, end_max_s=end_s + spread_s),
        SignalRun(
            state=G,
            end_min_s=end_s + 10.0,
            end_likely_s=end_s + 30.0 + spread_s,
            end_max_s=end_s + 50.0 + spread_s,
        ),
    )
    movement = movement_state(runs, now_s, signal_group=1, edition=ED)
    moy, dsecond = moy_and_dsecond(unix_s)
    state = IntersectionState(
        id=IntersectionReferenceId(id=1),
        revision=1,
        status=IntersectionStatus.TRAFFIC_DEPENDENT_OPERATION,
        states=(movement,),
        moy=moy,
        timestamp_ms=dsecond,
    )
    mt = movement_timing(state, 1, at_unix_s=unix_s, receive_unix_s=unix_s, edition=ED)
    assert mt is not None
    mine = decode_timing(movement, now_s, edition=ED).current
    assert mine.end_min_s is not None
    assert mine.end_max_s is not None
    assert mt.remaining_min_s is not None
    assert mt.remaining_max_s is not None
    # the message time is rounded to the millisecond, the marks to the tenth
    assert abs(mt.remaining_min_s - mine.end_min_s) <= DECODE_TOL_S + 2e-3
    assert abs(mt.remaining_max_s - mine.end_max_s) <= DECODE_TOL_S + 2e-3
    if mt.remaining_min_s >= 0.0:
        assert mt.issue is TimingIssue.NONE


def test_spat_confidence_says_fixed_or_actuated() -> None:
    fixed = SignalRun(
        state=MovementPhaseState.STOP_AND_REMAIN, end_min_s=5.0, end_likely_s=5.0, end_max_s=5.0
    )
    actuated = SignalRun(
        state=MovementPhaseState.STOP_AND_REMAIN, end_min_s=5.0, end_likely_s=9.0, end_max_s=40.0
    )
    a = decode_timing(movement_state((fixed,), 10.0, signal_group=1, edition=ED), 10.0, edition=ED)
    b = decode_timing(
        movement_state((actuated,), 10.0, signal_group=1, edition=ED), 10.0, edition=ED
    )
    assert a.current.likely_confidence == 1.0
    assert b.current.likely_confidence is not None
    assert b.current.likely_confidence < 0.5


# --- MAP geometry --------------------------------------------------------------------

APPROACH = LaneShape(
    lane_id=1, points_m=((-1000.0, -1.6), (-7.2, -1.6)), ingress=True, signal_group=1, connects_to=2
)
EXIT = LaneShape(lane_id=2, points_m=((7.2, -1.6), (300.0, -1.6)), ingress=False)
REF = Position3D(lat_e7=481351000, lon_e7=115820000)


def test_geometry_round_trips_the_lane_and_respects_node_xy_range() -> None:
    geo = intersection_geometry((APPROACH, EXIT), ref_point=REF, speed_limit_mps=50.0 / 3.6)
    lane = geo.lane(1)
    assert lane is not None
    assert lane.is_ingress
    assert lane.signal_groups() == (1,)
    assert lane.nodes is not None
    for node in lane.nodes[1:]:
        assert node.x_cm is not None
        assert node.y_cm is not None
        assert max(abs(node.x_cm), abs(node.y_cm)) <= 32767
    pts = lane_points_m(lane)
    assert pts[0] == (-7.2, -1.6)  # node 0 is the stop line
    assert pts[-1] == (-1000.0, -1.6)
    limit = geo.vehicle_max_speed_mps()
    assert limit is not None
    assert 50.0 / 3.6 - 0.02 < limit <= 50.0 / 3.6 + 0.01


@pytest.mark.parametrize(
    ("x_m", "y_m", "expected_m"),
    [(-500.0, -1.6, 492.8), (-7.2, -1.6, 0.0), (-1000.0, -3.0, 992.8), (-2.2, -1.6, -5.0)],
)
def test_distance_to_stop_line_along_the_lane(x_m: float, y_m: float, expected_m: float) -> None:
    geo = intersection_geometry((APPROACH,), ref_point=REF, speed_limit_mps=13.89)
    lane = geo.lane(1)
    assert lane is not None
    d = distance_to_stop_line_m(lane_points_m(lane), x_m, y_m)
    assert d == pytest.approx(expected_m, abs=1e-6)


def test_distance_is_none_off_the_lane() -> None:
    pts = lane_points_m(
        intersection_geometry((APPROACH,), ref_point=REF, speed_limit_mps=13.89).lanes[0]
    )
    assert distance_to_stop_line_m(pts, -500.0, 5.0) is None


# --- scenario ------------------------------------------------------------------------


def test_demand_is_seeded_sorted_and_spaced() -> None:
    sc = fixed_time_scenario()
    a, b, c = demand(sc, 7), demand(sc, 7), demand(sc, 8)
    assert a == b
    assert a != c
    assert sum(1 for d in a if d.vehicle_id.startswith("m")) == 120
    times = [d.depart_s for d in a]
    assert times == sorted(times)
    main = [d.depart_s for d in a if d.route == "main"]
    assert all(t1 - t0 >= MIN_HEADWAY_S - 0.05 for t0, t1 in itertools.pairwise(main))
    # 120 cars at 360 per hour: about 20 minutes (Poisson arrivals, with a floor of 2 s)
    assert 900.0 < main[-1] < 1700.0


@pytest.mark.parametrize("approach_index", [0, 1])
def test_program_gives_the_approach_green_yellow_red(approach_index: int) -> None:
    plan = SignalPlan(kind=PlanKind.FIXED)
    root = ET.fromstring(program_xml(plan, approach_index, 1 - approach_index))
    totals: dict[str, float] = {}
    for phase in root.iter("phase"):
        ch = phase.get("state", "")[approach_index]
        totals[ch] = totals.get(ch, 0.0) + float(phase.get("duration", "nan"))
    assert totals == {"G": 30.0, "y": 4.0, "r": 36.0}


def test_actuated_program_has_min_and_max_durations() -> None:
    plan = actuated_scenario().plan
    root = ET.fromstring(program_xml(plan, 0, 1))
    logic = root.find("tlLogic")
    assert logic is not None
    assert logic.get("type") == "actuated"
    ranged = [p for p in root.iter("phase") if p.get("minDur") is not None]
    assert len(ranged) == 2  # both greens
    assert {(p.get("minDur"), p.get("maxDur")) for p in ranged} == {("10.0", "50.0")}


# --- advisors ------------------------------------------------------------------------


def _event(state: MovementPhaseState, lo: float, hi: float | None = None) -> DecodedEvent:
    return DecodedEvent(
        state=state,
        color=signal_color(state),
        end_min_s=lo,
        end_max_s=lo if hi is None else hi,
        end_likely_s=lo,
    )


def _obs(distance_m: float, speed_mps: float, timing: SignalTiming | None) -> VehicleObservation:
    return VehicleObservation(
        vehicle_id="v",
        distance_m=distance_m,
        speed_mps=speed_mps,
        speed_limit_mps=LIMIT_MPS,
        timing=timing,
    )


R, G, Y = (
    MovementPhaseState.STOP_AND_REMAIN,
    MovementPhaseState.PROTECTED_MOVEMENT_ALLOWED,
    MovementPhaseState.PROTECTED_CLEARANCE,
)


@settings(max_examples=80, deadline=None)
@given(
    distance_m=st.floats(50.0, 500.0),
    red_min_s=st.floats(1.0, 40.0),
    red_spread_s=st.floats(0.0, 20.0),
    green_s=st.floats(10.0, 40.0),
)
def test_glosa_core_target_arrives_in_green(
    distance_m: float, red_min_s: float, red_spread_s: float, green_s: float
) -> None:
    """Property: on red, the glosa_core advisor's target speed (constant-speed model)
    reaches the line inside the window its advice names, the margin inside: for a
    band-for-all-switch-times, at least the margin after the latest red end and before
    the earliest green end; never above the limit; and the target is the band speed
    closest to the current speed."""
    red_max = red_min_s + red_spread_s
    green_end = red_min_s + green_s
    timing = SignalTiming(
        signal_group=1, events=(_event(R, red_min_s, red_max), _event(G, green_end))
    )
    adv = GlosaCoreAdvisor(range_m=1000.0, margin_s=1.0, options=ROBUST_CONSTANT_SPEED)
    obs = _obs(distance_m, LIMIT_MPS, timing)
    advice = glosa_core_advice(obs, margin_s=1.0, options=ROBUST_CONSTANT_SPEED)
    target = adv.advise(obs)
    if advice is None or not advice.has_band:
        assert target is None
        return
    assert target is not None
    assert advice.max_speed_mps is not None
    assert target == advice.max_speed_mps  # the closest to the current speed (the limit)
    assert target <= LIMIT_MPS
    arrival = distance_m / target
    assert advice.window_start_s is not None
    assert advice.window_end_s is not None
    assert advice.window_start_s - 1e-6 <= arrival <= advice.window_end_s + 1e-6
    if advice.reason is AdviceReason.BAND_FOR_ALL_SWITCH_TIMES:
        assert red_max + 1.0 - 1e-6 <= arrival <= green_end - 1.0 + 1e-6


def test_glosa_core_slows_for_the_next_green_when_this_one_cannot_be_made() -> None:
    # 400 m, green ends in 10 s: not even at the limit; next green after 4 + 36 s.
    timing = SignalTiming(
        signal_group=1,
        events=(_event(G, 10.0), _event(Y, 14.0), _event(R, 50.0), _event(G, 80.0)),
    )
    target = GlosaCoreAdvisor(options=GlosaOptions.paper(), margin_s=1.0).advise(
        _obs(400.0, LIMIT_MPS, timing)
    )
    assert target is not None
    assert 51.0 <= 400.0 / target <= 79.0


def test_advisors_without_timing_and_out_of_range() -> None:
    timing = SignalTiming(signal_group=1, events=(_event(R, 20.0), _event(G, 50.0)))
    assert GlosaCoreAdvisor(range_m=300.0).advise(_obs(400.0, 13.0, timing)) is None
    assert GlosaCoreAdvisor().advise(_obs(200.0, 13.0, None)) is None
    assert NoAdvice().advise(_obs(200.0, 13.0, timing)) is None
    assert SpeedLimitAdvisor().advise(_obs(200.0, 5.0, timing)) == LIMIT_MPS
    assert SpeedLimitAdvisor().advise(_obs(-1.0, 5.0, timing)) is None


# --- in the loop (needs the sumo extra) -----------------------------------------------

if HAVE_SUMO:
    import libsumo


SHORT_VEHICLES = 12
SHORT_SEED = 3


@pytest.fixture(scope="module")
def short_files(tmp_path_factory: pytest.TempPathFactory) -> ScenarioFiles:
    directory = tmp_path_factory.mktemp("sumo")
    return write_scenario(
        fixed_time_scenario(main_vehicles=SHORT_VEHICLES, cross_vehicles=4), SHORT_SEED, directory
    )


@pytest.fixture(scope="module")
def short_runs(short_files: ScenarioFiles) -> dict[str, object]:
    from glosa_core.sumo.run import Mode, run_mode

    return {mode.value: run_mode(short_files, mode) for mode in Mode}


def _trips(path: Path) -> dict[str, ET.Element]:
    return {t.get("id", ""): t for t in ET.parse(path).getroot().iter("tripinfo")}


@needs_sumo
def test_all_modes_run_and_metrics_come_from_tripinfo(short_runs: dict[str, object]) -> None:
    from glosa_core.sumo.run import RunResult

    assert set(short_runs) == {
        "none",
        "sumo-glosa",
        "sumo-glosa-limit",
        "glosa_core",
        "speed-limit",
        "glosa_core-app",
        "glosa_core-profile",
        "glosa_core-ease",
    }
    for result in short_runs.values():
        assert isinstance(result, RunResult)
        trips = _trips(result.tripinfo_file)
        mine = {v.vehicle_id: v for v in result.vehicles}
        assert len(mine) == SHORT_VEHICLES
        fuel_mg = 0.0
        for vid, v in mine.items():
            trip = trips[vid]
            em = trip.find("emissions")
            assert em is not None
            fuel_mg += float(em.get("fuel_abs", "nan"))
            assert v.stops == int(trip.get("waitingCount", "-1"))
            assert v.travel_time_s == float(trip.get("duration", "nan"))
            assert v.delay_s == float(trip.get("timeLoss", "nan"))
            assert v.co2_g == pytest.approx(float(em.get("CO2_abs", "nan")) / 1000.0)
            # the loop's own stop count agrees with SUMO's waitingCount
            assert v.halts_counted == v.stops
        assert result.metrics.fuel_total_g == pytest.approx(fuel_mg / 1000.0, abs=1e-3)
        # the loop's per-step tally of libsumo's fuel rate tells the same story
        tally = sum(v.fuel_tally_g for v in mine.values())
        assert tally == pytest.approx(fuel_mg / 1000.0, rel=0.02)
        for v in mine.values():
            assert 0.0 < v.fuel_in_range_g < v.fuel_tally_g
            assert 0.0 < v.fuel_after_line_g < v.fuel_tally_g
        assert 40.0 < result.metrics.fuel_per_car_g < 150.0  # a petrol car over 1.3 km


@needs_sumo
def test_glosa_core_targets_in_the_short_run(short_runs: dict[str, object]) -> None:
    from glosa_core.sumo.run import RunResult

    none, gc, bad = (short_runs[k] for k in ("none", "glosa_core", "speed-limit"))
    assert isinstance(none, RunResult)
    assert isinstance(gc, RunResult)
    assert isinstance(bad, RunResult)
    assert gc.metrics.red_light_violations == 0
    assert gc.metrics.cars_above_limit == 0
    assert gc.metrics.advised_yellow_crossings == 0
    assert gc.metrics.cars_advised_above_limit == 0
    assert gc.metrics.max_speed_mps <= gc.metrics.speed_limit_mps + 0.01
    assert none.metrics.stops_total > 0  # the run is long enough to meet a red
    assert gc.metrics.stops_total < none.metrics.stops_total
    # the deliberately bad advisor drives into the reds
    assert bad.metrics.stops_total > gc.metrics.stops_total
    assert gc.timing_samples > 0
    assert gc.uncertain_timing_samples == 0  # fixed time
    assert gc.timing_issues == ()  # the library trusted every message


@needs_sumo
def test_violation_count_counts_a_vehicle_that_runs_the_red(short_files: ScenarioFiles) -> None:
    from glosa_core.sumo.run import Mode, RunConfig, run_mode

    result = run_mode(short_files, Mode.SPEED_LIMIT, RunConfig(ignore_red_light=True))
    assert result.metrics.red_light_violations > 0
    assert result.metrics.stops_total == 0


@needs_sumo
def test_yellow_crossing_count_counts_a_car_driven_through_at_the_limit(tmp_path: Path) -> None:
    # Seed 1, 12 cars told the limit whatever the signal shows: one meets the yellow too
    # close to stop (SUMO's own driver then goes on) and crosses on it.
    from glosa_core.sumo.run import Mode, run_mode

    files = write_scenario(fixed_time_scenario(main_vehicles=12, cross_vehicles=4), 1, tmp_path)
    result = run_mode(files, Mode.SPEED_LIMIT)
    assert result.metrics.yellow_crossings > 0
    assert result.metrics.advised_yellow_crossings == result.metrics.yellow_crossings
    assert result.metrics.red_light_violations == 0


@needs_sumo
def test_sumo_device_held_to_the_limit_keeps_every_car_at_or_below_it(
    short_runs: dict[str, object],
) -> None:
    from glosa_core.sumo.run import RunResult

    shipped, held = short_runs["sumo-glosa"], short_runs["sumo-glosa-limit"]
    assert isinstance(shipped, RunResult)
    assert isinstance(held, RunResult)
    assert shipped.metrics.cars_above_limit > 0  # max-speedfactor 1.1 as shipped
    assert held.metrics.cars_above_limit == 0


@needs_sumo
def test_map_distance_matches_sumo_lane_position(short_files: ScenarioFiles) -> None:
    from glosa_core.sumo.sites import site_geometry

    libsumo.start(
        [
            "sumo",
            "-n",
            str(short_files.net_file),
            "-r",
            str(short_files.routes_file),
            "--no-step-log",
            "true",
        ]
    )
    try:
        geo = site_geometry(
            libsumo, float(libsumo.lane.getMaxSpeed(APPROACH_LANE)), short_files.sites[0]
        )
        lane = geo.lane(1)
        assert lane is not None
        pts = lane_points_m(lane)
        length = float(libsumo.lane.getLength(APPROACH_LANE))
        checked = 0
        for _ in range(120):
            libsumo.simulationStep()
            for vid in libsumo.vehicle.getIDList():
                if libsumo.vehicle.getLaneID(vid) != APPROACH_LANE:
                    continue
                x, y = libsumo.vehicle.getPosition(vid)
                d = distance_to_stop_line_m(pts, float(x), float(y))
                assert d is not None
                assert d == pytest.approx(
                    length - float(libsumo.vehicle.getLanePosition(vid)), abs=0.05
                )
                checked += 1
        assert checked > 50
    finally:
        libsumo.close()


@needs_sumo
def test_actuated_scenario_sends_uncertain_end_times(tmp_path: Path) -> None:
    from glosa_core.sumo.run import Mode, run_mode

    files = write_scenario(actuated_scenario(main_vehicles=8, cross_vehicles=6), 2, tmp_path)
    result = run_mode(files, Mode.GLOSA_CORE)
    assert result.uncertain_timing_samples > 0
    assert result.timing_issues == ()
    assert result.metrics.red_light_violations == 0
    assert result.metrics.cars_above_limit == 0


@needs_sumo
def test_sumo_eval_main_prints_and_writes_json(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from glosa_core.sumo.cli import sumo_eval_main

    out = tmp_path / "eval.json"
    status = sumo_eval_main(
        ["--scenario", "fixed", "--vehicles", "4", "--seeds", "1", "--json", str(out)]
    )
    assert status == 0
    printed = capsys.readouterr().out
    modes = [
        "none",
        "sumo-glosa",
        "sumo-glosa-limit",
        "glosa_core",
        "glosa_core-profile",
        "glosa_core-ease",
    ]
    for mode in modes:
        assert mode in printed
    assert "fuel / device@limit" in printed  # the targets table
    doc = json.loads(out.read_text(encoding="utf-8"))
    assert [r["mode"] for r in doc["runs"]] == modes
    targets = [(t["scenario"], t["mode"]) for t in doc["targets"]]
    assert targets == [
        ("fixed", "glosa_core"),
        ("fixed", "glosa_core-profile"),
        ("fixed", "glosa_core-ease"),
    ]
    assert set(doc["intervals"]) == {f"fixed/{m}" for m in modes}
    assert all(r["vehicles"] == 4 for r in doc["runs"])
    assert all(math.isfinite(r["fuel_total_g"]) for r in doc["runs"])
    assert doc["config"]["sumo_glosa_options"]["device.glosa.range"] == doc["config"]["range_m"]


def test_sumo_eval_main_says_when_sumo_is_missing(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    import sys

    from glosa_core.sumo.cli import sumo_eval_main

    monkeypatch.setitem(sys.modules, "libsumo", None)  # makes "import libsumo" fail
    assert sumo_eval_main(["--vehicles", "2"]) == 3
    assert "sumo" in capsys.readouterr().err


@needs_sumo
def test_application_layer_in_the_loop(short_files: ScenarioFiles) -> None:
    """The whole OBU layer (glosa_core.app.evaluate on lat/lon fixes, the MAP and the
    SPaT) runs in the loop: it matches the lane, trusts the timing, and its advice never
    makes a car run a red or exceed the limit, nor stop more often than without advice."""
    from glosa_core.sumo.app_advisor import ApplicationLayerAdvisor
    from glosa_core.sumo.run import Mode, RunConfig, advisor_for, run_mode

    cfg = RunConfig()
    adv = advisor_for(Mode.GLOSA_CORE_APP, cfg)
    assert isinstance(adv, ApplicationLayerAdvisor)
    result = run_mode(short_files, Mode.GLOSA_CORE_APP, cfg, advisor=adv)
    none = run_mode(short_files, Mode.NONE, cfg)
    assert adv.reasons.get("ok", 0) > 0.9 * sum(adv.reasons.values())
    assert set(adv.reasons) <= {"ok", "lane-acquiring"}
    assert sum(v.advised_steps for v in result.vehicles) > 0
    assert result.metrics.red_light_violations == 0
    assert result.metrics.cars_above_limit == 0
    assert result.metrics.stops_total <= none.metrics.stops_total


_STATES = st.sampled_from([R, G, Y, MovementPhaseState.PERMISSIVE_MOVEMENT_ALLOWED])


@st.composite
def _timings(draw: st.DrawFn) -> SignalTiming:
    n = draw(st.integers(1, 8))
    t = draw(st.floats(-5.0, 60.0))
    events = []
    for _ in range(n):
        spread = draw(st.floats(0.0, 40.0))
        state = draw(_STATES)
        events.append(
            DecodedEvent(
                state=state,
                color=signal_color(state),
                end_min_s=t,
                end_max_s=t + spread,
                end_likely_s=t + draw(st.floats(0.0, 1.0)) * spread,
            )
        )
        t += spread + draw(st.floats(0.5, 60.0))
    return SignalTiming(signal_group=1, events=tuple(events))


@settings(max_examples=300, deadline=None)
@given(
    timing=_timings(),
    distance_m=st.floats(-20.0, 1000.0),
    speed_mps=st.floats(0.0, 20.0),
    target=st.sampled_from(list(BandTarget)),
)
def test_glosa_core_advisor_never_advises_above_the_limit_nor_raises(
    timing: SignalTiming, distance_m: float, speed_mps: float, target: BandTarget
) -> None:
    """Property: for any announced timing (any colours, stale or uncertain end times), the
    advisor returns None or a speed in [0, limit], and raises nothing."""
    adv = GlosaCoreAdvisor(range_m=1000.0, target=target)
    out = adv.advise(
        VehicleObservation(
            vehicle_id="v",
            distance_m=distance_m,
            speed_mps=speed_mps,
            speed_limit_mps=LIMIT_MPS,
            timing=timing,
        )
    )
    if out is not None:
        assert 0.0 <= out <= LIMIT_MPS
        assert distance_m > 0.0
