"""Peak memory of ``glosa-core analyze``'s tasks in one process, no Dask: the splits, then
one bucket, with its RSS sampled while it replays.

Usage::

    python benchmarks/bench_bucket_memory.py split CORPUS WORK         # once per corpus
    python benchmarks/bench_bucket_memory.py split-peak FILE [--head N [N ...]]
    python benchmarks/bench_bucket_memory.py plan-size [--vehicles N]
    python benchmarks/bench_bucket_memory.py splits-in-a-row CORPUS [--files K] [--prefix rsu]
                                                 [--dask] [--profiler]
    python benchmarks/bench_bucket_memory.py bucket WORK [--buckets 2] [--index 0]
                                                 [--no-parquet] [--arrow-system-pool]
                                                 [--thread]

``CORPUS`` is a folder written by ``glosa-core analyze-corpus``. ``split`` runs
``split_file`` on every file (two processes) and keeps the splits in ``WORK``;
``bucket`` runs ``replay_bucket`` for one bucket of ``plan_buckets(splits, BUCKETS)`` in
this process (the splits dropped and the peak reset once the plan is made: a worker gets
its plan and the spill paths only) and prints its ``VmRSS`` and ``VmHWM`` every 30 s,
then its rows, CPU seconds and peak. ``split-peak`` runs ``split_file`` on one log file
(or on its first ``N`` lines, for each ``N``) in a fresh process each and prints the
process's peak (``VmHWM``) and CPU seconds: how the split's memory follows the file's
length (the reorder window of ``REORDER_WINDOW`` records fills, then stays).
``plan-size`` makes the plan of one bucket of ``N`` vehicles (one file, one
intersection) and prints its pickled size and what it takes unpickled (``tracemalloc``):
what a bucket task holds per vehicle of its bucket before it reads a record.
``splits-in-a-row`` runs the split tasks of the corpus's first ``K`` files named
``PREFIX*`` one after the other and prints the process's ``VmRSS`` and ``VmHWM`` after
each (the result dropped): in this process, or with ``--dask`` as tasks of a one-worker
LocalCluster (``analyze``'s own, :func:`~glosa_core.analysis.cli.local_cluster`, Dask's
profiler off), or with ``--profiler`` on (what grew a worker with its run time).
``--thread`` runs the bucket in a thread of a pool, as a Dask worker runs its tasks.
``--no-parquet`` counts the rows instead of writing them (what the Parquet writer
holds), ``--arrow-system-pool`` uses Arrow's system allocator instead of its default
pool. A Dask worker adds its own runtime (about 50 MB on this machine) to these figures.
Nothing is asserted: these are figures.
"""

from __future__ import annotations

import argparse
import array
import concurrent.futures
import dataclasses
import gc
import itertools
import json
import multiprocessing
import os
import pickle
import shutil
import tempfile
import threading
import time
import tracemalloc
from collections.abc import Iterable
from multiprocessing import Pool
from pathlib import Path

from glosa_core.analysis import partition as P  # noqa: N812
from glosa_core.analysis.cli import local_cluster
from glosa_core.app import AppConfig
from glosa_core.logs import LogCounts
from glosa_core.sim.output import Row

_OPTIONS: P.ReplayOptions | None = None


def _status_mb() -> tuple[int, int]:
    """(VmRSS, VmHWM) of this process, MB (Linux)."""
    found = {}
    with open("/proc/self/status", encoding="ascii") as f:
        for line in f:
            key, _, value = line.partition(":")
            if key in ("VmRSS", "VmHWM"):
                found[key] = int(value.split()[0]) // 1024
    return found["VmRSS"], found["VmHWM"]


def _reset_peak() -> None:
    """Start VmHWM afresh from the current RSS (Linux: 5 to ``/proc/self/clear_refs``), so
    the peak is the bucket's, not the loading of every file's split before it."""
    try:
        with open("/proc/self/clear_refs", "w", encoding="ascii") as f:
            f.write("5")
    except OSError:
        print("(could not reset VmHWM: the peak includes loading the splits)")


def _split_one(job: tuple[int, str]) -> P.FileSplit:
    assert _OPTIONS is not None
    return P.split_file(job[0], job[1], _OPTIONS)


def _split(corpus: Path, work: Path) -> None:
    global _OPTIONS
    shutil.rmtree(work, ignore_errors=True)
    (work / "_work").mkdir(parents=True)
    (work / "fixes").mkdir()
    _OPTIONS = P.ReplayOptions(
        work_dir=str(work / "_work"), fixes_dir=str(work / "fixes"), buckets=1, config=AppConfig()
    )
    files = json.loads((corpus / "manifest.json").read_text())["files"]
    jobs = [(i, str(corpus / f)) for i, f in enumerate(files)]
    t = time.perf_counter()
    with Pool(2) as pool:
        splits = pool.map(_split_one, jobs, chunksize=1)
    (work / "splits.pkl").write_bytes(pickle.dumps((_OPTIONS, splits)))
    print(f"split {len(splits)} files in {time.perf_counter() - t:.1f} s", flush=True)


def _split_peak_one(path: str) -> tuple[int, int, float, int]:
    # In a fresh (spawned) process: (VmRSS at start, VmHWM at the end, CPU s, records).
    start, _ = _status_mb()
    with tempfile.TemporaryDirectory() as work:
        options = P.ReplayOptions(work_dir=work, fixes_dir=work, buckets=1, config=AppConfig())
        cpu = time.process_time()
        split = P.split_file(0, path, options)
        cpu = time.process_time() - cpu
    _, peak = _status_mb()
    return start, peak, cpu, split.counts.read


def _split_peak(path: Path, heads: list[int]) -> None:
    context = multiprocessing.get_context("spawn")
    with tempfile.TemporaryDirectory() as tmp:
        jobs: list[tuple[str, str]] = []
        for n in heads:
            cut = Path(tmp) / f"head-{n}{path.suffix}"
            with path.open(encoding="utf-8") as src, cut.open("w", encoding="utf-8") as dst:
                dst.writelines(itertools.islice(src, n))
            jobs.append((f"first {n} lines", str(cut)))
        if not heads:
            jobs.append(("whole file", str(path)))
        for label, job in jobs:
            with context.Pool(1) as pool:
                start, peak, cpu, records = pool.apply(_split_peak_one, (job,))
            print(
                f"{path.name}, {label}: {records} records read, peak (VmHWM) {peak} MB"
                f" from {start} MB at start, {cpu:.1f} CPU s; load {os.getloadavg()[0]:.1f}",
                flush=True,
            )


def _plan_size(vehicles: int) -> None:
    ids = [f"obu-{i:06d}" for i in range(vehicles)]
    split = P.FileSplit(
        index=0,
        source="f0",
        counts=LogCounts(),
        spills=P.FileSpills(index=0, source="f0", map_path="", spat_paths={}, bsm_path=""),
        bsm_records=0,
        late_after_window=0,
        vehicles=dict.fromkeys(ids, ((40.0, 40.001, -83.0, -82.999), 165)),
        last_keys={v: (1.78e9 + 0.1 * i, 0, i) for i, v in enumerate(ids)},
        reach_boxes={1: frozenset({(39.0, 41.0, -84.0, -82.0)})},
        shared_spats=frozenset(),
        first_spat=None,
        spat_ids=frozenset(),
        spat_ages_s=array.array("d"),
        spat_age_receive_s=array.array("d"),
    )
    (plan,) = P.plan_buckets([split], 1, max_vehicles=max(vehicles, 1))
    blob = pickle.dumps(plan)
    del plan, split, ids
    gc.collect()
    tracemalloc.start()
    plan = pickle.loads(blob)
    held, _ = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    print(
        f"plan of one bucket of {len(plan.vehicles)} vehicles: {len(blob) / 1e6:.2f} MB"
        f" pickled, {held / 1e6:.2f} MB unpickled, {held / max(vehicles, 1):.0f} B per vehicle"
    )


def _status_after_gc() -> tuple[int, int]:
    gc.collect()
    return _status_mb()


def _splits_in_a_row(corpus: Path, files: int, prefix: str, dask: bool, profiler: bool) -> None:
    names = json.loads((corpus / "manifest.json").read_text())["files"]
    paths = [str(corpus / f) for f in names if f.startswith(prefix)][:files]
    with tempfile.TemporaryDirectory() as work:
        options = P.ReplayOptions(work_dir=work, fixes_dir=work, buckets=1, config=AppConfig())
        if not dask:
            print(f"in this process: VmRSS, VmHWM at the start {_status_after_gc()} MB")
            for i, path in enumerate(paths):
                P.split_file(i, path, options)  # the result dropped
                rss, hwm = _status_after_gc()
                print(f"after {Path(path).name}: VmRSS {rss} MB, VmHWM {hwm} MB", flush=True)
            return
        from distributed import Client

        with local_cluster(1, profiler=profiler) as cluster, Client(cluster) as client:
            (idle,) = client.run(_status_after_gc).values()
            print(f"one Dask worker, profiler {'on' if profiler else 'off'}: idle {idle} MB")
            for i, path in enumerate(paths):
                future = client.submit(P.split_file, i, path, options, pure=False)
                future.result()
                client.cancel(future)
                del future
                time.sleep(1.0)  # the worker forgets the result
                ((rss, hwm),) = client.run(_status_after_gc).values()
                print(f"after {Path(path).name}: VmRSS {rss} MB, VmHWM {hwm} MB", flush=True)


def _count(rows: Iterable[Row], _path: str) -> int:
    return sum(1 for _ in rows)


def _bucket(
    work: Path, buckets: int, index: int, parquet: bool, system_pool: bool, in_thread: bool
) -> None:
    if system_pool:
        import pyarrow as pa

        pa.set_memory_pool(pa.system_memory_pool())
    if not parquet:
        P.write_parquet = _count  # type: ignore[assignment]
    options, splits = pickle.loads((work / "splits.pkl").read_bytes())
    plan = P.plan_buckets(splits, buckets)[index]
    spills = [s.spills for s in splits]
    del splits  # a worker gets its plan and the spill paths, not every file's split
    gc.collect()
    _reset_peak()
    out = work / f"fixes-{index}"
    out.mkdir(exist_ok=True)
    options = dataclasses.replace(options, fixes_dir=str(out))
    samples: list[tuple[float, int, int]] = []
    done = threading.Event()

    def sample() -> None:
        t0 = time.perf_counter()
        while not done.wait(5.0 if samples else 0.0):
            samples.append((time.perf_counter() - t0, *_status_mb()))

    watcher = threading.Thread(target=sample, daemon=True)
    watcher.start()
    cpu = time.process_time()
    if in_thread:  # as a Dask worker runs a task: in a thread of its pool
        with concurrent.futures.ThreadPoolExecutor(1) as pool:
            result = pool.submit(P.replay_bucket, plan, spills, options).result()
    else:
        result = P.replay_bucket(plan, spills, options)
    cpu = time.process_time() - cpu
    done.set()
    watcher.join()
    for t, rss, hwm in samples[::6]:
        print(f"  {t:7.0f} s  VmRSS {rss:4d} MB  VmHWM {hwm:4d} MB")
    rss, hwm = _status_mb()
    print(
        f"bucket {index} of {buckets}: {result.rows} rows, {len(plan.vehicles)} vehicles,"
        f" {cpu:.1f} CPU s, peak (VmHWM) {hwm} MB, at the end {rss} MB;"
        f" parquet {'written' if parquet else 'not written'}; load {os.getloadavg()[0]:.1f}",
        flush=True,
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    s = sub.add_parser("split")
    s.add_argument("corpus", type=Path)
    s.add_argument("work", type=Path)
    b = sub.add_parser("bucket")
    b.add_argument("work", type=Path)
    b.add_argument("--buckets", type=int, default=2)
    b.add_argument("--index", type=int, default=0)
    b.add_argument("--no-parquet", action="store_true")
    b.add_argument("--arrow-system-pool", action="store_true")
    b.add_argument("--thread", action="store_true", help="replay in a thread, as Dask does")
    k = sub.add_parser("split-peak")
    k.add_argument("file", type=Path)
    k.add_argument("--head", type=int, nargs="+", default=[])
    z = sub.add_parser("plan-size")
    z.add_argument("--vehicles", type=int, default=P.MAX_BUCKET_VEHICLES)
    r = sub.add_parser("splits-in-a-row")
    r.add_argument("corpus", type=Path)
    r.add_argument("--files", type=int, default=3)
    r.add_argument("--prefix", default="rsu")
    r.add_argument("--dask", action="store_true")
    r.add_argument("--profiler", action="store_true", help="with --dask: Dask's profiler on")
    args = parser.parse_args()
    if args.command == "splits-in-a-row":
        _splits_in_a_row(args.corpus, args.files, args.prefix, args.dask, args.profiler)
    elif args.command == "plan-size":
        _plan_size(args.vehicles)
    elif args.command == "split":
        _split(args.corpus, args.work)
    elif args.command == "split-peak":
        _split_peak(args.file, args.head)
    else:
        _bucket(
            args.work,
            args.buckets,
            args.index,
            not args.no_parquet,
            args.arrow_system_pool,
            args.thread,
        )


if __name__ == "__main__":
    main()
