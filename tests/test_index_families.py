"""The compiled index on the MAP families that stress it (issue 14; fuzz families of 13).

The segment index and the nearest-node grid must give exactly what a scan of every
segment and node gives, on any MAP the model accepts, and stay bounded by a function of
the number of segments (not the MAP's extent). These tests state both, without timing.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from functools import cache
from typing import Final

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from glosa_core import _map_index
from glosa_core._map_index import (
    _NODE_CELLS_PER_NODE,
    _first_equal_row,
    _segment_entry_budget,
    _segment_grid_cell_budget,
)
from glosa_core.app import prepare_map
from glosa_core.geometry import (
    CompiledIntersection,
    LaneFilter,
    _array_slots,
    _lane_in,
    compile_intersection,
)
from glosa_core.lanematch import (
    MatchStatus,
    _Core,
    _match_lane_core,
    _nearest_on_lane,
    match_lane,
    match_lane_array,
    match_lane_closest_node,
    match_lane_closest_node_array,
    match_on_lane,
)
from glosa_core.mapdata import IntersectionGeometry, MapData
from tests import _map_families as families
from tests._map12110 import load_12110


# The families, each as a zero-argument builder of its one intersection.
def _first(build: Callable[[], MapData]) -> Callable[[], IntersectionGeometry]:
    return lambda: build().intersections[0]


FAMILIES: Final[dict[str, Callable[[], IntersectionGeometry]]] = {
    **{name: _first(build) for name, build in families.WORST_CASES.items()},
    "real 12110": load_12110,
}


@cache
def _compiled(name: str) -> CompiledIntersection:
    return compile_intersection(FAMILIES[name]())


@cache
def _compiled_random(seed: int) -> CompiledIntersection:
    return compile_intersection(families.random_family(seed).intersections[0])


def _brute_core(
    c: CompiledIntersection, e: float, n: float, h: float | None, filt: LaneFilter
) -> _Core:
    """``_match_lane_core`` over every lane of the filter and all its segments (no index):
    the same formulas and tie rules, in the same order."""
    radius = c.search_radius_m
    any_near = any_wide = False
    best_lane = second_lane = best_s = -1
    best_d = second_d = math.inf
    best_t = best_err = 0.0
    lanes = {ln.lane_id: ln for ln in c.geometry.lanes}
    for lane_i, segs in enumerate(c.lane_segments):
        lane = lanes[c.lane_ids[lane_i]]
        if not _lane_in(filt, lane) or not segs:
            continue
        d2, s, t = _nearest_on_lane(segs, e, n)
        d = math.sqrt(d2)
        if d > radius:
            continue
        any_near = True
        if d > (c.seg_w0_m[s] + t * c.seg_dw_m[s]) * 0.5:
            continue
        any_wide = True
        err = 0.0
        if h is not None:
            err = (h - c.seg_heading_deg[s] + 180.0) % 360.0 - 180.0
            if abs(err) > 45.0:
                continue
        if d < best_d:
            second_d, second_lane = best_d, best_lane
            best_d, best_lane, best_s, best_t, best_err = d, lane_i, s, t, err
        elif d < second_d:
            second_d, second_lane = d, lane_i
    if best_lane < 0:
        if any_wide:
            return (MatchStatus.HEADING_MISMATCH, -1, -1, -1, 0.0, 0.0, None)
        if any_near:
            return (MatchStatus.OUTSIDE_LANE_WIDTH, -1, -1, -1, 0.0, 0.0, None)
        return (MatchStatus.NO_LANE_NEARBY, -1, -1, -1, 0.0, 0.0, None)
    status = MatchStatus.MATCHED
    if second_lane >= 0 and second_d - best_d < 0.1:
        status = MatchStatus.AMBIGUOUS
    return (status, best_lane, second_lane, best_s, best_t, best_d, None if h is None else best_err)


def _brute_nearest_node(c: CompiledIntersection, e: float, n: float, filt: LaneFilter) -> int:
    lanes = {ln.lane_id: ln for ln in c.geometry.lanes}
    best, best_d2 = -1, math.inf
    for i, (x, y) in enumerate(zip(c.node_x_m, c.node_y_m, strict=True)):
        lane = lanes[c.lane_ids[c.node_lane[i]]]
        if not _lane_in(filt, lane):
            continue
        d2 = (e - x) * (e - x) + (n - y) * (n - y)
        if d2 < best_d2:
            best, best_d2 = i, d2
    return best


def _positions(c: CompiledIntersection, rng: np.random.Generator, count: int) -> np.ndarray:
    """(count, 2) positions: near random segments and nodes (within a few search radii),
    on nodes exactly, and anywhere in the MAP's extent grown by 1 km."""
    out = []
    n_seg = len(c.seg_lane)
    xs, ys = np.array(c.node_x_m), np.array(c.node_y_m)
    for _ in range(count):
        kind = rng.integers(0, 4)
        if kind == 0 and n_seg:
            s = int(rng.integers(0, n_seg))
            t = rng.uniform(-0.2, 1.2)
            e = c.seg_ax_m[s] + t * c.seg_dx_m[s] + rng.normal(0.0, c.search_radius_m)
            n = c.seg_ay_m[s] + t * c.seg_dy_m[s] + rng.normal(0.0, c.search_radius_m)
        elif kind == 1:
            i = int(rng.integers(0, xs.size))
            e, n = xs[i] + rng.normal(0.0, 3.0), ys[i] + rng.normal(0.0, 3.0)
        elif kind == 2:
            i = int(rng.integers(0, xs.size))
            e, n = float(xs[i]), float(ys[i])
        else:
            e = rng.uniform(xs.min() - 1000.0, xs.max() + 1000.0)
            n = rng.uniform(ys.min() - 1000.0, ys.max() + 1000.0)
        out.append((float(e), float(n)))
    return np.array(out)


def _check_against_brute_force(c: CompiledIntersection, pts: np.ndarray, seed: int) -> None:
    rng = np.random.default_rng(seed)
    h = np.where(rng.random(len(pts)) < 0.3, np.nan, rng.uniform(0.0, 360.0, len(pts)))
    for filt in LaneFilter:
        arr = match_lane_array(c, pts[:, 0], pts[:, 1], h, lane_filter=filt)
        near = match_lane_closest_node_array(c, pts[:, 0], pts[:, 1], lane_filter=filt)
        for i, (e, n) in enumerate(pts.tolist()):
            hi = None if math.isnan(h[i]) else float(h[i])
            core = _match_lane_core(c, e, n, hi, filt, 45.0, 1.0, 0.1)
            assert core == _brute_core(c, e, n, hi, filt)
            m = match_lane(c, e, n, hi, lane_filter=filt)
            assert int(arr.status[i]) == m.status.value
            assert int(arr.lane_id[i]) == (-1 if m.lane_id is None else m.lane_id)
            for got, want in (
                (arr.distance_to_stop_m[i], m.distance_to_stop_m),
                (arr.lateral_offset_m[i], m.lateral_offset_m),
                (arr.heading_error_deg[i], m.heading_error_deg),
            ):
                assert math.isnan(got) if want is None else float(got) == want  # exact
            k = _brute_nearest_node(c, e, n, filt)
            cn = match_lane_closest_node(c, e, n, lane_filter=filt)
            if k < 0:
                assert cn.status is MatchStatus.NO_LANE_NEARBY
                assert int(near.status[i]) == MatchStatus.NO_LANE_NEARBY.value
                continue
            d = math.hypot(e - c.node_x_m[k], n - c.node_y_m[k])
            assert cn.lane_id == c.lane_ids[c.node_lane[k]]
            assert cn.node_index == c.node_index[k]
            assert cn.node_distance_m is not None
            assert cn.node_distance_m == pytest.approx(d, rel=1e-12, abs=1e-12)
            assert int(near.lane_id[i]) == cn.lane_id
            assert int(near.node_index[i]) == cn.node_index
            assert float(near.node_distance_m[i]) == cn.node_distance_m


@pytest.mark.parametrize("name", list(FAMILIES))
def test_each_family_compiles_and_the_index_equals_a_scan_of_every_segment_and_node(
    name: str,
) -> None:
    """prepare_map completes on each worst-case family, and on positions near its
    segments and nodes, on its nodes and anywhere around it, both matchers (scalar and
    array) give exactly what a scan of every segment and node gives."""
    geometry = FAMILIES[name]()
    prepared = prepare_map(MapData(msg_issue_revision=0, intersections=(geometry,)),
                           receive_unix_s=0.0)  # fmt: skip
    assert len(prepared) == 1
    c = _compiled(name)
    pts = _positions(c, np.random.default_rng(7), 150)
    _check_against_brute_force(c, pts, 8)


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 10_000))
def test_index_equals_brute_force_on_random_map_families(seed: int) -> None:
    """On seeded random MAPs (1..12 lanes, node-XY1..XY6 offsets, node-LatLon anchors up
    to ~2 km away, repeated nodes), the indexed matchers equal a scan of every segment and
    node, and match_lane_array equals match_lane bit for bit."""
    c = _compiled_random(seed)
    pts = _positions(c, np.random.default_rng(seed), 40)
    _check_against_brute_force(c, pts, seed)


@pytest.mark.parametrize("name", list(FAMILIES))
def test_index_size_is_bounded_by_a_function_of_the_segments(name: str) -> None:
    """The segment index stores at most 64 * segments + 65536 candidate entries in a grid
    of at most 64 * segments + 65536 cells (_map_index._segment_entry_budget and
    _segment_grid_cell_budget), whatever the MAP's extent; the node grid holds each
    distinct node once, in at most 3 * 4 * nodes + 1 cells; the array twin's slots are at
    most the entries times the most segments of one lane in a cell."""
    c = _compiled(name)
    for filt in LaneFilter:
        index = c.segment_index[filt]
        lanes = {ln.lane_id: ln for ln in c.geometry.lanes}
        m = sum(1 for li in c.seg_lane if _lane_in(filt, lanes[c.lane_ids[li]]))
        stored = sum(len(segs) for row in index.cells.values() for _, segs in row)
        assert index.entries == stored
        assert index.entries <= _segment_entry_budget(m)
        assert index.grid.nx * index.grid.ny <= _segment_grid_cell_budget(m)
        slots = sum(
            p.shape[1] * p.shape[2] * p.shape[3] for p in _array_slots(c, filt).slot_params.values()
        )
        # Each stored cell's slots: its lanes times its most segments of one lane.
        most_segments = max((int(code) % 1024 for code in index.shape.tolist()), default=1)
        assert slots <= index.entries * most_segments
        nodes = c.node_index_grid[filt]
        distinct = {
            (c.node_x_m[i], c.node_y_m[i]) for i in range(len(c.node_lane))
            if filt is LaneFilter.ALL or i in set(nodes.unique_nodes)
        }  # fmt: skip
        assert len(nodes.unique_nodes) == len(distinct) if filt is LaneFilter.ALL else True
        assert len(nodes.nodes) == len(nodes.unique_nodes)
        n = max(1, len(nodes.unique_nodes))
        assert len(nodes.starts) - 1 <= 3 * _NODE_CELLS_PER_NODE * n + 1


def test_identical_nodes_are_held_once() -> None:
    """255 lanes x 63 nodes at one point: the node grid holds that point once (and the
    first lane in message order is the closest-node match)."""
    c = _compiled("255 lanes x 63 identical nodes")
    assert len(c.node_x_m) == 255 * 63
    assert len(c.node_index_grid[LaneFilter.ALL].unique_nodes) == 1
    m = match_lane_closest_node(c, 0.0, 0.0)
    assert m.lane_id == c.lane_ids[0]


def test_reach_box_holds_every_fix_a_matcher_can_match() -> None:
    """For fixes placed near segments (through PROJ's inverse, then the evaluate path's
    own projection), every fix within the search radius of a segment lies inside the
    MAP's reach box in degrees, on every family and on random MAPs."""
    compiled = [_compiled(name) for name in FAMILIES] + [_compiled_random(s) for s in range(30)]
    rng = np.random.default_rng(3)
    checked = 0
    for c in compiled:
        box = c.reach_box_deg
        n_seg = len(c.seg_lane)
        if box is None or n_seg == 0:
            continue
        lat_lo, lat_hi, lon_lo, lon_hi = box
        s = rng.integers(0, n_seg, 200)
        t = rng.uniform(0.0, 1.0, 200)
        ang = rng.uniform(0.0, 2.0 * math.pi, 200)
        r = c.search_radius_m * (1.0 + 1e-6)
        ax, ay = np.array(c.seg_ax_m)[s], np.array(c.seg_ay_m)[s]
        e = ax + t * np.array(c.seg_dx_m)[s] + r * np.cos(ang)
        n = ay + t * np.array(c.seg_dy_m)[s] + r * np.sin(ang)
        geo = c.frame.from_enu_array(e, n)
        for lat, lon in zip(geo.lat_deg.tolist(), geo.lon_deg.tolist(), strict=True):
            ee, nn = c.frame._east_north_fast(lat, lon)
            near = any(
                match_on_lane(c, lane_id, ee, nn, None, width_factor=1e9).status
                is MatchStatus.MATCHED
                for lane_id in c.lane_ids
            )
            if near:
                checked += 1
                assert lat_lo <= lat <= lat_hi
                assert lon_lo <= lon <= lon_hi
    assert checked > 1000


def _runs_of(rows: list[list[int]]) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(seg, run_first, run_of_ent, slot_in_run) of rows laid end to end, as
    _segment_structure passes them to _first_equal_row."""
    seg = np.array([s for row in rows for s in row], dtype=np.int64)
    lengths = [len(row) for row in rows]
    first = np.cumsum([0, *lengths[:-1]]).astype(np.int64)
    run_of = np.repeat(np.arange(len(rows)), lengths).astype(np.int64)
    slot = np.arange(seg.size, dtype=np.int64) - first[run_of]
    return seg, first, run_of, slot


_ROWS = st.lists(
    st.lists(st.integers(0, 6), min_size=1, max_size=4).map(sorted), min_size=1, max_size=40
)


@settings(max_examples=200, deadline=None)
@given(_ROWS)
def test_first_equal_row_is_the_first_row_with_the_same_segments(rows: list[list[int]]) -> None:
    """Property: for every row (a cell's sorted candidate segments), _first_equal_row gives
    the first row holding exactly the same segments (the cells that share one tuple of
    candidates hold equal candidates, and every distinct list is built once)."""
    rep = _first_equal_row(*_runs_of(rows)).tolist()
    assert rep == [rows.index(row) for row in rows]


@settings(max_examples=100, deadline=None)
@given(_ROWS)
def test_first_equal_row_never_shares_unequal_rows_on_fingerprint_collisions(
    rows: list[list[int]],
) -> None:
    """Property: with every fingerprint of one length colliding (the segment multiplier
    0), a row's representative still holds exactly its segments (the entry-by-entry check
    falls back to no sharing). In the compiled build the module constant cannot be
    patched, and the property is checked with the real fingerprint."""
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(_map_index, "_ROW_HASH_SEG", 0)
        rep = _first_equal_row(*_runs_of(rows)).tolist()
    assert all(rows[r] == row and r <= i for i, (r, row) in enumerate(zip(rep, rows, strict=True)))
