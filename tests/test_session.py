"""The stateful OBU session (issue 17 item 6): the same Evaluations as evaluate by hand, one
compile per (intersection, revision), the newest MAP revision, bounded memory, the lock."""

from __future__ import annotations

import dataclasses
import threading
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from functools import cache
from importlib.resources import files
from typing import Final
from unittest import mock

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import glosa_core.session as session_module
from glosa_core.app import (
    AppConfig,
    AppState,
    Evaluation,
    Fix,
    PreparedMap,
    Reason,
    ReceivedSpat,
    evaluate,
)
from glosa_core.edition import J2735Edition
from glosa_core.errors import InvalidInputError
from glosa_core.geometry import CompiledIntersection, compile_intersection
from glosa_core.mapdata import IntersectionGeometry, IntersectionReferenceId, MapData, Position3D
from glosa_core.readers import DecodedMessage, MessageForm, read_map, read_message
from glosa_core.session import DEFAULT_MAX_INTERSECTIONS, ObuSession
from glosa_core.signal import SignalColor
from glosa_core.sim.controller import FixedTimeController
from glosa_core.spat import IntersectionState, Spat

T0: Final = 1733852075.0  # 2024-12-10T17:34:35Z
EXAMPLE_ID: Final = 1001
FAR_ID: Final = 1002  # a copy of the example about 1.1 km north
ALIAS_ID: Final = 9001  # a SPaT id the sessions under test alias to EXAMPLE_ID


def _map_bytes() -> bytes:
    return files("glosa_core.data").joinpath("example_map.jer.json").read_bytes()


@cache
def example_map() -> MapData:
    return read_map(_map_bytes())


def _geometry() -> IntersectionGeometry:
    return example_map().intersections[0]


@cache
def revised_map() -> MapData:
    """The example as the next revision, moved 20 m west: an eastbound vehicle at a given
    place is 20 m nearer lane 1's stop line."""
    g = _geometry()
    moved = dataclasses.replace(
        g,
        revision=g.revision + 1,
        ref_point=Position3D(
            lat_e7=g.ref_point.lat_e7,
            lon_e7=g.ref_point.lon_e7 - 2349,  # 20.0 m at 40.005 deg N (1e-7 deg = 8.53 mm)
            elevation_dm=g.ref_point.elevation_dm,
        ),
    )
    return MapData(msg_issue_revision=2, intersections=(moved,))


@cache
def far_map() -> MapData:
    g = _geometry()
    far = dataclasses.replace(
        g,
        id=IntersectionReferenceId(id=FAR_ID),
        ref_point=Position3D(lat_e7=g.ref_point.lat_e7 + 100000, lon_e7=g.ref_point.lon_e7),
    )
    return MapData(msg_issue_revision=1, intersections=(far,))


MAPS: Final = (example_map, revised_map, far_map)


@cache
def _compiled(geometry: IntersectionGeometry) -> CompiledIntersection:
    return compile_intersection(geometry)


@contextmanager
def cached_compiles() -> Iterator[list[IntersectionGeometry]]:
    """compile_intersection inside the session, memoised by value (it is pure), and the
    geometries it was asked to compile."""
    asked: list[IntersectionGeometry] = []

    def compile_once(geometry: IntersectionGeometry) -> CompiledIntersection:
        asked.append(geometry)
        return _compiled(geometry)

    with mock.patch.object(session_module, "compile_intersection", compile_once):
        yield asked


def fix_on_lane1(distance_m: float, t: float, lateral_m: float = 0.0, speed: float = 10.0) -> Fix:
    """A fix on lane 1 of the example (eastbound, stop line at east -12 m, centre y -1.83)."""
    frame = _compiled(_geometry()).frame
    g = frame.from_enu(-12.0 - distance_m, -1.83 + lateral_m, 0.0)
    return Fix(
        time_unix_s=t, lat_deg=g.lat_deg, lon_deg=g.lon_deg, speed_mps=speed, heading_deg=90.0
    )


CONTROLLER: Final = FixedTimeController(
    green_s=12.0, yellow_s=3.0, red_s=10.0, offset_s=T0, intersection_id=EXAMPLE_ID, signal_group=2
)


def spat_at(t_msg: float, ident: int = EXAMPLE_ID) -> Spat:
    """The example controller's SPaT stamped t_msg, under intersection id ``ident``."""
    ist = CONTROLLER.spat_at(t_msg).intersections[0]
    return Spat(intersections=(dataclasses.replace(ist, id=IntersectionReferenceId(id=ident)),))


# ---------------------------------------------------------------------------------------
# property: the session is evaluate by hand over everything received
# ---------------------------------------------------------------------------------------

_Event = tuple[str, float, int, float]  # (kind, time step s, variant, value)

_MAP_EVENT: Final = st.tuples(
    st.just("map"), st.floats(0.0, 3.0), st.sampled_from([0, 0, 1, 2]), st.just(0.0)
)
_SPAT_EVENT: Final = st.tuples(
    st.just("spat"),
    st.floats(0.0, 0.5),
    st.sampled_from([EXAMPLE_ID, EXAMPLE_ID, ALIAS_ID, FAR_ID, 4242]),
    # message time minus receive time: a usual lag, or clock offsets either way
    st.one_of(st.floats(-0.3, 0.0), st.floats(-3.0, 1.5)),
)
_FIX_EVENT: Final = st.tuples(
    st.just("fix"),
    st.floats(0.0, 0.3),
    st.sampled_from([0, 0, 0, 1, 2, 3]),  # lateral offset, 0.6 m steps
    st.floats(0.0, 150.0),  # distance to the stop line
)
_EVENTS: Final = st.lists(
    st.one_of(_MAP_EVENT, _SPAT_EVENT, _SPAT_EVENT, _FIX_EVENT, _FIX_EVENT, _FIX_EVENT),
    min_size=1,
    max_size=60,
).map(lambda events: [("map", 0.0, 0, 0.0), *events])  # a stream starts with a MAP


def _alias(ist: IntersectionState) -> IntersectionState:
    if ist.id.id != ALIAS_ID:
        return ist
    return dataclasses.replace(ist, id=IntersectionReferenceId(id=EXAMPLE_ID, region=ist.id.region))


class ByHand:
    """What an integrator writes around evaluate without the session: every MAP received,
    prepared; the last SPaT received per intersection; the state passed along."""

    def __init__(self, config: AppConfig, retention_s: float) -> None:
        self.config = config
        self.retention_s = retention_s
        self.maps: list[PreparedMap] = []
        self.spats: dict[tuple[int | None, int], ReceivedSpat] = {}
        self.state = AppState()

    def receive_map(self, message: MapData, receive: float) -> None:
        # prepare_map(message, receive_unix_s=receive), with the compile memoised by value.
        self.maps += [
            PreparedMap(geometry=g, compiled=_compiled(g), receive_unix_s=receive)
            for g in message.intersections
        ]

    def receive_spat(self, message: Spat, receive: float) -> None:
        for ist in message.intersections:
            ist = _alias(ist)
            single = Spat(intersections=(ist,), moy=message.moy, name=message.name)
            self.spats[(ist.id.region, ist.id.id)] = ReceivedSpat(
                spat=single, receive_unix_s=receive
            )

    def evaluate(self, fix: Fix) -> Evaluation:
        now = fix.time_unix_s
        map_limit = self.config.max_map_age_s + self.retention_s
        spat_limit = self.config.max_spat_age_s + self.retention_s
        maps = [m for m in self.maps if now - m.receive_unix_s <= map_limit]
        spats = [r for r in self.spats.values() if now - r.receive_unix_s <= spat_limit]
        evaluation, self.state = evaluate(fix, maps, spats, self.state, self.config)
        return evaluation


@pytest.mark.parametrize(
    ("config", "retention_s"),
    [
        (AppConfig(), 60.0),  # the defaults: nothing is pruned in these short streams
        (AppConfig(max_map_age_s=2.0, max_spat_age_s=0.5, lane_acquire_fixes=1), 0.5),
    ],
)
@settings(max_examples=100, deadline=None)
@given(events=_EVENTS)
def test_session_gives_the_evaluations_of_evaluate_by_hand_over_everything_received(
    config: AppConfig, retention_s: float, events: list[_Event]
) -> None:
    """Property: for any stream in arrival order of MAPs (revisions, a second
    intersection), SPaTs (skewed clocks, aliased ids, unknown ids) and fixes, every
    Evaluation and the final AppState equal those of evaluate called by hand with every
    MAP received, the last SPaT per intersection and the previous state, leaving out only
    what the session's pruning rule drops."""
    with cached_compiles():
        session = ObuSession(
            config, retention_s=retention_s, intersection_aliases={ALIAS_ID: EXAMPLE_ID}
        )
        by_hand = ByHand(config, retention_s)
        t = T0
        evaluations = 0
        for kind, step, variant, value in events:
            t += step
            if kind == "map":
                session.receive_map(MAPS[variant](), receive_unix_s=t)
                by_hand.receive_map(MAPS[variant](), t)
            elif kind == "spat":
                message = spat_at(t + value, variant)
                session.receive_spat(message, receive_unix_s=t)
                by_hand.receive_spat(message, t)
            else:
                f = fix_on_lane1(value, t, lateral_m=0.6 * variant)
                assert session.evaluate(f) == by_hand.evaluate(f)
                evaluations += 1
        assert session.state == by_hand.state
        assert len(session.maps) <= len(MAPS) - 1  # one per intersection: 1001 and 1002


def test_session_reaches_advice_on_a_plain_approach() -> None:
    """The session is not vacuous: a MAP, 10 Hz SPaTs and fixes give reason OK, the lane,
    the light and a band, and the same as evaluate by hand."""
    config = AppConfig()
    with cached_compiles():
        session = ObuSession(config)
        by_hand = ByHand(config, session_module.DEFAULT_RETENTION_S)
        session.receive_map(example_map(), receive_unix_s=T0)
        by_hand.receive_map(example_map(), T0)
        reasons: list[Reason] = []
        for k in range(1, 60):
            t = T0 + 0.1 * k
            message = spat_at(t - 0.05)
            session.receive_spat(message, receive_unix_s=t - 0.02)
            by_hand.receive_spat(message, t - 0.02)
            f = fix_on_lane1(120.0 - 1.0 * k, t)
            ev = session.evaluate(f)
            assert ev == by_hand.evaluate(f)
            reasons.append(ev.reason)
    assert reasons[:2] == [Reason.LANE_ACQUIRING, Reason.LANE_ACQUIRING]
    assert set(reasons[2:]) == {Reason.OK}
    assert ev.lane_id == 1
    assert ev.signal_group == 2
    assert ev.color is SignalColor.GREEN
    assert ev.spat_age_s == pytest.approx(0.05, abs=1e-3)


# ---------------------------------------------------------------------------------------
# MAPs: one compile per (intersection, revision); the newest revision replaces the old
# ---------------------------------------------------------------------------------------


def test_resending_the_same_map_does_not_recompile() -> None:
    """An RSU repeats its MAP at 1 Hz: each copy is decoded anew (an equal, not identical,
    MapData); the session compiles once, keeps the compiled intersection and refreshes the
    receive time, so the MAP never goes stale while it keeps coming."""
    with cached_compiles() as asked:
        session = ObuSession(AppConfig(lane_acquire_fixes=1))
        first = session.receive(read_message(_map_bytes()), receive_unix_s=T0)
        assert len(first) == 1
        assert isinstance(first[0], PreparedMap)
        compiled = first[0].compiled
        for k in range(1, 100):
            copy = read_map(_map_bytes())
            assert copy == example_map()
            assert copy is not example_map()
            held = session.receive_map(copy, receive_unix_s=T0 + k)
            assert held[0].compiled is compiled
            assert held[0].receive_unix_s == T0 + k
        assert len(asked) == 1
        ev = session.evaluate(fix_on_lane1(50.0, T0 + 99.5))
        assert ev.map_age_s == pytest.approx(0.5)
        assert session.maps == held


def test_a_new_map_revision_replaces_the_old_one() -> None:
    """A new revision is compiled, replaces the old one at once (one entry per
    intersection), resets the held lane, and the distances come from the new geometry."""
    with cached_compiles() as asked:
        session = ObuSession(AppConfig(lane_acquire_fixes=1))
        session.receive_map(example_map(), receive_unix_s=T0)
        session.receive_spat(spat_at(T0 + 0.5), receive_unix_s=T0 + 0.5)
        before = session.evaluate(fix_on_lane1(60.0, T0 + 0.55))
        assert before.reason is Reason.OK
        assert before.distance_m == pytest.approx(60.0, abs=1e-6)
        (held,) = session.receive_map(revised_map(), receive_unix_s=T0 + 0.6)
        assert [p.geometry.revision for p in session.maps] == [_geometry().revision + 1]
        assert held.geometry == revised_map().intersections[0]
        assert len(asked) == 2
        session.receive_spat(spat_at(T0 + 0.65), receive_unix_s=T0 + 0.65)
        after = session.evaluate(fix_on_lane1(59.0, T0 + 0.7))
        assert session.state.map_revision == _geometry().revision + 1
    assert after.reason is Reason.OK
    assert after.distance_m == pytest.approx(59.0 - 20.0, abs=0.1)


def test_an_older_map_received_later_does_not_replace_the_newer() -> None:
    with cached_compiles():
        session = ObuSession()
        session.receive_map(revised_map(), receive_unix_s=T0 + 5.0)
        (held,) = session.receive_map(example_map(), receive_unix_s=T0 + 4.0)
    assert held.geometry.revision == _geometry().revision + 1
    assert held.receive_unix_s == T0 + 5.0


def test_a_map_whose_content_changed_under_the_same_revision_is_recompiled() -> None:
    """Against J2735, but seen: the content wins over the revision number."""
    g = _geometry()
    changed = MapData(
        msg_issue_revision=1,
        intersections=(dataclasses.replace(g, lanes=g.lanes[:3]),),
    )
    with cached_compiles() as asked:
        session = ObuSession()
        session.receive_map(example_map(), receive_unix_s=T0)
        (held,) = session.receive_map(changed, receive_unix_s=T0 + 1.0)
    assert len(asked) == 2
    assert len(held.geometry.lanes) == 3


# ---------------------------------------------------------------------------------------
# SPaTs: last received per intersection, aliases
# ---------------------------------------------------------------------------------------


def test_the_last_spat_received_is_kept_per_intersection_even_if_its_clock_is_wrong() -> None:
    """A SPaT stamped an hour ahead is refused (spat-from-future) and cannot lock out the
    correct ones after it: the next correct message gives OK again."""
    with cached_compiles():
        session = ObuSession(AppConfig(lane_acquire_fixes=1))
        session.receive_map(example_map(), receive_unix_s=T0)
        session.receive_spat(spat_at(T0 + 0.9 + 600.0), receive_unix_s=T0 + 1.0)
        assert session.evaluate(fix_on_lane1(60.0, T0 + 1.05)).reason is Reason.SPAT_FROM_FUTURE
        session.receive_spat(spat_at(T0 + 1.1), receive_unix_s=T0 + 1.15)
        assert session.evaluate(fix_on_lane1(59.0, T0 + 1.2)).reason is Reason.OK
    assert len(session.spats) == 1


def test_intersection_alias_links_a_spat_to_the_map_of_another_id() -> None:
    with cached_compiles():
        plain = ObuSession(AppConfig(lane_acquire_fixes=1))
        aliased = ObuSession(
            AppConfig(lane_acquire_fixes=1), intersection_aliases={ALIAS_ID: EXAMPLE_ID}
        )
        for s in (plain, aliased):
            s.receive_map(example_map(), receive_unix_s=T0)
            s.receive_spat(spat_at(T0 + 0.5, ALIAS_ID), receive_unix_s=T0 + 0.5)
        f = fix_on_lane1(60.0, T0 + 0.6)
        without, with_alias = plain.evaluate(f), aliased.evaluate(f)
    assert without.reason is not Reason.OK
    assert without.signal_group == 2
    assert with_alias.reason is Reason.OK
    assert [r.spat.intersections[0].id.id for r in aliased.spats] == [EXAMPLE_ID]


def test_a_multi_intersection_spat_is_held_per_intersection() -> None:
    a = spat_at(T0, EXAMPLE_ID).intersections[0]
    b = spat_at(T0, FAR_ID).intersections[0]
    with cached_compiles():
        session = ObuSession()
        held = session.receive_spat(Spat(intersections=(a, b), moy=1234), receive_unix_s=T0)
        session.receive_spat(spat_at(T0 + 0.1, FAR_ID), receive_unix_s=T0 + 0.1)
    assert [r.spat.intersections for r in held] == [(a,), (b,)]
    assert all(r.spat.moy == 1234 for r in held)
    assert {r.spat.intersections[0].id.id: r.receive_unix_s for r in session.spats} == {
        EXAMPLE_ID: T0,
        FAR_ID: T0 + 0.1,
    }


# ---------------------------------------------------------------------------------------
# pruning: bounded memory over a long stream
# ---------------------------------------------------------------------------------------


def test_pruning_keeps_memory_bounded_over_a_long_stream() -> None:
    """A 20-minute drive past a new intersection every 30 s (its MAP at 1 Hz and its SPaT
    at 10 Hz heard for 40 s) with fixes at 10 Hz: the session never holds more than the
    intersections heard within the age limit plus the retention, and at the end only those."""
    config = AppConfig()
    retention_s = 10.0
    period_s, heard_s = 30.0, 40.0
    n_intersections = 40
    g = _geometry()
    maps = [
        MapData(
            msg_issue_revision=1,
            intersections=(dataclasses.replace(g, id=IntersectionReferenceId(id=2000 + i)),),
        )
        for i in range(n_intersections)
    ]
    max_maps = max_spats = 0
    with cached_compiles() as asked:
        session = ObuSession(config, retention_s=retention_s)
        steps = int(n_intersections * period_s * 10)
        for k in range(steps):
            t = T0 + 0.1 * k
            heard = [i for i in range(n_intersections) if 0.0 <= t - T0 - i * period_s < heard_s]
            for i in heard:
                if k % 10 == 0:
                    session.receive_map(maps[i], receive_unix_s=t)
                session.receive_spat(spat_at(t - 0.05, 2000 + i), receive_unix_s=t)
            session.evaluate(fix_on_lane1(50.0, t))
            max_maps = max(max_maps, len(session.maps))
            max_spats = max(max_spats, len(session.spats))
    # Heard within (age limit + retention): 40 s of hearing plus 40 s (MAP) or 11 s (SPaT)
    # of keeping, a new intersection every 30 s -> at most 3 MAPs and 2 SPaTs at a time.
    assert max_maps == 3
    assert max_spats == 2
    assert len(asked) == n_intersections  # each compiled once, although received 40 times
    last = T0 + 0.1 * (steps - 1)
    assert {p.geometry.id.id for p in session.maps} == {
        2000 + i
        for i in range(n_intersections)
        if last - (T0 + i * period_s + heard_s - 1.0) <= config.max_map_age_s + retention_s
    }


def test_a_stale_entry_is_kept_for_the_retention_then_dropped() -> None:
    """Past its age limit an entry still gives its *-stale reason for retention_s, then it
    is dropped: map-stale becomes no-map, spat-stale becomes the reason of no SPaT."""
    config = AppConfig(max_map_age_s=2.0, max_spat_age_s=0.5, lane_acquire_fixes=1)
    with cached_compiles():
        session = ObuSession(config, retention_s=1.0)
        session.receive_map(example_map(), receive_unix_s=T0)
        session.receive_spat(spat_at(T0), receive_unix_s=T0)
        fresh = session.evaluate(fix_on_lane1(60.0, T0 + 0.4))
        spat_stale = session.evaluate(fix_on_lane1(59.0, T0 + 1.5))
        held = [len(session.spats)]
        spat_gone = session.evaluate(fix_on_lane1(58.0, T0 + 1.6))
        held.append(len(session.spats))
        map_stale = session.evaluate(fix_on_lane1(57.0, T0 + 3.0))
        held.append(len(session.maps))
        map_gone = session.evaluate(fix_on_lane1(56.0, T0 + 3.1))
        held.append(len(session.maps))
    assert held == [1, 0, 1, 0]
    assert fresh.reason is Reason.OK
    assert spat_stale.reason is Reason.SPAT_STALE
    assert spat_stale.spat_age_s == pytest.approx(1.5, abs=1e-3)
    assert spat_gone.reason not in (Reason.OK, Reason.SPAT_STALE)
    assert spat_gone.spat_age_s is None
    assert map_stale.reason is Reason.MAP_STALE
    assert map_gone.reason is Reason.NO_MAP


def test_max_intersections_caps_a_flood_of_ids() -> None:
    """A flood of distinct ids at one instant (bad input) holds at most max_intersections,
    dropping the one received first."""
    session = ObuSession(max_intersections=8)
    for i in range(100):
        session.receive_spat(spat_at(T0, 3000 + i), receive_unix_s=T0 + 0.001 * i)
    ids = sorted(r.spat.intersections[0].id.id for r in session.spats)
    assert ids == list(range(3092, 3100))
    assert DEFAULT_MAX_INTERSECTIONS == 256


# ---------------------------------------------------------------------------------------
# decoded messages and arguments
# ---------------------------------------------------------------------------------------


def _ode(message: MapData | Spat, received: float | None) -> DecodedMessage:
    return DecodedMessage(
        message=message,
        form=MessageForm.ODE_JSON,
        edition=J2735Edition.J2735_2016,
        received_at_unix_s=received,
    )


def test_receive_takes_decoded_messages_and_the_ode_receive_time() -> None:
    with cached_compiles():
        session = ObuSession()
        (m,) = session.receive(_ode(example_map(), T0))
        (s,) = session.receive(_ode(spat_at(T0 + 1.0), T0 + 1.1))
        (s2,) = session.receive(_ode(spat_at(T0 + 2.0), None), receive_unix_s=T0 + 2.1)
    assert isinstance(m, PreparedMap)
    assert m.receive_unix_s == T0
    assert isinstance(s, ReceivedSpat)
    assert s.receive_unix_s == T0 + 1.1
    assert s2.receive_unix_s == T0 + 2.1


@pytest.mark.parametrize(
    ("call", "parameter"),
    [
        (lambda s: s.receive(_ode(spat_at(T0), None)), "receive_unix_s"),
        (lambda s: s.receive(spat_at(T0)), "receive_unix_s"),
        (
            lambda s: s.receive(
                dataclasses.replace(_ode(spat_at(T0), T0), edition=J2735Edition.J2735_2023)
            ),
            "message.edition",
        ),
        (lambda s: s.receive_map(spat_at(T0), receive_unix_s=T0), "message"),
        (lambda s: s.receive_spat(example_map(), receive_unix_s=T0), "message"),
        (lambda s: s.receive_spat(spat_at(T0), receive_unix_s=float("nan")), "receive_unix_s"),
        (lambda s: s.evaluate("fix"), "fix"),
    ],
)
def test_bad_arguments_raise_invalid_input_naming_the_parameter(
    call: Callable[[ObuSession], object], parameter: str
) -> None:
    session = ObuSession()
    with pytest.raises(InvalidInputError) as info:
        call(session)
    assert info.value.parameter == parameter
    assert session.spats == ()
    assert session.maps == ()


@pytest.mark.parametrize(
    ("kwargs", "parameter"),
    [
        ({"config": "x"}, "config"),
        ({"state": "x"}, "state"),
        ({"retention_s": -1.0}, "retention_s"),
        ({"max_intersections": 0}, "max_intersections"),
        ({"intersection_aliases": {70000: 1}}, "intersection_aliases key"),
        ({"intersection_aliases": {1: True}}, "intersection_aliases value"),
    ],
)
def test_bad_constructor_arguments_raise_invalid_input(
    kwargs: dict[str, object], parameter: str
) -> None:
    with pytest.raises(InvalidInputError) as info:
        ObuSession(**kwargs)  # type: ignore[arg-type]
    assert info.value.parameter == parameter


# ---------------------------------------------------------------------------------------
# thread safety: one lock around every call
# ---------------------------------------------------------------------------------------


def test_a_message_received_during_an_evaluation_waits_for_it() -> None:
    """A SPaT arriving on another thread while a fix is being evaluated waits for the
    evaluation to finish; the fix sees the messages received before it started."""
    inside, release = threading.Event(), threading.Event()
    seen: list[Sequence[ReceivedSpat]] = []

    def slow_evaluate(
        fix: Fix,
        maps: Sequence[PreparedMap],
        spats: Sequence[ReceivedSpat],
        state: AppState,
        config: AppConfig,
    ) -> tuple[Evaluation, AppState]:
        seen.append(spats)
        inside.set()
        assert release.wait(10.0)
        return evaluate(fix, maps, spats, state, config)

    with cached_compiles():
        session = ObuSession()
        session.receive_map(example_map(), receive_unix_s=T0)
    results: list[Evaluation] = []
    with mock.patch.object(session_module, "evaluate", slow_evaluate):
        fixer = threading.Thread(
            target=lambda: results.append(session.evaluate(fix_on_lane1(50.0, T0 + 0.5)))
        )
        fixer.start()
        assert inside.wait(10.0)
        receiver = threading.Thread(
            target=lambda: session.receive_spat(spat_at(T0 + 0.5), receive_unix_s=T0 + 0.5)
        )
        receiver.start()
        receiver.join(0.3)
        blocked = receiver.is_alive()
        release.set()
        fixer.join(10.0)
        receiver.join(10.0)
    assert blocked
    assert list(seen[0]) == []
    assert len(results) == 1
    assert len(session.spats) == 1


def test_concurrent_receivers_and_fixes_leave_a_consistent_session() -> None:
    """Two receiving threads (SPaTs of two intersections) and one fix thread: no error,
    every SPaT ends with the last one its thread sent, the state is the last fix's."""
    with cached_compiles():
        session = ObuSession()
        session.receive_map(example_map(), receive_unix_s=T0)
    errors: list[BaseException] = []

    def send(ident: int) -> None:
        try:
            for k in range(300):
                session.receive_spat(spat_at(T0 + 0.01 * k, ident), receive_unix_s=T0 + 0.01 * k)
        except BaseException as exc:  # pragma: no cover - the failure being tested for
            errors.append(exc)

    def fixes() -> None:
        try:
            for k in range(300):
                session.evaluate(fix_on_lane1(100.0 - 0.1 * k, T0 + 0.01 * k))
        except BaseException as exc:  # pragma: no cover
            errors.append(exc)

    threads = [threading.Thread(target=f) for f in (lambda: send(1001), lambda: send(7), fixes)]
    for th in threads:
        th.start()
    for th in threads:
        th.join(60.0)
    assert errors == []
    assert {r.spat.intersections[0].id.id: r.receive_unix_s for r in session.spats} == {
        1001: pytest.approx(T0 + 2.99),
        7: pytest.approx(T0 + 2.99),
    }
    assert session.state.last_fix_unix_s == pytest.approx(T0 + 2.99)
    assert "ObuSession(maps=1, spats=2" in repr(session)
