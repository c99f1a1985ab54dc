"""The application layer's queue-aware arrival (GLOSA row G17, from the SPaT's
ConnectionManeuverAssist) and its follow check (row G19, glosa_core.follow), issue 16."""

from __future__ import annotations

import dataclasses
import math
from typing import Final

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from glosa_core import glosa_advice, read_spat
from glosa_core._kinematics import arrival_time_s
from glosa_core.app import AppConfig, AppState, Evaluation, ReceivedSpat, evaluate
from glosa_core.follow import NOT_OBSERVED
from glosa_core.glosa import ApproachState, GlosaOptions
from glosa_core.session import ObuSession
from glosa_core.signal import SignalColor
from glosa_core.spat import ConnectionManeuverAssist, MovementState, Spat
from tests._build import raises_wrong_type
from tests.test_app import (
    CONFIG,
    T0,
    S,
    _stamp,
    example_map,
    example_prepared,
    fix_on_lane1,
    spat,
)

LIMIT: Final = 11.18  # the example MAP's vehicleMaxSpeed on lane 1
RED_THEN_GREEN: Final = ((S.STOP_AND_REMAIN, 20.0, 20.0), (S.PROTECTED_MOVEMENT_ALLOWED, 50.0, 50.0))


def with_assist(s: Spat, *assist: ConnectionManeuverAssist) -> Spat:
    """``s`` with its (only) MovementState carrying ``assist`` as maneuverAssistList."""
    ist = s.intersections[0]
    ms: MovementState = dataclasses.replace(ist.states[0], maneuver_assist=assist)
    return Spat(intersections=(dataclasses.replace(ist, states=(ms,)),))


def queue(connection_id: int, length_m: int | None) -> ConnectionManeuverAssist:
    return ConnectionManeuverAssist(connection_id=connection_id, queue_length_m=length_m)


def one_fix(
    distance_m: float,
    spats: list[Spat],
    config: AppConfig = CONFIG,
    speed: float = 10.0,
    state: AppState | None = None,
    t: float = T0,
) -> tuple[Evaluation, AppState]:
    received = [ReceivedSpat(spat=s, receive_unix_s=_stamp(s) + 0.05) for s in spats]
    return evaluate(
        fix_on_lane1(distance_m, t, speed), example_prepared(), received, state or AppState(), config
    )


# ---------------------------------------------------------------------------------------
# Queue (row G17)
# ---------------------------------------------------------------------------------------


def test_a_reported_queue_delays_the_arrival_as_glosa_advice_with_that_queue() -> None:
    """Lane 1's connection 1 (group 2) reports 30 m of queue: the band is glosa_advice's
    for a 30 m queue (4 vehicles: the arrival 2 + 4 x 2 = 10 s after green starts), lower
    than without the queue."""
    plain, _ = one_fix(200.0, [spat(T0, *RED_THEN_GREEN)])
    ev, _ = one_fix(200.0, [with_assist(spat(T0, *RED_THEN_GREEN), queue(1, 30))])
    assert ev.advice is not None and plain.advice is not None
    expected = glosa_advice(
        SignalColor.RED,
        200.0,
        10.0,
        speed_limit_mps=LIMIT,
        min_end_s=ev.remaining_s,
        max_end_s=ev.remaining_max_s,
        green_s=plain.advice.window_end_s - plain.advice.window_start_s,  # type: ignore[operator]
        queue_length_m=30.0,
    )
    assert expected.max_speed_mps is not None and plain.max_speed_mps is not None
    assert ev.max_speed_mps == pytest.approx(expected.max_speed_mps, abs=1e-9)
    assert ev.max_speed_mps < plain.max_speed_mps - 0.5
    assert ev.advice.window_start_s == plain.advice.window_start_s  # the green, not the queue
    # The advised speed arrives no earlier than green + lost time + 4 headways.
    t = arrival_time_s(200.0, 10.0, ev.max_speed_mps, 1.0, 1.5)
    assert t >= ev.advice.window_start_s + 2.0 + 4 * 2.0 - 1e-6  # type: ignore[operator]


@pytest.mark.parametrize(
    "assist",
    [
        (),  # no maneuverAssistList
        (queue(1, None),),  # queueLength 0 on the wire: unknown
        (queue(7, 60),),  # a connection lane 1 does not have
        (ConnectionManeuverAssist(connection_id=1, available_storage_m=40, wait_on_stop=True),),
    ],
    ids=["none", "unknown-length", "other-connection", "no-queue-length"],
)
def test_without_a_queue_length_for_the_lanes_connections_nothing_changes(
    assist: tuple[ConnectionManeuverAssist, ...],
) -> None:
    plain, plain_state = one_fix(200.0, [spat(T0, *RED_THEN_GREEN)])
    ev, state = one_fix(200.0, [with_assist(spat(T0, *RED_THEN_GREEN), *assist)])
    assert ev == plain
    assert state == plain_state


def test_a_queue_on_another_signal_groups_movement_is_not_used() -> None:
    """The assist is looked up in the MovementState of the lane's signal group only."""
    other = spat(T0, *RED_THEN_GREEN, group=6)  # lane 2's group
    base = spat(T0, *RED_THEN_GREEN)
    both = Spat(
        intersections=(
            dataclasses.replace(
                base.intersections[0],
                states=(
                    base.intersections[0].states[0],
                    dataclasses.replace(
                        other.intersections[0].states[0], maneuver_assist=(queue(1, 60),)
                    ),
                ),
            ),
        )
    )
    plain, _ = one_fix(200.0, [base])
    ev, _ = one_fix(200.0, [both])
    assert ev.max_speed_mps == plain.max_speed_mps


def test_the_longest_queue_of_the_lanes_connections_on_the_group_is_used() -> None:
    """Lane 1 has connections 1 (straight) and 2 (right), both group 2: one lane, one queue
    in single file, so the longer of the two reports counts."""
    longest, _ = one_fix(200.0, [with_assist(spat(T0, *RED_THEN_GREEN), queue(2, 45))])
    both, _ = one_fix(
        200.0, [with_assist(spat(T0, *RED_THEN_GREEN), queue(1, 10), queue(2, 45))]
    )
    short, _ = one_fix(200.0, [with_assist(spat(T0, *RED_THEN_GREEN), queue(1, 10))])
    assert both.max_speed_mps == longest.max_speed_mps
    assert short.max_speed_mps is not None and longest.max_speed_mps is not None
    assert longest.max_speed_mps < short.max_speed_mps


def test_only_the_part_of_the_queue_ahead_of_the_vehicle_counts() -> None:
    """A vehicle 100 m from the line with 400 m of queue reported waits for the 100 m
    ahead of it (14 vehicles: 2 + 14 x 2 = 30 s after green starts), not for the queue
    behind it (54 vehicles, past the green's end). A 1 m/s advisory floor, so that a band
    that slow exists."""
    config = dataclasses.replace(CONFIG, glosa=GlosaOptions(min_advisory_speed_mps=1.0))
    events = ((S.STOP_AND_REMAIN, 20.0, 20.0), (S.PROTECTED_MOVEMENT_ALLOWED, 100.0, 100.0))
    far, _ = one_fix(100.0, [with_assist(spat(T0, *events), queue(1, 400))], config=config)
    ahead, _ = one_fix(100.0, [with_assist(spat(T0, *events), queue(1, 100))], config=config)
    assert far == ahead
    assert far.max_speed_mps is not None
    t = arrival_time_s(100.0, 10.0, far.max_speed_mps, 1.0, 1.5)
    assert t == pytest.approx(20.0 + 2.0 + 14 * 2.0, abs=0.06)  # less the SPaT's 0.05 s


def test_use_queue_length_false_ignores_the_queue() -> None:
    off = dataclasses.replace(CONFIG, use_queue_length=False)
    plain, _ = one_fix(200.0, [spat(T0, *RED_THEN_GREEN)])
    ev, _ = one_fix(200.0, [with_assist(spat(T0, *RED_THEN_GREEN), queue(1, 30))], config=off)
    assert ev == plain


def test_a_queue_on_a_green_showing_delays_by_the_headways_only() -> None:
    """On green the queue is already moving: no start-up lost time (row G17)."""
    green = ((S.PROTECTED_MOVEMENT_ALLOWED, 40.0, 40.0),)
    ev, _ = one_fix(200.0, [with_assist(spat(T0, *green), queue(1, 75))], speed=11.0)
    assert ev.max_speed_mps is not None
    t = arrival_time_s(200.0, 11.0, ev.max_speed_mps, 1.0, 1.5)
    assert t == pytest.approx(10 * 2.0, abs=1e-6)  # 75 m: 10 vehicles, 2 s each


def test_obu_session_passes_the_read_maneuver_assist_to_the_advice() -> None:
    """A JER SPaT with a maneuverAssistList, read and held by ObuSession, gives the same
    queue-delayed advice as evaluate on the model (nothing lost on the way)."""
    base = with_assist(spat(T0, *RED_THEN_GREEN), queue(1, 30))
    ist = base.intersections[0]
    events = []
    for e in ist.states[0].events:
        assert e.timing is not None
        events.append(
            {
                "eventState": "stop-And-Remain"
                if e.state is S.STOP_AND_REMAIN
                else "protected-Movement-Allowed",
                "timing": {"minEndTime": e.timing.min_end_ds, "maxEndTime": e.timing.max_end_ds},
            }
        )
    jer = {
        "messageId": 19,
        "value": {
            "intersections": [
                {
                    "id": {"id": ist.id.id},
                    "revision": ist.revision,
                    "status": "0000",
                    "timeStamp": ist.timestamp_ms,
                    "states": [
                        {
                            "signalGroup": 2,
                            "state-time-speed": events,
                            "maneuverAssistList": [{"connectionID": 1, "queueLength": 30}],
                        }
                    ],
                }
            ]
        },
    }
    read = read_spat(jer)
    assert read.intersections[0].states[0].maneuver_assist == (queue(1, 30),)
    session = ObuSession(CONFIG)
    session.receive_map(example_map(), receive_unix_s=T0 - 5.0)
    session.receive_spat(read, receive_unix_s=_stamp(base) + 0.05)
    expected, _ = one_fix(200.0, [base])
    assert session.evaluate(fix_on_lane1(200.0, T0, 10.0)) == expected
    plain, _ = one_fix(200.0, [spat(T0, *RED_THEN_GREEN)])
    assert expected.max_speed_mps != plain.max_speed_mps
