"""Batch pipeline: many positions against one intersection and one signal snapshot.

For analysts replaying logged fixes: position (ENU or lat/lon) -> lane -> signal group ->
the paper's red-light warning (equations 1-3) and the speed band for a given green window.
The array functions chain the library's numpy twins
(:meth:`~glosa_core.frame.LocalFrame.to_enu_fast_array`,
:func:`~glosa_core.lanematch.match_lane_array`,
:func:`~glosa_core.rlvw.rlvw_warning_array`, :func:`~glosa_core.glosa.glosa_band_array`);
:func:`approach_one` is their scalar twin, chaining the scalar functions, and a property
test checks that both give the same result for every element.

This is not :func:`~glosa_core.app.evaluate`: there is no hysteresis, no SPaT decoding and
no trust checks; the caller gives, per signal group, the colour, the remaining time and the
green window that :func:`~glosa_core.timing.movement_timing` and the GLOSA decision table
would give.

Rules per position: a warning and a band need an unambiguous match (``MATCHED``) on a lane
whose signal group (:func:`~glosa_core.lanematch.signal_group_for`, no maneuver) is in
``signals``; the band further needs a distance to the stop line ``> 0`` and a window.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Final, final

import numpy as np
import numpy.typing as npt

from glosa_core._check import check_nonnegative, check_positive
from glosa_core._kinematics import check_array, check_time_or_none
from glosa_core.errors import InvalidInputError
from glosa_core.frame import MATCH_RANGE_M
from glosa_core.geometry import CompiledIntersection
from glosa_core.glosa import GlosaOptions, glosa_band, glosa_band_array
from glosa_core.lanematch import (
    DEFAULT_HEADING_TOLERANCE_DEG,
    DEFAULT_WIDTH_FACTOR,
    LaneMatch,
    LaneMatchArray,
    MatchStatus,
    match_lane,
    match_lane_array,
    signal_group_for,
)
from glosa_core.rlvw import rlvw_warning, rlvw_warning_array
from glosa_core.signal import MovementPhaseState, signal_color

__all__ = [
    "ApproachArrays",
    "ApproachOne",
    "GroupSignal",
    "approach_array",
    "approach_geodetic_array",
    "approach_one",
]

_FloatArray = npt.NDArray[np.float64]
_IntArray = npt.NDArray[np.int64]
_SIGNAL_GROUP_MAX: Final = 255  # DE_SignalGroupID 0..255 (J2735)
_DEFAULT_OPTIONS: Final = GlosaOptions()
_BEYOND_EVERY_MAP_M: Final = 1e9  # far outside any MAP (node offsets reach kilometres)
_BLOCK: Final = 65536  # positions per block after matching (bounds temporary memory)


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class GroupSignal:
    """One signal group's state at the batch's time.

    Attributes
    ----------
    phase_state : MovementPhaseState
        The current phase.
    remaining_s : float or None
        Seconds to the end of the phase (minEndTime); ``None`` unknown, ``math.inf``
        indefinite.
    window_start_s, window_end_s : float or None
        The green window the band targets, seconds from now, ``>= 0`` (the end may be
        ``math.inf``); both ``None`` for no band.
    """

    phase_state: MovementPhaseState
    remaining_s: float | None
    window_start_s: float | None = None
    window_end_s: float | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.phase_state, MovementPhaseState):
            raise InvalidInputError("phase_state", "a MovementPhaseState", self.phase_state)
        check_time_or_none("remaining_s", self.remaining_s)
        if (self.window_start_s is None) != (self.window_end_s is None):
            raise InvalidInputError("window_end_s", "set exactly with window_start_s", self)
        for name, value in (
            ("window_start_s", self.window_start_s),
            ("window_end_s", self.window_end_s),
        ):
            if value is not None and not value >= 0.0:
                raise InvalidInputError(name, "None or a number >= 0 (inf allowed)", value)


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class ApproachOne:
    """Result of :func:`approach_one`: the match, the lane's signal group (``None`` if
    none or not matched), the warning and the band (both ``None`` without one)."""

    match: LaneMatch
    signal_group: int | None
    warning: bool
    min_speed_mps: float | None
    max_speed_mps: float | None


@final
@dataclass(frozen=True, slots=True, kw_only=True, eq=False)
class ApproachArrays:
    """Result of :func:`approach_array`: arrays of shape (N,); ``signal_group`` -1 and the
    band NaN where :class:`ApproachOne` has ``None``."""

    match: LaneMatchArray
    signal_group: _IntArray
    warning: npt.NDArray[np.bool_]
    min_speed_mps: _FloatArray
    max_speed_mps: _FloatArray


def _group_of_lane(compiled: CompiledIntersection) -> dict[int, int]:
    # lane id -> signal group, for placed lanes whose connections name one.
    out: dict[int, int] = {}
    for lane in compiled.geometry.lanes:
        if compiled.lane_index(lane.lane_id) is None:
            continue
        group = signal_group_for(lane).signal_group
        if group is not None:
            out[lane.lane_id] = group
    return out


def _check_signals(signals: object) -> Mapping[int, GroupSignal]:
    if not isinstance(signals, Mapping):
        raise InvalidInputError("signals", "a mapping of signal group to GroupSignal", signals)
    for g, s in signals.items():
        if isinstance(g, bool) or not isinstance(g, int) or not 0 <= g <= _SIGNAL_GROUP_MAX:
            raise InvalidInputError("signals", "signal group keys 0..255", g)
        if not isinstance(s, GroupSignal):
            raise InvalidInputError(f"signals[{g}]", "a GroupSignal", s)
    return signals


def approach_one(
    compiled: CompiledIntersection,
    east_m: float,
    north_m: float,
    heading_deg: float | None,
    speed_mps: float,
    *,
    signals: Mapping[int, GroupSignal],
    speed_limit_mps: float,
    yellow_s: float = 0.0,
    options: GlosaOptions = _DEFAULT_OPTIONS,
    heading_tolerance_deg: float = DEFAULT_HEADING_TOLERANCE_DEG,
    width_factor: float = DEFAULT_WIDTH_FACTOR,
) -> ApproachOne:
    """One position through the chain, with the scalar functions (the reference).

    Parameters
    ----------
    compiled : CompiledIntersection
        The intersection.
    east_m, north_m : float
        Position in its local frame, m.
    heading_deg : float or None
        Degrees clockwise from north in [0, 360); ``None`` unknown.
    speed_mps : float
        Speed, m/s, finite ``>= 0``.
    signals : mapping of int to GroupSignal
        The state of each signal group.
    speed_limit_mps : float
        Upper clamp of the band, m/s, ``> 0``.
    yellow_s : float
        Yellow duration for equation (1), s, ``>= 0``.
    options : GlosaOptions
        The band's acceleration model (:func:`~glosa_core.glosa.glosa_band`).
    heading_tolerance_deg, width_factor : float
        The matcher's gates (:func:`~glosa_core.lanematch.match_lane`).

    Returns
    -------
    ApproachOne

    Examples
    --------
    >>> from glosa_core.geometry import compile_intersection
    >>> from glosa_core.mapdata import (IntersectionGeometry, IntersectionReferenceId,
    ...     Lane, LaneDirection, Node, Position3D, Connection)
    >>> lane = Lane(lane_id=5, direction=LaneDirection.INGRESS_PATH,
    ...             nodes=(Node.xy(1000, 0), Node.xy(20000, 0)),
    ...             connections=(Connection(connecting_lane_id=9, signal_group=2),))
    >>> g = IntersectionGeometry(id=IntersectionReferenceId(id=1), revision=0,
    ...     ref_point=Position3D(lat_e7=395952649, lon_e7=-1050914122), lanes=(lane,),
    ...     lane_width_cm=366)
    >>> red = GroupSignal(phase_state=MovementPhaseState.STOP_AND_REMAIN, remaining_s=10.0,
    ...                   window_start_s=10.0, window_end_s=45.0)
    >>> r = approach_one(compile_intersection(g), 110.0, 0.0, 270.0, 6.0,
    ...                  signals={2: red}, speed_limit_mps=13.9)
    >>> r.signal_group, r.warning, r.min_speed_mps
    (2, False, 5.0)
    """
    sigs = _check_signals(signals)
    v = check_nonnegative("speed_mps", speed_mps)
    v_limit = check_positive("speed_limit_mps", speed_limit_mps)
    t_y = check_nonnegative("yellow_s", yellow_s)
    m = match_lane(
        compiled,
        east_m,
        north_m,
        heading_deg,
        heading_tolerance_deg=heading_tolerance_deg,
        width_factor=width_factor,
    )
    group = None
    if m.status is MatchStatus.MATCHED and m.lane_id is not None:
        lane = compiled.geometry.lane(m.lane_id)  # lane ids are unique in a geometry
        group = None if lane is None else signal_group_for(lane).signal_group
    signal = None if group is None else sigs.get(group)
    if group is None or signal is None or m.distance_to_stop_m is None:
        return ApproachOne(
            match=m, signal_group=group, warning=False, min_speed_mps=None, max_speed_mps=None
        )
    d = m.distance_to_stop_m
    color = signal_color(signal.phase_state)
    warning = rlvw_warning(color, d, v, signal.remaining_s, t_y)
    lo = hi = None
    if d > 0.0 and signal.window_start_s is not None and signal.window_end_s is not None:
        band = glosa_band(
            d,
            v,
            signal.window_start_s,
            signal.window_end_s,
            speed_limit_mps=v_limit,
            options=options,
        )
        if band is not None:
            lo, hi = band.min_speed_mps, band.max_speed_mps
    return ApproachOne(
        match=m, signal_group=group, warning=warning, min_speed_mps=lo, max_speed_mps=hi
    )


def approach_array(
    compiled: CompiledIntersection,
    east_m: npt.ArrayLike,
    north_m: npt.ArrayLike,
    heading_deg: npt.ArrayLike | None,
    speed_mps: npt.ArrayLike,
    *,
    signals: Mapping[int, GroupSignal],
    speed_limit_mps: float,
    yellow_s: float = 0.0,
    options: GlosaOptions = _DEFAULT_OPTIONS,
    heading_tolerance_deg: float = DEFAULT_HEADING_TOLERANCE_DEG,
    width_factor: float = DEFAULT_WIDTH_FACTOR,
) -> ApproachArrays:
    """Numpy twin of :func:`approach_one` for N positions (1-D arrays of one shape;
    ``heading_deg`` NaN or ``None`` for unknown).

    Examples
    --------
    >>> from glosa_core.geometry import compile_intersection
    >>> from glosa_core.mapdata import (IntersectionGeometry, IntersectionReferenceId,
    ...     Lane, LaneDirection, Node, Position3D, Connection)
    >>> lane = Lane(lane_id=5, direction=LaneDirection.INGRESS_PATH,
    ...             nodes=(Node.xy(1000, 0), Node.xy(20000, 0)),
    ...             connections=(Connection(connecting_lane_id=9, signal_group=2),))
    >>> g = IntersectionGeometry(id=IntersectionReferenceId(id=1), revision=0,
    ...     ref_point=Position3D(lat_e7=395952649, lon_e7=-1050914122), lanes=(lane,),
    ...     lane_width_cm=366)
    >>> red = GroupSignal(phase_state=MovementPhaseState.STOP_AND_REMAIN, remaining_s=10.0,
    ...                   window_start_s=10.0, window_end_s=45.0)
    >>> r = approach_array(compile_intersection(g), [110.0, 110.0], [0.0, 9.0], None,
    ...                    [6.0, 6.0], signals={2: red}, speed_limit_mps=13.9)
    >>> r.signal_group.tolist(), r.warning.tolist(), r.min_speed_mps.round(3).tolist()
    ([2, -1], [False, False], [5.0, nan])
    """
    sigs = _check_signals(signals)
    v_limit = check_positive("speed_limit_mps", speed_limit_mps)
    t_y = check_nonnegative("yellow_s", yellow_s)
    m = match_lane_array(
        compiled,
        east_m,
        north_m,
        heading_deg,
        heading_tolerance_deg=heading_tolerance_deg,
        width_factor=width_factor,
    )
    v = np.asarray(speed_mps, dtype=np.float64)
    if v.shape != m.status.shape:
        raise InvalidInputError("speed_mps", "the shape of east_m", v.shape)
    # Lookup tables indexed by lane id and by signal group (-1 / NaN where absent).
    lane_group = np.full(_SIGNAL_GROUP_MAX + 2, -1, dtype=np.int64)
    for lane_id, lane_sg in _group_of_lane(compiled).items():
        lane_group[lane_id] = lane_sg
    phase = np.full(_SIGNAL_GROUP_MAX + 1, int(MovementPhaseState.UNAVAILABLE), dtype=np.int64)
    remaining = np.full(_SIGNAL_GROUP_MAX + 1, np.nan)
    w_start = np.full(_SIGNAL_GROUP_MAX + 1, np.nan)
    w_end = np.full(_SIGNAL_GROUP_MAX + 1, np.nan)
    known = np.zeros(_SIGNAL_GROUP_MAX + 1, dtype=np.bool_)
    for g, s in sigs.items():
        known[g] = True
        phase[g] = int(s.phase_state)
        remaining[g] = np.nan if s.remaining_s is None else s.remaining_s
        if s.window_start_s is not None and s.window_end_s is not None:
            w_start[g], w_end[g] = s.window_start_s, s.window_end_s
    # The speeds are checked here, over the whole array, as rlvw_warning_array checks
    # them (same message and flat index); the blocks below then never fail.
    check_array("speed_mps", v, np.isfinite(v) & (v >= 0.0), "a finite number >= 0")
    size = v.shape[0]
    group = np.empty(size, dtype=np.int64)
    warning = np.empty(size, dtype=np.bool_)
    lo = np.full(size, np.nan)
    hi = np.full(size, np.nan)
    for start in range(0, size, _BLOCK):  # blocks bound the temporaries (memory)
        sl = slice(start, start + _BLOCK)
        matched = m.status[sl] == MatchStatus.MATCHED.value
        lane = np.where(matched, m.lane_id[sl], _SIGNAL_GROUP_MAX + 1)
        grp = np.where(matched, lane_group[lane], -1)
        g_idx = np.maximum(grp, 0)
        usable = (grp >= 0) & known[g_idx]
        d = np.where(usable, m.distance_to_stop_m[sl], 0.0)
        vb = v[sl]
        group[sl] = grp
        warning[sl] = rlvw_warning_array(phase[g_idx], d, vb, remaining[g_idx], t_y) & usable
        sel = np.nonzero(usable & (d > 0.0) & ~np.isnan(w_start[g_idx]))[0]
        if sel.size:
            gs = g_idx[sel]
            band = glosa_band_array(
                d[sel], vb[sel], w_start[gs], w_end[gs], speed_limit_mps=v_limit, options=options
            )
            lo[start + sel] = band.min_speed_mps
            hi[start + sel] = band.max_speed_mps
    return ApproachArrays(
        match=m, signal_group=group, warning=warning, min_speed_mps=lo, max_speed_mps=hi
    )


def approach_geodetic_array(
    compiled: CompiledIntersection,
    lat_deg: npt.ArrayLike,
    lon_deg: npt.ArrayLike,
    heading_deg: npt.ArrayLike | None,
    speed_mps: npt.ArrayLike,
    *,
    signals: Mapping[int, GroupSignal],
    speed_limit_mps: float,
    yellow_s: float = 0.0,
    options: GlosaOptions = _DEFAULT_OPTIONS,
    heading_tolerance_deg: float = DEFAULT_HEADING_TOLERANCE_DEG,
    width_factor: float = DEFAULT_WIDTH_FACTOR,
) -> ApproachArrays:
    """:func:`approach_array` from WGS-84 positions (degrees), through
    :meth:`~glosa_core.frame.LocalFrame.to_enu_fast_array` of the intersection's frame.
    A position farther than :data:`~glosa_core.frame.MATCH_RANGE_M` (10 km) from the
    reference point matches no lane (``NO_LANE_NEARBY``).

    Examples
    --------
    >>> from glosa_core.geometry import compile_intersection
    >>> from glosa_core.mapdata import (IntersectionGeometry, IntersectionReferenceId,
    ...     Lane, LaneDirection, Node, Position3D, Connection)
    >>> lane = Lane(lane_id=5, direction=LaneDirection.INGRESS_PATH,
    ...             nodes=(Node.xy(1000, 0), Node.xy(20000, 0)),
    ...             connections=(Connection(connecting_lane_id=9, signal_group=2),))
    >>> g = IntersectionGeometry(id=IntersectionReferenceId(id=1), revision=0,
    ...     ref_point=Position3D(lat_e7=395952649, lon_e7=-1050914122), lanes=(lane,),
    ...     lane_width_cm=366)
    >>> c = compile_intersection(g)
    >>> p = c.frame.from_enu(110.0, 0.0)
    >>> green = GroupSignal(phase_state=MovementPhaseState.PROTECTED_MOVEMENT_ALLOWED,
    ...                     remaining_s=5.0, window_start_s=0.0, window_end_s=5.0)
    >>> r = approach_geodetic_array(c, [p.lat_deg], [p.lon_deg], [270.0], [12.0],
    ...                             signals={2: green}, speed_limit_mps=13.9)
    >>> r.match.lane_id.tolist(), r.warning.tolist()
    ([5], [True])
    """
    frame = compiled.frame
    lat, lon, _ = frame._coerce_geodetic(lat_deg, lon_deg, None)
    east, north, foot_up = frame._east_north_up_fast_array(lat, lon)
    # Beyond MATCH_RANGE_M from the reference point (the far side of the Earth included,
    # whose east and north may be small): no lane, as for the application layer. Such a
    # position is moved beyond every MAP's extent, where nothing is near.
    far = east * east + north * north + foot_up * foot_up > MATCH_RANGE_M * MATCH_RANGE_M
    if np.any(far):
        east = np.where(far, _BEYOND_EVERY_MAP_M, east)
        north = np.where(far, _BEYOND_EVERY_MAP_M, north)
    return approach_array(
        compiled,
        east,
        north,
        heading_deg,
        speed_mps,
        signals=signals,
        speed_limit_mps=speed_limit_mps,
        yellow_s=yellow_s,
        options=options,
        heading_tolerance_deg=heading_tolerance_deg,
        width_factor=width_factor,
    )
