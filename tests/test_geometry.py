"""Node offsets, lane placement, computed lanes, and the real 12110 MAP."""

from __future__ import annotations

import json
import math
from typing import Final

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from glosa_core.errors import InvalidInputError
from glosa_core.geometry import (
    FALLBACK_LANE_WIDTH_CM,
    PlacementStatus,
    compile_intersection,
    frame_for,
    lane_placement,
    node_offsets_to_enu,
)
from glosa_core.mapdata import (
    NODE_XY_BITS,
    ComputedLane,
    IntersectionGeometry,
    IntersectionReferenceId,
    Lane,
    LaneDirection,
    LaneType,
    Node,
    NodeKind,
    Position3D,
)
from tests._map12110 import GEOJSON_12110, load_12110
from tests._samples import require_sample

REF: Final = Position3D(lat_e7=395952649, lon_e7=-1050914122, elevation_dm=16770)
# The peer's flat-earth error (SOURCES.md: about 0.4 % of the distance from the reference
# point) plus its 7-decimal rounding (1e-7 degree is at most 1.1 cm).
PEER_RELATIVE_ERROR: Final = 0.004
PEER_ROUNDING_M: Final = 0.02


def _geometry(*lanes: Lane, lane_width_cm: int | None = 366) -> IntersectionGeometry:
    return IntersectionGeometry(
        id=IntersectionReferenceId(id=1),
        revision=0,
        ref_point=REF,
        lanes=lanes,
        lane_width_cm=lane_width_cm,
    )


def _ingress(lane_id: int, *nodes: Node) -> Lane:
    return Lane(lane_id=lane_id, direction=LaneDirection.INGRESS_PATH, nodes=nodes)


offsets = st.lists(
    st.tuples(st.integers(-32767, 32767), st.integers(-32767, 32767)), min_size=1, max_size=63
)


@settings(max_examples=100, deadline=None)
@given(offsets)
def test_node_offsets_are_a_cumulative_sum(rows: list[tuple[int, int]]) -> None:
    """Row i equals the running sum of offsets 0..i, in metres; differences give back the
    offsets."""
    out = node_offsets_to_enu(rows)
    assert out.shape == (len(rows), 2)
    assert out.dtype == np.float64
    sx = sy = 0
    for i, (x, y) in enumerate(rows):
        sx += x
        sy += y
        assert out[i, 0] == sx / 100.0
        assert out[i, 1] == sy / 100.0
    np.testing.assert_allclose(
        np.diff(out, axis=0) * 100.0, np.array(rows[1:]).reshape(-1, 2), atol=1e-6
    )


@pytest.mark.parametrize("bad", [[[1, 2, 3]], [1, 2], [[0.5, 1.0]], [[math.nan, 0.0]]])
def test_node_offsets_reject_bad_input(bad: object) -> None:
    with pytest.raises(InvalidInputError):
        node_offsets_to_enu(bad)  # type: ignore[arg-type]


@pytest.mark.parametrize("kind", list(NODE_XY_BITS))
def test_xy_ranges_are_exact_at_their_boundaries(kind: NodeKind) -> None:
    """-(2^(b-1)) is the wire's unknown (None in the model, the lane cannot be placed);
    -(2^(b-1)) + 1 .. 2^(b-1) - 1 are values; one beyond either end raises."""
    half = 1 << (NODE_XY_BITS[kind] - 1)
    for v in (-half + 1, half - 1):
        assert Node(kind=kind, x_cm=v, y_cm=v).is_known
    for v in (half, -half - 1, -half):  # -half must arrive as None, not as the sentinel
        with pytest.raises(InvalidInputError):
            Node(kind=kind, x_cm=v, y_cm=0)
    unknown = Node(kind=kind, x_cm=None, y_cm=0)
    assert not unknown.is_known
    g = _geometry(_ingress(1, Node.xy(100, 0), unknown))
    p = lane_placement(g.lanes[0], g)
    assert p.status is PlacementStatus.UNKNOWN_OFFSET
    assert p.xy_m is None


def test_width_and_elevation_accumulate_from_their_node_on() -> None:
    lane = _ingress(
        1,
        Node.xy(100, 0, d_elevation_dm=-10),
        Node.xy(1000, 0, d_width_cm=30),
        Node.xy(1000, 0),
        Node.xy(1000, 0, d_width_cm=-10, d_elevation_dm=5),
    )
    p = lane_placement(lane, _geometry(lane, lane_width_cm=350))
    assert p.width_m is not None
    assert p.elevation_m is not None
    assert p.width_m.tolist() == [3.5, 3.8, 3.8, 3.7]
    assert p.elevation_m.tolist() == pytest.approx([1676.0, 1676.0, 1676.0, 1676.5])
    fallback = lane_placement(lane, _geometry(lane, lane_width_cm=None))
    assert fallback.width_m is not None
    assert fallback.width_m[0] == FALLBACK_LANE_WIDTH_CM / 100.0
    no_elev = IntersectionGeometry(
        id=IntersectionReferenceId(id=1),
        revision=0,
        ref_point=Position3D(lat_e7=REF.lat_e7, lon_e7=REF.lon_e7),
        lanes=(lane,),
    )
    assert lane_placement(lane, no_elev).elevation_m is None


def test_node_latlon_is_absolute_and_resets_the_anchor() -> None:
    lat_e7, lon_e7 = 395960000, -1050900000
    lane = _ingress(
        1,
        Node.xy(500, 500),
        Node(kind=NodeKind.LAT_LON, lat_e7=lat_e7, lon_e7=lon_e7),
        Node.xy(-300, 200),
    )
    g = _geometry(lane)
    p = lane_placement(lane, g)
    assert p.xy_m is not None
    q = frame_for(g).to_enu(lat_e7 / 1e7, lon_e7 / 1e7)
    assert p.xy_m[1].tolist() == [q.east_m, q.north_m]
    assert p.xy_m[2].tolist() == pytest.approx([q.east_m - 3.0, q.north_m + 2.0], abs=1e-12)


def test_computed_lane_scales_rotates_clockwise_then_translates() -> None:
    """Documented order: scale about node 0, rotate clockwise about node 0, translate."""
    ref_lane = _ingress(1, Node.xy(1000, 0), Node.xy(0, 1000), Node.xy(500, 0))
    computed = Lane(
        lane_id=2,
        direction=LaneDirection.INGRESS_PATH,
        computed=ComputedLane(
            reference_lane_id=1, offset_x_cm=200, offset_y_cm=-300, rotate_xy=7200, scale_y=2000
        ),
    )
    g = _geometry(ref_lane, computed)
    p = lane_placement(computed, g)
    assert p.xy_m is not None
    # Reference nodes relative to node 0 (10, 0): (0, 0), (0, 10), (5, 10). Scale y by
    # 1 + 2000 * 0.0005 = 2: (0, 0), (0, 20), (5, 20). A quarter turn clockwise takes
    # north to east: (0, 0), (20, 0), (20, -5). Then + node 0 + (2, -3).
    np.testing.assert_allclose(p.xy_m, [[12.0, -3.0], [32.0, -3.0], [32.0, -8.0]], atol=1e-9)
    plain = Lane(
        lane_id=3,
        direction=LaneDirection.INGRESS_PATH,
        computed=ComputedLane(reference_lane_id=1, offset_x_cm=-366, offset_y_cm=0),
    )
    q = lane_placement(plain, _geometry(ref_lane, plain))
    ref_p = lane_placement(ref_lane, g)
    assert q.xy_m is not None
    assert ref_p.xy_m is not None
    np.testing.assert_allclose(q.xy_m, ref_p.xy_m + np.array([-3.66, 0.0]), atol=1e-12)


def test_computed_lane_without_a_placeable_reference_is_a_reason() -> None:
    base = _ingress(1, Node.xy(1000, 0), Node.xy(1000, 0))
    missing = Lane(
        lane_id=2,
        direction=LaneDirection.INGRESS_PATH,
        computed=ComputedLane(reference_lane_id=9, offset_x_cm=0, offset_y_cm=0),
    )
    chained = Lane(
        lane_id=3,
        direction=LaneDirection.INGRESS_PATH,
        computed=ComputedLane(reference_lane_id=2, offset_x_cm=0, offset_y_cm=0),
    )
    g = _geometry(base, missing, chained)
    assert lane_placement(missing, g).status is PlacementStatus.MISSING_REFERENCE_LANE
    assert lane_placement(chained, g).status is PlacementStatus.REFERENCE_LANE_COMPUTED
    c = compile_intersection(g)
    assert c.lane_ids == (1,)
    assert {p.lane_id for p in c.unplaced} == {2, 3}


def test_12110_nodes_agree_with_the_peer_within_its_flat_earth_error() -> None:
    """Every node whose raw deltas up to it equal the peer's (revision 2) lies within the
    peer's own error (0.4 % of the distance from the reference point, plus rounding)."""
    g = load_12110()
    peer = json.loads(require_sample(GEOJSON_12110).read_text())
    frame = frame_for(g)
    checked = 0
    for feature in peer["mapFeatureCollection"]["features"]:
        lane = g.lane(int(feature["properties"]["laneId"]))
        if lane is None or lane.nodes is None:
            continue
        mine = lane_placement(lane, g, frame)
        assert mine.xy_m is not None
        peer_nodes = feature["properties"]["nodes"]
        coords = feature["geometry"]["coordinates"]
        for i, node in enumerate(lane.nodes[: len(peer_nodes)]):
            if [node.x_cm, node.y_cm] != peer_nodes[i]["delta"]:
                break  # revision 0 and 2 differ from here on
            lon, lat = coords[i]
            p = frame.to_enu(lat, lon)
            err = math.hypot(p.east_m - mine.xy_m[i, 0], p.north_m - mine.xy_m[i, 1])
            dist = math.hypot(mine.xy_m[i, 0], mine.xy_m[i, 1])
            assert err <= PEER_RELATIVE_ERROR * dist + PEER_ROUNDING_M, (lane.lane_id, i)
            checked += 1
    assert checked >= 80  # most of the 26 lanes' nodes are shared by both revisions


def test_12110_node0_of_every_ingress_travel_lane_is_its_stop_line() -> None:
    """Node 0 is the node of the lane nearest the reference point (the centre)."""
    g = load_12110()
    c = compile_intersection(g)
    ingress = [lane for lane in g.lanes if lane.is_ingress and lane.lane_type is LaneType.VEHICLE]
    assert len(ingress) >= 10
    for lane in ingress:
        p = lane_placement(lane, g)
        assert p.xy_m is not None
        assert int(np.argmin(np.hypot(p.xy_m[:, 0], p.xy_m[:, 1]))) == 0, lane.lane_id
    assert len(c.lane_ids) == 28
    assert not c.unplaced
