"""The speed profile in the SUMO loop's advisor (``BandTarget.PROFILE``, mode
``glosa_core-profile``): what the advisor drives, without SUMO."""

from __future__ import annotations

import math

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
from glosa_core.sumo.run import (
    PROFILE_BLOCKED_HEADWAY_S,
    PROFILE_DECELS_MPS2,
    PROFILE_MIN_SPEED_MPS,
    Mode,
    RunConfig,
    advisor_for,
)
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


# ---------------------------------------------------------------------------------------
# Held back by the vehicle ahead (docs/sumo-rounds.md, "Queues and slow drivers")
# ---------------------------------------------------------------------------------------

Y = MovementPhaseState.PERMISSIVE_CLEARANCE


def _behind(
    d: float,
    v: float,
    events: tuple[DecodedEvent, ...],
    *,
    gap_m: float | None = None,
    lead_mps: float | None = None,
    time_s: float | None = None,
) -> VehicleObservation:
    return VehicleObservation(
        vehicle_id="v",
        distance_m=d,
        speed_mps=v,
        speed_limit_mps=LIMIT,
        timing=SignalTiming(signal_group=1, events=events),
        time_s=time_s,
        leader_gap_m=gap_m,
        leader_speed_mps=lead_mps,
    )


@pytest.mark.parametrize(
    ("speed", "gap", "lead", "held"),
    [
        (8.0, 20.0, 8.0, True),  # 20 m <= 3 s x 8 m/s = 24 m
        (8.0, 30.0, 8.0, False),  # 30 m > 24 m: free to drive its own speed
        (2.0, 9.0, 2.0, True),  # 3 s x 2 m/s = 6 m, but within 10 m at any speed
        (6.0, 10.0, 7.5, False),  # 1.5 m/s slower than the one ahead: not held back
        (7.0, 10.0, 7.9, True),  # 0.9 m/s slower: within the 1 m/s
    ],
)
def test_held_back_by_the_vehicle_ahead_hand_computed(
    speed: float, gap: float, lead: float, held: bool
) -> None:
    obs = _behind(200.0, speed, (_ev(G, 30.0),), gap_m=gap, lead_mps=lead)
    assert GlosaCoreAdvisor(blocked_headway_s=3.0).held_back(obs) is held
    assert GlosaCoreAdvisor().held_back(obs) is False  # no headway: never
    alone = _behind(200.0, speed, (_ev(G, 30.0),))
    assert GlosaCoreAdvisor(blocked_headway_s=3.0).held_back(alone) is False


def test_the_leader_is_measured_as_a_pair() -> None:
    with pytest.raises(InvalidInputError, match="leader_gap_m"):
        _behind(200.0, 8.0, (_ev(G, 30.0),), gap_m=10.0)
    with pytest.raises(InvalidInputError, match="leader_gap_m"):
        _behind(200.0, 8.0, (_ev(G, 30.0),), lead_mps=8.0)
    with pytest.raises(InvalidInputError, match="leader_speed_mps"):
        _behind(200.0, 8.0, (_ev(G, 30.0),), gap_m=10.0, lead_mps=-1.0)
    with pytest.raises(InvalidInputError, match="blocked_headway_s"):
        GlosaCoreAdvisor(blocked_headway_s=0.0)


def _drive(adv: GlosaCoreAdvisor, *, gap_m: float | None, lead_mps: float | None) -> None:
    # 5 s at 8 m/s, 400 m before a green that ends in 40 s (the band needs about 11 m/s
    # from 8 m/s and more as time passes: the car stays more than 1 m/s below its edge).
    for k in range(11):
        t = 0.5 * k
        obs = _behind(
            400.0 - 8.0 * t,
            8.0,
            (_ev(G, 40.0 - t),),
            gap_m=gap_m,
            lead_mps=lead_mps,
            time_s=t,
        )
        adv.advise(obs)


def test_a_vehicle_held_back_is_not_found_out_by_the_follow_check() -> None:
    advice = glosa_core_advice(_behind(400.0, 8.0, (_ev(G, 40.0),)))
    assert advice is not None
    assert advice.min_speed_mps is not None
    assert advice.min_speed_mps > 9.0  # the car at 8 m/s is more than 1 m/s below it
    alone = GlosaCoreAdvisor()
    _drive(alone, gap_m=None, lead_mps=None)
    assert alone.follow["v"][0].cap_mps == 8.0  # found out after 3 s (G19)
    behind = GlosaCoreAdvisor(blocked_headway_s=3.0)
    _drive(behind, gap_m=12.0, lead_mps=8.0)  # 12 m behind a car at 8 m/s: held back
    assert behind.follow["v"][0].cap_mps is None
    free = GlosaCoreAdvisor(blocked_headway_s=3.0)
    _drive(free, gap_m=60.0, lead_mps=8.0)  # 60 m behind: free, and found out
    assert free.follow["v"][0].cap_mps == 8.0


def test_a_vehicle_held_back_is_planned_for_the_speed_ahead() -> None:
    # 450 m at 6 m/s, green for 40 s, then yellow 4 s, red 36 s, green 30 s.
    events = (_ev(G, 40.0), _ev(Y, 44.0), _ev(R, 80.0), _ev(G, 110.0))
    free = _behind(450.0, 6.0, events)
    assert GlosaCoreAdvisor().advise(free) == LIMIT  # this green, at the limit
    held = _behind(450.0, 6.0, events, gap_m=10.0, lead_mps=6.0)
    capped = GlosaCoreAdvisor(blocked_headway_s=3.0, blocked_cap=True)
    # Planned for 6 + 0.5 m/s: 450 m take 69 s, after this green (ends 40 - 2 s): the
    # next one, from 81 s (450 / 81 = 5.6 m/s), below the speed ahead.
    expected = glosa_core_advice(held, limit_mps=6.5)
    assert expected is not None
    assert expected.advised_speed_mps is not None
    assert expected.window_start_s == 80.0
    target = capped.advise(held)
    assert target == expected.advised_speed_mps
    assert target < 6.0
    # Without blocked_cap only the follow check is exempt: the same as a free car.
    assert GlosaCoreAdvisor(blocked_headway_s=3.0).advise(held) == LIMIT


def test_the_profile_mode_cruises_down_to_3_mps_and_knows_when_it_is_held_back() -> None:
    adv = advisor_for(Mode.GLOSA_CORE_PROFILE, RunConfig())
    assert isinstance(adv, GlosaCoreAdvisor)
    assert adv.options.min_advisory_speed_mps == PROFILE_MIN_SPEED_MPS == 3.0
    assert adv.blocked_headway_s == PROFILE_BLOCKED_HEADWAY_S == 3.0
    assert adv.blocked_cap
    assert adv.stop_without_band  # docs/sumo-rounds.md, "No band: a stop, not a yellow crossing"
    band = advisor_for(Mode.GLOSA_CORE, RunConfig())
    assert isinstance(band, GlosaCoreAdvisor)
    assert band.options.min_advisory_speed_mps == GlosaOptions.road().min_advisory_speed_mps
    assert band.blocked_headway_s is None
    assert not band.blocked_cap
    assert not band.stop_without_band


# ---------------------------------------------------------------------------------------
# No band after one was shown: a stop at the line, not a crossing on yellow
# ---------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("d", "v", "events", "limit", "expected"),
    [
        # On red, far out: no faster than it drives (the curve allows more).
        (200.0, 8.0, (_ev(R, 20.0),), None, 8.0),
        # ... or than the minimum advisory speed (5 m/s) when slower: it closes up.
        (200.0, 2.0, (_ev(R, 20.0),), None, 5.0),
        # On red, 30.5 m out: sqrt(2 x 1.0 m/s^2 x 30 m).
        (30.5, 8.0, (_ev(R, 20.0),), None, math.sqrt(60.0)),
        # On yellow, likewise.
        (30.5, 8.0, (_ev(Y, 3.0),), None, math.sqrt(60.0)),
        # Planned for 8 m/s (held back), 32.5 m on a green that ends in 4 s: 4.06 s > 3.5 s.
        (32.5, 8.0, (_ev(G, 4.0),), 8.0, 8.0),
        # Free to speed up to the limit at 1 m/s^2: 3.4 s, it clears; the driver goes.
        (32.5, 8.0, (_ev(G, 4.0),), None, None),
        # A green that ends in 5 s: 4.06 s <= 4.5 s at 8 m/s: it clears.
        (32.5, 8.0, (_ev(G, 5.0),), 8.0, None),
        # Standing, green for 5 s: 8.06 s from 0 at 1 m/s^2, it does not clear.
        (32.5, 0.0, (_ev(G, 5.0),), None, 5.0),
        # The dilemma zone: 8 m/s needs 21.3 m at 1.5 m/s^2, 15 m are left.
        (15.5, 8.0, (_ev(R, 20.0),), None, None),
        # At the line.
        (0.4, 0.0, (_ev(R, 20.0),), None, None),
    ],
)
def test_the_stop_target_hand_computed(
    d: float,
    v: float,
    events: tuple[DecodedEvent, ...],
    limit: float | None,
    expected: float | None,
) -> None:
    target = GlosaCoreAdvisor().stop_target(_behind(d, v, events), limit)
    if expected is None:
        assert target is None
    else:
        assert target == pytest.approx(expected, abs=1e-9)


def test_a_vehicle_that_had_a_band_is_stopped_not_handed_over() -> None:
    """Property of ``stop_without_band``: only a vehicle shown a band on this approach
    gets the stop curve when it has none; others, and every vehicle without the switch,
    get ``None`` as before; a new approach forgets the band."""
    # 300 m at the limit before a green of 30 s: a band (arrives in about 22 s).
    banded = _behind(300.0, LIMIT, (_ev(G, 30.0), _ev(Y, 34.0), _ev(R, 70.0), _ev(G, 100.0)))
    # 25.5 m at 6 m/s, 2 s of green left, then 36 s of red: no green to make above 5 m/s.
    late = _behind(25.5, 6.0, (_ev(G, 2.0), _ev(Y, 6.0), _ev(R, 42.0), _ev(G, 72.0)))
    advice = glosa_core_advice(late)
    assert advice is None or not advice.has_band
    for target in (BandTarget.HIGHEST, BandTarget.PROFILE):
        on = GlosaCoreAdvisor(stop_without_band=True, target=target)
        assert on.advise(late) is None  # never shown a band: the driver's
        assert on.advise(banded) is not None
        assert on.banded == {"v"}
        assert on.advise(late) == 6.0  # the curve allows 7.07 m/s: it drives 6 m/s
        on.new_approach("v")
        assert on.advise(late) is None
        off = GlosaCoreAdvisor(target=target)
        assert off.advise(banded) is not None
        assert off.advise(late) is None
        assert off.banded == set()
