"""A speed profile to follow, for automated vehicles (``docs/algorithms.md``, rows G20..G20e).

The band of :mod:`glosa_core.glosa` is for a driver: one speed to hold until the line.
A car that slowed for a green then crosses the line slowly and speeds up after it. The
paper names automated speed-profile following as future work ("speed profile following"
in its testbed section, "autonomous vehicles ... follow the optimized speed much more
accurately" in its GLOSA section); this module is glosa_core's profile, beyond the
paper.

The profile arrives at the stop line at a given time ``T`` (from the advice: the
arrival time of its ``advised_speed_mps``, the earliest arrival inside the arrival
window, after the margins and the queue) and crosses it at the highest speed ``w <=
v_lim`` it can. It is piecewise-constant acceleration, at most three segments:

1. change from the current speed ``v`` to a cruise speed ``u`` at the comfortable rate
   (``B`` slowing down, ``A`` speeding up);
2. hold ``u`` for ``t_c >= 0``;
3. speed up from ``u`` to ``w`` at ``A``, reaching the line as ``w`` is reached.

``u >= v_min`` (the minimum advisory speed, as for the band), ``u <= w <= v_lim``.
Covering ``d`` in exactly ``T``, with ``r`` the rate of segment 1 and ``s = +1`` when
slowing down, ``-1`` when speeding up::

    d = u T + s (v - u)^2 / (2 r) + (w - u)^2 / (2 A)          (D)
    t_c = T - |v - u| / r - (w - u) / A >= 0                    (C)

(each speed change adds or removes a triangle over the line ``u T``). The distance of
(D) grows with ``u`` wherever ``t_c >= 0`` (its derivative in ``u`` is ``t_c``) and with
``w``, so the highest ``w`` is found by bisection on ``w`` and the cruise speed for it in
closed form. Pure: times are seconds from now, arguments in, result out.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass
from typing import Final, final

from glosa_core._check import check_finite, check_nonnegative, check_positive
from glosa_core._glosa_model import _check_options
from glosa_core._kinematics import arrival_time_s, target_speed_for_arrival_mps
from glosa_core.errors import InvalidInputError
from glosa_core.glosa import GlosaOptions, SpeedAdvice

__all__ = [
    "PROFILE_DISTANCE_TOLERANCE_M",
    "PROFILE_TIME_TOLERANCE_S",
    "ProfileReason",
    "ProfileSegment",
    "SpeedProfile",
    "profile_for_advice",
    "profile_speed_at_distance",
    "profile_speed_at_time",
    "speed_profile",
]

PROFILE_TIME_TOLERANCE_S: Final = 1e-6  # an exact profile ends within this of its target
PROFILE_DISTANCE_TOLERANCE_M: Final = 1e-6  # ... and this far from the stop line (1 micrometre)
_REL: Final = 1e-12  # relative slack of the bisection and of "no time left for a change"
_BISECTIONS: Final = 100


@enum.unique
class ProfileReason(enum.Enum):
    """What a :class:`SpeedProfile` is (rows G20..G20e of ``docs/algorithms.md``)."""

    ACCELERATE_TO_LINE = "accelerate-to-line"
    """G20: reaches the line at the target time, speeding up to it (``line_speed_mps >
    cruise_speed_mps``)."""
    HOLD_TO_LINE = "hold-to-line"
    """G20b: reaches the line at the target time holding its cruise speed (no room to
    speed up before the line: the cruise speed is the limit or the minimum advisory
    speed, or the target is the fastest arrival)."""
    LIMIT_ARRIVES_LATER = "limit-arrives-later"
    """G20c: the target time is earlier than the fastest arrival: change to the limit and
    hold it; arrives later than asked (``arrival_s > target_arrival_s``)."""
    SLOWEST_ARRIVES_EARLIER = "slowest-arrives-earlier"
    """G20d: even the minimum advisory speed reaches the line before the target time:
    change to it and hold it; arrives earlier than asked."""
    ADVISED_SPEED_HELD = "advised-speed-held"
    """G20e (:func:`profile_for_advice` only): no exact profile for the advice's arrival
    time: the advised speed, changed to and held, as the band advises it."""

    @property
    def is_exact(self) -> bool:
        """True when the profile reaches the line at the target time (G20, G20b)."""
        return self in (ProfileReason.ACCELERATE_TO_LINE, ProfileReason.HOLD_TO_LINE)


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class ProfileSegment:
    """Constant acceleration from ``start_s`` for ``duration_s``.

    Attributes
    ----------
    start_s : float
        Start, s from now, ``>= 0``.
    duration_s : float
        s, ``> 0``.
    start_distance_m : float
        Distance to the stop line at the start, m.
    start_speed_mps : float
        m/s, ``>= 0``.
    accel_mps2 : float
        m/s² (negative slowing down, 0 holding).
    """

    start_s: float
    duration_s: float
    start_distance_m: float
    start_speed_mps: float
    accel_mps2: float

    def __post_init__(self) -> None:
        check_nonnegative("start_s", self.start_s)
        check_positive("duration_s", self.duration_s)
        check_finite("start_distance_m", self.start_distance_m)
        check_nonnegative("start_speed_mps", self.start_speed_mps)
        check_finite("accel_mps2", self.accel_mps2)

    @property
    def end_s(self) -> float:
        """End, s from now."""
        return self.start_s + self.duration_s

    @property
    def end_speed_mps(self) -> float:
        """Speed at the end, m/s (never below 0)."""
        return max(0.0, self.start_speed_mps + self.accel_mps2 * self.duration_s)

    @property
    def end_distance_m(self) -> float:
        """Distance to the stop line at the end, m."""
        t = self.duration_s
        return self.start_distance_m - (self.start_speed_mps * t + 0.5 * self.accel_mps2 * t * t)


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class SpeedProfile:
    """Result of :func:`speed_profile` and :func:`profile_for_advice`.

    Attributes
    ----------
    reason : ProfileReason
        Which row gave it; ``reason.is_exact`` when it reaches the line at the target time.
    segments : tuple of ProfileSegment
        In time order, each starting where the one before ends (at least one); the
        last ends at the stop line.
    cruise_speed_mps : float
        ``u``: the speed of segment 2 (reached at ``cruise_from_m``), m/s.
    cruise_from_m : float
        Distance to the line where ``u`` is reached, m (the start distance when the
        vehicle already drives ``u``).
    line_speed_mps : float
        ``w``, the target speed: the speed at the stop line, m/s, ``<= v_lim``.
    accelerate_from_m : float
        Distance to the line where the final speeding-up from ``u`` to ``w`` at ``A``
        starts, m (0 when there is none: G20b..G20e).
    target_arrival_s : float
        The arrival time asked for, s from now.
    arrival_s : float
        When the profile reaches the line, s from now (``== target_arrival_s`` within
        :data:`PROFILE_TIME_TOLERANCE_S` when exact).
    """

    reason: ProfileReason
    segments: tuple[ProfileSegment, ...]
    cruise_speed_mps: float
    cruise_from_m: float
    line_speed_mps: float
    accelerate_from_m: float
    target_arrival_s: float
    arrival_s: float

    def __post_init__(self) -> None:
        if not isinstance(self.reason, ProfileReason):
            raise InvalidInputError("reason", "a ProfileReason", self.reason)
        if not self.segments or not all(isinstance(s, ProfileSegment) for s in self.segments):
            raise InvalidInputError(
                "segments", "a non-empty tuple of ProfileSegment", self.segments
            )
        check_nonnegative("cruise_speed_mps", self.cruise_speed_mps)
        check_nonnegative("line_speed_mps", self.line_speed_mps)
        check_finite("cruise_from_m", self.cruise_from_m)
        check_finite("accelerate_from_m", self.accelerate_from_m)
        check_nonnegative("target_arrival_s", self.target_arrival_s)
        check_nonnegative("arrival_s", self.arrival_s)

    @property
    def start_distance_m(self) -> float:
        """Distance to the line at time 0, m."""
        return self.segments[0].start_distance_m

    @property
    def start_speed_mps(self) -> float:
        """Speed at time 0, m/s."""
        return self.segments[0].start_speed_mps


# ---------------------------------------------------------------------------------------
# Scalar core (checked arguments: d > 0, v >= 0, T >= 0, 0 < v_min, v_lim > 0, A, B > 0)
# ---------------------------------------------------------------------------------------


def _segments(
    d: float, v: float, pieces: tuple[tuple[float, float], ...]
) -> tuple[ProfileSegment, ...]:
    # pieces: (duration, acceleration), zero durations dropped.
    out: list[ProfileSegment] = []
    t = 0.0
    x = d
    speed = v
    for duration, accel in pieces:
        if duration <= 0.0:
            continue
        seg = ProfileSegment(
            start_s=t,
            duration_s=duration,
            start_distance_m=x,
            start_speed_mps=speed,
            accel_mps2=accel,
        )
        out.append(seg)
        t = seg.end_s
        x = seg.end_distance_m
        speed = seg.end_speed_mps
    return tuple(out)


def _hold(
    d: float, v: float, u: float, a: float, b: float, target: float, reason: ProfileReason
) -> SpeedProfile:
    # Change from v to u at a (up) or b (down), then hold u: the band's way of driving.
    # The line may come during the change (then it ends there, below or above u).
    arrival = arrival_time_s(d, v, u, a, b)
    rate = a if u >= v else -b
    change_s = abs(u - v) / (a if u >= v else b)
    change_m = abs(u * u - v * v) / (2.0 * (a if u >= v else b))
    if change_m >= d:  # the line during the change: one segment, ending there
        line = math.sqrt(max(0.0, v * v + 2.0 * rate * d))
        return SpeedProfile(
            reason=reason,
            segments=_segments(d, v, ((arrival, rate),)),
            cruise_speed_mps=line,
            cruise_from_m=0.0,
            line_speed_mps=line,
            accelerate_from_m=0.0,
            target_arrival_s=target,
            arrival_s=arrival,
        )
    return SpeedProfile(
        reason=reason,
        segments=_segments(d, v, ((change_s, rate), (arrival - change_s, 0.0))),
        cruise_speed_mps=u,
        cruise_from_m=d - change_m,
        line_speed_mps=u,
        accelerate_from_m=0.0,
        target_arrival_s=target,
        arrival_s=arrival,
    )


def _cruise_time(v: float, u: float, w: float, t: float, a: float, b: float) -> float:
    # (C): the time left for the cruise.
    first = (v - u) / b if u <= v else (u - v) / a
    return t - first - (w - u) / a


def _distance(v: float, u: float, w: float, t: float, a: float, b: float) -> float:
    # (D): the distance covered in t by change to u, cruise, speed up to w.
    first = (v - u) * (v - u) / (2.0 * b) if u <= v else -(u - v) * (u - v) / (2.0 * a)
    return u * t + first + (w - u) * (w - u) / (2.0 * a)


def _lowest_cruise(v: float, w: float, t: float, a: float, b: float, v_min: float) -> float:
    # The lowest cruise speed u in [v_min, w] with t_c >= 0 (t_c is non-decreasing in u);
    # math.inf when there is none.
    if _cruise_time(v, w, w, t, a, b) < -_REL * max(1.0, t):
        return math.inf
    u0 = (v / b + w / a - t) / (1.0 / b + 1.0 / a)  # t_c = 0 on the slowing-down branch
    u = max(v_min, u0)
    return u if u <= w else math.inf


def _cruise_for(d: float, v: float, w: float, t: float, a: float, b: float, lo: float) -> float:
    # The cruise speed u in [lo, w] whose distance (D) is d (it grows with u there).
    if lo < v and (v >= w or _distance(v, v, w, t, a, b) >= d):
        # Slowing down to u <= v: u^2 (a + b) / (2ab) + u (t - v/b - w/a)
        # + v^2/(2b) + w^2/(2a) - d = 0, the larger root (where (D) grows), in the form
        # without cancellation (the product of the roots is qc / qa).
        qa = (a + b) / (2.0 * a * b)
        qb = t - v / b - w / a
        qc = v * v / (2.0 * b) + w * w / (2.0 * a) - d
        disc = math.sqrt(max(0.0, qb * qb - 4.0 * qa * qc))
        if qb < 0.0:
            u = (-qb + disc) / (2.0 * qa)
        else:
            u = -2.0 * qc / (qb + disc) if qb + disc > 0.0 else 0.0
        return min(max(u, lo), min(v, w))
    # Speeding up to u > v: the squares cancel, (D) is
    # u (t - (w - v) / a) + (w^2 - v^2) / (2a), linear in u.
    lo = max(lo, v)
    den = t - (w - v) / a
    if den <= 0.0:
        return lo  # all of t speeding up: any u of the branch, the same distance
    u = (d - (w * w - v * v) / (2.0 * a)) / den
    return min(max(u, lo), w)


def _reachable(d: float, v: float, w: float, t: float, a: float, b: float, v_min: float) -> bool:
    # Some cruise speed in [v_min, w] covers d in t with line speed w: the lowest one
    # covers no more than d (the highest, u = w, covers at least d for w >= the hold speed).
    lo = _lowest_cruise(v, w, t, a, b, v_min)
    return lo != math.inf and _distance(v, lo, w, t, a, b) <= d * (1.0 + _REL)


def _profile(
    d: float, v: float, t: float, v_lim: float, a: float, b: float, v_min: float
) -> SpeedProfile:
    t_fast = arrival_time_s(d, v, v_lim, a, b)
    slack = _REL * max(1.0, t)
    if t < t_fast - PROFILE_TIME_TOLERANCE_S:
        return _hold(d, v, v_lim, a, b, t, ProfileReason.LIMIT_ARRIVES_LATER)
    if t <= t_fast + slack:
        return _hold(d, v, v_lim, a, b, t, ProfileReason.HOLD_TO_LINE)
    floor = min(v_min, v_lim)
    t_slow = arrival_time_s(d, v, floor, a, b)
    if t > t_slow + PROFILE_TIME_TOLERANCE_S:
        return _hold(d, v, floor, a, b, t, ProfileReason.SLOWEST_ARRIVES_EARLIER)
    if t >= t_slow - slack:
        w_lo = floor
    else:
        w_lo = min(max(target_speed_for_arrival_mps(d, v, t, a, b), floor), v_lim)
    if _lowest_cruise(v, w_lo, t, a, b, floor) == math.inf:
        return _hold(d, v, w_lo, a, b, t, ProfileReason.HOLD_TO_LINE)  # rounding only
    if _reachable(d, v, v_lim, t, a, b, floor):
        w = v_lim
    else:  # the highest line speed: bisection (reachable is monotone in w)
        lo_w, hi_w = w_lo, v_lim
        for _ in range(_BISECTIONS):
            mid = 0.5 * (lo_w + hi_w)
            if _reachable(d, v, mid, t, a, b, floor):
                lo_w = mid
            else:
                hi_w = mid
            if hi_w - lo_w <= _REL * v_lim:
                break
        w = lo_w
    lowest = _lowest_cruise(v, w, t, a, b, floor)
    u = _cruise_for(d, v, w, t, a, b, lowest)
    return _build(d, v, u, w, t, a, b)


def _build(d: float, v: float, u: float, w: float, t: float, a: float, b: float) -> SpeedProfile:
    first_s = (v - u) / b if u <= v else (u - v) / a
    first_rate = -b if u <= v else a
    last_s = (w - u) / a
    cruise_s = max(0.0, t - first_s - last_s)
    segs = _segments(d, v, ((first_s, first_rate), (cruise_s, 0.0), (last_s, a)))
    first_m = abs(v * v - u * u) / (2.0 * (b if u <= v else a))
    last_m = (w * w - u * u) / (2.0 * a)
    speeds_up = last_s > 0.0 and w > u * (1.0 + _REL)
    return SpeedProfile(
        reason=ProfileReason.ACCELERATE_TO_LINE if speeds_up else ProfileReason.HOLD_TO_LINE,
        segments=segs,
        cruise_speed_mps=u,
        cruise_from_m=d - first_m,
        line_speed_mps=w,
        accelerate_from_m=last_m if speeds_up else 0.0,
        target_arrival_s=t,
        arrival_s=segs[-1].end_s,
    )


# ---------------------------------------------------------------------------------------
# Public, checked
# ---------------------------------------------------------------------------------------


def speed_profile(
    distance_m: float,
    speed_mps: float,
    arrival_s: float,
    *,
    speed_limit_mps: float,
    options: GlosaOptions | None = None,
) -> SpeedProfile:
    """The profile that reaches the stop line at ``arrival_s`` at the highest speed.

    Parameters
    ----------
    distance_m : float
        Distance to the stop line, m, finite ``> 0``.
    speed_mps : float
        Current speed, m/s, finite ``>= 0``.
    arrival_s : float
        When to reach the line, s from now, finite ``>= 0``.
    speed_limit_mps : float
        No segment is above it (unless the vehicle is already faster), m/s, finite ``> 0``.
    options : GlosaOptions, optional
        ``accel_mps2`` (``A``), ``decel_mps2`` (``B``) and ``min_advisory_speed_mps``
        (the lowest cruise speed, ``v_min``); default :meth:`GlosaOptions.road`.

    Returns
    -------
    SpeedProfile
        G20 or G20b when the line can be reached at ``arrival_s``; else G20c (too early: the
        limit, arriving later) or G20d (too late: the minimum advisory speed, arriving
        earlier). The times of an exact profile are within
        :data:`PROFILE_TIME_TOLERANCE_S`, its end within
        :data:`PROFILE_DISTANCE_TOLERANCE_M` of the line.

    Raises
    ------
    InvalidInputError
        For arguments outside the ranges above.

    Examples
    --------
    500 m at the limit (13.9 m/s), to arrive in 50 s: slow to a cruise, then speed up
    so that the line is crossed at the limit.

    >>> p = speed_profile(500.0, 13.9, 50.0, speed_limit_mps=13.9)
    >>> p.reason.value, round(p.cruise_speed_mps, 2), p.line_speed_mps
    ('accelerate-to-line', 9.71, 13.9)
    >>> round(p.accelerate_from_m, 1), round(p.arrival_s, 6)
    (49.5, 50.0)
    """
    d = check_positive("distance_m", distance_m)
    v = check_nonnegative("speed_mps", speed_mps)
    t = check_nonnegative("arrival_s", arrival_s)
    v_lim = check_positive("speed_limit_mps", speed_limit_mps)
    opt = GlosaOptions.road() if options is None else _check_options(options)
    return _profile(d, v, t, v_lim, opt.accel_mps2, opt.decel_mps2, opt.min_advisory_speed_mps)


def profile_for_advice(
    advice: SpeedAdvice,
    distance_m: float,
    speed_mps: float,
    *,
    speed_limit_mps: float,
    options: GlosaOptions | None = None,
    profile_options: GlosaOptions | None = None,
) -> SpeedProfile | None:
    """The profile for a :class:`~glosa_core.glosa.SpeedAdvice`: it reaches the line
    when the advised speed would (the earliest arrival in the arrival window, rows
    G16-G18), at the highest speed it can.

    The target time is the arrival time of ``advised_speed_mps`` from ``speed_mps``: with
    the speed change at ``A``/``B`` (``options.use_acceleration``), else at constant
    speed. Where no exact profile exists (G20c, G20d: only with the constant-speed band, or
    other rates than the advice's), the advised speed changed to and held at the advice's
    rates (G20e, ``ADVISED_SPEED_HELD``). ``None`` without a band. Arguments as for
    :func:`speed_profile`; ``options`` the advice's (they give the arrival time);
    ``profile_options`` the profile's rates and minimum speed where they differ (say a
    gentler deceleration an automated vehicle holds; default ``options``).

    Examples
    --------
    >>> from glosa_core.glosa import glosa_advice
    >>> from glosa_core.signal import SignalColor
    >>> o = GlosaOptions.road()
    >>> a = glosa_advice(SignalColor.RED, 300.0, 13.9, speed_limit_mps=13.9,
    ...                  min_end_s=30.0, max_end_s=30.0, green_s=30.0, options=o)
    >>> p = profile_for_advice(a, 300.0, 13.9, speed_limit_mps=13.9, options=o)
    >>> p.line_speed_mps > a.advised_speed_mps, round(p.arrival_s, 6)  # green + 1 s
    (True, 31.0)
    """
    if not isinstance(advice, SpeedAdvice):
        raise InvalidInputError("advice", "a SpeedAdvice", advice)
    d = check_positive("distance_m", distance_m)
    v = check_nonnegative("speed_mps", speed_mps)
    v_lim = check_positive("speed_limit_mps", speed_limit_mps)
    opt = GlosaOptions.road() if options is None else _check_options(options)
    own = opt if profile_options is None else _check_options(profile_options)
    target = advice.advised_speed_mps
    if target is None:
        return None
    a, b = opt.accel_mps2, opt.decel_mps2
    t = arrival_time_s(d, v, target, a, b) if opt.use_acceleration else d / target
    if t == math.inf:
        return None
    profile = _profile(d, v, t, v_lim, own.accel_mps2, own.decel_mps2, own.min_advisory_speed_mps)
    if profile.reason.is_exact:
        return profile
    return _hold(d, v, target, a, b, t, ProfileReason.ADVISED_SPEED_HELD)


def _speed_at_time(profile: SpeedProfile, t: float) -> float:
    for seg in profile.segments:
        if t < seg.end_s:
            return max(0.0, seg.start_speed_mps + seg.accel_mps2 * (t - seg.start_s))
    return profile.segments[-1].end_speed_mps


def profile_speed_at_time(profile: SpeedProfile, time_s: float) -> float:
    """The profile's speed ``time_s`` from now, m/s (after its end, the speed at the
    line).

    ``time_s`` finite ``>= 0``. The speed is continuous in time (segments join).

    >>> p = speed_profile(500.0, 13.9, 50.0, speed_limit_mps=13.9)
    >>> round(profile_speed_at_time(p, 1.0), 6)  # slowing down at 1.5 m/s^2
    12.4
    """
    if not isinstance(profile, SpeedProfile):
        raise InvalidInputError("profile", "a SpeedProfile", profile)
    return _speed_at_time(profile, check_nonnegative("time_s", time_s))


def profile_speed_at_distance(profile: SpeedProfile, distance_m: float) -> float:
    """The profile's speed where the vehicle is ``distance_m`` from the stop line, m/s:
    ``v^2 = v_s^2 + 2 a s`` in the segment that covers it (``s`` covered in it).

    ``distance_m`` finite and at most the profile's start distance; at or past the line
    (``<= 0``) the speed at the line.

    >>> p = speed_profile(500.0, 13.9, 50.0, speed_limit_mps=13.9)
    >>> round(profile_speed_at_distance(p, 0.0), 6), profile_speed_at_distance(p, 500.0)
    (13.9, 13.9)
    """
    if not isinstance(profile, SpeedProfile):
        raise InvalidInputError("profile", "a SpeedProfile", profile)
    x = check_finite("distance_m", distance_m)
    if x > profile.start_distance_m:
        raise InvalidInputError(
            "distance_m", f"<= the profile's start distance ({profile.start_distance_m!r})", x
        )
    for seg in profile.segments:
        if x >= seg.end_distance_m:
            s = seg.start_distance_m - x
            return math.sqrt(max(0.0, seg.start_speed_mps**2 + 2.0 * seg.accel_mps2 * s))
    return profile.line_speed_mps
