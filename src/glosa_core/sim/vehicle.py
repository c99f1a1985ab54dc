"""A longitudinal vehicle model with acceleration limits (simulation, not the core).

The vehicle moves along one lane. Its position is the signed distance to the stop line
(positive before the line, negative past it); it never reverses. Each step applies the
commanded acceleration, clipped to the limits, for ``dt_s`` (exact constant-acceleration
kinematics; a braking vehicle that would stop inside the step stops there).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Final, final

from glosa_core._check import check_finite, check_nonnegative, check_positive

__all__ = [
    "DEFAULT_MAX_ACCEL_MPS2",
    "DEFAULT_MAX_DECEL_MPS2",
    "VehicleLimits",
    "VehicleState",
    "step_vehicle",
]

DEFAULT_MAX_ACCEL_MPS2: Final = 3.0  # a brisk passenger-car launch
DEFAULT_MAX_DECEL_MPS2: Final = 6.0  # firm braking on dry asphalt (not an emergency stop)
_DEFAULT_MAX_SPEED_MPS: Final = 40.0  # 144 km/h: never reached by the scenarios


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class VehicleLimits:
    """Acceleration and speed limits of the vehicle (m/s², m/s; all > 0)."""

    max_accel_mps2: float = DEFAULT_MAX_ACCEL_MPS2
    max_decel_mps2: float = DEFAULT_MAX_DECEL_MPS2
    max_speed_mps: float = _DEFAULT_MAX_SPEED_MPS

    def __post_init__(self) -> None:
        check_positive("max_accel_mps2", self.max_accel_mps2)
        check_positive("max_decel_mps2", self.max_decel_mps2)
        check_positive("max_speed_mps", self.max_speed_mps)


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class VehicleState:
    """Where the vehicle is: signed distance to the stop line (m), speed (m/s, >= 0) and
    the acceleration applied in the last step (m/s²)."""

    distance_to_stop_m: float
    speed_mps: float
    accel_mps2: float = 0.0

    def __post_init__(self) -> None:
        check_finite("distance_to_stop_m", self.distance_to_stop_m)
        check_nonnegative("speed_mps", self.speed_mps)
        check_finite("accel_mps2", self.accel_mps2)


def step_vehicle(
    state: VehicleState, accel_cmd_mps2: float, dt_s: float, limits: VehicleLimits
) -> VehicleState:
    """Advance the vehicle by ``dt_s`` under a commanded acceleration.

    Parameters
    ----------
    state : VehicleState
        The state at the start of the step.
    accel_cmd_mps2 : float
        Commanded acceleration, m/s² (negative brakes); clipped to
        ``[-max_decel_mps2, max_accel_mps2]``, and to zero at the speed limit.
    dt_s : float
        Step length, s (> 0).
    limits : VehicleLimits
        The vehicle's limits.

    Returns
    -------
    VehicleState
        The state at the end of the step; ``accel_mps2`` is the acceleration applied.

    Examples
    --------
    >>> s = step_vehicle(VehicleState(distance_to_stop_m=50.0, speed_mps=10.0), -8.0, 1.0,
    ...                  VehicleLimits())
    >>> s.speed_mps, s.distance_to_stop_m, s.accel_mps2
    (4.0, 43.0, -6.0)
    >>> step_vehicle(s, -6.0, 1.0, VehicleLimits()).speed_mps  # stops inside the step
    0.0
    """
    a = min(
        max(check_finite("accel_cmd_mps2", accel_cmd_mps2), -limits.max_decel_mps2),
        limits.max_accel_mps2,
    )
    dt = check_positive("dt_s", dt_s)
    v0 = state.speed_mps
    v1 = v0 + a * dt
    if a < 0.0 and v1 <= 0.0:
        travelled = v0 * v0 / (-2.0 * a)  # stops inside the step
        return VehicleState(
            distance_to_stop_m=state.distance_to_stop_m - travelled, speed_mps=0.0, accel_mps2=a
        )
    if a > 0.0 and v1 > limits.max_speed_mps:
        t_up = (limits.max_speed_mps - v0) / a if v0 < limits.max_speed_mps else 0.0
        v_top = max(v0, limits.max_speed_mps)
        travelled = v0 * t_up + 0.5 * a * t_up * t_up + v_top * (dt - t_up)
        return VehicleState(
            distance_to_stop_m=state.distance_to_stop_m - travelled,
            speed_mps=v_top,
            accel_mps2=a if t_up > 0.0 else 0.0,
        )
    travelled = v0 * dt + 0.5 * a * dt * dt
    return VehicleState(
        distance_to_stop_m=state.distance_to_stop_m - travelled, speed_mps=v1, accel_mps2=a
    )
