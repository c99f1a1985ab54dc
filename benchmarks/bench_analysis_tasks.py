"""``glosa-core analyze``'s tasks against the serial replay, CPU seconds, in one process.

Usage::

    python benchmarks/bench_analysis_tasks.py CORPUS [--buckets 2] [--rounds 3]
    python benchmarks/bench_analysis_tasks.py CORPUS --parts     # where a bucket's time goes

``CORPUS`` is a folder written by ``glosa-core analyze-corpus`` (its ``manifest.json``
lists the files). Each round times, one after the other in this process (so under the
same load), the serial replay (``replay_records`` to Parquet, as ``replay --log --format
parquet``) and the analysis's tasks (``split_file`` for every file, ``plan_buckets``,
``replay_bucket`` for every bucket), and prints the CPU seconds (``time.process_time``)
and the ratio of their speeds per CPU second (analysis / serial: 1.0 is the speed of the
scalar replay). No Dask: this is the work a worker does, without the worker. ``--parts``
times the pieces instead: reading the logs, the splits, reading the spills back, and one
bucket. Nothing is asserted: these are figures; quote the load average printed.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import time
from collections.abc import Callable
from pathlib import Path
from typing import TypeVar

from glosa_core.analysis import partition as P  # noqa: N812
from glosa_core.app import AppConfig
from glosa_core.logs import LogReader
from glosa_core.replay_log import LogReplaySummary, in_time_order, replay_records, write_parquet

T = TypeVar("T")


def _serial(logs: list[str], out: Path) -> int:
    reader = LogReader()
    summary = LogReplaySummary(counts=reader.counts)
    rows = replay_records(
        in_time_order([reader.read(p) for p in logs]), config=AppConfig(), summary=summary
    )
    return write_parquet(rows, str(out / "serial.parquet"))


def _options(out: Path, buckets: int) -> P.ReplayOptions:
    shutil.rmtree(out / "_work", ignore_errors=True)
    (out / "_work").mkdir(parents=True)
    (out / "fixes").mkdir(exist_ok=True)
    return P.ReplayOptions(
        work_dir=str(out / "_work"),
        fixes_dir=str(out / "fixes"),
        buckets=buckets,
        config=AppConfig(),
    )


def _analysis(logs: list[str], out: Path, buckets: int) -> tuple[int, float, list[float]]:
    options = _options(out, buckets)
    t = time.process_time()
    splits = [P.split_file(i, p, options) for i, p in enumerate(logs)]
    split_cpu = time.process_time() - t
    spills = [s.spills for s in splits]
    bucket_cpu = []
    rows = 0
    for plan in P.plan_buckets(splits, buckets):
        t = time.process_time()
        rows += P.replay_bucket(plan, spills, options).rows
        bucket_cpu.append(time.process_time() - t)
    return rows, split_cpu, bucket_cpu


def _timed(name: str, f: Callable[[], T]) -> T:
    t = time.process_time()
    value = f()
    print(f"{name}: {time.process_time() - t:.2f} CPU s", flush=True)
    return value


def _parts(logs: list[str], out: Path) -> None:
    _timed(
        "read the logs (in_time_order)",
        lambda: sum(1 for _ in in_time_order([LogReader().read(p) for p in logs])),
    )
    options = _options(out, 1)
    splits = _timed(
        "split every file", lambda: [P.split_file(i, p, options) for i, p in enumerate(logs)]
    )
    spills = [s.spills for s in splits]
    _timed(
        "read the MAP spills back",
        lambda: sum(1 for s in spills for _ in P._read_spill(s.map_path)),
    )
    _timed(
        "read the SPaT spills back",
        lambda: sum(1 for s in spills for p in s.spat_paths.values() for _ in P._read_spill(p)),
    )
    _timed(
        "read the BSM spills back",
        lambda: sum(1 for s in spills for _ in P._read_spill(s.bsm_path)),
    )
    (plan,) = P.plan_buckets(splits, 1)
    _timed("one bucket (all vehicles)", lambda: P.replay_bucket(plan, spills, options))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("corpus")
    parser.add_argument("--buckets", type=int, default=2)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--out", default="/tmp/glosa-bench-tasks")
    parser.add_argument("--parts", action="store_true")
    args = parser.parse_args()
    folder = Path(args.corpus)
    logs = [str(folder / f) for f in json.loads((folder / "manifest.json").read_text())["files"]]
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    print(f"corpus {folder}; load average {os.getloadavg()}", flush=True)
    if args.parts:
        _parts(logs, out)
        print(f"load average {os.getloadavg()}")
        return
    for r in range(args.rounds):
        t = time.process_time()
        fixes = _serial(logs, out)
        serial_cpu = time.process_time() - t
        rows, split_cpu, bucket_cpu = _analysis(logs, out, args.buckets)
        total = split_cpu + sum(bucket_cpu)
        print(
            f"round {r}: serial {fixes} fixes {serial_cpu:.1f} CPU s ({fixes / serial_cpu:.0f}/s);"
            f" analysis {rows} rows: split {split_cpu:.1f}, buckets"
            f" {[round(b, 1) for b in bucket_cpu]}, total {total:.1f} CPU s ({rows / total:.0f}/s);"
            f" speed analysis / serial {serial_cpu / total:.3f}; load {os.getloadavg()[0]:.1f}",
            flush=True,
        )
    shutil.rmtree(out, ignore_errors=True)


if __name__ == "__main__":
    main()
