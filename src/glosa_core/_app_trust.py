"""Which SPaT the application layer uses, and whether it trusts it.

The newest held IntersectionState of the intersection by message time (``_find_spat``,
on the message times ``ReceivedSpat`` computes once, ``_app_model._message_time``;
``_timing_message_time``), then the trust checks on its movement: the
monotonic checks against the last trusted message, the distrust after a contradiction
(``_check_timing``, ``_distrust``, ``_latest_end``), an out-of-order state
(``_out_of_order``) and held states that contradict the newest (``_held_conflict``).
Each outcome is a :class:`~glosa_core.app.Reason`, never an exception.
``docs/application.md``: "Trust across phases", "MAP and SPaT revisions" (SPaT order) and
"Time base".
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Final

from glosa_core._app_model import AppConfig, Reason, ReceivedSpat, _Work
from glosa_core.spat import IntersectionState
from glosa_core.timemark import DSECOND_UNAVAILABLE, message_time_unix
from glosa_core.timing import (
    TimingIssue,
    TimingMemory,
    _consistency_issue,
    _movement_timing_core,
    _Timing,
)

_FROM_ISSUE: Final[dict[TimingIssue, Reason]] = {
    issue: Reason(issue.value) for issue in TimingIssue if issue is not TimingIssue.NONE
}
# The issues that say two messages of the movement cannot both be true: each starts a
# period of distrust ("Trust across phases" in docs/application.md).
_CONTRADICTIONS: Final = frozenset(
    {
        TimingIssue.MIN_END_MOVED_EARLIER,
        TimingIssue.MAX_END_MOVED_LATER,
        TimingIssue.PHASE_CHANGED_BEFORE_MIN_END,
    }
)
# An older held message is compared with the newest only where its own timing was sound
# (its end may have passed since).
_COMPARABLE: Final = frozenset({TimingIssue.NONE, TimingIssue.END_TIME_PASSED})


def _find_spat(
    key: tuple[int | None, int], spats: Sequence[ReceivedSpat]
) -> tuple[IntersectionState, float, float, ReceivedSpat] | None:
    """The newest IntersectionState for the intersection: (state, receive, message time,
    the message it came in)."""
    region, ident = key
    best: tuple[IntersectionState, float, float, ReceivedSpat] | None = None
    for received in spats:
        for ist, t in received._by_id.get(ident, ()):  # t: _message_time(ist, received)
            if region is not None and ist.id.region is not None and ist.id.region != region:
                continue
            if best is None or t > best[2]:
                best = (ist, received.receive_unix_s, t, received)
    return best


def _timing_message_time(ist: IntersectionState, received: ReceivedSpat, t: float) -> float | None:
    """The message time movement_timing resolves the marks against: from the
    IntersectionState's own moy (not the SPaT's). Where that is the moy ``_find_spat``
    used, it is the time ``t`` already computed (``None`` if it came from the receive
    time); else it is computed here, exactly as movement_timing would."""
    if ist.moy is not None or received.spat.moy is None:
        return None if ist.timestamp_ms is None or ist.timestamp_ms == DSECOND_UNAVAILABLE else t
    return message_time_unix(
        moy=None, timestamp_ms=ist.timestamp_ms, receive_unix_s=received.receive_unix_s
    )


def _check_timing(
    timing: _Timing | None,
    group: int,
    message_t: float,
    w: _Work,
    config: AppConfig,
    conflict: float | None,
) -> Reason:
    """The trust checks on a decoded movement; updates the consistency memory and the
    distrust after a contradiction (``docs/application.md``, "Trust across phases").

    ``conflict`` is :func:`_held_conflict`'s result: ``None``, or the latest end time the
    conflicting held message promised."""
    if timing is None:
        w.timing_memory = None
        return Reason.SIGNAL_GROUP_ABSENT
    same_group = w.signal_group == group
    memory = w.timing_memory if same_group else None
    slack = config.monotonic_slack_s
    # The distrust is the source's (docs/application.md, "Trust across phases"): it holds
    # for every movement of the intersection, not only the one that contradicted itself.
    until = w.untrusted_until_unix_s
    if until is not None:
        if message_t < until - slack:
            # Still untrusted: every promise made meanwhile must expire too.
            w.untrusted_until_unix_s = _latest_end(until, timing)
            if conflict is not None:
                w.untrusted_until_unix_s = max(w.untrusted_until_unix_s, conflict)
                return Reason.SPAT_CONFLICT
            if timing.issue is not TimingIssue.NONE:
                return _FROM_ISSUE[timing.issue]
            return Reason.UNTRUSTED_AFTER_CONTRADICTION
        w.untrusted_until_unix_s = None  # every promise has expired: start afresh
        memory = None
    issue = timing.issue
    if conflict is not None:
        _distrust(w, group, max(conflict, _latest_end(-math.inf, timing)), memory)
        return Reason.SPAT_CONFLICT
    if issue is TimingIssue.NONE:
        issue = _consistency_issue(  # check_timing_consistency (slack validated)
            memory,
            timing.state,
            timing.message_unix_s,
            timing.min_end_unix_s,
            timing.max_end_unix_s,
            slack,
        )
        # (NONE first: a plain Enum hashes in Python, and NONE is the common case.)
        if issue is not TimingIssue.NONE and issue in _CONTRADICTIONS:
            _distrust(w, group, _latest_end(-math.inf, timing), memory)
            return _FROM_ISSUE[issue]
    if issue is not TimingIssue.NONE:
        # The memory keeps the last trusted promise: an untrusted message never becomes
        # the reference.
        return _FROM_ISSUE[issue]
    w.signal_group = group
    w.timing_memory = TimingMemory(
        state=timing.state,
        message_unix_s=message_t,
        min_end_unix_s=timing.min_end_unix_s,
        max_end_unix_s=timing.max_end_unix_s,
    )
    return Reason.OK


def _out_of_order(
    ist: IntersectionState,
    received: ReceivedSpat,
    message_t: float,
    group: int,
    now: float,
    w: _Work,
    config: AppConfig,
) -> Reason:
    """A state older than one already used is never used; but where the movement's last
    trusted message breaks a promise this older one made (another source, say), the two
    contradict each other: ``spat-conflict``, and the movement is untrusted as after any
    contradiction. Otherwise ``spat-out-of-order``."""
    same_group = w.signal_group == group
    memory = w.timing_memory if same_group else None
    until = w.untrusted_until_unix_s  # the source's distrust, whatever the movement
    older = _movement_timing_core(
        ist,
        group,
        float(now),
        float(received.receive_unix_s),
        _timing_message_time(ist, received, message_t),
        config.edition,
        float(config.past_tolerance_s),
    )
    if older is None:
        return Reason.SPAT_OUT_OF_ORDER
    if until is not None:
        w.untrusted_until_unix_s = _latest_end(until, older)  # its promises must expire too
        return Reason.SPAT_OUT_OF_ORDER
    if older.issue not in _COMPARABLE:
        return Reason.SPAT_OUT_OF_ORDER
    if memory is None:
        # Nothing trusted to compare with: the older state's promise becomes the reference
        # that later states are checked against (it is never displayed), so a second
        # source's opposite state cannot slip in behind it.
        if older.issue is TimingIssue.NONE:
            w.signal_group = group
            w.timing_memory = TimingMemory(
                state=older.state,
                message_unix_s=older.message_unix_s,
                min_end_unix_s=older.min_end_unix_s,
                max_end_unix_s=older.max_end_unix_s,
            )
        return Reason.SPAT_OUT_OF_ORDER
    previous = TimingMemory(
        state=older.state,
        message_unix_s=older.message_unix_s,
        min_end_unix_s=older.min_end_unix_s,
        max_end_unix_s=older.max_end_unix_s,
    )
    issue = _consistency_issue(
        previous,
        memory.state,
        memory.message_unix_s,
        memory.min_end_unix_s,
        memory.max_end_unix_s,
        config.monotonic_slack_s,
    )
    if issue is TimingIssue.NONE:
        return Reason.SPAT_OUT_OF_ORDER
    _distrust(w, group, _latest_end(-math.inf, older), memory)
    return Reason.SPAT_CONFLICT


def _latest_end(until: float, timing: _Timing) -> float:
    """The later of ``until`` and the timing's finite minEndTime and maxEndTime: when
    every promise of the message has expired."""
    for end in (timing.min_end_unix_s, timing.max_end_unix_s):
        if end is not None and math.isfinite(end) and end > until:
            until = end
    return until


def _distrust(w: _Work, group: int, until: float, memory: TimingMemory | None) -> None:
    """A contradiction: the movement is untrusted until ``until`` and every promise of the
    last trusted message (``memory``) has expired; the memory is dropped."""
    if memory is not None:
        for end in (memory.min_end_unix_s, memory.max_end_unix_s):
            if end is not None and math.isfinite(end) and end > until:
                until = end
    w.signal_group = group
    w.timing_memory = None
    w.untrusted_until_unix_s = until
    w.band = None
    w.band_cause = None


def _held_conflict(
    key: tuple[int | None, int],
    chosen: IntersectionState,
    chosen_t: float,
    timing: _Timing | None,
    spats: Sequence[ReceivedSpat],
    config: AppConfig,
) -> float | None:
    """Whether another held IntersectionState of the intersection contradicts the chosen
    (newest) one, whatever the order they are held in: one with the same message time and
    other content, or an older one whose promise for the movement the chosen one's
    ``timing`` breaks (as :func:`~glosa_core.timing.check_timing_consistency` would say,
    had the older one come first). ``None`` if none does; else the latest finite end time
    the other promised (``-inf`` if none). Where one state is held per intersection, this
    costs one identity test."""
    region, ident = key
    for received in spats:
        # The intersection's states in message order, t: _message_time(ist, received).
        for ist, t in received._by_id.get(ident, ()):
            if ist is chosen:
                continue
            if region is not None and ist.id.region is not None and ist.id.region != region:
                continue
            if t > chosen_t:
                continue  # only where the chosen time is invalid (inf): refused already
            if t == chosen_t and ist == chosen:
                continue  # the same message held twice
            older = (
                None
                if timing is None
                else _movement_timing_core(
                    ist,
                    timing.signal_group,
                    timing.at_unix_s,
                    float(received.receive_unix_s),
                    _timing_message_time(ist, received, t),
                    config.edition,
                    float(config.past_tolerance_s),
                )
            )
            latest = -math.inf if older is None else _latest_end(-math.inf, older)
            if t == chosen_t:
                return latest  # one time, two contents
            if timing is None or older is None or older.issue not in _COMPARABLE:
                continue
            previous = TimingMemory(
                state=older.state,
                message_unix_s=older.message_unix_s,
                min_end_unix_s=older.min_end_unix_s,
                max_end_unix_s=older.max_end_unix_s,
            )
            issue = _consistency_issue(
                previous,
                timing.state,
                timing.message_unix_s,
                timing.min_end_unix_s,
                timing.max_end_unix_s,
                config.monotonic_slack_s,
            )
            if issue is not TimingIssue.NONE:
                return latest
    return None
