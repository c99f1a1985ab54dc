"""Argument checks and kinematics shared by :mod:`glosa_core.rlvw` and
:mod:`glosa_core.glosa` (private).

Everything here is plain ``math`` on floats, written to port line by line to C.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from glosa_core.errors import InvalidInputError
from glosa_core.signal import SignalColor

__all__ = [
    "arrival_time_s",
    "check_array",
    "check_color",
    "check_optional_positive",
    "check_time_or_none",
    "target_speed_for_arrival_mps",
]

_TIME_ALLOWED = "None, a finite number or +inf (not NaN, not -inf)"


def check_color(name: str, value: object) -> SignalColor:
    """Return ``value`` if it is a :class:`~glosa_core.signal.SignalColor`."""
    if not isinstance(value, SignalColor):
        raise InvalidInputError(name, "a SignalColor", value)
    return value


def check_time_or_none(name: str, value: object) -> float | None:
    """Return a time in seconds from now: ``None`` (unknown), a finite float (negative
    means in the past) or ``math.inf`` (indefinite). NaN and ``-inf`` are refused."""
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise InvalidInputError(name, _TIME_ALLOWED, value)
    x = float(value)
    if math.isnan(x) or x == -math.inf:
        raise InvalidInputError(name, _TIME_ALLOWED, value)
    return x


def check_array(
    name: str, values: npt.NDArray[np.float64], ok: npt.NDArray[np.bool_], allowed: str
) -> npt.NDArray[np.float64]:
    """Return ``values`` if ``ok`` holds everywhere, else raise
    :class:`~glosa_core.errors.InvalidInputError` naming the first bad flat index."""
    if not ok.all():
        first = int(np.flatnonzero(~ok)[0])
        raise InvalidInputError(f"{name}[{first}] (flat index)", allowed, float(values.flat[first]))
    return values


def check_optional_positive(name: str, value: object) -> float | None:
    """Return ``None`` or ``value`` as a float if it is finite and ``> 0``."""
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise InvalidInputError(name, "None or a finite number > 0", value)
    x = float(value)
    if not (math.isfinite(x) and x > 0.0):
        raise InvalidInputError(name, "None or a finite number > 0", value)
    return x


def arrival_time_s(
    distance_m: float,
    speed_mps: float,
    target_mps: float,
    accel_mps2: float,
    decel_mps2: float,
) -> float:
    """Time to cover ``distance_m`` when the vehicle changes speed from ``speed_mps`` to
    ``target_mps`` at the constant rate ``accel_mps2`` (speeding up) or ``decel_mps2``
    (slowing down), then holds ``target_mps``.

    If the line is reached during the speed change, the time is that of the line. A
    target of 0 that stops the vehicle short of the line gives ``math.inf``. Inputs are
    assumed valid: ``distance_m > 0``, speeds ``>= 0``, rates ``> 0``.
    """
    d = distance_m
    v0 = speed_mps
    u = target_mps
    if u >= v0:
        a = accel_mps2
        change_m = (u * u - v0 * v0) / (2.0 * a)
        if change_m >= d:
            # d = v0 t + a t^2 / 2, written without cancellation
            return 2.0 * d / (v0 + math.sqrt(v0 * v0 + 2.0 * a * d))
        return (u - v0) / a + (d - change_m) / u
    b = decel_mps2
    change_m = (v0 * v0 - u * u) / (2.0 * b)
    if change_m >= d:
        # d = v0 t - b t^2 / 2, the earlier root, written without cancellation
        return 2.0 * d / (v0 + math.sqrt(v0 * v0 - 2.0 * b * d))
    if u == 0.0:
        return math.inf
    return (v0 - u) / b + (d - change_m) / u


def target_speed_for_arrival_mps(
    distance_m: float,
    speed_mps: float,
    time_s: float,
    accel_mps2: float,
    decel_mps2: float,
) -> float:
    """The target speed whose :func:`arrival_time_s` equals ``time_s``.

    Valid only where the arrival includes a cruise at the target speed, that is for
    ``time_s`` strictly between the arrival times of the fastest and slowest targets
    considered; the caller guarantees it. Speeding up (``time_s <= d / v0``):
    ``u^2 - 2 (v0 + a T) u + v0^2 + 2 a d = 0``, smaller root. Slowing down:
    ``u^2 - 2 (v0 - b T) u + v0^2 - 2 b d = 0``, larger root. Each root is taken in the
    form that avoids cancellation (the product of the roots is the constant term).
    """
    d = distance_m
    v0 = speed_mps
    t = time_s
    if v0 * t <= d:  # no later than at constant v0 (or at rest): speed up or hold v0
        a = accel_mps2
        p = v0 + a * t
        c = v0 * v0 + 2.0 * a * d
        disc = max(p * p - c, 0.0)
        return c / (p + math.sqrt(disc))
    b = decel_mps2
    p = v0 - b * t
    c = v0 * v0 - 2.0 * b * d
    disc = max(p * p - c, 0.0)
    if p >= 0.0:
        return p + math.sqrt(disc)
    return c / (p - math.sqrt(disc))
