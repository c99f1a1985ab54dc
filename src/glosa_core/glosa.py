"""Green Light Optimized Speed Advisory (GLOSA): the paper's approach states, and a speed
band that goes beyond it.

Source: Kavas-Torris, Cantas, Gelbal, Guvenc, "Hardware-in-the-Loop and Road Testing of
RLVW and GLOSA Connected Vehicle Applications", section "Green Light Optimized Speed
Advisory" and the GLOSA scenarios. The paper names four approach states
(:class:`ApproachState`, with its numbers) and advises a minimum and a maximum speed to
pass at green; it does not print its flow chart, so the decision table below is
glosa_core's reading of its scenarios. The whole table, with formulas, is in
``docs/algorithms.md``.

The band. A green window ``[t_a, t_b]`` (seconds from now) is the time the signal is
green. A target speed ``u`` is in the band if the vehicle, at distance ``d``, reaches the
stop line at a time ``T(u)`` inside the window. Without acceleration (the paper),
``T(u) = d / u`` and the band is ``[d / t_b, d / t_a]``. With acceleration (beyond the
paper), the vehicle changes speed from ``v0`` to ``u`` at the comfortable rate, then
holds ``u``; ``T(u)`` is non-increasing in ``u`` and its inverse has a closed form (see
``docs/algorithms.md``). The band is then clamped to ``[min_advisory_speed_mps,
speed_limit_mps]``; it is empty when the clamped bounds cross.

The window. On green it is ``[0, end]``; on red ``[end, end + green_s]``; on yellow
``[end + red_s, end + red_s + green_s]``, with ``end`` the current phase's end time.
A caller-supplied ``next_green_s`` (from nextTime, or a later movement event) replaces the
derived green start on yellow and red. An unknown ``green_s`` gives an open window
(``t_b = inf``). Timing uncertainty (beyond the paper, :attr:`TimingPolicy.ROBUST`): the
window that is green for every end time in ``[minEndTime, maxEndTime]`` is tried first
(``[0, minEnd]`` on green; ``[maxEnd, minEnd + green_s]`` on red); if it gives no band, the
window for likelyTime, whose confidence the advice reports. The paper uses minEndTime as
exact (:attr:`TimingPolicy.MIN_END_TIME`); :meth:`GlosaOptions.paper` selects it and the
constant-speed band.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from glosa_core._check import (
    check_finite,
    check_nonnegative,
    check_positive,
    check_range,
)
from glosa_core._glosa_array import SpeedBandArrays, glosa_band_array
from glosa_core._glosa_model import (
    _DEFAULT_OPTIONS,
    DEFAULT_ACCEL_MPS2,
    DEFAULT_DECEL_MPS2,
    DEFAULT_MIN_ADVISORY_SPEED_MPS,
    DEFAULT_NEAR_LINE_M,
    DEFAULT_QUEUED_VEHICLE_SPACING_M,
    DEFAULT_SATURATION_HEADWAY_S,
    DEFAULT_STANDSTILL_SPEED_MPS,
    DEFAULT_STARTUP_LOST_TIME_S,
    DEFAULT_WARNING_MIN_ON_S,
    DEFAULT_WARNING_RELEASE_MARGIN_M,
    ROAD_ARRIVAL_MARGIN_END_S,
    ROAD_ARRIVAL_MARGIN_START_S,
    AdviceReason,
    ApproachState,
    GlosaOptions,
    SpeedAdvice,
    SpeedBand,
    TimingPolicy,
    _check_band,
    _check_options,
)
from glosa_core._kinematics import (
    arrival_time_s,
    check_color,
    check_optional_positive,
    check_time_or_none,
    target_speed_for_arrival_mps,
)
from glosa_core.errors import InvalidInputError
from glosa_core.rlvw import _warning
from glosa_core.signal import SignalColor

__all__ = [
    "DEFAULT_ACCEL_MPS2",
    "DEFAULT_DECEL_MPS2",
    "DEFAULT_MIN_ADVISORY_SPEED_MPS",
    "DEFAULT_NEAR_LINE_M",
    "DEFAULT_QUEUED_VEHICLE_SPACING_M",
    "DEFAULT_SATURATION_HEADWAY_S",
    "DEFAULT_STANDSTILL_SPEED_MPS",
    "DEFAULT_STARTUP_LOST_TIME_S",
    "DEFAULT_WARNING_MIN_ON_S",
    "DEFAULT_WARNING_RELEASE_MARGIN_M",
    "ROAD_ARRIVAL_MARGIN_END_S",
    "ROAD_ARRIVAL_MARGIN_START_S",
    "AdviceReason",
    "ApproachState",
    "GlosaOptions",
    "SpeedAdvice",
    "SpeedBand",
    "SpeedBandArrays",
    "TimingPolicy",
    "glosa_advice",
    "glosa_band",
    "glosa_band_array",
]

# The value classes name this module as theirs, as before they moved to _glosa_model: what
# pickle records, help() and the API reference show (through a `type`: mypyc refuses the
# assignment on the class).
_moved: type
for _moved in (AdviceReason, ApproachState, GlosaOptions, SpeedAdvice, SpeedBand, TimingPolicy):
    _moved.__module__ = __name__

# ---------------------------------------------------------------------------------------
# The band (scalar core)
# ---------------------------------------------------------------------------------------


def _band(
    d: float, v0: float, t_a: float, t_b: float, v_limit: float, opt: GlosaOptions
) -> tuple[float, float] | None:
    # Checked arguments: d > 0, v0 >= 0, t_a >= 0, t_b >= 0 (either may be inf). The band
    # as (min, max) speed: glosa_band wraps it into a SpeedBand, the advice copies it.
    v_min = opt.min_advisory_speed_mps
    if t_b < t_a or t_b == 0.0 or t_a == math.inf or v_limit < v_min:
        return None
    if not opt.use_acceleration:
        hi = v_limit if t_a == 0.0 else min(d / t_a, v_limit)  # arrive no earlier than t_a
        lo = v_min if t_b == math.inf else max(d / t_b, v_min)  # arrive no later than t_b
    else:
        a = opt.accel_mps2
        b = opt.decel_mps2
        t_fast = arrival_time_s(d, v0, v_limit, a, b)  # T is non-increasing in the target
        t_slow = arrival_time_s(d, v0, v_min, a, b)
        if t_fast >= t_a:
            hi = v_limit
        elif t_slow < t_a:
            return None
        else:
            hi = target_speed_for_arrival_mps(d, v0, t_a, a, b)
        if t_slow <= t_b:
            lo = v_min
        elif t_fast > t_b:
            return None
        else:
            lo = target_speed_for_arrival_mps(d, v0, t_b, a, b)
        hi = min(hi, v_limit)
        lo = max(lo, v_min)
    if lo > hi:
        return None
    _check_band(lo, hi)  # SpeedBand's invariant (NaN too)
    return (lo, hi)


def _check_window(t_a: object, t_b: object) -> tuple[float, float]:
    a = check_range("window_start_s", t_a, 0.0, math.inf) if t_a != math.inf else math.inf
    b = check_range("window_end_s", t_b, 0.0, math.inf) if t_b != math.inf else math.inf
    return a, b


def glosa_band(
    distance_m: float,
    speed_mps: float,
    window_start_s: float,
    window_end_s: float,
    *,
    speed_limit_mps: float,
    options: GlosaOptions = _DEFAULT_OPTIONS,
) -> SpeedBand | None:
    """The band of target speeds that reach the stop line inside a green window.

    Parameters
    ----------
    distance_m : float
        Distance to the stop line, m, finite ``> 0``.
    speed_mps : float
        Current speed, m/s, finite ``>= 0`` (used with acceleration only).
    window_start_s, window_end_s : float
        The green window, seconds from now, ``>= 0``; either may be ``math.inf``.
    speed_limit_mps : float
        Upper clamp, m/s, finite ``> 0``.
    options : GlosaOptions, optional
        Acceleration model and minimum advisory speed.

    Returns
    -------
    SpeedBand or None
        ``None`` when no speed in ``[min advisory, limit]`` arrives inside the window.

    Raises
    ------
    InvalidInputError
        For arguments outside the ranges above.

    Examples
    --------
    200 m to go, green from 10 s to 40 s, at constant speed (the paper):

    >>> glosa_band(200.0, 10.0, 10.0, 40.0, speed_limit_mps=25.0, options=GlosaOptions.paper())
    SpeedBand(min_speed_mps=5.0, max_speed_mps=20.0)
    """
    d = check_positive("distance_m", distance_m)
    v0 = check_nonnegative("speed_mps", speed_mps)
    t_a, t_b = _check_window(window_start_s, window_end_s)
    v_limit = check_positive("speed_limit_mps", speed_limit_mps)
    band = _band(d, v0, t_a, t_b, v_limit, _check_options(options))
    return None if band is None else SpeedBand(min_speed_mps=band[0], max_speed_mps=band[1])


# ---------------------------------------------------------------------------------------
# The advice
# ---------------------------------------------------------------------------------------


# A green window to try: (start_s, end_s, reason), seconds from now (private; a plain
# tuple, built several times per fix on the application's path).
_Window = tuple[float, float, AdviceReason]


def _candidate_windows(
    color: SignalColor,
    min_end: float,
    max_end: float | None,
    likely_end: float | None,
    next_green: float | None,
    red: float | None,
    green: float | None,
    policy: TimingPolicy,
) -> list[_Window]:
    # The windows to try, best first. Called with min_end >= 0, and for yellow with
    # next_green or red known.
    robust = policy is TimingPolicy.ROBUST
    if color is SignalColor.GREEN:
        first = (
            AdviceReason.BAND_FOR_ALL_SWITCH_TIMES if robust else AdviceReason.BAND_FOR_MIN_END_TIME
        )
        out = [(0.0, min_end, first)]
        if robust and likely_end is not None:
            out.append((0.0, likely_end, AdviceReason.BAND_FOR_LIKELY_TIME))
        if next_green is not None and next_green >= min_end:
            # This green cannot be made: the following one, its start taken as exact.
            g = math.inf if green is None else green
            out.append((next_green, next_green + g, AdviceReason.BAND_FOR_FOLLOWING_GREEN))
        return out
    g = math.inf if green is None else green
    if next_green is not None:
        return [(next_green, next_green + g, AdviceReason.BAND_FOR_NEXT_GREEN_TIME)]
    offset = red if color is SignalColor.YELLOW and red is not None else 0.0
    if not robust:
        return [(min_end + offset, min_end + offset + g, AdviceReason.BAND_FOR_MIN_END_TIME)]
    out = []
    if max_end is not None:
        out.append((max_end + offset, min_end + offset + g, AdviceReason.BAND_FOR_ALL_SWITCH_TIMES))
    if likely_end is not None:
        out.append(
            (likely_end + offset, likely_end + offset + g, AdviceReason.BAND_FOR_LIKELY_TIME)
        )
    return out


def _earliest_green(
    color: SignalColor,
    min_end: float | None,
    next_green: float | None,
    red: float | None,
) -> float | None:
    # Seconds until the earliest possible green start, for display; None where unknown.
    if color is SignalColor.GREEN:
        return None
    if next_green is not None:
        return next_green if next_green >= 0.0 else None
    if min_end is None or min_end < 0.0:
        return None
    if color is SignalColor.RED:
        return min_end
    return None if red is None else min_end + red


def _timing_problem(
    color: SignalColor, min_end: float | None, next_green: float | None, red: float | None
) -> AdviceReason | None:
    # Why no window can be built, or None when one can.
    if min_end is None:
        return AdviceReason.TIMING_UNKNOWN
    if min_end < 0.0:
        return AdviceReason.TIMING_STALE
    if color is not SignalColor.GREEN and next_green is not None and next_green < 0.0:
        return AdviceReason.TIMING_STALE
    if color is SignalColor.YELLOW and next_green is None and red is None:
        return AdviceReason.TIMING_UNKNOWN
    return None


def _no_band(
    state: ApproachState, reason: AdviceReason, time_to_green_s: float | None, warning: bool
) -> SpeedAdvice:
    return SpeedAdvice(
        state=state,
        reason=reason,
        min_speed_mps=None,
        max_speed_mps=None,
        time_to_green_s=time_to_green_s,
        rlvw_warning=warning,
    )


def glosa_advice(
    color: SignalColor,
    distance_m: float,
    speed_mps: float,
    *,
    speed_limit_mps: float,
    min_end_s: float | None,
    max_end_s: float | None = None,
    likely_end_s: float | None = None,
    likely_confidence: float | None = None,
    next_green_s: float | None = None,
    yellow_s: float | None = None,
    red_s: float | None = None,
    green_s: float | None = None,
    later_greens: Sequence[tuple[float, float]] = (),
    predicted_greens: Sequence[tuple[float, float]] = (),
    queue_length_m: float | None = None,
    options: GlosaOptions = _DEFAULT_OPTIONS,
) -> SpeedAdvice:
    """The approach state and advised speed band for one vehicle and one signal.

    Parameters
    ----------
    color : SignalColor
        Colour of the movement the vehicle's lane connects to.
    distance_m : float
        Distance to the stop line, m, finite; ``<= 0`` is at or past it.
    speed_mps : float
        Current speed, m/s, finite ``>= 0``.
    speed_limit_mps : float
        Upper clamp of the band, m/s, finite ``> 0``.
    min_end_s, max_end_s, likely_end_s : float or None
        minEndTime, maxEndTime, likelyTime of the current phase, seconds from now
        (:func:`~glosa_core.timemark.seconds_until`). ``None`` unknown, ``math.inf``
        indefinite, negative stale. Where given, ``min_end_s <= likely_end_s <=
        max_end_s``.
    likely_confidence : float or None, optional
        Probability (0..1) that likelyTime is right
        (:func:`~glosa_core.signal.time_interval_confidence_probability`).
    next_green_s : float or None, optional
        Seconds from now until the next green starts, where the caller knows it (nextTime,
        or a later movement event). On yellow and red it replaces the derived start, as
        an exact time. On green it is the *following* green's start: where no band reaches
        the line in this green, the band for the following green (with ``green_s``) is
        advised, reason ``BAND_FOR_FOLLOWING_GREEN`` (beyond the paper).
    yellow_s : float or None, optional
        Yellow duration, s, ``>= 0``; only for the paper's warning on green, equation (1)
        (``None`` counts as 0, as the paper allows).
    red_s : float or None, optional
        Duration of the red that follows the current yellow, s, ``>= 0``; lets the green
        start be derived on yellow.
    green_s : float or None, optional
        Duration of the next green, s, ``> 0``; ``None`` leaves the window open-ended.
    later_greens : sequence of (float, float), optional
        Greens after the one the window table targets (on green: after the following
        green), as ``(start, end)`` seconds from now, from later MovementEvents: ``0 <=
        start <= end`` (``end`` may be ``math.inf``), starts non-decreasing. Tried in order
        where the table's windows give no band (row G15b, ``BAND_FOR_LATER_GREEN``).
    predicted_greens : sequence of (float, float), optional
        Greens predicted from the observed cycle
        (:func:`~glosa_core.timing.predict_green_windows`), in the same form; tried after
        every announced green (row G15c, ``BAND_FOR_PREDICTED_GREEN``).
    queue_length_m : float or None, optional
        Length of the queue ahead on the lane, m, finite ``0..10000``
        (:attr:`~glosa_core.spat.ConnectionManeuverAssist.queue_length_m`); ``None``
        unknown (no queue model). The arrival window of a green starts after the queue,
        ``ceil(queue_length_m / queued_vehicle_spacing_m)`` vehicles, has discharged
        (row G17).
    options : GlosaOptions, optional
        Timing policy, acceleration model and thresholds.

    Returns
    -------
    SpeedAdvice
        The first matching row of the decision table (``docs/algorithms.md``, rows
        G1..G14):

        * G1 dark, flashing or unknown colour: NO_RECOMMENDATION, SIGNAL_NOT_TIMED;
        * G2 ``distance_m <= 0``: NO_RECOMMENDATION, PAST_STOP_LINE;
        * G3, G4 red and :func:`~glosa_core.rlvw.rlvw_warning` (with ``min_end_s``):
          RLVW, with the band that avoids the red where one exists;
        * G5 red, at rest near the line: WAITING_FOR_GREEN;
        * G6 green, at rest near the line: NO_RECOMMENDATION;
        * G7, G8 timing unknown or stale: NO_RECOMMENDATION;
        * G9..G13, G15..G15c a band from the first window that has one (the table's,
          then the following, later and predicted greens): SPEED_ADVISORY;
        * G14 otherwise NO_RECOMMENDATION, NO_FEASIBLE_BAND.

        Every band is for the arrival window (G16, G17) and carries the speed to follow,
        ``advised_speed_mps`` (G18).

    Raises
    ------
    InvalidInputError
        For arguments outside the ranges above, or end times out of order.

    Examples
    --------
    GLOSA scenario 2: slow on green, 120 m to go, 12 s of green left: at 4 m/s the
    vehicle would need 30 s, so the advice is a minimum speed.

    >>> a = glosa_advice(SignalColor.GREEN, 120.0, 4.0, speed_limit_mps=13.9,
    ...                  min_end_s=12.0, options=GlosaOptions.paper())
    >>> a.state, a.min_speed_mps, a.max_speed_mps
    (<ApproachState.SPEED_ADVISORY: 3>, 10.0, 13.9)
    """
    c = check_color("color", color)
    d = check_finite("distance_m", distance_m)
    v = check_nonnegative("speed_mps", speed_mps)
    v_limit = check_positive("speed_limit_mps", speed_limit_mps)
    t_min = check_time_or_none("min_end_s", min_end_s)
    t_max = check_time_or_none("max_end_s", max_end_s)
    t_likely = check_time_or_none("likely_end_s", likely_end_s)
    t_next = check_time_or_none("next_green_s", next_green_s)
    conf = (
        None
        if likely_confidence is None
        else check_range("likely_confidence", likely_confidence, 0.0, 1.0)
    )
    t_y = None if yellow_s is None else check_nonnegative("yellow_s", yellow_s)
    t_red = None if red_s is None else check_nonnegative("red_s", red_s)
    t_green = check_optional_positive("green_s", green_s)
    opt = _check_options(options)
    later = _check_greens("later_greens", later_greens)
    predicted = _check_greens("predicted_greens", predicted_greens)
    queue = (
        None
        if queue_length_m is None
        else _queued_vehicles(check_range("queue_length_m", queue_length_m, 0.0, 10000.0), opt)
    )
    if t_min is not None and t_max is not None and t_max < t_min:
        raise InvalidInputError("max_end_s", f">= min_end_s ({t_min!r})", t_max)
    if t_min is not None and t_likely is not None and t_likely < t_min:
        raise InvalidInputError("likely_end_s", f">= min_end_s ({t_min!r})", t_likely)
    if t_max is not None and t_likely is not None and t_likely > t_max:
        raise InvalidInputError("likely_end_s", f"<= max_end_s ({t_max!r})", t_likely)
    return _advice(
        c,
        d,
        v,
        v_limit,
        t_min,
        t_max,
        t_likely,
        t_next,
        conf,
        t_y,
        t_red,
        t_green,
        opt,
        later=later,
        predicted=predicted,
        queue=queue,
    )


def _queued_vehicles(length_m: float, opt: GlosaOptions) -> int:
    """Vehicles in a queue of ``length_m`` (row G17): each takes
    ``queued_vehicle_spacing_m``; a part of one counts as one."""
    return math.ceil(length_m / opt.queued_vehicle_spacing_m - 1e-9)


def _check_greens(name: str, greens: object) -> tuple[tuple[float, float], ...]:
    if not isinstance(greens, (tuple, list)):
        raise InvalidInputError(name, "a sequence of (start, end) pairs", greens)
    out: list[tuple[float, float]] = []
    previous = 0.0
    for i, pair in enumerate(greens):
        where = f"{name}[{i}]"
        if not isinstance(pair, (tuple, list)) or len(pair) != 2:
            raise InvalidInputError(where, "a (start, end) pair", pair)
        start = check_range(where + ".start", pair[0], previous, math.inf)
        end = (
            pair[1]
            if pair[1] == math.inf
            else check_range(where + ".end", pair[1], start, math.inf)
        )
        out.append((start, float(end)))
        previous = start
    return tuple(out)


def _arrival_window(
    start_s: float, end_s: float, current_green: bool, queue: int | None, opt: GlosaOptions
) -> tuple[float, float]:
    # Rows G16, G17: the part of the green window [start_s, end_s] in which the vehicle is
    # to arrive. A green that is already showing needs no start margin, and its queue
    # is already discharging (no start-up lost time).
    start = start_s
    if not current_green:
        start += opt.arrival_margin_start_s
    if queue is not None and queue > 0:
        lost = 0.0 if current_green else opt.startup_lost_time_s
        start = start_s + max(start - start_s, lost + queue * opt.saturation_headway_s)
    end = end_s - opt.arrival_margin_end_s
    return start, end


def _advice(
    c: SignalColor,
    d: float,
    v: float,
    v_limit: float,
    t_min: float | None,
    t_max: float | None,
    t_likely: float | None,
    t_next: float | None,
    conf: float | None,
    t_y: float | None,
    t_red: float | None,
    t_green: float | None,
    opt: GlosaOptions,
    *,
    later: tuple[tuple[float, float], ...] = (),
    predicted: tuple[tuple[float, float], ...] = (),
    queue: int | None = None,
) -> SpeedAdvice:
    # The decision table of glosa_advice on arguments already checked as it checks them
    # (floats, not ints; the end times in order). Private: the application layer calls it
    # with values its own validated inputs guarantee.
    warning = _warning(c, d, v, t_min, 0.0 if t_y is None else t_y)
    nr = ApproachState.NO_RECOMMENDATION
    if not c.is_timed:
        return _no_band(nr, AdviceReason.SIGNAL_NOT_TIMED, None, warning)
    if d <= 0.0:
        return _no_band(nr, AdviceReason.PAST_STOP_LINE, None, warning)
    earliest = _earliest_green(c, t_min, t_next, t_red)
    problem = _timing_problem(c, t_min, t_next, t_red)
    at_rest_near = v <= opt.standstill_speed_mps and d <= opt.near_line_m
    state = ApproachState.SPEED_ADVISORY
    if c is SignalColor.RED and warning:
        state = ApproachState.RLVW
        if problem is not None:  # t_min is known here; a stale next_green_s remains
            return _no_band(state, problem, earliest, warning)
    elif c is SignalColor.RED and at_rest_near:
        return _no_band(
            ApproachState.WAITING_FOR_GREEN, AdviceReason.WAITING_AT_RED, earliest, warning
        )
    elif c is SignalColor.GREEN and at_rest_near:
        return _no_band(nr, AdviceReason.STATIONARY_NEAR_LINE_ON_GREEN, None, warning)
    elif problem is not None:
        return _no_band(nr, problem, earliest, warning)
    assert t_min is not None  # problem is None
    windows = _candidate_windows(c, t_min, t_max, t_likely, t_next, t_red, t_green, opt.timing)
    for a, b in later:
        windows.append((a, b, AdviceReason.BAND_FOR_LATER_GREEN))
    for a, b in predicted:
        windows.append((a, b, AdviceReason.BAND_FOR_PREDICTED_GREEN))
    green_now = c is SignalColor.GREEN
    for start_s, end_s, reason in windows:
        # The green showing or the next one: not a following, later or predicted green
        # (tested by identity: a plain Enum hashes in Python code).
        next_one = (
            reason is not AdviceReason.BAND_FOR_FOLLOWING_GREEN
            and reason is not AdviceReason.BAND_FOR_LATER_GREEN
            and reason is not AdviceReason.BAND_FOR_PREDICTED_GREEN
        )
        current = green_now and next_one
        # The queue there now has discharged before any green after the next one.
        t_a, t_b = _arrival_window(start_s, end_s, current, queue if next_one else None, opt)
        band = None if t_b < t_a or t_b <= 0.0 else _band(d, v, t_a, t_b, v_limit, opt)
        if band is not None:
            return SpeedAdvice(
                state=state,
                reason=reason,
                min_speed_mps=band[0],
                max_speed_mps=band[1],
                time_to_green_s=None if current else start_s,
                window_start_s=start_s,
                window_end_s=end_s,
                likely_confidence=conf if reason is AdviceReason.BAND_FOR_LIKELY_TIME else None,
                rlvw_warning=warning,
                advised_speed_mps=band[1],
            )
    if state is ApproachState.SPEED_ADVISORY:
        state = nr
    return _no_band(state, AdviceReason.NO_FEASIBLE_BAND, earliest, warning)
