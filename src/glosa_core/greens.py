"""The greens after the next one: announced by later MovementEvents, or predicted from the
cycle the vehicle has observed.

:func:`~glosa_core.glosa.glosa_advice` tries the greens in order until one gives a band
(``docs/algorithms.md``, rows G15b and G15c), so a vehicle that cannot make the next green
is told the speed for the one after it instead of driving on to stop. This module gives it
the windows:

* :func:`later_green_windows`: every green the SPaT announces after the next one (after
  the following one on a current green), as ``(start, end)`` UNIX times. A later green
  starts at its startTime if sent, else at the end of the event before it, and ends at its
  minEndTime (the earliest it may end).
* :func:`learn_cycle` and :func:`predict_green_windows`: where the SPaT carries only the
  current phase, the cycle is learned from the colour changes the vehicle sees, the way
  the application layer learns the yellow duration ("previously encountered"): the time
  between two green onsets is the cycle, the time from a green onset to its end the green.
  A green is then predicted one, two, three cycles after the last one known. A prediction
  is never certain: the advice for it has its own reason,
  :attr:`~glosa_core.glosa.AdviceReason.BAND_FOR_PREDICTED_GREEN`.

Pure: "now" is an argument; no clock.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Final, final

from glosa_core._check import check_finite, check_int, check_range
from glosa_core.edition import J2735Edition
from glosa_core.errors import InvalidInputError
from glosa_core.signal import SignalColor, signal_color
from glosa_core.spat import IntersectionState, MovementEvent
from glosa_core.timemark import DEFAULT_PAST_TOLERANCE_S
from glosa_core.timing import _abs_time, _later_min_end, _MarkBase

__all__ = [
    "DEFAULT_PREDICTED_GREENS",
    "MAX_CYCLE_S",
    "MIN_CYCLE_S",
    "NO_CYCLE",
    "CycleMemory",
    "later_green_windows",
    "learn_cycle",
    "predict_green_windows",
]

MIN_CYCLE_S: Final = 10.0  # shorter "cycles" are flicker, not a signal plan
MAX_CYCLE_S: Final = 300.0  # longer ones: the vehicle waited through a fault or preemption
DEFAULT_PREDICTED_GREENS: Final = 3  # how many cycles ahead a green is predicted

Window = tuple[float, float]


def later_green_windows(
    intersection: IntersectionState,
    signal_group: int,
    *,
    message_unix_s: float,
    edition: J2735Edition,
    past_tolerance_s: float = DEFAULT_PAST_TOLERANCE_S,
) -> tuple[Window, ...]:
    """The greens the SPaT announces after the next one, as absolute ``(start, end)`` UNIX
    times, in order (``end`` is ``math.inf`` where the event gives no minEndTime).

    The next green (on a current green: the following one) is
    :attr:`~glosa_core.timing.MovementTiming.next_green_start_unix_s`; these come after it.
    Empty where the movement is absent, a mark is not valid in ``edition``, or a start is
    unknown (the greens after an unknown start are not guessed).

    Examples
    --------
    >>> from glosa_core.spat import (IntersectionStatus, MovementEvent, MovementState,
    ...     TimeChangeDetails)
    >>> from glosa_core.mapdata import IntersectionReferenceId
    >>> from glosa_core.signal import MovementPhaseState as S
    >>> ev = lambda s, t: MovementEvent(state=s, timing=TimeChangeDetails(min_end_ds=t))
    >>> m = MovementState(signal_group=1, events=(ev(S.STOP_AND_REMAIN, 100),
    ...     ev(S.PROTECTED_MOVEMENT_ALLOWED, 400), ev(S.PROTECTED_CLEARANCE, 440),
    ...     ev(S.STOP_AND_REMAIN, 800), ev(S.PROTECTED_MOVEMENT_ALLOWED, 1100)))
    >>> ist = IntersectionState(id=IntersectionReferenceId(id=1), revision=1,
    ...     status=IntersectionStatus(0), states=(m,))
    >>> later_green_windows(ist, 1, message_unix_s=1767225600.0,  # the top of an hour
    ...                     edition=J2735Edition.J2735_2016)
    ((1767225680.0, 1767225710.0),)
    """
    check_int("signal_group", signal_group, 0, 255)
    msg = check_finite("message_unix_s", message_unix_s)
    if not isinstance(edition, J2735Edition):
        raise InvalidInputError("edition", "a J2735Edition", edition)
    tol = check_range("past_tolerance_s", past_tolerance_s, 0.0, 3600.0)
    return _later_green_windows(intersection, signal_group, msg, edition, tol)


def _later_green_windows(
    intersection: IntersectionState,
    signal_group: int,
    msg_unix: float,
    edition: J2735Edition,
    tol: float,
) -> tuple[Window, ...]:
    # later_green_windows on checked arguments (the application layer's 10 Hz path).
    movement = intersection.movement(signal_group)
    if movement is None:
        return ()
    events = movement.events
    if _green_onsets(events) < 2:
        return ()  # the first onset is the next green: no later one (no mark decoded)
    base = _MarkBase(msg_unix, edition, tol)
    out: list[Window] = []
    try:
        previous_green = signal_color(events[0].state) is SignalColor.GREEN
        previous_end = _later_min_end(events[0], base)
        onsets = 0
        for event in events[1:]:
            mn = _later_min_end(event, base)
            green = signal_color(event.state) is SignalColor.GREEN
            if green and not previous_green:
                start = previous_end
                if event.timing is not None and event.timing.start_ds is not None:
                    start = _abs_time(event.timing.start_ds, base)
                onsets += 1
                if start is None:
                    break
                if onsets > 1:  # the first onset is the next (or following) green
                    out.append((start, math.inf if mn is None else max(mn, start)))
            previous_green = green
            previous_end = mn
    except ValueError:  # InvalidInputError: a mark not valid in this edition
        return ()
    return tuple(out)


def _green_onsets(events: tuple[MovementEvent, ...]) -> int:
    """How many of the later events start a green (a green after a non-green), by colour
    alone: :func:`_later_green_windows` gives a window only from the second onset on, so
    with fewer it returns ``()`` whatever the marks."""
    onsets = 0
    previous_green = signal_color(events[0].state) is SignalColor.GREEN
    for event in events[1:]:
        green = signal_color(event.state) is SignalColor.GREEN
        if green and not previous_green:
            onsets += 1
        previous_green = green
    return onsets


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class CycleMemory:
    """What :func:`learn_cycle` remembers of one movement (start with ``CycleMemory()``).

    Attributes
    ----------
    color : SignalColor or None
        The colour at the previous fix.
    green_onset_unix_s : float or None
        When the last green was first seen.
    cycle_s : float or None
        The last cycle seen: the time between two green onsets, in
        ``[MIN_CYCLE_S, MAX_CYCLE_S]``.
    green_s : float or None
        The last green seen from its onset to its end.
    """

    color: SignalColor | None = None
    green_onset_unix_s: float | None = None
    cycle_s: float | None = None
    green_s: float | None = None


NO_CYCLE: Final = CycleMemory()
"""Nothing learned yet."""


def learn_cycle(memory: CycleMemory, color: SignalColor, at_unix_s: float) -> CycleMemory:
    """The memory after seeing ``color`` at ``at_unix_s`` (fixes in time order).

    A change to green is an onset: the time since the previous onset is the cycle (kept
    only within ``[MIN_CYCLE_S, MAX_CYCLE_S]``). A change from green to yellow or red ends
    the green: its length is remembered. Dark, flashing and unknown colours forget the
    cycle (the plan is not running).

    Examples
    --------
    >>> G, R = SignalColor.GREEN, SignalColor.RED
    >>> m = CycleMemory()
    >>> for t, c in ((0.0, R), (10.0, G), (40.0, R), (80.0, G)):
    ...     m = learn_cycle(m, c, t)
    >>> m.cycle_s, m.green_s
    (70.0, 30.0)
    """
    if not isinstance(memory, CycleMemory):
        raise InvalidInputError("memory", "a CycleMemory", memory)
    if not isinstance(color, SignalColor):
        raise InvalidInputError("color", "a SignalColor", color)
    return _learn_cycle(memory, color, check_finite("at_unix_s", at_unix_s))


def _learn_cycle(memory: CycleMemory, color: SignalColor, at: float) -> CycleMemory:
    if not color.is_timed:
        return CycleMemory(color=color)
    previous = memory.color
    if previous is None or previous is color or not previous.is_timed:
        if previous is color:
            return memory
        return CycleMemory(
            color=color,
            green_onset_unix_s=None,
            cycle_s=memory.cycle_s,
            green_s=memory.green_s,
        )
    cycle, green = memory.cycle_s, memory.green_s
    onset = memory.green_onset_unix_s
    if color is SignalColor.GREEN:
        if onset is not None and MIN_CYCLE_S <= at - onset <= MAX_CYCLE_S:
            cycle = at - onset
        onset = at
    elif previous is SignalColor.GREEN and onset is not None and at > onset:
        green = at - onset
    return CycleMemory(color=color, green_onset_unix_s=onset, cycle_s=cycle, green_s=green)


def predict_green_windows(
    memory: CycleMemory,
    color: SignalColor,
    at_unix_s: float,
    *,
    min_end_unix_s: float | None,
    last_known_green_start_unix_s: float | None = None,
    count: int = DEFAULT_PREDICTED_GREENS,
) -> tuple[Window, ...]:
    """Greens predicted from the learned cycle, as ``(start, end)`` seconds from
    ``at_unix_s``, after every green the SPaT announces.

    The base is the start of the last green known: ``last_known_green_start_unix_s``
    (announced), else the current green's onset if seen, else, on a current green, its
    end (``min_end_unix_s``) plus the learned non-green time (cycle minus green). The
    predictions are ``base + k * cycle`` for ``k = 1..count`` (or ``k = 0..`` for the
    estimated base), each lasting the learned green, those that start after now.
    Empty until a cycle and a green have been learned.

    Examples
    --------
    >>> m = CycleMemory(color=SignalColor.RED, cycle_s=70.0, green_s=30.0)
    >>> predict_green_windows(m, SignalColor.RED, 0.0, min_end_unix_s=20.0,
    ...                       last_known_green_start_unix_s=20.0, count=2)
    ((90.0, 120.0), (160.0, 190.0))
    """
    if not isinstance(memory, CycleMemory):
        raise InvalidInputError("memory", "a CycleMemory", memory)
    if not isinstance(color, SignalColor):
        raise InvalidInputError("color", "a SignalColor", color)
    at = check_finite("at_unix_s", at_unix_s)
    mn = None if min_end_unix_s is None else check_finite("min_end_unix_s", min_end_unix_s)
    known = (
        None
        if last_known_green_start_unix_s is None
        else check_finite("last_known_green_start_unix_s", last_known_green_start_unix_s)
    )
    n = check_int("count", count, 0, 16)
    return _predict_green_windows(memory, color, at, mn, known, n)


def _predict_green_windows(
    memory: CycleMemory,
    color: SignalColor,
    at: float,
    min_end: float | None,
    known: float | None,
    count: int,
) -> tuple[Window, ...]:
    cycle, green = memory.cycle_s, memory.green_s
    if cycle is None or green is None or not color.is_timed or not (0.0 < green < cycle):
        return ()
    first = 1
    if known is not None:
        base = known
    elif color is SignalColor.GREEN and memory.green_onset_unix_s is not None:
        base = memory.green_onset_unix_s
    elif color is SignalColor.GREEN and min_end is not None:
        base, first = min_end + (cycle - green), 0
    else:
        return ()
    out: list[Window] = []
    k = first
    while len(out) < count and k <= first + count + 16:
        start = base + k * cycle
        if start > at:
            out.append((start - at, start + green - at))
        k += 1
    return tuple(out)


def _advice_greens(
    intersection: IntersectionState,
    signal_group: int,
    color: SignalColor,
    at: float,
    msg_unix: float,
    min_end: float | None,
    next_green_start: float | None,
    memory: CycleMemory,
    edition: J2735Edition,
    tol: float,
) -> tuple[tuple[Window, ...], tuple[Window, ...]]:
    # The application layer's later and predicted greens for glosa_advice, in seconds from
    # the fix ``at``: announced greens that have not started, then predictions after the
    # last green known. (Private: arguments already checked by the layer.)
    announced = _later_green_windows(intersection, signal_group, msg_unix, edition, tol)
    later: tuple[Window, ...] = ()
    if announced:  # (most often none: no generator built then)
        later = tuple((s - at, e - at) for s, e in announced if s >= at)
    known = next_green_start if not later else later[-1][0] + at
    predicted = _predict_green_windows(memory, color, at, min_end, known, DEFAULT_PREDICTED_GREENS)
    if later and predicted:
        predicted = tuple(p for p in predicted if p[0] > later[-1][0])
    return later, predicted
