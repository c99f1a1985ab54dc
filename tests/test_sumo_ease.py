"""The band for a driver who eases off towards it (``GlosaCoreAdvisor.ease_decel_mps2``,
mode ``glosa_core-ease``): what the advisor drives, without SUMO."""

from __future__ import annotations

import dataclasses

import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from glosa_core.errors import InvalidInputError
from glosa_core.glosa import GlosaOptions
from glosa_core.signal import MovementPhaseState, signal_color
from glosa_core.sumo.advisors import BandTarget, GlosaCoreAdvisor, VehicleObservation
from glosa_core.sumo.run import (
    APPLY_ACCEL_MPS2,
    APPLY_DECEL_MPS2,
    EASE_DECEL_MPS2,
    EASE_MIN_SPEED_MPS,
    PROFILE_BLOCKED_HEADWAY_S,
    PROFILE_DETECTOR_M,
    Mode,
    RunConfig,
    advisor_for,
)
from glosa_core.sumo.spat_adapter import DecodedEvent, SignalTiming

LIMIT = 13.88
STEP = 0.5
R, G = MovementPhaseState.STOP_AND_REMAIN, MovementPhaseState.PROTECTED_MOVEMENT_ALLOWED


def _ev(state: MovementPhaseState, t: float) -> DecodedEvent:
    return DecodedEvent(
        state=state, color=signal_color(state), end_min_s=t, end_max_s=t, end_likely_s=t
    )


def _red(d: float, v: float, red_s: float, green_s: float = 30.0) -> VehicleObservation:
    timing = SignalTiming(signal_group=1, events=(_ev(R, red_s), _ev(G, red_s + green_s)))
    return VehicleObservation(
        vehicle_id="v", distance_m=d, speed_mps=v, speed_limit_mps=LIMIT, timing=timing
    )


def test_a_car_faster_than_the_eased_band_lifts_off_at_the_ease_rate() -> None:
    far = _red(400.0, LIMIT, 40.0)
    assert GlosaCoreAdvisor(ease_decel_mps2=0.3).advise(far) == pytest.approx(LIMIT - 0.3 * STEP)
    # The options' band, reached at the loop's rate, asks for a harder slow-down.
    firm = GlosaCoreAdvisor().advise(far)
    assert firm is not None
    assert firm < LIMIT - APPLY_DECEL_MPS2 * STEP


def test_the_eased_band_is_the_band_for_the_ease_deceleration() -> None:
    """The eased target is the library's band for ``decel_mps2`` = the ease rate (a lower
    top speed than the options' band: slowing gently covers more ground), no lower than
    the speed less the ease rate over a step."""
    gentle_adv = GlosaCoreAdvisor(options=dataclasses.replace(GlosaOptions.road(), decel_mps2=0.3))
    for v in (10.0, 11.0, 12.0, LIMIT):
        obs = _red(400.0, v, 40.0)
        gentle, firm = gentle_adv.advise(obs), GlosaCoreAdvisor().advise(obs)
        eased = GlosaCoreAdvisor(ease_decel_mps2=0.3).advise(obs)
        assert eased is not None
        assert gentle is not None
        assert firm is not None
        assert gentle < firm < v
        assert eased == max(gentle, v - 0.3 * STEP)


def test_without_room_to_ease_off_the_band_is_the_options_own() -> None:
    # 100 m before a red of 12 s: 0.3 m/s² cannot lose the time, 1.5 m/s² can.
    near = _red(100.0, LIMIT, 12.0)
    firm = GlosaCoreAdvisor().advise(near)
    assert firm is not None
    assert GlosaCoreAdvisor(ease_decel_mps2=0.3).advise(near) == firm


def test_the_ease_rate_is_checked() -> None:
    with pytest.raises(InvalidInputError, match="ease_decel_mps2"):
        GlosaCoreAdvisor(ease_decel_mps2=0.0)
    with pytest.raises(InvalidInputError, match="ease_decel_mps2"):
        GlosaCoreAdvisor(ease_decel_mps2=0.3, target=BandTarget.PROFILE)


def test_the_ease_mode_and_its_advisor() -> None:
    adv = advisor_for(Mode.GLOSA_CORE_EASE, RunConfig(step_length_s=0.25))
    assert isinstance(adv, GlosaCoreAdvisor)
    assert adv.name == "glosa_core-ease"
    assert adv.target is BandTarget.HIGHEST
    assert adv.ease_decel_mps2 == EASE_DECEL_MPS2
    assert adv.step_s == 0.25
    # The options' band, advised down to a crawl; the reading of traffic is the profile
    # mode's.
    assert adv.options == dataclasses.replace(
        GlosaOptions.road(), min_advisory_speed_mps=EASE_MIN_SPEED_MPS
    )
    assert adv.blocked_headway_s == PROFILE_BLOCKED_HEADWAY_S
    assert adv.blocked_cap
    assert adv.stop_without_band
    assert adv.detector_m == PROFILE_DETECTOR_M
    assert adv.leader_plan


def _eased() -> GlosaCoreAdvisor:
    return GlosaCoreAdvisor(ease_decel_mps2=EASE_DECEL_MPS2, step_s=STEP, follow_check=False)


@settings(max_examples=60, deadline=None)
@given(
    d=st.floats(250.0, 500.0),
    v=st.floats(8.0, LIMIT),
    red_s=st.floats(15.0, 45.0),
)
def test_a_car_that_follows_the_eased_advice_arrives_in_green(
    d: float, v: float, red_s: float
) -> None:
    """Property: a car that drives every target of the eased advisor (at the loop's rate
    limits, SUMO's Euler step) from a red at which it has a band keeps one all the way,
    crosses the line in the green after it, never on red, and while it is faster than its
    target it slows by no more than the ease rate wherever a band for easing off exists.
    (A start without a band, such as 250 m at 13 m/s before a red of 45 s, which not even
    5 m/s can wait out, is no case of the property.)"""
    assume(_eased().advise(_red(d, v, red_s)) is not None)
    adv = _eased()
    gentle = GlosaCoreAdvisor(
        options=dataclasses.replace(GlosaOptions.road(), decel_mps2=EASE_DECEL_MPS2),
        follow_check=False,
    )
    green_s = 30.0
    firm_steps = 0
    t = 0.0
    x = d
    while x > 0.0:
        if t < red_s:
            obs = _red(x, v, red_s - t, green_s)
        else:  # the green has started
            events = (_ev(G, red_s + green_s - t), _ev(R, red_s + green_s + 40.0 - t))
            obs = VehicleObservation(
                vehicle_id="v",
                distance_m=x,
                speed_mps=v,
                speed_limit_mps=LIMIT,
                timing=SignalTiming(signal_group=1, events=events),
            )
        target = adv.advise(obs)
        assert target is not None  # a band all the way (none is asked to stop here)
        new_v = min(max(target, v - APPLY_DECEL_MPS2 * STEP), v + APPLY_ACCEL_MPS2 * STEP)
        if gentle.advise(obs) is not None:  # there is a band for easing off
            assert v - new_v <= EASE_DECEL_MPS2 * STEP + 1e-9
        else:
            firm_steps += 1
        v = new_v
        x -= v * STEP
        t += STEP
        assert t < 200.0
    assert red_s <= t <= red_s + green_s
    assert firm_steps < t / STEP  # eased for part of the way at least


def test_the_property_above_can_fail() -> None:
    """Without easing off, the same car brakes harder than the ease rate (so the
    property's deceleration check has teeth)."""
    adv = GlosaCoreAdvisor(step_s=STEP, follow_check=False)
    target = adv.advise(_red(400.0, LIMIT, 40.0))
    assert target is not None
    assert LIMIT - target > EASE_DECEL_MPS2 * STEP
