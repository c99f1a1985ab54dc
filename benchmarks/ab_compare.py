"""Before/after in one process: this tree's glosa_core against another checkout's.

Usage::

    mkdir /tmp/glosa-before && git archive <commit> src | tar -x -C /tmp/glosa-before
    python benchmarks/ab_compare.py /tmp/glosa-before/src

The other tree's ``glosa_core`` is copied to a temporary folder as ``glosa_core_before``
(imports rewritten) and imported beside this one; each figure alternates the two call by
call (a garbage collection before each call), so a busy machine slows both alike.
Printed: ``prepare_map`` on 12110 (median ms), ``evaluate`` along the full-update scene
of ``run.py`` (12110, 3000 fixes, state carried; the median per call of each pass, then
the median over passes), ``match_lane_array`` and ``approach_geodetic_array`` (fixes per
second, best of repeats) at N = 1e3 and 1e5 on the benchmark's 12110 fixes, and the
scalar matchers (us per call). ``--evaluate-only`` prints the first two figures only.
Nothing is asserted.
"""

from __future__ import annotations

import gc
import importlib
import re
import shutil
import statistics
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from types import ModuleType

sys.path.insert(0, str(Path(__file__).resolve().parent))

import _scenes as scenes
import glosa_core.app
import glosa_core.batch
import glosa_core.lanematch
import glosa_core.readers
import run


def _load_before(src: Path) -> dict[str, ModuleType]:
    """The other tree's modules, and ``_scenes`` built on them (key ``"_scenes"``)."""
    tmp = Path(tempfile.mkdtemp(prefix="glosa_ab_"))
    dest = tmp / "glosa_core_before"
    shutil.copytree(src / "glosa_core", dest)
    for path in dest.rglob("*.py"):
        text = path.read_text()
        path.write_text(re.sub(r"\bglosa_core\b", "glosa_core_before", text))
    scenes_src = Path(__file__).resolve().parent / "_scenes.py"
    (tmp / "_scenes_before.py").write_text(
        re.sub(r"\bglosa_core\b", "glosa_core_before", scenes_src.read_text())
    )
    sys.path.insert(0, str(tmp))
    names = ("app", "batch", "lanematch", "readers", "signal")
    out = {n: importlib.import_module(f"glosa_core_before.{n}") for n in names}
    out["_scenes"] = importlib.import_module("_scenes_before")
    return out


def _evaluate_pass(app: ModuleType, a: scenes.Approach) -> float:
    """One pass of evaluate along the approach, state carried: the median per call, us."""
    clock = time.perf_counter_ns
    config = app.AppConfig()
    state = app.AppState()
    times = []
    for fix, maps, spat in zip(a.fixes, a.maps, a.spats, strict=True):
        held = (spat,)
        t0 = clock()
        _, state = app.evaluate(fix, maps, held, state, config)
        times.append(clock() - t0)
    return statistics.median(times) / 1e3


def _evaluate_row(before: dict[str, ModuleType], passes: int) -> None:
    old = before["_scenes"]
    a = scenes.approach("12110", scenes.map_12110(), 2, 3000, scenes.SEED)
    b = old.approach("12110", old.map_12110(), 2, 3000, old.SEED)
    after_us: list[float] = []
    before_us: list[float] = []
    for _ in range(passes + 1):  # the first pass of each warms up
        gc.collect()
        after_us.append(_evaluate_pass(glosa_core.app, a))
        gc.collect()
        before_us.append(_evaluate_pass(before["app"], b))
    us_b = statistics.median(before_us[1:])
    us_a = statistics.median(after_us[1:])
    print(f"evaluate 12110 (median per call, {passes} alternating passes): before {us_b:.2f} us, "
          f"after {us_a:.2f} us, {us_b / us_a:.2f}x")  # fmt: skip


def _alternate(calls: dict[str, Callable[[], object]], repeats: int) -> dict[str, list[float]]:
    times: dict[str, list[float]] = {k: [] for k in calls}
    for c in calls.values():
        c()  # warm-up
    for _ in range(repeats):
        for k, c in calls.items():
            gc.collect()  # neither pays for collecting the other's garbage
            t0 = time.perf_counter()
            c()
            times[k].append(time.perf_counter() - t0)
    return times


def _batch_row(
    a: scenes.Approach,
    n: int,
    c_after: object,
    c_before: object,
    before: dict[str, ModuleType],
    signals: dict[int, object],
    signals_before: dict[int, object],
) -> None:
    lat, lon, e, nn, h, v = run._batch_inputs(a, n)
    t = _alternate(
        {
            "match after": lambda: glosa_core.lanematch.match_lane_array(c_after, e, nn, h),
            "match before": lambda: before["lanematch"].match_lane_array(c_before, e, nn, h),
            "geo after": lambda: glosa_core.batch.approach_geodetic_array(
                c_after, lat, lon, h, v, signals=signals, speed_limit_mps=13.89
            ),
            "geo before": lambda: before["batch"].approach_geodetic_array(
                c_before, lat, lon, h, v, signals=signals_before, speed_limit_mps=13.89
            ),
        },
        9 if n <= 1000 else 5,
    )
    rate = {k: n / min(x) / 1e6 for k, x in t.items()}
    print(f"N = {n:,}: match_lane_array before {rate['match before']:.2f} M/s, after "
          f"{rate['match after']:.2f} M/s; approach_geodetic_array before "
          f"{rate['geo before']:.2f} M/s, after {rate['geo after']:.2f} M/s")  # fmt: skip


def main(argv: list[str]) -> int:
    evaluate_only = "--evaluate-only" in argv
    argv = [x for x in argv if x != "--evaluate-only"]
    if len(argv) != 1:
        raise SystemExit(__doc__)
    before = _load_before(Path(argv[0]))
    text = (scenes.samples_dir() / scenes.SAMPLE_12110).read_text()
    msg_after = glosa_core.readers.read_map(text)
    msg_before = before["readers"].read_map(text)
    t = _alternate(
        {
            "after": lambda: glosa_core.app.prepare_map(msg_after, receive_unix_s=0.0),
            "before": lambda: before["app"].prepare_map(msg_before, receive_unix_s=0.0),
        },
        21,
    )
    ms = {k: statistics.median(v) * 1e3 for k, v in t.items()}
    print(f"prepare_map 12110: before {ms['before']:.2f} ms, after {ms['after']:.2f} ms, "
          f"{ms['before'] / ms['after']:.2f}x")  # fmt: skip
    _evaluate_row(before, 7)
    if evaluate_only:
        return 0
    a = scenes.approach("12110", scenes.map_12110(), 2, 300, scenes.SEED)
    c_after = glosa_core.app.prepare_map(msg_after, receive_unix_s=0.0)[0].compiled
    c_before = before["app"].prepare_map(msg_before, receive_unix_s=0.0)[0].compiled
    signals = run._signals(a)
    signals_before = {
        g: before["batch"].GroupSignal(
            phase_state=before["signal"].MovementPhaseState(s.phase_state.value),
            remaining_s=s.remaining_s,
            window_start_s=s.window_start_s,
            window_end_s=s.window_end_s,
        )
        for g, s in signals.items()
    }
    for n in (1_000, 100_000):
        _batch_row(a, n, c_after, c_before, before, signals, signals_before)
    pts = list(zip(a.east_m.tolist(), a.north_m.tolist(), a.heading_deg.tolist(), strict=True))

    def scalar(mod: ModuleType, c: object, closest: bool) -> Callable[[], object]:
        if closest:
            return lambda: [mod.match_lane_closest_node(c, x, y) for x, y, _ in pts]
        return lambda: [mod.match_lane(c, x, y, hh) for x, y, hh in pts]

    for closest in (False, True):
        t = _alternate(
            {
                "after": scalar(glosa_core.lanematch, c_after, closest),
                "before": scalar(before["lanematch"], c_before, closest),
            },
            9,
        )
        us = {k: min(x) / len(pts) * 1e6 for k, x in t.items()}
        name = "match_lane_closest_node" if closest else "match_lane"
        print(f"{name}: before {us['before']:.2f} us, after {us['after']:.2f} us per call")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
