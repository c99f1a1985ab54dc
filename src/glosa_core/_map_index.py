"""The compiled intersection's spatial indexes (private to :mod:`glosa_core.geometry`).

:func:`~glosa_core.geometry.compile_intersection` builds, per lane filter, a segment index
(candidate segments per grid cell, stored only for the cells near some segment, rows with
equal candidates shared) and a node index (each distinct node once, in a uniform grid).
Both are sized by what they index, not by the MAP's extent: see the budgets below. The
functions here know nothing of lanes or lane filters: they take the segments' arrays and
which segments or nodes to index, so that a port can build the same CSR arrays.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Final, final

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]

_ENTRIES_PER_SEGMENT: Final = 64  # candidate-box cells per segment, at most (plus fixed)
_ENTRIES_FIXED: Final = 65536
_GRID_CELLS_PER_SEGMENT: Final = 64  # grid cells per segment, at most (plus fixed; 4 bytes each)
_GRID_CELLS_FIXED: Final = 65536
_NODE_CELLS_PER_NODE: Final = 4  # the node grid has at most about 3x this many cells per node
_BUILD_BLOCK: Final = 1 << 18  # (segment, cell) pairs tested per block (bounds memory)
_SHAPE_BASE: Final = 1024  # a cell's shape code: lanes * _SHAPE_BASE + segments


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


# One candidate segment in a cell: (segment index, ax_m, ay_m, dx_m, dy_m, len2_m2).
_SegmentRow = tuple[int, float, float, float, float, float]
# A cell's candidates for the scalar matcher: (lane index, that lane's segment rows), ...
_CellCandidates = tuple[tuple[int, tuple[_SegmentRow, ...]], ...]


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class _SegmentIndex:
    """Candidate segments per cell for one lane filter, stored for the cells that have any.

    The grid covers the segments' bounding box grown by the search radius (no segment is
    within the radius of a point outside it); the ingress filter shares the grid of
    ``ALL`` (every segment's box) when that grid is within its budgets. A cell's
    candidates are every segment of the filter whose distance to the cell's centre is at
    most the search radius plus half the cell's diagonal (so every segment within the
    radius of some point of the cell), lanes and segments ascending. Only cells with
    candidates are stored ("rows").

    For the scalar matcher, ``cells`` maps a flat cell index to its candidates, a tuple of
    ``(lane_index, segments)``, each segment a row ``(s, ax_m, ay_m, dx_m, dy_m, len2_m2)``
    (the rows of ``CompiledIntersection.lane_segments``); an absent cell has no
    candidates. Cells whose candidates are equal share one tuple (most neighbouring cells
    hold the same segments; a C port keeps the same as CSR arrays, cell -> row ->
    segments). ``row_of_cell``: ``(nx*ny,)`` int32, the row of a cell or -1 (the array
    twin's lookup). ``shape``: per row, ``lanes * 1024 + segments`` (lanes, and most
    segments of one lane). ``entry_seg``, ``entry_row``, ``entry_lane_slot`` and
    ``entry_slot_in_lane``: per stored candidate (cell order), its segment, its row, its
    lane's place in the row and its place in that lane's candidates (from these
    :func:`_array_slots` builds the array twin's slot arrays on first use).
    ``entries`` is the number of stored (cell, segment) candidates.

    Size: the cell size starts at ``cell_m`` and doubles until the grid has at most
    :func:`_segment_grid_cell_budget` cells and the segments' candidate boxes at most
    :func:`_segment_entry_budget` cells in all, so the index is bounded by a function of
    the number of segments, whatever the MAP's extent or node sizes.
    """

    grid: _Grid
    cells: dict[int, _CellCandidates]
    row_of_cell: npt.NDArray[np.int32]
    shape: npt.NDArray[np.int32]
    entry_seg: IntArray
    entry_row: IntArray
    entry_lane_slot: IntArray
    entry_slot_in_lane: IntArray
    entries: int


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class _ArraySlots:
    """The array twin's candidate slots of one :class:`_SegmentIndex` (built by
    :func:`_array_slots` on the first :func:`~glosa_core.lanematch.match_lane_array`).

    Rows are grouped by shape: ``slot_params[code]`` is ``(5, L, S, m)`` (ax, ay, dx, dy,
    len2 of candidate slot (lane j, segment i) of the ``m`` rows of that shape, padded
    with the padding segment), ``slot_segments[code]`` the ``(L, S, m)`` segment ids, and
    ``slot_of_row`` a row's column in its shape's arrays. When the largest shape has at
    most 32 slots, ``padded_params`` ``(5, L, S, rows)`` and ``padded_segments``
    ``(L, S, rows)`` hold every row padded to it (for small blocks).
    """

    slot_of_row: IntArray
    slot_params: dict[int, FloatArray]
    slot_segments: dict[int, IntArray]
    padded_params: FloatArray | None
    padded_segments: IntArray | None


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class _NodeIndex:
    """The nodes of one lane filter in a uniform grid, for the nearest-node search.

    ``unique_nodes``: the filter's nodes ascending, each node that coincides exactly with
    an earlier one left out (it can never be the nearest: the first in message order wins
    a tie). ``starts``/``nodes``: CSR arrays over the grid's flat cells (cell ``k`` holds
    ``nodes[starts[k]:starts[k + 1]]``, ascending). The cell size is chosen from the
    nodes' extent and count so the grid has at most about three cells per unique node.
    """

    grid: _Grid
    unique_nodes: tuple[int, ...]
    unique_array: IntArray
    starts: tuple[int, ...]
    nodes: tuple[int, ...]


def _segment_entry_budget(n_segments: int) -> int:
    """Most candidate-box cells (so stored entries) a segment index may hold.

    Examples
    --------
    >>> _segment_entry_budget(100)
    71936
    """
    return _ENTRIES_PER_SEGMENT * n_segments + _ENTRIES_FIXED


def _segment_grid_cell_budget(n_segments: int) -> int:
    """Most grid cells (the ``row_of_cell`` table) a segment index may have.

    Examples
    --------
    >>> _segment_grid_cell_budget(100)
    71936
    """
    return _GRID_CELLS_PER_SEGMENT * n_segments + _GRID_CELLS_FIXED


def _segment_boxes(
    lo: FloatArray, hi: FloatArray, origin: float, cell: float, n: int, reach: float
) -> tuple[IntArray, IntArray]:
    """First and last cell along one axis of each segment's box grown by ``reach`` (one
    cell of margin each side against rounding), clipped to ``[0, n)``."""
    first = np.floor((lo - reach - origin) / cell).astype(np.int64) - 1
    last = np.floor((hi + reach - origin) / cell).astype(np.int64) + 1
    return np.clip(first, 0, n - 1), np.clip(last, 0, n - 1)


def _segment_pairs(
    chosen: IntArray,
    arrays: dict[str, npt.NDArray[np.float64] | IntArray],
    radius_m: float,
    cell_m: float,
) -> tuple[_Grid, IntArray, IntArray]:
    """The grid of the segments ``chosen`` and their candidate (cell, segment) pairs,
    sorted by cell, then segment."""
    m = int(chosen.size)
    ax = arrays["seg_ax_m"][chosen].astype(np.float64)
    ay = arrays["seg_ay_m"][chosen].astype(np.float64)
    dx = arrays["seg_dx_m"][chosen].astype(np.float64)
    dy = arrays["seg_dy_m"][chosen].astype(np.float64)
    bx, by = ax + dx, ay + dy
    x_min, x_max = np.minimum(ax, bx), np.maximum(ax, bx)
    y_min, y_max = np.minimum(ay, by), np.maximum(ay, by)
    if m:
        lo_x, hi_x = float(x_min.min()) - radius_m, float(x_max.max()) + radius_m
        lo_y, hi_y = float(y_min.min()) - radius_m, float(y_max.max()) + radius_m
    else:
        lo_x = lo_y = -1.0
        hi_x = hi_y = 1.0
    # The cell size: cell_m, doubled until the grid and the candidate boxes fit the budgets.
    cell = cell_m
    while True:
        nx = math.floor((hi_x - lo_x) / cell) + 1  # the far edge hi itself is inside
        ny = math.floor((hi_y - lo_y) / cell) + 1
        reach = radius_m + cell * math.sqrt(0.5)
        x_lo, x_hi = _segment_boxes(x_min, x_max, lo_x, cell, nx, reach)
        y_lo, y_hi = _segment_boxes(y_min, y_max, lo_y, cell, ny, reach)
        box = (x_hi - x_lo + 1) * (y_hi - y_lo + 1)
        if nx * ny <= _segment_grid_cell_budget(m) and int(box.sum()) <= _segment_entry_budget(m):
            break
        cell *= 2.0
    grid = _Grid(x0_m=lo_x, y0_m=lo_y, cell_m=cell, nx=nx, ny=ny)
    # Every (segment, cell) of the boxes, in blocks, kept if the cell's centre is within
    # reach of the segment (plus a tolerance for rounding: a superset is harmless).
    scale = max(1.0, abs(lo_x), abs(hi_x), abs(lo_y), abs(hi_y))
    limit = reach + 1e-9 * scale
    keys: list[IntArray] = []
    segs: list[IntArray] = []
    ends = np.cumsum(box)
    first = 0
    while first < m:
        base = int(ends[first - 1]) if first else 0
        last = max(first + 1, int(np.searchsorted(ends, base + _BUILD_BLOCK, side="right")))
        sel = np.arange(first, last)
        first = last
        counts = box[sel]
        rep = np.repeat(sel, counts)
        local = np.arange(int(counts.sum())) - np.repeat(np.cumsum(counts) - counts, counts)
        cy_n = (y_hi - y_lo + 1)[rep]
        ix = x_lo[rep] + local // cy_n
        iy = y_lo[rep] + local % cy_n
        px = lo_x + (ix + 0.5) * cell - ax[rep]
        py = lo_y + (iy + 0.5) * cell - ay[rep]
        sdx, sdy = dx[rep], dy[rep]
        t = np.clip((px * sdx + py * sdy) / (sdx * sdx + sdy * sdy), 0.0, 1.0)
        near = np.hypot(px - t * sdx, py - t * sdy) <= limit
        keys.append((ix * ny + iy)[near])
        segs.append(chosen[rep[near]])
    key = np.concatenate(keys) if keys else np.zeros(0, np.int64)
    seg = np.concatenate(segs) if segs else np.zeros(0, np.int64)
    order = np.lexsort((seg, key))  # by cell, then segment (so lane) ascending
    return (grid, key[order], seg[order])


# The scalar candidates of one lane filter, by stored row (cell): the rows' flat cell
# indexes, for each the first row with the same candidates (its representative), and the
# candidates of each representative (an empty tuple for the others).
_ScalarRows = tuple[list[int], list[int], list[_CellCandidates]]


def _segment_structure(
    grid: _Grid,
    key: IntArray,
    seg: IntArray,
    seg_lane: IntArray,
    seg_rows: list[_SegmentRow],
    cells: dict[int, _CellCandidates] | None,
) -> tuple[_SegmentIndex, _ScalarRows | None]:
    """The index of sorted candidate pairs: the scalar matcher's candidates per cell
    (``cells`` when given, else built here and also returned by row, for
    :func:`_filtered_cells`) and the array twin's entry places (its slot arrays are built
    lazily, by :func:`_array_slots`)."""
    nx, ny = grid.nx, grid.ny
    lane = seg_lane[seg]
    n_ent = int(key.size)
    new_row = np.ones(n_ent, dtype=bool)
    new_row[1:] = key[1:] != key[:-1]
    new_group = new_row.copy()
    new_group[1:] |= lane[1:] != lane[:-1]
    row_first = np.nonzero(new_row)[0]
    group_first = np.nonzero(new_group)[0]
    row_keys = key[row_first]
    n_rows = int(row_first.size)
    row_of_ent = np.cumsum(new_row) - 1
    group_of_ent = np.cumsum(new_group) - 1
    group_row = row_of_ent[group_first]
    group_size = np.diff(np.append(group_first, n_ent))
    row_groups_first = np.searchsorted(group_row, np.arange(n_rows))
    lanes_per_row = np.diff(np.append(row_groups_first, group_first.size))
    segs_per_row = (
        np.maximum.reduceat(group_size, row_groups_first) if n_rows else np.zeros(0, np.int64)
    )
    shape = (lanes_per_row * _SHAPE_BASE + segs_per_row).astype(np.int32)
    row_of_cell = np.full(nx * ny, -1, dtype=np.int32)
    row_of_cell[row_keys] = np.arange(n_rows, dtype=np.int32)
    slot_in_lane = np.arange(n_ent) - group_first[group_of_ent]

    scalar: _ScalarRows | None = None
    if cells is None:
        # The scalar matcher's candidates, cell -> its lanes' groups -> segment rows.
        # Tuples are built once per distinct row (candidate list) and shared by the cells
        # holding it: most neighbouring cells hold the same segments.
        rep = _first_equal_row(
            seg, row_first, row_of_ent, slot_in_row=np.arange(n_ent) - row_first[row_of_ent]
        )
        seg_list = seg.tolist()
        group_bounds = [*group_first.tolist(), n_ent]
        group_lane = lane[group_first].tolist()
        row_bounds = [*row_groups_first.tolist(), int(group_first.size)]
        built: list[_CellCandidates] = [()] * n_rows
        for r in np.nonzero(rep == np.arange(n_rows))[0].tolist():
            groups: list[tuple[int, tuple[_SegmentRow, ...]]] = []
            for g in range(row_bounds[r], row_bounds[r + 1]):
                segs = seg_list[group_bounds[g] : group_bounds[g + 1]]
                groups.append((group_lane[g], tuple([seg_rows[i] for i in segs])))
            built[r] = tuple(groups)
        keys, reps = row_keys.tolist(), rep.tolist()
        cells = dict(zip(keys, [built[r] for r in reps], strict=True))
        scalar = (keys, reps, built)
    index = _SegmentIndex(
        grid=grid,
        cells=cells,
        row_of_cell=row_of_cell,
        shape=shape,
        entry_seg=seg,
        entry_row=row_of_ent,
        entry_lane_slot=group_of_ent - row_groups_first[row_of_ent],
        entry_slot_in_lane=slot_in_lane,
        entries=n_ent,
    )
    return index, scalar


def _filtered_cells(scalar: _ScalarRows, lane_ok: list[bool]) -> dict[int, _CellCandidates]:
    """The scalar candidates per cell of a lane filter that keeps the lanes ``lane_ok`` of
    a larger filter with the same grid and candidate test (``scalar``, that filter's):
    each distinct row filtered once, cells left with no lane dropped."""
    keys, reps, rows = scalar
    kept = [tuple([group for group in row if lane_ok[group[0]]]) if row else () for row in rows]
    return {k: kept[r] for k, r in zip(keys, reps, strict=True) if kept[r]}


# Multipliers of the row fingerprint in _first_equal_row (any odd 64-bit constants: a
# collision is detected and only costs the sharing).
_ROW_HASH_SEG: Final = 0x9E3779B97F4A7C15
_ROW_HASH_POS: Final = 0xC2B2AE3D27D4EB4F


def _first_equal_row(
    seg: IntArray, row_first: IntArray, row_of_ent: IntArray, slot_in_row: IntArray
) -> IntArray:
    """For each row of the sorted candidates (entries ``row_first[r]`` to the next row's
    first), the first row with exactly the same segments in the same order (itself if
    none earlier). Rows are compared through a fingerprint (a wrapping sum over the
    entries of a product of segment and place), then checked entry by entry; on any
    fingerprint collision every row is its own (no sharing)."""
    n_rows = int(row_first.size)
    n_ent = int(seg.size)
    if n_rows == 0:
        return np.zeros(0, dtype=np.int64)
    u_seg = seg.astype(np.uint64) + np.uint64(1)
    u_pos = slot_in_row.astype(np.uint64) + np.uint64(1)
    mix: npt.NDArray[np.uint64] = np.bitwise_xor(
        u_seg * np.uint64(_ROW_HASH_SEG), u_pos * np.uint64(_ROW_HASH_POS)
    )
    mix = np.bitwise_xor(mix, mix >> np.uint64(29))
    row_len = np.diff(np.append(row_first, n_ent))
    finger = np.add.reduceat(mix * np.uint64(_ROW_HASH_SEG), row_first)
    finger += row_len.astype(np.uint64) * np.uint64(_ROW_HASH_POS)
    _, first, inverse = np.unique(finger, return_index=True, return_inverse=True)
    rep = first[inverse.reshape(-1)].astype(np.int64)
    same_len = bool(np.all(row_len[rep] == row_len))
    if same_len and bool(np.all(seg[row_first[rep][row_of_ent] + slot_in_row] == seg)):
        return rep
    return np.arange(n_rows, dtype=np.int64)


def _node_grid(
    lane_ok: list[bool],
    node_lane: list[int],
    node_x: list[float],
    node_y: list[float],
    cell_m: float,
) -> _NodeIndex:
    """The node index of the nodes of the lanes ``lane_ok`` (see :class:`_NodeIndex`)."""
    seen: set[tuple[float, float]] = set()
    unique: list[int] = []
    for i, li in enumerate(node_lane):
        if lane_ok[li]:
            p = (node_x[i], node_y[i])
            if p not in seen:  # a later coincident node never wins (first on a tie)
                seen.add(p)
                unique.append(i)
    ids = np.array(unique, dtype=np.int64)
    if unique:
        xs = np.array([node_x[i] for i in unique])
        ys = np.array([node_y[i] for i in unique])
        lo_x, lo_y = float(xs.min()), float(ys.min())
        w, h = float(xs.max()) - lo_x, float(ys.max()) - lo_y
        n = len(unique)
        k = _NODE_CELLS_PER_NODE * n
        cell = max(
            cell_m, math.sqrt(w * h / k), max(w, h) / k, 1e-9 * max(1.0, abs(lo_x), abs(lo_y))
        )
    else:
        xs = ys = np.zeros(0)
        lo_x = lo_y = w = h = 0.0
        cell = cell_m
    nx = math.floor(w / cell) + 1
    ny = math.floor(h / cell) + 1
    grid = _Grid(x0_m=lo_x, y0_m=lo_y, cell_m=cell, nx=nx, ny=ny)
    ix = np.clip(np.floor((xs - lo_x) / cell).astype(np.int64), 0, nx - 1)
    iy = np.clip(np.floor((ys - lo_y) / cell).astype(np.int64), 0, ny - 1)
    key = ix * ny + iy
    order = np.lexsort((ids, key))
    starts = np.searchsorted(key[order], np.arange(nx * ny + 1))
    return _NodeIndex(
        grid=grid,
        unique_nodes=tuple(unique),
        unique_array=ids,
        starts=tuple(starts.tolist()),
        nodes=tuple(ids[order].tolist()),
    )
