"""The batch pipeline (glosa_core.batch) against its scalar twin, and the benchmark script."""

from __future__ import annotations

import math
import subprocess
import sys
from functools import cache
from pathlib import Path
from typing import Final

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from glosa_core.batch import (
    GroupSignal,
    approach_array,
    approach_geodetic_array,
    approach_one,
)
from glosa_core.errors import InvalidInputError
from glosa_core.geometry import CompiledIntersection, compile_intersection
from glosa_core.glosa import GlosaOptions
from glosa_core.lanematch import MatchStatus
from glosa_core.mapdata import MapData
from glosa_core.readers import read_map
from glosa_core.signal import MovementPhaseState
from tests._samples import require_sample

_REPO: Final = Path(__file__).resolve().parents[1]
SAME_FLOAT_RTOL: Final = 1e-12  # scalar and array twins run the same operations
_PHASES: Final = (
    MovementPhaseState.PROTECTED_MOVEMENT_ALLOWED,
    MovementPhaseState.PROTECTED_CLEARANCE,
    MovementPhaseState.STOP_AND_REMAIN,
    MovementPhaseState.DARK,
)


@cache
def _compiled_12110() -> CompiledIntersection:
    path = require_sample("jpo-ode__12110_MAP__ode-json-v8.json")
    message = read_map(path.read_text())
    assert isinstance(message, MapData)
    return compile_intersection(message.intersections[0])


_signal = st.builds(
    GroupSignal,
    phase_state=st.sampled_from(_PHASES),
    remaining_s=st.one_of(st.none(), st.floats(-5.0, 60.0), st.just(math.inf)),
    window_start_s=st.floats(0.0, 60.0),
    window_end_s=st.one_of(st.floats(0.0, 120.0), st.just(math.inf)),
)


def _same(a: float | None, b: float) -> bool:
    if a is None:
        return math.isnan(b)
    return math.isclose(a, b, rel_tol=SAME_FLOAT_RTOL, abs_tol=0.0)


@settings(max_examples=25, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    signals=st.dictionaries(st.sampled_from((1, 2, 3, 4, 5, 6, 7, 8)), _signal, max_size=8),
    accel=st.booleans(),
)
def test_batch_equals_scalar_on_12110(
    seed: int, signals: dict[int, GroupSignal], accel: bool
) -> None:
    """Property: for every position, approach_array gives what approach_one gives
    (match status and lane, signal group, warning, band), on the real 12110 geometry."""
    c = _compiled_12110()
    rng = np.random.default_rng(seed)
    n = 200
    # Positions near lane nodes (so many match) and anywhere in the box around them.
    nodes = rng.integers(0, len(c.node_x_m) - 1, n)
    e = np.asarray(c.node_x_m)[nodes] + rng.normal(0.0, 3.0, n)
    nn = np.asarray(c.node_y_m)[nodes] + rng.normal(0.0, 3.0, n)
    h = rng.uniform(0.0, 360.0, n)
    h[::7] = np.nan
    v = rng.uniform(0.0, 20.0, n)
    opt = GlosaOptions(use_acceleration=accel)
    out = approach_array(c, e, nn, h, v, signals=signals, speed_limit_mps=13.9, options=opt)
    for i in range(n):
        heading = None if math.isnan(h[i]) else float(h[i])
        one = approach_one(
            c, float(e[i]), float(nn[i]), heading, float(v[i]),
            signals=signals, speed_limit_mps=13.9, options=opt,
        )  # fmt: skip
        assert out.match.status[i] == one.match.status.value
        assert out.match.lane_id[i] == (-1 if one.match.lane_id is None else one.match.lane_id)
        assert out.signal_group[i] == (-1 if one.signal_group is None else one.signal_group)
        assert bool(out.warning[i]) is one.warning
        assert _same(one.min_speed_mps, float(out.min_speed_mps[i]))
        assert _same(one.max_speed_mps, float(out.max_speed_mps[i]))


def test_batch_pipeline_reaches_warnings_and_bands() -> None:
    """The property test above is not vacuous: on a lane's own nodes, with a red for every
    group, some positions warn and some get a band."""
    c = _compiled_12110()
    idx = np.arange(len(c.node_x_m) - 1)
    e = np.asarray(c.node_x_m)[idx] + 0.2
    nn = np.asarray(c.node_y_m)[idx]
    red = GroupSignal(
        phase_state=MovementPhaseState.STOP_AND_REMAIN,
        remaining_s=30.0,
        window_start_s=30.0,
        window_end_s=math.inf,
    )
    signals = dict.fromkeys(range(1, 9), red)
    out = approach_array(c, e, nn, None, np.full(idx.size, 12.0), signals=signals,
                         speed_limit_mps=13.9)  # fmt: skip
    matched = out.match.status == MatchStatus.MATCHED.value
    assert matched.any()
    assert out.warning.any()
    assert np.isfinite(out.min_speed_mps).any()
    assert not out.warning[~matched].any()


def test_geodetic_batch_equals_enu_batch_after_the_fast_projection() -> None:
    """approach_geodetic_array is approach_array after to_enu_fast_array."""
    c = _compiled_12110()
    rng = np.random.default_rng(7)
    e = rng.uniform(-100.0, 100.0, 300)
    nn = rng.uniform(-100.0, 100.0, 300)
    g = c.frame.from_enu_array(e, nn)
    p = c.frame.to_enu_fast_array(g.lat_deg, g.lon_deg)
    sig = {4: GroupSignal(phase_state=MovementPhaseState.PROTECTED_MOVEMENT_ALLOWED,
                          remaining_s=10.0, window_start_s=0.0, window_end_s=10.0)}  # fmt: skip
    v = np.full(300, 9.0)
    a = approach_geodetic_array(c, g.lat_deg, g.lon_deg, None, v, signals=sig, speed_limit_mps=14.0)
    b = approach_array(c, p.east_m, p.north_m, None, v, signals=sig, speed_limit_mps=14.0)
    np.testing.assert_array_equal(a.match.lane_id, b.match.lane_id)
    np.testing.assert_array_equal(a.warning, b.warning)
    np.testing.assert_array_equal(a.min_speed_mps, b.min_speed_mps)


def test_group_signal_rejects_a_half_window() -> None:
    with pytest.raises(InvalidInputError, match="window_end_s"):
        GroupSignal(phase_state=MovementPhaseState.DARK, remaining_s=None, window_start_s=1.0)


def test_batch_rejects_signals_that_are_not_group_signals() -> None:
    c = _compiled_12110()
    with pytest.raises(InvalidInputError, match="signals"):
        approach_array(c, [0.0], [0.0], None, [1.0], signals={2: "red"},  # type: ignore[dict-item]
                       speed_limit_mps=10.0)  # fmt: skip


def test_benchmark_script_runs_in_quick_mode() -> None:
    """`python benchmarks/run.py --quick` completes and prints every section (no timing
    is asserted: benchmarks report figures)."""
    require_sample("jpo-ode__12110_MAP__ode-json-v8.json")
    done = subprocess.run(
        [sys.executable, str(_REPO / "benchmarks" / "run.py"), "--quick"],
        capture_output=True,
        text=True,
        timeout=600,  # a hang guard, not a timing: a loaded 2-core machine is slow
        check=False,
    )
    assert done.returncode == 0, done.stderr
    for heading in (
        "## Machine",
        "## Stages",
        "## Full update",
        "## Batch pipeline",
        "Peak memory",
    ):
        assert heading in done.stdout
    assert "naive / evaluate" in done.stdout


def test_batch_result_does_not_depend_on_blocking() -> None:
    """Property at the block boundary (65536 positions per block): one call over N equals
    the concatenation of calls over the two halves, element for element."""
    c = _compiled_12110()
    rng = np.random.default_rng(11)
    n = 70_001
    nodes = rng.integers(0, len(c.node_x_m) - 1, n)
    e = np.asarray(c.node_x_m)[nodes] + rng.normal(0.0, 2.0, n)
    nn = np.asarray(c.node_y_m)[nodes] + rng.normal(0.0, 2.0, n)
    v = rng.uniform(0.0, 20.0, n)
    sig = {
        g: GroupSignal(phase_state=_PHASES[g % 3], remaining_s=12.0, window_start_s=0.0,
                       window_end_s=12.0)
        for g in range(1, 9)
    }  # fmt: skip
    whole = approach_array(c, e, nn, None, v, signals=sig, speed_limit_mps=13.9)
    cut = 40_000
    parts = [
        approach_array(c, e[s], nn[s], None, v[s], signals=sig, speed_limit_mps=13.9)
        for s in (slice(0, cut), slice(cut, n))
    ]
    for name in ("signal_group", "warning", "min_speed_mps", "max_speed_mps"):
        joined = np.concatenate([getattr(p, name) for p in parts])
        np.testing.assert_array_equal(getattr(whole, name), joined)
    assert np.isfinite(whole.min_speed_mps).any()


def test_batch_bad_speed_names_its_flat_index_beyond_the_first_block() -> None:
    c = _compiled_12110()
    v = np.full(70_000, 5.0)
    v[69_999] = -1.0
    with pytest.raises(InvalidInputError, match=r"speed_mps\[69999\]"):
        approach_array(c, np.zeros(70_000), np.zeros(70_000), None, v, signals={},
                       speed_limit_mps=10.0)  # fmt: skip
