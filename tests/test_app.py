"""The application layer (issue 6): one call per fix, trust reasons, hysteresis."""

from __future__ import annotations

import math
import random
from functools import cache
from importlib.resources import files
from typing import Final

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.stateful import RuleBasedStateMachine, initialize, invariant, rule

from glosa_core import (
    J2735Edition,
    MovementPhaseState,
    encode_time_mark,
    glosa_advice,
    read_map,
    read_spat,
    rlvw_warning,
    seconds_of_hour,
)
from glosa_core.app import (
    AppConfig,
    AppState,
    Evaluation,
    Fix,
    PreparedMap,
    Reason,
    ReceivedSpat,
    evaluate,
    prepare_map,
)
from glosa_core.errors import InvalidInputError
from glosa_core.glosa import ApproachState
from glosa_core.mapdata import IntersectionReferenceId, MapData
from glosa_core.signal import SignalColor
from glosa_core.spat import (
    IntersectionState,
    IntersectionStatus,
    MovementEvent,
    MovementState,
    Spat,
    TimeChangeDetails,
)
from tests._build import raises_wrong_type
from tests._samples import require_sample

E16 = J2735Edition.J2735_2016
S = MovementPhaseState
T0: Final = 1733852075.0  # 2024-12-10T17:34:35Z
NO_STATUS: Final = IntersectionStatus(0)
EXAMPLE_ID: Final = 1001
CONFIG: Final = AppConfig(lane_acquire_fixes=1)  # single-fix tests: hold a lane at once


@cache
def example_map() -> MapData:
    text = files("glosa_core").joinpath("data/example_map.jer.json").read_text()
    return read_map(text)


@cache
def example_prepared() -> tuple[PreparedMap, ...]:
    return prepare_map(example_map(), receive_unix_s=T0 - 5.0)


def fix_on_lane1(distance_m: float, t: float, speed: float = 10.0, lateral_m: float = 0.0) -> Fix:
    """A fix on lane 1 of the example (eastbound, stop line at east -12 m, centre y -1.83)."""
    frame = example_prepared()[0].compiled.frame
    g = frame.from_enu(-12.0 - distance_m, -1.83 + lateral_m, 0.0)
    return Fix(
        time_unix_s=t, lat_deg=g.lat_deg, lon_deg=g.lon_deg, speed_mps=speed, heading_deg=90.0
    )


def spat(
    t_msg: float,
    *events: tuple[MovementPhaseState, float | None, float | None],
    group: int = 2,
    status: IntersectionStatus = NO_STATUS,
    ident: int = EXAMPLE_ID,
) -> Spat:
    """A SPaT stamped ``t_msg`` whose ``group`` shows the events (state, min, max s after
    t_msg); other fields as a roadside unit sends them."""
    now = seconds_of_hour(t_msg)
    evs = []
    for state, mn, mx in events:
        timing = None
        if mn is not None:
            timing = TimeChangeDetails(
                min_end_ds=encode_time_mark(mn, now, edition=E16),
                max_end_ds=None if mx is None else encode_time_mark(mx, now, edition=E16),
            )
        evs.append(MovementEvent(state=state, timing=timing))
    ms = round((t_msg % 60.0) * 1000.0) % 60000
    ist = IntersectionState(
        id=IntersectionReferenceId(id=ident),
        revision=1,
        status=status,
        timestamp_ms=ms,
        states=(MovementState(signal_group=group, events=tuple(evs)),),
    )
    return Spat(intersections=(ist,))


def run(
    f: Fix, spats: list[Spat], state: AppState | None = None, receive_delay_s: float = 0.05
) -> tuple[Evaluation, AppState]:
    received = [ReceivedSpat(spat=s, receive_unix_s=_stamp(s) + receive_delay_s) for s in spats]
    return evaluate(f, example_prepared(), received, state or AppState(), CONFIG)


def _stamp(s: Spat) -> float:
    ms = s.intersections[0].timestamp_ms
    assert ms is not None
    minute = math.floor(T0 / 60.0) * 60.0
    t = minute + ms / 1000.0
    return t if t <= T0 + 30 else t - 60.0


# ---------------------------------------------------------------------------------------
# the trusted path agrees with the algorithms
# ---------------------------------------------------------------------------------------


def test_green_approach_runs_both_algorithms_on_trusted_timing() -> None:
    f = fix_on_lane1(80.0, T0 + 0.2, speed=10.0)
    ev, _ = run(f, [spat(T0, (S.PROTECTED_MOVEMENT_ALLOWED, 20.0, 20.0))])
    assert ev.reason is Reason.OK
    assert ev.lane_id == 1
    assert ev.signal_group == 2
    assert ev.distance_m == pytest.approx(80.0, abs=1e-6)
    assert ev.remaining_s == pytest.approx(19.8, abs=0.06)
    assert ev.color is SignalColor.GREEN
    assert ev.spat_age_s == pytest.approx(0.2, abs=1e-6)
    expected = glosa_advice(
        SignalColor.GREEN,
        80.0,
        10.0,
        speed_limit_mps=11.18,
        min_end_s=ev.remaining_s,
        max_end_s=ev.remaining_max_s,
        yellow_s=0.0,
    )
    assert ev.approach_state is expected.state
    assert ev.min_speed_mps == pytest.approx(expected.min_speed_mps)
    assert ev.max_speed_mps == pytest.approx(expected.max_speed_mps)
    assert ev.warning == rlvw_warning(SignalColor.GREEN, 80.0, 10.0, ev.remaining_s)


def test_red_too_fast_warns_and_says_rlvw() -> None:
    f = fix_on_lane1(40.0, T0 + 0.1, speed=11.0)
    ev, _ = run(f, [spat(T0, (S.STOP_AND_REMAIN, 10.0, 10.0))])
    assert ev.reason is Reason.OK
    assert ev.warning  # 40/11 = 3.6 s < 9.9 s of red: equation (3)
    assert ev.approach_state is ApproachState.RLVW


def test_stopped_at_red_is_waiting_for_green() -> None:
    f = fix_on_lane1(3.0, T0 + 0.1, speed=0.0)
    ev, _ = run(f, [spat(T0, (S.STOP_AND_REMAIN, 10.0, 10.0))])
    assert ev.approach_state is ApproachState.WAITING_FOR_GREEN
    assert not ev.warning
    assert ev.time_to_green_s == pytest.approx(9.9, abs=0.06)


# ---------------------------------------------------------------------------------------
# every refusal is a reason, with no warning and no advice
# ---------------------------------------------------------------------------------------


def _refused(ev: Evaluation, reason: Reason) -> None:
    assert ev.reason is reason
    assert not ev.warning
    assert ev.approach_state is ApproachState.NO_RECOMMENDATION
    assert ev.min_speed_mps is None
    assert ev.max_speed_mps is None


RED_FAST = (S.STOP_AND_REMAIN, 10.0, 10.0)  # would warn at 11 m/s 40 m out if trusted


@pytest.mark.parametrize(
    ("message", "fix_dt", "reason"),
    [
        (spat(T0, RED_FAST), 1.5, Reason.SPAT_STALE),
        (spat(T0 + 3.0, RED_FAST), 0.0, Reason.SPAT_FROM_FUTURE),
        (spat(T0, RED_FAST, group=9), 0.1, Reason.SIGNAL_GROUP_ABSENT),
        (spat(T0, RED_FAST, ident=4242), 0.1, Reason.NO_SPAT_FOR_INTERSECTION),
        (spat(T0, (S.STOP_AND_REMAIN, None, None)), 0.1, Reason.NO_TIMING),
        (spat(T0, (S.STOP_AND_REMAIN, -2.0, -2.0)), 0.1, Reason.END_TIME_PASSED),
        (spat(T0, (S.PROTECTED_CLEARANCE, 3.0, 4.0)), 0.1, Reason.YELLOW_MIN_MAX_DIFFER),
        (spat(T0, (S.STOP_AND_REMAIN, 10.0, 5.0)), 0.1, Reason.MAX_BEFORE_MIN),
        (spat(T0, (S.DARK, None, None)), 0.1, Reason.NOT_TIMED),
        (spat(T0, (S.STOP_THEN_PROCEED, 10.0, 10.0)), 0.1, Reason.NOT_TIMED),
        (
            spat(T0, RED_FAST, status=IntersectionStatus.FAILURE_FLASH),
            0.1,
            Reason.SIGNAL_NOT_NORMAL,
        ),
        (spat(T0, RED_FAST, status=IntersectionStatus.FAILURE_MODE), 0.1, Reason.SIGNAL_NOT_NORMAL),
        (
            spat(T0, RED_FAST, status=IntersectionStatus.PREEMPT_IS_ACTIVE),
            0.1,
            Reason.TIMING_OVERRIDDEN,
        ),
        (
            spat(T0, RED_FAST, status=IntersectionStatus.NO_VALID_MAP_IS_AVAILABLE_AT_THIS_TIME),
            0.1,
            Reason.MAP_INVALID,
        ),
        (
            spat(T0, RED_FAST, status=IntersectionStatus.NO_VALID_SPAT_IS_AVAILABLE_AT_THIS_TIME),
            0.1,
            Reason.SPAT_INVALID,
        ),
    ],
)
def test_untrusted_data_gives_no_recommendation_and_no_warning(
    message: Spat, fix_dt: float, reason: Reason
) -> None:
    ev, _ = run(fix_on_lane1(40.0, T0 + fix_dt, speed=11.0), [message])
    _refused(ev, reason)


def test_unknown_and_indefinite_end_times_are_refused() -> None:
    for mark, reason in ((36001, Reason.END_TIME_UNKNOWN), (36000, Reason.END_TIME_INDEFINITE)):
        base = spat(T0, RED_FAST).intersections[0]
        ev_ = MovementEvent(state=S.STOP_AND_REMAIN, timing=TimeChangeDetails(min_end_ds=mark))
        ist = IntersectionState(
            id=base.id,
            revision=1,
            status=NO_STATUS,
            timestamp_ms=base.timestamp_ms,
            states=(MovementState(signal_group=2, events=(ev_,)),),
        )
        got, _ = run(fix_on_lane1(40.0, T0 + 0.1, speed=11.0), [Spat(intersections=(ist,))])
        _refused(got, reason)


def test_min_end_moving_earlier_between_messages_is_refused() -> None:
    first, state = run(
        fix_on_lane1(60.0, T0 + 0.1, speed=11.0), [spat(T0, (S.STOP_AND_REMAIN, 10.0, 10.0))]
    )
    assert first.reason is Reason.OK
    # 0.1 s later the same red claims to end 2 s earlier
    second, _ = run(
        fix_on_lane1(59.0, T0 + 0.2, speed=11.0),
        [spat(T0 + 0.1, (S.STOP_AND_REMAIN, 7.9, 7.9))],
        state,
    )
    _refused(second, Reason.MIN_END_MOVED_EARLIER)


def test_older_spat_after_a_newer_one_is_out_of_order() -> None:
    _, state = run(fix_on_lane1(60.0, T0 + 0.3, speed=11.0), [spat(T0 + 0.2, RED_FAST)])
    # the same red, ending at the same time (an older message that agrees)
    older = spat(T0, (S.STOP_AND_REMAIN, 10.2, 10.2))
    ev, _ = run(fix_on_lane1(59.0, T0 + 0.4, speed=11.0), [older], state)
    _refused(ev, Reason.SPAT_OUT_OF_ORDER)


def test_newest_of_several_spats_is_used() -> None:
    old = spat(T0, (S.STOP_AND_REMAIN, 10.0, 10.0))
    new = spat(T0 + 0.2, (S.PROTECTED_MOVEMENT_ALLOWED, 30.0, 30.0))
    ev, _ = run(fix_on_lane1(60.0, T0 + 0.3, speed=11.0), [new, old])
    assert ev.color is SignalColor.GREEN


def test_no_map_stale_map_and_no_lane() -> None:
    f = fix_on_lane1(60.0, T0 + 0.1)
    ev, _ = evaluate(f, (), [], AppState(), CONFIG)
    _refused(ev, Reason.NO_MAP)
    stale = prepare_map(example_map(), receive_unix_s=T0 - 100.0)
    ev, _ = evaluate(f, stale, [], AppState(), CONFIG)
    _refused(ev, Reason.MAP_STALE)
    off_lane = fix_on_lane1(60.0, T0 + 0.1, lateral_m=-30.0)
    ev, _ = run(off_lane, [spat(T0, RED_FAST)])
    _refused(ev, Reason.NO_LANE)
    # heading against the lane's direction: no ingress match
    wrong_way = Fix(
        time_unix_s=f.time_unix_s,
        lat_deg=f.lat_deg,
        lon_deg=f.lon_deg,
        speed_mps=10.0,
        heading_deg=270.0,
    )
    ev, _ = run(wrong_way, [spat(T0, RED_FAST)])
    _refused(ev, Reason.NO_LANE)


def test_bad_arguments_raise_invalid_input() -> None:
    with raises_wrong_type("fix"):
        evaluate("fix", (), [], AppState(), CONFIG)  # type: ignore[arg-type]
    with pytest.raises(InvalidInputError, match="speed_mps"):
        Fix(time_unix_s=T0, lat_deg=40.0, lon_deg=-83.0, speed_mps=-1.0)
    with pytest.raises(InvalidInputError, match="heading_deg"):
        Fix(time_unix_s=T0, lat_deg=40.0, lon_deg=-83.0, speed_mps=1.0, heading_deg=360.0)
    with pytest.raises(InvalidInputError, match="max_spat_age_s"):
        AppConfig(max_spat_age_s=-1.0)


# ---------------------------------------------------------------------------------------
# hysteresis
# ---------------------------------------------------------------------------------------


def test_yellow_duration_is_learned_from_an_observed_yellow() -> None:
    _, state = run(
        fix_on_lane1(90.0, T0 + 0.1, speed=10.0), [spat(T0, (S.PROTECTED_CLEARANCE, 4.0, 4.0))]
    )
    assert state.yellow_s == pytest.approx(4.0, abs=0.06)
    # later, on green (after the yellow's end: an earlier change would be a contradiction),
    # equation (1) uses it: 80/10 = 8 s > 3.5 s + 4 s
    ev, _ = run(
        fix_on_lane1(80.0, T0 + 4.1, speed=10.0),
        [spat(T0 + 4.0, (S.PROTECTED_MOVEMENT_ALLOWED, 3.6, 3.6))],
        state,
    )
    assert ev.warning == rlvw_warning(
        SignalColor.GREEN, 80.0, 10.0, ev.remaining_s, state.yellow_s or 0.0
    )
    assert ev.warning


@settings(max_examples=60, deadline=None)
@given(
    start=st.floats(20.0, 150.0),
    speed=st.floats(3.0, 11.0),
    green=st.floats(2.0, 30.0),
    steps=st.integers(2, 20),
)
def test_property_shown_band_lies_inside_the_band_of_the_fix(
    start: float, speed: float, green: float, steps: int
) -> None:
    """Band hysteresis never shows a speed outside the band glosa_advice computes for the
    fix: smoothing can only delay widening, never advertise a speed that misses green."""
    state = AppState()
    for k in range(steps):
        t = T0 + 0.1 * k
        d = start - speed * 0.1 * k + 0.5 * math.sin(k)  # a wobbly approach
        if d <= 1.0:
            break
        ev, state = run(
            fix_on_lane1(d, t + 0.05, speed=speed),
            [spat(t, (S.PROTECTED_MOVEMENT_ALLOWED, green, green))],
            state,
        )
        if ev.advice is not None and ev.min_speed_mps is not None and ev.max_speed_mps is not None:
            assert ev.advice.min_speed_mps is not None
            assert ev.advice.max_speed_mps is not None
            assert ev.advice.min_speed_mps <= ev.min_speed_mps <= ev.max_speed_mps
            assert ev.max_speed_mps <= ev.advice.max_speed_mps


@cache
def map_12110() -> tuple[PreparedMap, ...]:
    text = require_sample("jpo-ode__12110_MAP__ode-json-v8.json").read_text()
    return prepare_map(read_map(text), receive_unix_s=T0 - 1.0)


def test_gps_noise_of_1_5_m_keeps_one_lane_for_the_whole_approach() -> None:
    """A 200 m approach along a 12110 ingress lane with 1.5 m (one sigma) of GPS noise in
    each axis, fixes at 10 Hz: the held lane never changes."""
    prepared = map_12110()[0]
    c = prepared.compiled
    lane_i = next(
        i
        for i, lane_id in enumerate(c.lane_ids)
        if c.lane_is_ingress[i] and len(c.lane_segments[i]) >= 3
    )
    lane_id = c.lane_ids[lane_i]
    placement = c.placements[lane_i]
    assert placement.xy_m is not None
    xy = placement.xy_m
    # walk from the far end towards node 0
    pts: list[tuple[float, float, float]] = []
    for j in range(len(xy) - 1, 0, -1):
        (x1, y1), (x0, y0) = xy[j], xy[j - 1]
        seg = math.hypot(x1 - x0, y1 - y0)
        heading = math.degrees(math.atan2(x0 - x1, y0 - y1)) % 360.0
        n = max(1, int(seg / 1.0))
        pts.extend((x1 + (x0 - x1) * k / n, y1 + (y0 - y1) * k / n, heading) for k in range(n))
    rng = random.Random(20261212)
    state = AppState()
    held: set[int | None] = set()
    for k, (x, y, heading) in enumerate(pts):
        g = c.frame.from_enu(x + rng.gauss(0.0, 1.5), y + rng.gauss(0.0, 1.5), 0.0)
        f = Fix(
            time_unix_s=T0 + 0.1 * k,
            lat_deg=g.lat_deg,
            lon_deg=g.lon_deg,
            speed_mps=10.0,
            heading_deg=heading,
        )
        ev, state = evaluate(f, map_12110(), [], state, AppConfig(max_map_age_s=1e4))
        if ev.lane_id is not None:
            held.add(ev.lane_id)
    assert held == {lane_id}
    assert len(pts) > 100


def test_real_12111_spat_with_the_12110_map() -> None:
    """The real SPaT (intersection 12111) and MAP (12110) from the samples: a vehicle on an
    ingress lane of 12110 gets NO_SPAT_FOR_INTERSECTION (the ids differ, as they should);
    with the SPaT's id set to 12110 it gets the timing of its lane's signal group."""
    text = require_sample("jpo-ode__12111_SPAT__uper-hex+asn1c-xer.xml").read_text()
    real = read_spat(text)
    receive = 1733852080.359  # odeReceivedAt 2024-12-10T17:34:40.359Z
    prepared = map_12110()
    c = prepared[0].compiled
    groups_in_spat = {m.signal_group for m in real.intersections[0].states}
    lane_i = next(
        i
        for i, g in enumerate(c.lane_signal_groups)
        if c.lane_is_ingress[i] and len(g) == 1 and g[0] in groups_in_spat
    )
    placement = c.placements[lane_i]
    assert placement.xy_m is not None
    (x0, y0), (x1, y1) = placement.xy_m[0], placement.xy_m[1]
    x, y = x0 + 0.5 * (x1 - x0), y0 + 0.5 * (y1 - y0)
    heading = math.degrees(math.atan2(x0 - x1, y0 - y1)) % 360.0
    g = c.frame.from_enu(x, y, 0.0)
    f = Fix(
        time_unix_s=receive + 0.05,
        lat_deg=g.lat_deg,
        lon_deg=g.lon_deg,
        speed_mps=8.0,
        heading_deg=heading,
    )
    cfg = AppConfig(max_map_age_s=60.0, max_spat_age_s=10.0, lane_acquire_fixes=1)
    ev, _ = evaluate(
        f, prepared, [ReceivedSpat(spat=real, receive_unix_s=receive)], AppState(), cfg
    )
    _refused(ev, Reason.NO_SPAT_FOR_INTERSECTION)
    assert ev.lane_id == c.lane_ids[lane_i]
    ist = real.intersections[0]
    renamed = Spat(
        intersections=(
            IntersectionState(
                id=IntersectionReferenceId(id=12110),
                revision=ist.revision,
                status=ist.status,
                moy=ist.moy,
                timestamp_ms=ist.timestamp_ms,
                states=ist.states,
            ),
        )
    )
    ev, _ = evaluate(
        f, prepared, [ReceivedSpat(spat=renamed, receive_unix_s=receive)], AppState(), cfg
    )
    assert ev.reason is Reason.OK
    assert ev.signal_group == c.lane_signal_groups[lane_i][0]
    assert ev.spat_age_s == pytest.approx(receive + 0.05 - 1733852075.176, abs=1e-3)
    movement = ist.movement(ev.signal_group)
    assert movement is not None
    assert ev.phase_state is movement.current.state
    assert ev.remaining_s is not None
    assert ev.remaining_s > 0.0


# ---------------------------------------------------------------------------------------
# stateful: no warning or advice from data the layer does not trust
# ---------------------------------------------------------------------------------------


class ApproachMachine(RuleBasedStateMachine):
    """Arbitrary sequences of fixes and SPaTs (fresh, stale, reordered, duplicated,
    contradictory, flashing): a warning or a band only ever comes with reason OK, from a
    SPaT at most max_spat_age_s old, whose minEndTime lies ahead and did not move earlier
    than the previous message of the same phase; the state stays a valid AppState; only
    documented exceptions escape."""

    @initialize()
    def start(self) -> None:
        self.t = T0
        self.distance = 120.0
        self.state = AppState()
        self.held: list[Spat] = []
        self.phase_end = T0 + 12.0
        self.phase = S.STOP_AND_REMAIN
        self.last_ok_min_end: dict[MovementPhaseState, float] = {}

    def _send(
        self,
        t_msg: float,
        end: float,
        *,
        status: IntersectionStatus = NO_STATUS,
        phase: MovementPhaseState | None = None,
    ) -> None:
        p = self.phase if phase is None else phase
        rem = end - t_msg
        self.held = [*self.held[-3:], spat(t_msg, (p, rem, rem), status=status)]

    @rule()
    def fresh_spat(self) -> None:
        self._send(self.t, self.phase_end)

    @rule(age=st.floats(1.1, 20.0))
    def stale_spat(self, age: float) -> None:
        self._send(self.t - age, self.phase_end)

    @rule(shift=st.floats(-5.0, 5.0))
    def contradictory_spat(self, shift: float) -> None:
        self._send(self.t, self.phase_end + shift)

    @rule()
    def duplicate_last(self) -> None:
        if self.held:
            self.held = [*self.held, self.held[-1]]

    @rule()
    def reorder(self) -> None:
        self.held = list(reversed(self.held))

    @rule()
    def flashing(self) -> None:
        self._send(self.t, self.phase_end, status=IntersectionStatus.FAILURE_FLASH)

    @rule()
    def switch_phase(self) -> None:
        self.phase = (
            S.PROTECTED_MOVEMENT_ALLOWED if self.phase is S.STOP_AND_REMAIN else S.STOP_AND_REMAIN
        )
        self.phase_end = self.t + 15.0

    @rule(dt=st.floats(0.05, 1.5), speed=st.floats(0.0, 14.0))
    def fix(self, dt: float, speed: float) -> None:
        self.t += dt
        self.distance = max(0.5, self.distance - speed * dt)
        f = fix_on_lane1(self.distance, self.t, speed=speed)
        received = [
            ReceivedSpat(spat=s, receive_unix_s=min(_abs_stamp(s, self.t) + 0.02, self.t))
            for s in self.held
        ]
        ev, state = evaluate(f, example_prepared(), received, self.state, CONFIG)
        assert isinstance(state, AppState)
        if (
            ev.warning
            or ev.min_speed_mps is not None
            or ev.approach_state is not ApproachState.NO_RECOMMENDATION
        ):
            assert ev.reason is Reason.OK
            assert ev.spat_age_s is not None
            assert -CONFIG.max_clock_skew_s <= ev.spat_age_s <= CONFIG.max_spat_age_s
            assert ev.remaining_s is not None
            assert ev.remaining_s >= 0.0
            assert ev.phase_state is not None
            previous = self.last_ok_min_end.get(ev.phase_state)
            min_end = self.t + ev.remaining_s
            if (
                previous is not None
                and self.state.timing_memory is not None
                and self.state.timing_memory.state is ev.phase_state
            ):
                assert min_end >= previous - CONFIG.monotonic_slack_s - 0.051
        if ev.reason is Reason.OK and ev.phase_state is not None and ev.remaining_s is not None:
            self.last_ok_min_end[ev.phase_state] = self.t + ev.remaining_s
        self.state = state

    @invariant()
    def state_is_valid(self) -> None:
        assert self.state.candidate_count >= 0
        assert self.state.miss_count >= 0


def _abs_stamp(s: Spat, near: float) -> float:
    ms = s.intersections[0].timestamp_ms
    assert ms is not None
    minute = math.floor(near / 60.0) * 60.0
    t = minute + ms / 1000.0
    return t if t <= near + 1.0 else t - 60.0


TestApproachMachine = ApproachMachine.TestCase
TestApproachMachine.settings = settings(max_examples=40, stateful_step_count=30, deadline=None)


def test_a_new_map_revision_replaces_the_old_and_drops_the_held_lane() -> None:
    old = example_prepared()
    f = fix_on_lane1(60.0, T0 + 0.1, speed=10.0)
    ev, state = run(f, [spat(T0, RED_FAST)])
    assert ev.lane_id == 1
    assert state.map_revision == 1
    g = example_map().intersections[0]
    from dataclasses import replace

    newer = prepare_map(
        MapData(msg_issue_revision=2, intersections=(replace(g, revision=2),)),
        receive_unix_s=T0,
    )
    # both revisions held: only the newest received counts, and the lane is re-acquired
    ev2, state2 = evaluate(
        fix_on_lane1(59.0, T0 + 0.2, speed=10.0),
        (*old, *newer),
        [ReceivedSpat(spat=spat(T0 + 0.1, RED_FAST), receive_unix_s=T0 + 0.15)],
        state,
        CONFIG,
    )
    assert ev2.reason is Reason.OK
    assert state2.map_revision == 2
    assert state2.last_spat_message_unix_s is not None


def test_a_predicted_next_green_bounds_the_window_on_red() -> None:
    """With a later green MovementEvent, the band on red aims at that green's window and
    not at an open-ended one (a band speed must arrive before the green ends)."""
    f = fix_on_lane1(100.0, T0 + 0.1, speed=8.0)
    ev, _ = run(
        f, [spat(T0, (S.STOP_AND_REMAIN, 10.0, 10.0), (S.PROTECTED_MOVEMENT_ALLOWED, 30.0, 30.0))]
    )
    assert ev.reason is Reason.OK
    assert ev.advice is not None
    assert ev.advice.window_start_s == pytest.approx(9.9, abs=0.06)
    assert ev.advice.window_end_s == pytest.approx(29.9, abs=0.06)
    alone, _ = run(f, [spat(T0, (S.STOP_AND_REMAIN, 10.0, 10.0))])
    assert alone.advice is not None
    assert alone.advice.window_end_s == math.inf


def test_on_green_that_cannot_be_made_the_band_aims_at_the_following_green() -> None:
    """Green ends in 3 s, 150 m out: not reachable. The SPaT predicts yellow to 6 s, red to
    20 s, green to 40 s: the layer advises the band for the green at 20..40 s (row G15)."""
    f = fix_on_lane1(150.0, T0 + 0.1, speed=11.0)
    message = spat(
        T0,
        (S.PROTECTED_MOVEMENT_ALLOWED, 3.0, 3.0),
        (S.PROTECTED_CLEARANCE, 6.0, 6.0),
        (S.STOP_AND_REMAIN, 20.0, 20.0),
        (S.PROTECTED_MOVEMENT_ALLOWED, 40.0, 40.0),
    )
    ev, _ = run(f, [message])
    assert ev.reason is Reason.OK
    assert ev.color is SignalColor.GREEN
    assert ev.approach_state is ApproachState.SPEED_ADVISORY
    assert ev.advice is not None
    assert ev.advice.reason.value == "band-for-following-green"
    assert ev.advice.window_start_s == pytest.approx(19.9, abs=0.06)
    assert ev.advice.window_end_s == pytest.approx(39.9, abs=0.06)
    assert ev.time_to_green_s == pytest.approx(19.9, abs=0.06)
    assert ev.min_speed_mps is not None
    assert ev.max_speed_mps is not None
    assert 5.0 <= ev.min_speed_mps <= ev.max_speed_mps <= 11.18
    # without the prediction, the layer has nothing to advise on this green
    alone, _ = run(f, [spat(T0, (S.PROTECTED_MOVEMENT_ALLOWED, 3.0, 3.0))])
    assert alone.approach_state is ApproachState.NO_RECOMMENDATION


marks_any = st.one_of(
    st.none(),
    st.integers(0, 36111),
    st.integers(round(T0 % 3600 * 10), round(T0 % 3600 * 10) + 600),
)  # any mark, and marks within a minute after T0


@st.composite
def arbitrary_spat(draw: st.DrawFn) -> Spat:
    """Any SPaT the model accepts for the example intersection: any states, any marks of
    either edition (valid in the model, maybe not in the configured edition), any status
    bits, with or without moy and timeStamp."""
    events = []
    for _ in range(draw(st.integers(1, 4))):
        state = draw(st.sampled_from(list(MovementPhaseState)))
        mn = draw(marks_any)
        timing = None
        if mn is not None:
            timing = TimeChangeDetails(
                min_end_ds=mn,
                max_end_ds=draw(marks_any),
                likely_ds=draw(marks_any),
                confidence=draw(st.one_of(st.none(), st.integers(0, 15))),
                start_ds=draw(marks_any),
                next_ds=draw(marks_any),
            )
        events.append(MovementEvent(state=state, timing=timing))
    ist = IntersectionState(
        id=IntersectionReferenceId(id=EXAMPLE_ID),
        revision=draw(st.integers(0, 127)),
        # mostly a normal status, no moy and the right timeStamp, so the trusted path runs
        status=IntersectionStatus(
            draw(st.integers(0, (1 << 14) - 1)) if draw(st.integers(0, 3)) == 3 else 0
        ),
        moy=draw(st.integers(0, 527040)) if draw(st.integers(0, 3)) == 3 else None,
        timestamp_ms=(
            draw(st.one_of(st.none(), st.integers(0, 65535), st.integers(61000, 65534)))
            if draw(st.integers(0, 2)) == 2
            else round(T0 % 60 * 1000)
        ),
        states=(
            MovementState(
                signal_group=4 if draw(st.integers(0, 3)) == 3 else 2, events=tuple(events)
            ),
        ),
    )
    return Spat(intersections=(ist,))


@settings(max_examples=300, deadline=None)
@given(
    message=arbitrary_spat(),
    distance=st.floats(-5.0, 190.0),
    speed=st.floats(0.0, 40.0),
    skew=st.one_of(st.just(0.0), st.floats(-3.0, 3.0)),
    edition=st.sampled_from(list(J2735Edition)),
)
def test_property_evaluate_never_raises_on_any_spat_and_warns_only_on_ok(
    message: Spat, distance: float, speed: float, skew: float, edition: J2735Edition
) -> None:
    """For any SPaT the model accepts (any states, marks, statuses, stamps, either
    edition; DSecond over its full range 0..65535) evaluate returns a result, never an
    exception; a warning or a band comes only with reason OK and a timed colour; a
    reserved DSecond (61000..65534) on a matched lane is reason ``spat-time-invalid``."""
    f = fix_on_lane1(distance, T0 + 0.1, speed=speed)
    received = [ReceivedSpat(spat=message, receive_unix_s=T0 + skew)]
    ev, state = evaluate(
        f,
        example_prepared(),
        received,
        AppState(),
        AppConfig(edition=edition, lane_acquire_fixes=1),
    )
    assert isinstance(state, AppState)
    if ev.warning or ev.min_speed_mps is not None:
        assert ev.reason is Reason.OK
        assert ev.color is not None
        assert ev.color.is_timed
    ms = message.intersections[0].timestamp_ms
    if ev.signal_group is not None and ms is not None and 61000 <= ms <= 65534:
        assert ev.reason is Reason.SPAT_TIME_INVALID
