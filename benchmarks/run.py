"""glosa_core benchmarks: per-stage latency, full update, batch throughput, peak memory.

Usage::

    python benchmarks/run.py            # full run (a few minutes on 2 cores)
    python benchmarks/run.py --quick    # a fast run (seconds): fewer calls, N up to 1e4
    python benchmarks/run.py --compare-compiled .venv-compiled/bin/python   # pure vs mypyc

Per-call figures are the median and 90th percentile of single calls timed with
``time.perf_counter_ns`` over seeded inputs (the timer's own cost is the first row).
The naive baseline runs in the same process, interleaved, so the ratio holds on a noisy
machine. Throughput is fixes per second of the whole batch call (median of repeats);
peak memory is ``tracemalloc``'s peak over one call of the largest batch. Nothing here is
asserted: these are figures, not tests.
"""

from __future__ import annotations

import argparse
import importlib.metadata
import itertools
import math
import os
import platform
import statistics
import sys
import time
import tracemalloc
from collections import Counter
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np
import pymap3d
import pyproj

sys.path.insert(0, str(Path(__file__).resolve().parent))

import _scaling as scaling
import _scenes as scenes
import glosa_core
from glosa_core.app import AppConfig, AppState, Evaluation, evaluate
from glosa_core.batch import GroupSignal, approach_array, approach_geodetic_array
from glosa_core.edition import DEFAULT_EDITION
from glosa_core.glosa import glosa_advice
from glosa_core.lanematch import match_lane, match_lane_closest_node
from glosa_core.rlvw import rlvw_warning
from glosa_core.signal import MovementPhaseState, SignalColor, signal_color
from glosa_core.timemark import message_time_unix, seconds_until
from glosa_core.timing import movement_timing

Row = tuple[str, float, float]  # name, median us, p90 us


def _pct(sorted_ns: Sequence[int], q: float) -> float:
    return sorted_ns[min(len(sorted_ns) - 1, int(q * len(sorted_ns)))] / 1e3


def _per_call(name: str, calls: Sequence[Callable[[], object]], rounds: int) -> Row:
    """Median and p90 (us) of single calls, ``rounds`` passes over ``calls``."""
    for c in calls[:50]:
        c()  # warm-up
    clock = time.perf_counter_ns
    times = []
    for _ in range(rounds):
        for c in calls:
            t0 = clock()
            c()
            times.append(clock() - t0)
    times.sort()
    return (name, _pct(times, 0.5), _pct(times, 0.9))


# ---------------------------------------------------------------------------------------
# The full update, and its naive baseline
# ---------------------------------------------------------------------------------------


def _chain(a: scenes.Approach, config: AppConfig) -> tuple[list[int], Counter[str]]:
    """One evaluate per fix along the approach, state carried: times (ns) and reasons."""
    clock = time.perf_counter_ns
    state = AppState()
    times = []
    reasons: Counter[str] = Counter()
    for fix, maps, spat in zip(a.fixes, a.maps, a.spats, strict=True):
        held = (spat,)
        t0 = clock()
        ev, state = evaluate(fix, maps, held, state, config)
        times.append(clock() - t0)
        reasons[_outcome(ev)] += 1
    return times, reasons


def _outcome(ev: Evaluation) -> str:
    return ev.reason.value if ev.reason.value != "ok" else ev.approach_state.name.lower()


class _Naive:
    """The straightforward update a first implementation would write: pymap3d per fix, a
    Python scan over every segment of every ingress lane, then the library's own timing
    decoder, RLVW and GLOSA (the same formulas). No grid, no precomputed segment rows."""

    def __init__(self, a: scenes.Approach) -> None:
        c = a.compiled
        g = a.prepared[0].geometry
        self.lat0 = g.ref_point.lat_e7 / 1e7
        self.lon0 = g.ref_point.lon_e7 / 1e7
        self.h0 = 0.0
        self.lanes = []
        for lane in g.lanes:
            i = c.lane_index(lane.lane_id)
            if i is None or not c.lane_is_ingress[i]:
                continue
            xy = c.placements[i].xy_m
            nodes = [(float(x), float(y)) for x, y in xy]
            width = float(c.placements[i].width_m[0])
            groups = [cn.signal_group for cn in lane.connections if cn.signal_group is not None]
            self.lanes.append((lane.lane_id, nodes, width, groups[0] if groups else None))
        self.limit = g.vehicle_max_speed_mps() or 13.89

    def update(self, fix: object, spat: object) -> tuple[bool, object]:
        assert isinstance(fix, scenes.Fix)
        assert isinstance(spat, scenes.ReceivedSpat)
        e, n, _u = pymap3d.geodetic2enu(
            fix.lat_deg, fix.lon_deg, self.h0, self.lat0, self.lon0, self.h0
        )
        best = None
        for lane_id, nodes, width, group in self.lanes:
            along = 0.0
            for (x0, y0), (x1, y1) in itertools.pairwise(nodes):
                dx, dy = x1 - x0, y1 - y0
                len2 = dx * dx + dy * dy
                if len2 == 0.0:
                    continue
                t = min(1.0, max(0.0, ((e - x0) * dx + (n - y0) * dy) / len2))
                d = math.hypot(e - x0 - t * dx, n - y0 - t * dy)
                seg_len = math.sqrt(len2)
                travel = math.degrees(math.atan2(-dx, -dy)) % 360.0  # towards node 0
                err = (
                    0.0 if fix.heading_deg is None else (fix.heading_deg - travel + 180.0) % 360.0
                ) - 180.0
                if d <= width / 2.0 and abs(err) <= 45.0 and (best is None or d < best[0]):
                    best = (d, lane_id, group, along + t * seg_len)
                along += seg_len
        if best is None or best[2] is None:
            return (False, None)
        ist = spat.spat.intersections[0]
        timing = movement_timing(
            ist,
            best[2],
            at_unix_s=fix.time_unix_s,
            receive_unix_s=spat.receive_unix_s,
            edition=DEFAULT_EDITION,
        )
        if timing is None or timing.remaining_min_s is None:
            return (False, None)
        warning = rlvw_warning(timing.color, best[3], fix.speed_mps, timing.remaining_min_s, 0.0)
        advice = glosa_advice(
            timing.color,
            best[3],
            fix.speed_mps,
            speed_limit_mps=self.limit,
            min_end_s=timing.remaining_min_s,
            max_end_s=timing.remaining_max_s,
        )
        return (warning, advice)


def _naive_times(a: scenes.Approach) -> list[int]:
    naive = _Naive(a)
    clock = time.perf_counter_ns
    times = []
    for fix, spat in zip(a.fixes, a.spats, strict=True):
        t0 = clock()
        naive.update(fix, spat)
        times.append(clock() - t0)
    return times


def _budget(a: scenes.Approach, rounds: int) -> list[Row]:
    """The parts of one evaluate, each timed alone on the values the chain passes it
    (private entry points: this is a profile, not API)."""

    from glosa_core import app as app_mod
    from glosa_core.geometry import LaneFilter
    from glosa_core.glosa import _advice
    from glosa_core.lanematch import _FixMatch, _match_lane_core
    from glosa_core.timing import TimingMemory, _movement_timing, _movement_timing_core

    config = AppConfig()
    c = a.compiled
    frame = c.frame
    prepared = a.prepared[0]
    rows: list[Row] = []
    state = AppState()
    evs = []
    states = []
    for fix, maps, spat in zip(a.fixes, a.maps, a.spats, strict=True):
        ev, state = evaluate(fix, maps, (spat,), state, config)
        evs.append(ev)
        states.append(state)
    fixes = a.fixes
    ens = [frame._east_north_fast(f.lat_deg, f.lon_deg) for f in fixes]
    found = [app_mod._find_spat(prepared.key, (s,)) for s in a.spats]
    timings = []
    for f, fd in zip(fixes, found, strict=True):
        assert fd is not None
        ist, recv, msg_t, received = fd
        timings.append(
            (ist, 4, float(f.time_unix_s), recv, app_mod._timing_message_time(ist, received, msg_t))
        )
    mts = [_movement_timing(*t, DEFAULT_EDITION, 60.0) for t in timings]
    ok = [(f, m) for f, m, e in zip(fixes, mts, evs, strict=True) if m and e.reason.value == "ok"]
    rows.append(
        _per_call(
            "  geodetic to ENU (closed form, no checks)",
            [lambda f=f: frame._east_north_fast(f.lat_deg, f.lon_deg) for f in fixes],
            rounds,
        )
    )
    rows.append(
        _per_call(
            "  match_lane (builds a LaneMatch)",
            [
                lambda f=f, p=p: match_lane(c, p[0], p[1], f.heading_deg)
                for f, p in zip(fixes, ens, strict=True)
            ],
            rounds,
        )
    )
    rows.append(
        _per_call(
            "  match core + _FixMatch (what evaluate runs)",
            [
                lambda f=f, p=p: _FixMatch(
                    c,
                    _match_lane_core(
                        c, p[0], p[1], f.heading_deg, LaneFilter.INGRESS, 45.0, 1.0, 0.1
                    ),
                    p[0],
                    p[1],
                )
                for f, p in zip(fixes, ens, strict=True)
            ],
            rounds,
        )
    )
    rows.append(
        _per_call(
            "  newest SPaT and its message time",
            [lambda s=s: app_mod._find_spat(prepared.key, (s,)) for s in a.spats],
            rounds,
        )
    )
    rows.append(
        _per_call(
            "  movement timing (builds a MovementTiming)",
            [lambda t=t: _movement_timing(*t, DEFAULT_EDITION, 60.0) for t in timings],
            rounds,
        )
    )
    rows.append(
        _per_call(
            "  timing core, a _Timing (what evaluate runs)",
            [lambda t=t: _movement_timing_core(*t, DEFAULT_EDITION, 60.0) for t in timings],
            rounds,
        )
    )
    rows.append(
        _per_call(
            "  GLOSA decision table (builds a SpeedAdvice)",
            [
                lambda f=f, m=m: _advice(
                    m.color,
                    50.0,
                    float(f.speed_mps),
                    13.89,
                    m.remaining_min_s,
                    m.remaining_max_s,
                    None,
                    None,
                    None,
                    0.0,
                    None,
                    None,
                    config.glosa,
                )
                for f, m in ok
            ],
            rounds,
        )
    )
    ev0, st0, tm0 = evs[-1], states[-1], states[-1].timing_memory
    assert tm0 is not None
    fields_ev = ev0._asdict()
    fields_st = st0._asdict()
    fields_tm = tm0._asdict()
    rows.append(
        _per_call(
            f"  construct the Evaluation ({len(fields_ev)} fields)",
            [lambda: Evaluation(**fields_ev)] * 500,
            rounds,
        )
    )
    rows.append(
        _per_call(
            f"  construct the next AppState ({len(fields_st)} fields)",
            [lambda: AppState(**fields_st)] * 500,
            rounds,
        )
    )
    rows.append(
        _per_call(
            "  construct a TimingMemory (4 fields)",
            [lambda: TimingMemory(**fields_tm)] * 500,
            rounds,
        )
    )
    return rows


def _full_update(a: scenes.Approach, rounds: int) -> tuple[Row, Row, float, Counter[str]]:
    """evaluate and the naive update, interleaved round by round."""
    config = AppConfig()
    ours: list[int] = []
    naive: list[int] = []
    reasons: Counter[str] = Counter()
    _chain(a, config)  # warm-up
    for _ in range(rounds):
        t, reasons = _chain(a, config)
        ours += t
        naive += _naive_times(a)
    ours.sort()
    naive.sort()
    r_ours = (f"evaluate, {a.name}", _pct(ours, 0.5), _pct(ours, 0.9))
    r_naive = (f"naive update, {a.name}", _pct(naive, 0.5), _pct(naive, 0.9))
    return r_ours, r_naive, r_naive[1] / r_ours[1], reasons


# ---------------------------------------------------------------------------------------
# Stages
# ---------------------------------------------------------------------------------------


def _stages(a: scenes.Approach, n: int, rounds: int) -> list[Row]:
    rng = np.random.default_rng(scenes.SEED + 1)
    c = a.compiled
    frame = c.frame
    ed = DEFAULT_EDITION
    marks = rng.integers(0, 36000, n).tolist()
    nows = rng.uniform(0.0, 3600.0, n).tolist()
    lats, lons = a.lat_deg[:n].tolist(), a.lon_deg[:n].tolist()
    es, ns, hs = a.east_m[:n].tolist(), a.north_m[:n].tolist(), a.heading_deg[:n].tolist()
    colors = [SignalColor.GREEN, SignalColor.YELLOW, SignalColor.RED]
    cols = [colors[int(k)] for k in rng.integers(0, 3, n)]
    dist = rng.uniform(1.0, 200.0, n).tolist()
    speed = rng.uniform(0.0, 20.0, n).tolist()
    rem = rng.uniform(0.0, 40.0, n).tolist()
    ists = [s.spat.intersections[0] for s in a.spats[:n]]
    recv = [s.receive_unix_s for s in a.spats[:n]]
    fixes = a.fixes[:n]
    group = 4 if a.name.startswith("12110") else 2

    def noop() -> None:
        return None

    rows = [
        _per_call("(timer and call overhead)", [noop] * n, rounds),
        _per_call(
            "time mark: seconds_until",
            [
                lambda m=m, t=t: seconds_until(m, t, edition=ed)
                for m, t in zip(marks, nows, strict=True)
            ],
            rounds,
        ),
        _per_call(
            "time mark: message_time_unix",
            [
                lambda i=i, r=r: message_time_unix(
                    moy=i.moy, timestamp_ms=i.timestamp_ms, receive_unix_s=r
                )
                for i, r in zip(ists, recv, strict=True)
            ],
            rounds,
        ),
        _per_call(
            "timing: movement_timing (3 events)",
            [
                lambda i=i, r=r, f=f: movement_timing(
                    i, group, at_unix_s=f.time_unix_s, receive_unix_s=r, edition=ed
                )
                for i, r, f in zip(ists, recv, fixes, strict=True)
            ],
            rounds,
        ),
        _per_call(
            "ENU: to_enu (PROJ)",
            [lambda la=la, lo=lo: frame.to_enu(la, lo) for la, lo in zip(lats, lons, strict=True)],
            rounds,
        ),
        _per_call(
            "ENU: to_enu_fast (closed form)",
            [
                lambda la=la, lo=lo: frame.to_enu_fast(la, lo)
                for la, lo in zip(lats, lons, strict=True)
            ],
            rounds,
        ),
        _per_call(
            "ENU: pymap3d.geodetic2enu (naive)",
            [
                lambda la=la, lo=lo: pymap3d.geodetic2enu(
                    la, lo, 0.0, frame.lat_deg, frame.lon_deg, 0.0
                )
                for la, lo in zip(lats, lons, strict=True)
            ],
            rounds,
        ),
        _per_call(
            "match: closest node (paper)",
            [
                lambda e=e, nn=nn: match_lane_closest_node(c, e, nn)
                for e, nn in zip(es, ns, strict=True)
            ],
            rounds,
        ),
        _per_call(
            "match: robust (match_lane)",
            [
                lambda e=e, nn=nn, h=h: match_lane(c, e, nn, h)
                for e, nn, h in zip(es, ns, hs, strict=True)
            ],
            rounds,
        ),
        _per_call(
            "match: naive scan of every node",
            [lambda e=e, nn=nn: _scan_nodes(c, e, nn) for e, nn in zip(es, ns, strict=True)],
            rounds,
        ),
        _per_call(
            "RLVW: rlvw_warning",
            [
                lambda k=k, d=d, v=v, t=t: rlvw_warning(k, d, v, t, 3.0)
                for k, d, v, t in zip(cols, dist, speed, rem, strict=True)
            ],
            rounds,
        ),
        _per_call(
            "GLOSA: glosa_advice",
            [
                lambda k=k, d=d, v=v, t=t: glosa_advice(
                    k, d, v, speed_limit_mps=13.9, min_end_s=t, max_end_s=t + 5.0
                )
                for k, d, v, t in zip(cols, dist, speed, rem, strict=True)
            ],
            rounds,
        ),
    ]
    return rows


def _scan_nodes(c: glosa_core.CompiledIntersection, e: float, n: float) -> int:
    # The paper's matcher without an index: every node of every lane.
    best, best_d2 = -1, math.inf
    for i, (x, y) in enumerate(zip(c.node_x_m[:-1], c.node_y_m[:-1], strict=True)):
        d2 = (e - x) ** 2 + (n - y) ** 2
        if d2 < best_d2:
            best, best_d2 = i, d2
    return c.node_lane[best]


# ---------------------------------------------------------------------------------------
# Batch
# ---------------------------------------------------------------------------------------


def _batch_inputs(
    a: scenes.Approach, n: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``n`` fixes: the approach's positions tiled, with seeded jitter (lat/lon and ENU)."""
    rng = np.random.default_rng(scenes.SEED + 2)
    reps = -(-n // a.east_m.size)
    e = np.tile(a.east_m, reps)[:n] + rng.normal(0.0, 0.3, n)
    nn = np.tile(a.north_m, reps)[:n] + rng.normal(0.0, 0.3, n)
    h = np.tile(a.heading_deg, reps)[:n]
    v = np.tile(a.speed_mps, reps)[:n]
    geo = a.compiled.frame.from_enu_array(e, nn)
    return geo.lat_deg, geo.lon_deg, e, nn, h, v


def _signals(a: scenes.Approach) -> dict[int, GroupSignal]:
    """The approach's first SPaT as a snapshot per signal group (window: next green)."""
    ist = a.spats[0].spat.intersections[0]
    out = {}
    for ms in ist.states:
        t = movement_timing(
            ist,
            ms.signal_group,
            at_unix_s=a.fixes[0].time_unix_s,
            receive_unix_s=a.spats[0].receive_unix_s,
            edition=DEFAULT_EDITION,
        )
        assert t is not None
        green = signal_color(t.state) is SignalColor.GREEN
        start = 0.0 if green else t.time_to_green_s
        end = t.remaining_min_s if green else math.inf
        out[ms.signal_group] = GroupSignal(
            phase_state=MovementPhaseState(t.state),
            remaining_s=t.remaining_min_s,
            window_start_s=start,
            window_end_s=end if start is not None else None,
        )
    return out


def _throughput(call: Callable[[], object], n: int, repeats: int) -> float:
    call()
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        call()
        times.append(time.perf_counter() - t0)
    return n / statistics.median(times)


def _batch(
    a: scenes.Approach, sizes: Sequence[int]
) -> tuple[list[tuple[int, float, float, float]], float]:
    signals = _signals(a)
    limit = a.prepared[0].geometry.vehicle_max_speed_mps() or 13.89
    c = a.compiled
    rows = []
    peak_mb = math.nan
    for n in sizes:
        lat, lon, e, nn, h, v = _batch_inputs(a, n)
        repeats = 5 if n <= 100_000 else 3

        def from_geo(
            lat: np.ndarray = lat, lon: np.ndarray = lon, h: np.ndarray = h, v: np.ndarray = v
        ) -> object:
            return approach_geodetic_array(
                c, lat, lon, h, v, signals=signals, speed_limit_mps=limit
            )

        def from_enu(
            e: np.ndarray = e, nn: np.ndarray = nn, h: np.ndarray = h, v: np.ndarray = v
        ) -> object:
            return approach_array(c, e, nn, h, v, signals=signals, speed_limit_mps=limit)

        def enu_only(lat: np.ndarray = lat, lon: np.ndarray = lon) -> object:
            return c.frame.to_enu_fast_array(lat, lon)

        rows.append(
            (
                n,
                _throughput(from_geo, n, repeats),
                _throughput(from_enu, n, repeats),
                _throughput(enu_only, n, repeats),
            )
        )
        if n == max(sizes):
            tracemalloc.start()
            from_geo()
            peak_mb = tracemalloc.get_traced_memory()[1] / 1e6
            tracemalloc.stop()
            inputs_mb = sum(x.nbytes for x in (lat, lon, h, v)) / 1e6
            peak_mb = peak_mb  # the inputs are allocated before tracing starts
            del inputs_mb
    return rows, peak_mb


# ---------------------------------------------------------------------------------------
# Report
# ---------------------------------------------------------------------------------------


def _cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def _reference_loop_us() -> float:
    """The machine's speed at plain Python: best of 5 of ``sum(range(1000))``, µs. Figures
    from machines that differ in it differ by about the same factor (the pure build's)."""
    import timeit

    timer = timeit.Timer("sum(range(1000))")
    loops, _ = timer.autorange()
    return min(timer.repeat(5, loops)) / loops * 1e6


def _table(rows: Sequence[Row]) -> None:
    print(f"| {'stage (one call)':<46} | {'median us':>9} | {'p90 us':>9} |")
    print(f"|{'-' * 48}|{'-' * 11}|{'-' * 11}|")
    for name, med, p90 in rows:
        print(f"| {name:<46} | {med:>9.2f} | {p90:>9.2f} |")


def _growth(a: scenes.Approach, quick: bool, no_families: bool) -> None:
    """The cost-growth sections: prepare_map per MAP family, evaluate per MAPs held."""
    print("\n## prepare_map: 12110 and the worst-case MAP families (tests/_map_families.py)")
    rows = scaling.prepare_rows(3 if quick else 9, families=not no_families)
    print(f"| {'MAP':<36} | {'segments':>8} | {'median ms':>9} | {'x 12110':>7} | "
          f"{'peak MB':>7} | {'index entries':>13} |")  # fmt: skip
    print(f"|{'-' * 38}|{'-' * 10}|{'-' * 11}|{'-' * 9}|{'-' * 9}|{'-' * 15}|")
    for name, segs, ms, peak, ratio, entries in rows:
        print(f"| {name:<36} | {segs:>8} | {ms:>9.2f} | {ratio:>7.2f} | {peak:>7.1f} | "
              f"{entries:>13} |")  # fmt: skip
    counts = (1, 10, 100) if quick else (1, 10, 100, 1000)
    print("\n## evaluate against the MAPs held (12110 + far copies of the example MAP)")
    print(f"| {'MAPs held':>9} | {'no SPaT, us':>11} | {'x 1 MAP':>7} | "
          f"{'12110 SPaT, us':>14} | {'x 1 MAP':>7} |")  # fmt: skip
    print(f"|{'-' * 11}|{'-' * 13}|{'-' * 9}|{'-' * 16}|{'-' * 9}|")
    rounds = 1 if quick else 3
    bare = scaling.evaluate_vs_maps(a, counts, rounds, with_spat=False)
    full = scaling.evaluate_vs_maps(a, counts, rounds, with_spat=True)
    for (count, us0, r0), (_, us1, r1) in zip(bare, full, strict=True):
        print(f"| {count:>9} | {us0:>11.2f} | {r0:>7.2f} | {us1:>14.2f} | {r1:>7.2f} |")


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="a fast run (seconds)")
    parser.add_argument(
        "--compare-compiled",
        metavar="PYTHON",
        help="instead: this build and the compiled one side by side (compare_builds.py)",
    )
    parser.add_argument(
        "--scaling-only", action="store_true", help="only the cost-growth sections (issue 14)"
    )
    parser.add_argument(
        "--no-families",
        action="store_true",
        help="prepare_map on 12110 only (for a build whose worst cases take minutes)",
    )
    args = parser.parse_args(argv)
    quick = bool(args.quick)
    if args.compare_compiled:
        import compare_builds

        return compare_builds.compare(sys.executable, args.compare_compiled, quick=quick, passes=3)
    n_fixes = 300 if quick else 3000
    rounds = 1 if quick else 5
    sizes = (1_000, 10_000) if quick else (1_000, 10_000, 100_000, 1_000_000)

    print("## Machine")
    print(f"- CPU: {_cpu_model()}, {os.cpu_count()} logical cores")
    print(
        f"- {platform.python_implementation()} {platform.python_version()} "
        f"on {platform.system()} {platform.machine()}"
    )
    print(
        f"- glosa_core {importlib.metadata.version('glosa-core')}, "
        f"numpy {np.__version__}, pyproj {pyproj.__version__} (PROJ {pyproj.proj_version_str}), "
        f"pymap3d {pymap3d.__version__ if hasattr(pymap3d, '__version__') else '?'}"
    )
    print(f"- reference loop sum(range(1000)): {_reference_loop_us():.1f} us (machine speed)")
    print(f"- mode: {'quick' if quick else 'full'}; seed {scenes.SEED}")
    a12110 = scenes.approach("12110 (28 lanes)", scenes.map_12110(), 2, n_fixes, scenes.SEED)
    _growth(a12110, quick, bool(args.no_families))
    if args.scaling_only:
        return 0
    aex = scenes.approach("example (6 lanes)", scenes.map_example(), 1, n_fixes, scenes.SEED)

    print("\n## Stages, 12110 intersection (per call)")
    _table(_stages(a12110, min(n_fixes, 1000), rounds))

    print("\n## Full update: one evaluate per 10 Hz fix, state carried (per call)")
    full_rows: list[Row] = []
    notes = []
    for a in (a12110, aex):
        ours, naive, ratio, reasons = _full_update(a, rounds)
        full_rows += [ours, naive]
        mix = ", ".join(f"{k} {v}" for k, v in reasons.most_common())
        notes.append(f"- {a.name}: naive / evaluate = {ratio:.1f}x; outcomes per pass: {mix}")
    _table(full_rows)
    print("\n".join(notes))

    print("\n## Where one evaluate's time goes, 12110 (its parts, each timed alone)")
    _table(_budget(a12110, rounds))

    print("\n## Batch pipeline, 12110 (fixes per second; median of repeats)")
    rows, peak = _batch(a12110, sizes)
    print(f"| {'N':>9} | {'from lat/lon':>14} | {'from ENU':>14} | {'to_enu_fast_array':>18} |")
    print(f"|{'-' * 11}|{'-' * 16}|{'-' * 16}|{'-' * 20}|")
    for n, geo, enu, only in rows:
        print(f"| {n:>9,} | {geo / 1e6:>12.2f} M | {enu / 1e6:>12.2f} M | {only / 1e6:>16.2f} M |")
    scalar = 1e6 / full_rows[0][1]
    print(f"\nScalar evaluate on 12110 for comparison: {scalar / 1e3:.0f} k fixes/s (1 / median).")
    print(
        f"Peak memory (tracemalloc) of one from-lat/lon batch of N = {max(sizes):,}: {peak:.0f} MB"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
