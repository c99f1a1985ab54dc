"""A fixed-time signal controller and the SPaT its roadside unit sends (simulation).

One signal group cycles green, yellow, red. The roadside unit stamps each SPaT from the
simulated UTC clock (``moy``, minute of the year, and ``timeStamp``, milliseconds in the
minute) and encodes the end of the current phase as a TimeMark with
:func:`~glosa_core.timemark.encode_time_mark`; for fixed-time operation minEndTime equals
maxEndTime (the end is certain). The OBU then decodes all of it through the library's
timing path, exactly as it would a real message.
"""

from __future__ import annotations

import calendar
import datetime as dt
import math
from dataclasses import dataclass
from typing import Final, final

from glosa_core._check import check_finite, check_int, check_positive
from glosa_core.edition import DEFAULT_EDITION, J2735Edition
from glosa_core.errors import InvalidInputError
from glosa_core.mapdata import IntersectionReferenceId
from glosa_core.signal import MovementPhaseState, SignalColor
from glosa_core.spat import (
    IntersectionState,
    IntersectionStatus,
    MovementEvent,
    MovementState,
    Spat,
    TimeChangeDetails,
)
from glosa_core.timemark import encode_time_mark, seconds_of_hour

__all__ = ["FixedTimeController", "Phase", "spat_clock_fields"]

_STATE_OF: Final = {
    SignalColor.GREEN: MovementPhaseState.PROTECTED_MOVEMENT_ALLOWED,
    SignalColor.YELLOW: MovementPhaseState.PROTECTED_CLEARANCE,
    SignalColor.RED: MovementPhaseState.STOP_AND_REMAIN,
}


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class Phase:
    """The phase a movement shows at some instant: colour, J2735 state, start and end
    (UNIX s)."""

    color: SignalColor
    state: MovementPhaseState
    start_unix_s: float
    end_unix_s: float


def spat_clock_fields(unix_s: float) -> tuple[int, int]:
    """(moy, timeStamp) of a UNIX time: minute of the UTC year and milliseconds in the
    minute, as a roadside unit stamps a SPaT.

    >>> spat_clock_fields(1733852075.176)  # 2024-12-10T17:34:35.176Z: day 344, 17:34
    (496414, 35176)
    """
    t = check_finite("unix_s", unix_s)
    ms_total = math.floor(t * 1000.0 + 0.5)
    whole_s, ms = divmod(ms_total, 1000)
    moment = dt.datetime.fromtimestamp(whole_s, dt.UTC)
    year_start = calendar.timegm((moment.year, 1, 1, 0, 0, 0))
    moy = (whole_s - year_start) // 60
    return int(moy), int((whole_s % 60) * 1000 + ms)


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class FixedTimeController:
    """A fixed-time controller for one signal group: green, yellow, red, repeating.

    A green starts at every UNIX time ``t`` with ``(t - offset_s) mod cycle == 0``
    (``cycle = green_s + yellow_s + red_s``).

    Examples
    --------
    >>> c = FixedTimeController(green_s=20.0, yellow_s=3.0, red_s=17.0, offset_s=0.0,
    ...                         intersection_id=1001, signal_group=2)
    >>> p = c.phase_at(1_000_000_021.0)  # 1e9 is a multiple of the 40 s cycle
    >>> p.color, p.end_unix_s - 1_000_000_021.0
    (<SignalColor.YELLOW: 'yellow'>, 2.0)
    """

    green_s: float
    yellow_s: float
    red_s: float
    offset_s: float
    intersection_id: int
    signal_group: int
    region: int | None = None
    revision: int = 1

    def __post_init__(self) -> None:
        check_positive("green_s", self.green_s)
        check_positive("yellow_s", self.yellow_s)
        check_positive("red_s", self.red_s)
        check_finite("offset_s", self.offset_s)
        check_int("intersection_id", self.intersection_id, 0, 65535)
        check_int("signal_group", self.signal_group, 1, 255)
        check_int("revision", self.revision, 0, 127)

    @property
    def cycle_s(self) -> float:
        """Cycle length, s."""
        return self.green_s + self.yellow_s + self.red_s

    @classmethod
    def starting_in(
        cls,
        color: SignalColor,
        remaining_s: float,
        *,
        at_unix_s: float,
        green_s: float,
        yellow_s: float,
        red_s: float,
        intersection_id: int,
        signal_group: int,
    ) -> FixedTimeController:
        """The controller that shows ``color`` with ``remaining_s`` left at ``at_unix_s``."""
        ends = {
            SignalColor.GREEN: green_s,
            SignalColor.YELLOW: green_s + yellow_s,
            SignalColor.RED: green_s + yellow_s + red_s,
        }
        if color not in ends:
            raise InvalidInputError("color", "green, yellow or red", color)
        offset = at_unix_s + remaining_s - ends[color]
        return cls(
            green_s=green_s,
            yellow_s=yellow_s,
            red_s=red_s,
            offset_s=offset,
            intersection_id=intersection_id,
            signal_group=signal_group,
        )

    def phase_at(self, unix_s: float) -> Phase:
        """The phase shown at ``unix_s``."""
        t = check_finite("unix_s", unix_s)
        cycle = self.cycle_s
        k = math.floor((t - self.offset_s) / cycle)
        start = self.offset_s + k * cycle
        bounds = (
            (SignalColor.GREEN, start, start + self.green_s),
            (SignalColor.YELLOW, start + self.green_s, start + self.green_s + self.yellow_s),
            (SignalColor.RED, start + self.green_s + self.yellow_s, start + cycle),
        )
        for color, lo, hi in bounds:
            if t < hi:
                return Phase(color=color, state=_STATE_OF[color], start_unix_s=lo, end_unix_s=hi)
        color, lo, hi = bounds[-1]  # t == start + cycle after rounding
        return Phase(color=color, state=_STATE_OF[color], start_unix_s=lo, end_unix_s=hi)

    def spat_at(self, unix_s: float, *, edition: J2735Edition = DEFAULT_EDITION) -> Spat:
        """The SPaT the roadside unit sends at ``unix_s`` (its own clock).

        The current MovementEvent carries startTime, minEndTime and maxEndTime (equal);
        the next phase follows as a second event with its own start and end, as many
        roadside units send.

        >>> c = FixedTimeController(green_s=20.0, yellow_s=3.0, red_s=17.0, offset_s=0.0,
        ...                         intersection_id=1001, signal_group=2)
        >>> ist = c.spat_at(1_000_000_021.0).intersections[0]  # 2001-09-09T01:47:01Z, yellow
        >>> ev = ist.states[0].current
        >>> ev.state.name, ev.timing.min_end_ds, ev.timing.max_end_ds, ist.timestamp_ms
        ('PROTECTED_CLEARANCE', 28230, 28230, 1000)
        """
        t = check_finite("unix_s", unix_s)
        moy, stamp_ms = spat_clock_fields(t)
        stamped = math.floor(t * 1000.0 + 0.5) / 1000.0  # the instant the stamp names
        now_s = seconds_of_hour(stamped)
        phase = self.phase_at(t)
        after = self.phase_at(phase.end_unix_s + 1e-6)
        events = tuple(
            MovementEvent(
                state=p.state,
                timing=TimeChangeDetails(
                    start_ds=encode_time_mark(p.start_unix_s - stamped, now_s, edition=edition),
                    min_end_ds=encode_time_mark(p.end_unix_s - stamped, now_s, edition=edition),
                    max_end_ds=encode_time_mark(p.end_unix_s - stamped, now_s, edition=edition),
                ),
            )
            for p in (phase, after)
        )
        status = IntersectionStatus(IntersectionStatus.FIXED_TIME_OPERATION)
        state = IntersectionState(
            id=IntersectionReferenceId(id=self.intersection_id, region=self.region),
            revision=self.revision,
            status=status,
            moy=moy,
            timestamp_ms=stamp_ms,
            states=(MovementState(signal_group=self.signal_group, events=events),),
        )
        return Spat(intersections=(state,))
