"""Rows G20..G20e of ``docs/algorithms.md``: the speed profile for automated vehicles
(``glosa_core.profile``). Hand-computed cases use rates of 1 m/s² so the triangles of
the distance equation can be checked on paper; the properties hold for any inputs."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from glosa_core.errors import InvalidInputError
from glosa_core.glosa import GlosaOptions, glosa_advice
from glosa_core.profile import (
    PROFILE_DISTANCE_TOLERANCE_M,
    PROFILE_TIME_TOLERANCE_S,
    ProfileReason,
    ProfileSegment,
    SpeedProfile,
    profile_for_advice,
    profile_speed_at_distance,
    profile_speed_at_time,
    speed_profile,
)
from glosa_core.signal import SignalColor

UNIT = GlosaOptions(accel_mps2=1.0, decel_mps2=1.0, min_advisory_speed_mps=1.0)
TOL = 1e-9


def _pieces(p: SpeedProfile) -> list[tuple[float, float, float]]:
    # (start_s, duration_s, accel) of every segment, rounded for comparison.
    return [(round(s.start_s, 9), round(s.duration_s, 9), s.accel_mps2) for s in p.segments]


def test_row_g20_slow_cruise_then_speed_up_to_the_limit_at_the_line() -> None:
    # 10 -> 6 m/s in 4 s (32 m), 12 s at 6 m/s (72 m), 6 -> 10 m/s in 4 s (32 m):
    # 136 m in 20 s, d = u T + (v - u)^2 / 2 + (w - u)^2 / 2 = 120 + 8 + 8.
    p = speed_profile(136.0, 10.0, 20.0, speed_limit_mps=10.0, options=UNIT)
    assert p.reason is ProfileReason.ACCELERATE_TO_LINE
    assert p.cruise_speed_mps == pytest.approx(6.0, abs=TOL)
    assert p.line_speed_mps == pytest.approx(10.0, abs=TOL)
    assert p.cruise_from_m == pytest.approx(104.0, abs=1e-6)
    assert p.accelerate_from_m == pytest.approx(32.0, abs=1e-6)
    assert _pieces(p) == [(0.0, 4.0, -1.0), (4.0, 12.0, 0.0), (16.0, 4.0, 1.0)]
    assert p.arrival_s == pytest.approx(20.0, abs=TOL)


def test_row_g20_the_road_options_example_by_the_quadratic() -> None:
    # 500 m at 13.9 m/s in 50 s, A = 1, B = 1.5, crossing at 13.9:
    # 50 u + (13.9 - u)^2 (1/3 + 1/2) = 500  <=>  5 u^2 + 161 u - 2033.95 = 0.
    p = speed_profile(500.0, 13.9, 50.0, speed_limit_mps=13.9, options=GlosaOptions.road())
    u = (-161.0 + math.sqrt(161.0**2 + 20.0 * 2033.95)) / 10.0
    assert p.cruise_speed_mps == pytest.approx(u, abs=1e-9)
    assert p.accelerate_from_m == pytest.approx((13.9**2 - u * u) / 2.0, abs=1e-6)
    assert p.cruise_from_m == pytest.approx(500.0 - (13.9**2 - u * u) / 3.0, abs=1e-6)


def test_row_g20_no_room_to_cruise_a_v_below_the_limit() -> None:
    # 46 m in 6 s from 10 m/s, limit 20: no cruise (t_c = 0), down to u then up to w:
    # 6 = (10 - u) + (w - u), 46 = (100 - u^2)/2 + (w^2 - u^2)/2  =>  u = 6, w = 8.
    p = speed_profile(46.0, 10.0, 6.0, speed_limit_mps=20.0, options=UNIT)
    assert p.reason is ProfileReason.ACCELERATE_TO_LINE
    assert p.cruise_speed_mps == pytest.approx(6.0, abs=1e-6)
    assert p.line_speed_mps == pytest.approx(8.0, abs=1e-6)
    assert [s.accel_mps2 for s in p.segments] == [-1.0, 1.0]
    assert p.segments[0].duration_s == pytest.approx(4.0, abs=1e-6)


def test_row_g20_the_minimum_advisory_speed_bounds_the_cruise() -> None:
    # Cruise at v_min = 5: 120.5 = 5 * 20 + 25/2 + (w - 5)^2 / 2  =>  w = 9 (< the limit 10).
    opt = GlosaOptions(accel_mps2=1.0, decel_mps2=1.0, min_advisory_speed_mps=5.0)
    p = speed_profile(120.5, 10.0, 20.0, speed_limit_mps=10.0, options=opt)
    assert p.cruise_speed_mps == pytest.approx(5.0, abs=TOL)
    assert p.line_speed_mps == pytest.approx(9.0, abs=1e-6)
    assert p.accelerate_from_m == pytest.approx((81.0 - 25.0) / 2.0, abs=1e-5)


def test_row_g20b_the_fastest_arrival_holds_the_limit() -> None:
    p = speed_profile(100.0, 10.0, 10.0, speed_limit_mps=10.0, options=UNIT)
    assert p.reason is ProfileReason.HOLD_TO_LINE
    assert p.line_speed_mps == p.cruise_speed_mps == 10.0
    assert p.accelerate_from_m == 0.0
    assert _pieces(p) == [(0.0, 10.0, 0.0)]


def test_row_g20c_too_early_goes_at_the_limit_and_says_it_arrives_later() -> None:
    p = speed_profile(100.0, 10.0, 5.0, speed_limit_mps=10.0, options=UNIT)
    assert p.reason is ProfileReason.LIMIT_ARRIVES_LATER
    assert not p.reason.is_exact
    assert (p.target_arrival_s, p.arrival_s) == (5.0, 10.0)
    # From rest, 10 m: the line comes during the speeding-up, at t = sqrt(2 d / A).
    q = speed_profile(10.0, 0.0, 1.0, speed_limit_mps=10.0, options=UNIT)
    assert q.arrival_s == pytest.approx(math.sqrt(20.0))
    assert q.line_speed_mps == pytest.approx(math.sqrt(20.0))
    assert len(q.segments) == 1


def test_row_g20d_too_late_holds_the_minimum_advisory_speed_and_arrives_earlier() -> None:
    # 10 -> 5 m/s in 5 s (37.5 m), then 62.5 m at 5 m/s: 17.5 s, before the 100 s asked.
    opt = GlosaOptions(accel_mps2=1.0, decel_mps2=1.0, min_advisory_speed_mps=5.0)
    p = speed_profile(100.0, 10.0, 100.0, speed_limit_mps=10.0, options=opt)
    assert p.reason is ProfileReason.SLOWEST_ARRIVES_EARLIER
    assert p.arrival_s == pytest.approx(17.5)
    assert p.cruise_speed_mps == p.line_speed_mps == 5.0


def test_row_g20e_the_advised_speed_held_where_no_profile_reaches_the_arrival() -> None:
    # The paper's constant-speed band: 13.9 m/s from rest, 100 m, "arrive in 100/13.9 s",
    # which no car at rest can: the advised speed, changed to at A and held.
    opt = GlosaOptions.paper()
    a = glosa_advice(
        SignalColor.GREEN, 100.0, 0.0, speed_limit_mps=13.9, min_end_s=60.0, options=opt
    )
    p = profile_for_advice(a, 100.0, 0.0, speed_limit_mps=13.9, options=opt)
    assert p is not None
    assert p.reason is ProfileReason.ADVISED_SPEED_HELD
    assert p.target_arrival_s == pytest.approx(100.0 / 13.9)
    assert p.arrival_s > p.target_arrival_s


def test_profile_for_advice_none_without_a_band_and_arrives_at_the_window_start() -> None:
    opt = GlosaOptions.road()
    none = glosa_advice(SignalColor.RED, 100.0, 13.9, speed_limit_mps=13.9, min_end_s=None)
    assert profile_for_advice(none, 100.0, 13.9, speed_limit_mps=13.9, options=opt) is None
    # Red for 30 s, 300 m: the arrival window starts at 30 + 1 s (the road margin).
    a = glosa_advice(
        SignalColor.RED,
        300.0,
        13.9,
        speed_limit_mps=13.9,
        min_end_s=30.0,
        max_end_s=30.0,
        green_s=30.0,
        options=opt,
    )
    p = profile_for_advice(a, 300.0, 13.9, speed_limit_mps=13.9, options=opt)
    assert p is not None
    assert p.reason is ProfileReason.ACCELERATE_TO_LINE
    assert p.arrival_s == pytest.approx(31.0, abs=1e-9)
    assert a.advised_speed_mps is not None
    assert p.line_speed_mps == 13.9 > a.advised_speed_mps


def test_speed_at_time_and_distance_by_hand() -> None:
    p = speed_profile(136.0, 10.0, 20.0, speed_limit_mps=10.0, options=UNIT)
    assert profile_speed_at_time(p, 0.0) == 10.0
    assert profile_speed_at_time(p, 2.0) == pytest.approx(8.0)
    assert profile_speed_at_time(p, 10.0) == pytest.approx(6.0)
    assert profile_speed_at_time(p, 18.0) == pytest.approx(8.0)
    assert profile_speed_at_time(p, 25.0) == pytest.approx(10.0)  # after the line: held
    # At t = 2 s: 18 m covered (10*2 - 2), 118 m to go; at t = 18 s: 14 m into the last
    # segment, which starts 32 m before the line.
    assert profile_speed_at_distance(p, 118.0) == pytest.approx(8.0)
    assert profile_speed_at_distance(p, 18.0) == pytest.approx(8.0)
    assert profile_speed_at_distance(p, 50.0) == pytest.approx(6.0)
    assert profile_speed_at_distance(p, -3.0) == pytest.approx(10.0)


@pytest.mark.parametrize(
    ("call", "name"),
    [
        (lambda: speed_profile(0.0, 10.0, 5.0, speed_limit_mps=10.0), "distance_m"),
        (lambda: speed_profile(10.0, -1.0, 5.0, speed_limit_mps=10.0), "speed_mps"),
        (lambda: speed_profile(10.0, 1.0, math.nan, speed_limit_mps=10.0), "arrival_s"),
        (lambda: speed_profile(10.0, 1.0, -1.0, speed_limit_mps=10.0), "arrival_s"),
        (lambda: speed_profile(10.0, 1.0, 5.0, speed_limit_mps=0.0), "speed_limit_mps"),
        (
            lambda: profile_speed_at_time(speed_profile(10.0, 1.0, 5.0, speed_limit_mps=9.0), -1.0),
            "time_s",
        ),
        (
            lambda: profile_speed_at_distance(
                speed_profile(10.0, 1.0, 5.0, speed_limit_mps=9.0), 11.0
            ),
            "distance_m",
        ),
        (
            lambda: ProfileSegment(
                start_s=0.0,
                duration_s=0.0,
                start_distance_m=1.0,
                start_speed_mps=1.0,
                accel_mps2=0.0,
            ),
            "duration_s",
        ),
    ],
)
def test_bad_arguments_name_the_field(call: object, name: str) -> None:
    assert callable(call)
    with pytest.raises(InvalidInputError, match=name):
        call()


def test_wrong_types_name_the_field() -> None:
    """``glosa_core.profile`` stays pure Python in the compiled build too, so its own checks
    give ``InvalidInputError`` in both builds."""
    with pytest.raises(InvalidInputError, match="options"):
        speed_profile(10.0, 1.0, 5.0, speed_limit_mps=9.0, options="road")  # type: ignore[arg-type]
    with pytest.raises(InvalidInputError, match="advice"):
        profile_for_advice("advice", 10.0, 1.0, speed_limit_mps=9.0)  # type: ignore[arg-type]
    with pytest.raises(InvalidInputError, match="profile"):
        profile_speed_at_time("profile", 1.0)  # type: ignore[arg-type]


# ---------------------------------------------------------------------------------------
# Properties
# ---------------------------------------------------------------------------------------

_options = st.builds(
    GlosaOptions,
    accel_mps2=st.floats(0.3, 3.0),
    decel_mps2=st.floats(0.3, 4.0),
    min_advisory_speed_mps=st.floats(0.5, 8.0),
)
_d = st.floats(0.5, 1500.0)
_v = st.floats(0.0, 25.0)
_t = st.floats(0.0, 200.0)
_lim = st.floats(2.0, 30.0)


def _distance_by_trapezoids(p: SpeedProfile) -> float:
    # Independent of the segments' own end distances: speed is linear in each segment.
    total = 0.0
    for s in p.segments:
        v1 = profile_speed_at_time(p, s.start_s)
        v2 = profile_speed_at_time(p, s.end_s) if s is not p.segments[-1] else p.line_speed_mps
        total += 0.5 * (v1 + v2) * s.duration_s
    return total


@settings(max_examples=400, deadline=None)
@given(d=_d, v=_v, t=_t, lim=_lim, opt=_options)
def test_property_never_above_the_limit_unless_already_faster(
    d: float, v: float, t: float, lim: float, opt: GlosaOptions
) -> None:
    """No segment is ever faster than the limit, or than the start speed where the
    vehicle already drives above it (it then only slows down)."""
    p = speed_profile(d, v, t, speed_limit_mps=lim, options=opt)
    cap = max(lim, v) * (1.0 + 1e-12) + 1e-12
    for s in p.segments:
        assert s.start_speed_mps <= cap
        assert s.end_speed_mps <= cap
    assert p.line_speed_mps <= cap


@settings(max_examples=400, deadline=None)
@given(d=_d, v=_v, t=_t, lim=_lim, opt=_options)
def test_property_accelerations_within_the_comfortable_bounds(
    d: float, v: float, t: float, lim: float, opt: GlosaOptions
) -> None:
    """Every segment's acceleration is -decel_mps2, 0 or +accel_mps2."""
    p = speed_profile(d, v, t, speed_limit_mps=lim, options=opt)
    for s in p.segments:
        assert s.accel_mps2 in (-opt.decel_mps2, 0.0, opt.accel_mps2)


@settings(max_examples=400, deadline=None)
@given(d=_d, v=_v, t=_t, lim=_lim, opt=_options)
def test_property_an_exact_profile_reaches_the_line_at_the_target_time(
    d: float, v: float, t: float, lim: float, opt: GlosaOptions
) -> None:
    """G20, G20b: the last segment ends at the target time within PROFILE_TIME_TOLERANCE_S,
    and the distance driven (trapezoids of the speed) is the distance to the line within
    PROFILE_DISTANCE_TOLERANCE_M (relative to the distance, for long approaches);
    G20c/G20d arrive later/earlier, as they say."""
    p = speed_profile(d, v, t, speed_limit_mps=lim, options=opt)
    driven = _distance_by_trapezoids(p)
    assert abs(driven - d) <= PROFILE_DISTANCE_TOLERANCE_M * max(1.0, d)
    if p.reason.is_exact:
        assert abs(p.arrival_s - t) <= PROFILE_TIME_TOLERANCE_S
        assert abs(p.segments[-1].end_distance_m) <= PROFILE_DISTANCE_TOLERANCE_M * max(1.0, d)
    elif p.reason is ProfileReason.LIMIT_ARRIVES_LATER:
        assert p.arrival_s > t
    else:
        assert p.reason is ProfileReason.SLOWEST_ARRIVES_EARLIER
        assert p.arrival_s < t


@settings(max_examples=400, deadline=None)
@given(d=_d, v=_v, t=_t, lim=_lim, opt=_options)
def test_property_speed_is_continuous_and_segments_join(
    d: float, v: float, t: float, lim: float, opt: GlosaOptions
) -> None:
    """Each segment starts where, when and at the speed the one before ends; the speed
    at time changes by no more than the comfortable rate times the time step."""
    p = speed_profile(d, v, t, speed_limit_mps=lim, options=opt)
    assert p.segments[0].start_s == 0.0
    assert p.start_speed_mps == v
    assert p.start_distance_m == d
    for a, b in zip(p.segments, p.segments[1:], strict=False):
        assert b.start_s == pytest.approx(a.end_s, abs=1e-9)
        assert b.start_speed_mps == pytest.approx(a.end_speed_mps, abs=1e-9)
        assert b.start_distance_m == pytest.approx(a.end_distance_m, abs=1e-6)
    rate = max(opt.accel_mps2, opt.decel_mps2)
    n = 50
    end = p.segments[-1].end_s
    for i in range(n):
        t1, t2 = end * i / n, end * (i + 1) / n
        dv = abs(profile_speed_at_time(p, t2) - profile_speed_at_time(p, t1))
        assert dv <= rate * (t2 - t1) + 1e-9


@settings(max_examples=400, deadline=None)
@given(
    d=st.floats(5.0, 800.0),
    v=st.floats(0.0, 16.0),
    color=st.sampled_from([SignalColor.RED, SignalColor.GREEN]),
    end=st.floats(1.0, 90.0),
    spread=st.floats(0.0, 20.0),
    green=st.floats(3.0, 60.0),
)
def test_property_the_line_crossing_is_inside_the_green_window(
    d: float, v: float, color: SignalColor, end: float, spread: float, green: float
) -> None:
    """For any band of the road options, the profile is exact, crosses the line inside
    the arrival window (so inside the green window), at the advised speed or faster."""
    opt = GlosaOptions.road()
    a = glosa_advice(
        color,
        d,
        v,
        speed_limit_mps=13.9,
        min_end_s=end,
        max_end_s=end + spread,
        likely_end_s=end,
        green_s=green,
        options=opt,
    )
    p = profile_for_advice(a, d, v, speed_limit_mps=13.9, options=opt)
    if a.advised_speed_mps is None:
        assert p is None
        return
    assert p is not None
    assert p.reason.is_exact
    assert a.window_start_s is not None
    assert a.window_end_s is not None
    assert a.window_start_s - PROFILE_TIME_TOLERANCE_S <= p.arrival_s
    assert p.arrival_s <= a.window_end_s - opt.arrival_margin_end_s + PROFILE_TIME_TOLERANCE_S
    u = a.advised_speed_mps
    change_m = (u * u - v * v) / (2.0 * opt.accel_mps2) if u >= v else (v * v - u * u) / 3.0
    if change_m < d:  # the band's car reaches u before the line and crosses at u
        assert p.line_speed_mps >= u - 1e-6


@settings(max_examples=300, deadline=None)
@given(
    d=st.floats(allow_nan=True, allow_infinity=True),
    v=st.floats(allow_nan=True, allow_infinity=True),
    t=st.floats(allow_nan=True, allow_infinity=True),
    lim=st.floats(allow_nan=True, allow_infinity=True),
)
def test_property_only_invalid_input_error_escapes(
    d: float, v: float, t: float, lim: float
) -> None:
    """Any floats: a profile or InvalidInputError, nothing else."""
    try:
        p = speed_profile(d, v, t, speed_limit_mps=lim)
    except InvalidInputError:
        return
    assert isinstance(p, SpeedProfile)


def test_profile_options_change_the_rates_not_the_arrival_time() -> None:
    # The arrival time is the advice's (its own rates); the profile brakes at 0.3 m/s².
    opt = GlosaOptions.road()
    gentle = GlosaOptions(decel_mps2=0.3)
    a = glosa_advice(
        SignalColor.RED,
        400.0,
        13.9,
        speed_limit_mps=13.9,
        min_end_s=30.0,
        max_end_s=30.0,
        green_s=30.0,
        options=opt,
    )
    p = profile_for_advice(a, 400.0, 13.9, speed_limit_mps=13.9, options=opt)
    q = profile_for_advice(
        a, 400.0, 13.9, speed_limit_mps=13.9, options=opt, profile_options=gentle
    )
    assert p is not None
    assert q is not None
    assert q.reason is ProfileReason.ACCELERATE_TO_LINE
    assert q.target_arrival_s == p.target_arrival_s == pytest.approx(31.0)
    assert q.segments[0].accel_mps2 == -0.3
    assert p.segments[0].accel_mps2 == -1.5
    # Braking later and more gently, it must cruise slower to lose the same time.
    assert q.cruise_speed_mps < p.cruise_speed_mps
