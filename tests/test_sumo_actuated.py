"""An actuated green in the SUMO loop's advisor (``GlosaCoreAdvisor.detector_m``,
``leader_plan``): a vehicle that passes the controller's detector before the green's
earliest end extends the green itself, and so does the car ahead by its plan; without
SUMO."""

from __future__ import annotations

import dataclasses
from typing import Any

import pytest

from glosa_core.signal import MovementPhaseState, signal_color
from glosa_core.sumo.advisors import (
    BandTarget,
    GlosaCoreAdvisor,
    VehicleObservation,
)
from glosa_core.sumo.run import PROFILE_DETECTOR_M, Mode, RunConfig, advisor_for
from glosa_core.sumo.spat_adapter import DecodedEvent, SignalTiming

LIMIT = 13.89
G, Y, R = (
    MovementPhaseState.PROTECTED_MOVEMENT_ALLOWED,
    MovementPhaseState.PROTECTED_CLEARANCE,
    MovementPhaseState.STOP_AND_REMAIN,
)


def _ev(state: MovementPhaseState, lo: float, hi: float | None = None) -> DecodedEvent:
    top = lo if hi is None else hi
    return DecodedEvent(
        state=state, color=signal_color(state), end_min_s=lo, end_max_s=top, end_likely_s=lo
    )


def _actuated(d: float, v: float, *, green_min_s: float = 3.0) -> VehicleObservation:
    # An actuated green that may end in green_min_s (SUMO's next switch) or last up to
    # 40 s, then yellow, red and the next green (their ends after the earliest end).
    t = green_min_s
    timing = SignalTiming(
        signal_group=1,
        events=(
            _ev(G, t, 40.0),
            _ev(Y, t + 4.0, 44.0),
            _ev(R, t + 15.0, 95.0),
            _ev(G, t + 25.0, 135.0),
        ),
    )
    return VehicleObservation(
        vehicle_id="v", distance_m=d, speed_mps=v, speed_limit_mps=LIMIT, timing=timing, time_s=0.0
    )


def _profile(**kw: Any) -> GlosaCoreAdvisor:
    adv = advisor_for(Mode.GLOSA_CORE_PROFILE, RunConfig())
    assert isinstance(adv, GlosaCoreAdvisor)
    return dataclasses.replace(adv, **kw)


def test_the_profile_mode_counts_on_the_detector_and_the_car_ahead() -> None:
    adv = advisor_for(Mode.GLOSA_CORE_PROFILE, RunConfig())
    assert isinstance(adv, GlosaCoreAdvisor)
    assert adv.detector_m == PROFILE_DETECTOR_M == pytest.approx(2.0 * LIMIT, abs=0.05)
    assert adv.max_gap_s == 3.0
    assert adv.leader_plan
    band = advisor_for(Mode.GLOSA_CORE, RunConfig())
    assert isinstance(band, GlosaCoreAdvisor)
    assert band.detector_m is None
    assert not band.leader_plan


def test_a_car_that_passes_the_detector_in_time_keeps_the_green() -> None:
    # 55 m out at the limit: the line in 4.0 s, the detector (27.8 m) in 2.0 s, before
    # the green's earliest end (3 s). Without the detector the window ends 2 s before
    # that end and the next green is too far off: no band, the driver stops at the red;
    # with it, the car drives on at the limit.
    obs = _actuated(55.0, LIMIT)
    assert _profile(detector_m=None, leader_plan=False).advise(obs) is None
    assert _profile().advise(obs) == pytest.approx(LIMIT)
    # 200 m out it slows down for the next green without the detector.
    far = _actuated(200.0, LIMIT, green_min_s=14.0)
    announced = _profile(detector_m=None, leader_plan=False).advise(far)
    assert announced is not None
    assert announced < LIMIT - 0.1
    assert _profile().advise(far) == pytest.approx(LIMIT)


def test_a_car_that_cannot_reach_the_detector_in_time_is_not_counted() -> None:
    # 120 m out: the detector in 6.8 s at the limit, after the earliest end.
    obs = _actuated(120.0, LIMIT)
    assert _profile().advise(obs) == _profile(detector_m=None, leader_plan=False).advise(obs)


def test_a_slow_pass_from_the_detector_to_the_line_is_not_counted() -> None:
    # 20 m out at 3 m/s, past the detector: from it to the line takes 9 s, longer than
    # the green is held after a pass (3 s), so its own pass does not cover it.
    obs = _actuated(20.0, 3.0)
    adv = _profile()
    assert adv.extended(obs) is not obs  # the green is one of uncertain end
    assert adv.detector_pass_s(obs, None, 3.0) == pytest.approx(27.8 / 3.0)
    assert adv.advise(obs) == _profile(detector_m=None, leader_plan=False).advise(obs)
    # Held longer after a pass, the same car would count on its own pass.
    assert _profile(max_gap_s=20.0).advise(obs) != adv.advise(obs)


def test_a_green_of_known_end_is_not_extended() -> None:
    fixed = dataclasses.replace(
        _actuated(55.0, LIMIT),
        timing=SignalTiming(signal_group=1, events=(_ev(G, 3.0), _ev(Y, 7.0), _ev(R, 40.0))),
    )
    assert _profile().extended(fixed) is fixed
    assert _profile().extended(fixed, 2.0) is fixed


def test_the_car_ahead_holds_the_green_by_its_plan() -> None:
    # The car ahead plans to reach the line in 5 s, 2 s after passing the detector (at
    # 3 s): the green lasts until 6 s at least (3 s after the pass), and this car may
    # arrive 2 s (the detector at the limit) after that.
    adv = GlosaCoreAdvisor(detector_m=2.0 * LIMIT, leader_plan=True)
    obs = dataclasses.replace(_actuated(150.0, LIMIT, green_min_s=1.0), leader_id="a")
    own = adv.extended(obs).timing
    assert own is not None
    assert own.events[0].end_min_s == pytest.approx(3.0)  # its own pass only
    adv.plans["a"] = (0.0, 5.0, 2.0)
    ext = adv.extended(obs).timing
    assert ext is not None
    assert ext.events[0].end_min_s == pytest.approx(3.0 + 3.0 + 2.0)
    assert ext.events[0].end_likely_s == pytest.approx(8.0)
    assert ext.events[3].end_min_s == pytest.approx(26.0 + 2.0)  # the next green: own pass
    # A stale plan, or one for another green, is not used.
    adv.plans["a"] = (-1.0, 5.0, 2.0)
    stale = adv.extended(obs).timing
    assert stale is not None
    assert stale.events[0].end_min_s == pytest.approx(3.0)
    adv.plans["a"] = (0.0, 60.0, 2.0)
    later = adv.extended(obs).timing
    assert later is not None
    assert later.events[0].end_min_s == pytest.approx(3.0)
    assert later.events[3].end_min_s == pytest.approx(58.0 + 3.0 + 2.0)


def test_the_plan_sent_over_v2v() -> None:
    adv = _profile()
    obs = dataclasses.replace(_actuated(55.0, LIMIT), time_s=100.0)
    assert adv.advise(obs) is not None
    at, arrival, pass_s = adv.plans["v"]
    assert at == 100.0
    assert arrival == pytest.approx(100.0 + 55.0 / LIMIT, abs=0.05)
    assert pass_s == pytest.approx(2.0 * LIMIT / LIMIT, abs=0.05)
    adv.new_approach("v")
    assert "v" not in adv.plans
    none = _profile(leader_plan=False)
    none.advise(obs)
    assert none.plans == {}


def test_the_band_mode_target_is_unchanged_by_the_refactor() -> None:
    # CLOSEST_TO_CURRENT still returns the band speed closest to the current speed.
    adv = GlosaCoreAdvisor(target=BandTarget.CLOSEST_TO_CURRENT)
    timing = SignalTiming(signal_group=1, events=(_ev(G, 20.0),))
    obs = VehicleObservation(
        vehicle_id="v", distance_m=230.0, speed_mps=11.0, speed_limit_mps=13.9, timing=timing
    )
    target = adv.advise(obs)
    assert target is not None
    assert 11.0 < target < 13.9
