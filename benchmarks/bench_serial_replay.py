"""The serial log replay's CPU time (``replay --log --format parquet``), and the reading of
the same files alone: ``FIGURE`` lines for ``benchmarks/alternate.py`` (not a test).

Usage: ``python benchmarks/bench_serial_replay.py CORPUS [--read FILE ...] [--analyze]
[--rounds N]``. ``CORPUS``
is a folder written by ``glosa-core analyze-corpus`` (its ``manifest.json`` lists the
files). Prints ``FIGURE read_cpu_s`` (the ``--read`` files, or the corpus's, each through
a fresh ``LogReader``, records counted) and ``FIGURE replay_cpu_s`` (the corpus through
``in_time_order`` and ``replay_records`` into a Parquet file, as the serial row of
``bench_analysis.py``), both ``time.process_time`` seconds of this process. It uses only
APIs that commits before the readers' memos also have, so ``alternate.py`` can run it
against an older checkout.

``--analyze`` also runs ``analyze`` in this process (one bucket: the splits and the bucket
task one after the other, no Dask) on the same corpus after each serial replay, and
prints ``FIGURE analyze_cpu_s`` and ``FIGURE analyze_over_serial`` (the issue's "per
worker, at least the speed of the scalar replay" is this ratio at most 1, less Dask's
own cost). ``--dask`` also runs it on a LocalCluster of one worker process (started
once, before the first round; ``analyze``'s own, Dask's profiler off) and prints ``FIGURE
dask1_worker_cpu_s`` (the worker's ``time.process_time`` seconds, before and after),
``FIGURE dask1_over_serial`` (the issue's ratio with Dask's cost in the worker) and
``FIGURE dask1_client_cpu_s`` (this process: the planning, the merge of the summaries and
the scheduler, which a LocalCluster runs here). ``--rounds N`` alternates the runs N times
and prints the fastest of each.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import tempfile
import time
from pathlib import Path
from typing import Any

from glosa_core.app import AppConfig
from glosa_core.logs import LogReader
from glosa_core.replay_log import LogReplaySummary, in_time_order, replay_records, write_parquet


def serial_replay(files: list[str], parquet_path: str) -> int:
    """The files through ``in_time_order`` and ``replay_records`` into ``parquet_path``, as
    ``replay --log --format parquet`` (one reader); the rows written."""
    reader = LogReader()
    summary = LogReplaySummary(counts=reader.counts)
    records = in_time_order([reader.read(p) for p in files])
    return write_parquet(replay_records(records, config=AppConfig(), summary=summary), parquet_path)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("corpus")
    parser.add_argument("--read", nargs="+", metavar="FILE", help="files to read (default all)")
    parser.add_argument("--analyze", action="store_true", help="also analyze in process")
    parser.add_argument("--dask", action="store_true", help="also analyze on 1 Dask worker")
    parser.add_argument("--rounds", type=int, default=1, help="alternations (fastest kept)")
    args = parser.parse_args()
    with contextlib.ExitStack() as stack:
        client = _one_worker(stack) if args.dask else None
        _run(args, client)


def _one_worker(stack: contextlib.ExitStack) -> Any:
    """A client of a LocalCluster of one worker process (the analyze extra's)."""
    from distributed import Client

    from glosa_core.analysis.cli import local_cluster

    cluster = stack.enter_context(local_cluster(1))
    client = stack.enter_context(Client(cluster))
    client.wait_for_workers(1)
    return client


def _worker_cpu(client: Any) -> float:
    """The CPU seconds so far of the one worker."""
    (cpu,) = client.run(time.process_time).values()
    return float(cpu)


def _analyze(files: list[str], out: Path, client: Any) -> int:
    """``analyze`` of the files into ``out`` with one bucket, in this process (``client``
    None) or on the client's cluster; the rows written."""
    from glosa_core.analysis.cli import analyze  # the analyze extra

    return analyze(files, out, buckets=1, client=client).rows


def _run(args: argparse.Namespace, client: Any) -> None:
    folder = Path(args.corpus)
    files = [str(folder / f) for f in json.loads((folder / "manifest.json").read_text())["files"]]
    start = time.process_time()
    records = 0
    for path in args.read or files:
        records += sum(1 for _ in LogReader().read(path))
    print(f"FIGURE read_cpu_s {time.process_time() - start:.3f}")
    print(f"# {records} records read")
    replays: list[float] = []
    analyses: list[float] = []
    on_dask: list[float] = []
    on_client: list[float] = []
    rows = 0
    for _ in range(args.rounds):
        with tempfile.TemporaryDirectory() as out:
            start = time.process_time()
            rows = serial_replay(files, str(Path(out) / "serial.parquet"))
            replays.append(time.process_time() - start)
            if args.analyze:
                start = time.process_time()
                analyzed = _analyze(files, Path(out) / "analysis", None)
                analyses.append(time.process_time() - start)
                assert analyzed == rows, (analyzed, rows)
            if client is not None:
                before, start = _worker_cpu(client), time.process_time()
                analyzed = _analyze(files, Path(out) / "dask", client)
                on_client.append(time.process_time() - start)
                on_dask.append(_worker_cpu(client) - before)
                assert analyzed == rows, (analyzed, rows)
    print(f"FIGURE replay_cpu_s {min(replays):.3f}")
    print(f"# every replay: {', '.join(f'{v:.2f}' for v in replays)}")
    if analyses:
        print(f"FIGURE analyze_cpu_s {min(analyses):.3f}")
        print(f"FIGURE analyze_over_serial {min(analyses) / min(replays):.3f}")
        print(f"# every analysis: {', '.join(f'{v:.2f}' for v in analyses)}")
    if on_dask:
        print(f"FIGURE dask1_worker_cpu_s {min(on_dask):.3f}")
        print(f"FIGURE dask1_over_serial {min(on_dask) / min(replays):.3f}")
        print(f"FIGURE dask1_client_cpu_s {min(on_client):.3f}")
        print(f"# every run on 1 worker (worker CPU s): {', '.join(f'{v:.2f}' for v in on_dask)}")
    print(f"# {rows} fixes replayed")


if __name__ == "__main__":
    main()
