"""Drivers who cannot or will not follow the advice (``docs/algorithms.md``, row G19).

A band the vehicle does not drive is worse than none: the driver is told a speed, keeps
below it, and stops at the red all the same. :func:`follow_update` watches the speed
against the band's lower edge: when the vehicle has stayed more than ``tolerance_mps``
below it, without speeding up, for ``after_s`` seconds, the driver is taken not to follow,
and from then on the advice is planned for the speed the vehicle drives (``cap_mps``:
the highest speed seen since), so it targets a green the vehicle can
make at that speed, or gives none. Call it once per fix; start with ``FollowMemory()``
for each approach. Pure: times are arguments.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Final, final

from glosa_core._check import check_finite, check_nonnegative, check_positive
from glosa_core.errors import InvalidInputError

__all__ = [
    "DEFAULT_FOLLOW_TOLERANCE_MPS",
    "DEFAULT_NOT_FOLLOWING_AFTER_S",
    "NOT_OBSERVED",
    "FollowMemory",
    "follow_update",
    "planning_limit_mps",
]

DEFAULT_FOLLOW_TOLERANCE_MPS: Final = 1.0  # 3.6 km/h: speedometer and GNSS spread
DEFAULT_NOT_FOLLOWING_AFTER_S: Final = 3.0  # about two glances at the display
_RISING_MPS: Final = 0.05  # a speed rising by more than this between fixes is "speeding up"


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class FollowMemory:
    """What :func:`follow_update` carries from fix to fix.

    ``below_since_unix_s``: since when the vehicle has been below the band (``None``: it
    is not); ``last_speed_mps``: the speed at the previous fix; ``cap_mps``: once the
    driver is taken not to follow, the speed the advice is planned for (``None`` before).
    """

    below_since_unix_s: float | None = None
    last_speed_mps: float | None = None
    cap_mps: float | None = None


NOT_OBSERVED: Final = FollowMemory()
"""Nothing observed yet."""


def follow_update(
    memory: FollowMemory,
    time_unix_s: float,
    speed_mps: float,
    band_min_mps: float | None,
    *,
    tolerance_mps: float = DEFAULT_FOLLOW_TOLERANCE_MPS,
    after_s: float = DEFAULT_NOT_FOLLOWING_AFTER_S,
) -> FollowMemory:
    """The memory after one fix, given the lower edge of the band shown at the previous
    fix (``None``: no band was shown).

    Examples
    --------
    >>> m = FollowMemory()
    >>> for t in range(5):  # 6 m/s against a band from 10 m/s, for 4 s
    ...     m = follow_update(m, float(t), 6.0, 10.0)
    >>> m.cap_mps
    6.0
    """
    if not isinstance(memory, FollowMemory):
        raise InvalidInputError("memory", "a FollowMemory", memory)
    t = check_finite("time_unix_s", time_unix_s)
    v = check_nonnegative("speed_mps", speed_mps)
    lo = None if band_min_mps is None else check_positive("band_min_mps", band_min_mps)
    tol = check_nonnegative("tolerance_mps", tolerance_mps)
    wait = check_nonnegative("after_s", after_s)
    since, cap = _follow_step(
        memory.below_since_unix_s, memory.last_speed_mps, memory.cap_mps, t, v, lo, tol, wait
    )
    return FollowMemory(below_since_unix_s=since, last_speed_mps=v, cap_mps=cap)


def _follow_step(
    below_since: float | None,
    last_speed: float | None,
    cap: float | None,
    t: float,
    v: float,
    lo: float | None,
    tol: float,
    wait: float,
) -> tuple[float | None, float | None]:
    """:func:`follow_update` on the memory's fields, already checked as it checks them:
    the new ``(below_since_unix_s, cap_mps)`` (``last_speed_mps`` becomes ``v``). The
    application layer's per-fix path, which carries the three fields in its state."""
    if cap is not None:
        return None, max(cap, v)
    rising = last_speed is not None and v > last_speed + _RISING_MPS
    if lo is None or v >= lo - tol or rising:
        return None, None
    since = t if below_since is None else below_since
    if t - since >= wait:
        return None, v
    return since, None


def planning_limit_mps(memory: FollowMemory, speed_limit_mps: float) -> float:
    """The speed to plan the band for: the limit, or the driven speed once the driver is
    taken not to follow (never above the limit).

    >>> planning_limit_mps(FollowMemory(cap_mps=6.0), 13.9)
    6.0
    """
    if not isinstance(memory, FollowMemory):
        raise InvalidInputError("memory", "a FollowMemory", memory)
    limit = check_positive("speed_limit_mps", speed_limit_mps)
    return limit if memory.cap_mps is None else min(limit, memory.cap_mps)
