"""The simulation pieces: vehicle model, fixed-time controller, GPS along a lane, drivers,
and the scenario runs' stories under GPS noise."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from glosa_core.app import AppConfig, AppState, PreparedMap, ReceivedSpat, evaluate
from glosa_core.edition import J2735Edition
from glosa_core.errors import InvalidInputError
from glosa_core.signal import MovementPhaseState, SignalColor
from glosa_core.sim.controller import FixedTimeController, spat_clock_fields
from glosa_core.sim.driver import DriverMode, Observation, SpeedUpOnRedDriver
from glosa_core.sim.example import EXAMPLE_LANE_ID, example_intersection, example_map
from glosa_core.sim.gps import GpsNoise, LanePath
from glosa_core.sim.scenarios import SCENARIOS, run_scenario, scenario
from glosa_core.sim.story import check_story
from glosa_core.sim.vehicle import VehicleLimits, VehicleState, step_vehicle
from glosa_core.timemark import message_time_unix, seconds_of_hour, seconds_until

ED = J2735Edition.J2735_2016
T0 = 1748789985.0  # 2025-06-01T14:59:45Z
# Example MAP facts from src/glosa_core/data/README.md: lane 1 runs east on the west leg,
# its stop line 12 m west of the reference point and 1.83 m south of it.
STOP_LINE_EAST_M = -12.0
LANE1_NORTH_M = -1.83
ATOL_M = 0.01  # 1 cm: positions through the local frame and back


# --- vehicle ------------------------------------------------------------------------


def test_vehicle_constant_acceleration_matches_closed_form() -> None:
    lim = VehicleLimits()
    s = VehicleState(distance_to_stop_m=100.0, speed_mps=5.0)
    for _ in range(20):
        s = step_vehicle(s, 1.0, 0.1, lim)
    # 2 s at 1 m/s^2 from 5 m/s: v = 7, travelled 5*2 + 0.5*1*4 = 12 m
    assert s.speed_mps == pytest.approx(7.0)
    assert s.distance_to_stop_m == pytest.approx(88.0)


def test_vehicle_acceleration_is_clipped_to_the_limits() -> None:
    lim = VehicleLimits(max_accel_mps2=2.0, max_decel_mps2=4.0)
    s = VehicleState(distance_to_stop_m=50.0, speed_mps=10.0)
    assert step_vehicle(s, 9.0, 1.0, lim).accel_mps2 == 2.0
    assert step_vehicle(s, -9.0, 1.0, lim).accel_mps2 == -4.0


def test_vehicle_braking_stops_inside_the_step_and_never_reverses() -> None:
    s = VehicleState(distance_to_stop_m=10.0, speed_mps=2.0)
    after = step_vehicle(s, -4.0, 1.0, VehicleLimits())
    assert after.speed_mps == 0.0
    assert after.distance_to_stop_m == pytest.approx(10.0 - 2.0 * 2.0 / (2 * 4.0))
    assert step_vehicle(after, -4.0, 1.0, VehicleLimits()).distance_to_stop_m == pytest.approx(
        after.distance_to_stop_m
    )


def test_vehicle_speed_limit_holds() -> None:
    lim = VehicleLimits(max_speed_mps=10.0)
    s = VehicleState(distance_to_stop_m=100.0, speed_mps=9.5)
    after = step_vehicle(s, 2.0, 1.0, lim)
    assert after.speed_mps == 10.0
    # 0.25 s to reach 10 m/s (9.5*0.25 + 0.0625), then 0.75 s at 10 m/s
    assert after.distance_to_stop_m == pytest.approx(100.0 - (2.375 + 0.0625 + 7.5))


@settings(max_examples=60, deadline=None)
@given(
    v=st.floats(0.0, 30.0),
    a=st.floats(-20.0, 20.0),
    dt=st.floats(0.01, 2.0),
)
def test_vehicle_step_never_moves_backwards_and_keeps_speed_in_range(
    v: float, a: float, dt: float
) -> None:
    """Property: distance to the line never grows; speed stays in [0, max]."""
    lim = VehicleLimits()
    s = VehicleState(distance_to_stop_m=0.0, speed_mps=v)
    after = step_vehicle(s, a, dt, lim)
    assert after.distance_to_stop_m <= 1e-12
    assert 0.0 <= after.speed_mps <= max(v, lim.max_speed_mps)


def test_vehicle_refuses_a_non_positive_step() -> None:
    with pytest.raises(InvalidInputError):
        step_vehicle(VehicleState(distance_to_stop_m=1.0, speed_mps=1.0), 0.0, 0.0, VehicleLimits())


# --- controller ---------------------------------------------------------------------

CTRL = FixedTimeController(
    green_s=20.0, yellow_s=3.0, red_s=17.0, offset_s=T0, intersection_id=1001, signal_group=2
)


@pytest.mark.parametrize(
    ("dt_s", "color", "left_s"),
    [
        (0.0, SignalColor.GREEN, 20.0),
        (19.9, SignalColor.GREEN, 0.1),
        (20.0, SignalColor.YELLOW, 3.0),
        (23.0, SignalColor.RED, 17.0),
        (39.5, SignalColor.RED, 0.5),
        (40.0, SignalColor.GREEN, 20.0),
        (-1.0, SignalColor.RED, 1.0),
    ],
)
def test_controller_cycles_green_yellow_red(dt_s: float, color: SignalColor, left_s: float) -> None:
    p = CTRL.phase_at(T0 + dt_s)
    assert p.color is color
    assert p.end_unix_s - (T0 + dt_s) == pytest.approx(left_s)


def test_controller_starting_in_puts_the_phase_where_asked() -> None:
    c = FixedTimeController.starting_in(
        SignalColor.RED, 14.0, at_unix_s=T0, green_s=20.0, yellow_s=3.0, red_s=20.0,
        intersection_id=1001, signal_group=2,
    )  # fmt: skip
    p = c.phase_at(T0)
    assert p.color is SignalColor.RED
    assert p.end_unix_s - T0 == pytest.approx(14.0)


@settings(max_examples=60, deadline=None)
@given(dt_s=st.floats(0.0, 200.0))
def test_spat_time_marks_decode_to_the_phase_end(dt_s: float) -> None:
    """Property: decoding the SPaT's minEndTime with the core gives the phase end (0.05 s),
    maxEndTime equals minEndTime (fixed time), across the top of the hour."""
    t = T0 + dt_s
    ist = CTRL.spat_at(t, edition=ED).intersections[0]
    msg_t = message_time_unix(moy=ist.moy, timestamp_ms=ist.timestamp_ms, receive_unix_s=t)
    assert msg_t is not None
    assert msg_t == pytest.approx(t, abs=0.0005)
    timing = ist.states[0].current.timing
    assert timing is not None
    assert timing.max_end_ds == timing.min_end_ds
    rem = seconds_until(timing.min_end_ds, seconds_of_hour(msg_t), edition=ED)
    assert rem is not None
    assert msg_t + rem == pytest.approx(CTRL.phase_at(t).end_unix_s, abs=0.051)


def test_spat_phase_states_are_the_j2735_codes() -> None:
    states = [CTRL.spat_at(T0 + dt).intersections[0].states[0].current.state for dt in (1, 21, 30)]
    assert states == [
        MovementPhaseState.PROTECTED_MOVEMENT_ALLOWED,
        MovementPhaseState.PROTECTED_CLEARANCE,
        MovementPhaseState.STOP_AND_REMAIN,
    ]


@pytest.mark.parametrize(
    ("unix_s", "moy", "ms"),
    [
        (1704067200.0, 0, 0),  # 2024-01-01T00:00:00Z
        (1704067259.999, 0, 59999),
        (1735689599.5, 366 * 1440 - 1, 59500),  # 2024-12-31T23:59:59.5Z, a leap year
    ],
)
def test_spat_clock_fields(unix_s: float, moy: int, ms: int) -> None:
    assert spat_clock_fields(unix_s) == (moy, ms)


# --- GPS ----------------------------------------------------------------------------


def test_lane_path_follows_lane_1_of_the_example() -> None:
    path = LanePath(example_intersection(), lane_id=EXAMPLE_LANE_ID)
    for d in (0.0, 7.5, 40.0, 123.4, -5.0):
        e, n, heading = path.point(d)
        assert e == pytest.approx(STOP_LINE_EAST_M - d, abs=ATOL_M)
        assert n == pytest.approx(LANE1_NORTH_M, abs=ATOL_M)
        assert heading == pytest.approx(90.0)


def test_fix_on_the_lane_is_matched_at_its_distance() -> None:
    compiled = example_intersection()
    path = LanePath(compiled, lane_id=EXAMPLE_LANE_ID)
    fix = path.fix(time_unix_s=T0, distance_to_stop_m=35.0, speed_mps=8.0)
    back = compiled.frame.to_enu(fix.lat_deg, fix.lon_deg)
    assert back.east_m == pytest.approx(STOP_LINE_EAST_M - 35.0, abs=ATOL_M)
    assert back.north_m == pytest.approx(LANE1_NORTH_M, abs=ATOL_M)
    maps = (PreparedMap(geometry=compiled.geometry, compiled=compiled, receive_unix_s=T0),)
    spats = (ReceivedSpat(spat=CTRL.spat_at(T0), receive_unix_s=T0),)
    e, _ = evaluate(fix, maps, spats, AppState(), AppConfig(lane_acquire_fixes=1))
    assert (e.lane_id, e.signal_group) == (1, 2)
    assert e.distance_m == pytest.approx(35.0, abs=0.05)


def test_gps_noise_is_seeded() -> None:
    import random

    path = LanePath(example_intersection(), lane_id=EXAMPLE_LANE_ID)
    noise = GpsNoise(position_m=1.0, speed_mps=0.2, heading_deg=2.0, seed=3)

    def draw(seed: int) -> tuple[float, float]:
        f = path.fix(
            time_unix_s=T0, distance_to_stop_m=30.0, speed_mps=5.0, noise=noise,
            rng=random.Random(seed),
        )  # fmt: skip
        return f.lat_deg, f.speed_mps

    assert draw(3) == draw(3)
    assert draw(3) != draw(4)
    clean = path.fix(time_unix_s=T0, distance_to_stop_m=30.0, speed_mps=5.0)
    assert draw(3) != (clean.lat_deg, clean.speed_mps)


def test_example_map_reads_through_the_readers() -> None:
    g = example_map().intersections[0]
    lane = g.lane(1)
    assert lane is not None
    assert lane.is_ingress
    assert g.vehicle_max_speed_mps() == pytest.approx(11.18)


# --- drivers ------------------------------------------------------------------------


def test_driver_reacts_after_its_reaction_time() -> None:
    from glosa_core.app import Evaluation, Reason

    d = SpeedUpOnRedDriver(accel_mps2=2.0, decel_mps2=0.5, top_speed_mps=9.0, reaction_s=0.5)
    v = VehicleState(distance_to_stop_m=50.0, speed_mps=4.0)

    def obs(t: float, warning: bool) -> Observation:
        e = Evaluation(time_unix_s=T0 + t, reason=Reason.OK, speed_mps=4.0, warning=warning)
        return Observation(t_s=t, vehicle=v, light=SignalColor.RED, evaluation=e)

    assert d.command(obs(0.0, False)) == 2.0
    assert d.command(obs(1.0, True)) == 2.0  # warning seen, not yet acted on
    assert d.command(obs(1.4, True)) == 2.0
    assert d.command(obs(1.5, True)) == -0.5  # 0.5 s later: brakes
    assert d.mode.value == DriverMode.SLOW_DOWN.value
    assert d.command(obs(1.6, False)) == -0.5  # an absence must last the reaction time
    assert d.command(obs(1.7, True)) == -0.5
    assert d.command(obs(1.8, False)) == -0.5
    assert d.command(obs(2.3, False)) == 0.0
    assert d.mode.value == DriverMode.CRUISE.value


# --- the scenarios ------------------------------------------------------------------


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_stories_hold_with_gps_noise_of_30_cm(seed: int) -> None:
    """Every story item passes with 0.3 m (one sigma) of seeded position noise."""
    noise = GpsNoise(position_m=0.3, seed=seed)
    failed = [
        (c.scenario, c.item, c.measured)
        for sc in SCENARIOS
        for c in check_story(run_scenario(sc, noise=noise))
        if not c.passed
    ]
    assert failed == []


def test_story_check_can_fail() -> None:
    """A driver who ignores the warning in RLVW 1 keeps accelerating and runs the red."""
    import dataclasses

    sc = dataclasses.replace(
        scenario("rlvw1"),
        make_driver=lambda: SpeedUpOnRedDriver(
            accel_mps2=2.0, decel_mps2=0.4, top_speed_mps=9.0, reaction_s=1000.0
        ),
    )
    checks = {c.item: c.passed for c in check_story(run_scenario(sc))}
    assert checks["crosses the stop line on green"] is False
    assert checks["driver slows down after the warning"] is False


def test_runs_are_deterministic() -> None:
    a = run_scenario(scenario("glosa1"))
    b = run_scenario(scenario("glosa1"))
    assert [(s.distance_m, s.evaluation.approach_state) for s in a.steps] == [
        (s.distance_m, s.evaluation.approach_state) for s in b.steps
    ]


def test_scenario_lookup_refuses_unknown_names() -> None:
    with pytest.raises(InvalidInputError):
        scenario("rlvw9")


def test_lane_path_refuses_an_unplaced_lane() -> None:
    with pytest.raises(InvalidInputError):
        LanePath(example_intersection(), lane_id=99)


def test_math_of_the_example_heading() -> None:
    _, _, heading = LanePath(example_intersection(), lane_id=2).point(10.0)
    assert math.isclose(heading, 270.0)  # lane 2 runs west on the east leg


def test_noisy_heading_near_north_stays_in_range() -> None:
    """Regression: a heading just below 0 must wrap to [0, 360), never to 360.0."""
    import random

    path = LanePath(example_intersection(), lane_id=3)  # lane 3 runs north (0 deg)
    noise = GpsNoise(heading_deg=1e-15, seed=1)
    rng = random.Random(1)
    for _ in range(200):
        f = path.fix(time_unix_s=T0, distance_to_stop_m=20.0, speed_mps=5.0, noise=noise, rng=rng)
        assert f.heading_deg is not None
        assert 0.0 <= f.heading_deg < 360.0
