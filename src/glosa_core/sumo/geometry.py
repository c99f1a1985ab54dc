"""The SUMO approach as MAP-like geometry, and the distance to the stop line from it.

:func:`intersection_geometry` builds a :class:`~glosa_core.mapdata.IntersectionGeometry`
from SUMO lane shapes, as a MAP encoder would: node 0 of an ingress lane is its stop line
(the end of the SUMO lane), later nodes go upstream as node-XY offsets in centimetres
(each at most 327.67 m, the node-XY6 range, so long straight lanes get intermediate
nodes). SUMO's plane is the MAP's local east-north plane with the intersection centre at
the reference point.

The loop does not ask SUMO how far a vehicle is from the line: :func:`distance_to_stop_line_m`
projects the vehicle's position onto the lane's nodes as decoded from the geometry.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from typing import Final, final

from glosa_core._check import check_finite, check_positive
from glosa_core.errors import InvalidInputError
from glosa_core.mapdata import (
    AllowedManeuvers,
    Connection,
    IntersectionGeometry,
    IntersectionReferenceId,
    Lane,
    LaneDirection,
    Node,
    NodeKind,
    Position3D,
    RegulatorySpeedLimit,
    SpeedLimitType,
)

__all__ = [
    "LaneShape",
    "distance_to_stop_line_m",
    "intersection_geometry",
    "lane_points_m",
]

_MAX_STEP_CM: Final = 32000  # below the node-XY6 limit of 32767 cm
_SPEED_UNIT_MPS: Final = 0.02  # DE_Velocity


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class LaneShape:
    """A SUMO lane: its MAP lane id, points in driving order (m), and what it is.

    For an ingress lane, ``signal_group`` and ``connects_to`` (the egress lane id) are set.
    """

    lane_id: int
    points_m: tuple[tuple[float, float], ...]
    ingress: bool
    signal_group: int | None = None
    connects_to: int | None = None

    def __post_init__(self) -> None:
        if len(self.points_m) < 2:
            raise InvalidInputError("points_m", "at least two points", len(self.points_m))
        for x, y in self.points_m:
            check_finite("x", x)
            check_finite("y", y)
        if self.ingress and (self.signal_group is None or self.connects_to is None):
            raise InvalidInputError("signal_group/connects_to", "set for an ingress lane", None)


def _nodes(points_m: tuple[tuple[float, float], ...]) -> tuple[Node, ...]:
    # Integer centimetres first, so that offsets add up to exactly the rounded points.
    pts = [(round(x * 100.0), round(y * 100.0)) for x, y in points_m]
    nodes = [Node.xy(pts[0][0], pts[0][1])]
    for (x0, y0), (x1, y1) in itertools.pairwise(pts):
        dx, dy = x1 - x0, y1 - y0
        steps = max(1, math.ceil(max(abs(dx), abs(dy)) / _MAX_STEP_CM))
        px, py = x0, y0
        for k in range(1, steps + 1):
            nx, ny = x0 + (dx * k) // steps, y0 + (dy * k) // steps
            nodes.append(Node.xy(nx - px, ny - py))
            px, py = nx, ny
    return tuple(nodes)


def intersection_geometry(
    lanes: tuple[LaneShape, ...],
    *,
    ref_point: Position3D,
    speed_limit_mps: float,
    intersection_id: int = 1,
) -> IntersectionGeometry:
    """A MAP IntersectionGeometry for SUMO lanes (ingress lanes listed from the stop line).

    Parameters
    ----------
    lanes : tuple of LaneShape
        Points in driving order; an ingress lane's last point is its stop line.
    ref_point : Position3D
        Where SUMO's origin lies on the earth.
    speed_limit_mps : float
        Sent as the intersection's vehicleMaxSpeed.
    intersection_id : int, optional

    Examples
    --------
    >>> lane = LaneShape(lane_id=1, points_m=((-1000.0, -1.6), (-7.2, -1.6)), ingress=True,
    ...                  signal_group=1, connects_to=2)
    >>> g = intersection_geometry((lane,), ref_point=Position3D(lat_e7=480000000,
    ...                           lon_e7=110000000), speed_limit_mps=13.89)
    >>> nodes = g.lanes[0].nodes
    >>> (nodes[0].x_cm, nodes[0].y_cm, len(nodes))
    (-720, -160, 5)
    """
    limit = check_positive("speed_limit_mps", speed_limit_mps)
    out: list[Lane] = []
    for shape in lanes:
        if shape.ingress:
            upstream_first = tuple(reversed(shape.points_m))  # from the stop line outwards
            connections: tuple[Connection, ...] = (
                Connection(
                    connecting_lane_id=shape.connects_to if shape.connects_to is not None else 0,
                    maneuver=AllowedManeuvers.STRAIGHT,
                    signal_group=shape.signal_group,
                    connection_id=shape.lane_id,
                ),
            )
            out.append(
                Lane(
                    lane_id=shape.lane_id,
                    direction=LaneDirection.INGRESS_PATH,
                    ingress_approach=1,
                    maneuvers=AllowedManeuvers.STRAIGHT,
                    nodes=_nodes(upstream_first),
                    connections=connections,
                )
            )
        else:
            out.append(
                Lane(
                    lane_id=shape.lane_id,
                    direction=LaneDirection.EGRESS_PATH,
                    egress_approach=2,
                    nodes=_nodes(shape.points_m),
                )
            )
    return IntersectionGeometry(
        id=IntersectionReferenceId(id=intersection_id),
        revision=1,
        ref_point=ref_point,
        lanes=tuple(out),
        lane_width_cm=320,
        speed_limits=(
            RegulatorySpeedLimit(
                kind=SpeedLimitType.VEHICLE_MAX_SPEED, speed_002mps=round(limit / _SPEED_UNIT_MPS)
            ),
        ),
        name="sumo",
    )


def lane_points_m(lane: Lane) -> tuple[tuple[float, float], ...]:
    """A lane's nodes as absolute points in metres (node-XY offsets accumulated).

    Raises
    ------
    InvalidInputError
        For a computed lane, a node-LatLon or an unknown offset (not produced here).

    Examples
    --------
    >>> lane = Lane(lane_id=1, direction=LaneDirection.INGRESS_PATH,
    ...             nodes=(Node.xy(-720, -160), Node.xy(-30000, 0)))
    >>> lane_points_m(lane)
    ((-7.2, -1.6), (-307.2, -1.6))
    """
    if lane.nodes is None:
        raise InvalidInputError("lane", "a lane with nodes", lane.lane_id)
    x_cm = y_cm = 0
    out: list[tuple[float, float]] = []
    for node in lane.nodes:
        if node.kind is NodeKind.LAT_LON or node.x_cm is None or node.y_cm is None:
            raise InvalidInputError("nodes", "known node-XY offsets", node.kind)
        x_cm += node.x_cm
        y_cm += node.y_cm
        out.append((x_cm / 100.0, y_cm / 100.0))
    return tuple(out)


def distance_to_stop_line_m(
    points_m: tuple[tuple[float, float], ...],
    x_m: float,
    y_m: float,
    *,
    max_offset_m: float = 3.0,
) -> float | None:
    """Distance along an ingress lane from a position to its stop line (node 0).

    Parameters
    ----------
    points_m : tuple of (float, float)
        The lane's points from the stop line outwards (:func:`lane_points_m`).
    x_m, y_m : float
        The position, m.
    max_offset_m : float, optional
        Farther than this from the lane's centre line gives ``None``.

    Returns
    -------
    float or None
        Metres, negative past the stop line (projection beyond node 0); ``None`` when the
        position is not on the lane.

    Examples
    --------
    >>> pts = ((-7.2, -1.6), (-307.2, -1.6), (-607.2, -1.6))
    >>> distance_to_stop_line_m(pts, -400.0, -1.0)
    392.8
    >>> distance_to_stop_line_m(pts, -400.0, 10.0) is None
    True
    """
    best: tuple[float, float] | None = None  # (lateral offset, distance along)
    along_start = 0.0
    for i in range(len(points_m) - 1):
        ax, ay = points_m[i]
        bx, by = points_m[i + 1]
        seg = math.hypot(bx - ax, by - ay)
        if seg <= 0.0:
            continue
        ux, uy = (bx - ax) / seg, (by - ay) / seg
        t = (x_m - ax) * ux + (y_m - ay) * uy
        lo = -math.inf if i == 0 else 0.0  # beyond node 0: past the stop line
        t = min(max(t, lo), seg)
        lateral = math.hypot(x_m - (ax + t * ux), y_m - (ay + t * uy))
        if best is None or lateral < best[0]:
            best = (lateral, along_start + t)
        along_start += seg
    if best is None or best[0] > max_offset_m:
        return None
    return round(best[1], 6)
