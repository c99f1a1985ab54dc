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
from glosa_core.app import AppConfig, AppState, Evaluation, Fix, ReceivedSpat, evaluate
from glosa_core.errors import InvalidInputError
from glosa_core.follow import FollowMemory, follow_update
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
from tests.test_app_fuzz import fixes, received_spats

LIMIT: Final = 11.18  # the example MAP's vehicleMaxSpeed on lane 1
RED_THEN_GREEN: Final = (
    (S.STOP_AND_REMAIN, 20.0, 20.0),
    (S.PROTECTED_MOVEMENT_ALLOWED, 50.0, 50.0),
)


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
        fix_on_lane1(distance_m, t, speed),
        example_prepared(),
        received,
        state or AppState(),
        config,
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
    assert ev.advice is not None
    assert plain.advice is not None
    expected = glosa_advice(
        SignalColor.RED,
        200.0,
        10.0,
        speed_limit_mps=LIMIT,
        min_end_s=ev.remaining_s,
        max_end_s=ev.remaining_max_s,
        green_s=30.0,  # RED_THEN_GREEN: green from 20 s to 50 s
        queue_length_m=30.0,
    )
    assert expected.max_speed_mps is not None
    assert plain.max_speed_mps is not None
    assert ev.max_speed_mps is not None
    assert ev.max_speed_mps == pytest.approx(expected.max_speed_mps, abs=1e-9)
    assert ev.max_speed_mps < plain.max_speed_mps - 0.5
    start = ev.advice.window_start_s
    assert start is not None
    assert start == plain.advice.window_start_s  # the green, not the queue
    # The advised speed arrives no earlier than green + lost time + 4 headways.
    t = arrival_time_s(200.0, 10.0, ev.max_speed_mps, 1.0, 1.5)
    assert t >= start + 2.0 + 4 * 2.0 - 1e-6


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
    both, _ = one_fix(200.0, [with_assist(spat(T0, *RED_THEN_GREEN), queue(1, 10), queue(2, 45))])
    short, _ = one_fix(200.0, [with_assist(spat(T0, *RED_THEN_GREEN), queue(1, 10))])
    assert both.max_speed_mps == longest.max_speed_mps
    assert short.max_speed_mps is not None
    assert longest.max_speed_mps is not None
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


# ---------------------------------------------------------------------------------------
# Properties of the queue
# ---------------------------------------------------------------------------------------

# Assists that give lane 1 (connections 1 and 2, group 2) no queue length: another
# connection, or no queueLength (DE_ZoneLength 0, unknown).
no_queue_assists = st.one_of(
    st.builds(
        ConnectionManeuverAssist,
        connection_id=st.integers(3, 255),
        queue_length_m=st.one_of(st.none(), st.integers(1, 10000)),
        available_storage_m=st.one_of(st.none(), st.integers(1, 10000)),
        wait_on_stop=st.one_of(st.none(), st.booleans()),
    ),
    st.builds(
        ConnectionManeuverAssist,
        connection_id=st.sampled_from([1, 2]),
        available_storage_m=st.one_of(st.none(), st.integers(1, 10000)),
        wait_on_stop=st.one_of(st.none(), st.booleans()),
    ),
)


def _decorated(r: ReceivedSpat, assist: tuple[ConnectionManeuverAssist, ...]) -> ReceivedSpat:
    intersections = tuple(
        dataclasses.replace(
            ist,
            states=tuple(dataclasses.replace(m, maneuver_assist=assist) for m in ist.states),
        )
        for ist in r.spat.intersections
    )
    spat_ = dataclasses.replace(r.spat, intersections=intersections)
    return ReceivedSpat(spat=spat_, receive_unix_s=r.receive_unix_s)


@settings(max_examples=150, deadline=None)
@given(
    received=st.lists(received_spats, max_size=2),
    fix=fixes(T0),
    assist=st.lists(no_queue_assists, max_size=4).map(tuple),
)
def test_property_without_a_queue_length_for_the_lane_evaluate_equals_queue_handling_off(
    received: list[ReceivedSpat], fix: Fix, assist: tuple[ConnectionManeuverAssist, ...]
) -> None:
    """Property: with no maneuver assist in any SPaT, or assists that report no queue
    length for the matched lane's connections, evaluate's result and state equal those
    with queue handling disabled (``use_queue_length=False``): without queue data nothing
    changes."""
    off = dataclasses.replace(CONFIG, use_queue_length=False)
    want = evaluate(fix, example_prepared(), received, AppState(), off)
    assert evaluate(fix, example_prepared(), received, AppState(), CONFIG) == want
    decorated = [_decorated(r, assist) for r in received]
    assert evaluate(fix, example_prepared(), decorated, AppState(), CONFIG) == want


def _arrival(ev: Evaluation) -> float | None:
    """When the advised speed (the band's top) reaches the line, s from the fix."""
    if ev.max_speed_mps is None or ev.distance_m is None:
        return None
    return arrival_time_s(ev.distance_m, ev.speed_mps, ev.max_speed_mps, 1.0, 1.5)


@settings(max_examples=300, deadline=None)
@given(
    red=st.booleans(),
    end_s=st.floats(0.5, 60.0),
    green_s=st.floats(3.0, 60.0),
    distance=st.floats(5.0, 200.0),
    speed=st.floats(0.0, 11.18),
    queues=st.tuples(st.integers(1, 400), st.integers(1, 400)).map(sorted),
)
def test_property_a_longer_reported_queue_never_makes_the_advised_arrival_earlier(
    red: bool, end_s: float, green_s: float, distance: float, speed: float, queues: list[int]
) -> None:
    """Property: for one fix, a longer queueLength never gives a band where a shorter one
    gives none, and never an advised speed that arrives earlier; no queue at all arrives
    no later than any queue."""
    events: tuple[tuple[S, float, float], ...]
    if red:
        events = (
            (S.STOP_AND_REMAIN, end_s, end_s),
            (S.PROTECTED_MOVEMENT_ALLOWED, end_s + green_s, end_s + green_s),
        )
    else:
        events = ((S.PROTECTED_MOVEMENT_ALLOWED, end_s, end_s),)
    base = spat(T0, *events)
    none, _ = one_fix(distance, [base], speed=speed)
    short, _ = one_fix(distance, [with_assist(base, queue(1, queues[0]))], speed=speed)
    long_, _ = one_fix(distance, [with_assist(base, queue(1, queues[1]))], speed=speed)
    previous: float | None = -math.inf
    for ev in (none, short, long_):
        t = _arrival(ev)
        if previous is None:
            assert t is None  # no band with a shorter queue: none with a longer one
        elif t is not None:
            assert t >= previous - 1e-9
        previous = t


# ---------------------------------------------------------------------------------------
# Drivers who do not follow (row G19)
# ---------------------------------------------------------------------------------------

Plan = tuple[tuple[S, float], ...]  # (state, end) of each event, s after T0


def plan_spat(plan: Plan, t: float) -> Spat:
    """The SPaT at ``t`` of a signal that runs ``plan`` (ends exact: min = max)."""
    now = t - T0
    return spat(t, *[(state, end - now, end - now) for state, end in plan if end > now])


def drive(
    plan: Plan,
    distance_m: float,
    speeds: list[float],
    config: AppConfig = CONFIG,
    dt: float = 0.5,
) -> tuple[list[Evaluation], list[AppState]]:
    """One fix every ``dt`` s at the given speeds, the position following the speeds."""
    state = AppState()
    evs, states = [], []
    d = distance_m
    for k, v in enumerate(speeds):
        t = T0 + k * dt
        ev, state = one_fix(d, [plan_spat(plan, t)], config=config, speed=v, state=state, t=t)
        evs.append(ev)
        states.append(state)
        d -= v * dt
    return evs, states


# Red 5 s, green to 20 s, yellow, red, and the green after it from 30 s to 60 s.
TWO_GREENS: Final[Plan] = (
    (S.STOP_AND_REMAIN, 5.0),
    (S.PROTECTED_MOVEMENT_ALLOWED, 20.0),
    (S.PROTECTED_CLEARANCE, 23.0),
    (S.STOP_AND_REMAIN, 30.0),
    (S.PROTECTED_MOVEMENT_ALLOWED, 60.0),
)


def test_a_driver_who_stays_below_the_band_gets_a_band_for_the_speed_he_drives() -> None:
    """200 m before the line, 8 m/s against a band from about 10 m/s (the green to 20 s):
    3 s later the driver is taken not to follow; the band is planned for 8 m/s, so it is
    the band for the green from 30 s, never above 8 m/s."""
    evs, states = drive(TWO_GREENS, 200.0, [8.0] * 16)
    assert evs[0].min_speed_mps is not None
    assert evs[0].min_speed_mps > 9.0
    flagged = next(k for k, s in enumerate(states) if s.follow_cap_mps is not None)
    # below since fix 1 (the band shown at fix 0), 3 s = 6 fixes of 0.5 s later
    assert flagged == 7
    assert states[flagged].follow_cap_mps == 8.0
    for ev in evs[:flagged]:
        assert ev.min_speed_mps is not None
        assert ev.min_speed_mps > 9.0
    for ev in evs[flagged:]:
        assert ev.max_speed_mps is not None
        assert ev.max_speed_mps <= 8.0
        assert ev.advice is not None
        # the green after the next one: a later green on red, the following one on green
        assert ev.advice.reason.value in {"band-for-later-green", "band-for-following-green"}
        assert ev.advice.window_start_s == pytest.approx(30.0 - (ev.time_unix_s - T0), abs=0.06)


def test_the_state_carries_follow_update_of_the_band_shown_at_the_previous_fix() -> None:
    """AppState's follow fields are glosa_core.follow.follow_update's memory, fed each fix
    with the speed and the lower edge of the band shown at the fix before."""
    speeds = [10.0, 9.0, 8.0, 8.0, 8.2, 8.0, 7.9] + [7.9] * 9
    evs, states = drive(TWO_GREENS, 200.0, speeds)
    memory = FollowMemory()
    shown: float | None = None
    for ev, s in zip(evs, states, strict=True):
        memory = follow_update(memory, ev.time_unix_s, ev.speed_mps, shown)
        assert s.follow_below_since_unix_s == memory.below_since_unix_s
        assert s.follow_last_speed_mps == memory.last_speed_mps
        assert s.follow_cap_mps == memory.cap_mps
        shown = ev.min_speed_mps
    assert memory.cap_mps == 7.9


def test_with_the_follow_check_off_the_band_above_the_speed_stays() -> None:
    off = dataclasses.replace(CONFIG, follow_check=False)
    evs, states = drive(TWO_GREENS, 200.0, [8.0] * 16, config=off)
    assert all(s.follow_cap_mps is None for s in states)
    assert all(s.follow_below_since_unix_s is None for s in states)
    # past fix 7, where the check plans for 8 m/s, until this green is out of reach
    for ev in evs[:11]:
        assert ev.min_speed_mps is not None
        assert ev.min_speed_mps > 9.0


def test_a_driver_who_speeds_up_towards_the_band_is_not_flagged() -> None:
    evs, states = drive(TWO_GREENS, 200.0, [6.0 + 0.5 * k for k in range(12)])
    assert all(s.follow_cap_mps is None for s in states)
    assert evs[-1].min_speed_mps is not None


def test_a_driver_too_slow_for_any_advice_gets_none_rather_than_a_band_he_does_not_drive() -> None:
    """3.5 m/s, below the lowest advisory speed (5 m/s): once flagged, no band at all."""
    evs, states = drive(TWO_GREENS, 200.0, [3.5] * 12)
    assert evs[0].min_speed_mps is not None
    assert states[-1].follow_cap_mps == 3.5
    assert evs[-1].min_speed_mps is None
    assert evs[-1].approach_state is ApproachState.NO_RECOMMENDATION
    assert evs[-1].advice is not None
    assert evs[-1].advice.reason.value == "no-feasible-band"


def test_the_follow_memory_is_per_approach() -> None:
    """Forgotten with the approach (here: no MAP held, as every reset), kept otherwise."""
    _, states = drive(TWO_GREENS, 200.0, [8.0] * 10)
    assert states[-1].follow_cap_mps == 8.0
    t = T0 + 5.0
    _, after = evaluate(fix_on_lane1(150.0, t, 8.0), (), [], states[-1], CONFIG)
    assert after.follow_cap_mps is None
    assert after.follow_last_speed_mps is None
    ev, kept = one_fix(150.0, [plan_spat(TWO_GREENS, t)], speed=8.0, state=states[-1], t=t)
    assert kept.follow_cap_mps == 8.0
    assert ev.max_speed_mps is not None
    assert ev.max_speed_mps <= 8.0


@pytest.mark.parametrize(
    ("name", "value"),
    [
        ("follow_tolerance_mps", -0.1),
        ("follow_tolerance_mps", 11.0),
        ("not_following_after_s", 61.0),
    ],
)
def test_follow_parameters_out_of_range_are_refused(name: str, value: float) -> None:
    with pytest.raises(InvalidInputError, match=name):
        AppConfig(**{name: value})  # type: ignore[arg-type]


@pytest.mark.parametrize("name", ["follow_check", "use_queue_length"])
def test_switches_must_be_bools(name: str) -> None:
    with raises_wrong_type(name):
        AppConfig(**{name: 1})  # type: ignore[arg-type]


@settings(max_examples=120, deadline=None)
@given(
    speed=st.floats(0.0, 11.18),
    distance=st.floats(60.0, 200.0),
    red_s=st.floats(1.0, 40.0),
    green_s=st.floats(4.0, 40.0),
)
def test_property_a_band_above_a_steady_speed_is_shown_for_at_most_the_follow_wait(
    speed: float, distance: float, red_s: float, green_s: float
) -> None:
    """Property: a driver who holds one speed (who does not follow) is shown a band whose
    lower edge lies more than the tolerance above that speed on at most
    ``ceil(not_following_after_s / dt) + 1`` consecutive fixes; once taken not to follow,
    every band shown is at or below the speed."""
    dt = 0.5
    plan: Plan = (
        (S.STOP_AND_REMAIN, red_s),
        (S.PROTECTED_MOVEMENT_ALLOWED, red_s + green_s),
        (S.PROTECTED_CLEARANCE, red_s + green_s + 3.0),
        (S.STOP_AND_REMAIN, red_s + green_s + 40.0),
        (S.PROTECTED_MOVEMENT_ALLOWED, red_s + 2 * green_s + 40.0),
    )
    n = min(30, int((distance - 5.0) / max(speed, 0.1) / dt))  # stay before the line
    evs, states = drive(plan, distance, [speed] * n, dt=dt)
    bound = math.ceil(CONFIG.not_following_after_s / dt) + 1
    run = 0
    for ev, s in zip(evs, states, strict=True):
        above = ev.min_speed_mps is not None and ev.min_speed_mps > speed + 1.0
        run = run + 1 if above else 0
        assert run <= bound
        if s.follow_cap_mps is not None and ev.max_speed_mps is not None:
            assert ev.max_speed_mps <= speed + 1e-9
