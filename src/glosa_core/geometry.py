"""MAP geometry in the local frame: node offsets, lane polylines, the compiled intersection.

Node offsets (J2735 NodeSetXY) are cumulative: node 0 is offset from the reference point,
each later node from the previous one, in cm, x east, y north, in the horizontal plane of
:class:`~glosa_core.frame.LocalFrame`. A node-LatLon is absolute (placed through the frame)
and becomes the anchor of the XY nodes after it.

Per-node attributes apply from their node onwards: ``d_width_cm`` is added to the running
lane width (starting at ``IntersectionGeometry.lane_width_cm``, or
:data:`FALLBACK_LANE_WIDTH_CM` when the MAP sends none; a running width below 0 counts as
0), ``d_elevation_dm`` to the running elevation (starting at the reference point's; unknown
if that is unknown). Between nodes both taper linearly.

Computed lanes
--------------
A ComputedLane is drawn from its reference lane's placed nodes ``P_i``, about the
reference lane's node 0 ``P_0``, in this order:

1. scale: ``(x, y) = ((P_i - P_0).x * (1 + scale_x * 0.0005), (P_i - P_0).y * (1 + scale_y *
   0.0005))`` (DE_Scale_B12 steps of 0.05 %, absent = 1:1);
2. rotate clockwise (seen from above, the sense of a heading) by ``rotate_xy * 0.0125``
   degrees: ``(x cos a + y sin a, -x sin a + y cos a)`` (north turns towards east);
3. translate: add ``P_0`` and ``(offset_x_cm, offset_y_cm) / 100``.

Widths and elevations are the reference lane's. A computed lane whose reference is
missing, itself computed, or not placeable cannot be placed (a result with a reason).

Compiled intersection
---------------------
:func:`compile_intersection` places every lane once and stores the segments and nodes in
flat arrays plus two uniform grids (see :class:`CompiledIntersection`), so that a match
looks at the few segments near the vehicle. Both grids are sized by what they index, not
by the MAP's extent: the segment grid stores candidate lists only for the cells near some
segment (at most :func:`_segment_entry_budget` entries), the node grid holds each distinct
node once.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass
from typing import Final, final

import numpy as np
import numpy.typing as npt

from glosa_core._check import check_positive
from glosa_core._map_index import (
    _SHAPE_BASE,
    _ArraySlots,
    _filtered_cells,
    _node_grid,
    _NodeIndex,
    _segment_entry_budget,
    _segment_grid_cell_budget,
    _segment_pairs,
    _segment_structure,
    _SegmentIndex,
    _SegmentRow,
)
from glosa_core.errors import InvalidInputError
from glosa_core.frame import LocalFrame
from glosa_core.mapdata import IntersectionGeometry, Lane, LaneType, NodeKind

__all__ = [
    "FALLBACK_LANE_WIDTH_CM",
    "CompiledIntersection",
    "LaneFilter",
    "LanePlacement",
    "PlacementStatus",
    "compile_intersection",
    "frame_for",
    "lane_placement",
    "node_offsets_to_enu",
]

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]

FALLBACK_LANE_WIDTH_CM: Final = 366  # 12 ft, the US travel-lane standard; used if no laneWidth
ROTATE_XY_DEG_PER_UNIT: Final = 0.0125  # DE_Angle unit
SCALE_PER_UNIT: Final = 0.0005  # DE_Scale_B12 unit (0.05 %)
DEFAULT_SEARCH_RADIUS_M: Final = 6.0  # segments farther than this are never matched
DEFAULT_CELL_M: Final = 5.0  # grid cell size
_PADDED_MAX: Final = 32  # rows are also stored padded when lanes * segments <= this
_FAR_M: Final = 1.0e12  # coordinate of the padding segment / node (never nearest)


@enum.unique
class PlacementStatus(enum.Enum):
    """Why a lane could or could not be placed in the local frame."""

    PLACED = "placed"
    UNKNOWN_OFFSET = "unknown-offset"  # a node offset was sent as "unknown"
    MISSING_REFERENCE_LANE = "missing-reference-lane"
    REFERENCE_LANE_COMPUTED = "reference-lane-computed"  # computed from a computed lane
    REFERENCE_LANE_NOT_PLACED = "reference-lane-not-placed"


@enum.unique
class LaneFilter(enum.Enum):
    """Which lanes a matcher considers.

    ``INGRESS``: vehicle lanes with the ingressPath bit. ``ALL``: every placed lane.
    """

    INGRESS = "ingress"
    ALL = "all"


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class LanePlacement:
    """A lane in the local frame, or the reason it cannot be placed.

    ``xy_m`` is ``(N, 2)`` metres east and north, node 0 first; ``width_m`` ``(N,)``;
    ``elevation_m`` ``(N,)`` metres above the ellipsoid or ``None`` if unknown. All three
    are ``None`` unless ``status`` is ``PLACED``.
    """

    lane_id: int
    status: PlacementStatus
    xy_m: FloatArray | None = None
    width_m: FloatArray | None = None
    elevation_m: FloatArray | None = None

    def __post_init__(self) -> None:
        placed = self.status is PlacementStatus.PLACED
        if placed != (self.xy_m is not None and self.width_m is not None):
            raise InvalidInputError("xy_m/width_m", "set exactly when PLACED", self.status)
        if self.xy_m is not None and (self.xy_m.ndim != 2 or self.xy_m.shape[1] != 2):
            raise InvalidInputError("xy_m", "shape (N, 2)", self.xy_m.shape)

    @property
    def placed(self) -> bool:
        """True if the lane has coordinates."""
        return self.status is PlacementStatus.PLACED


def node_offsets_to_enu(offsets_cm: npt.ArrayLike) -> FloatArray:
    """Cumulative node offsets to positions in the local frame.

    Parameters
    ----------
    offsets_cm : array_like of int, shape (N, 2)
        Offsets east and north in cm: node 0 from the reference point, node i from node i-1.

    Returns
    -------
    numpy.ndarray of float64, shape (N, 2)
        Node positions, metres east and north of the reference point (summed exactly in
        integer cm, then divided by 100).

    Raises
    ------
    InvalidInputError
        Not integral, or not of shape (N, 2).

    Examples
    --------
    >>> node_offsets_to_enu([[2225, 808], [10517, -161]])
    array([[ 22.25,   8.08],
           [127.42,   6.47]])
    """
    arr = np.asarray(offsets_cm)
    if arr.ndim != 2 or arr.shape[1] != 2:
        raise InvalidInputError("offsets_cm", "shape (N, 2)", arr.shape)
    if arr.dtype.kind not in "iu":
        as_float = np.asarray(arr, dtype=np.float64)
        if not np.all(np.isfinite(as_float)) or np.any(as_float != np.round(as_float)):
            raise InvalidInputError("offsets_cm", "integers (cm)", offsets_cm)
    cm = np.asarray(arr, dtype=np.int64)
    return np.cumsum(cm, axis=0).astype(np.float64) / 100.0


def frame_for(geometry: IntersectionGeometry) -> LocalFrame:
    """The local frame of an intersection (its reference point; unknown elevation = 0 m).

    Examples
    --------
    >>> from glosa_core.mapdata import (IntersectionGeometry, IntersectionReferenceId,
    ...     Lane, LaneDirection, Node, Position3D)
    >>> lane = Lane(lane_id=1, direction=LaneDirection.INGRESS_PATH,
    ...             nodes=(Node.xy(100, 0), Node.xy(1000, 0)))
    >>> g = IntersectionGeometry(id=IntersectionReferenceId(id=1), revision=0,
    ...     ref_point=Position3D(lat_e7=395952649, lon_e7=-1050914122), lanes=(lane,))
    >>> frame_for(g).lat_deg
    39.5952649
    """
    ref = geometry.ref_point
    h = ref.elevation_m
    return LocalFrame(lat_deg=ref.lat_deg, lon_deg=ref.lon_deg, h_m=0.0 if h is None else h)


def _place_nodes(lane: Lane, geometry: IntersectionGeometry, frame: LocalFrame) -> LanePlacement:
    assert lane.nodes is not None
    n = len(lane.nodes)
    xy = np.empty((n, 2), dtype=np.float64)
    width = np.empty(n, dtype=np.float64)
    elev_dm = geometry.ref_point.elevation_dm
    elevation: FloatArray | None = None if elev_dm is None else np.empty(n, dtype=np.float64)
    width_cm = FALLBACK_LANE_WIDTH_CM if geometry.lane_width_cm is None else geometry.lane_width_cm
    anchor_e = anchor_n = 0.0
    sum_x_cm = sum_y_cm = 0  # integer cm since the anchor (exact sums)
    for i, node in enumerate(lane.nodes):
        if node.kind is NodeKind.LAT_LON:
            assert node.lat_e7 is not None
            assert node.lon_e7 is not None
            p = frame.to_enu(node.lat_e7 / 1e7, node.lon_e7 / 1e7)
            anchor_e, anchor_n = p.east_m, p.north_m
            sum_x_cm = sum_y_cm = 0
        elif node.x_cm is None or node.y_cm is None:
            return LanePlacement(lane_id=lane.lane_id, status=PlacementStatus.UNKNOWN_OFFSET)
        else:
            sum_x_cm += node.x_cm
            sum_y_cm += node.y_cm
        xy[i, 0] = anchor_e + sum_x_cm / 100.0
        xy[i, 1] = anchor_n + sum_y_cm / 100.0
        if node.d_width_cm is not None:
            width_cm += node.d_width_cm
        width[i] = max(width_cm, 0) / 100.0
        if elevation is not None and elev_dm is not None:
            if node.d_elevation_dm is not None:
                elev_dm += node.d_elevation_dm
            elevation[i] = elev_dm / 10.0
    return LanePlacement(
        lane_id=lane.lane_id,
        status=PlacementStatus.PLACED,
        xy_m=xy,
        width_m=width,
        elevation_m=elevation,
    )


def lane_placement(
    lane: Lane, geometry: IntersectionGeometry, frame: LocalFrame | None = None
) -> LanePlacement:
    """Place one lane of ``geometry`` in the local frame.

    Parameters
    ----------
    lane : Lane
        A lane of ``geometry`` (a computed lane's reference is looked up there).
    geometry : IntersectionGeometry
        The intersection (reference point, default lane width, other lanes).
    frame : LocalFrame or None
        The frame for node-LatLon nodes; default :func:`frame_for` ``(geometry)``.

    Returns
    -------
    LanePlacement
        Coordinates, widths and elevations, or a status saying why the lane has none.

    Examples
    --------
    >>> from glosa_core.mapdata import (IntersectionGeometry, IntersectionReferenceId,
    ...     Lane, LaneDirection, Node, Position3D)
    >>> lane = Lane(lane_id=1, direction=LaneDirection.INGRESS_PATH,
    ...             nodes=(Node.xy(100, 0), Node.xy(1000, 0, d_width_cm=20)))
    >>> g = IntersectionGeometry(id=IntersectionReferenceId(id=1), revision=0,
    ...     ref_point=Position3D(lat_e7=395952649, lon_e7=-1050914122), lanes=(lane,),
    ...     lane_width_cm=350)
    >>> p = lane_placement(lane, g)
    >>> p.xy_m.tolist(), p.width_m.tolist(), p.elevation_m
    ([[1.0, 0.0], [11.0, 0.0]], [3.5, 3.7], None)
    """
    if frame is None:
        frame = frame_for(geometry)
    if lane.nodes is not None:
        return _place_nodes(lane, geometry, frame)
    computed = lane.computed
    assert computed is not None
    ref = geometry.lane(computed.reference_lane_id)
    if ref is None:
        return LanePlacement(lane_id=lane.lane_id, status=PlacementStatus.MISSING_REFERENCE_LANE)
    if ref.nodes is None:
        return LanePlacement(lane_id=lane.lane_id, status=PlacementStatus.REFERENCE_LANE_COMPUTED)
    base = _place_nodes(ref, geometry, frame)
    if base.xy_m is None:
        return LanePlacement(lane_id=lane.lane_id, status=PlacementStatus.REFERENCE_LANE_NOT_PLACED)
    p0 = base.xy_m[0]
    rel = base.xy_m - p0
    sx = 1.0 + (computed.scale_x or 0) * SCALE_PER_UNIT
    sy = 1.0 + (computed.scale_y or 0) * SCALE_PER_UNIT
    x = rel[:, 0] * sx
    y = rel[:, 1] * sy
    a = math.radians((computed.rotate_xy or 0) * ROTATE_XY_DEG_PER_UNIT)
    cos_a, sin_a = math.cos(a), math.sin(a)
    xy = np.empty_like(rel)
    xy[:, 0] = x * cos_a + y * sin_a + p0[0] + computed.offset_x_cm / 100.0
    xy[:, 1] = -x * sin_a + y * cos_a + p0[1] + computed.offset_y_cm / 100.0
    return LanePlacement(
        lane_id=lane.lane_id,
        status=PlacementStatus.PLACED,
        xy_m=xy,
        width_m=base.width_m,
        elevation_m=base.elevation_m,
    )


@final
@dataclass(frozen=True, slots=True, kw_only=True, eq=False)
class CompiledIntersection:
    """An intersection placed once in its local frame, in flat arrays.

    Lanes are indexed ``0..L-1`` in message order (placed lanes only; ``unplaced`` lists
    the others with their reason). Segment ``s`` joins node ``i = seg_node[s]`` and
    ``i + 1`` of lane ``seg_lane[s]`` (``lane_segments[l]`` lists lane ``l``'s segments as
    rows ``(s, ax, ay, dx, dy, len2)``); zero-length segments are left out. Nodes of every
    placed lane are in ``node_x_m``/``node_y_m`` with ``node_lane`` and ``node_index``.
    Each array has one extra padding entry at the end (far away) that pads the per-cell
    candidate lists.

    ``reach_box_deg``: ``(lat_lo, lat_hi, lon_lo, lon_hi)``, degrees: a fix outside it is
    farther than the search radius from every segment, so no matcher matches it (empty,
    lo > hi, without segments; ``None`` where no box is computed: larger than 500 km,
    near a pole or across the antimeridian). See ``_reach_box_deg``.

    Travel direction: towards node 0 on a lane with the ingressPath bit, away from node 0
    otherwise. ``seg_heading_deg`` is that direction, clockwise from north in [0, 360).
    ``seg_side`` is +1.0 or -1.0 so that ``seg_side * cross(segment, point - start)`` is
    positive when the point lies left of the direction of travel.

    Build with :func:`compile_intersection`; treat as immutable.
    """

    geometry: IntersectionGeometry
    frame: LocalFrame
    search_radius_m: float
    lane_ids: tuple[int, ...]
    lane_is_ingress: tuple[bool, ...]
    lane_signal_groups: tuple[tuple[int, ...], ...]
    placements: tuple[LanePlacement, ...]
    unplaced: tuple[LanePlacement, ...]
    lane_node0_x_m: tuple[float, ...]
    lane_node0_y_m: tuple[float, ...]
    seg_lane: tuple[int, ...]
    lane_segments: tuple[tuple[_SegmentRow, ...], ...]
    seg_ax_m: tuple[float, ...]
    seg_ay_m: tuple[float, ...]
    seg_dx_m: tuple[float, ...]
    seg_dy_m: tuple[float, ...]
    seg_len2_m2: tuple[float, ...]
    seg_len_m: tuple[float, ...]
    seg_s0_m: tuple[float, ...]
    seg_w0_m: tuple[float, ...]
    seg_dw_m: tuple[float, ...]
    seg_heading_deg: tuple[float, ...]
    seg_side: tuple[float, ...]
    seg_node: tuple[int, ...]
    node_x_m: tuple[float, ...]
    node_y_m: tuple[float, ...]
    node_lane: tuple[int, ...]
    node_index: tuple[int, ...]
    arrays: dict[str, npt.NDArray[np.float64] | IntArray]
    segment_index: dict[LaneFilter, _SegmentIndex]
    # segment_index[LaneFilter.INGRESS] again, for the per-fix matcher: a dict lookup by an
    # Enum key hashes it through a Python-level __hash__ (about 0.3 us in CPython).
    ingress_index: _SegmentIndex
    node_index_grid: dict[LaneFilter, _NodeIndex]
    reach_box_deg: tuple[float, float, float, float] | None
    # The array twin's slot arrays per lane filter, built on first use by _array_slots()
    # (the scalar matcher, the per-fix path, never needs them). Filled once per filter,
    # always with the same arrays (a pure function of the fields above).
    array_slots_cache: dict[LaneFilter, _ArraySlots]

    def lane_index(self, lane_id: int) -> int | None:
        """Index of a placed lane, or ``None``."""
        try:
            return self.lane_ids.index(lane_id)
        except ValueError:
            return None


def _lane_in(filt: LaneFilter, lane: Lane) -> bool:
    if filt is LaneFilter.ALL:
        return True
    return lane.is_ingress and lane.lane_type is LaneType.VEHICLE


def _segment_indexes(
    lanes: list[Lane],
    seg_lane: list[int],
    seg_rows: list[_SegmentRow],
    arrays: dict[str, npt.NDArray[np.float64] | IntArray],
    radius_m: float,
    cell_m: float,
) -> dict[LaneFilter, _SegmentIndex]:
    """The segment index of each lane filter. The ingress filter reuses the grid and the
    candidate pairs of ``ALL`` (its candidates are the same test on a subset) when that
    grid is within the ingress filter's own budgets."""
    n_seg = len(seg_lane)
    every = np.arange(n_seg, dtype=np.int64)
    lane_of_seg = arrays["seg_lane"].astype(np.int64)
    grid, key, seg = _segment_pairs(every, arrays, radius_m, cell_m)
    every_index, every_rows = _segment_structure(grid, key, seg, lane_of_seg, seg_rows, None)
    assert every_rows is not None
    lane_ok = [_lane_in(LaneFilter.INGRESS, ln) for ln in lanes]
    ok = np.array([lane_ok[li] for li in seg_lane], dtype=bool)
    m = int(ok.sum())
    keep = ok[seg]
    if grid.nx * grid.ny <= _segment_grid_cell_budget(m) and int(keep.sum()) <= (
        _segment_entry_budget(m)
    ):
        # The same grid and test on a subset: the ingress cells are ALL's, filtered.
        kept = _filtered_cells(every_rows, lane_ok)
        ingress, _ = _segment_structure(grid, key[keep], seg[keep], lane_of_seg, seg_rows, kept)
    else:
        grid, key, seg = _segment_pairs(every[ok], arrays, radius_m, cell_m)
        ingress, _ = _segment_structure(grid, key, seg, lane_of_seg, seg_rows, None)
    return {LaneFilter.ALL: every_index, LaneFilter.INGRESS: ingress}


def _array_slots(compiled: CompiledIntersection, lane_filter: LaneFilter) -> _ArraySlots:
    """The array twin's slot arrays of ``compiled``'s segment index for ``lane_filter``,
    built on the first call and kept in ``compiled.array_slots_cache`` (the same arrays
    every time: they depend only on the compiled intersection)."""
    cached = compiled.array_slots_cache.get(lane_filter)
    if cached is not None:
        return cached
    index = compiled.segment_index[lane_filter]
    arrays = compiled.arrays
    n_seg = len(compiled.seg_lane)
    seg = index.entry_seg
    row_of_ent = index.entry_row
    lane_slot = index.entry_lane_slot
    slot_in_lane = index.entry_slot_in_lane
    shape = index.shape
    n_rows = int(shape.size)
    slot_of_row = np.zeros(n_rows, dtype=np.int64)
    slot_params: dict[int, FloatArray] = {}
    slot_segments: dict[int, IntArray] = {}
    fields = ("seg_ax_m", "seg_ay_m", "seg_dx_m", "seg_dy_m", "seg_len2_m2")
    params_of_segment = np.stack([arrays[f] for f in fields]).astype(np.float64)  # (5, S+1)
    shape_of_ent = shape[row_of_ent]
    for code in np.unique(shape).tolist():
        rows = np.nonzero(shape == code)[0]
        slot_of_row[rows] = np.arange(rows.size)
        ent = np.nonzero(shape_of_ent == code)[0]
        ids = np.full((code // _SHAPE_BASE, code % _SHAPE_BASE, rows.size), n_seg, np.int64)
        ids[lane_slot[ent], slot_in_lane[ent], slot_of_row[row_of_ent[ent]]] = seg[ent]
        slot_segments[code] = ids
        slot_params[code] = np.ascontiguousarray(params_of_segment[:, ids])
    # A small block of positions runs as one group of the largest shape when that is small
    # (at most _PADDED_MAX slots): every row's slots padded to it, contiguous over rows.
    big_l = int(shape.max()) // _SHAPE_BASE if n_rows else 0
    big_s = int((shape % _SHAPE_BASE).max()) if n_rows else 0
    padded_params: FloatArray | None = None
    padded_segments: IntArray | None = None
    if 0 < big_l * big_s <= _PADDED_MAX:
        padded_segments = np.full((big_l, big_s, n_rows), n_seg, dtype=np.int64)
        padded_segments[lane_slot, slot_in_lane, row_of_ent] = seg
        padded_params = np.ascontiguousarray(params_of_segment[:, padded_segments])
    slots = _ArraySlots(
        slot_of_row=slot_of_row,
        slot_params=slot_params,
        slot_segments=slot_segments,
        padded_params=padded_params,
        padded_segments=padded_segments,
    )
    compiled.array_slots_cache[lane_filter] = slots
    return slots


def _node_index(
    filt: LaneFilter,
    lanes: list[Lane],
    node_lane: list[int],
    node_x: list[float],
    node_y: list[float],
    cell_m: float,
) -> _NodeIndex:
    return _node_grid([_lane_in(filt, ln) for ln in lanes], node_lane, node_x, node_y, cell_m)


def compile_intersection(
    geometry: IntersectionGeometry,
    *,
    frame: LocalFrame | None = None,
    search_radius_m: float = DEFAULT_SEARCH_RADIUS_M,
    cell_m: float = DEFAULT_CELL_M,
) -> CompiledIntersection:
    """Place every lane once and build the arrays and grids the matchers use.

    Parameters
    ----------
    geometry : IntersectionGeometry
        The intersection.
    frame : LocalFrame or None
        Its local frame; default :func:`frame_for` ``(geometry)``.
    search_radius_m : float
        > 0 m. The robust matcher never matches a lane farther than this from the vehicle
        (an upper bound on any lateral gate).
    cell_m : float
        > 0 m. The segment grid's smallest cell size (doubled until the index fits its
        budgets, :func:`_segment_entry_budget` and :func:`_segment_grid_cell_budget`).

    Returns
    -------
    CompiledIntersection

    Examples
    --------
    >>> from glosa_core.mapdata import (IntersectionGeometry, IntersectionReferenceId,
    ...     Lane, LaneDirection, Node, Position3D)
    >>> lane = Lane(lane_id=1, direction=LaneDirection.INGRESS_PATH,
    ...             nodes=(Node.xy(1000, 0), Node.xy(5000, 0)))
    >>> g = IntersectionGeometry(id=IntersectionReferenceId(id=1), revision=0,
    ...     ref_point=Position3D(lat_e7=395952649, lon_e7=-1050914122), lanes=(lane,))
    >>> c = compile_intersection(g)
    >>> c.lane_ids, c.seg_heading_deg
    ((1,), (270.0,))
    """
    radius = check_positive("search_radius_m", search_radius_m)
    cell = check_positive("cell_m", cell_m)
    if frame is None:
        frame = frame_for(geometry)
    placed: list[LanePlacement] = []
    unplaced: list[LanePlacement] = []
    lanes: list[Lane] = []
    for lane in geometry.lanes:
        p = lane_placement(lane, geometry, frame)
        if p.placed:
            placed.append(p)
            lanes.append(lane)
        else:
            unplaced.append(p)
    seg: dict[str, list[float]] = {
        k: []
        for k in (
            "seg_ax_m", "seg_ay_m", "seg_dx_m", "seg_dy_m", "seg_len2_m2", "seg_len_m",
            "seg_s0_m", "seg_w0_m", "seg_dw_m", "seg_heading_deg", "seg_side",
        )
    }  # fmt: skip
    seg_lane: list[int] = []
    seg_node: list[int] = []
    node_x: list[float] = []
    node_y: list[float] = []
    node_lane: list[int] = []
    node_idx: list[int] = []
    for li, (lane, p) in enumerate(zip(lanes, placed, strict=True)):
        assert p.xy_m is not None
        assert p.width_m is not None
        xy = p.xy_m.tolist()
        w = p.width_m.tolist()
        s0 = 0.0
        ingress = lane.is_ingress
        node_x.extend(p.xy_m[:, 0].tolist())
        node_y.extend(p.xy_m[:, 1].tolist())
        node_lane.extend([li] * len(xy))
        node_idx.extend(range(len(xy)))
        for i in range(len(xy) - 1):
            dx = xy[i + 1][0] - xy[i][0]
            dy = xy[i + 1][1] - xy[i][1]
            len2 = dx * dx + dy * dy
            length = math.sqrt(len2)
            if len2 > 0.0:
                tx, ty = (-dx, -dy) if ingress else (dx, dy)
                seg["seg_ax_m"].append(xy[i][0])
                seg["seg_ay_m"].append(xy[i][1])
                seg["seg_dx_m"].append(dx)
                seg["seg_dy_m"].append(dy)
                seg["seg_len2_m2"].append(len2)
                seg["seg_len_m"].append(length)
                seg["seg_s0_m"].append(s0)
                seg["seg_w0_m"].append(w[i])
                seg["seg_dw_m"].append(w[i + 1] - w[i])
                seg["seg_heading_deg"].append(math.degrees(math.atan2(tx, ty)) % 360.0)
                seg["seg_side"].append(-1.0 if ingress else 1.0)
                seg_lane.append(li)
                seg_node.append(i)
            s0 += length
    lane_rows: list[list[_SegmentRow]] = [[] for _ in lanes]
    for j, li in enumerate(seg_lane):
        lane_rows[li].append(
            (j, seg["seg_ax_m"][j], seg["seg_ay_m"][j], seg["seg_dx_m"][j], seg["seg_dy_m"][j],
             seg["seg_len2_m2"][j])
        )  # fmt: skip
    arrays: dict[str, npt.NDArray[np.float64] | IntArray] = {}
    pad = {"seg_ax_m": _FAR_M, "seg_ay_m": _FAR_M, "seg_len2_m2": 1.0, "seg_len_m": 1.0}
    for k, values in seg.items():
        arrays[k] = np.array([*values, pad.get(k, 0.0)], dtype=np.float64)
    arrays["seg_lane"] = np.array([*seg_lane, -1], dtype=np.int64)
    arrays["seg_node"] = np.array([*seg_node, -1], dtype=np.int64)
    arrays["node_index"] = np.array([*node_idx, -1], dtype=np.int64)
    arrays["node_x_m"] = np.array([*node_x, _FAR_M], dtype=np.float64)
    arrays["node_y_m"] = np.array([*node_y, _FAR_M], dtype=np.float64)
    arrays["node_lane"] = np.array([*node_lane, -1], dtype=np.int64)
    arrays["lane_ids"] = np.array([*(ln.lane_id for ln in lanes), -1], dtype=np.int64)
    n0x = [float(p.xy_m[0, 0]) for p in placed if p.xy_m is not None]
    n0y = [float(p.xy_m[0, 1]) for p in placed if p.xy_m is not None]
    arrays["lane_node0_x_m"] = np.array([*n0x, 0.0], dtype=np.float64)
    arrays["lane_node0_y_m"] = np.array([*n0y, 0.0], dtype=np.float64)
    segment_index = _segment_indexes(
        lanes, seg_lane, [row for rows in lane_rows for row in rows], arrays, radius, cell
    )
    return CompiledIntersection(
        geometry=geometry,
        frame=frame,
        search_radius_m=radius,
        lane_ids=tuple(ln.lane_id for ln in lanes),
        lane_is_ingress=tuple(ln.is_ingress for ln in lanes),
        lane_signal_groups=tuple(ln.signal_groups() for ln in lanes),
        placements=tuple(placed),
        unplaced=tuple(unplaced),
        lane_node0_x_m=tuple(n0x),
        lane_node0_y_m=tuple(n0y),
        seg_lane=tuple(seg_lane),
        lane_segments=tuple(tuple(rows) for rows in lane_rows),
        node_x_m=tuple(node_x),
        node_y_m=tuple(node_y),
        node_lane=tuple(node_lane),
        node_index=tuple(node_idx),
        arrays=arrays,
        segment_index=segment_index,
        ingress_index=segment_index[LaneFilter.INGRESS],
        node_index_grid={
            f: _node_index(f, lanes, node_lane, node_x, node_y, cell) for f in LaneFilter
        },
        seg_ax_m=tuple(seg["seg_ax_m"]),
        seg_ay_m=tuple(seg["seg_ay_m"]),
        seg_dx_m=tuple(seg["seg_dx_m"]),
        seg_dy_m=tuple(seg["seg_dy_m"]),
        seg_len2_m2=tuple(seg["seg_len2_m2"]),
        seg_len_m=tuple(seg["seg_len_m"]),
        seg_s0_m=tuple(seg["seg_s0_m"]),
        seg_w0_m=tuple(seg["seg_w0_m"]),
        seg_dw_m=tuple(seg["seg_dw_m"]),
        seg_heading_deg=tuple(seg["seg_heading_deg"]),
        seg_side=tuple(seg["seg_side"]),
        seg_node=tuple(seg_node),
        reach_box_deg=_reach_box_deg(arrays, len(seg_lane), radius, frame),
        array_slots_cache={},
    )


_BOX_MAX_SIZE_M: Final = 500_000.0  # larger reach boxes are not converted (no reject)
_BOX_MAX_LAT_DEG: Final = 85.0  # nor boxes reaching nearer a pole
_BOX_SAMPLES: Final = 16  # points per side of the box mapped to latitude and longitude
_BOX_MARGIN_M: Final = 10.0  # plus twice the box's curvature drop, size^2 / (2 R)
_EARTH_MIN_RADIUS_M: Final = 6_335_439.0  # WGS-84 meridian radius at the equator (smallest)
_M_PER_DEG_MIN: Final = _EARTH_MIN_RADIUS_M * math.pi / 180.0  # metres per degree, at least


def _reach_box_deg(
    arrays: dict[str, npt.NDArray[np.float64] | IntArray],
    n_seg: int,
    radius_m: float,
    frame: LocalFrame,
) -> tuple[float, float, float, float] | None:
    """(lat_lo, lat_hi, lon_lo, lon_hi), degrees, holding every fix that any matcher can
    match to a lane of the compiled intersection: the box of all segments grown by the
    search radius, in the local frame, mapped through its boundary (a continuous
    one-to-one map takes the box's extremes to its boundary's) and grown by a margin for
    the curvature between the sampled points and the plane's height. An empty box
    (lo > hi) when there is no segment; ``None`` (no box: reject nothing) for a box
    larger than 500 km, nearer a pole than 5 degrees, or crossing the antimeridian."""
    a = arrays
    if n_seg == 0:
        return (math.inf, -math.inf, math.inf, -math.inf)
    ax, ay = a["seg_ax_m"][:n_seg], a["seg_ay_m"][:n_seg]
    bx, by = ax + a["seg_dx_m"][:n_seg], ay + a["seg_dy_m"][:n_seg]
    r = radius_m
    x0, x1 = float(min(ax.min(), bx.min())) - r, float(max(ax.max(), bx.max())) + r
    y0, y1 = float(min(ay.min(), by.min())) - r, float(max(ay.max(), by.max())) + r
    size = math.hypot(x1 - x0, y1 - y0) + math.hypot(max(abs(x0), abs(x1)), max(abs(y0), abs(y1)))
    if size > _BOX_MAX_SIZE_M:
        return None
    f = np.linspace(0.0, 1.0, _BOX_SAMPLES + 1)
    e = np.concatenate(
        [x0 + f * (x1 - x0), np.full(f.size, x1), x1 - f * (x1 - x0), np.full(f.size, x0)]
    )
    n = np.concatenate(
        [np.full(f.size, y0), y0 + f * (y1 - y0), np.full(f.size, y1), y1 - f * (y1 - y0)]
    )
    geo = frame.from_enu_array(e, n)
    lat, lon = geo.lat_deg, geo.lon_deg
    margin_m = _BOX_MARGIN_M + size * size / _EARTH_MIN_RADIUS_M
    lat_lo = float(lat.min()) - margin_m / _M_PER_DEG_MIN
    lat_hi = float(lat.max()) + margin_m / _M_PER_DEG_MIN
    if not (np.all(np.isfinite(lat)) and np.all(np.isfinite(lon))):
        return None
    if max(abs(lat_lo), abs(lat_hi)) > _BOX_MAX_LAT_DEG:
        return None
    dlon = margin_m / (_M_PER_DEG_MIN * math.cos(math.radians(max(abs(lat_lo), abs(lat_hi)))))
    lon_lo, lon_hi = float(lon.min()) - dlon, float(lon.max()) + dlon
    if lon_lo < -180.0 or lon_hi > 180.0 or lon_hi - lon_lo > 90.0:
        return None
    return (lat_lo, lat_hi, lon_lo, lon_hi)
