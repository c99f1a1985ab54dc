"""Issue 16 in the SUMO package: the roadside's queue, the follow check in the advisor,
the report (intervals, targets), and a tiny in-loop run with drivers who do not follow."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from glosa_core.edition import J2735Edition
from glosa_core.signal import MovementPhaseState, signal_color
from glosa_core.sumo.advisors import GlosaCoreAdvisor, VehicleObservation, glosa_core_advice
from glosa_core.sumo.metrics import RunMetrics
from glosa_core.sumo.report import interval, target_rows
from glosa_core.sumo.spat_adapter import (
    DecodedEvent,
    SignalRun,
    SignalTiming,
    decode_timing,
    movement_state,
    queue_assist,
)
from tests._sumo import needs_sumo

ED = J2735Edition.J2735_2016
LIMIT = 13.88
R, G = MovementPhaseState.STOP_AND_REMAIN, MovementPhaseState.PROTECTED_MOVEMENT_ALLOWED


def _ev(state: MovementPhaseState, t: float) -> DecodedEvent:
    return DecodedEvent(
        state=state, color=signal_color(state), end_min_s=t, end_max_s=t, end_likely_s=t
    )


def _obs(d: float, v: float, timing: SignalTiming, t: float | None = None) -> VehicleObservation:
    return VehicleObservation(
        vehicle_id="v", distance_m=d, speed_mps=v, speed_limit_mps=LIMIT, timing=timing, time_s=t
    )


def test_roadside_queue_reaches_the_vehicle_through_the_spat() -> None:
    run = SignalRun(state=R, end_min_s=20.0, end_likely_s=20.0, end_max_s=20.0)
    m = movement_state(
        (run,), 100.0, signal_group=1, edition=ED, maneuver_assist=(queue_assist(1, 4),)
    )
    assert decode_timing(m, 100.0, edition=ED, connection_id=1).queue_length_m == 30.0
    assert decode_timing(m, 100.0, edition=ED, connection_id=2).queue_length_m is None
    assert decode_timing(m, 100.0, edition=ED).queue_length_m is None


def test_advisor_arrives_after_the_queue_has_discharged() -> None:
    # red until 20 s, green to 50 s; 4 cars (30 m) queued: 2 s + 4 x 2 s after green
    events = (_ev(R, 20.0), _ev(G, 50.0))
    plain = glosa_core_advice(_obs(250.0, LIMIT, SignalTiming(signal_group=1, events=events)))
    queued = glosa_core_advice(
        _obs(250.0, LIMIT, SignalTiming(signal_group=1, events=events, queue_length_m=30.0))
    )
    assert plain is not None
    assert queued is not None
    assert plain.advised_speed_mps is not None
    assert queued.advised_speed_mps is not None
    assert queued.advised_speed_mps < plain.advised_speed_mps
    assert 250.0 / queued.advised_speed_mps >= 30.0  # not before 20 + 10 s


def test_advisor_stops_showing_a_band_a_slow_driver_does_not_drive() -> None:
    # green for 30 s, 250 m: the band needs more than 10 m/s; the driver keeps 6 m/s.
    adv = GlosaCoreAdvisor()
    targets = []
    for step in range(12):
        timing = SignalTiming(signal_group=1, events=(_ev(G, 30.0 - 0.5 * step), _ev(R, 60.0)))
        targets.append(adv.advise(_obs(250.0 - 3.0 * step, 6.0, timing, t=0.5 * step)))
    assert targets[0] is not None
    assert targets[0] > 10.0
    memory, _ = adv.follow["v"]
    assert memory.cap_mps == 6.0  # after 3 s below it: planned for 6 m/s
    assert targets[-1] is None or targets[-1] <= 6.0  # never a band it does not drive


def _metrics(mode: str, seed: int, fuel: float, stops: int, travel: float) -> RunMetrics:
    return RunMetrics(
        scenario="s",
        mode=mode,
        seed=seed,
        vehicles=10,
        fuel_total_g=fuel * 10,
        fuel_per_car_g=fuel,
        co2_total_g=0.0,
        co2_per_car_g=0.0,
        stops_total=stops,
        stops_per_car=stops / 10,
        cars_stopped=stops,
        mean_travel_time_s=travel,
        mean_delay_s=0.0,
        mean_delay_vs_limit_s=0.0,
        red_light_violations=0,
        cars_above_limit=0,
        max_speed_mps=13.0,
        speed_limit_mps=13.88,
    )


def test_targets_are_ratios_of_the_means_over_seeds() -> None:
    rows = [
        _metrics("glosa_core", 1, 68.0, 0, 110.0),
        _metrics("glosa_core", 2, 70.0, 2, 112.0),
        _metrics("sumo-glosa-limit", 1, 71.0, 1, 111.0),
        _metrics("sumo-glosa-limit", 2, 73.0, 1, 111.0),
        _metrics("none", 1, 75.0, 9, 111.0),
        _metrics("none", 2, 75.0, 9, 111.0),
    ]
    (t,) = target_rows(rows)
    assert t.fuel_vs_device_limit == pytest.approx(69.0 / 72.0)
    assert t.fuel_met is True  # 4.2 % lower
    assert (t.stops_glosa, t.stops_device_limit, t.stops_met) == (1.0, 1.0, True)
    assert t.travel_vs_none == pytest.approx(1.0)
    assert t.travel_met is True
    worse = [
        dataclasses.replace(r, fuel_per_car_g=71.5) if r.mode == "glosa_core" else r for r in rows
    ]
    assert target_rows(worse)[0].fuel_met is False  # 0.7 % lower only


def test_targets_come_per_glosa_core_mode() -> None:
    """Every mode named glosa_core* gets its own row per scenario, in the order run;
    the references (device at the limit, no advice) get none."""
    rows = [
        _metrics("none", 1, 75.0, 9, 111.0),
        _metrics("sumo-glosa-limit", 1, 72.0, 1, 111.0),
        _metrics("glosa_core", 1, 71.0, 0, 110.0),
        _metrics("glosa_core-profile", 1, 66.0, 2, 112.0),
    ]
    band, profile = target_rows(rows)
    assert (band.mode, profile.mode) == ("glosa_core", "glosa_core-profile")
    assert band.fuel_vs_device_limit == pytest.approx(71.0 / 72.0)
    assert profile.fuel_vs_device_limit == pytest.approx(66.0 / 72.0)
    assert profile.stops_met is False  # 2 against 1
    assert profile.travel_vs_none == pytest.approx(112.0 / 111.0)


def test_interval_is_the_student_t_half_width() -> None:
    i = interval([70.0, 72.0, 74.0, 76.0, 78.0])
    assert i.mean == 74.0
    assert i.half_width == pytest.approx(2.776 * (10.0**0.5) / (5.0**0.5))


@needs_sumo
def test_in_the_loop_drivers_who_do_not_follow_are_replanned_and_never_cross_on_yellow(
    tmp_path: Path,
) -> None:
    from glosa_core.sumo.run import Mode, run_mode
    from glosa_core.sumo.scenario import slow_driver_scenario
    from glosa_core.sumo.scenario_files import write_scenario

    scenario = dataclasses.replace(
        slow_driver_scenario(main_vehicles=12, cross_vehicles=4), slow_driver_every=2
    )
    files = write_scenario(scenario, 1, tmp_path)
    adv = GlosaCoreAdvisor()
    result = run_mode(files, Mode.GLOSA_CORE, advisor=adv)
    capped = {vid for vid, (m, _) in adv.follow.items() if m.cap_mps is not None}
    # slow drivers are found out (and cars stuck behind them, which do not drive the band
    # either)
    assert any(scenario.is_slow_driver(vid) for vid in capped)
    assert result.metrics.advised_yellow_crossings == 0
    assert result.metrics.red_light_violations == 0
