"""The speed profile in the SUMO loop's advisor (``BandTarget.PROFILE``, mode
``glosa_core-profile``): what the advisor drives, without SUMO."""

from __future__ import annotations

import pytest

from glosa_core.errors import InvalidInputError
from glosa_core.glosa import GlosaOptions
from glosa_core.profile import ProfileReason, profile_for_advice, profile_speed_at_time
from glosa_core.signal import MovementPhaseState, signal_color
from glosa_core.sumo.advisors import (
    BandTarget,
    GlosaCoreAdvisor,
    ProfileLineSpeed,
    VehicleObservation,
    glosa_core_advice,
)
from glosa_core.sumo.run import PROFILE_DECELS_MPS2, Mode, RunConfig, advisor_for
from glosa_core.sumo.spat_adapter import DecodedEvent, SignalTiming

LIMIT = 13.88
R, G = MovementPhaseState.STOP_AND_REMAIN, MovementPhaseState.PROTECTED_MOVEMENT_ALLOWED


def _ev(state: MovementPhaseState, t: float) -> DecodedEvent:
    return DecodedEvent(
        state=state, color=signal_color(state), end_min_s=t, end_max_s=t, end_likely_s=t
    )


def _red(d: float, v: float, red_s: float) -> VehicleObservation:
    timing = SignalTiming(signal_group=1, events=(_ev(R, red_s), _ev(G, red_s + 30.0)))
    return VehicleObservation(
        vehicle_id="v", distance_m=d, speed_mps=v, speed_limit_mps=LIMIT, timing=timing
    )


def test_the_profile_target_is_the_profile_speed_one_step_ahead() -> None:
    obs = _red(300.0, LIMIT, 30.0)
    advice = glosa_core_advice(obs)
    assert advice is not None
    profile = profile_for_advice(
        advice, 300.0, LIMIT, speed_limit_mps=LIMIT, options=GlosaOptions.road()
    )
    assert profile is not None
    assert profile.reason is ProfileReason.ACCELERATE_TO_LINE
    target = GlosaCoreAdvisor(target=BandTarget.PROFILE, step_s=0.5).advise(obs)
    assert target == profile_speed_at_time(profile, 0.5)
    assert target == pytest.approx(LIMIT - 1.5 * 0.5)  # braking at the options' 1.5 m/s²


def test_the_gentlest_deceleration_that_meets_the_arrival_is_driven() -> None:
    far = GlosaCoreAdvisor(target=BandTarget.PROFILE, profile_decels_mps2=(0.3, 1.0))
    assert far.advise(_red(400.0, LIMIT, 30.0)) == pytest.approx(LIMIT - 0.3 * 0.5)
    # 100 m before a red of 12 s: braking at 0.3 (or 1.0) m/s² cannot lose the time; the
    # options' 1.5 m/s² can.
    near = _red(100.0, LIMIT, 12.0)
    advice = glosa_core_advice(near)
    assert advice is not None
    assert advice.advised_speed_mps is not None
    slow = GlosaOptions(decel_mps2=1.0)
    gentle = profile_for_advice(
        advice,
        100.0,
        LIMIT,
        speed_limit_mps=LIMIT,
        options=GlosaOptions.road(),
        profile_options=slow,
    )
    assert gentle is not None
    assert not gentle.reason.is_exact
    target = GlosaCoreAdvisor(target=BandTarget.PROFILE, profile_decels_mps2=(0.3, 1.0)).advise(
        near
    )
    assert target == pytest.approx(LIMIT - 1.5 * 0.5)


def test_the_profile_mode_and_its_advisor() -> None:
    adv = advisor_for(Mode.GLOSA_CORE_PROFILE, RunConfig(step_length_s=0.25))
    assert isinstance(adv, GlosaCoreAdvisor)
    assert adv.name == "glosa_core-profile"
    assert adv.target is BandTarget.PROFILE
    assert adv.step_s == 0.25
    assert adv.profile_decels_mps2 == PROFILE_DECELS_MPS2
    with pytest.raises(InvalidInputError, match=r"profile_decels_mps2\[1\]"):
        GlosaCoreAdvisor(profile_decels_mps2=(0.3, -1.0))
    with pytest.raises(InvalidInputError, match="step_s"):
        GlosaCoreAdvisor(step_s=0.0)


def _queued(d: float, v: float, red_s: float, queue_m: float) -> VehicleObservation:
    timing = SignalTiming(
        signal_group=1, events=(_ev(R, red_s), _ev(G, red_s + 30.0)), queue_length_m=queue_m
    )
    return VehicleObservation(
        vehicle_id="v", distance_m=d, speed_mps=v, speed_limit_mps=LIMIT, timing=timing
    )


def test_the_line_speed_caps_with_a_queue() -> None:
    obs = _queued(400.0, LIMIT, 30.0, 15.0)  # two cars queued
    advice = glosa_core_advice(obs)
    assert advice is not None
    assert advice.advised_speed_mps is not None
    band = GlosaCoreAdvisor(target=BandTarget.HIGHEST).advise(obs)
    assert band == advice.advised_speed_mps
    banded = GlosaCoreAdvisor(
        target=BandTarget.PROFILE, profile_line_speed=ProfileLineSpeed.BAND_WITH_QUEUE
    )
    assert banded.advise(obs) == band
    # Capped at the band's speed, the profile still brakes at its own (gentle) rate.
    capped = GlosaCoreAdvisor(
        target=BandTarget.PROFILE,
        profile_decels_mps2=(0.3,),
        profile_line_speed=ProfileLineSpeed.ADVISED_WITH_QUEUE,
    )
    assert capped.advise(obs) == pytest.approx(LIMIT - 0.3 * 0.5)
    capped_profile = profile_for_advice(
        advice,
        400.0,
        LIMIT,
        speed_limit_mps=advice.advised_speed_mps,
        options=GlosaOptions.road(),
        profile_options=GlosaOptions(decel_mps2=0.3),
    )
    assert capped_profile is not None
    assert capped_profile.line_speed_mps <= advice.advised_speed_mps
    # Without a queue the cap does not apply: the same profile as LIMIT.
    free = _red(400.0, LIMIT, 30.0)
    limit = GlosaCoreAdvisor(target=BandTarget.PROFILE, profile_decels_mps2=(0.3,))
    assert capped.advise(free) == limit.advise(free)
