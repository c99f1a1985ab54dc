"""Scripted drivers for the paper's five scenarios (simulation).

Each driver is a small state machine that sees what a driver sees (the vehicle's own
speed and distance, the colour of the light) and the OBU display (the
:class:`~glosa_core.app.Evaluation`), and answers with an acceleration command. It reacts
to a change on the display only after its reaction time, as a person does. Drivers keep
state between calls, so make a new one per run (``Scenario.make_driver``).
"""

from __future__ import annotations

import enum
from dataclasses import dataclass
from typing import Final, Protocol, final

from glosa_core.app import Evaluation
from glosa_core.errors import InvalidInputError
from glosa_core.glosa import ApproachState
from glosa_core.signal import SignalColor
from glosa_core.sim.vehicle import VehicleState

__all__ = [
    "Driver",
    "DriverMode",
    "GlosaAdviceDriver",
    "Observation",
    "SlowStartDriver",
    "SpeedUpOnRedDriver",
    "StopAndGoDriver",
]


@enum.unique
class DriverMode(enum.Enum):
    """What a scripted driver is doing."""

    WAIT = "wait"  # at rest, not yet moving off
    ACCELERATE = "accelerate"
    CREEP = "creep"
    CRUISE = "cruise"  # holding speed
    SLOW_DOWN = "slow-down"
    STOP = "stop"  # braking to a stop before the line
    STOPPED = "stopped"  # at rest before the line, waiting for green
    GO = "go"  # moving off on green
    FOLLOW_ADVICE = "follow-advice"


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class Observation:
    """What the driver sees at one step: time since start (s), the vehicle, the light and
    the OBU display."""

    t_s: float
    vehicle: VehicleState
    light: SignalColor
    evaluation: Evaluation


class Driver(Protocol):
    """A scripted driver: one acceleration command (m/s²) per step."""

    @property
    def mode(self) -> DriverMode: ...

    def command(self, obs: Observation) -> float: ...


class _Reactions:
    """When each cue was first seen; a cue is acted on ``reaction_s`` later.

    A flash is enough for a cue that appears (a warning that comes on is noticed even if
    it flickers off again); a cue that is an absence ("the warning has gone off") must
    hold for the whole reaction time (``sustained=True``).
    """

    __slots__ = ("_seen", "reaction_s")

    def __init__(self, reaction_s: float) -> None:
        self.reaction_s = reaction_s
        self._seen: dict[str, float] = {}

    def noticed(self, cue: str, present: bool, t_s: float, *, sustained: bool = False) -> bool:
        """True once the cue was seen ``reaction_s`` ago (and, if sustained, since)."""
        if not present and (sustained or cue not in self._seen):
            self._seen.pop(cue, None)
            return False
        first = self._seen.setdefault(cue, t_s)
        if t_s - first >= self.reaction_s - 1e-9:
            del self._seen[cue]
            return True
        return False


_MIN_BRAKE_MPS2: Final = 1.0  # once braking to a stop, never less than this


def _towards(speed_mps: float, target_mps: float, accel_mps2: float) -> float:
    """Accelerate at ``accel_mps2`` until ``target_mps``, then hold (0)."""
    return accel_mps2 if speed_mps < target_mps - 1e-9 else 0.0


def _stopping_decel(v: VehicleState, margin_m: float) -> float:
    """The constant deceleration that stops ``margin_m`` before the line (m/s², >= 0)."""
    room = max(v.distance_to_stop_m - margin_m, 0.1)
    return v.speed_mps * v.speed_mps / (2.0 * room)


@final
class SpeedUpOnRedDriver:
    """RLVW 1: from rest on red, speeds up; on the warning, slows down until it goes off,
    then holds the speed and passes when the light has turned green."""

    __slots__ = ("_mode", "_react", "accel_mps2", "decel_mps2", "top_speed_mps")

    def __init__(
        self,
        *,
        accel_mps2: float,
        decel_mps2: float,
        top_speed_mps: float,
        reaction_s: float,
    ) -> None:
        self.accel_mps2 = accel_mps2
        self.decel_mps2 = decel_mps2
        self.top_speed_mps = top_speed_mps
        self._react = _Reactions(reaction_s)
        self._mode = DriverMode.ACCELERATE

    @property
    def mode(self) -> DriverMode:
        return self._mode

    def command(self, obs: Observation) -> float:
        warned = obs.evaluation.warning
        if self._mode is DriverMode.ACCELERATE and self._react.noticed("on", warned, obs.t_s):
            self._mode = DriverMode.SLOW_DOWN
        elif self._mode is DriverMode.SLOW_DOWN and self._react.noticed(
            "off", not warned, obs.t_s, sustained=True
        ):
            self._mode = DriverMode.CRUISE
        elif self._mode is DriverMode.CRUISE and self._react.noticed("again", warned, obs.t_s):
            self._mode = DriverMode.SLOW_DOWN
        if self._mode is DriverMode.ACCELERATE:
            return _towards(obs.vehicle.speed_mps, self.top_speed_mps, self.accel_mps2)
        if self._mode is DriverMode.SLOW_DOWN:
            return -self.decel_mps2 if obs.vehicle.speed_mps > 0.5 else 0.0
        return 0.0


@final
class StopAndGoDriver:
    """RLVW 2 and GLOSA 1: cruises; on the warning (RLVW) or approach state 2 (GLOSA) it
    brakes late, close to the intersection, to stop before the line; waits for green;
    moves off after its reaction time."""

    __slots__ = (
        "_braking",
        "_mode",
        "_react",
        "brake_at_decel_mps2",
        "cue",
        "go_accel_mps2",
        "go_speed_mps",
        "stop_margin_m",
    )

    def __init__(
        self,
        *,
        cue: str,
        brake_at_decel_mps2: float,
        stop_margin_m: float,
        go_accel_mps2: float,
        go_speed_mps: float,
        reaction_s: float,
    ) -> None:
        if cue not in ("warning", "approach-state-2"):
            raise InvalidInputError("cue", "'warning' or 'approach-state-2'", cue)
        self.cue = cue
        self.brake_at_decel_mps2 = brake_at_decel_mps2
        self.stop_margin_m = stop_margin_m
        self.go_accel_mps2 = go_accel_mps2
        self.go_speed_mps = go_speed_mps
        self._react = _Reactions(reaction_s)
        self._mode = DriverMode.CRUISE
        self._braking = False

    @property
    def mode(self) -> DriverMode:
        return self._mode

    def _cued(self, e: Evaluation) -> bool:
        if self.cue == "warning":
            return e.warning
        return e.approach_state is ApproachState.RLVW

    def command(self, obs: Observation) -> float:
        v = obs.vehicle
        if self._mode is DriverMode.CRUISE and self._react.noticed(
            "cue", self._cued(obs.evaluation), obs.t_s
        ):
            self._mode = DriverMode.STOP
        if self._mode is DriverMode.STOP and v.speed_mps == 0.0:
            self._mode = DriverMode.STOPPED
        if self._mode is DriverMode.STOPPED and self._react.noticed(
            "green", obs.light is SignalColor.GREEN, obs.t_s
        ):
            self._mode = DriverMode.GO
        if self._mode is DriverMode.STOP:
            need = _stopping_decel(v, self.stop_margin_m)
            self._braking = self._braking or need >= self.brake_at_decel_mps2
            return -max(need, _MIN_BRAKE_MPS2) if self._braking else 0.0
        if self._mode is DriverMode.GO:
            return _towards(v.speed_mps, self.go_speed_mps, self.go_accel_mps2)
        return 0.0


@final
class SlowStartDriver:
    """RLVW 3: waits a moment at rest on green, creeps off slowly; on the warning it
    accelerates to its target speed and holds it."""

    __slots__ = (
        "_mode",
        "_react",
        "accel_mps2",
        "creep_accel_mps2",
        "creep_speed_mps",
        "start_after_s",
        "target_speed_mps",
    )

    def __init__(
        self,
        *,
        start_after_s: float,
        creep_accel_mps2: float,
        creep_speed_mps: float,
        accel_mps2: float,
        target_speed_mps: float,
        reaction_s: float,
    ) -> None:
        self.start_after_s = start_after_s
        self.creep_accel_mps2 = creep_accel_mps2
        self.creep_speed_mps = creep_speed_mps
        self.accel_mps2 = accel_mps2
        self.target_speed_mps = target_speed_mps
        self._react = _Reactions(reaction_s)
        self._mode = DriverMode.WAIT

    @property
    def mode(self) -> DriverMode:
        return self._mode

    def command(self, obs: Observation) -> float:
        if self._mode is DriverMode.WAIT and obs.t_s >= self.start_after_s - 1e-9:
            self._mode = DriverMode.CREEP
        if self._mode is DriverMode.CREEP and self._react.noticed(
            "warning", obs.evaluation.warning, obs.t_s
        ):
            self._mode = DriverMode.ACCELERATE
        v = obs.vehicle.speed_mps
        if self._mode is DriverMode.CREEP:
            return _towards(v, self.creep_speed_mps, self.creep_accel_mps2)
        if self._mode is DriverMode.ACCELERATE:
            return _towards(v, self.target_speed_mps, self.accel_mps2)
        return 0.0


@final
class GlosaAdviceDriver:
    """GLOSA 2: holds a low speed; when the display advises a minimum speed above it, it
    accelerates to that minimum plus a margin and keeps above it."""

    __slots__ = ("_mode", "_react", "_target_mps", "accel_mps2", "margin_mps")

    def __init__(self, *, accel_mps2: float, margin_mps: float, reaction_s: float) -> None:
        self.accel_mps2 = accel_mps2
        self.margin_mps = margin_mps
        self._react = _Reactions(reaction_s)
        self._mode = DriverMode.CRUISE
        self._target_mps = 0.0

    @property
    def mode(self) -> DriverMode:
        return self._mode

    def command(self, obs: Observation) -> float:
        e = obs.evaluation
        v = obs.vehicle.speed_mps
        advised = e.approach_state is ApproachState.SPEED_ADVISORY and e.min_speed_mps is not None
        below = advised and e.min_speed_mps is not None and e.min_speed_mps > v
        if self._mode is DriverMode.CRUISE and self._react.noticed("min", below, obs.t_s):
            self._mode = DriverMode.FOLLOW_ADVICE
        if self._mode is DriverMode.FOLLOW_ADVICE:
            if e.min_speed_mps is not None:
                self._target_mps = max(self._target_mps, e.min_speed_mps + self.margin_mps)
            return _towards(v, self._target_mps, self.accel_mps2)
        return 0.0
