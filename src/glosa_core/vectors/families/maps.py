"""The MAPs the geometry and lane-matching families use (pure)."""

from __future__ import annotations

from typing import Final

from glosa_core.mapdata import (
    AllowedManeuvers,
    ComputedLane,
    Connection,
    IntersectionGeometry,
    IntersectionReferenceId,
    Lane,
    LaneDirection,
    LaneType,
    Node,
    NodeKind,
    Position3D,
)

__all__ = [
    "REF",
    "boundaries_geometry",
    "directions_geometry",
    "egress_only_geometry",
    "placement_geometry",
    "synthetic_geometry",
]

REF: Final = Position3D(lat_e7=395952649, lon_e7=-1050914122, elevation_dm=16770)
_IN: Final = LaneDirection.INGRESS_PATH
_OUT: Final = LaneDirection.EGRESS_PATH


def _conn(lane_id: int, group: int, maneuver: AllowedManeuvers) -> Connection:
    return Connection(connecting_lane_id=lane_id, signal_group=group, maneuver=maneuver)


def synthetic_geometry() -> IntersectionGeometry:
    """A small synthetic intersection that exercises every gate and placement rule.

    West leg: ingress lanes 1 and 2 (eastbound, lane 2 widens at node 1), computed ingress
    lane 7 (lane 2 moved 3.66 m south), egress lane 3; north leg: curved ingress lane 4,
    node-LatLon egress lane 9; east leg: egress lane 5 (rises at node 1), computed egress
    lane 10 (lane 5 scaled, turned 90 degrees clockwise and moved); a crosswalk (lane 6)
    with the ingress bit; lane 8 with an unknown offset (not placeable).

    >>> [lane.lane_id for lane in synthetic_geometry().lanes]
    [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]
    """
    s, left, right = AllowedManeuvers.STRAIGHT, AllowedManeuvers.LEFT, AllowedManeuvers.RIGHT
    xy = Node.xy
    lanes = (
        Lane(
            lane_id=1,
            direction=_IN,
            nodes=(xy(-1000, -183), xy(-4000, 0), xy(-4000, 0)),
            connections=(_conn(5, 2, s), _conn(9, 3, left)),
        ),
        Lane(
            lane_id=2,
            direction=_IN,
            nodes=(xy(-1000, -549), xy(-4000, 0, d_width_cm=34), xy(-4000, 0)),
            connections=(_conn(5, 4, s),),
        ),
        Lane(lane_id=3, direction=_OUT, nodes=(xy(-1000, 183), xy(-4000, 0))),
        Lane(
            lane_id=4,
            direction=_IN,
            nodes=(xy(-183, 1000), xy(0, 2000), xy(2000, 2000)),
            connections=(_conn(3, 6, right), _conn(5, 6, left)),
        ),
        Lane(lane_id=5, direction=_OUT, nodes=(xy(1000, -183), xy(4000, 0, d_elevation_dm=5))),
        Lane(
            lane_id=6,
            direction=_IN,
            lane_type=LaneType.CROSSWALK,
            nodes=(xy(-800, -1000), xy(0, 2000)),
        ),
        Lane(
            lane_id=7,
            direction=_IN,
            computed=ComputedLane(reference_lane_id=2, offset_x_cm=0, offset_y_cm=-366),
            connections=(_conn(5, 4, s),),
        ),
        Lane(
            lane_id=8,
            direction=_IN,
            nodes=(Node(kind=NodeKind.XY2, x_cm=None, y_cm=0), xy(-4000, 0)),
        ),
        Lane(
            lane_id=9,
            direction=_OUT,
            nodes=(Node(kind=NodeKind.LAT_LON, lat_e7=395955649, lon_e7=-1050913822), xy(0, 3000)),
        ),
        Lane(
            lane_id=10,
            direction=_OUT,
            computed=ComputedLane(
                reference_lane_id=5, offset_x_cm=0, offset_y_cm=-1000, rotate_xy=7200, scale_x=200
            ),
        ),
    )
    return IntersectionGeometry(
        id=IntersectionReferenceId(id=9001),
        revision=0,
        ref_point=REF,
        lanes=lanes,
        lane_width_cm=366,
    )


def egress_only_geometry() -> IntersectionGeometry:
    lane = Lane(lane_id=1, direction=_OUT, nodes=(Node.xy(1000, 0), Node.xy(4000, 0)))
    return IntersectionGeometry(
        id=IntersectionReferenceId(id=9002), revision=0, ref_point=REF, lanes=(lane,)
    )


def directions_geometry() -> IntersectionGeometry:
    """Lane 1 with both path bits (west leg, y = 0), lane 2 with neither (y = +20 m).

    >>> [lane.direction for lane in directions_geometry().lanes]  # doctest: +ELLIPSIS
    [<LaneDirection...: 3>, <LaneDirection: 0>]
    """
    lanes = (
        Lane(lane_id=1, direction=_IN | _OUT, nodes=(Node.xy(-1000, 0), Node.xy(-4000, 0))),
        Lane(
            lane_id=2, direction=LaneDirection(0), nodes=(Node.xy(-1000, 2000), Node.xy(-4000, 0))
        ),
    )
    return IntersectionGeometry(
        id=IntersectionReferenceId(id=9003), revision=0, ref_point=REF, lanes=lanes
    )


def placement_geometry(*, ref_elevation_known: bool = True) -> IntersectionGeometry:
    """Placement corner cases (issue 15).

    Lane 1: two XY nodes, a node-LatLon, then an XY node (the XY sum restarts at the
    LatLon node). Lane 2: computed from lane 3, itself computed from lane 4 (not placed:
    ``reference-lane-computed``). Lane 4: the running width goes negative at node 1
    (-34 cm, reported 0) and back to +66 cm at node 2 (reported 0.66 m, the running value
    is not clamped); elevation +5 dm from node 1 on. Lane 5: computed from missing lane 99.
    Lane 6: computed from lane 7, whose offset is unknown. With ``ref_elevation_known``
    false the reference point has no elevation (elevations unknown).

    >>> [lane.lane_id for lane in placement_geometry().lanes]
    [1, 2, 3, 4, 5, 6, 7]
    """
    xy = Node.xy
    lanes = (
        Lane(
            lane_id=1,
            direction=_IN,
            nodes=(
                xy(-1000, 300),
                xy(-2000, 0),
                Node(kind=NodeKind.LAT_LON, lat_e7=REF.lat_e7 + 900, lon_e7=REF.lon_e7 - 6000),
                xy(-1500, 0),
            ),
        ),
        Lane(
            lane_id=2,
            direction=_IN,
            computed=ComputedLane(reference_lane_id=3, offset_x_cm=0, offset_y_cm=-366),
        ),
        Lane(
            lane_id=3,
            direction=_IN,
            computed=ComputedLane(reference_lane_id=4, offset_x_cm=0, offset_y_cm=-366),
        ),
        Lane(
            lane_id=4,
            direction=_IN,
            nodes=(
                xy(-1000, -1500),
                xy(-2000, 0, d_width_cm=-400, d_elevation_dm=5),
                xy(-2000, 0, d_width_cm=100),
            ),
        ),
        Lane(
            lane_id=5,
            direction=_IN,
            computed=ComputedLane(reference_lane_id=99, offset_x_cm=0, offset_y_cm=-366),
        ),
        Lane(
            lane_id=6,
            direction=_IN,
            computed=ComputedLane(reference_lane_id=7, offset_x_cm=0, offset_y_cm=-366),
        ),
        Lane(
            lane_id=7,
            direction=_IN,
            nodes=(Node(kind=NodeKind.XY2, x_cm=0, y_cm=None), xy(-4000, 0)),
        ),
    )
    ref = REF if ref_elevation_known else Position3D(lat_e7=REF.lat_e7, lon_e7=REF.lon_e7)
    return IntersectionGeometry(
        id=IntersectionReferenceId(id=9004), revision=0, ref_point=ref, lanes=lanes
    )


def boundaries_geometry() -> IntersectionGeometry:
    """Lanes at binary-exact positions, for the matcher's boundaries and ties (issue 15).

    Lanes 1 and 2 run west from x = -10 m at y = 0 and y = -4 m; lane 3 is an L from
    (-10, 20) west to (-30, 20), then north to (-30, 40). Every distance the cases use is
    exact in binary floating point.

    >>> [lane.lane_id for lane in boundaries_geometry().lanes]
    [1, 2, 3]
    """
    xy = Node.xy
    lanes = (
        Lane(lane_id=1, direction=_IN, nodes=(xy(-1000, 0), xy(-4000, 0))),
        Lane(lane_id=2, direction=_IN, nodes=(xy(-1000, -400), xy(-4000, 0))),
        Lane(lane_id=3, direction=_IN, nodes=(xy(-1000, 2000), xy(-2000, 0), xy(0, 2000))),
    )
    return IntersectionGeometry(
        id=IntersectionReferenceId(id=9005), revision=0, ref_point=REF, lanes=lanes
    )
