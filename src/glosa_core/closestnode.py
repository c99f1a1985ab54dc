"""The paper's lane matcher: the lane of the nearest node (``docs/algorithms.md``), scalar
and array twin.

:func:`match_lane_closest_node` takes the lane of the nearest node among all lane nodes of
the filter (ties: the node first in message order); its distance is the straight line from
the vehicle to node 0 of that lane. :func:`match_lane_closest_node_array` gives the same
result for N positions at once (property-tested). Both are re-exported by
:mod:`glosa_core.lanematch`, beside the robust matcher; its module docstring has the
conventions (frame, headings, distances).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Final, final

import numpy as np
import numpy.typing as npt

from glosa_core._match import (
    FloatArray,
    IntArray,
    MatchStatus,
    _check_position,
    _positions,
    _straight_to_stop,
)
from glosa_core.errors import InvalidInputError
from glosa_core.geometry import CompiledIntersection, LaneFilter

__all__ = [
    "ClosestNodeMatch",
    "ClosestNodeMatchArray",
    "match_lane_closest_node",
    "match_lane_closest_node_array",
]

_CHUNK: Final = 8192  # positions per block in the array twins (bounds temporary memory)
_NODE_GAP_M: Final = 1e-3  # margin of the nearest-node search's stop test (rounding)
_NODE_BLOCK: Final = 1 << 21  # (position, node) pairs per block of the closest-node twin


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class ClosestNodeMatch:
    """Result of :func:`match_lane_closest_node` (the paper's method).

    ``status`` is ``MATCHED`` or ``NO_LANE_NEARBY`` (the filter holds no node).
    """

    status: MatchStatus
    lane_id: int | None = None
    node_index: int | None = None
    node_distance_m: float | None = None
    straight_to_stop_m: float | None = None
    signal_groups: tuple[int, ...] = ()

    def __post_init__(self) -> None:
        if (self.status is MatchStatus.MATCHED) != (self.lane_id is not None):
            raise InvalidInputError("lane_id", "set exactly when MATCHED", self.lane_id)


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class ClosestNodeMatchArray:
    """Result of :func:`match_lane_closest_node_array`: arrays of shape (N,), -1 / NaN
    where the scalar result has ``None``."""

    status: npt.NDArray[np.int8]
    lane_id: IntArray
    node_index: IntArray
    node_distance_m: FloatArray
    straight_to_stop_m: FloatArray


def _nearest_node(
    compiled: CompiledIntersection, lane_filter: LaneFilter, east_m: float, north_m: float
) -> tuple[int, float]:
    """(node, squared distance) of the nearest node of the filter, the first in message
    order on a tie; (-1, inf) if the filter has no node. The same result as a scan of
    every node: rings of cells around the position's cell (clamped into the grid) are
    searched until the nearest node found is nearer than any cell not yet searched."""
    index = compiled.node_index_grid[lane_filter]
    g = index.grid
    xs, ys = compiled.node_x_m, compiled.node_y_m
    starts, nodes = index.starts, index.nodes
    cell = g.cell_m
    fx = (east_m - g.x0_m) / cell
    fy = (north_m - g.y0_m) / cell
    cx = 0 if fx < 0.0 else g.nx - 1 if fx >= g.nx else int(fx)
    cy = 0 if fy < 0.0 else g.ny - 1 if fy >= g.ny else int(fy)
    best = -1
    best_d2 = math.inf
    r = 0
    while True:
        x_lo, x_hi = max(cx - r, 0), min(cx + r, g.nx - 1)
        y_lo, y_hi = max(cy - r, 0), min(cy + r, g.ny - 1)
        for ix in range(x_lo, x_hi + 1):
            edge = ix == cx - r or ix == cx + r
            for iy in range(y_lo, y_hi + 1):
                if not edge and iy != cy - r and iy != cy + r:
                    continue  # inside the ring: searched already
                k = ix * g.ny + iy
                for j in range(starts[k], starts[k + 1]):
                    i = nodes[j]
                    dx = east_m - xs[i]
                    dy = north_m - ys[i]
                    d2 = dx * dx + dy * dy
                    if d2 < best_d2 or (d2 == best_d2 and i < best):
                        best_d2 = d2
                        best = i
        # The distance from the position to the cells not yet searched (beyond each side
        # of the searched square that is not the grid's edge).
        gap = math.inf
        if x_lo > 0:
            gap = min(gap, east_m - (g.x0_m + x_lo * cell))
        if x_hi < g.nx - 1:
            gap = min(gap, g.x0_m + (x_hi + 1) * cell - east_m)
        if y_lo > 0:
            gap = min(gap, north_m - (g.y0_m + y_lo * cell))
        if y_hi < g.ny - 1:
            gap = min(gap, g.y0_m + (y_hi + 1) * cell - north_m)
        if gap == math.inf:
            return (best, best_d2)  # the whole grid searched
        if best >= 0 and gap > math.sqrt(best_d2) + _NODE_GAP_M:
            return (best, best_d2)
        r += 1


def match_lane_closest_node(
    compiled: CompiledIntersection,
    east_m: float,
    north_m: float,
    *,
    lane_filter: LaneFilter = LaneFilter.ALL,
) -> ClosestNodeMatch:
    """The paper's lane match: the lane of the nearest node among all lane nodes.

    Parameters
    ----------
    compiled : CompiledIntersection
        The intersection.
    east_m, north_m : float
        Position in its local frame, metres.
    lane_filter : LaneFilter
        Default ``ALL`` (the paper uses every lane node).

    Returns
    -------
    ClosestNodeMatch
        The lane, the nearest node and its distance, and the paper's distance to the stop
        line: the straight line to node 0 of that lane.

    Examples
    --------
    >>> from glosa_core.geometry import compile_intersection
    >>> from glosa_core.mapdata import (IntersectionGeometry, IntersectionReferenceId,
    ...     Lane, LaneDirection, Node, Position3D)
    >>> lanes = (Lane(lane_id=1, direction=LaneDirection.INGRESS_PATH,
    ...               nodes=(Node.xy(1000, 0), Node.xy(3000, 0))),
    ...          Lane(lane_id=2, direction=LaneDirection.EGRESS_PATH,
    ...               nodes=(Node.xy(-1000, 0), Node.xy(-3000, 0))))
    >>> g = IntersectionGeometry(id=IntersectionReferenceId(id=1), revision=0,
    ...     ref_point=Position3D(lat_e7=395952649, lon_e7=-1050914122), lanes=lanes)
    >>> m = match_lane_closest_node(compile_intersection(g), 43.0, 4.0)
    >>> m.lane_id, m.node_index, m.node_distance_m, m.straight_to_stop_m
    (1, 1, 5.0, 33.24154027718932)
    """
    _check_position(east_m, north_m)
    best, best_d2 = _nearest_node(compiled, lane_filter, east_m, north_m)
    if best < 0:
        return ClosestNodeMatch(status=MatchStatus.NO_LANE_NEARBY)
    lane_i = compiled.node_lane[best]
    return ClosestNodeMatch(
        status=MatchStatus.MATCHED,
        lane_id=compiled.lane_ids[lane_i],
        node_index=compiled.node_index[best],
        node_distance_m=math.sqrt(best_d2),
        straight_to_stop_m=_straight_to_stop(compiled, lane_i, east_m, north_m),
        signal_groups=compiled.lane_signal_groups[lane_i],
    )


def match_lane_closest_node_array(
    compiled: CompiledIntersection,
    east_m: npt.ArrayLike,
    north_m: npt.ArrayLike,
    *,
    lane_filter: LaneFilter = LaneFilter.ALL,
) -> ClosestNodeMatchArray:
    """Numpy twin of :func:`match_lane_closest_node` for N positions (1-D arrays).

    Examples
    --------
    >>> from glosa_core.geometry import compile_intersection
    >>> from glosa_core.mapdata import (IntersectionGeometry, IntersectionReferenceId,
    ...     Lane, LaneDirection, Node, Position3D)
    >>> lanes = (Lane(lane_id=1, direction=LaneDirection.INGRESS_PATH,
    ...               nodes=(Node.xy(1000, 0), Node.xy(3000, 0))),
    ...          Lane(lane_id=2, direction=LaneDirection.EGRESS_PATH,
    ...               nodes=(Node.xy(-1000, 0), Node.xy(-3000, 0))))
    >>> g = IntersectionGeometry(id=IntersectionReferenceId(id=1), revision=0,
    ...     ref_point=Position3D(lat_e7=395952649, lon_e7=-1050914122), lanes=lanes)
    >>> r = match_lane_closest_node_array(compile_intersection(g), [43.0, -35.0], [4.0, 0.0])
    >>> r.lane_id.tolist(), r.node_index.tolist(), r.node_distance_m.tolist()
    ([1, 2], [1, 1], [5.0, 5.0])
    """
    e, n = _positions(east_m, north_m)
    a = compiled.arrays
    index = compiled.node_index_grid[lane_filter]
    size = e.shape[0]
    status = np.empty(size, dtype=np.int8)
    lane_id = np.empty(size, dtype=np.int64)
    node_index = np.empty(size, dtype=np.int64)
    node_d = np.empty(size)
    straight = np.empty(size)
    node_lane = a["node_lane"]
    node_idx_arr = a["node_index"]
    # Every distinct node of the filter (ascending: argmin takes the first on a tie), in
    # blocks of positions that bound the (B, K) temporaries.
    cand = index.unique_array
    if cand.size == 0:
        cand = np.array([node_lane.shape[0] - 1], dtype=np.int64)  # the padding node
    cx, cy = a["node_x_m"][cand], a["node_y_m"][cand]
    step = max(1, min(_CHUNK, _NODE_BLOCK // cand.size))
    for start in range(0, size, step):
        sl = slice(start, min(size, start + step))
        eb, nb = e[sl], n[sl]
        dx = eb[:, None] - cx[None, :]
        dy = nb[:, None] - cy[None, :]
        d2 = dx * dx + dy * dy
        j = np.argmin(d2, axis=1)
        rows = np.arange(eb.shape[0])
        best = cand[j]
        bd2 = d2[rows, j]
        found = node_lane[best] >= 0
        lane_i = node_lane[best]
        sx = eb - a["lane_node0_x_m"][lane_i]
        sy = nb - a["lane_node0_y_m"][lane_i]
        status[sl] = np.where(found, MatchStatus.MATCHED.value, MatchStatus.NO_LANE_NEARBY.value)
        lane_id[sl] = np.where(found, a["lane_ids"][lane_i], -1)
        node_index[sl] = np.where(found, node_idx_arr[best], -1)
        node_d[sl] = np.where(found, np.sqrt(bd2), np.nan)
        straight[sl] = np.where(found, np.sqrt(sx * sx + sy * sy), np.nan)
    return ClosestNodeMatchArray(
        status=status,
        lane_id=lane_id,
        node_index=node_index,
        node_distance_m=node_d,
        straight_to_stop_m=straight,
    )
