"""``LogReader`` over log files: CPU seconds and records per CPU second, with its memos
and without them (a figure, not a test).

Usage: ``python benchmarks/bench_log_reader.py FILE... [--runs N] [--entries LIST]`` (for
instance the ``rsu-*.jsonl`` and ``obu-*.jsonl`` files of ``glosa-core analyze-corpus``).
Each run reads every file with a fresh reader per setting (``--entries``, default
``0/0,64/0,64/4096``), alternating, and checks that every setting reads the same
records; the table gives the fastest run of each (``time.process_time``). A setting
``M/V`` is ``map_memo_entries=M, movement_memo_entries=V``; ``M`` alone sets the MAP memo
only; ``default`` constructs the reader without either argument, which also runs against
a commit before the memos existed (to time a change to the decoders:
``PYTHONPATH=<old checkout>/src``).

``--in-time-order`` reads the files once, with the one setting given, through
``replay_log.in_time_order`` as ``replay --log`` does (one reader, every file's reorder
window of ``REORDER_WINDOW`` records held at once, no replay), and prints its CPU
seconds, this process's peak RSS and how many movements its memo holds at the end (all
it decoded, if fewer than its size): run it once per setting (``--entries 0`` then
``--entries 64``) for the memory the memo saves in the windows.
"""

from __future__ import annotations

import argparse
import os
import platform
import resource
import sys
import time

from glosa_core.logs import LogReader, LogRecord
from glosa_core.replay_log import in_time_order


def _reader(entries: str) -> LogReader:
    if entries == "default":
        return LogReader()
    maps, _, movements = entries.partition("/")
    if not movements:
        return LogReader(map_memo_entries=int(maps))
    return LogReader(map_memo_entries=int(maps), movement_memo_entries=int(movements))


def _read(files: list[str], entries: str) -> tuple[float, list[LogRecord], dict[str, int]]:
    start = time.process_time()
    records: list[LogRecord] = []
    counts: dict[str, int] = {}
    for path in files:
        reader = _reader(entries)
        records.extend(reader.read(path))
        for kind, n in reader.counts.read_by_kind.items():
            counts[kind] = counts.get(kind, 0) + n
    return time.process_time() - start, records, counts


def _in_time_order(files: list[str], entries: str) -> None:
    reader = _reader(entries)
    start = time.process_time()
    records = sum(1 for _ in in_time_order([reader.read(p) for p in files]))
    cpu = time.process_time() - start
    peak_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"load average at the end: {os.getloadavg()}")
    print(f"entries {entries}: {records} records in time order, CPU {cpu:.1f} s,")
    print(f"peak RSS {peak_mb:.0f} MB")
    memo = getattr(reader, "_movements", None)  # the reader's private movement memo
    if memo is not None:
        held = len(memo)
        print(f"distinct movements held by the memo at the end: {held} of {memo.entries}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("files", nargs="+")
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument(
        "--entries",
        default="0/0,64/0,64/4096",
        help="memo settings M/V (MAP/movements), M, default",
    )
    parser.add_argument("--in-time-order", action="store_true", help="peak RSS, one setting")
    args = parser.parse_args()
    if args.in_time_order:
        _in_time_order(args.files, args.entries)
        return
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {sys.version.split()[0]}")
    print(f"load average at the start: {os.getloadavg()}")
    settings = args.entries.split(",")
    best = dict.fromkeys(settings, float("inf"))
    counts: dict[str, int] = {}
    for _ in range(args.runs):
        first: list[LogRecord] | None = None
        for entries in settings:
            cpu, records, counts = _read(args.files, entries)
            if first is not None and records != first:
                raise SystemExit(f"entries {entries} changed a record")
            first = records
            best[entries] = min(best[entries], cpu)
    total = sum(counts.values())
    print(f"records: {total} ({counts}); the same for every setting")
    print("| memo entries (MAP/movements) | CPU s | records per CPU s |")
    print("|---:|---:|---:|")
    for entries, cpu in best.items():
        print(f"| {entries} | {cpu:.2f} | {total / cpu:,.0f} |")


if __name__ == "__main__":
    main()
