"""The on-board application layer as an advisor of the SUMO loop.

:class:`ApplicationLayerAdvisor` runs the whole layer, :func:`glosa_core.app.evaluate`,
per vehicle and step, on what an OBU receives (a GPS fix in latitude and longitude, the
MAP and SPaT messages: :class:`~glosa_core.sumo.advisors.ObuInputs`): lane matching, the
SPaT trust checks, the library's GLOSA and its band hysteresis. No later-green fallback:
what the library advises is what is driven.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import final

from glosa_core._check import check_positive
from glosa_core.app import AppConfig, AppState, evaluate
from glosa_core.errors import InvalidInputError
from glosa_core.sumo.advisors import (
    DEFAULT_RANGE_M,
    BandTarget,
    VehicleObservation,
    _closest,
)

__all__ = ["ApplicationLayerAdvisor"]


@final
@dataclass(slots=True)
class ApplicationLayerAdvisor:
    """The on-board application layer in the loop: :func:`glosa_core.app.evaluate` for each
    vehicle and step, with one :class:`~glosa_core.app.AppState` per vehicle (held here,
    as an OBU holds its struct), and the advised band driven as :class:`GlosaCoreAdvisor`
    drives it.

    Parameters
    ----------
    range_m : float
        Advice is driven only within this distance of the stop line, m (the layer runs
        on every fix, so that lane acquisition and the timing checks have their history).
    config : AppConfig
        The layer's parameters (default: ``AppConfig()``, the MAP's speed limit).
    target : BandTarget
        Which speed of the band.

    Examples
    --------
    >>> adv = ApplicationLayerAdvisor()
    >>> adv.advise(VehicleObservation(vehicle_id="v", distance_m=100.0, speed_mps=10.0,
    ...     speed_limit_mps=13.9, timing=None)) is None  # no fix, no messages
    True
    """

    range_m: float = DEFAULT_RANGE_M
    config: AppConfig = field(default_factory=AppConfig)
    target: BandTarget = BandTarget.HIGHEST
    name: str = "glosa_core-app"
    states: dict[str, AppState] = field(default_factory=dict)
    reasons: dict[str, int] = field(default_factory=dict)
    """How often each :class:`~glosa_core.app.Reason` came back, over all vehicles."""

    def __post_init__(self) -> None:
        check_positive("range_m", self.range_m)
        if not isinstance(self.config, AppConfig):
            raise InvalidInputError("config", "an AppConfig", self.config)
        if not isinstance(self.target, BandTarget):
            raise InvalidInputError("target", "a BandTarget", self.target)

    def advise(self, observation: VehicleObservation) -> float | None:
        """Run the layer on the observation's fix; the band's target speed or ``None``."""
        obu = observation.obu
        if obu is None:
            return None
        vid = observation.vehicle_id
        evaluation, state = evaluate(
            obu.fix, obu.maps, obu.spats, self.states.get(vid, AppState()), self.config
        )
        self.states[vid] = state
        key = evaluation.reason.value
        self.reasons[key] = self.reasons.get(key, 0) + 1
        lo, hi = evaluation.min_speed_mps, evaluation.max_speed_mps
        if observation.distance_m > self.range_m or lo is None or hi is None:
            return None
        if self.target is BandTarget.HIGHEST:
            return hi
        return _closest(observation.speed_mps, lo, hi)

    def forget(self, vehicle_id: str) -> None:
        """Drop a vehicle's state (it has left the network)."""
        self.states.pop(vehicle_id, None)
