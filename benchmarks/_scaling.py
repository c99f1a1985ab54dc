"""Cost growth (issue 14): prepare_map on the worst-case MAP families, evaluate against
many MAPs held. Setup here is outside the timed loops; nothing is asserted.

The MAP families are the test suite's (``tests/_map_families.py``), so the figures and
the fuzz tests use the same MAPs.
"""

from __future__ import annotations

import dataclasses
import statistics
import sys
import time
import tracemalloc
from collections.abc import Sequence
from pathlib import Path

_ROOT = Path(__file__).resolve().parents[1]
if str(_ROOT) not in sys.path:
    sys.path.insert(0, str(_ROOT))

from tests import _map_families as map_families  # noqa: E402

import _scenes as scenes  # noqa: E402
from glosa_core.app import AppConfig, AppState, PreparedMap, evaluate, prepare_map  # noqa: E402
from glosa_core.mapdata import IntersectionReferenceId, MapData, Position3D  # noqa: E402

FAR_STEP_E7 = 150_000  # 0.015 degrees (about 1.3-1.7 km) between the far MAPs' references


def prepare_rows(
    repeats: int, *, families: bool = True
) -> list[tuple[str, int, float, float, float, int]]:
    """(MAP, segments, median ms, peak MB, ratio to 12110, index entries) of prepare_map
    on 12110 and each worst-case family; the peak is tracemalloc's over one call. The
    entries are -1 on a build without the sparse index."""
    cases: list[tuple[str, MapData]] = [("12110 (real, 28 lanes)", scenes.map_12110())]
    if families:
        cases += [(name, build()) for name, build in map_families.WORST_CASES.items()]
    rows = []
    base = 0.0
    for name, message in cases:
        prepare_map(message, receive_unix_s=0.0)  # warm-up
        times = []
        for _ in range(repeats):
            t0 = time.perf_counter()
            prepared = prepare_map(message, receive_unix_s=0.0)
            times.append(time.perf_counter() - t0)
        tracemalloc.start()
        prepare_map(message, receive_unix_s=0.0)
        peak_mb = tracemalloc.get_traced_memory()[1] / 1e6
        tracemalloc.stop()
        ms = statistics.median(times) * 1e3
        base = base or ms
        c = prepared[0].compiled
        entries = sum(getattr(ix, "entries", -1) for ix in c.segment_index.values())
        rows.append((name, len(c.seg_lane), ms, peak_mb, ms / base, entries))
    return rows


def far_maps(count: int, receive_unix_s: float) -> list[PreparedMap]:
    """``count`` copies of the example MAP (6 lanes) with their own intersection ids,
    on a grid of references 0.015 degrees apart starting 0.05 degrees from 12110."""
    example = scenes.map_example()
    template = prepare_map(example, receive_unix_s=receive_unix_s)[0].geometry
    ref = scenes.map_12110().intersections[0].ref_point
    out = []
    side = max(1, int(count**0.5) + 1)
    for k in range(count):
        row, col = divmod(k, side)
        g = dataclasses.replace(
            template,
            id=IntersectionReferenceId(id=20_000 + k),
            ref_point=Position3D(
                lat_e7=ref.lat_e7 + 500_000 + row * FAR_STEP_E7,
                lon_e7=ref.lon_e7 + 500_000 + col * FAR_STEP_E7,
            ),
        )
        message = MapData(msg_issue_revision=0, intersections=(g,))
        out.extend(prepare_map(message, receive_unix_s=receive_unix_s))
    return out


def evaluate_vs_maps(
    a: scenes.Approach, counts: Sequence[int], rounds: int, with_spat: bool
) -> list[tuple[int, float, float]]:
    """(MAPs held, median us, ratio to 1 MAP) of evaluate along the 12110 approach with
    ``count - 1`` far MAPs held besides 12110 (its SPaT held, or none)."""
    config = AppConfig()
    far = far_maps(max(counts) - 1, scenes.T0_UNIX_S - 0.5)
    rows = []
    base = 0.0
    clock = time.perf_counter_ns
    for count in counts:
        times = []
        for r in range(rounds + 1):
            state = AppState()
            for fix, maps, spat in zip(a.fixes, a.maps, a.spats, strict=True):
                held = [*maps, *far[: count - 1]]
                spats = (spat,) if with_spat else ()
                t0 = clock()
                _, state = evaluate(fix, held, spats, state, config)
                if r:
                    times.append(clock() - t0)
        us = statistics.median(times) / 1e3
        base = base or us
        rows.append((count, us, us / base))
    return rows
