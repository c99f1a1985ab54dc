"""MAP families that pass the model's checks and stress the compiled index (issue 14).

Each generator returns a valid :class:`~glosa_core.mapdata.MapData` of one intersection:

* :func:`zigzag_lane`: 1 lane of 62 node-XY6 offsets, each the largest the field allows
  (+-327.67 m), turning a right angle at every node: a 3 KiB MAP kilometres across.
* :func:`star`: ``n_lanes`` lanes leaving the reference point at equal angles, each of 63
  nodes 327 m apart (node-XY6): all lanes meet in one cell, the MAP is 40 km across.
* :func:`identical_nodes`: 255 lanes of 63 nodes at one point (every segment zero-length:
  the nearest-node index must hold the point once, not 16 065 times).
* :func:`far_apart`: lanes placed by node-LatLon about 100 km apart (a sparse extent).
* :func:`random_family`: a seeded mix of lanes of random node sizes, some node-LatLon.

The benchmarks (``benchmarks/run.py``) import this module, so the fuzz tests and the
figures use the same MAPs.
"""

from __future__ import annotations

import math
import random
from typing import Final

from glosa_core.mapdata import (
    Connection,
    IntersectionGeometry,
    IntersectionReferenceId,
    Lane,
    LaneDirection,
    MapData,
    Node,
    NodeKind,
    Position3D,
)

XY6_MAX_CM: Final = 32767  # node-XY6 offset limit
REF: Final = Position3D(lat_e7=395952649, lon_e7=-1050914122)


def _map(lanes: tuple[Lane, ...]) -> MapData:
    geometry = IntersectionGeometry(
        id=IntersectionReferenceId(id=1), revision=0, ref_point=REF, lanes=lanes, lane_width_cm=366
    )
    return MapData(msg_issue_revision=0, intersections=(geometry,))


def _lane(lane_id: int, nodes: tuple[Node, ...], ingress: bool = True) -> Lane:
    return Lane(
        lane_id=lane_id,
        direction=LaneDirection.INGRESS_PATH if ingress else LaneDirection.EGRESS_PATH,
        nodes=nodes,
        connections=(Connection(connecting_lane_id=0, signal_group=1 + lane_id % 16),),
    )


def zigzag_lane() -> MapData:
    """1 lane of 62 node-XY6 offsets of +-327.67 m, a right-angle turn at every node."""
    steps = ((XY6_MAX_CM, 0), (0, XY6_MAX_CM), (XY6_MAX_CM, 0), (0, -XY6_MAX_CM))
    nodes = tuple(Node.xy(*steps[i % 4]) for i in range(62))
    return _map((_lane(1, nodes),))


def star(n_lanes: int) -> MapData:
    """``n_lanes`` lanes of 63 nodes 327 m apart (node-XY6), leaving the centre at equal
    angles; even lanes ingress, odd lanes egress."""
    lanes = []
    for k in range(n_lanes):
        a = 2.0 * math.pi * k / n_lanes
        dx = round(XY6_MAX_CM * math.cos(a) * 0.999)
        dy = round(XY6_MAX_CM * math.sin(a) * 0.999)
        nodes = (Node.xy(0, 0), *(Node.xy(dx, dy) for _ in range(62)))
        lanes.append(_lane(k, nodes, ingress=k % 2 == 0))
    return _map(tuple(lanes))


def identical_nodes() -> MapData:
    """255 lanes x 63 nodes, every node at the same point 10 m east of the reference."""
    nodes = (Node.xy(1000, 0), *(Node.xy(0, 0) for _ in range(62)))
    return _map(tuple(_lane(i, nodes, ingress=i % 2 == 0) for i in range(255)))


def far_apart() -> MapData:
    """Four lanes, each anchored by a node-LatLon about 100 km from the others."""
    lanes = []
    for k, (dlat, dlon) in enumerate(((0, 0), (9_000_000, 0), (0, 12_000_000), (-9_000_000, 0))):
        anchor = Node(kind=NodeKind.LAT_LON, lat_e7=REF.lat_e7 + dlat, lon_e7=REF.lon_e7 + dlon)
        lanes.append(_lane(k, (anchor, Node.xy(2000, 300), Node.xy(2500, -100))))
    return _map(tuple(lanes))


def random_family(seed: int) -> MapData:
    """A seeded random MAP: up to 12 lanes of 2..20 nodes, offsets of random size class
    (node-XY1 .. node-XY6), some lanes anchored by a node-LatLon up to ~2 km away,
    repeated (coincident) nodes and zero-length segments included."""
    rng = random.Random(seed)
    lanes = []
    limits = (511, 1023, 2047, 4095, 8191, XY6_MAX_CM)
    for k in range(rng.randint(1, 12)):
        nodes: list[Node] = []
        for i in range(rng.randint(2, 20)):
            if i == 0 and rng.random() < 0.2:
                nodes.append(
                    Node(
                        kind=NodeKind.LAT_LON,
                        lat_e7=REF.lat_e7 + rng.randint(-200_000, 200_000),
                        lon_e7=REF.lon_e7 + rng.randint(-200_000, 200_000),
                    )
                )
            elif rng.random() < 0.1:
                nodes.append(Node.xy(0, 0))  # a repeated node
            else:
                lim = rng.choice(limits)
                nodes.append(Node.xy(rng.randint(-lim, lim), rng.randint(-lim, lim)))
        lanes.append(_lane(k, tuple(nodes), ingress=rng.random() < 0.6))
    return _map(tuple(lanes))


WORST_CASES: Final = {
    "1 lane of 62 node-XY6 offsets": zigzag_lane,
    "16-lane star": lambda: star(16),
    "64-lane star": lambda: star(64),
    "255 lanes x 63 identical nodes": identical_nodes,
    "4 lanes 100 km apart (node-LatLon)": far_apart,
}
