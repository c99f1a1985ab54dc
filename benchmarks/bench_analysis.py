"""``glosa-core analyze`` at scale: fixes per second per worker, 1 -> 2 worker scaling, end
to end, peak memory per worker, against the serial (scalar) ``replay --log``.

Usage::

    python benchmarks/bench_analysis.py                       # ~3e5 fixes, 1 and 2 workers
    python benchmarks/bench_analysis.py --vehicles 60000 --duration-s 3600 --skip-serial
                                                              # about 1e7 fixes

A seeded corpus (:mod:`glosa_core.analysis.corpus`) is written to ``--corpus``; a folder
that already holds a corpus is used as it is, with its own parameters (printed), and
never deleted. Then, each timed once, in this order: the serial replay (one
process: ``replay_records`` to Parquet, as ``replay --log --format parquet``), and the
analysis on a LocalCluster of 1, 2, ... worker processes (cluster started before the
clock). Wall time is the figure asked for; on a shared machine the CPU seconds of each
worker (``time.process_time`` in the worker, before and after) and the load average are
printed beside it. Peak memory per worker is the worker process's peak RSS
(``VmHWM``), its Dask runtime included, printed for each worker before and after the
analysis. The fix tables are compared (sorted by
vehicle and time) with the serial replay's. Nothing is asserted: these are figures.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import platform
import resource
import shutil
import sys
import time
from pathlib import Path
from typing import Any

from bench_serial_replay import serial_replay
from glosa_core.analysis.cli import BUCKETS_PER_WORKER, analyze, local_cluster
from glosa_core.analysis.corpus import CorpusParams, write_corpus

SORT = [("vehicle_id", "ascending"), ("time_unix_s", "ascending"), ("line", "ascending")]


def _peak_rss_kib() -> int:
    """The calling process's peak RSS, KiB: ``VmHWM`` of ``/proc/self/status`` where there
    is one (Linux). Not ``ru_maxrss``: on Linux that survives ``exec``, so a worker
    spawned by a process that was large at the time (this benchmark after the serial
    replay) reports the parent's size (figures before 2026-12-23's second round did)."""
    try:
        with open("/proc/self/status", encoding="ascii") as status:
            for line in status:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1])
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss


def _worker_probe() -> tuple[float, int]:
    """(CPU seconds so far, peak RSS KiB) of the calling process."""
    return time.process_time(), _peak_rss_kib()


def _mb(kib: int) -> str:
    return f"{kib / 1024:.0f}"


def _corpus(folder: Path, params: CorpusParams) -> list[str]:
    # A folder that holds a corpus is used as it is, whatever its parameters (never
    # deleted: corpora of 1e7 fixes take long to write); otherwise one is written there.
    manifest = folder / "manifest.json"
    wanted = json.loads(json.dumps(dataclasses.asdict(params)))
    if manifest.exists():
        found = json.loads(manifest.read_text())["params"]
        note = "" if found == wanted else " (its own parameters, not the command line's)"
        print(f"corpus: reused {folder}{note}: {found}")
    elif folder.exists() and any(folder.iterdir()):
        raise SystemExit(f"{folder} is not empty and holds no corpus manifest: not written")
    else:
        t = time.perf_counter()
        written = write_corpus(folder, params)
        print(
            f"corpus: wrote {written.bsms} BSM, {written.spats} SPaT, {written.maps} MAP"
            f" in {time.perf_counter() - t:.1f} s"
        )
    files = json.loads(manifest.read_text())["files"]
    return [str(folder / f) for f in files]


def _table(paths: list[str]) -> Any:
    import pyarrow as pa
    import pyarrow.parquet as pq

    return pa.concat_tables([pq.read_table(p) for p in paths]).sort_by(SORT)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--vehicles", type=int, default=1800)
    parser.add_argument("--intersections", type=int, default=8)
    parser.add_argument("--files", type=int, default=4)
    parser.add_argument("--duration-s", type=float, default=600.0)
    parser.add_argument("--workers", default="1,2", help="comma-separated worker counts")
    parser.add_argument("--corpus", default="/tmp/glosa-bench-corpus")
    parser.add_argument("--out", default="/tmp/glosa-bench-out")
    parser.add_argument("--buckets-per-worker", type=int, default=BUCKETS_PER_WORKER)
    parser.add_argument("--skip-serial", action="store_true")
    parser.add_argument("--no-compare", action="store_true", help="skip the table comparison")
    parser.add_argument(
        "--in-process",
        action="store_true",
        help="also run the analysis in this process without Dask (one bucket), after the serial",
    )
    args = parser.parse_args()

    from distributed import Client

    params = CorpusParams(
        vehicles=args.vehicles,
        intersections=args.intersections,
        files=args.files,
        duration_s=args.duration_s,
        seed=0,
    )
    logs = _corpus(Path(args.corpus), params)
    size_mb = sum(os.path.getsize(p) for p in logs) / 1e6
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {sys.version.split()[0]}")
    print(f"corpus: {len(logs)} files, {size_mb:.0f} MB; load average {os.getloadavg()}")
    out = Path(args.out)
    shutil.rmtree(out, ignore_errors=True)
    out.mkdir(parents=True)

    rows: list[tuple[str, float, float, float, int | None, str]] = []
    serial_table = None
    fixes = 0
    if not args.skip_serial:
        t, c = time.perf_counter(), time.process_time()
        fixes = serial_replay(logs, str(out / "serial.parquet"))
        wall, cpu = time.perf_counter() - t, time.process_time() - c
        peak = _peak_rss_kib()
        rows.append(("serial replay", wall, cpu, cpu, peak, "-"))
        if not args.no_compare:
            serial_table = _table([str(out / "serial.parquet")])
        print(f"serial: {fixes} fixes in {wall:.1f} s (CPU {cpu:.1f} s)", flush=True)

    if args.in_process:
        c = time.process_time()
        t = time.perf_counter()
        result = analyze(logs, out / "in-process", buckets=1)
        wall, cpu = time.perf_counter() - t, time.process_time() - c
        # No peak of its own: this process's peak includes the serial replay's.
        rows.append(("analyze in this process, 1 bucket", wall, cpu, cpu, None, "-"))
        fixes = result.rows
        print(f"in this process: {fixes} fixes in {wall:.1f} s (CPU {cpu:.1f} s)", flush=True)

    first_table = None
    for n in [int(w) for w in args.workers.split(",") if w]:
        with (
            local_cluster(n) as cluster,  # analyze's own: Dask's profiler off
            Client(cluster) as client,
        ):
            client.wait_for_workers(n)
            before = client.run(_worker_probe)
            load = os.getloadavg()[0]
            t = time.perf_counter()
            result = analyze(
                logs, out / f"w{n}", buckets=args.buckets_per_worker * n, client=client
            )
            wall = time.perf_counter() - t
            after = client.run(_worker_probe)
        cpu = sum(after[w][0] - before[w][0] for w in after)
        busiest = max(after[w][0] - before[w][0] for w in after)
        peak = max(after[w][1] for w in after)
        # Each worker's peak RSS before the analysis (the idle Dask worker) and after it.
        print(
            "  peak RSS MB per worker, idle -> after: "
            + ", ".join(f"{_mb(before[w][1])} -> {_mb(after[w][1])}" for w in sorted(after)),
            flush=True,
        )
        fixes = result.rows
        same = "-"
        if not args.no_compare:
            table = _table(list(result.parquet_paths))
            reference = serial_table if serial_table is not None else first_table
            same = "yes" if reference is None or table.equals(reference) else "NO"
            first_table = table if first_table is None else first_table
        rows.append((f"analyze, {n} worker(s), load {load:.1f}", wall, cpu, busiest, peak, same))
        print(f"{n} worker(s): {fixes} fixes in {wall:.1f} s (CPU {cpu:.1f} s)", flush=True)
        spats = result.summary.counts.read_by_kind.get("SPAT", 0)
        print(
            f"  SPaT records replayed per bucket: {list(result.spat_records_replayed)}"
            f" of {spats}; fixes per bucket: {[p.fixes for p in result.plans]}",
            flush=True,
        )

    print()
    print(f"{fixes} fixes; figures of one run each; load average now {os.getloadavg()}")
    head = ("run", "wall s", "fixes/s", "fixes/s/worker", "CPU s", "fixes/CPU-s")
    head += ("busiest worker CPU s", "peak RSS MB/worker")
    print(" | ".join(head) + " | same rows as serial")
    for name, wall, cpu, busiest, peak_kib, same in rows:
        peak_mb = "-" if peak_kib is None else f"{peak_kib / 1024:.0f}"
        n = 1 if name.startswith("serial") else int(name.split(", ")[1].split()[0])
        print(
            f"{name} | {wall:.1f} | {fixes / wall:,.0f} | {fixes / wall / n:,.0f} | {cpu:.1f} |"
            f" {fixes / cpu:,.0f} | {busiest:.1f} | {peak_mb} | {same}"
        )
    analysed = [r for r in rows if "worker(s)" in r[0]]  # the scaling: Dask runs only
    if len(analysed) >= 2:
        a, b = analysed[0], analysed[1]
        print(f"wall time, {b[0]} / {a[0]}: {b[1] / a[1]:.2f}")
        print(f"busiest worker's CPU time, {b[0]} / {a[0]}: {b[3] / a[3]:.2f}")


if __name__ == "__main__":
    main()
