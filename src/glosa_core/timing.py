"""Signal timing of one movement, decoded from a SPaT against time, with its trust checks.

This module turns one MovementState of a SPaT IntersectionState into absolute UNIX times
(end of the current phase, start and end of the next green) and says whether the timing can
be trusted, as a reason code, never as an exception. It is pure: "now" is an argument.

Time base. TimeMarks name a tenth of an hour, so the hour is fixed against the message's
own time (``moy``/``timeStamp``, :func:`~glosa_core.timemark.message_time_unix`) where the
message has it, else against its receive time. Every mark then becomes a UNIX time, and the
remaining time is measured from the vehicle fix's time, so message age is accounted for.

Next green. Where the SPaT predicts later MovementEvents, the first later green event
starts at its own startTime if sent, else at the end of the event before it. Without such a
prediction, a red's end is the next green's start (a red is followed by green or red+amber,
which the library treats as red); for a yellow, the current event's ``nextTime`` is read as
the next green's start (J2735: "when this phase may next occur again"); otherwise the next
green is unknown and the caller may supply a cycle.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass
from typing import Final, NamedTuple, final

from glosa_core._check import check_finite, check_range
from glosa_core.edition import J2735Edition
from glosa_core.signal import MovementPhaseState, SignalColor, signal_color
from glosa_core.spat import IntersectionState, IntersectionStatus, MovementEvent
from glosa_core.timemark import (
    DEFAULT_PAST_TOLERANCE_S,
    _hour_ns,
    _ns,
    _seconds_until_checked_now,
    message_time_unix,
    seconds_of_hour,
)

__all__ = [
    "DEFAULT_MONOTONIC_SLACK_S",
    "MovementTiming",
    "TimingIssue",
    "TimingMemory",
    "check_timing_consistency",
    "intersection_status_issue",
    "movement_timing",
]

DEFAULT_MONOTONIC_SLACK_S: Final = 0.1  # end times may jitter by one tenth between messages
_MARK_HOUR_END: Final = 35999  # the last ordinary TimeMark: valid in every edition

_NOT_NORMAL: Final = (
    IntersectionStatus.FAILURE_FLASH
    | IntersectionStatus.FAILURE_MODE
    | IntersectionStatus.OFF
    | IntersectionStatus.STANDBY_OPERATION
)
_OVERRIDDEN: Final = (
    IntersectionStatus.MANUAL_CONTROL_IS_ENABLED
    | IntersectionStatus.PREEMPT_IS_ACTIVE
    | IntersectionStatus.STOP_TIME_IS_ACTIVATED
)

_SPAT_INVALID_BIT: Final = int(IntersectionStatus.NO_VALID_SPAT_IS_AVAILABLE_AT_THIS_TIME)
_MAP_INVALID_BIT: Final = int(IntersectionStatus.NO_VALID_MAP_IS_AVAILABLE_AT_THIS_TIME)
_NOT_NORMAL_BITS: Final = int(_NOT_NORMAL)
_OVERRIDDEN_BITS: Final = int(_OVERRIDDEN)


@enum.unique
class TimingIssue(enum.Enum):
    """Why a movement's timing is not trusted (``NONE`` when it is)."""

    NONE = "none"
    SIGNAL_GROUP_ABSENT = "signal-group-absent"  # the SPaT carries no such MovementState
    NO_TIMING = "no-timing"  # the current event has no TimeChangeDetails
    END_TIME_UNKNOWN = "end-time-unknown"  # minEndTime is the "unknown" mark
    END_TIME_INDEFINITE = "end-time-indefinite"  # minEndTime more than an hour ahead
    END_TIME_PASSED = "end-time-passed"  # the phase should already have ended: stale
    MIN_END_MOVED_EARLIER = "min-end-moved-earlier"  # against the previous message
    MAX_END_MOVED_LATER = "max-end-moved-later"  # against the previous message
    # the state changed while the previous message's minEndTime still lay ahead
    PHASE_CHANGED_BEFORE_MIN_END = "phase-changed-before-min-end"
    MAX_BEFORE_MIN = "max-end-before-min-end"
    LIKELY_OUTSIDE_RANGE = "likely-outside-min-max"  # likelyTime not in [minEnd, maxEnd]
    YELLOW_MIN_MAX_DIFFER = "yellow-min-max-differ"  # a yellow's length is fixed
    SIGNAL_NOT_NORMAL = "signal-not-normal"  # failure flash, failure mode, off, standby
    TIMING_OVERRIDDEN = "timing-overridden"  # manual control, preemption, stop time
    MAP_INVALID = "map-invalid"  # status: no valid MAP is available at this time
    SPAT_INVALID = "spat-invalid"  # status: no valid SPaT is available at this time
    NOT_TIMED = "not-timed"  # dark, flashing or unavailable: no phase end to speak of
    INVALID_TIME_MARK = "invalid-time-mark"  # a mark not valid in the chosen edition


class _DerivedTimes:
    """The times derived from a timing's absolute fields, shared by :class:`MovementTiming`
    and the application layer's private struct (one set of expressions)."""

    __slots__ = ()
    at_unix_s: float
    color: SignalColor
    min_end_unix_s: float | None
    max_end_unix_s: float | None
    likely_end_unix_s: float | None
    next_green_start_unix_s: float | None

    @property
    def remaining_min_s(self) -> float | None:
        """Seconds from the fix to the earliest end of the current phase."""
        return None if self.min_end_unix_s is None else self.min_end_unix_s - self.at_unix_s

    @property
    def remaining_max_s(self) -> float | None:
        """Seconds from the fix to the latest end of the current phase."""
        return None if self.max_end_unix_s is None else self.max_end_unix_s - self.at_unix_s

    @property
    def remaining_likely_s(self) -> float | None:
        """Seconds from the fix to the likely end of the current phase."""
        if self.likely_end_unix_s is None:
            return None
        return self.likely_end_unix_s - self.at_unix_s

    @property
    def time_to_green_s(self) -> float | None:
        """Seconds from the fix to the next green's start (0 when green now)."""
        if self.color is SignalColor.GREEN:
            return 0.0
        if self.next_green_start_unix_s is None:
            return None
        return self.next_green_start_unix_s - self.at_unix_s


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class MovementTiming(_DerivedTimes):
    """One movement's state and timing at a given time.

    Times ``*_unix_s`` are absolute (UNIX seconds, UTC); ``None`` where unknown or not
    sent, ``math.inf`` where the 2016 mark says "more than an hour ahead". ``remaining_s``
    properties measure from ``at_unix_s`` (the fix time).
    """

    signal_group: int
    state: MovementPhaseState
    color: SignalColor
    at_unix_s: float
    message_unix_s: float
    message_time_from: str  # "message" (moy/timeStamp) or "receive"
    min_end_unix_s: float | None
    max_end_unix_s: float | None
    likely_end_unix_s: float | None
    confidence: int | None
    next_green_start_unix_s: float | None
    next_green_end_unix_s: float | None
    issue: TimingIssue

    @property
    def trusted(self) -> bool:
        """True when nothing argues against using the timing."""
        return self.issue is TimingIssue.NONE


def intersection_status_issue(status: IntersectionStatus) -> TimingIssue:
    """The issue an IntersectionStatusObject raises for every movement, or ``NONE``.

    >>> intersection_status_issue(IntersectionStatus.FAILURE_FLASH)
    <TimingIssue.SIGNAL_NOT_NORMAL: 'signal-not-normal'>
    >>> intersection_status_issue(IntersectionStatus.FIXED_TIME_OPERATION)
    <TimingIssue.NONE: 'none'>
    """
    bits = int(status)  # plain integer masks: no IntFlag objects built per test
    if bits & _SPAT_INVALID_BIT:
        return TimingIssue.SPAT_INVALID
    if bits & _MAP_INVALID_BIT:
        return TimingIssue.MAP_INVALID
    if bits & _NOT_NORMAL_BITS:
        return TimingIssue.SIGNAL_NOT_NORMAL
    if bits & _OVERRIDDEN_BITS:
        return TimingIssue.TIMING_OVERRIDDEN
    return TimingIssue.NONE


class _MarkBase:
    """What the TimeMarks of one message are decoded against (private; a struct in a C
    port): the message's UNIX time, its seconds in the hour, the edition, the past
    tolerance in integer ns and the length of the message's hour in ns (3601 s inside a
    positive leap second). Built once per decoded movement: the tolerance's conversion and
    the hour's length are not redone for every mark."""

    __slots__ = ("edition", "hour_ns", "hour_s", "msg_unix", "tol_ns")

    def __init__(self, msg_unix: float, edition: J2735Edition, tol: float) -> None:
        self.msg_unix = msg_unix
        self.hour_s = seconds_of_hour(msg_unix)
        self.edition = edition
        self.tol_ns = _ns(tol)
        self.hour_ns = _hour_ns(self.hour_s)


def _abs_time(mark: int | None, base: _MarkBase) -> float | None:
    if mark is None:
        return None
    # The base's hour, edition and tolerance were checked once by movement_timing; the
    # mark is checked.
    rem = _seconds_until_checked_now(mark, base.hour_s, base.edition, base.tol_ns, base.hour_ns)
    if rem is None:
        return None
    return base.msg_unix + rem


def _event_end(
    event: MovementEvent, base: _MarkBase
) -> tuple[float | None, float | None, float | None]:
    """(min, max, likely) end of an event, absolute."""
    if event.timing is None:
        return (None, None, None)
    t = event.timing
    return (
        _abs_time(t.min_end_ds, base),
        _abs_time(t.max_end_ds, base),
        _abs_time(t.likely_ds, base),
    )


def _later_min_end(event: MovementEvent, base: _MarkBase) -> float | None:
    """The absolute minEndTime of a later event, as ``_event_end(...)[0]``; its maxEndTime
    and likelyTime are not used, so they are only checked: a mark outside 0..35999 is
    decoded (raising, as in ``_event_end``, if the edition does not allow it)."""
    if event.timing is None:
        return None
    t = event.timing
    mn = _abs_time(t.min_end_ds, base)
    mark = t.max_end_ds
    if mark is not None and not (type(mark) is int and 0 <= mark <= _MARK_HOUR_END):
        _abs_time(mark, base)
    mark = t.likely_ds
    if mark is not None and not (type(mark) is int and 0 <= mark <= _MARK_HOUR_END):
        _abs_time(mark, base)
    return mn


def movement_timing(
    intersection: IntersectionState,
    signal_group: int,
    *,
    at_unix_s: float,
    receive_unix_s: float,
    edition: J2735Edition,
    past_tolerance_s: float = DEFAULT_PAST_TOLERANCE_S,
) -> MovementTiming | None:
    """Decode the timing of one signal group of a SPaT IntersectionState.

    Parameters
    ----------
    intersection : IntersectionState
        The SPaT's state of the intersection.
    signal_group : int
        DE_SignalGroupID of the movement (from the matched lane's connection).
    at_unix_s : float
        The time the result is for (the vehicle fix), UNIX seconds.
    receive_unix_s : float
        When the SPaT was received, UNIX seconds; anchors the message time.
    edition : J2735Edition
        TimeMark semantics.
    past_tolerance_s : float, optional
        Passed to :func:`~glosa_core.timemark.seconds_until`.

    Returns
    -------
    MovementTiming or None
        ``None`` if the SPaT carries no MovementState for ``signal_group``. Otherwise the
        timing, with ``issue`` saying whether it can be trusted; checks against earlier
        messages are :func:`check_timing_consistency`'s job.

    Examples
    --------
    >>> from glosa_core.mapdata import IntersectionReferenceId
    >>> from glosa_core.spat import MovementState, TimeChangeDetails
    >>> ev = MovementEvent(state=MovementPhaseState.PROTECTED_MOVEMENT_ALLOWED,
    ...                    timing=TimeChangeDetails(min_end_ds=22120, max_end_ds=22121))
    >>> st = IntersectionState(id=IntersectionReferenceId(id=12111), revision=0,
    ...     status=IntersectionStatus(0), timestamp_ms=35176,
    ...     states=(MovementState(signal_group=2, events=(ev,)),))
    >>> m = movement_timing(st, 2, at_unix_s=1733852080.359, receive_unix_s=1733852080.359,
    ...                     edition=J2735Edition.J2735_2016)
    >>> round(m.remaining_min_s, 3), m.issue.value
    (131.641, 'none')
    """
    at = check_finite("at_unix_s", at_unix_s)
    receive = check_finite("receive_unix_s", receive_unix_s)
    tol = check_range("past_tolerance_s", past_tolerance_s, 0.0, 1800.0)
    if intersection.movement(signal_group) is None:
        return None
    msg = message_time_unix(
        moy=intersection.moy, timestamp_ms=intersection.timestamp_ms, receive_unix_s=receive
    )
    return _movement_timing(intersection, signal_group, at, receive, msg, edition, tol)


def _movement_timing(
    intersection: IntersectionState,
    signal_group: int,
    at: float,
    receive: float,
    msg: float | None,
    edition: J2735Edition,
    tol: float,
) -> MovementTiming | None:
    """:func:`movement_timing` after its checks, with the message time already computed
    (``msg``: :func:`~glosa_core.timemark.message_time_unix` of the intersection's own
    moy and timeStamp against ``receive``). Private: the application layer's entry, which
    has computed it once for choosing the newest SPaT."""
    t = _movement_timing_core(intersection, signal_group, at, receive, msg, edition, tol)
    if t is None:
        return None
    return MovementTiming(
        signal_group=t.signal_group,
        state=t.state,
        color=t.color,
        at_unix_s=t.at_unix_s,
        message_unix_s=t.message_unix_s,
        message_time_from=t.message_time_from,
        min_end_unix_s=t.min_end_unix_s,
        max_end_unix_s=t.max_end_unix_s,
        likely_end_unix_s=t.likely_end_unix_s,
        confidence=t.confidence,
        next_green_start_unix_s=t.next_green_start_unix_s,
        next_green_end_unix_s=t.next_green_end_unix_s,
        issue=t.issue,
    )


class _Timing(_DerivedTimes):
    """The fields of a :class:`MovementTiming`, unvalidated and mutable (private): what the
    application layer decodes on every fix and never returns, so it skips the frozen
    dataclass. The same names and meanings; a struct in a C port."""

    __slots__ = (
        "at_unix_s",
        "color",
        "confidence",
        "issue",
        "likely_end_unix_s",
        "max_end_unix_s",
        "message_time_from",
        "message_unix_s",
        "min_end_unix_s",
        "next_green_end_unix_s",
        "next_green_start_unix_s",
        "signal_group",
        "state",
    )

    def __init__(
        self,
        signal_group: int,
        state: MovementPhaseState,
        color: SignalColor,
        at_unix_s: float,
        message_unix_s: float,
        message_time_from: str,
        min_end_unix_s: float | None,
        max_end_unix_s: float | None,
        likely_end_unix_s: float | None,
        confidence: int | None,
        next_green_start_unix_s: float | None,
        next_green_end_unix_s: float | None,
        issue: TimingIssue,
    ) -> None:
        self.signal_group = signal_group
        self.state = state
        self.color = color
        self.at_unix_s = at_unix_s
        self.message_unix_s = message_unix_s
        self.message_time_from = message_time_from
        self.min_end_unix_s = min_end_unix_s
        self.max_end_unix_s = max_end_unix_s
        self.likely_end_unix_s = likely_end_unix_s
        self.confidence = confidence
        self.next_green_start_unix_s = next_green_start_unix_s
        self.next_green_end_unix_s = next_green_end_unix_s
        self.issue = issue


def _movement_timing_core(
    intersection: IntersectionState,
    signal_group: int,
    at: float,
    receive: float,
    msg: float | None,
    edition: J2735Edition,
    tol: float,
) -> _Timing | None:
    """:func:`_movement_timing` as a :class:`_Timing` (the application layer's 10 Hz path;
    :func:`_movement_timing` wraps it into the public result)."""
    movement = intersection.movement(signal_group)
    if movement is None:
        return None
    source = "message" if msg is not None else "receive"
    msg_unix = receive if msg is None else msg
    base = _MarkBase(msg_unix, edition, tol)
    current = movement.current
    color = signal_color(current.state)
    issue = intersection_status_issue(intersection.status)
    try:
        mn, mx, likely = _event_end(current, base)
        green_start, green_end = _next_green(movement.events, current, color, mn, base)
    except ValueError:  # InvalidInputError: a mark not valid in this edition
        mn = mx = likely = green_start = green_end = None
        issue = TimingIssue.INVALID_TIME_MARK if issue is TimingIssue.NONE else issue
    if issue is TimingIssue.NONE:
        issue = _own_issue(current, color, mn, mx, likely, at)
    return _Timing(
        signal_group,
        current.state,
        color,
        at,
        msg_unix,
        source,
        mn,
        mx,
        likely,
        None if current.timing is None else current.timing.confidence,
        green_start,
        green_end,
        issue,
    )


def _own_issue(
    current: MovementEvent,
    color: SignalColor,
    mn: float | None,
    mx: float | None,
    likely: float | None,
    at: float,
) -> TimingIssue:
    if not color.is_timed:
        return TimingIssue.NOT_TIMED
    if current.timing is None:
        return TimingIssue.NO_TIMING
    if mn is None:
        return TimingIssue.END_TIME_UNKNOWN
    if mn == math.inf:
        return TimingIssue.END_TIME_INDEFINITE
    if mn < at:
        return TimingIssue.END_TIME_PASSED
    if mx is not None and mx < mn:
        return TimingIssue.MAX_BEFORE_MIN
    if likely is not None and (likely < mn or (mx is not None and likely > mx)):
        return TimingIssue.LIKELY_OUTSIDE_RANGE
    if color is SignalColor.YELLOW and mx is not None and mx != mn:
        return TimingIssue.YELLOW_MIN_MAX_DIFFER
    return TimingIssue.NONE


def _next_green(
    events: tuple[MovementEvent, ...],
    current: MovementEvent,
    color: SignalColor,
    current_min_end: float | None,
    base: _MarkBase,
) -> tuple[float | None, float | None]:
    """(start, end) of the next green after the current event, absolute; None if unknown
    (for a current green: the following green, where later events predict one).
    ``current_min_end`` is the current event's minEndTime, already decoded."""
    previous_end = current_min_end
    if color is SignalColor.GREEN:
        # The following green: the first predicted green after a predicted non-green.
        after_green = False
        for event in events[1:]:
            mn = _later_min_end(event, base)
            if signal_color(event.state) is not SignalColor.GREEN:
                after_green = True
            elif after_green:
                start = previous_end
                if event.timing is not None and event.timing.start_ds is not None:
                    start = _abs_time(event.timing.start_ds, base)
                return (start, mn)
            previous_end = mn
        return (None, None)
    for event in events[1:]:
        mn = _later_min_end(event, base)
        if signal_color(event.state) is SignalColor.GREEN:
            start = previous_end
            if event.timing is not None and event.timing.start_ds is not None:
                start = _abs_time(event.timing.start_ds, base)
            return (start, mn)
        previous_end = mn
    if color is SignalColor.RED:
        return (previous_end if len(events) == 1 else None, None)
    if current.timing is not None and current.timing.next_ds is not None:
        return (_abs_time(current.timing.next_ds, base), None)
    return (None, None)


@final
class TimingMemory(NamedTuple):
    """What the consistency check remembers of a movement's previous message."""

    state: MovementPhaseState
    message_unix_s: float
    min_end_unix_s: float | None
    max_end_unix_s: float | None


def check_timing_consistency(
    previous: TimingMemory | None,
    timing: MovementTiming,
    *,
    slack_s: float = DEFAULT_MONOTONIC_SLACK_S,
) -> TimingIssue:
    """Compare a movement's timing with the previous message's.

    Across phases: a different MovementPhaseState in a message whose time lies more than
    ``slack_s`` before the previous message's minEndTime is a phase that ended before the
    previous message said it could (``PHASE_CHANGED_BEFORE_MIN_END``).

    Within one phase (same MovementPhaseState, and the previous phase not yet due to have
    ended), minEndTime must never move earlier and maxEndTime never later, each by more
    than ``slack_s`` (default 0.1 s: one tenth of jitter in the RSU's rounding).

    "Due to have ended": the previous message's latest end (maxEndTime where it is sent
    and finite, else minEndTime) lies more than ``slack_s`` before this message's time.
    The same state then belongs to a later phase (messages were missed in between), and
    nothing is compared; a phase that really outlived its maxEndTime cannot be told from
    that, and its own end times are checked against the fix as usual.

    Returns
    -------
    TimingIssue
        ``PHASE_CHANGED_BEFORE_MIN_END``, ``MIN_END_MOVED_EARLIER``,
        ``MAX_END_MOVED_LATER``, or ``NONE``.
    """
    slack = check_range("slack_s", slack_s, 0.0, 60.0)
    return _consistency_issue(
        previous,
        timing.state,
        timing.message_unix_s,
        timing.min_end_unix_s,
        timing.max_end_unix_s,
        slack,
    )


def _consistency_issue(
    previous: TimingMemory | None,
    state: MovementPhaseState,
    message_unix_s: float,
    min_end_unix_s: float | None,
    max_end_unix_s: float | None,
    slack: float,
) -> TimingIssue:
    """:func:`check_timing_consistency` on a timing's state and end times (slack valid).

    Examples
    --------
    A red that promised to last until ``t + 20`` s, then green 0.1 s later:

    >>> from glosa_core.signal import MovementPhaseState as S
    >>> red = TimingMemory(state=S.STOP_AND_REMAIN, message_unix_s=0.0,
    ...                    min_end_unix_s=20.0, max_end_unix_s=20.0)
    >>> _consistency_issue(red, S.PROTECTED_MOVEMENT_ALLOWED, 0.1, 30.0, 30.0, 0.1).value
    'phase-changed-before-min-end'
    """
    if previous is None:
        return TimingIssue.NONE
    if previous.state is not state:
        # A change of phase is consistent only once the previous minEndTime is reached.
        if previous.min_end_unix_s is not None and message_unix_s < previous.min_end_unix_s - slack:
            return TimingIssue.PHASE_CHANGED_BEFORE_MIN_END
        return TimingIssue.NONE
    latest = previous.max_end_unix_s
    if latest is None or not math.isfinite(latest):
        latest = previous.min_end_unix_s
    if latest is not None and latest < message_unix_s - slack:
        return TimingIssue.NONE  # the previous phase is over: this is a later one
    if (
        previous.min_end_unix_s is not None
        and min_end_unix_s is not None
        and min_end_unix_s < previous.min_end_unix_s - slack
    ):
        return TimingIssue.MIN_END_MOVED_EARLIER
    if (
        previous.max_end_unix_s is not None
        and max_end_unix_s is not None
        and math.isfinite(previous.max_end_unix_s)
        and max_end_unix_s > previous.max_end_unix_s + slack
    ):
        return TimingIssue.MAX_END_MOVED_LATER
    return TimingIssue.NONE
