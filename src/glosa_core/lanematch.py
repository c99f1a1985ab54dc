"""Lane matching, distance to the stop line and the signal group of a lane.

The robust matcher is here; the paper's closest-node matcher (:mod:`glosa_core.closestnode`)
and the signal-group choice (:mod:`glosa_core.signalgroup`) have their own modules, and
every name below is re-exported here, so it imports from this module as before.

Two matchers work on a :class:`~glosa_core.geometry.CompiledIntersection`, with positions
in its local frame (``east_m``, ``north_m``; see :mod:`glosa_core.frame`):

* :func:`match_lane_closest_node`: the paper's method. The lane of the nearest node among
  all lane nodes (ties: the node first in message order); its distance is the straight
  line from the vehicle to node 0 of that lane.
* :func:`match_lane`: the robust matcher. For each candidate lane the closest point on its
  polyline (segments, clamped at both ends; ties: the segment nearer node 0). A lane passes
  if that point is within the compiled ``search_radius_m``, within ``width_factor`` times
  half the lane width there (the width tapers linearly between nodes), and, when a heading
  is given, if the direction of travel of that segment is within ``heading_tolerance_deg``
  of the heading. The lane with the smallest distance wins (ties: the lane first in message
  order); if the runner-up is less than ``ambiguity_margin_m`` farther, the result is
  ``AMBIGUOUS``.

Conventions
-----------
* Heading: degrees clockwise from true north, in [0, 360). On an ingress lane the direction
  of travel is towards node 0; on any other lane away from node 0.
* ``heading_error_deg``: vehicle heading minus lane direction, wrapped to [-180, 180).
* ``lateral_offset_m``: distance from the lane's centre line, positive when the vehicle is
  left of the centre line seen in the direction of travel (ISO 8855: y to the left).
* ``distance_to_stop_m``: the along-path length from the vehicle's projection on the
  polyline to node 0 (the stop line of an ingress lane). The applications use this one: on
  a curved lane the straight line cuts the corner and underestimates the distance still to
  drive. ``straight_to_stop_m`` is the paper's straight line to node 0, kept for
  comparison. A vehicle beyond node 0 projects onto node 0 (distance 0).

The ``_array`` twins match N positions at once and agree with the scalar functions element
by element (same formulas, same tie rules; property-tested).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Final, final

import numpy as np
import numpy.typing as npt

from glosa_core._check import check_nonnegative, check_positive, check_range
from glosa_core._map_index import _SegmentRow
from glosa_core._match import FloatArray, IntArray, MatchStatus, _positions, _straight_to_stop
from glosa_core.closestnode import (
    ClosestNodeMatch,
    ClosestNodeMatchArray,
    match_lane_closest_node,
    match_lane_closest_node_array,
)
from glosa_core.errors import InvalidInputError
from glosa_core.geometry import CompiledIntersection, LaneFilter, _array_slots
from glosa_core.signalgroup import SignalGroupSelection, SignalGroupStatus, signal_group_for

__all__ = [
    "DEFAULT_AMBIGUITY_MARGIN_M",
    "DEFAULT_HEADING_TOLERANCE_DEG",
    "DEFAULT_WIDTH_FACTOR",
    "ClosestNodeMatch",
    "ClosestNodeMatchArray",
    "LaneMatch",
    "LaneMatchArray",
    "MatchStatus",
    "SignalGroupSelection",
    "SignalGroupStatus",
    "match_lane",
    "match_lane_array",
    "match_lane_closest_node",
    "match_lane_closest_node_array",
    "match_on_lane",
    "signal_group_for",
]

# MatchStatus lives in the matchers' private shared module and names this one as its
# own, as before it moved: what pickle records, help() and the API reference show.
_moved: type = MatchStatus  # through a `type` (mypyc refuses the assignment on the class)
_moved.__module__ = __name__

DEFAULT_HEADING_TOLERANCE_DEG: Final = 45.0  # as MMITSS's heading gate
DEFAULT_WIDTH_FACTOR: Final = 1.0  # accept up to half a lane width from the centre line
DEFAULT_AMBIGUITY_MARGIN_M: Final = 0.1  # runner-up closer than this: ambiguous
_MATCH_CHUNK: Final = 65536  # positions per block of match_lane_array (about 30 MB of temporaries)
_GROUPED_MIN: Final = 16384  # blocks this large run one group per cell shape
_SHAPE_BASE: Final = 1024  # a cell's shape code: lanes * _SHAPE_BASE + segments (geometry)


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class LaneMatch:
    """Result of :func:`match_lane`.

    ``lane_id`` (and every distance) is set when ``status`` is ``MATCHED`` or
    ``AMBIGUOUS`` (then the best lane; ``runner_up_lane_id`` is the other). ``node_index``
    is the lane's node at the near end of the matched segment. ``heading_error_deg`` is
    ``None`` when no heading was given. ``signal_groups`` are the lane's distinct
    connection signal groups in message order (see :func:`signal_group_for`).
    """

    status: MatchStatus
    lane_id: int | None = None
    runner_up_lane_id: int | None = None
    distance_to_stop_m: float | None = None
    straight_to_stop_m: float | None = None
    lateral_offset_m: float | None = None
    heading_error_deg: float | None = None
    node_index: int | None = None
    signal_groups: tuple[int, ...] = ()
    half_width_m: float | None = None

    def __post_init__(self) -> None:
        found = self.status is MatchStatus.MATCHED or self.status is MatchStatus.AMBIGUOUS
        if found != (self.lane_id is not None):
            raise InvalidInputError("lane_id", "set exactly for MATCHED/AMBIGUOUS", self.lane_id)

    @property
    def matched(self) -> bool:
        """True only for an unambiguous match."""
        return self.status is MatchStatus.MATCHED


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class LaneMatchArray:
    """Result of :func:`match_lane_array`: arrays of shape (N,).

    ``status`` holds :class:`MatchStatus` codes; ``lane_id`` and ``runner_up_lane_id`` are
    -1 and the floats NaN where the scalar result has ``None``.
    """

    status: npt.NDArray[np.int8]
    lane_id: IntArray
    runner_up_lane_id: IntArray
    distance_to_stop_m: FloatArray
    straight_to_stop_m: FloatArray
    lateral_offset_m: FloatArray
    heading_error_deg: FloatArray
    node_index: IntArray


def match_lane(
    compiled: CompiledIntersection,
    east_m: float,
    north_m: float,
    heading_deg: float | None,
    *,
    lane_filter: LaneFilter = LaneFilter.INGRESS,
    heading_tolerance_deg: float = DEFAULT_HEADING_TOLERANCE_DEG,
    width_factor: float = DEFAULT_WIDTH_FACTOR,
    ambiguity_margin_m: float = DEFAULT_AMBIGUITY_MARGIN_M,
) -> LaneMatch:
    """Match a position to a lane (the robust matcher, see the module docstring).

    Parameters
    ----------
    compiled : CompiledIntersection
        The intersection (:func:`~glosa_core.geometry.compile_intersection`).
    east_m, north_m : float
        Position in the intersection's local frame, metres.
    heading_deg : float or None
        Heading, degrees clockwise from north in [0, 360); ``None`` = unknown (no gate).
    lane_filter : LaneFilter
        Lanes considered; default ingress vehicle lanes.
    heading_tolerance_deg : float
        Heading gate half-width, degrees in [0, 180].
    width_factor : float
        > 0. A lane passes within ``width_factor * width / 2`` of its centre line.
    ambiguity_margin_m : float
        >= 0 m. A runner-up at most this much farther makes the result ``AMBIGUOUS``.

    Returns
    -------
    LaneMatch

    Examples
    --------
    >>> from glosa_core.geometry import compile_intersection
    >>> from glosa_core.mapdata import (IntersectionGeometry, IntersectionReferenceId,
    ...     Lane, LaneDirection, Node, Position3D, Connection)
    >>> lane = Lane(lane_id=5, direction=LaneDirection.INGRESS_PATH,
    ...             nodes=(Node.xy(1000, -200), Node.xy(5000, 0)),
    ...             connections=(Connection(connecting_lane_id=9, signal_group=2),))
    >>> g = IntersectionGeometry(id=IntersectionReferenceId(id=1), revision=0,
    ...     ref_point=Position3D(lat_e7=395952649, lon_e7=-1050914122), lanes=(lane,),
    ...     lane_width_cm=366)
    >>> m = match_lane(compile_intersection(g), 53.2, -1.5, 270.0)
    >>> m.status, m.lane_id, m.distance_to_stop_m, m.lateral_offset_m, m.signal_groups
    (<MatchStatus.MATCHED: 0>, 5, 43.2, -0.5, (2,))
    """
    # Inline checks (this is the 10 Hz path); NaN fails every comparison.
    if not (math.isfinite(east_m) and math.isfinite(north_m)):
        raise InvalidInputError("east_m/north_m", "finite numbers", (east_m, north_m))
    if heading_deg is not None and not (0.0 <= heading_deg < 360.0):
        raise InvalidInputError("heading_deg", "None or in [0, 360)", heading_deg)
    if not (0.0 <= heading_tolerance_deg <= 180.0):
        raise InvalidInputError("heading_tolerance_deg", "in [0, 180]", heading_tolerance_deg)
    if not (0.0 < width_factor < math.inf):
        raise InvalidInputError("width_factor", "finite and > 0", width_factor)
    if not (0.0 <= ambiguity_margin_m < math.inf):
        raise InvalidInputError("ambiguity_margin_m", "finite and >= 0", ambiguity_margin_m)
    core = _match_lane_core(
        compiled, east_m, north_m, heading_deg, lane_filter, heading_tolerance_deg,
        width_factor, ambiguity_margin_m,
    )  # fmt: skip
    return _lane_match(compiled, core, east_m, north_m)


# The matcher's raw outcome, shared by the public matchers (which build a LaneMatch from it)
# and the application layer's 10 Hz path (which builds a _FixMatch): (status, lane index
# or -1, runner-up lane index or -1, segment or -1, parameter t on it, distance in m,
# heading error in degrees or None). A struct in a C port.
_Core = tuple[MatchStatus, int, int, int, float, float, float | None]


def _match_lane_core(
    compiled: CompiledIntersection,
    east_m: float,
    north_m: float,
    heading_deg: float | None,
    lane_filter: LaneFilter,
    heading_tolerance_deg: float,
    width_factor: float,
    ambiguity_margin_m: float,
) -> _Core:
    """:func:`match_lane` after its checks, as a :data:`_Core` tuple (arguments valid)."""
    if lane_filter is LaneFilter.INGRESS:
        index = compiled.ingress_index  # the same index, without the Enum-keyed lookup
    else:
        index = compiled.segment_index[lane_filter]
    k = index.grid.flat_index(east_m, north_m)
    # The grid covers every point within the search radius of a segment; a cell that is
    # not stored has no segment within reach.
    candidates = index.cells.get(k) if k >= 0 else None
    if candidates is None:
        return (MatchStatus.NO_LANE_NEARBY, -1, -1, -1, 0.0, 0.0, None)
    radius = compiled.search_radius_m
    half_factor = 0.5 * width_factor
    any_near = any_wide = False
    best_lane = second_lane = -1
    best_d = second_d = math.inf
    best_s = -1
    best_t = best_err = 0.0
    for lane_i, segs in candidates:
        lane_d2, lane_s, lane_t = _nearest_on_lane(segs, east_m, north_m)
        d = math.sqrt(lane_d2)
        if d > radius:
            continue
        any_near = True
        if d > (compiled.seg_w0_m[lane_s] + lane_t * compiled.seg_dw_m[lane_s]) * half_factor:
            continue
        any_wide = True
        err = 0.0
        if heading_deg is not None:
            err = (heading_deg - compiled.seg_heading_deg[lane_s] + 180.0) % 360.0 - 180.0
            if abs(err) > heading_tolerance_deg:
                continue
        if d < best_d:
            second_d, second_lane = best_d, best_lane
            best_d, best_lane, best_s, best_t, best_err = d, lane_i, lane_s, lane_t, err
        elif d < second_d:
            second_d, second_lane = d, lane_i
    if best_lane < 0:
        if any_wide:
            return (MatchStatus.HEADING_MISMATCH, -1, -1, -1, 0.0, 0.0, None)
        if any_near:
            return (MatchStatus.OUTSIDE_LANE_WIDTH, -1, -1, -1, 0.0, 0.0, None)
        return (MatchStatus.NO_LANE_NEARBY, -1, -1, -1, 0.0, 0.0, None)
    status = MatchStatus.MATCHED
    if second_lane >= 0 and second_d - best_d < ambiguity_margin_m:
        status = MatchStatus.AMBIGUOUS
    error = None if heading_deg is None else best_err
    return (status, best_lane, second_lane, best_s, best_t, best_d, error)


def _nearest_on_lane(
    segs: tuple[_SegmentRow, ...], east_m: float, north_m: float
) -> tuple[float, int, float]:
    """(squared distance, segment, parameter t) of the nearest point of a lane's segment
    rows ``(s, ax, ay, dx, dy, len2)``; the first segment wins a tie."""
    lane_d2 = math.inf
    lane_s = -1
    lane_t = 0.0
    for s, ax, ay, dx, dy, len2 in segs:
        px = east_m - ax
        py = north_m - ay
        t = (px * dx + py * dy) / len2
        if t < 0.0:
            t = 0.0
        elif t > 1.0:
            t = 1.0
        qx = px - t * dx
        qy = py - t * dy
        d2 = qx * qx + qy * qy
        if d2 < lane_d2:
            lane_d2 = d2
            lane_s = s
            lane_t = t
    return (lane_d2, lane_s, lane_t)


def _lateral_offset(
    compiled: CompiledIntersection, s: int, d: float, east_m: float, north_m: float
) -> float:
    """The signed lateral offset of a position at distance ``d`` from segment ``s``."""
    cross = compiled.seg_dx_m[s] * (north_m - compiled.seg_ay_m[s]) - compiled.seg_dy_m[s] * (
        east_m - compiled.seg_ax_m[s]
    )
    return d if compiled.seg_side[s] * cross >= 0.0 else -d


def _lane_match(
    compiled: CompiledIntersection, core: _Core, east_m: float, north_m: float
) -> LaneMatch:
    """The public result of a matcher's :data:`_Core` outcome."""
    status, lane_i, runner_up, s, t, d, heading_error_deg = core
    if lane_i < 0:
        return LaneMatch(status=status)
    return LaneMatch(
        status=status,
        lane_id=compiled.lane_ids[lane_i],
        runner_up_lane_id=compiled.lane_ids[runner_up] if runner_up >= 0 else None,
        distance_to_stop_m=compiled.seg_s0_m[s] + t * compiled.seg_len_m[s],
        straight_to_stop_m=_straight_to_stop(compiled, lane_i, east_m, north_m),
        lateral_offset_m=_lateral_offset(compiled, s, d, east_m, north_m),
        heading_error_deg=heading_error_deg,
        node_index=compiled.seg_node[s],
        signal_groups=compiled.lane_signal_groups[lane_i],
        half_width_m=0.5 * (compiled.seg_w0_m[s] + t * compiled.seg_dw_m[s]),
    )


class _FixMatch:
    """The fields of a :class:`LaneMatch` the application layer reads on every fix, from a
    :data:`_Core` outcome by the same formulas (private, unvalidated: built 10 times a
    second where no caller sees it; a struct in a C port). ``lane_id`` is ``None`` unless
    a lane was found."""

    __slots__ = (
        "distance_to_stop_m",
        "half_width_m",
        "lane_id",
        "lateral_offset_m",
        "status",
        "straight_to_stop_m",
    )

    def __init__(
        self, compiled: CompiledIntersection, core: _Core, east_m: float, north_m: float
    ) -> None:
        status, lane_i, _runner_up, s, t, d, _error = core
        self.status: MatchStatus = status
        self.lane_id: int | None = None
        self.distance_to_stop_m: float | None = None
        self.straight_to_stop_m: float | None = None
        self.lateral_offset_m: float | None = None
        self.half_width_m: float | None = None
        if lane_i >= 0:
            self.lane_id = compiled.lane_ids[lane_i]
            self.distance_to_stop_m = compiled.seg_s0_m[s] + t * compiled.seg_len_m[s]
            self.straight_to_stop_m = _straight_to_stop(compiled, lane_i, east_m, north_m)
            self.lateral_offset_m = _lateral_offset(compiled, s, d, east_m, north_m)
            self.half_width_m = 0.5 * (compiled.seg_w0_m[s] + t * compiled.seg_dw_m[s])


def match_on_lane(
    compiled: CompiledIntersection,
    lane_id: int,
    east_m: float,
    north_m: float,
    heading_deg: float | None,
    *,
    heading_tolerance_deg: float = DEFAULT_HEADING_TOLERANCE_DEG,
    width_factor: float = DEFAULT_WIDTH_FACTOR,
) -> LaneMatch:
    """Match a position against one given lane, with :func:`match_lane`'s gates.

    What a tracker calls for the lane it already holds (lane hysteresis): the same
    nearest point, distances, lateral offset and gates as :func:`match_lane`, for that lane
    alone, whatever the lane's direction. ``status`` is ``MATCHED`` or the gate it fails
    (``NO_LANE_NEARBY`` also for a lane id that is not placed).

    Examples
    --------
    >>> from glosa_core.geometry import compile_intersection
    >>> from glosa_core.mapdata import (IntersectionGeometry, IntersectionReferenceId,
    ...     Lane, LaneDirection, Node, Position3D)
    >>> lanes = tuple(Lane(lane_id=i, direction=LaneDirection.INGRESS_PATH,
    ...     nodes=(Node.xy(1000, y), Node.xy(5000, 0))) for i, y in ((1, -183), (2, -549)))
    >>> g = IntersectionGeometry(id=IntersectionReferenceId(id=1), revision=0,
    ...     ref_point=Position3D(lat_e7=395952649, lon_e7=-1050914122), lanes=lanes,
    ...     lane_width_cm=366)
    >>> m = match_on_lane(compile_intersection(g), 2, 30.0, -4.0, 270.0)
    >>> m.status, m.lane_id, round(m.lateral_offset_m, 2)
    (<MatchStatus.MATCHED: 0>, 2, -1.49)
    """
    if not (math.isfinite(east_m) and math.isfinite(north_m)):
        raise InvalidInputError("east_m/north_m", "finite numbers", (east_m, north_m))
    if heading_deg is not None and not (0.0 <= heading_deg < 360.0):
        raise InvalidInputError("heading_deg", "None or in [0, 360)", heading_deg)
    if not (0.0 <= heading_tolerance_deg <= 180.0):
        raise InvalidInputError("heading_tolerance_deg", "in [0, 180]", heading_tolerance_deg)
    if not (0.0 < width_factor < math.inf):
        raise InvalidInputError("width_factor", "finite and > 0", width_factor)
    core = _match_on_lane_core(
        compiled, lane_id, east_m, north_m, heading_deg, heading_tolerance_deg, width_factor
    )
    return _lane_match(compiled, core, east_m, north_m)


def _match_on_lane_core(
    compiled: CompiledIntersection,
    lane_id: int,
    east_m: float,
    north_m: float,
    heading_deg: float | None,
    heading_tolerance_deg: float,
    width_factor: float,
) -> _Core:
    """:func:`match_on_lane` after its checks, as a :data:`_Core` tuple (arguments valid)."""
    lane_i = compiled.lane_index(lane_id)
    if lane_i is None or not compiled.lane_segments[lane_i]:
        return (MatchStatus.NO_LANE_NEARBY, -1, -1, -1, 0.0, 0.0, None)
    d2, s, t = _nearest_on_lane(compiled.lane_segments[lane_i], east_m, north_m)
    d = math.sqrt(d2)
    if d > compiled.search_radius_m:
        return (MatchStatus.NO_LANE_NEARBY, -1, -1, -1, 0.0, 0.0, None)
    if d > (compiled.seg_w0_m[s] + t * compiled.seg_dw_m[s]) * 0.5 * width_factor:
        return (MatchStatus.OUTSIDE_LANE_WIDTH, -1, -1, -1, 0.0, 0.0, None)
    err: float | None = None
    if heading_deg is not None:
        err = (heading_deg - compiled.seg_heading_deg[s] + 180.0) % 360.0 - 180.0
        if abs(err) > heading_tolerance_deg:
            return (MatchStatus.HEADING_MISMATCH, -1, -1, -1, 0.0, 0.0, None)
    return (MatchStatus.MATCHED, lane_i, -1, s, t, d, err)


def match_lane_array(
    compiled: CompiledIntersection,
    east_m: npt.ArrayLike,
    north_m: npt.ArrayLike,
    heading_deg: npt.ArrayLike | None,
    *,
    lane_filter: LaneFilter = LaneFilter.INGRESS,
    heading_tolerance_deg: float = DEFAULT_HEADING_TOLERANCE_DEG,
    width_factor: float = DEFAULT_WIDTH_FACTOR,
    ambiguity_margin_m: float = DEFAULT_AMBIGUITY_MARGIN_M,
) -> LaneMatchArray:
    """Numpy twin of :func:`match_lane` for N positions (1-D arrays of one shape).

    ``heading_deg`` NaN (or ``None`` for all) means unknown, like the scalar ``None``.

    Examples
    --------
    >>> from glosa_core.geometry import compile_intersection
    >>> from glosa_core.mapdata import (IntersectionGeometry, IntersectionReferenceId,
    ...     Lane, LaneDirection, Node, Position3D)
    >>> lane = Lane(lane_id=5, direction=LaneDirection.INGRESS_PATH,
    ...             nodes=(Node.xy(1000, -200), Node.xy(5000, 0)))
    >>> g = IntersectionGeometry(id=IntersectionReferenceId(id=1), revision=0,
    ...     ref_point=Position3D(lat_e7=395952649, lon_e7=-1050914122), lanes=(lane,))
    >>> r = match_lane_array(compile_intersection(g), [53.2, 53.2], [-1.5, 3.0], None)
    >>> r.lane_id.tolist(), r.status.tolist()
    ([5, -1], [0, 3])
    """
    e, n = _positions(east_m, north_m)
    h: FloatArray  # annotated: numpy's stubs type np.full(e.shape) as 0-d, which mypyc enforces
    if heading_deg is None:
        h = np.full(e.shape, np.nan)
    else:
        h = np.asarray(heading_deg, dtype=np.float64)
        if h.shape != e.shape:
            raise InvalidInputError("heading_deg", "None or the shape of east_m", h.shape)
        known = ~np.isnan(h)
        if np.any(known & ~((h >= 0.0) & (h < 360.0))):
            raise InvalidInputError("heading_deg", "NaN or in [0, 360)", "out of range")
    check_range("heading_tolerance_deg", heading_tolerance_deg, 0.0, 180.0)
    check_positive("width_factor", width_factor)
    check_nonnegative("ambiguity_margin_m", ambiguity_margin_m)
    size = e.shape[0]
    out = LaneMatchArray(
        status=np.empty(size, dtype=np.int8),
        lane_id=np.empty(size, dtype=np.int64),
        runner_up_lane_id=np.empty(size, dtype=np.int64),
        distance_to_stop_m=np.empty(size),
        straight_to_stop_m=np.empty(size),
        lateral_offset_m=np.empty(size),
        heading_error_deg=np.empty(size),
        node_index=np.empty(size, dtype=np.int64),
    )
    index = compiled.segment_index[lane_filter]
    if index.shape.size == 0:  # no segment in the filter: nothing is ever near
        _no_lane(out, np.arange(size))
        return out
    slots = _array_slots(compiled, lane_filter)  # built on the first call, then kept
    step = _MATCH_CHUNK
    for start in range(0, size, step):
        eb, nb, hb = e[start : start + step], n[start : start + step], h[start : start + step]
        k = index.grid.flat_index_array(eb, nb)
        row = np.where(k < 0, -1, index.row_of_cell[np.maximum(k, 0)])
        stored = row >= 0
        shape = np.where(stored, index.shape[np.maximum(row, 0)], 0)
        # Positions grouped by their cell's shape (lanes, segments): each group computes
        # only the candidate slots its cells hold (a handful of shapes per intersection).
        # A small block runs as one group of the largest shape when that is small: the
        # padding slots it adds are far away (never near, never nearest), and it saves a
        # pass per shape.
        empty = np.nonzero(~stored)[0]
        _no_lane(out, start + empty)
        codes = np.unique(shape[stored]).tolist()
        if eb.shape[0] < _GROUPED_MIN and len(codes) > 1 and slots.padded_params is not None:
            assert slots.padded_segments is not None
            big_l = max(c // _SHAPE_BASE for c in codes)
            big_s = max(c % _SHAPE_BASE for c in codes)
            sel = np.nonzero(stored)[0]
            _match_slots(
                compiled, slots.padded_params, slots.padded_segments, big_l, big_s, eb[sel],
                nb[sel], hb[sel], row[sel], heading_tolerance_deg, width_factor,
                ambiguity_margin_m, out, start + sel,
            )  # fmt: skip
            continue
        slot = slots.slot_of_row[np.maximum(row, 0)]
        for code in codes:
            sel = np.nonzero(shape == code)[0]
            _match_slots(
                compiled, slots.slot_params[code], slots.slot_segments[code],
                code // _SHAPE_BASE, code % _SHAPE_BASE, eb[sel], nb[sel], hb[sel], slot[sel],
                heading_tolerance_deg, width_factor, ambiguity_margin_m, out, start + sel,
            )  # fmt: skip
    return out


def _no_lane(out: LaneMatchArray, sl: IntArray) -> None:
    out.status[sl] = MatchStatus.NO_LANE_NEARBY.value
    for arr in (out.lane_id, out.runner_up_lane_id, out.node_index):
        arr[sl] = -1
    for farr in (
        out.distance_to_stop_m, out.straight_to_stop_m, out.lateral_offset_m, out.heading_error_deg
    ):  # fmt: skip
        farr[sl] = np.nan


def _match_slots(
    compiled: CompiledIntersection,
    slot_params: FloatArray,
    slot_segments: IntArray,
    n_lanes: int,
    n_segs: int,
    e: FloatArray,
    n: FloatArray,
    h: FloatArray,
    cells: IntArray,
    heading_tolerance_deg: float,
    width_factor: float,
    ambiguity_margin_m: float,
    out: LaneMatchArray,
    sl: IntArray,
) -> None:
    """:func:`match_lane`'s loop for B positions whose cells hold ``n_lanes`` lanes of at
    most ``n_segs`` segments: slot by slot on (B,) vectors, the scalar's formulas in its
    order (so the same roundings), lanes ascending, the first segment and lane on a tie."""
    a = compiled.arrays
    size = e.shape[0]
    lane_d = np.empty((n_lanes, size))
    lane_t = np.empty((n_lanes, size))
    lane_s = np.empty((n_lanes, size), dtype=np.int64)
    px = np.empty(size)
    py = np.empty(size)
    tmp = np.empty(size)
    for j in range(n_lanes):
        d2_j = np.full(size, np.inf)
        t_j = lane_t[j]
        s_j = lane_s[j]
        for i in range(n_segs):
            ax, ay, dx, dy, len2 = (slot_params[f, j, i].take(cells) for f in range(5))
            np.subtract(e, ax, out=px)  # px = e - ax
            np.subtract(n, ay, out=py)
            t = px * dx
            np.multiply(py, dy, out=tmp)
            t += tmp
            t /= len2
            np.maximum(t, 0.0, out=t)  # clamped to [0, 1] (t is finite)
            np.minimum(t, 1.0, out=t)
            np.multiply(t, dx, out=tmp)
            px -= tmp  # qx = px - t dx
            np.multiply(t, dy, out=tmp)
            py -= tmp  # qy = py - t dy
            d2 = px * px
            np.multiply(py, py, out=tmp)
            d2 += tmp
            if i == 0:
                d2_j = d2
                t_j[:] = t
                s_j[:] = slot_segments[j, i].take(cells)
            else:
                nearer = d2 < d2_j  # strict: the first segment wins a tie
                np.copyto(d2_j, d2, where=nearer)
                np.copyto(t_j, t, where=nearer)
                np.copyto(s_j, slot_segments[j, i].take(cells), where=nearer)
        np.sqrt(d2_j, out=lane_d[j])
    near = lane_d <= compiled.search_radius_m
    wide = near & (
        lane_d <= (a["seg_w0_m"][lane_s] + lane_t * a["seg_dw_m"][lane_s]) * (0.5 * width_factor)
    )
    hb = h[None, :]
    err = (hb - a["seg_heading_deg"][lane_s] + 180.0) % 360.0 - 180.0
    heading_ok = np.isnan(hb) | (np.abs(err) <= heading_tolerance_deg)
    d_ok = np.where(wide & heading_ok, lane_d, np.inf)
    cols = np.arange(size)
    best = np.argmin(d_ok, axis=0)  # the first lane on a tie
    best_d = d_ok[best, cols]
    d_ok[best, cols] = np.inf
    second = np.argmin(d_ok, axis=0)
    second_d = d_ok[second, cols]
    found = np.isfinite(best_d)
    has_second = np.isfinite(second_d)
    bs = lane_s[best, cols]
    bt = lane_t[best, cols]
    lane_i = np.where(found, a["seg_lane"][bs], -1)
    lane_ids = a["lane_ids"]
    status = np.full(size, MatchStatus.NO_LANE_NEARBY.value, dtype=np.int8)
    status[np.any(near, axis=0)] = MatchStatus.OUTSIDE_LANE_WIDTH.value
    status[np.any(wide, axis=0)] = MatchStatus.HEADING_MISMATCH.value
    gap = np.where(has_second, second_d, np.inf) - np.where(found, best_d, 0.0)
    ambiguous = found & has_second & (gap < ambiguity_margin_m)
    status[found] = MatchStatus.MATCHED.value
    status[ambiguous] = MatchStatus.AMBIGUOUS.value
    cross = a["seg_dx_m"][bs] * (n - a["seg_ay_m"][bs]) - a["seg_dy_m"][bs] * (
        e - a["seg_ax_m"][bs]
    )
    lateral = np.where(a["seg_side"][bs] * cross >= 0.0, best_d, -best_d)
    n0x = a["lane_node0_x_m"][lane_i]
    n0y = a["lane_node0_y_m"][lane_i]
    sx, sy = e - n0x, n - n0y
    nan = np.nan
    out.status[sl] = status
    out.lane_id[sl] = np.where(found, lane_ids[lane_i], -1)
    second_i = np.where(found & has_second, a["seg_lane"][lane_s[second, cols]], -1)
    out.runner_up_lane_id[sl] = np.where(second_i >= 0, lane_ids[second_i], -1)
    out.distance_to_stop_m[sl] = np.where(found, a["seg_s0_m"][bs] + bt * a["seg_len_m"][bs], nan)
    out.straight_to_stop_m[sl] = np.where(found, np.sqrt(sx * sx + sy * sy), nan)
    out.lateral_offset_m[sl] = np.where(found, lateral, nan)
    out.heading_error_deg[sl] = np.where(found & ~np.isnan(h), err[best, cols], nan)
    out.node_index[sl] = np.where(found, a["seg_node"][bs], -1)
