"""The slot-by-slot array matcher (issue 8, second pass) equals the scalar matcher exactly.

``match_lane_array`` groups positions by their cell's shape (lanes, most segments of one
lane) and computes only those candidate slots. These tests state that every shape the
12110 grid holds is exercised and that each element equals ``match_lane`` exactly: the
same status and lanes, and bit-identical distances (the same formulas in the same order).
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from glosa_core.geometry import LaneFilter
from glosa_core.lanematch import _GROUPED_MIN, LaneMatchArray, match_lane, match_lane_array
from tests.test_lanematch import _compiled_12110, near_lane


def _assert_element_equals_scalar(r: LaneMatchArray, i: int, e: float, n: float, h: float) -> None:
    c = _compiled_12110()
    m = match_lane(c, e, n, None if math.isnan(h) else h)
    assert int(r.status[i]) == m.status.value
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
            assert float(arr[i]) == val  # exact: no tolerance


def test_every_cell_shape_of_12110_gives_the_scalar_result_exactly() -> None:
    """Three positions in every non-empty 12110 cell (its centre and two off-centre points,
    headings known and unknown): the kernel equals match_lane bit for bit, both as one
    padded group (a small block) and as one group per cell shape (a large block)."""
    c = _compiled_12110()
    index = c.segment_index[LaneFilter.INGRESS]
    g = index.grid
    cells = np.nonzero(index.row_of_cell >= 0)[0]
    ix, iy = cells // g.ny, cells % g.ny
    fractions = ((0.5, 0.5), (0.1, 0.8), (0.93, 0.27))
    e = np.concatenate([g.x0_m + (ix + fx) * g.cell_m for fx, _ in fractions])
    n = np.concatenate([g.y0_m + (iy + fy) * g.cell_m for _, fy in fractions])
    h = np.where(np.arange(e.size) % 5 == 0, np.nan, (np.arange(e.size) * 53.0) % 360.0)
    rows = index.row_of_cell[g.flat_index_array(e, n)]
    assert rows.min() >= 0
    assert set(index.shape[rows].tolist()) == set(index.shape.tolist())
    r = match_lane_array(c, e, n, h)
    for i in range(0, e.size, 7):
        _assert_element_equals_scalar(r, i, float(e[i]), float(n[i]), float(h[i]))
    # The same positions in a block large enough to run one group per shape give the same
    # arrays, bit for bit, as the single padded group of a small block.
    reps = -(-_GROUPED_MIN // e.size) + 1
    big = match_lane_array(c, np.tile(e, reps), np.tile(n, reps), np.tile(h, reps))
    for name in LaneMatchArray.__dataclass_fields__:
        small_arr, big_arr = getattr(r, name), getattr(big, name)[: e.size]
        assert np.array_equal(small_arr, big_arr, equal_nan=True), name


@settings(max_examples=40, deadline=None)
@given(st.lists(near_lane(), min_size=1, max_size=60), st.booleans())
def test_array_equals_scalar_exactly_near_lanes(
    positions: list[tuple[float, float, float]], with_heading: bool
) -> None:
    """Near random 12110 lanes (all gates, ties and shapes mixed in one call), every element
    of match_lane_array equals match_lane exactly."""
    c = _compiled_12110()
    e = np.array([p[0] for p in positions])
    n = np.array([p[1] for p in positions])
    h = np.array([p[2] if with_heading else math.nan for p in positions])
    r = match_lane_array(c, e, n, h)
    for i in range(e.size):
        _assert_element_equals_scalar(r, i, float(e[i]), float(n[i]), float(h[i]))
