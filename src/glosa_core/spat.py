"""The typed SPaT model: signal state and timing in J2735 integer units.

TimeMarks are kept raw (tenths of a second in the hour, ``*_ds``): what they mean depends on
the edition and on "now", so they are decoded by ``glosa_core.timemark`` where they are used.
They are validated against the union of both editions' ranges here (0..36111) and against
the chosen edition when decoded.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass
from typing import Final, final

from glosa_core._bits import BitString
from glosa_core._check import check_int, check_optional_int
from glosa_core.errors import InvalidInputError
from glosa_core.mapdata import IntersectionReferenceId
from glosa_core.signal import MovementPhaseState

__all__ = [
    "AdvisorySpeed",
    "AdvisorySpeedType",
    "ConnectionManeuverAssist",
    "IntersectionState",
    "IntersectionStatus",
    "MovementEvent",
    "MovementState",
    "Spat",
    "TimeChangeDetails",
]

_MARK_MAX_ANY_EDITION: Final = 36111


class IntersectionStatus(BitString):
    """DE_IntersectionStatusObject (16 bits)."""

    MANUAL_CONTROL_IS_ENABLED = 1 << 0
    STOP_TIME_IS_ACTIVATED = 1 << 1
    FAILURE_FLASH = 1 << 2
    PREEMPT_IS_ACTIVE = 1 << 3
    SIGNAL_PRIORITY_IS_ACTIVE = 1 << 4
    FIXED_TIME_OPERATION = 1 << 5
    TRAFFIC_DEPENDENT_OPERATION = 1 << 6
    STANDBY_OPERATION = 1 << 7
    FAILURE_MODE = 1 << 8
    OFF = 1 << 9
    RECENT_MAP_MESSAGE_UPDATE = 1 << 10
    RECENT_CHANGE_IN_MAP_ASSIGNED_LANES_IDS_USED = 1 << 11
    NO_VALID_MAP_IS_AVAILABLE_AT_THIS_TIME = 1 << 12
    NO_VALID_SPAT_IS_AVAILABLE_AT_THIS_TIME = 1 << 13


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class TimeChangeDetails:
    """DF_TimeChangeDetails. Marks are raw DE_TimeMark values (tenths of a second in the
    current or next hour); ``min_end_ds`` is the only mandatory one. ``confidence`` is
    DE_TimeIntervalConfidence 0..15 and applies to ``likely_ds``."""

    min_end_ds: int
    start_ds: int | None = None
    max_end_ds: int | None = None
    likely_ds: int | None = None
    confidence: int | None = None
    next_ds: int | None = None

    def __post_init__(self) -> None:
        check_int("min_end_ds", self.min_end_ds, 0, _MARK_MAX_ANY_EDITION)
        for name in ("start_ds", "max_end_ds", "likely_ds", "next_ds"):
            check_optional_int(name, getattr(self, name), 0, _MARK_MAX_ANY_EDITION)
        check_optional_int("confidence", self.confidence, 0, 15)


@enum.unique
class AdvisorySpeedType(enum.IntEnum):
    """DE_AdvisorySpeedType."""

    NONE = 0
    GREENWAVE = 1
    ECO_DRIVE = 2
    TRANSIT = 3


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class AdvisorySpeed:
    """DF_AdvisorySpeed. ``speed_01mps`` is DE_SpeedAdvice (0..500 in 0.1 m/s; the wire's
    501 "unavailable" is ``None``); ``distance_m`` is DE_ZoneLength (0..10000 m)."""

    type: AdvisorySpeedType
    speed_01mps: int | None = None
    confidence: int | None = None
    distance_m: int | None = None
    user_class: int | None = None

    def __post_init__(self) -> None:
        check_optional_int("speed_01mps", self.speed_01mps, 0, 500)
        check_optional_int("confidence", self.confidence, 0, 7)
        check_optional_int("distance_m", self.distance_m, 0, 10000)
        check_optional_int("user_class", self.user_class, 0, 255)


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class MovementEvent:
    """DF_MovementEvent: a state and, optionally, its timing and advisory speeds. The first
    event of a MovementState is the current one; later events are predictions."""

    state: MovementPhaseState
    timing: TimeChangeDetails | None = None
    speeds: tuple[AdvisorySpeed, ...] = ()

    def __post_init__(self) -> None:
        if not isinstance(self.state, MovementPhaseState):
            raise InvalidInputError("state", "a MovementPhaseState", self.state)


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class ConnectionManeuverAssist:
    """DF_ConnectionManeuverAssist: what the roadside detects on one connection.
    ``connection_id`` is DE_LaneConnectionID (0..255, the MAP connection's
    ``connectionID``); ``queue_length_m`` and ``available_storage_m`` are DE_ZoneLength
    (1..10000 m; the wire's 0 "unknown" is ``None``); ``wait_on_stop`` is DE_WaitOnStopline
    and ``ped_bicycle_detect`` DE_PedestrianBicycleDetect."""

    connection_id: int
    queue_length_m: int | None = None
    available_storage_m: int | None = None
    wait_on_stop: bool | None = None
    ped_bicycle_detect: bool | None = None

    def __post_init__(self) -> None:
        check_int("connection_id", self.connection_id, 0, 255)
        check_optional_int("queue_length_m", self.queue_length_m, 1, 10000)
        check_optional_int("available_storage_m", self.available_storage_m, 1, 10000)
        for name in ("wait_on_stop", "ped_bicycle_detect"):
            value = getattr(self, name)
            if value is not None and not isinstance(value, bool):
                raise InvalidInputError(name, "a bool or None", value)


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class MovementState:
    """DF_MovementState: one signal group (DE_SignalGroupID 1..255; the wire's 0 "unknown"
    is refused since it cannot be linked to a lane) and its events (1..16);
    ``maneuver_assist`` is its maneuverAssistList (0..16 entries, one per connection)."""

    signal_group: int
    events: tuple[MovementEvent, ...]
    name: str | None = None
    maneuver_assist: tuple[ConnectionManeuverAssist, ...] = ()

    def __post_init__(self) -> None:
        check_int("signal_group", self.signal_group, 1, 255)
        if not 1 <= len(self.events) <= 16:
            raise InvalidInputError("events", "1..16 MovementEvents", len(self.events))
        if len(self.maneuver_assist) > 16:
            raise InvalidInputError(
                "maneuver_assist", "0..16 ConnectionManeuverAssist", len(self.maneuver_assist)
            )

    def assist_for(self, connection_id: int) -> ConnectionManeuverAssist | None:
        """The maneuver assist of one connection, or ``None`` if not sent."""
        for a in self.maneuver_assist:
            if a.connection_id == connection_id:
                return a
        return None

    @property
    def current(self) -> MovementEvent:
        """The current event (the first)."""
        return self.events[0]


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class IntersectionState:
    """DF_IntersectionState. ``moy`` is DE_MinuteOfTheYear (0..527040, 527040 invalid);
    ``timestamp_ms`` is DE_DSecond (0..65535; 60000..60999 leap second, 65535 unavailable)."""

    id: IntersectionReferenceId
    revision: int
    status: IntersectionStatus
    states: tuple[MovementState, ...]
    moy: int | None = None
    timestamp_ms: int | None = None
    enabled_lanes: tuple[int, ...] = ()
    name: str | None = None

    def __post_init__(self) -> None:
        check_int("revision", self.revision, 0, 127)
        check_optional_int("moy", self.moy, 0, 527040)
        check_optional_int("timestamp_ms", self.timestamp_ms, 0, 65535)
        if not self.states:
            raise InvalidInputError("states", "at least one MovementState", 0)
        groups = [s.signal_group for s in self.states]
        if len(set(groups)) != len(groups):
            dup = next(g for g in groups if groups.count(g) > 1)
            raise InvalidInputError("states", "unique signal groups", dup)

    def movement(self, signal_group: int) -> MovementState | None:
        """The MovementState of a signal group, or ``None`` if the SPaT does not carry it."""
        for s in self.states:
            if s.signal_group == signal_group:
                return s
        return None


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class Spat:
    """MSG_SPAT: intersection states, optional ``moy`` and name."""

    intersections: tuple[IntersectionState, ...]
    moy: int | None = None
    name: str | None = None

    def __post_init__(self) -> None:
        check_optional_int("moy", self.moy, 0, 527040)
        if not self.intersections:
            raise InvalidInputError("intersections", "at least one IntersectionState", 0)
