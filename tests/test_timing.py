"""Movement timing decode and trust checks."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from glosa_core import J2735Edition, MovementPhaseState, encode_time_mark, seconds_of_hour
from glosa_core.mapdata import IntersectionReferenceId
from glosa_core.spat import (
    IntersectionState,
    IntersectionStatus,
    MovementEvent,
    MovementState,
    TimeChangeDetails,
)
from glosa_core.timing import (
    MovementTiming,
    TimingIssue,
    TimingMemory,
    check_timing_consistency,
    intersection_status_issue,
    movement_timing,
)

E16 = J2735Edition.J2735_2016
T0 = 1733852075.176  # 2024-12-10T17:34:35.176Z, the 12111 sample's message time
S = MovementPhaseState
NO_STATUS = IntersectionStatus(0)


def _mark(offset_s: float, at: float = T0) -> int:
    return encode_time_mark(offset_s, seconds_of_hour(at), edition=E16)


def _state(
    *events: MovementEvent,
    status: IntersectionStatus = NO_STATUS,
    timestamp_ms: int | None = 35176,
) -> IntersectionState:
    return IntersectionState(
        id=IntersectionReferenceId(id=1),
        revision=0,
        status=status,
        timestamp_ms=timestamp_ms,
        states=(MovementState(signal_group=2, events=events),),
    )


def _ev(
    state: MovementPhaseState, mn: float | None, mx: float | None = None, **kw: int
) -> MovementEvent:
    if mn is None:
        return MovementEvent(state=state)
    timing = TimeChangeDetails(
        min_end_ds=_mark(mn), max_end_ds=None if mx is None else _mark(mx), **kw
    )
    return MovementEvent(state=state, timing=timing)


def _timing(st_: IntersectionState, at: float = T0, receive: float = T0 + 0.2) -> MovementTiming:
    m = movement_timing(st_, 2, at_unix_s=at, receive_unix_s=receive, edition=E16)
    assert m is not None
    return m


def test_green_remaining_measured_from_fix_time() -> None:
    m = _timing(_state(_ev(S.PROTECTED_MOVEMENT_ALLOWED, 20.0, 25.0)), at=T0 + 2.0)
    assert m.issue is TimingIssue.NONE
    assert m.remaining_min_s == pytest.approx(18.0, abs=0.05)
    assert m.remaining_max_s == pytest.approx(23.0, abs=0.05)
    assert m.message_time_from == "message"
    assert m.time_to_green_s == 0.0


def test_receive_time_used_without_timestamp() -> None:
    m = _timing(_state(_ev(S.STOP_AND_REMAIN, 10.0), timestamp_ms=65535), receive=T0)
    assert m.message_time_from == "receive"
    assert m.remaining_min_s == pytest.approx(10.0, abs=0.05)


def test_red_end_is_next_green_start() -> None:
    m = _timing(_state(_ev(S.STOP_AND_REMAIN, 12.0)))
    assert m.time_to_green_s == pytest.approx(12.0, abs=0.05)


def test_predicted_events_give_next_green_window() -> None:
    st_ = _state(
        _ev(S.PROTECTED_CLEARANCE, 3.0, 3.0),
        _ev(S.STOP_AND_REMAIN, 30.0),
        _ev(S.PROTECTED_MOVEMENT_ALLOWED, 60.0),
    )
    m = _timing(st_)
    assert m.issue is TimingIssue.NONE
    assert m.time_to_green_s == pytest.approx(30.0, abs=0.05)
    assert m.next_green_end_unix_s is not None
    assert m.next_green_end_unix_s - T0 == pytest.approx(60.0, abs=0.05)


def test_yellow_next_time_is_next_green_start() -> None:
    ev = MovementEvent(
        state=S.PROTECTED_CLEARANCE,
        timing=TimeChangeDetails(min_end_ds=_mark(3.0), max_end_ds=_mark(3.0), next_ds=_mark(40.0)),
    )
    assert _timing(_state(ev)).time_to_green_s == pytest.approx(40.0, abs=0.05)


def test_yellow_without_prediction_has_unknown_next_green() -> None:
    assert _timing(_state(_ev(S.PROTECTED_CLEARANCE, 3.0, 3.0))).time_to_green_s is None


@pytest.mark.parametrize(
    ("event", "issue"),
    [
        (_ev(S.PROTECTED_CLEARANCE, 3.0, 4.0), TimingIssue.YELLOW_MIN_MAX_DIFFER),
        (_ev(S.PROTECTED_MOVEMENT_ALLOWED, 10.0, 5.0), TimingIssue.MAX_BEFORE_MIN),
        (_ev(S.PROTECTED_MOVEMENT_ALLOWED, -5.0), TimingIssue.END_TIME_PASSED),
        (_ev(S.PROTECTED_MOVEMENT_ALLOWED, None), TimingIssue.NO_TIMING),
        (MovementEvent(state=S.DARK), TimingIssue.NOT_TIMED),
        (_ev(S.CAUTION_CONFLICTING_TRAFFIC, 5.0), TimingIssue.NOT_TIMED),
        (
            MovementEvent(state=S.STOP_AND_REMAIN, timing=TimeChangeDetails(min_end_ds=36001)),
            TimingIssue.END_TIME_UNKNOWN,
        ),
        (
            MovementEvent(state=S.STOP_AND_REMAIN, timing=TimeChangeDetails(min_end_ds=36000)),
            TimingIssue.END_TIME_INDEFINITE,
        ),
        (
            MovementEvent(state=S.STOP_AND_REMAIN, timing=TimeChangeDetails(min_end_ds=36050)),
            TimingIssue.INVALID_TIME_MARK,
        ),
    ],
)
def test_untrusted_timing_is_a_reason(event: MovementEvent, issue: TimingIssue) -> None:
    m = _timing(_state(event))
    assert m.issue is issue
    assert not m.trusted


@pytest.mark.parametrize(
    ("status", "issue"),
    [
        (IntersectionStatus.FAILURE_FLASH, TimingIssue.SIGNAL_NOT_NORMAL),
        (IntersectionStatus.FAILURE_MODE, TimingIssue.SIGNAL_NOT_NORMAL),
        (IntersectionStatus.OFF, TimingIssue.SIGNAL_NOT_NORMAL),
        (IntersectionStatus.PREEMPT_IS_ACTIVE, TimingIssue.TIMING_OVERRIDDEN),
        (IntersectionStatus.MANUAL_CONTROL_IS_ENABLED, TimingIssue.TIMING_OVERRIDDEN),
        (IntersectionStatus.NO_VALID_MAP_IS_AVAILABLE_AT_THIS_TIME, TimingIssue.MAP_INVALID),
        (IntersectionStatus.NO_VALID_SPAT_IS_AVAILABLE_AT_THIS_TIME, TimingIssue.SPAT_INVALID),
        (IntersectionStatus.FIXED_TIME_OPERATION, TimingIssue.NONE),
        (IntersectionStatus.RECENT_MAP_MESSAGE_UPDATE, TimingIssue.NONE),
    ],
)
def test_status_bits(status: IntersectionStatus, issue: TimingIssue) -> None:
    assert intersection_status_issue(status) is issue
    assert _timing(_state(_ev(S.PROTECTED_MOVEMENT_ALLOWED, 10.0), status=status)).issue is issue


def test_absent_signal_group_is_none() -> None:
    st_ = _state(_ev(S.PROTECTED_MOVEMENT_ALLOWED, 10.0))
    assert movement_timing(st_, 9, at_unix_s=T0, receive_unix_s=T0, edition=E16) is None


def _memory(
    mn: float | None, mx: float | None, state: MovementPhaseState = S.STOP_AND_REMAIN
) -> TimingMemory:
    return TimingMemory(
        state=state,
        message_unix_s=T0,
        min_end_unix_s=None if mn is None else T0 + mn,
        max_end_unix_s=None if mx is None else T0 + mx,
    )


def test_min_end_moving_earlier_is_flagged() -> None:
    m = _timing(_state(_ev(S.STOP_AND_REMAIN, 10.0, 20.0)))
    assert check_timing_consistency(_memory(10.5, 20.0), m) is TimingIssue.MIN_END_MOVED_EARLIER
    assert check_timing_consistency(_memory(10.05, 20.0), m) is TimingIssue.NONE  # within slack
    assert check_timing_consistency(_memory(9.0, 20.0), m) is TimingIssue.NONE  # later is fine
    assert check_timing_consistency(_memory(10.0, 19.0), m) is TimingIssue.MAX_END_MOVED_LATER
    # a different phase state: compared only with the previous minEndTime (next test)
    green = _memory(-1.0, 20.0, S.PROTECTED_MOVEMENT_ALLOWED)
    assert check_timing_consistency(green, m) is TimingIssue.NONE


def test_a_change_of_phase_before_the_previous_min_end_is_flagged() -> None:
    """A green that promised to last 15 s, then red in a message at the green's own time:
    the phase ended before the promise (beyond the 0.1 s slack). At or after the promised
    minEndTime (within the slack) the change is consistent."""
    red = _timing(_state(_ev(S.STOP_AND_REMAIN, 10.0, 20.0)))
    green = _memory(15.0, 20.0, S.PROTECTED_MOVEMENT_ALLOWED)
    assert check_timing_consistency(green, red) is TimingIssue.PHASE_CHANGED_BEFORE_MIN_END
    assert check_timing_consistency(_memory(0.15, 9.0, S.PROTECTED_CLEARANCE), red) is (
        TimingIssue.PHASE_CHANGED_BEFORE_MIN_END
    )
    assert check_timing_consistency(_memory(0.05, 0.05, S.PROTECTED_CLEARANCE), red) is (
        TimingIssue.NONE
    )  # within slack
    assert check_timing_consistency(_memory(None, None, S.PROTECTED_CLEARANCE), red) is (
        TimingIssue.NONE
    )  # nothing was promised


@settings(max_examples=200, deadline=None)
@given(offset=st.floats(0.1, 3000.0), age=st.floats(0.0, 5.0))
def test_property_remaining_is_offset_less_age(offset: float, age: float) -> None:
    """A minEndTime sent offset s after the message is offset - age s away at a fix age s
    after the message (within the 0.05 s rounding of the mark)."""
    m = _timing(_state(_ev(S.STOP_AND_REMAIN, offset)), at=T0 + age)
    assert m.remaining_min_s is not None
    assert math.isclose(m.remaining_min_s, offset - age, abs_tol=0.051)


def test_same_state_after_the_previous_phase_was_due_is_a_new_phase() -> None:
    """Messages missed for a whole cycle: the red now shown is a later red, so its later
    maxEndTime (and any minEndTime) is not compared with the old red's. Within the old
    red's time the checks still apply."""
    # the previous red: min = max = T0 + 10
    old = _memory(10.0, 10.0)
    # a message 70 s later (T0 + 70) shows red again, ending at T0 + 95
    later = _timing(
        _state(_ev(S.STOP_AND_REMAIN, 95.0, 95.0), timestamp_ms=None),
        at=T0 + 70.0,
        receive=T0 + 70.0,
    )  # (_ev's end times are seconds after T0)
    assert later.message_unix_s > T0 + 10.0
    assert later.issue is TimingIssue.NONE
    assert check_timing_consistency(old, later) is TimingIssue.NONE
    # but a message inside the old red (T0 + 5) whose max end moved later is flagged
    early = _timing(
        _state(_ev(S.STOP_AND_REMAIN, 10.0, 12.0), timestamp_ms=None), at=T0 + 5.0, receive=T0 + 5.0
    )
    assert early.message_unix_s < T0 + 10.0
    assert check_timing_consistency(old, early) is TimingIssue.MAX_END_MOVED_LATER
