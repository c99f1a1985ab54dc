"""The on-board application layer: one call per GPS fix.

:func:`evaluate` takes one vehicle :class:`Fix`, the MAPs and SPaTs the OBU holds, the
previous :class:`AppState` and an :class:`AppConfig`, and returns an :class:`Evaluation`
(every field of the paper's Figure 3 and Figure 5 displays, plus a reason code and the
message ages) and the next state. It is a pure function: no clock (time comes in with the
fix and the receive times), no hidden state (the state is an immutable value passed in and
returned, a struct in a firmware port), no I/O.

Trust. A warning or an advice is only ever produced from data the layer trusts: any
stale, unknown, indefinite or inconsistent timing, a flashing or failed signal, a MAP or
SPaT marked invalid, or a signal group the SPaT does not carry gives
``ApproachState.NO_RECOMMENDATION``, ``warning=False`` and the reason, never a guess.

Hysteresis (documented parameters in :class:`AppConfig`):

* Lane: a lane is first held once it has been the best match for ``lane_acquire_fixes``
  consecutive fixes (``lane-acquiring`` until then). A held lane keeps matching within
  ``lane_hold_width_factor`` times the usual width gate (the heading gate unchanged);
  another lane replaces it only after being the best match for ``lane_switch_fixes``
  consecutive fixes while the vehicle lies outside the held lane's half width plus
  ``lane_switch_margin_m``. A held lane is dropped after ``lane_drop_fixes`` consecutive
  fixes on which even the widened gate fails.
* Coasting: on a fix that misses the held lane, the along-path distance is dead-reckoned
  from the last one (the mean of the two fixes' speeds times the time between them), and
  lane, timing, warning and advice run on it, flagged ``Evaluation.coasting``: for up to
  ``lane_coast_fixes`` misses in a row and ``lane_coast_max_s`` since the last fix that
  matched (the distance clamped at 0 at the stop line, as the matcher clamps it); a
  coasted band may only narrow. Past that, ``no-lane`` until the lane comes back or is dropped.
* Warning: the shown ``warning`` is equations (1)-(3) of this fix, or held on from the
  previous fix (same lane, signal group and colour, timing trusted) for
  ``GlosaOptions.warning_min_on_s`` since it came on, and while the equations would warn
  at a distance ``GlosaOptions.warning_release_margin_m`` nearer (red) or farther (green,
  yellow). The hold never turns a warning off; ``advice.rlvw_warning`` stays the exact one.
* Band: the advised band never contains a speed outside the band computed for this fix
  (so smoothing never makes advice unsafe); within it, each bound may move outwards by at
  most ``band_widen_rate_mps_per_s`` times the time since the previous fix. Narrowing is
  immediate. Any cause (new lane, new phase, new end times, a first fix) resets it.
* Follow check (row G19, ``AppConfig.follow_check``): once the speed has stayed more than
  ``follow_tolerance_mps`` below the band shown, without speeding up, for
  ``not_following_after_s``, the band is planned for the highest speed driven since
  (:mod:`glosa_core.follow`); forgotten with the approach.

Queue (row G17, ``AppConfig.use_queue_length``): the longest queueLength that the
movement's ConnectionManeuverAssist reports for a connection of the matched lane on its
signal group, at most the distance to the stop line, delays the arrival window; without
one, nothing changes (``docs/application.md``, "Queue").

Layout: this module holds the public functions and the step itself (:func:`evaluate`,
its per-lane part ``_approach``, the yellow and next-green inputs to the algorithms); the
value classes live in ``_app_model``, the SPaT selection and trust in ``_app_trust``, the
lane location and coasting in ``_app_locate``, the warning hold and the band in
``_app_display`` (private modules; every public name is importable from here).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Final

from glosa_core._app_display import _narrowed, _shown_state, _shown_warning, _smooth_band
from glosa_core._app_locate import _locate
from glosa_core._app_locate import _newest_per_intersection as _newest_per_intersection
from glosa_core._app_model import (
    DEFAULT_BAND_WIDEN_RATE_MPS_PER_S as DEFAULT_BAND_WIDEN_RATE_MPS_PER_S,
)
from glosa_core._app_model import DEFAULT_LANE_ACQUIRE_FIXES as DEFAULT_LANE_ACQUIRE_FIXES
from glosa_core._app_model import DEFAULT_LANE_COAST_FIXES as DEFAULT_LANE_COAST_FIXES
from glosa_core._app_model import DEFAULT_LANE_COAST_MAX_S as DEFAULT_LANE_COAST_MAX_S
from glosa_core._app_model import DEFAULT_LANE_DROP_FIXES as DEFAULT_LANE_DROP_FIXES
from glosa_core._app_model import DEFAULT_LANE_HOLD_WIDTH_FACTOR as DEFAULT_LANE_HOLD_WIDTH_FACTOR
from glosa_core._app_model import DEFAULT_LANE_SWITCH_FIXES as DEFAULT_LANE_SWITCH_FIXES
from glosa_core._app_model import DEFAULT_LANE_SWITCH_MARGIN_M as DEFAULT_LANE_SWITCH_MARGIN_M
from glosa_core._app_model import DEFAULT_MAX_CLOCK_SKEW_S as DEFAULT_MAX_CLOCK_SKEW_S
from glosa_core._app_model import DEFAULT_MAX_MAP_AGE_S as DEFAULT_MAX_MAP_AGE_S
from glosa_core._app_model import DEFAULT_MAX_SPAT_AGE_S as DEFAULT_MAX_SPAT_AGE_S
from glosa_core._app_model import DEFAULT_SPEED_LIMIT_MPS as DEFAULT_SPEED_LIMIT_MPS
from glosa_core._app_model import (
    AppConfig,
    AppState,
    Evaluation,
    Fix,
    PreparedMap,
    Reason,
    ReceivedSpat,
    _Work,
)
from glosa_core._app_trust import _check_timing, _held_conflict, _out_of_order
from glosa_core._app_trust import _find_spat as _find_spat
from glosa_core._app_trust import _timing_message_time as _timing_message_time
from glosa_core._check import check_unix_time
from glosa_core.errors import InvalidInputError
from glosa_core.follow import _follow_step
from glosa_core.geometry import compile_intersection
from glosa_core.glosa import SpeedAdvice, _advice, _queued_vehicles
from glosa_core.greens import _advice_greens, _learn_cycle
from glosa_core.lanematch import _FixMatch
from glosa_core.mapdata import Lane, MapData
from glosa_core.signal import SignalColor, time_interval_confidence_probability
from glosa_core.spat import IntersectionState
from glosa_core.timing import _movement_timing_core, _Timing

# An import "as" itself is a re-export: AppConfig's documented defaults, and the private
# helpers that tests and benchmarks reach through this module.

__all__ = [
    "AppConfig",
    "AppState",
    "Evaluation",
    "Fix",
    "PreparedMap",
    "Reason",
    "ReceivedSpat",
    "evaluate",
    "prepare_map",
]

# The public classes name this module as theirs, as before they moved to _app_model: what
# pickle records, help() and the API reference show.
for _public in (AppConfig, AppState, Evaluation, Fix, PreparedMap, Reason, ReceivedSpat):
    _public.__module__ = __name__


def prepare_map(message: MapData, *, receive_unix_s: float) -> tuple[PreparedMap, ...]:
    """Compile every intersection of a MAP message (explicit cache for :func:`evaluate`).

    ``receive_unix_s`` is when the OBU received it, UNIX s on the OBU's clock, in the
    years 1970 to 2999 (``[0, 32503680000)``); outside that, :class:`InvalidInputError`.
    """
    if not isinstance(message, MapData):
        raise InvalidInputError("message", "a MapData", message)
    receive = check_unix_time("receive_unix_s", receive_unix_s)
    return tuple(
        PreparedMap(geometry=g, compiled=compile_intersection(g), receive_unix_s=receive)
        for g in message.intersections
    )


# ---------------------------------------------------------------------------------------
# evaluate
# ---------------------------------------------------------------------------------------


# The common containers of maps and spats, as a constant (a `tuple | list` union would be
# built on every call).
_TUPLE_OR_LIST: Final = (tuple, list)


def _check_items(name: str, items: object, kind: type, allowed: str) -> None:
    """``items`` is a sequence of ``kind`` (raises naming the argument and the index)."""
    if not isinstance(items, _TUPLE_OR_LIST) and (
        isinstance(items, str | bytes) or not isinstance(items, Sequence)
    ):
        raise InvalidInputError(name, f"a sequence of {kind.__name__}", items)
    for i, item in enumerate(items):
        if type(item) is not kind:
            raise InvalidInputError(f"{name}[{i}]", allowed, item)


def _speed_limit(prepared: PreparedMap, config: AppConfig) -> float:
    if config.speed_limit_mps is not None:
        return config.speed_limit_mps
    limit = prepared._vehicle_max_speed_mps  # the geometry's vehicle_max_speed_mps()
    return config.default_speed_limit_mps if limit is None or limit <= 0.0 else limit


def evaluate(
    fix: Fix,
    maps: Sequence[PreparedMap],
    spats: Sequence[ReceivedSpat],
    state: AppState,
    config: AppConfig,
) -> tuple[Evaluation, AppState]:
    """One application step for one GPS fix.

    Parameters
    ----------
    fix : Fix
        The vehicle's fix (its time is "now").
    maps : sequence of PreparedMap
        The MAP intersections held (from :func:`prepare_map`); stale ones are skipped.
    spats : sequence of ReceivedSpat
        The SPaTs held; for the matched intersection the newest by message time is used.
    state : AppState
        The previous step's state (``AppState()`` at start).
    config : AppConfig
        Parameters.

    Returns
    -------
    (Evaluation, AppState)
        What to display, and the state for the next fix.

    Raises
    ------
    InvalidInputError
        Only for arguments of the wrong type, naming the argument (and the index, for an
        item of ``maps`` or ``spats``); data problems are reasons.
    """
    if not isinstance(fix, Fix):
        raise InvalidInputError("fix", "a Fix", fix)
    if not isinstance(state, AppState):
        raise InvalidInputError("state", "an AppState", state)
    if not isinstance(config, AppConfig):
        raise InvalidInputError("config", "an AppConfig", config)
    _check_items("maps", maps, PreparedMap, "a PreparedMap (prepare_map's tuple, unpacked)")
    _check_items("spats", spats, ReceivedSpat, "a ReceivedSpat (a Spat with its receive time)")
    return _evaluate(fix, maps, spats, state, config)


def _evaluate(
    fix: Fix,
    maps: Sequence[PreparedMap],
    spats: Sequence[ReceivedSpat],
    state: AppState,
    config: AppConfig,
) -> tuple[Evaluation, AppState]:
    """:func:`evaluate` without its checks of the arguments' types (the core a replay
    calls, its arguments built by itself)."""
    now = fix.time_unix_s
    w = _Work(state)
    fresh = _newest_per_intersection(maps, now, config.max_map_age_s)
    if not fresh:
        reason = Reason.MAP_STALE if maps else Reason.NO_MAP
        w.reset_approach(None, None)
        return (Evaluation(time_unix_s=now, reason=reason, speed_mps=fix.speed_mps), w.freeze(now))
    prepared, lane, match, reason = _locate(fix, fresh, w, config)
    if prepared is None or lane is None or match is None:
        return (Evaluation(time_unix_s=now, reason=reason, speed_mps=fix.speed_mps), w.freeze(now))
    return (_approach(fix, prepared, lane, match, spats, w, config), w.freeze(now))


def _approach(
    fix: Fix,
    prepared: PreparedMap,
    lane: Lane,
    match: _FixMatch,
    spats: Sequence[ReceivedSpat],
    w: _Work,
    config: AppConfig,
) -> Evaluation:
    """From a located lane to the Evaluation: signal group, SPaT, timing, algorithms."""
    now = fix.time_unix_s
    speed = fix.speed_mps
    coasting = w.coasting
    distance_to_stop = match.distance_to_stop_m
    if not coasting and distance_to_stop is not None:
        # What a later miss dead-reckons from (_coast).
        w.last_distance_m = distance_to_stop
        w.last_distance_speed_mps = speed
        w.last_distance_unix_s = now
        w.last_matched_unix_s = now
    if config.follow_check:
        # Row G19: against the band shown at the previous fix (glosa_core.follow).
        w.follow_below_since_unix_s, w.follow_cap_mps = _follow_step(
            w.follow_below_since_unix_s,
            w.follow_last_speed_mps,
            w.follow_cap_mps,
            now,
            speed,
            None if w.band is None else w.band[0],
            config.follow_tolerance_mps,
            config.not_following_after_s,
        )
        w.follow_last_speed_mps = speed
    map_age = now - prepared.receive_unix_s
    group = prepared._signal_group(lane, config.maneuver)
    spat_age: float | None = None
    timing: _Timing | None = None
    reason = Reason.OK
    key = prepared._key  # prepared.key
    found = None if group is None else _find_spat(key, spats)
    if group is None:
        reason = Reason.NO_SIGNAL_GROUP
    elif found is None:
        # Nothing held at all: nothing received yet. SPaTs held, none for this
        # intersection: most often an id mismatch between MAP and SPaT.
        reason = Reason.NO_SPAT_FOR_INTERSECTION if spats else Reason.SPAT_NOT_RECEIVED_YET
    else:
        ist, receive, message_t, received = found
        spat_age = None if message_t == math.inf else now - message_t
        if spat_age is None:
            reason = Reason.SPAT_TIME_INVALID  # a reserved timeStamp sorts newest: refused
        elif spat_age > config.max_spat_age_s:
            reason = Reason.SPAT_STALE
        elif spat_age < -config.max_clock_skew_s:
            reason = Reason.SPAT_FROM_FUTURE
        elif receive - now > config.max_clock_skew_s:
            reason = Reason.SPAT_NOT_RECEIVED_YET  # received after the fix (a replay's error)
        elif w.last_spat_message_unix_s is not None and message_t < w.last_spat_message_unix_s:
            reason = _out_of_order(ist, received, message_t, group, now, w, config)
        else:
            w.last_spat_message_unix_s = message_t
            # movement_timing without re-checking its arguments (the fix, the ReceivedSpat
            # and the AppConfig are validated), recomputing the message time or building
            # a MovementTiming.
            timing = _movement_timing_core(
                ist,
                group,
                now,
                receive,
                _timing_message_time(ist, received, message_t),
                config.edition,
                float(config.past_tolerance_s),
            )
            conflict = _held_conflict(key, ist, message_t, timing, spats, config)
            reason = _check_timing(timing, group, message_t, w, config, conflict)
    warning = False
    advice: SpeedAdvice | None = None
    band: tuple[float, float] | None = None
    remaining_min = None if timing is None else timing.remaining_min_s
    remaining_max = None if timing is None else timing.remaining_max_s
    if timing is not None and reason is Reason.OK:
        _learn_yellow(w, timing, config)
        w.cycle = _learn_cycle(w.cycle, timing.color, timing.at_unix_s)
        later, predicted = _advice_greens(
            ist,
            timing.signal_group,
            timing.color,
            timing.at_unix_s,
            timing.message_unix_s,
            timing.min_end_unix_s,
            timing.next_green_start_unix_s,
            w.cycle,
            config.edition,
            float(config.past_tolerance_s),
        )
        distance = 0.0 if distance_to_stop is None else float(distance_to_stop)
        yellow = config.yellow_s if config.yellow_s is not None else (w.yellow_s or 0.0)
        confidence = _confidence(timing)
        limit = _speed_limit(prepared, config)
        cap = w.follow_cap_mps
        if cap is not None and cap < limit:
            limit = cap  # planning_limit_mps: the speed the driver drives (row G19)
        queue = (
            _queue_vehicles(ist, group, lane, distance, config)
            if config.use_queue_length and group is not None
            else None
        )
        # glosa_advice's decision table without re-checking its arguments: the Fix, the
        # AppConfig and the MAP's speed limit are validated, the match gives a finite
        # distance, and a timing with Reason.OK has its end times in order
        # (_own_issue). The advice's own rlvw_warning is equations (1)-(3) on the same
        # colour, distance, speed, minEndTime and yellow: the layer's warning.
        advice = _advice(
            timing.color,
            distance,
            speed,
            float(limit),
            remaining_min,
            remaining_max,
            timing.remaining_likely_s,
            _next_green_s(timing),
            None if confidence is None else float(confidence),
            float(yellow),
            None,
            _next_green_duration(timing),
            config.glosa,
            later=later,
            predicted=predicted,
            queue=queue,
        )
        cause = (w.intersection, w.lane_id, group, timing.color)
        warning = _shown_warning(
            advice.rlvw_warning,
            timing.color,
            distance,
            speed,
            remaining_min,
            float(yellow),
            now,
            cause,
            w,
            config.glosa,
        )
        previous_band = w.band
        band = _smooth_band(advice, timing, w, fix, config)
        if coasting and band is not None:
            band = _narrowed(band, previous_band, w)
    else:
        w.band = None
        w.band_cause = None
        w.warning_on_unix_s = None
        w.warning_shown_unix_s = None
        w.warning_cause = None
    return Evaluation(
        time_unix_s=now,
        reason=reason,
        speed_mps=speed,
        intersection=prepared.geometry.id,
        lane_id=lane.lane_id,
        signal_group=group,
        phase_state=None if timing is None else timing.state,
        color=None if timing is None else timing.color,
        remaining_s=remaining_min,
        remaining_max_s=remaining_max,
        distance_m=distance_to_stop,
        straight_distance_m=match.straight_to_stop_m,
        lateral_offset_m=match.lateral_offset_m,
        warning=warning,
        approach_state=_shown_state(advice, band),
        min_speed_mps=None if band is None else band[0],
        max_speed_mps=None if band is None else band[1],
        time_to_green_s=None if advice is None else advice.time_to_green_s,
        advice=advice,
        spat_age_s=spat_age,
        map_age_s=map_age,
        coasting=coasting,
        advised_speed_mps=None if band is None else band[1],
    )


def _queue_vehicles(
    ist: IntersectionState, group: int, lane: Lane, distance: float, config: AppConfig
) -> int | None:
    """The queued vehicles ahead for row G17 (``docs/application.md``, "Queue"), or
    ``None`` where the SPaT reports no queue: the longest queueLength that the movement's
    ConnectionManeuverAssist gives for a connection of the matched lane on this signal
    group (one lane, one queue in single file), no longer than the distance to the stop
    line (a vehicle inside the queue waits only for the part ahead of it)."""
    movement = ist.movement(group)
    if movement is None or not movement.maneuver_assist:
        return None
    longest: int | None = None
    for c in lane.connections:
        if c.signal_group != group or c.connection_id is None:
            continue
        assist = movement.assist_for(c.connection_id)
        if assist is None or assist.queue_length_m is None:
            continue
        if longest is None or assist.queue_length_m > longest:
            longest = assist.queue_length_m
    if longest is None:
        return None
    return _queued_vehicles(min(float(longest), distance), config.glosa)


def _learn_yellow(w: _Work, timing: _Timing, config: AppConfig) -> None:
    """Remember the longest yellow seen on the movement ("previously encountered")."""
    if config.yellow_s is not None:
        return
    is_yellow = timing.color is SignalColor.YELLOW
    if is_yellow and not w.yellow_seen_state and timing.remaining_min_s is not None:
        seen = timing.remaining_min_s + max(0.0, timing.at_unix_s - timing.message_unix_s)
        w.yellow_s = seen if w.yellow_s is None else max(w.yellow_s, seen)
    w.yellow_seen_state = is_yellow


def _next_green_s(timing: _Timing) -> float | None:
    """The next green's start, s from the fix, for the band: on yellow the derived start
    (red's end is not sent); on green the following green where predicted (the band for it
    when this green cannot be made); on red ``None`` (the band uses min/maxEndTime)."""
    if timing.color is SignalColor.YELLOW:
        return timing.time_to_green_s
    if timing.color is SignalColor.GREEN and timing.next_green_start_unix_s is not None:
        return timing.next_green_start_unix_s - timing.at_unix_s
    return None


def _next_green_duration(timing: _Timing) -> float | None:
    """How long the next green lasts, where the SPaT predicts its start and end (a later
    MovementEvent): bounds the window the band aims at, so the advice does not crawl
    towards a green that will be over."""
    start, end = timing.next_green_start_unix_s, timing.next_green_end_unix_s
    if start is None or end is None or not (math.isfinite(end) and end > start):
        return None
    return end - start


def _confidence(timing: _Timing) -> float | None:
    if timing.confidence is None or timing.likely_end_unix_s is None:
        return None
    return time_interval_confidence_probability(timing.confidence)
