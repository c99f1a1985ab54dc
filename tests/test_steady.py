"""Steady output under GNSS noise (issue 17, item 5): coasting on the held lane over missed
fixes, and the display hold of the RLVW warning (docs/application.md, "Hysteresis")."""

from __future__ import annotations

import itertools
from typing import Final

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from glosa_core.app import AppConfig, AppState, Evaluation, Fix, Reason, ReceivedSpat, evaluate
from glosa_core.errors import InvalidInputError
from glosa_core.glosa import GlosaOptions
from glosa_core.signal import MovementPhaseState
from glosa_core.sim.gps import GpsNoise
from glosa_core.sim.scenarios import SCENARIOS, run_scenario, scenario
from glosa_core.sim.story import check_story
from tests._build import bool_converted_when_compiled
from tests.test_app import T0, example_prepared, fix_on_lane1, spat

S = MovementPhaseState
RED: Final = S.STOP_AND_REMAIN
GREEN: Final = S.PROTECTED_MOVEMENT_ALLOWED
OFF_LANE_M: Final = 8.0  # an outlier beyond the held lane's widened gate (3.66 m)
CONFIG: Final = AppConfig(lane_acquire_fixes=1)
EXACT: Final = AppConfig(lane_acquire_fixes=1, glosa=GlosaOptions.paper())
DT_S: Final = 0.1


def _step(
    f: Fix,
    spat_t: float,
    events: tuple[tuple[S, float, float], ...],
    state: AppState,
    cfg: AppConfig,
) -> tuple[Evaluation, AppState]:
    received = ReceivedSpat(spat=spat(spat_t, *events), receive_unix_s=spat_t + 0.01)
    return evaluate(f, example_prepared(), [received], state, cfg)


def _red(t: float, until: float) -> tuple[tuple[S, float, float], ...]:
    return ((RED, until - t, until - t),)


# ---------------------------------------------------------------------------------------
# coasting
# ---------------------------------------------------------------------------------------


def test_a_held_lane_survives_an_outlier_fix_by_coasting_on_dead_reckoning() -> None:
    ev, state = _step(fix_on_lane1(60.0, T0 + 0.1), T0, _red(T0, T0 + 20.0), AppState(), CONFIG)
    assert ev.lane_id == 1
    assert not ev.coasting
    assert ev.distance_m is not None
    matched_m = ev.distance_m
    outlier = fix_on_lane1(59.0, T0 + 0.2, lateral_m=OFF_LANE_M)
    ev, state = _step(outlier, T0 + 0.1, _red(T0 + 0.1, T0 + 20.0), state, CONFIG)
    assert ev.reason is Reason.OK
    assert ev.coasting
    assert ev.lane_id == 1
    assert ev.signal_group == 2
    assert ev.distance_m == pytest.approx(
        matched_m - 1.0, abs=1e-5
    )  # 10 m/s for 0.1 s (UNIX-time float steps: 1e-6 m)
    assert ev.straight_distance_m is None
    assert ev.lateral_offset_m is None
    assert ev.remaining_s is not None
    ev, _ = _step(fix_on_lane1(58.0, T0 + 0.3), T0 + 0.2, _red(T0 + 0.2, T0 + 20.0), state, CONFIG)
    assert ev.lane_id == 1
    assert not ev.coasting
    assert ev.distance_m == pytest.approx(58.0, abs=1e-5)


def test_coasting_integrates_the_mean_of_the_two_speeds() -> None:
    ev, state = _step(
        fix_on_lane1(60.0, T0 + 0.1, speed=10.0), T0, _red(T0, T0 + 20.0), AppState(), CONFIG
    )
    assert ev.distance_m is not None
    matched_m = ev.distance_m
    outlier = fix_on_lane1(0.0, T0 + 0.3, speed=6.0, lateral_m=OFF_LANE_M)
    ev, _ = _step(outlier, T0 + 0.2, _red(T0 + 0.2, T0 + 20.0), state, CONFIG)
    assert ev.coasting
    assert ev.distance_m == pytest.approx(matched_m - 0.5 * (10.0 + 6.0) * 0.2, abs=1e-5)


def test_coasting_stops_after_lane_coast_fixes_misses_then_no_lane() -> None:
    cfg = AppConfig(lane_acquire_fixes=1, lane_coast_fixes=2, lane_drop_fixes=5)
    ev, state = _step(fix_on_lane1(60.0, T0 + 0.1), T0, _red(T0, T0 + 20.0), AppState(), cfg)
    seen = []
    for k in range(1, 6):
        t = T0 + 0.1 + k * DT_S
        miss = fix_on_lane1(60.0 - k, t, lateral_m=OFF_LANE_M)
        ev, state = _step(miss, t - 0.05, _red(t - 0.05, T0 + 20.0), state, cfg)
        seen.append((ev.reason, ev.coasting))
    assert seen[:2] == [(Reason.OK, True)] * 2
    assert seen[2:4] == [(Reason.NO_LANE, False)] * 2
    assert seen[4] == (Reason.NO_LANE, False)
    assert state.lane_id is None  # the fifth miss drops the lane


def test_lane_coast_fixes_zero_gives_no_lane_on_the_first_miss() -> None:
    cfg = AppConfig(lane_acquire_fixes=1, lane_coast_fixes=0)
    _, state = _step(fix_on_lane1(60.0, T0 + 0.1), T0, _red(T0, T0 + 20.0), AppState(), cfg)
    miss = fix_on_lane1(59.0, T0 + 0.2, lateral_m=OFF_LANE_M)
    ev, state = _step(miss, T0 + 0.1, _red(T0 + 0.1, T0 + 20.0), state, cfg)
    assert ev.reason is Reason.NO_LANE
    assert not ev.coasting
    assert not ev.warning
    assert state.lane_id == 1  # held, not yet dropped


def test_coasting_stops_lane_coast_max_s_after_the_last_matched_fix() -> None:
    # Sparse fixes (1 Hz): the second miss is 2 s after the last match.
    cfg = AppConfig(lane_acquire_fixes=1, lane_coast_max_s=1.5)
    _, state = _step(fix_on_lane1(60.0, T0 + 0.1), T0, _red(T0, T0 + 20.0), AppState(), cfg)
    ev, state = _step(
        fix_on_lane1(50.0, T0 + 1.1, lateral_m=OFF_LANE_M),
        T0 + 1.0,
        _red(T0 + 1.0, T0 + 20.0),
        state,
        cfg,
    )
    assert ev.coasting
    assert ev.distance_m == pytest.approx(50.0, abs=1e-5)
    ev, _ = _step(
        fix_on_lane1(40.0, T0 + 2.1, lateral_m=OFF_LANE_M),
        T0 + 2.0,
        _red(T0 + 2.0, T0 + 20.0),
        state,
        cfg,
    )
    assert ev.reason is Reason.NO_LANE
    assert not ev.coasting


def test_a_coasted_distance_clamps_at_the_stop_line() -> None:
    _, state = _step(fix_on_lane1(0.5, T0 + 0.1), T0, _red(T0, T0 + 20.0), AppState(), CONFIG)
    ev, _ = _step(
        fix_on_lane1(-0.5, T0 + 0.2, lateral_m=OFF_LANE_M),
        T0 + 0.1,
        _red(T0 + 0.1, T0 + 20.0),
        state,
        CONFIG,
    )
    assert ev.coasting
    assert ev.distance_m == 0.0
    assert ev.min_speed_mps is None  # at the line: no band


def test_a_coasted_fix_never_widens_the_band() -> None:
    # Green with 6 s left at 40 m and 8 m/s: a band. A fix 0.1 s later widens its lower
    # bound when matched (within the 1 m/s per second widening rate), not when coasted.
    events = ((GREEN, 6.0, 6.0),)
    ev, state = _step(fix_on_lane1(40.0, T0 + 0.1, speed=8.0), T0, events, AppState(), CONFIG)
    assert ev.min_speed_mps is not None
    assert ev.max_speed_mps is not None
    before = (ev.min_speed_mps, ev.max_speed_mps)
    later = ((GREEN, 5.9, 5.9),)
    matched, _ = _step(fix_on_lane1(39.2, T0 + 0.2, speed=8.0), T0 + 0.1, later, state, CONFIG)
    assert matched.min_speed_mps is not None
    assert matched.min_speed_mps < before[0]  # widened when the position is confirmed
    miss = fix_on_lane1(39.2, T0 + 0.2, speed=8.0, lateral_m=OFF_LANE_M)
    ev, _ = _step(miss, T0 + 0.1, later, state, CONFIG)
    assert ev.coasting
    assert ev.advice is not None
    assert ev.advice.min_speed_mps is not None
    assert ev.advice.min_speed_mps < before[0]  # this fix's own band reaches lower
    assert (ev.min_speed_mps, ev.max_speed_mps) == before  # but the coasted band does not


def test_no_coasting_on_a_fix_beyond_the_match_range() -> None:
    _, state = _step(fix_on_lane1(60.0, T0 + 0.1), T0, _red(T0, T0 + 20.0), AppState(), CONFIG)
    far = Fix(time_unix_s=T0 + 0.2, lat_deg=0.0, lon_deg=0.0, speed_mps=10.0, heading_deg=90.0)
    ev, _ = _step(far, T0 + 0.1, _red(T0 + 0.1, T0 + 20.0), state, CONFIG)
    assert ev.reason is Reason.NO_LANE
    assert not ev.coasting


def test_lane_coast_parameters_are_checked() -> None:
    with pytest.raises(InvalidInputError, match="lane_coast_fixes"):
        AppConfig(lane_coast_fixes=-1)
    with pytest.raises(InvalidInputError, match="lane_coast_max_s"):
        AppConfig(lane_coast_max_s=11.0)
    with pytest.raises(InvalidInputError, match="warning_min_on_s"):
        GlosaOptions(warning_min_on_s=-0.1)
    with pytest.raises(InvalidInputError, match="warning_release_margin_m"):
        GlosaOptions(warning_release_margin_m=float("nan"))


@bool_converted_when_compiled
def test_a_bool_lane_coast_count_is_refused() -> None:
    with pytest.raises(InvalidInputError, match="lane_coast_fixes"):
        AppConfig(lane_coast_fixes=True)


# ---------------------------------------------------------------------------------------
# the warning hold
# ---------------------------------------------------------------------------------------


def test_paper_options_show_the_exact_warning_without_a_hold() -> None:
    o = GlosaOptions.paper()
    assert (o.warning_min_on_s, o.warning_release_margin_m) == (0.0, 0.0)


def _boundary_walk(offsets_m: list[float], cfg: AppConfig) -> list[tuple[bool, bool]]:
    """A vehicle at 10 m/s on red with its distance ``v t_rem + offset`` at each fix (the
    boundary of equation (3), with position noise): (shown, exact) per fix."""
    until = T0 + 8.0
    state = AppState()
    out = []
    for k, off in enumerate(offsets_m):
        t = T0 + 0.1 * (k + 1)
        distance = 10.0 * (until - t) + off
        ev, state = _step(fix_on_lane1(distance, t), t - 0.05, _red(t - 0.05, until), state, cfg)
        assert ev.reason is Reason.OK
        assert ev.advice is not None
        out.append((ev.warning, ev.advice.rlvw_warning))
    return out


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(-3.0, 3.0), min_size=2, max_size=40))
def test_property_the_hold_never_turns_off_a_warning_the_equations_give(
    offsets: list[float],
) -> None:
    """Whatever the distances around the boundary of equation (3): every fix on which the
    equation warns shows the warning (the hold only ever adds one)."""
    for shown, exact in _boundary_walk(offsets, CONFIG):
        assert shown or not exact


@settings(max_examples=40, deadline=None)
@given(st.lists(st.floats(-3.0, 3.0), min_size=2, max_size=40))
def test_property_paper_options_show_exactly_the_equations(offsets: list[float]) -> None:
    """With GlosaOptions.paper() the shown warning is equations (1)-(3) on every fix."""
    for shown, exact in _boundary_walk(offsets, EXACT):
        assert shown == exact


def test_a_one_fix_warning_is_held_for_the_minimum_on_time() -> None:
    # Warn on the first fix only (0.5 m inside), then 5 m clear of the boundary.
    walk = _boundary_walk([-0.5] + [5.0] * 15, CONFIG)
    shown = [s for s, _ in walk]
    assert [e for _, e in walk] == [True] + [False] * 15
    assert shown == [True] * 10 + [False] * 6  # 1.0 s at 10 Hz, then released


def test_a_held_warning_stays_on_within_the_release_margin() -> None:
    # After the minimum on-time, 0.6 m clear (inside the 1 m margin) holds; 1.5 m releases.
    walk = _boundary_walk([-0.5] + [0.6] * 14 + [1.5] * 3, CONFIG)
    assert [s for s, _ in walk] == [True] * 15 + [False] * 3


def test_a_held_warning_is_released_when_the_colour_changes() -> None:
    # Red for 0.4 s more at 3 m and 10 m/s: warned. Half a second later (inside the
    # minimum on-time) the light is green: the red's warning is not carried onto it.
    until = T0 + 0.5
    state = AppState()
    ev, state = _step(fix_on_lane1(3.0, T0 + 0.1), T0 + 0.05, _red(T0 + 0.05, until), state, CONFIG)
    assert ev.warning
    green = ((GREEN, 20.0, 20.0),)
    ev, _ = _step(fix_on_lane1(2.5, T0 + 0.6), T0 + 0.55, green, state, CONFIG)
    assert ev.reason is Reason.OK
    assert ev.advice is not None
    assert not ev.advice.rlvw_warning
    assert not ev.warning


def test_a_held_warning_is_released_at_rest() -> None:
    until = T0 + 20.0
    ev, state = _step(
        fix_on_lane1(100.0, T0 + 0.1), T0 + 0.05, _red(T0 + 0.05, until), AppState(), CONFIG
    )
    assert ev.warning
    stopped = fix_on_lane1(99.0, T0 + 0.2, speed=0.0)
    ev, _ = _step(stopped, T0 + 0.15, _red(T0 + 0.15, until), state, CONFIG)
    assert not ev.warning


def test_a_held_warning_is_dropped_with_untrusted_timing() -> None:
    until = T0 + 20.0
    ev, state = _step(
        fix_on_lane1(100.0, T0 + 0.1), T0 + 0.05, _red(T0 + 0.05, until), AppState(), CONFIG
    )
    assert ev.warning
    stale = ReceivedSpat(spat=spat(T0 - 5.0, *_red(T0 - 5.0, until)), receive_unix_s=T0 - 4.99)
    ev, _ = evaluate(fix_on_lane1(99.0, T0 + 0.2), example_prepared(), [stale], state, CONFIG)
    assert ev.reason is not Reason.OK
    assert not ev.warning


# ---------------------------------------------------------------------------------------
# the demo under noise (benchmarks/noise_sweep.py measures all seeds and noises)
# ---------------------------------------------------------------------------------------


def _flips(steps_warning: list[bool]) -> int:
    return sum(a != b for a, b in itertools.pairwise(steps_warning))


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("name", [s.name for s in SCENARIOS])
def test_demo_at_half_a_metre_of_noise_shows_one_warning_episode_per_approach(
    name: str, seed: int
) -> None:
    """At 0.5 m noise the warning comes on and goes off once before the line (as without
    noise), and every story item passes."""
    s = scenario(name)
    run = run_scenario(s, noise=GpsNoise(position_m=0.5, seed=seed))
    warnings = [st_.evaluation.warning for st_ in run.steps if st_.distance_m > 0.0]
    noiseless = run_scenario(s)
    expected = _flips([st_.evaluation.warning for st_ in noiseless.steps if st_.distance_m > 0.0])
    assert expected == 2
    assert _flips(warnings) == expected
    assert all(c.passed for c in check_story(run))
    for st_ in run.steps:  # and the hold never hid a warning the equations gave
        advice = st_.evaluation.advice
        assert st_.evaluation.warning or advice is None or not advice.rlvw_warning


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("name", ["rlvw1", "rlvw2", "glosa1"])
def test_demo_at_one_and_a_half_metres_never_blanks_a_held_lane_before_the_line(
    name: str, seed: int
) -> None:
    """At 1.5 m noise, once a lane is shown, no fix before the stop line shows none: the
    misses are coasted."""
    run = run_scenario(scenario(name), noise=GpsNoise(position_m=1.5, seed=seed))
    before = [s.evaluation for s in run.steps if s.distance_m > 0.0]
    first = next(i for i, e in enumerate(before) if e.lane_id is not None)
    assert all(e.lane_id is not None for e in before[first:])
    assert any(e.coasting for e in before[first:])  # there were misses, and they coasted


def test_demo_without_coasting_blanks_at_one_and_a_half_metres() -> None:
    """The regression the coasting fixes: with lane_coast_fixes=0 the same run blanks."""
    cfg = AppConfig(yellow_s=3.0, lane_coast_fixes=0)
    run = run_scenario(scenario("rlvw2"), noise=GpsNoise(position_m=1.5, seed=0), config=cfg)
    before = [s.evaluation for s in run.steps if s.distance_m > 0.0]
    first = next(i for i, e in enumerate(before) if e.lane_id is not None)
    assert any(e.reason is Reason.NO_LANE for e in before[first:])
