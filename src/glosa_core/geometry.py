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
looks at the few segments near the vehicle.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass
from typing import Final, final

import numpy as np
import numpy.typing as npt

from glosa_core._check import check_positive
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
_MAX_CELLS: Final = 400_000  # cell_m grows until the grid has at most this many cells
_NODE_GRID_MARGIN_M: Final = 100.0  # the node grid reaches this far beyond the nodes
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
@dataclass(frozen=True, slots=True, kw_only=True)
class _Grid:
    """A uniform grid over the plane: cell (ix, iy) covers
    ``[x0 + ix*cell, x0 + (ix+1)*cell) x [y0 + iy*cell, ...)``; flat index ``ix*ny + iy``."""

    x0_m: float
    y0_m: float
    cell_m: float
    nx: int
    ny: int

    def flat_index(self, east_m: float, north_m: float) -> int:
        """The flat cell index, or -1 outside the grid."""
        fx = (east_m - self.x0_m) / self.cell_m
        fy = (north_m - self.y0_m) / self.cell_m
        if not (0.0 <= fx < self.nx and 0.0 <= fy < self.ny):
            return -1
        return int(fx) * self.ny + int(fy)

    def flat_index_array(self, east_m: FloatArray, north_m: FloatArray) -> IntArray:
        """Array twin of :meth:`flat_index`."""
        fx = (east_m - self.x0_m) / self.cell_m
        fy = (north_m - self.y0_m) / self.cell_m
        inside = (fx >= 0.0) & (fx < self.nx) & (fy >= 0.0) & (fy < self.ny)
        ix = np.where(inside, fx, 0.0).astype(np.int64)
        iy = np.where(inside, fy, 0.0).astype(np.int64)
        return np.where(inside, ix * self.ny + iy, -1)

    def centres(self) -> tuple[FloatArray, FloatArray]:
        """Cell centres, flat order."""
        ix, iy = np.meshgrid(np.arange(self.nx), np.arange(self.ny), indexing="ij")
        cx = self.x0_m + (ix.ravel() + 0.5) * self.cell_m
        cy = self.y0_m + (iy.ravel() + 0.5) * self.cell_m
        return cx.astype(np.float64), cy.astype(np.float64)


def _make_grid(x_min: float, y_min: float, x_max: float, y_max: float, cell_m: float) -> _Grid:
    cell = cell_m
    while True:
        nx = max(1, math.ceil((x_max - x_min) / cell))
        ny = max(1, math.ceil((y_max - y_min) / cell))
        if nx * ny <= _MAX_CELLS:
            return _Grid(x0_m=x_min, y0_m=y_min, cell_m=cell, nx=nx, ny=ny)
        cell *= 2.0


# One candidate segment in a cell: (segment index, ax_m, ay_m, dx_m, dy_m, len2_m2).
_SegmentRow = tuple[int, float, float, float, float, float]


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class _SegmentIndex:
    """Candidate segments per cell for one lane filter.

    ``cells[k]``: tuple of ``(lane_index, segments)`` for cell ``k``, each segment a row
    ``(s, ax_m, ay_m, dx_m, dy_m, len2_m2)`` (copied for the scalar loop); lanes and
    segments ascending: every segment within the search radius of some point of the cell.
    ``dense``: the same as an ``(ncells, L, S)`` array padded with the padding segment.
    ``tier``: 0 for a cell without candidates, 1 if they fit
    ``small_dense`` (at most 3 lanes of at most 2 segments, the common case), 2 otherwise.
    For the array twin, slot by slot: ``slot_params`` is ``(5, L, S, ncells)`` (ax, ay, dx,
    dy, len2 of candidate slot (lane j, segment i) of every cell, contiguous over cells),
    ``slot_segments`` the ``(L, S, ncells)`` segment ids, and ``shape`` the cell's own
    ``lanes * 1024 + segments`` (lanes, and most segments of one lane; 0 when empty), so each
    position computes only its cell's slots.
    The grid covers the segments' bounding box grown by the search radius, so no segment
    is within the radius of a point outside it.
    """

    grid: _Grid
    cells: tuple[tuple[tuple[int, tuple[_SegmentRow, ...]], ...], ...]
    dense: IntArray
    tier: npt.NDArray[np.int8]
    small_dense: IntArray
    slot_params: npt.NDArray[np.float64]
    slot_segments: IntArray
    shape: npt.NDArray[np.int32]


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class _NodeIndex:
    """Candidate nodes per cell for one lane filter: every node that can be the nearest
    for some point of the cell, ascending. ``dense`` is ``(ncells + 1, K)`` padded with the
    padding node. ``all_nodes`` (every node of the filter) serves points outside the grid."""

    grid: _Grid
    cells: tuple[tuple[int, ...], ...]
    all_nodes: tuple[int, ...]
    dense: IntArray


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
    node_index_grid: dict[LaneFilter, _NodeIndex]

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


def _segment_index(
    filt: LaneFilter,
    lanes: list[Lane],
    seg_lane: list[int],
    arrays: dict[str, npt.NDArray[np.float64] | IntArray],
    radius_m: float,
    cell_m: float,
) -> _SegmentIndex:
    n_seg = len(seg_lane)
    chosen = [s for s in range(n_seg) if _lane_in(filt, lanes[seg_lane[s]])]
    ax, ay = arrays["seg_ax_m"][:n_seg], arrays["seg_ay_m"][:n_seg]
    bx, by = ax + arrays["seg_dx_m"][:n_seg], ay + arrays["seg_dy_m"][:n_seg]
    if chosen:
        pts_x = np.concatenate([ax[chosen], bx[chosen]])
        pts_y = np.concatenate([ay[chosen], by[chosen]])
        lo_x, hi_x = float(pts_x.min()) - radius_m, float(pts_x.max()) + radius_m
        lo_y, hi_y = float(pts_y.min()) - radius_m, float(pts_y.max()) + radius_m
    else:
        lo_x = lo_y = -1.0
        hi_x = hi_y = 1.0
    grid = _make_grid(lo_x, lo_y, hi_x, hi_y, cell_m)
    per_cell: list[dict[int, list[int]]] = [{} for _ in range(grid.nx * grid.ny)]
    half_diag = grid.cell_m * math.sqrt(0.5)
    for s in chosen:
        # Cells whose centre lies within radius + half a diagonal of the segment.
        x_lo = max(0, int((min(ax[s], bx[s]) - radius_m - grid.x0_m) / grid.cell_m) - 1)
        x_hi = min(grid.nx - 1, int((max(ax[s], bx[s]) + radius_m - grid.x0_m) / grid.cell_m) + 1)
        y_lo = max(0, int((min(ay[s], by[s]) - radius_m - grid.y0_m) / grid.cell_m) - 1)
        y_hi = min(grid.ny - 1, int((max(ay[s], by[s]) + radius_m - grid.y0_m) / grid.cell_m) + 1)
        ix, iy = np.meshgrid(np.arange(x_lo, x_hi + 1), np.arange(y_lo, y_hi + 1), indexing="ij")
        cx = grid.x0_m + (ix.ravel() + 0.5) * grid.cell_m
        cy = grid.y0_m + (iy.ravel() + 0.5) * grid.cell_m
        dx, dy = bx[s] - ax[s], by[s] - ay[s]
        t = np.clip(((cx - ax[s]) * dx + (cy - ay[s]) * dy) / (dx * dx + dy * dy), 0.0, 1.0)
        d = np.hypot(cx - (ax[s] + t * dx), cy - (ay[s] + t * dy))
        near = d <= radius_m + half_diag + 1e-9
        for k in (ix.ravel() * grid.ny + iy.ravel())[near].tolist():
            per_cell[k].setdefault(seg_lane[s], []).append(s)

    seg_rows = [
        (s, float(ax[s]), float(ay[s]), float(bx[s] - ax[s]), float(by[s] - ay[s]),
         float(arrays["seg_len2_m2"][s]))
        for s in range(n_seg)
    ]  # fmt: skip

    def freeze(m: dict[int, list[int]]) -> tuple[tuple[int, tuple[_SegmentRow, ...]], ...]:
        return tuple((lane, tuple(seg_rows[s] for s in sorted(m[lane]))) for lane in sorted(m))

    cells = tuple(freeze(m) for m in per_cell)
    n_l = max(1, max(len(r) for r in cells))
    n_s = max(1, max((len(segs) for r in cells for _, segs in r), default=1))
    dense = np.full((len(cells), n_l, n_s), n_seg, dtype=np.int64)  # n_seg = padding
    for k, row in enumerate(cells):
        for j, (_, segs) in enumerate(row):
            dense[k, j, : len(segs)] = [r[0] for r in segs]
    fields = ("seg_ax_m", "seg_ay_m", "seg_dx_m", "seg_dy_m", "seg_len2_m2")
    params = np.stack([arrays[f][dense] for f in fields], axis=1).astype(np.float64)
    small_l, small_s = min(3, n_l), min(2, n_s)
    small_dense = np.ascontiguousarray(dense[:, :small_l, :small_s])
    slot_params = np.ascontiguousarray(params.transpose(1, 2, 3, 0))
    slot_segments = np.ascontiguousarray(dense.transpose(1, 2, 0))
    shape = np.array(
        [len(row) * 1024 + max((len(x) for _, x in row), default=0) for row in cells],
        dtype=np.int32,
    )
    tier = np.array(
        [
            0 if not row else 1 if len(row) <= small_l and all(len(x) <= small_s for _, x in row)
            else 2
            for row in cells
        ],
        dtype=np.int8,
    )  # fmt: skip
    return _SegmentIndex(
        grid=grid,
        cells=cells,
        dense=dense,
        tier=tier,
        small_dense=small_dense,
        slot_params=slot_params,
        slot_segments=slot_segments,
        shape=shape,
    )


def _node_index(
    filt: LaneFilter,
    lanes: list[Lane],
    node_lane: list[int],
    node_x: FloatArray,
    node_y: FloatArray,
    cell_m: float,
) -> _NodeIndex:
    n_node = len(node_lane)
    chosen = np.array(
        [i for i in range(n_node) if _lane_in(filt, lanes[node_lane[i]])], dtype=np.int64
    )
    if chosen.size:
        xs, ys = node_x[chosen], node_y[chosen]
        m = _NODE_GRID_MARGIN_M
        grid = _make_grid(
            float(xs.min()) - m,
            float(ys.min()) - m,
            float(xs.max()) + m,
            float(ys.max()) + m,
            cell_m,
        )
    else:
        xs = ys = np.zeros(0)
        grid = _make_grid(-1.0, -1.0, 1.0, 1.0, cell_m)
    cx, cy = grid.centres()
    h = grid.cell_m / 2.0
    cells_list: list[tuple[int, ...]] = []
    # Exact candidate sets: node j can be nearest for a point of the cell only if its
    # nearest distance to the cell is <= the smallest farthest distance of any node.
    for start in range(0, cx.size, 4096):
        ccx = cx[start : start + 4096, None]
        ccy = cy[start : start + 4096, None]
        ex = np.abs(xs[None, :] - ccx)
        ey = np.abs(ys[None, :] - ccy)
        near2 = np.maximum(ex - h, 0.0) ** 2 + np.maximum(ey - h, 0.0) ** 2
        far2 = (ex + h) ** 2 + (ey + h) ** 2
        best_far2 = far2.min(axis=1, initial=np.inf)
        keep = near2 <= best_far2[:, None] * (1.0 + 1e-9) + 1e-9
        cells_list.extend(tuple(chosen[row].tolist()) for row in keep)
    all_nodes = tuple(chosen.tolist())
    width = max(1, max(len(r) for r in cells_list))
    dense = np.full((len(cells_list), width), n_node, dtype=np.int64)  # n_node = padding
    for k, row in enumerate(cells_list):
        dense[k, : len(row)] = row
    return _NodeIndex(grid=grid, cells=tuple(cells_list), all_nodes=all_nodes, dense=dense)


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
        > 0 m. Grid cell size (doubled until the grid has at most 400 000 cells).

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
        for i, (x, y) in enumerate(xy):
            node_x.append(x)
            node_y.append(y)
            node_lane.append(li)
            node_idx.append(i)
        for i in range(len(xy) - 1):
            dx = xy[i + 1][0] - xy[i][0]
            dy = xy[i + 1][1] - xy[i][1]
            len2 = dx * dx + dy * dy
            length = math.sqrt(len2)
            if len2 > 0.0:
                tx, ty = (-dx, -dy) if lane.is_ingress else (dx, dy)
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
                seg["seg_side"].append(-1.0 if lane.is_ingress else 1.0)
                seg_lane.append(li)
                seg_node.append(i)
            s0 += length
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
    nx_arr = arrays["node_x_m"][:-1].astype(np.float64)
    ny_arr = arrays["node_y_m"][:-1].astype(np.float64)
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
        lane_segments=tuple(
            tuple(
                (
                    k,
                    seg["seg_ax_m"][k],
                    seg["seg_ay_m"][k],
                    seg["seg_dx_m"][k],
                    seg["seg_dy_m"][k],
                    seg["seg_len2_m2"][k],
                )
                for k, li in enumerate(seg_lane)
                if li == i
            )
            for i in range(len(lanes))
        ),
        node_x_m=tuple(node_x),
        node_y_m=tuple(node_y),
        node_lane=tuple(node_lane),
        node_index=tuple(node_idx),
        arrays=arrays,
        segment_index={
            f: _segment_index(f, lanes, seg_lane, arrays, radius, cell) for f in LaneFilter
        },
        node_index_grid={
            f: _node_index(f, lanes, node_lane, nx_arr, ny_arr, cell) for f in LaneFilter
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
    )
