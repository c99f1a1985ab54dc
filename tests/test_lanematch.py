"""Lane matching: the paper's closest node, the robust matcher, distances, signal groups."""

from __future__ import annotations

import math
from functools import cache
from typing import Final

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from glosa_core.errors import InvalidInputError
from glosa_core.geometry import CompiledIntersection, LaneFilter, compile_intersection
from glosa_core.lanematch import (
    DEFAULT_HEADING_TOLERANCE_DEG,
    LaneMatch,
    MatchStatus,
    SignalGroupStatus,
    match_lane,
    match_lane_array,
    match_lane_closest_node,
    match_lane_closest_node_array,
    match_on_lane,
    signal_group_for,
)
from glosa_core.mapdata import (
    AllowedManeuvers,
    Connection,
    IntersectionGeometry,
    IntersectionReferenceId,
    Lane,
    LaneDirection,
    LaneType,
    Node,
    Position3D,
)
from tests._map12110 import load_12110

REF: Final = Position3D(lat_e7=395952649, lon_e7=-1050914122, elevation_dm=16770)
FLOAT_ATOL: Final = 1e-9


@cache
def _geometry_12110() -> IntersectionGeometry:
    return load_12110()


@cache
def _compiled_12110() -> CompiledIntersection:
    return compile_intersection(_geometry_12110())


def _transform(
    g: IntersectionGeometry, quarter_turns: int, tx_cm: int, ty_cm: int
) -> IntersectionGeometry:
    """The whole intersection turned clockwise by quarter turns and moved by whole cm
    (both exact in integer cm)."""

    def rot(x: int, y: int) -> tuple[int, int]:
        for _ in range(quarter_turns % 4):
            x, y = y, -x  # clockwise: north becomes east
        return x, y

    lanes = []
    for lane in g.lanes:
        assert lane.nodes is not None
        nodes = []
        for i, node in enumerate(lane.nodes):
            assert node.x_cm is not None
            assert node.y_cm is not None
            x, y = rot(node.x_cm, node.y_cm)
            if i == 0:
                x, y = x + tx_cm, y + ty_cm
            nodes.append(
                Node(
                    kind=node.kind,
                    x_cm=x,
                    y_cm=y,
                    d_width_cm=node.d_width_cm,
                    d_elevation_dm=node.d_elevation_dm,
                )
            )
        lanes.append(
            Lane(
                lane_id=lane.lane_id,
                direction=lane.direction,
                lane_type=lane.lane_type,
                nodes=tuple(nodes),
                connections=lane.connections,
            )
        )
    return IntersectionGeometry(
        id=g.id,
        revision=g.revision,
        ref_point=g.ref_point,
        lanes=tuple(lanes),
        lane_width_cm=g.lane_width_cm,
    )


@st.composite
def near_lane(draw: st.DrawFn) -> tuple[float, float, float]:
    """A position near a random 12110 lane with a heading near (or far from) its direction."""
    c = _compiled_12110()
    s = draw(st.integers(0, len(c.seg_lane) - 1))
    t = draw(st.floats(-0.1, 1.1))
    off = draw(st.floats(-4.0, 4.0))
    length = c.seg_len_m[s]
    ux, uy = c.seg_dx_m[s] / length, c.seg_dy_m[s] / length
    e = c.seg_ax_m[s] + t * c.seg_dx_m[s] - uy * off
    n = c.seg_ay_m[s] + t * c.seg_dy_m[s] + ux * off
    heading = _wrap360(c.seg_heading_deg[s] + draw(st.floats(-90.0, 90.0)))
    return e, n, heading


def _wrap360(x: float) -> float:
    w = x % 360.0
    return 0.0 if w >= 360.0 else w  # -1e-17 % 360.0 rounds to 360.0


anywhere = st.tuples(st.floats(-500.0, 500.0), st.floats(-500.0, 500.0))


def _same(a: LaneMatch, b: LaneMatch) -> None:
    assert (a.status, a.lane_id, a.runner_up_lane_id) == (
        b.status, b.lane_id, b.runner_up_lane_id,
    )  # fmt: skip
    for x, y in (
        (a.distance_to_stop_m, b.distance_to_stop_m),
        (a.straight_to_stop_m, b.straight_to_stop_m),
    ):
        assert (x is None) == (y is None)
        if x is not None and y is not None:
            assert x == pytest.approx(y, abs=1e-6)


def _key(m: LaneMatch) -> tuple[object, ...]:
    return (m.status, m.lane_id, m.runner_up_lane_id, m.node_index)


def _robust(c: CompiledIntersection, e: float, n: float, h: float) -> bool:
    """True unless a 1 micrometre or 1e-6 degree nudge changes the match (a tie or a gate
    boundary)."""
    ref = _key(match_lane(c, e, n, h))
    nudges = ((1e-6, 0.0, 0.0), (-1e-6, 0.0, 0.0), (0.0, 1e-6, 0.0), (0.0, -1e-6, 0.0))
    headings = ((0.0, 0.0, 1e-6), (0.0, 0.0, -1e-6))
    return all(
        _key(match_lane(c, e + a, n + b, _wrap360(h + dh))) == ref for a, b, dh in nudges + headings
    )


@settings(max_examples=12, deadline=None)
@given(near_lane(), st.integers(0, 3), st.integers(-5000, 5000), st.integers(-5000, 5000))
def test_moving_and_rotating_everything_together_changes_no_match_and_no_distance(
    pos: tuple[float, float, float], turns: int, tx_cm: int, ty_cm: int
) -> None:
    """Quarter turns and whole-cm moves of the intersection and the vehicle together leave
    both matchers' lanes and distances unchanged (positions on a tie or a gate boundary,
    where a micrometre decides, are left out: moving rounds coordinates)."""
    e, n, h = pos
    c0 = _compiled_12110()
    assume(_robust(c0, e, n, h))
    c1 = compile_intersection(_transform(_geometry_12110(), turns, tx_cm, ty_cm))
    x, y = e, n
    for _ in range(turns):
        x, y = y, -x
    x, y = x + tx_cm / 100.0, y + ty_cm / 100.0
    h1 = _wrap360(h + 90.0 * turns)
    _same(match_lane(c0, e, n, h), match_lane(c1, x, y, h1))
    a, b = match_lane_closest_node(c0, e, n), match_lane_closest_node(c1, x, y)
    assert a.lane_id == b.lane_id
    assert a.node_distance_m == pytest.approx(b.node_distance_m, abs=1e-6)
    assert a.straight_to_stop_m == pytest.approx(b.straight_to_stop_m, abs=1e-6)


@settings(max_examples=12, deadline=None)
@given(st.lists(near_lane(), min_size=1, max_size=30), st.integers(1, 3))
def test_quarter_turns_change_nothing_exactly(
    positions: list[tuple[float, float, float]], turns: int
) -> None:
    """A quarter turn is exact in integer cm and in floating point for positions: lanes,
    nodes and distances are identical, ties included. (Headings are not exact: the turned
    lane direction comes from atan2, so positions on the heading gate's edge are left out.)"""
    c0 = _compiled_12110()
    c1 = compile_intersection(_transform(_geometry_12110(), turns, 0, 0))
    for e, n, h in positions:
        if not _robust(c0, e, n, h):
            continue
        x, y = e, n
        for _ in range(turns):
            x, y = y, -x
        a = match_lane(c0, e, n, h)
        b = match_lane(c1, x, y, _wrap360(h + 90.0 * turns))
        assert _key(a) == _key(b)
        assert a.distance_to_stop_m == b.distance_to_stop_m
        assert a.lateral_offset_m == b.lateral_offset_m
        k0, k1 = match_lane_closest_node(c0, e, n), match_lane_closest_node(c1, x, y)
        assert (k0.lane_id, k0.node_index, k0.node_distance_m) == (
            k1.lane_id, k1.node_index, k1.node_distance_m,
        )  # fmt: skip


@settings(max_examples=300, deadline=None)
@given(st.one_of(anywhere, near_lane().map(lambda p: (p[0], p[1]))), st.sampled_from(LaneFilter))
def test_closest_node_equals_brute_force_argmin(pos: tuple[float, float], filt: LaneFilter) -> None:
    """The grid changes nothing: the lane and node are those of a plain argmin over all
    nodes of the filter (first in message order on a tie)."""
    e, n = pos
    g = _geometry_12110()
    c = _compiled_12110()
    best: tuple[float, int, int] | None = None
    for li, lane_id in enumerate(c.lane_ids):
        lane = g.lane(lane_id)
        assert lane is not None
        if filt is LaneFilter.INGRESS and not (
            lane.is_ingress and lane.lane_type is LaneType.VEHICLE
        ):
            continue
        xy = c.placements[li].xy_m
        assert xy is not None
        for i in range(xy.shape[0]):
            d2 = (e - xy[i, 0]) ** 2 + (n - xy[i, 1]) ** 2
            if best is None or d2 < best[0]:
                best = (d2, lane_id, i)
    assert best is not None
    m = match_lane_closest_node(c, e, n, lane_filter=filt)
    assert (m.lane_id, m.node_index) == (best[1], best[2])
    assert m.node_distance_m == pytest.approx(math.sqrt(best[0]), abs=FLOAT_ATOL)


@settings(max_examples=300, deadline=None)
@given(near_lane(), st.floats(5.0, 90.0))
def test_robust_matcher_never_returns_a_lane_outside_the_heading_gate(
    pos: tuple[float, float, float], tolerance: float
) -> None:
    """The matched segment's direction of travel, recomputed from the placed nodes (towards
    node 0 on ingress lanes), is within the tolerance of the heading; and the lateral offset
    is within half the lane width."""
    e, n, h = pos
    c = _compiled_12110()
    m = match_lane(c, e, n, h, heading_tolerance_deg=tolerance)
    if m.lane_id is None:
        return
    li = c.lane_ids.index(m.lane_id)
    xy, width = c.placements[li].xy_m, c.placements[li].width_m
    assert xy is not None
    assert width is not None
    assert m.node_index is not None
    i = m.node_index
    direction = math.degrees(math.atan2(xy[i, 0] - xy[i + 1, 0], xy[i, 1] - xy[i + 1, 1]))
    err = (h - direction + 180.0) % 360.0 - 180.0
    assert abs(err) <= tolerance + 1e-9
    assert m.heading_error_deg == pytest.approx(err, abs=1e-9)
    assert m.lateral_offset_m is not None
    assert abs(m.lateral_offset_m) <= max(width[i], width[i + 1]) / 2


@settings(max_examples=40, deadline=None)
@given(st.lists(near_lane(), min_size=1, max_size=40), st.booleans(), st.sampled_from(LaneFilter))
def test_scalar_equals_array_twin(
    positions: list[tuple[float, float, float]], with_heading: bool, filt: LaneFilter
) -> None:
    """Element by element, the array twins give the scalar results (None = -1 / NaN)."""
    c = _compiled_12110()
    e = np.array([p[0] for p in positions] + [900.0])  # one point outside every grid
    n = np.array([p[1] for p in positions] + [-900.0])
    h = np.array([p[2] for p in positions] + [0.0]) if with_heading else None
    r = match_lane_array(c, e, n, h, lane_filter=filt)
    q = match_lane_closest_node_array(c, e, n, lane_filter=filt)
    for i in range(e.size):
        m = match_lane(
            c, float(e[i]), float(n[i]), None if h is None else float(h[i]), lane_filter=filt
        )
        assert MatchStatus(int(r.status[i])) is m.status
        assert int(r.lane_id[i]) == (-1 if m.lane_id is None else m.lane_id)
        assert int(r.runner_up_lane_id[i]) == (
            -1 if m.runner_up_lane_id is None else m.runner_up_lane_id
        )
        assert int(r.node_index[i]) == (-1 if m.node_index is None else m.node_index)
        for arr, val in (
            (r.distance_to_stop_m, m.distance_to_stop_m),
            (r.straight_to_stop_m, m.straight_to_stop_m),
            (r.lateral_offset_m, m.lateral_offset_m),
            (r.heading_error_deg, m.heading_error_deg),
        ):
            if val is None:
                assert math.isnan(float(arr[i]))
            else:
                assert float(arr[i]) == pytest.approx(val, abs=FLOAT_ATOL)
        k = match_lane_closest_node(c, float(e[i]), float(n[i]), lane_filter=filt)
        assert int(q.lane_id[i]) == (-1 if k.lane_id is None else k.lane_id)
        assert int(q.node_index[i]) == (-1 if k.node_index is None else k.node_index)
        assert k.node_distance_m is not None
        assert float(q.node_distance_m[i]) == pytest.approx(k.node_distance_m, abs=FLOAT_ATOL)


def _one_lane(*nodes: Node, lane_id: int = 5) -> CompiledIntersection:
    lane = Lane(
        lane_id=lane_id,
        direction=LaneDirection.INGRESS_PATH,
        nodes=nodes,
        connections=(Connection(connecting_lane_id=9, signal_group=2),),
    )
    g = IntersectionGeometry(
        id=IntersectionReferenceId(id=1),
        revision=0,
        ref_point=REF,
        lanes=(lane,),
        lane_width_cm=366,
    )
    return compile_intersection(g)


def test_distances_lateral_sign_and_reasons_on_a_straight_lane() -> None:
    """Westbound ingress lane along y = 0 from x = 10 (stop line) to x = 60: left of travel
    is south, so a vehicle south of the centre line has a positive lateral offset."""
    c = _one_lane(Node.xy(1000, 0), Node.xy(5000, 0))
    m = match_lane(c, 40.0, -1.0, 265.0)
    assert m.status is MatchStatus.MATCHED
    assert m.lane_id == 5
    assert m.signal_groups == (2,)
    assert m.distance_to_stop_m == pytest.approx(30.0)
    assert m.straight_to_stop_m == pytest.approx(math.hypot(30.0, 1.0))
    assert m.lateral_offset_m == pytest.approx(1.0)
    assert m.heading_error_deg == pytest.approx(-5.0)
    assert match_lane(c, 40.0, 1.0, 270.0).lateral_offset_m == pytest.approx(-1.0)
    assert match_lane(c, 40.0, 0.0, 90.0).status is MatchStatus.HEADING_MISMATCH
    assert match_lane(c, 40.0, 0.0, None).status is MatchStatus.MATCHED
    assert match_lane(c, 40.0, 3.0, 270.0).status is MatchStatus.OUTSIDE_LANE_WIDTH
    assert match_lane(c, 40.0, 3.0, 270.0, width_factor=2.0).status is MatchStatus.MATCHED
    assert match_lane(c, 40.0, 30.0, 270.0).status is MatchStatus.NO_LANE_NEARBY
    assert match_lane(c, 5000.0, 30.0, 270.0).status is MatchStatus.NO_LANE_NEARBY


def test_along_path_distance_follows_a_curved_lane() -> None:
    """On an L-shaped lane the along-path distance is the length still to drive, longer
    than the paper's straight line."""
    c = _one_lane(Node.xy(0, -1000), Node.xy(0, -2000), Node.xy(2000, 0))
    m = match_lane(c, 20.0, -30.0, None)  # on the far leg, 20 m from the corner
    assert m.status is MatchStatus.MATCHED
    assert m.distance_to_stop_m == pytest.approx(40.0)
    assert m.straight_to_stop_m == pytest.approx(math.hypot(20.0, 20.0))


def test_two_lanes_equally_near_are_ambiguous() -> None:
    lanes = tuple(
        Lane(
            lane_id=i,
            direction=LaneDirection.INGRESS_PATH,
            nodes=(Node.xy(1000, y), Node.xy(5000, 0)),
        )
        for i, y in ((1, 150), (2, -150))
    )
    g = IntersectionGeometry(
        id=IntersectionReferenceId(id=1), revision=0, ref_point=REF, lanes=lanes, lane_width_cm=400
    )
    c = compile_intersection(g)
    m = match_lane(c, 30.0, 0.0, 270.0)
    assert m.status is MatchStatus.AMBIGUOUS
    assert {m.lane_id, m.runner_up_lane_id} == {1, 2}
    assert not m.matched
    clear = match_lane(c, 30.0, 1.0, 270.0)
    assert clear.status is MatchStatus.MATCHED
    assert clear.lane_id == 1


def test_12110_vehicle_before_a_stop_line() -> None:
    """A vehicle 40 m up lane 2's centre line heading to its stop line (west) matches lane 2
    with its signal group from the MAP, 40 m before the stop line."""
    c = _compiled_12110()
    xy = c.placements[c.lane_ids.index(2)].xy_m
    assert xy is not None
    u = (xy[1] - xy[0]) / np.hypot(*(xy[1] - xy[0]))
    p = xy[0] + 40.0 * u
    m = match_lane(c, float(p[0]), float(p[1]), 270.0)
    assert m.status is MatchStatus.MATCHED
    assert m.lane_id == 2
    assert m.distance_to_stop_m == pytest.approx(40.0, abs=1e-9)
    assert m.signal_groups == signal_group_for(_geometry_12110().lanes[0]).signal_groups


@pytest.mark.parametrize(
    "kwargs",
    [{"heading_tolerance_deg": -1.0}, {"width_factor": 0.0}, {"ambiguity_margin_m": math.nan}],
)
def test_bad_gate_parameters_raise(kwargs: dict[str, float]) -> None:
    c = _one_lane(Node.xy(1000, 0), Node.xy(5000, 0))
    with pytest.raises(InvalidInputError):
        match_lane(c, 0.0, 0.0, None, **kwargs)  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("e", "n", "h"), [(math.nan, 0.0, None), (0.0, 0.0, 360.0), (0.0, 0.0, -0.1)]
)
def test_bad_positions_and_headings_raise(e: float, n: float, h: float | None) -> None:
    c = _one_lane(Node.xy(1000, 0), Node.xy(5000, 0))
    with pytest.raises(InvalidInputError):
        match_lane(c, e, n, h)
    with pytest.raises(InvalidInputError):
        match_lane_array(c, [e], [n], None if h is None else [h])


def _lane_with(*connections: Connection) -> Lane:
    return Lane(
        lane_id=3,
        direction=LaneDirection.INGRESS_PATH,
        nodes=(Node.xy(0, 0), Node.xy(100, 0)),
        connections=connections,
    )


def test_signal_group_per_maneuver() -> None:
    s, left, right = AllowedManeuvers.STRAIGHT, AllowedManeuvers.LEFT, AllowedManeuvers.RIGHT
    lane = _lane_with(
        Connection(connecting_lane_id=10, maneuver=s, signal_group=2),
        Connection(connecting_lane_id=11, maneuver=left, signal_group=5),
        Connection(connecting_lane_id=12, maneuver=right, signal_group=2),
    )
    r = signal_group_for(lane)
    assert (r.status, r.signal_group, r.signal_groups) == (
        SignalGroupStatus.STRAIGHT_PREFERRED,
        2,
        (2, 5),
    )
    assert signal_group_for(lane, left).signal_group == 5
    assert signal_group_for(lane, s | right).status is SignalGroupStatus.UNIQUE
    assert (
        signal_group_for(lane, AllowedManeuvers.U_TURN).status
        is SignalGroupStatus.MANEUVER_NOT_FOUND
    )
    turns_only = _lane_with(
        Connection(connecting_lane_id=11, maneuver=left, signal_group=5),
        Connection(connecting_lane_id=12, maneuver=right, signal_group=6),
    )
    amb = signal_group_for(turns_only)
    assert amb.status is SignalGroupStatus.AMBIGUOUS
    assert amb.signal_group is None
    assert amb.signal_groups == (5, 6)
    assert signal_group_for(_lane_with()).status is SignalGroupStatus.NO_CONNECTION
    no_group = _lane_with(Connection(connecting_lane_id=10, maneuver=s))
    assert signal_group_for(no_group).status is SignalGroupStatus.NO_SIGNAL_GROUP


def test_12110_ingress_lanes_have_at_most_one_signal_group() -> None:
    """In 12110 each ingress lane's connections carry one group, or none (lane 1)."""
    seen = set()
    for lane in _geometry_12110().lanes:
        if lane.is_ingress and lane.connections:
            groups = {c.signal_group for c in lane.connections if c.signal_group is not None}
            r = signal_group_for(lane)
            if groups:
                assert r.status is SignalGroupStatus.UNIQUE
                assert {r.signal_group} == groups
            else:
                assert r.status is SignalGroupStatus.NO_SIGNAL_GROUP
            seen.add(r.status)
    assert SignalGroupStatus.UNIQUE in seen


def test_default_heading_tolerance_is_45_degrees() -> None:
    c = _one_lane(Node.xy(1000, 0), Node.xy(5000, 0))
    assert DEFAULT_HEADING_TOLERANCE_DEG == 45.0
    assert match_lane(c, 40.0, 0.0, 225.0).status is MatchStatus.MATCHED
    assert match_lane(c, 40.0, 0.0, 224.9).status is MatchStatus.HEADING_MISMATCH


def test_scalar_equals_array_twin_on_a_lattice_over_every_cell_tier() -> None:
    """A 1.7 m lattice over the whole 12110 grid (cells not stored, stored cells of many
    shapes, outside the grid) gives the scalar results element by element."""
    c = _compiled_12110()
    index = c.segment_index[LaneFilter.INGRESS]
    g = index.grid
    xs = np.arange(g.x0_m - 10.0, g.x0_m + g.nx * g.cell_m + 10.0, 1.7)
    ys = np.arange(g.y0_m - 10.0, g.y0_m + g.ny * g.cell_m + 10.0, 1.7)
    e, n = (a.ravel() for a in np.meshgrid(xs, ys))
    h = np.where(np.arange(e.size) % 7 == 0, np.nan, (np.arange(e.size) * 37.0) % 360.0)
    r = match_lane_array(c, e, n, h)
    kinds = set()
    for k in g.flat_index_array(e, n).tolist():
        row = int(index.row_of_cell[k]) if k >= 0 else -2
        kinds.add(row if row < 0 else int(index.shape[row]))
    assert {-2, -1} <= kinds  # outside the grid; a cell of the grid with no candidates
    assert len(kinds) >= 8  # and stored cells of many shapes
    for i in range(e.size):
        hi = None if math.isnan(h[i]) else float(h[i])
        m = match_lane(c, float(e[i]), float(n[i]), hi)
        assert MatchStatus(int(r.status[i])) is m.status
        assert int(r.lane_id[i]) == (-1 if m.lane_id is None else m.lane_id)
        if m.distance_to_stop_m is not None:
            assert float(r.distance_to_stop_m[i]) == pytest.approx(
                m.distance_to_stop_m, abs=FLOAT_ATOL
            )
            assert m.lateral_offset_m is not None
            assert float(r.lateral_offset_m[i]) == pytest.approx(m.lateral_offset_m, abs=FLOAT_ATOL)


@cache
def _compiled_12110_one_cell() -> CompiledIntersection:
    return compile_intersection(_geometry_12110(), cell_m=1.0e5)


@settings(max_examples=300, deadline=None)
@given(
    st.one_of(
        near_lane(),
        st.tuples(st.floats(-400.0, 400.0), st.floats(-400.0, 400.0), st.floats(0.0, 359.9)),
    )
)
def test_robust_match_equals_a_scan_over_every_segment(pos: tuple[float, float, float]) -> None:
    """The grid changes nothing: a one-cell grid (every segment a candidate) gives the same
    result field for field."""
    e, n, h = pos
    assert match_lane(_compiled_12110(), e, n, h) == match_lane(_compiled_12110_one_cell(), e, n, h)


@settings(max_examples=300, deadline=None)
@given(near_lane())
def test_match_on_lane_agrees_with_match_lane_for_the_lane_it_matched(
    p: tuple[float, float, float],
) -> None:
    """Where match_lane matches lane L, match_on_lane(L) gives the same distances, lateral
    offset and heading error; and it never matches a lane outside its gates."""
    c = _compiled_12110()
    e, n, h = p
    m = match_lane(c, e, n, h)
    if m.matched:
        assert m.lane_id is not None
        held = match_on_lane(c, m.lane_id, e, n, h)
        assert held.matched
        assert held.distance_to_stop_m == m.distance_to_stop_m
        assert held.lateral_offset_m == m.lateral_offset_m
        assert held.heading_error_deg == m.heading_error_deg
        assert held.half_width_m == m.half_width_m
    for lane_id in c.lane_ids:
        q = match_on_lane(c, lane_id, e, n, h)
        if q.matched:
            assert q.lateral_offset_m is not None
            assert q.half_width_m is not None
            assert q.heading_error_deg is not None
            assert abs(q.lateral_offset_m) <= q.half_width_m + 1e-9
            assert abs(q.heading_error_deg) <= 45.0


def test_match_on_lane_reports_the_gate_it_fails() -> None:
    c = _one_lane(Node.xy(1000, 0), Node.xy(5000, 0))
    assert match_on_lane(c, 5, 30.0, 0.5, 270.0).matched
    assert match_on_lane(c, 5, 30.0, 0.5, 90.0).status is MatchStatus.HEADING_MISMATCH
    assert match_on_lane(c, 5, 30.0, 3.0, 270.0).status is MatchStatus.OUTSIDE_LANE_WIDTH
    assert match_on_lane(c, 5, 30.0, 50.0, 270.0).status is MatchStatus.NO_LANE_NEARBY
    assert match_on_lane(c, 77, 30.0, 0.5, 270.0).status is MatchStatus.NO_LANE_NEARBY
