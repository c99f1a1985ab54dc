"""What the SUMO loop's advisors see and the simplest of them.

:class:`VehicleObservation` is what an equipped vehicle knows at one step (with
:class:`ObuInputs`, the raw fix and messages of an on-board unit); an :class:`Advisor`
turns it into a target speed or ``None``. :class:`NoAdvice` and :class:`SpeedLimitAdvisor`
are the baseline and the deliberately bad advisor; glosa_core's own advisor is in
:mod:`glosa_core.sumo.advisors`, which re-exports these names.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, final

from glosa_core._check import check_finite, check_nonnegative, check_positive
from glosa_core.app import Fix, PreparedMap, ReceivedSpat
from glosa_core.errors import InvalidInputError
from glosa_core.sumo.spat_adapter import SignalTiming

__all__ = [
    "Advisor",
    "NoAdvice",
    "ObuInputs",
    "SpeedLimitAdvisor",
    "VehicleObservation",
]


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class ObuInputs:
    """What an on-board unit has at one step: the vehicle's fix and the messages held."""

    fix: Fix
    maps: tuple[PreparedMap, ...]
    spats: tuple[ReceivedSpat, ...]


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class VehicleObservation:
    """What an equipped vehicle knows at one step.

    ``distance_m`` is along the lane to the stop line (negative past it); ``timing`` is
    ``None`` where no SPaT is received (out of range, or past the intersection). ``obu``
    carries the raw fix and messages, for :class:`ApplicationLayerAdvisor` (``None`` where
    the loop does not build them).
    """

    vehicle_id: str
    distance_m: float
    speed_mps: float
    speed_limit_mps: float
    timing: SignalTiming | None
    obu: ObuInputs | None = None
    time_s: float | None = None
    """Simulation time of the step, s (for the follow check; ``None`` skips it)."""
    leader_gap_m: float | None = None
    leader_speed_mps: float | None = None
    """The gap to the vehicle directly ahead (back bumper to front bumper), m, and its
    speed, m/s, as the vehicle's own sensors measure them; ``None``: none in range."""
    leader_id: str | None = None
    """Which vehicle that is, as V2V names it (for its planned arrival at the line,
    :attr:`GlosaCoreAdvisor.plans`); ``None``: not known."""

    def __post_init__(self) -> None:
        check_finite("distance_m", self.distance_m)
        check_nonnegative("speed_mps", self.speed_mps)
        check_positive("speed_limit_mps", self.speed_limit_mps)
        if (self.leader_gap_m is None) != (self.leader_speed_mps is None):
            raise InvalidInputError(
                "leader_gap_m", "given together with leader_speed_mps", self.leader_gap_m
            )
        if self.leader_gap_m is not None and self.leader_speed_mps is not None:
            check_nonnegative("leader_gap_m", self.leader_gap_m)
            check_nonnegative("leader_speed_mps", self.leader_speed_mps)


class Advisor(Protocol):
    """Per vehicle and step: a target speed (m/s) or ``None`` (no advice)."""

    @property
    def name(self) -> str:
        """Short name for tables and JSON."""
        ...

    def advise(self, observation: VehicleObservation) -> float | None:
        """The target speed, m/s, or ``None``."""
        ...


@final
@dataclass(frozen=True, slots=True)
class NoAdvice:
    """Never advises.

    >>> NoAdvice().advise(VehicleObservation(vehicle_id="v", distance_m=100.0,
    ...     speed_mps=10.0, speed_limit_mps=13.9, timing=None)) is None
    True
    """

    name: str = "none"

    def advise(self, observation: VehicleObservation) -> float | None:
        """Always ``None``."""
        return None


@final
@dataclass(frozen=True, slots=True)
class SpeedLimitAdvisor:
    """Always the speed limit, before the stop line: drives into every red.

    >>> SpeedLimitAdvisor().advise(VehicleObservation(vehicle_id="v", distance_m=100.0,
    ...     speed_mps=10.0, speed_limit_mps=13.9, timing=None))
    13.9
    """

    name: str = "speed-limit"

    def advise(self, observation: VehicleObservation) -> float | None:
        """The speed limit while the stop line is ahead, else ``None``."""
        return observation.speed_limit_mps if observation.distance_m > 0.0 else None
