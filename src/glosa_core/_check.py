"""Argument checks shared by the public functions (private).

Each check returns the value with a narrowed type, or raises
:class:`~glosa_core.errors.InvalidInputError` naming the parameter, the allowed range and
the value. ``bool`` is never accepted where an integer is asked for: ``True`` is not a
J2735 value.

numpy scalars (the choice is documented in ``docs/conventions.md``): where a float is
expected, numpy real scalars (``numpy.floating`` and ``numpy.integer``, as pyproj and
pymap3d return them) are accepted and converted to a Python ``float`` at the boundary.
Where an integer is expected (J2735 integer fields, counts), only a Python ``int`` is
accepted, and the message says so: the model stores the value as given, and a numpy
integer stored there would leak into hashes, JSON output and ``type(x) is int`` paths.
``numpy.bool_`` is refused like ``bool``.
"""

from __future__ import annotations

import math
from typing import Final

import numpy as np

from glosa_core.errors import InvalidInputError

__all__ = [
    "check_finite",
    "check_int",
    "check_nonnegative",
    "check_optional_int",
    "check_positive",
    "check_range",
    "check_unix_time",
]

UNIX_TIME_MAX_S: Final = 32503680000.0  # 3000-01-01T00:00:00Z: the years 1970 to 2999
_INT_ALLOWED: Final = "a Python int (convert numpy integers with int())"


def check_int(name: str, value: object, lo: int, hi: int) -> int:
    """Return ``value`` if it is an ``int`` (not a ``bool``) in ``[lo, hi]``."""
    if type(value) is int and lo <= value <= hi:  # the common case, at once
        return value
    if isinstance(value, bool) or not isinstance(value, int):
        if isinstance(value, np.integer):
            raise InvalidInputError(name, f"{_INT_ALLOWED} in {lo}..{hi}", value)
        raise InvalidInputError(name, f"an integer in {lo}..{hi}", value)
    if value < lo or value > hi:
        raise InvalidInputError(name, f"in {lo}..{hi}", value)
    return value


def check_optional_int(name: str, value: object, lo: int, hi: int) -> int | None:
    """Like :func:`check_int`, but ``None`` passes through."""
    if value is None:
        return None
    return check_int(name, value, lo, hi)


def _as_float(name: str, value: object, allowed: str) -> float:
    # Python int and float, and numpy real scalars (np.float64 is a float already); never
    # bool or numpy.bool_ (neither is a number in the J2735 sense).
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise InvalidInputError(name, allowed, value)
    return float(value)


def check_finite(name: str, value: object) -> float:
    """Return ``value`` as a float if it is a finite real number."""
    x = _as_float(name, value, "a finite number")
    if not math.isfinite(x):
        raise InvalidInputError(name, "a finite number", value)
    return x


def check_nonnegative(name: str, value: object) -> float:
    """Return ``value`` as a float if it is finite and ``>= 0``."""
    x = _as_float(name, value, "a finite number >= 0")
    if not (math.isfinite(x) and x >= 0.0):
        raise InvalidInputError(name, "a finite number >= 0", value)
    return x


def check_positive(name: str, value: object) -> float:
    """Return ``value`` as a float if it is finite and ``> 0``."""
    x = _as_float(name, value, "a finite number > 0")
    if not (math.isfinite(x) and x > 0.0):
        raise InvalidInputError(name, "a finite number > 0", value)
    return x


def check_range(name: str, value: object, lo: float, hi: float, *, hi_open: bool = False) -> float:
    """Return ``value`` as a float if it lies in ``[lo, hi]`` (or ``[lo, hi)``)."""
    # The hot path builds no message: the allowed range is only formatted on failure.
    if type(value) is float or (type(value) is int):
        x = float(value)
        if (lo <= x < hi if hi_open else lo <= x <= hi) and math.isfinite(x):
            return x
    bracket = ")" if hi_open else "]"
    allowed = f"a finite number in [{lo}, {hi}{bracket}"
    x = _as_float(name, value, allowed)
    inside = lo <= x < hi if hi_open else lo <= x <= hi
    if not (math.isfinite(x) and inside):
        raise InvalidInputError(name, allowed, value)
    return x


def check_unix_time(name: str, value: object) -> float:
    """Return ``value`` as a float if it is a UNIX time in the years 1970 to 2999,
    ``[0, 32503680000)`` s: the range :func:`~glosa_core.timemark.message_time_unix`
    resolves message times in (a clock outside it is broken, not a time to compute with).
    """
    if type(value) is float and 0.0 <= value < UNIX_TIME_MAX_S:
        return value  # the 10 Hz path: no message built
    x = _as_float(name, value, "a UNIX time in the years 1970..2999, [0, 32503680000) s")
    if not 0.0 <= x < UNIX_TIME_MAX_S:
        raise InvalidInputError(
            name, "a UNIX time in the years 1970..2999, [0, 32503680000) s", value
        )
    return x
