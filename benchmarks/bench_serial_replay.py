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
own cost). ``--rounds N`` alternates the runs N times and prints the fastest of each.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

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
    parser.add_argument("--rounds", type=int, default=1, help="alternations (fastest kept)")
    args = parser.parse_args()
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
    rows = 0
    for _ in range(args.rounds):
        with tempfile.TemporaryDirectory() as out:
            start = time.process_time()
            rows = serial_replay(files, str(Path(out) / "serial.parquet"))
            replays.append(time.process_time() - start)
            if args.analyze:
                from glosa_core.analysis.cli import analyze  # the analyze extra

                start = time.process_time()
                analyzed = analyze(files, Path(out) / "analysis", buckets=1).rows
                analyses.append(time.process_time() - start)
                assert analyzed == rows, (analyzed, rows)
    print(f"FIGURE replay_cpu_s {min(replays):.3f}")
    print(f"# every replay: {', '.join(f'{v:.2f}' for v in replays)}")
    if analyses:
        print(f"FIGURE analyze_cpu_s {min(analyses):.3f}")
        print(f"FIGURE analyze_over_serial {min(analyses) / min(replays):.3f}")
        print(f"# every analysis: {', '.join(f'{v:.2f}' for v in analyses)}")
    print(f"# {rows} fixes replayed")


if __name__ == "__main__":
    main()
