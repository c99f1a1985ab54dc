"""SUMO's signal program as SPaT: MovementStates with TimeMarks, and their decoding.

The roadside side (:func:`predict_runs`, :func:`movement_state`) turns the program of a
SUMO traffic light, its current phase and the time to its next switch into the
J2735-shaped :class:`~glosa_core.spat.MovementState` of one signal group: one
MovementEvent per run of one colour (the current one first), each with minEndTime,
maxEndTime and likelyTime encoded as TimeMarks by
:func:`~glosa_core.timemark.encode_time_mark`. The vehicle side (:func:`decode_timing`)
reads them back with :func:`~glosa_core.timemark.seconds_until`, so the advice in the loop
is computed from what the library decodes, not from SUMO's numbers.

End times of a run, in seconds from now:

* current phase: minEnd = SUMO's next switch (for an actuated phase SUMO moves it later
  while vehicles keep arriving, so it is the earliest end known now); maxEnd = phase
  start + maxDur (never before minEnd); likely = phase start + the phase's likely
  duration, kept within [minEnd, maxEnd];
* each later phase adds its ``minDur`` to minEnd, its ``maxDur`` to maxEnd and its likely
  duration to likely.

A phase's likely duration is :attr:`ProgramPhase.duration_s`: the program's nominal
duration, or what the caller has learned (the loop uses the mean of the durations it has
seen for that phase, as a roadside SPaT predictor does from history). A fixed-time phase
has minDur = maxDur = duration, so its three end times coincide.

A run spans consecutive phases in which the signal group shows the same state (the
approach's red spans all-red, cross green, cross yellow and all-red again).

SUMO link states map to MovementPhaseState as: ``G`` protected-Movement-Allowed, ``g``
permissive-Movement-Allowed, ``y`` protected-clearance, ``r`` stop-And-Remain, ``u``
pre-Movement, ``s`` stop-Then-Proceed, ``o``/``O`` dark (signal off).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Final, final

from glosa_core._check import check_int, check_nonnegative, check_positive, check_range
from glosa_core.edition import J2735Edition
from glosa_core.errors import InvalidInputError
from glosa_core.glosa import DEFAULT_QUEUED_VEHICLE_SPACING_M
from glosa_core.signal import (
    MovementPhaseState,
    SignalColor,
    signal_color,
    time_interval_confidence_probability,
)
from glosa_core.spat import (
    ConnectionManeuverAssist,
    MovementEvent,
    MovementState,
    TimeChangeDetails,
)
from glosa_core.timemark import HOUR_S, encode_time_mark, seconds_until

__all__ = [
    "DecodedEvent",
    "ProgramPhase",
    "SignalRun",
    "SignalTiming",
    "decode_timing",
    "movement_state",
    "phase_state",
    "predict_runs",
    "queue_assist",
]

_SUMO_STATE: Final[dict[str, MovementPhaseState]] = {
    "G": MovementPhaseState.PROTECTED_MOVEMENT_ALLOWED,
    "g": MovementPhaseState.PERMISSIVE_MOVEMENT_ALLOWED,
    "y": MovementPhaseState.PROTECTED_CLEARANCE,
    "Y": MovementPhaseState.PROTECTED_CLEARANCE,
    "r": MovementPhaseState.STOP_AND_REMAIN,
    "u": MovementPhaseState.PRE_MOVEMENT,
    "s": MovementPhaseState.STOP_THEN_PROCEED,
    "o": MovementPhaseState.DARK,
    "O": MovementPhaseState.DARK,
}
# TimeIntervalConfidence codes: 15 = 100 % (fixed time); 0 = 21 % (actuated likelyTime).
_CONFIDENCE_CERTAIN: Final = 15
_CONFIDENCE_ACTUATED: Final = 0


def phase_state(link_state: str) -> MovementPhaseState:
    """The MovementPhaseState of one SUMO link-state character.

    >>> phase_state("y")
    <MovementPhaseState.PROTECTED_CLEARANCE: 8>
    """
    if link_state not in _SUMO_STATE:
        raise InvalidInputError("link_state", f"one of {''.join(_SUMO_STATE)!r}", link_state)
    return _SUMO_STATE[link_state]


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class ProgramPhase:
    """One phase of a SUMO program as seen by one link: its state character and its
    likely (nominal or learned), minimum and maximum durations (seconds)."""

    link_state: str
    duration_s: float
    min_duration_s: float
    max_duration_s: float

    def __post_init__(self) -> None:
        phase_state(self.link_state)
        check_nonnegative("duration_s", self.duration_s)
        check_nonnegative("min_duration_s", self.min_duration_s)
        check_nonnegative("max_duration_s", self.max_duration_s)
        if not self.min_duration_s <= self.duration_s <= self.max_duration_s:
            raise InvalidInputError(
                "duration_s",
                "within [min_duration_s, max_duration_s]",
                (self.min_duration_s, self.duration_s, self.max_duration_s),
            )


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class SignalRun:
    """A run of one state of a signal group; end times in seconds from now.

    ``end_min_s <= end_likely_s <= end_max_s``.
    """

    state: MovementPhaseState
    end_min_s: float
    end_likely_s: float
    end_max_s: float

    def __post_init__(self) -> None:
        if not self.end_min_s <= self.end_likely_s <= self.end_max_s:
            raise InvalidInputError(
                "end_*_s",
                "end_min_s <= end_likely_s <= end_max_s",
                (self.end_min_s, self.end_likely_s, self.end_max_s),
            )


def predict_runs(
    phases: tuple[ProgramPhase, ...],
    current_index: int,
    *,
    time_to_switch_s: float,
    spent_s: float,
    count: int = 4,
) -> tuple[SignalRun, ...]:
    """The next ``count`` runs of one signal group, the current one first.

    Parameters
    ----------
    phases : tuple of ProgramPhase
        The program, in cycle order.
    current_index : int
        Index of the current phase.
    time_to_switch_s : float
        Seconds until SUMO's next switch of the current phase, >= 0.
    spent_s : float
        Seconds already spent in the current phase, >= 0.
    count : int, optional
        How many runs, 1..16 (a MovementState holds at most 16 events).

    Returns
    -------
    tuple of SignalRun

    Examples
    --------
    >>> p = (ProgramPhase(link_state="G", duration_s=30.0, min_duration_s=30.0,
    ...                   max_duration_s=30.0),
    ...      ProgramPhase(link_state="y", duration_s=4.0, min_duration_s=4.0,
    ...                   max_duration_s=4.0),
    ...      ProgramPhase(link_state="r", duration_s=36.0, min_duration_s=36.0,
    ...                   max_duration_s=36.0))
    >>> [(r.state.name, r.end_likely_s) for r in predict_runs(p, 0, time_to_switch_s=10.0,
    ...                                                        spent_s=20.0, count=3)]
    [('PROTECTED_MOVEMENT_ALLOWED', 10.0), ('PROTECTED_CLEARANCE', 14.0), ('STOP_AND_REMAIN', 50.0)]
    """
    if not phases:
        raise InvalidInputError("phases", "at least one phase", 0)
    idx = check_int("current_index", current_index, 0, len(phases) - 1)
    to_switch = check_nonnegative("time_to_switch_s", time_to_switch_s)
    spent = check_nonnegative("spent_s", spent_s)
    n = check_int("count", count, 1, 16)
    if len({phase_state(p.link_state) for p in phases}) < 2:
        raise InvalidInputError("phases", "at least two states for the link", len(phases))
    current = phases[idx]
    end_min = to_switch
    end_max = max(to_switch, current.max_duration_s - spent)
    end_likely = min(max(to_switch, current.duration_s - spent), end_max)
    state = phase_state(current.link_state)
    runs: list[SignalRun] = []
    i = idx
    while True:
        i = (i + 1) % len(phases)
        nxt = phases[i]
        nxt_state = phase_state(nxt.link_state)
        if nxt_state is not state:
            runs.append(
                SignalRun(
                    state=state, end_min_s=end_min, end_likely_s=end_likely, end_max_s=end_max
                )
            )
            if len(runs) == n:
                return tuple(runs)
            state = nxt_state
        end_min += nxt.min_duration_s
        end_likely += nxt.duration_s
        end_max += nxt.max_duration_s


def _confidence(run: SignalRun) -> int:
    return _CONFIDENCE_CERTAIN if run.end_min_s == run.end_max_s else _CONFIDENCE_ACTUATED


def movement_state(
    runs: tuple[SignalRun, ...],
    now_s: float,
    *,
    signal_group: int,
    edition: J2735Edition,
    maneuver_assist: tuple[ConnectionManeuverAssist, ...] = (),
) -> MovementState:
    """The J2735 MovementState a roadside unit would send for these runs at ``now_s``.

    Parameters
    ----------
    runs : tuple of SignalRun
        From :func:`predict_runs`; 1..16.
    now_s : float
        Seconds since the top of the UTC hour, ``[0, 3600)``.
    signal_group : int
        DE_SignalGroupID, 1..255.
    edition : J2735Edition
    maneuver_assist : tuple of ConnectionManeuverAssist, optional
        The maneuverAssistList (:func:`queue_assist`).

    Returns
    -------
    MovementState
        One event per run, with minEndTime, maxEndTime, likelyTime and, for later
        events, startTime (the previous run's likely end).

    Examples
    --------
    >>> run = SignalRun(state=MovementPhaseState.STOP_AND_REMAIN, end_min_s=5.0,
    ...                 end_likely_s=5.0, end_max_s=5.0)
    >>> m = movement_state((run,), 3598.0, signal_group=1, edition=J2735Edition.J2735_2016)
    >>> m.current.timing.min_end_ds  # 3603 s rolls over into the next hour
    30
    """
    if not 1 <= len(runs) <= 16:
        raise InvalidInputError("runs", "1..16 runs", len(runs))
    now = check_range("now_s", now_s, 0.0, HOUR_S, hi_open=True)
    events: list[MovementEvent] = []
    previous: SignalRun | None = None
    for run in runs:
        details = TimeChangeDetails(
            start_ds=None
            if previous is None
            else encode_time_mark(previous.end_likely_s, now, edition=edition),
            min_end_ds=encode_time_mark(run.end_min_s, now, edition=edition),
            max_end_ds=encode_time_mark(run.end_max_s, now, edition=edition),
            likely_ds=encode_time_mark(run.end_likely_s, now, edition=edition),
            confidence=_confidence(run),
        )
        events.append(MovementEvent(state=run.state, timing=details))
        previous = run
    return MovementState(
        signal_group=signal_group, events=tuple(events), maneuver_assist=maneuver_assist
    )


def queue_assist(
    connection_id: int,
    halting_vehicles: int,
    *,
    spacing_m: float = DEFAULT_QUEUED_VEHICLE_SPACING_M,
) -> ConnectionManeuverAssist:
    """The ConnectionManeuverAssist a roadside unit with stop-bar detection sends: the
    halting vehicles on the lane as a queueLength of ``halting_vehicles * spacing_m``
    metres (rounded up; none halting: queueLength omitted, J2735 has no "0 m").

    >>> queue_assist(1, 3).queue_length_m, queue_assist(1, 0).queue_length_m
    (23, None)
    """
    n = check_int("halting_vehicles", halting_vehicles, 0, 10000)
    length = min(10000, math.ceil(n * check_positive("spacing_m", spacing_m)))
    return ConnectionManeuverAssist(
        connection_id=connection_id, queue_length_m=length if length > 0 else None
    )


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class DecodedEvent:
    """One MovementEvent as the vehicle decodes it: state, colour and the end times in
    seconds from now (``None`` where the message did not say or said "unknown")."""

    state: MovementPhaseState
    color: SignalColor
    end_min_s: float | None
    end_max_s: float | None
    end_likely_s: float | None
    likely_confidence: float | None = None


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class SignalTiming:
    """A signal group's decoded timing: the current event first, then the predictions."""

    signal_group: int
    events: tuple[DecodedEvent, ...]
    queue_length_m: float | None = None
    """The queue on the vehicle's connection (ConnectionManeuverAssist queueLength), m."""

    def __post_init__(self) -> None:
        if not self.events:
            raise InvalidInputError("events", "at least one event", 0)

    @property
    def current(self) -> DecodedEvent:
        """The current event."""
        return self.events[0]


def decode_timing(
    movement: MovementState,
    now_s: float,
    *,
    edition: J2735Edition,
    connection_id: int | None = None,
) -> SignalTiming:
    """Decode a MovementState's TimeMarks against ``now_s`` (seconds of the UTC hour).

    Each end-type mark goes through :func:`~glosa_core.timemark.seconds_until` (the hour
    rule and its past tolerance), so what the advisor sees is what an OBU would see.

    Examples
    --------
    >>> run = SignalRun(state=MovementPhaseState.STOP_AND_REMAIN, end_min_s=5.0,
    ...                 end_likely_s=6.0, end_max_s=9.0)
    >>> ed = J2735Edition.J2735_2016
    >>> t = decode_timing(movement_state((run,), 3598.0, signal_group=1, edition=ed),
    ...                   3598.0, edition=ed)
    >>> (t.current.color.value, t.current.end_min_s, t.current.end_max_s)
    ('red', 5.0, 9.0)
    """
    out: list[DecodedEvent] = []
    for event in movement.events:
        timing = event.timing
        if timing is None:
            out.append(
                DecodedEvent(
                    state=event.state,
                    color=signal_color(event.state),
                    end_min_s=None,
                    end_max_s=None,
                    end_likely_s=None,
                )
            )
            continue
        out.append(
            DecodedEvent(
                state=event.state,
                color=signal_color(event.state),
                end_min_s=_until(timing.min_end_ds, now_s, edition),
                end_max_s=_until(timing.max_end_ds, now_s, edition),
                end_likely_s=_until(timing.likely_ds, now_s, edition),
                likely_confidence=None
                if timing.confidence is None
                else time_interval_confidence_probability(timing.confidence),
            )
        )
    assist = None if connection_id is None else movement.assist_for(connection_id)
    queue = (
        None if assist is None or assist.queue_length_m is None else float(assist.queue_length_m)
    )
    return SignalTiming(signal_group=movement.signal_group, events=tuple(out), queue_length_m=queue)


def _until(mark_ds: int | None, now_s: float, edition: J2735Edition) -> float | None:
    if mark_ds is None:
        return None
    return seconds_until(mark_ds, now_s, edition=edition)
