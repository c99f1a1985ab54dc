"""The per-approach summary of an analysis: counters that add exactly across partitions.

An *approach* is the matched ingress lane of an intersection: ``(intersection_id,
lane_id)`` of a replay row (``None`` for fixes without one, e.g. ``no-map``,
``no-lane``). Every statistic is an integer count, so partitions merge exactly and the
summary does not depend on how the fixes were partitioned; the time-to-green error is
kept as a count per whole millisecond.

Time-to-green prediction error: a fix with ``time_to_green_s`` predicts the green at
``time_unix_s + time_to_green_s``; the *actual* green is the first change of that
intersection's signal group into green seen in the SPaT stream after the fix
(:func:`green_changes`: the message time of the first SPaT that shows green, the SPaT
before it not green and at most :data:`MAX_CHANGE_GAP_S` older). Error = predicted -
actual (positive: predicted too late). Fixes whose green is not in the log are counted
in ``ttg_without_actual``.
"""

from __future__ import annotations

import bisect
import csv
from array import array
from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from typing import Final, TextIO

from glosa_core.app import Reason
from glosa_core.errors import GlosaError
from glosa_core.glosa import ApproachState
from glosa_core.logs import LogRecord
from glosa_core.replay_log import ReplayRecord
from glosa_core.signal import MovementPhaseState, SignalColor, signal_color
from glosa_core.sim.output import Row
from glosa_core.spat import Spat
from glosa_core.timemark import message_time_unix

__all__ = [
    "MAX_CHANGE_GAP_S",
    "TRUST_REASONS",
    "ApproachKey",
    "ApproachStats",
    "GreenChanges",
    "GreenTracker",
    "SummaryAccumulator",
    "green_changes",
    "summary_rows",
    "write_summary_csv",
]

MAX_CHANGE_GAP_S: Final = 1.0  # a green onset counts only if the SPaT before is this recent
TRUST_REASONS: Final[tuple[Reason, ...]] = (
    Reason.SPAT_NOT_RECEIVED_YET,
    Reason.NO_SPAT_FOR_INTERSECTION,
    Reason.SPAT_STALE,
    Reason.SPAT_TIME_INVALID,
    Reason.SPAT_CONFLICT,
    Reason.SPAT_FROM_FUTURE,
    Reason.SPAT_OUT_OF_ORDER,
    Reason.SPAT_INVALID,
    Reason.SIGNAL_GROUP_ABSENT,
    Reason.NO_TIMING,
    Reason.INVALID_TIME_MARK,
    Reason.END_TIME_UNKNOWN,
    Reason.END_TIME_INDEFINITE,
    Reason.END_TIME_PASSED,
    Reason.MIN_END_MOVED_EARLIER,
    Reason.MAX_END_MOVED_LATER,
    Reason.PHASE_CHANGED_BEFORE_MIN_END,
    Reason.UNTRUSTED_AFTER_CONTRADICTION,
    Reason.MAX_BEFORE_MIN,
    Reason.LIKELY_OUTSIDE_RANGE,
    Reason.YELLOW_MIN_MAX_DIFFER,
    Reason.SIGNAL_NOT_NORMAL,
    Reason.TIMING_OVERRIDDEN,
)
_TRUST: Final = frozenset(r.value for r in TRUST_REASONS)
# The states signal_color calls green (a decoded movement's state is one of its members).
_GREEN_STATES: Final = frozenset(
    s for s in MovementPhaseState if signal_color(s) is SignalColor.GREEN
)
_NO_ADVICE: Final = int(ApproachState.NO_RECOMMENDATION)
_SPEED_ADVICE: Final = int(ApproachState.SPEED_ADVISORY)

ApproachKey = tuple[int | None, int | None]  # (intersection_id, lane_id)
GreenChanges = dict[tuple[int, int], list[float]]  # (intersection_id, signal_group) -> times


def _spat_time(intersection_moy: int | None, stamp: int | None, receive: float) -> float:
    try:
        t = message_time_unix(moy=intersection_moy, timestamp_ms=stamp, receive_unix_s=receive)
    except GlosaError:
        t = None
    return receive if t is None else t


class GreenTracker:
    """Collects the green onsets of every signal group from SPaT records fed in time order
    (see :func:`green_changes`)."""

    __slots__ = ("_aliases", "_last", "_on_onset", "changes")

    def __init__(
        self,
        aliases: Mapping[int, int],
        on_onset: Callable[[tuple[int, int], float], None] | None = None,
    ) -> None:
        self._aliases = dict(aliases)
        self._last: dict[tuple[int, int], tuple[float, bool]] = {}
        self._on_onset = on_onset
        self.changes: GreenChanges = {}

    def add(self, record: ReplayRecord) -> None:
        """Look at one record (anything but a SPaT is ignored)."""
        if not isinstance(record, LogRecord):
            return
        message = record.message
        if not isinstance(message, Spat):
            return
        last = self._last
        for s in message.intersections:
            t = _spat_time(s.moy, s.timestamp_ms, record.receive_unix_s)
            iid = self._aliases.get(s.id.id, s.id.id)
            for m in s.states:
                key = (iid, m.signal_group)
                green = m.current.state in _GREEN_STATES
                held = last.get(key)
                if held is not None and t < held[0]:
                    continue  # older than one already seen: late or reordered
                if held is not None and green and not held[1] and t - held[0] <= MAX_CHANGE_GAP_S:
                    onset = round(t, 3)
                    self.changes.setdefault(key, []).append(onset)
                    if self._on_onset is not None:
                        self._on_onset(key, onset)
                last[key] = (t, green)

    def tap(self, records: Iterable[ReplayRecord]) -> Iterator[ReplayRecord]:
        """The records, looked at as they pass."""
        for record in records:
            self.add(record)
            yield record


def green_changes(records: Iterable[LogRecord], aliases: Mapping[int, int]) -> GreenChanges:
    """The green onsets each signal group shows in a SPaT stream (records in time order).

    SPaTs older than the last one seen for a signal group (late, reordered) are ignored.
    Keys use the MAP's intersection id (``aliases`` applied), regions are ignored.
    """
    tracker = GreenTracker(aliases)
    for record in records:
        tracker.add(record)
    return tracker.changes


@dataclass(slots=True)
class ApproachStats:
    """The counters of one approach."""

    fixes: int = 0
    by_reason: dict[str, int] = field(default_factory=dict)
    warning_fixes: int = 0
    warning_onsets: int = 0  # a vehicle's warning going on (off or first fix before)
    advice_fixes: int = 0  # approach state 1, 2 or 3 (not No Recommendation)
    speed_advice_fixes: int = 0  # approach state 3 (Speed Advisory)
    ttg_error_ms: dict[int, int] = field(default_factory=dict)  # error (ms) -> fixes
    ttg_without_actual: int = 0

    def merge(self, other: ApproachStats) -> None:
        """Add ``other``'s counts."""
        self.fixes += other.fixes
        self.warning_fixes += other.warning_fixes
        self.warning_onsets += other.warning_onsets
        self.advice_fixes += other.advice_fixes
        self.speed_advice_fixes += other.speed_advice_fixes
        self.ttg_without_actual += other.ttg_without_actual
        for k, n in other.by_reason.items():
            self.by_reason[k] = self.by_reason.get(k, 0) + n
        for e, n in other.ttg_error_ms.items():
            self.ttg_error_ms[e] = self.ttg_error_ms.get(e, 0) + n

    def ttg_error(self) -> dict[str, float | int | None]:
        """Count, mean, median, 95th percentile of |error| and max |error| (s)."""
        n = sum(self.ttg_error_ms.values())
        if n == 0:
            return {"n": 0, "mean_s": None, "median_s": None, "p95_abs_s": None, "max_abs_s": None}
        ordered = sorted(self.ttg_error_ms.items())
        total = sum(e * c for e, c in ordered)
        abs_counts: dict[int, int] = {}
        for e, c in ordered:
            abs_counts[abs(e)] = abs_counts.get(abs(e), 0) + c
        return {
            "n": n,
            "mean_s": round(total / n / 1000.0, 3),
            "median_s": _quantile(ordered, n, 0.5) / 1000.0,
            "p95_abs_s": _quantile(sorted(abs_counts.items()), n, 0.95) / 1000.0,
            "max_abs_s": max(abs_counts) / 1000.0,
        }


def _quantile(counts: list[tuple[int, int]], n: int, q: float) -> int:
    """The lower q-quantile of a sorted (value, count) list of n values."""
    rank = max(1, -(-int(q * n * 1000) // 1000))  # ceil(q * n), at least 1
    seen = 0
    for value, c in counts:
        seen += c
        if seen >= rank:
            return value
    return counts[-1][0]


class _Waiting:
    """The fixes of one approach waiting for one signal group's next green onset: their
    times and predicted greens as two arrays of doubles (16 bytes a fix; a tuple of two
    floats per fix was about 110)."""

    __slots__ = ("predicted", "stats", "times")

    def __init__(self, stats: ApproachStats) -> None:
        self.stats = stats
        self.times = array("d")
        self.predicted = array("d")


@dataclass(slots=True)
class SummaryAccumulator:
    """Per-approach counters fed with replay rows (one vehicle's rows in time order).

    The green onsets are either given (``changes``) or collected while the records
    stream past (:meth:`watch`, before the replay): a fix whose green has not been seen
    yet waits (``_pending``, one cycle's worth per signal group) until the onset arrives
    or :meth:`finish` counts it as ``ttg_without_actual``. Either way a fix is compared
    with the first onset after it in the whole log, since a signal group's onsets arrive
    in increasing order.
    """

    changes: GreenChanges = field(default_factory=dict)
    approaches: dict[ApproachKey, ApproachStats] = field(default_factory=dict)
    _warning: dict[str, bool] = field(default_factory=dict)
    _pending: dict[tuple[int, int], dict[ApproachKey, _Waiting]] = field(default_factory=dict)

    def watch(
        self, records: Iterable[ReplayRecord], aliases: Mapping[int, int]
    ) -> Iterator[ReplayRecord]:
        """The records (in time order), their SPaTs' green onsets collected as they pass."""
        tracker = GreenTracker(aliases, on_onset=self._onset)
        tracker.changes = self.changes
        return tracker.tap(records)

    def _onset(self, key: tuple[int, int], onset: float) -> None:
        waiting = self._pending.get(key)
        if not waiting:
            return
        for approach, w in list(waiting.items()):
            times, predicted = array("d"), array("d")
            for t, p in zip(w.times, w.predicted, strict=True):
                if onset > t:
                    _count_error(w.stats, p, onset)
                else:
                    times.append(t)
                    predicted.append(p)
            if times:
                w.times, w.predicted = times, predicted
            else:
                del waiting[approach]

    def add(self, row: Row) -> None:
        """Count one replay row."""
        iid, lane = row["intersection_id"], row["lane_id"]
        key = (iid if isinstance(iid, int) else None, lane if isinstance(lane, int) else None)
        stats = self.approaches.get(key)
        if stats is None:
            stats = self.approaches[key] = ApproachStats()
        stats.fixes += 1
        reason = str(row["reason"])
        stats.by_reason[reason] = stats.by_reason.get(reason, 0) + 1
        vehicle = str(row["vehicle_id"])
        warning = row["warning"] is True
        if warning:
            stats.warning_fixes += 1
            if not self._warning.get(vehicle, False):
                stats.warning_onsets += 1
        self._warning[vehicle] = warning
        state = row["approach_state"]
        if state != _NO_ADVICE:
            stats.advice_fixes += 1
        if state == _SPEED_ADVICE:
            stats.speed_advice_fixes += 1
        ttg, group, t = row["time_to_green_s"], row["signal_group"], row["time_unix_s"]
        if isinstance(ttg, float) and isinstance(group, int) and isinstance(t, float):
            green_key = (key[0] if key[0] is not None else -1, group)
            onsets = self.changes.get(green_key, [])
            i = bisect.bisect_right(onsets, t)
            if i < len(onsets):
                _count_error(stats, t + ttg, onsets[i])
            else:
                by_approach = self._pending.setdefault(green_key, {})
                w = by_approach.get(key)
                if w is None:
                    w = by_approach[key] = _Waiting(stats)
                w.times.append(t)
                w.predicted.append(t + ttg)

    def tap(self, rows: Iterable[Row]) -> Iterator[Row]:
        """The rows, counted as they pass."""
        for row in rows:
            self.add(row)
            yield row

    def finish(self) -> None:
        """Count the fixes still waiting for a green as ``ttg_without_actual``."""
        for waiting in self._pending.values():
            for w in waiting.values():
                w.stats.ttg_without_actual += len(w.times)
        self._pending.clear()

    def merge(self, other: SummaryAccumulator) -> None:
        """Add another partition's counters (its vehicles are disjoint from this one's)."""
        for key, stats in other.approaches.items():
            mine = self.approaches.get(key)
            if mine is None:
                mine = self.approaches[key] = ApproachStats()
            mine.merge(stats)


def _count_error(stats: ApproachStats, predicted: float, onset: float) -> None:
    error_ms = round((predicted - onset) * 1000.0)
    stats.ttg_error_ms[error_ms] = stats.ttg_error_ms.get(error_ms, 0) + 1


def _sort_key(key: ApproachKey) -> tuple[int, int]:
    return (-1 if key[0] is None else key[0], -1 if key[1] is None else key[1])


def summary_rows(approaches: Mapping[ApproachKey, ApproachStats]) -> list[dict[str, object]]:
    """One JSON-ready dict per approach, sorted by intersection then lane (None first)."""
    out: list[dict[str, object]] = []
    for key in sorted(approaches, key=_sort_key):
        s = approaches[key]
        n = s.fixes
        out.append(
            {
                "intersection_id": key[0],
                "lane_id": key[1],
                "fixes": n,
                "reason_share": {r: round(c / n, 6) for r, c in sorted(s.by_reason.items())},
                "warning_fixes": s.warning_fixes,
                "warning_onsets": s.warning_onsets,
                "warning_share": round(s.warning_fixes / n, 6),
                "advice_share": round(s.advice_fixes / n, 6),
                "speed_advice_share": round(s.speed_advice_fixes / n, 6),
                "spat_trust_problems": {
                    r: c for r, c in sorted(s.by_reason.items()) if r in _TRUST
                },
                "ttg_error": s.ttg_error(),
                "ttg_without_actual": s.ttg_without_actual,
            }
        )
    return out


def write_summary_csv(rows: Iterable[Mapping[str, object]], out: TextIO) -> None:
    """The per-approach rows flattened: ``share_<reason>``, ``trust_<reason>``,
    ``ttg_<stat>`` columns for every reason and statistic (empty where none)."""
    reasons = [r.value for r in Reason]
    trust = [r.value for r in TRUST_REASONS]
    stats = ["n", "mean_s", "median_s", "p95_abs_s", "max_abs_s"]
    head = ["intersection_id", "lane_id", "fixes", "warning_fixes", "warning_onsets"]
    head += ["warning_share", "advice_share", "speed_advice_share", "ttg_without_actual"]
    names = head + [f"ttg_{s}" for s in stats]
    names += [f"share_{r}" for r in reasons] + [f"trust_{r}" for r in trust]
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(names)
    for row in rows:
        share = row["reason_share"]
        problems = row["spat_trust_problems"]
        ttg = row["ttg_error"]
        assert isinstance(share, dict)
        assert isinstance(problems, dict)
        assert isinstance(ttg, dict)
        values: list[object] = [row[h] for h in head]
        values += [ttg[s] for s in stats]
        values += [share.get(r, 0.0) for r in reasons] + [problems.get(r, 0) for r in trust]
        writer.writerow(["" if v is None else v for v in values])
