"""Where the vehicle is: the MAP and lane of a fix, with the lane hysteresis and coasting.

The fresh MAPs, one per intersection (``_newest_per_intersection``); the match of the fix
against them within ``MATCH_RANGE_M`` and the lane held across fixes (acquire, keep within
the widened gate, switch, drop: ``_locate``); and a fix that misses the held lane
dead-reckoned on it (``_coast``, ``_coasted_match``). ``docs/application.md``:
"Hysteresis" (Lane, Coasting), "MAP and SPaT revisions" and "Inputs" (Distance).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Final

from glosa_core._app_model import AppConfig, Fix, PreparedMap, Reason, _Work
from glosa_core.frame import MATCH_RANGE_M
from glosa_core.geometry import CompiledIntersection, LaneFilter
from glosa_core.lanematch import (
    DEFAULT_AMBIGUITY_MARGIN_M,
    MatchStatus,
    _FixMatch,
    _match_lane_core,
    _match_on_lane_core,
)
from glosa_core.mapdata import Lane

_MATCH_RANGE_SQ_M2: Final = MATCH_RANGE_M * MATCH_RANGE_M


def _lateral(m: _FixMatch) -> float:
    return 0.0 if m.lateral_offset_m is None else m.lateral_offset_m


def _locate(
    fix: Fix, maps: Sequence[PreparedMap], w: _Work, config: AppConfig
) -> tuple[PreparedMap | None, Lane | None, _FixMatch | None, Reason]:
    """Match the fix against every fresh MAP and apply the lane hysteresis to ``w``."""
    best_map: PreparedMap | None = None
    best: _FixMatch | None = None
    held_map: PreparedMap | None = None
    held: _FixMatch | None = None
    ambiguous = False
    lat, lon = fix.lat_deg, fix.lon_deg
    held_key = w.intersection
    # The MAPs whose reach box holds the fix (no matcher can match a fix outside it, see
    # PreparedMap), and those of the held intersection (for the revision check below).
    near = [
        p
        for p in maps
        if ((b := p._box)[0] <= lat <= b[1] and b[2] <= lon <= b[3]) or p._key == held_key
    ]
    for prepared in near:
        if prepared._key == held_key and prepared.geometry.revision != w.map_revision:
            w.reset_approach(None, None)  # a new MAP revision: lane ids may mean other lanes
            held_key = w.intersection
        lat_lo, lat_hi, lon_lo, lon_hi = prepared._box
        if not (lat_lo <= lat <= lat_hi and lon_lo <= lon <= lon_hi):
            continue  # outside the reach box: no matcher can match
        # to_enu_fast without its checks (the Fix has checked latitude, longitude and
        # elevation) and without building an EnuPoint: only east and north are used.
        compiled = prepared.compiled
        east, north, up = compiled.frame._east_north_up_fast(lat, lon)
        if _beyond_match_range(east, north, up):
            continue  # no lane of this MAP (the far side of the Earth included)
        # match_lane without re-checking its arguments (the Fix and the AppConfig are
        # validated, the position is finite) and without building a LaneMatch.
        core = _match_lane_core(
            compiled,
            east,
            north,
            fix.heading_deg,
            LaneFilter.INGRESS,
            config.heading_tolerance_deg,
            config.width_factor,
            DEFAULT_AMBIGUITY_MARGIN_M,
        )
        m = _FixMatch(compiled, core, east, north)
        if m.status is MatchStatus.MATCHED:
            if best is None or abs(_lateral(m)) < abs(_lateral(best)):
                best, best_map = m, prepared
        elif m.status is MatchStatus.AMBIGUOUS:
            ambiguous = True
        if w.lane_id is not None and prepared._key == w.intersection:
            if m.lane_id == w.lane_id and m.status is MatchStatus.MATCHED:
                held, held_map = m, prepared  # the best match is the held lane: no rework
            else:
                held_core = _match_on_lane_core(
                    compiled,
                    w.lane_id,
                    east,
                    north,
                    fix.heading_deg,
                    config.heading_tolerance_deg,
                    config.width_factor * config.lane_hold_width_factor,
                )
                h = _FixMatch(compiled, held_core, east, north)
                if h.status is MatchStatus.MATCHED:
                    held, held_map = h, prepared
    if held is not None and held_map is not None:
        w.miss_count = 0
        if best is None or best_map is None or (best_map, best.lane_id) == (held_map, w.lane_id):
            w.candidate_lane = None
            w.candidate_count = 0
            return (held_map, held_map._lane(w.lane_id or 0), held, Reason.OK)
        candidate = (best_map.key, best.lane_id or 0)
        w.candidate_count = w.candidate_count + 1 if w.candidate_lane == candidate else 1
        w.candidate_lane = candidate
        half_width = held.half_width_m if held.half_width_m is not None else 0.0
        outside = abs(_lateral(held)) > half_width + config.lane_switch_margin_m
        if w.candidate_count >= config.lane_switch_fixes and outside:
            w.reset_approach(best_map.key, best.lane_id, best_map.geometry.revision)
            return (best_map, best_map._lane(best.lane_id or 0), best, Reason.OK)
        return (held_map, held_map._lane(w.lane_id or 0), held, Reason.OK)
    if w.lane_id is not None:
        w.miss_count += 1
        if w.miss_count < config.lane_drop_fixes:
            coasted = _coast(fix, maps, w, config)
            if coasted is not None:
                return coasted
            return (None, None, None, Reason.NO_LANE)  # the held lane may come back
        w.reset_approach(None, None)
    # Acquisition: a lane is first held after lane_acquire_fixes consecutive best matches.
    if best is None or best_map is None:
        w.candidate_lane = None
        w.candidate_count = 0
        return (None, None, None, Reason.AMBIGUOUS_LANE if ambiguous else Reason.NO_LANE)
    candidate = (best_map.key, best.lane_id or 0)
    w.candidate_count = w.candidate_count + 1 if w.candidate_lane == candidate else 1
    w.candidate_lane = candidate
    if w.candidate_count >= config.lane_acquire_fixes:
        w.reset_approach(best_map.key, best.lane_id, best_map.geometry.revision)
        return (best_map, best_map._lane(best.lane_id or 0), best, Reason.OK)
    return (None, None, None, Reason.LANE_ACQUIRING)


def _coast(
    fix: Fix, maps: Sequence[PreparedMap], w: _Work, config: AppConfig
) -> tuple[PreparedMap, Lane, _FixMatch, Reason] | None:
    """A fix that missed the held lane, dead-reckoned on it ("Coasting" in the glosa_core.app
    docstring); ``None`` where it may not coast (then ``no-lane``).

    Why a coasted fix may warn and advise: the timing is the SPaT's, checked as on any
    fix; only the position is not confirmed. Its along-path distance is the last one less
    the distance driven at the measured speeds (trapezoid rule): over at most
    ``lane_coast_max_s`` (1 s) a speed error of 0.3 m/s moves it 0.3 m, less than the
    position error of a matched fix at the GNSS noise that causes misses. A real lane
    change is no miss: the held lane is kept within a full lane width, and a vehicle
    farther than that sits in the neighbour lane, which the switch rule has taken over
    after ``lane_switch_fixes`` fixes on the way there. And blanking is not the safe side
    of a warning: it hides one. A coasted band only narrows (``glosa_core.app._approach``)."""
    if w.miss_count > config.lane_coast_fixes or w.lane_id is None:
        return None
    d0, v0 = w.last_distance_m, w.last_distance_speed_mps
    t0, matched = w.last_distance_unix_s, w.last_matched_unix_s
    if d0 is None or v0 is None or t0 is None or matched is None:
        return None
    now = fix.time_unix_s
    dt = now - t0
    if dt < 0.0 or now - matched > config.lane_coast_max_s:
        return None  # a fix from before the last one, or too long since a confirmed one
    prepared: PreparedMap | None = None
    for m in maps:
        if m.key == w.intersection and m.geometry.revision == w.map_revision:
            prepared = m
            break
    lane = None if prepared is None else prepared._lane(w.lane_id)
    if prepared is None or lane is None:
        return None
    east, north, up = prepared.compiled.frame._east_north_up_fast(fix.lat_deg, fix.lon_deg)
    if _beyond_match_range(east, north, up):
        return None  # not an outlier but no position at all (a corrupt fix): fail closed
    # Trapezoid rule (exact at constant acceleration); clamped at the stop line as the
    # matcher clamps a fix past node 0.
    distance = max(0.0, d0 - 0.5 * (v0 + fix.speed_mps) * dt)
    w.last_distance_m = distance
    w.last_distance_speed_mps = fix.speed_mps
    w.last_distance_unix_s = now
    w.coasting = True
    return (prepared, lane, _coasted_match(prepared.compiled, w.lane_id, distance), Reason.OK)


def _coasted_match(compiled: CompiledIntersection, lane_id: int, distance_m: float) -> _FixMatch:
    """The match a coasted fix goes on with: the held lane at the predicted along-path
    distance; no straight distance, lateral offset or width (no position to take them
    from). A struct filled by hand in a port: built from a core that found no lane (so
    nothing is read from ``compiled``), then given the lane and the distance."""
    m = _FixMatch(compiled, (MatchStatus.MATCHED, -1, -1, -1, 0.0, 0.0, None), 0.0, 0.0)
    m.lane_id = lane_id
    m.distance_to_stop_m = distance_m
    return m


def _newest_per_intersection(
    maps: Sequence[PreparedMap], now: float, max_age_s: float
) -> list[PreparedMap]:
    """The fresh MAPs, one per intersection: the newest received (a new revision replaces
    the old one as soon as it arrives)."""
    fresh = [m for m in maps if now - m.receive_unix_s <= max_age_s]  # finite: not stale
    if len(fresh) <= 1 or len({m._key for m in fresh}) == len(fresh):
        return fresh  # one MAP per intersection already (the common case)
    newest: dict[tuple[int | None, int], PreparedMap] = {}
    for m in fresh:
        other = newest.setdefault(m._key, m)
        if other is not m and m.receive_unix_s > other.receive_unix_s:
            newest[m._key] = m  # a replaced entry keeps its place: order of first arrival
    return list(newest.values())


def _beyond_match_range(east_m: float, north_m: float, up_m: float) -> bool:
    """Whether a position lies farther than MATCH_RANGE_M from the MAP's reference point
    (straight line between the feet on the ellipsoid): never matched."""
    return east_m * east_m + north_m * north_m + up_m * up_m > _MATCH_RANGE_SQ_M2
