"""What the analysis adds to the replay, part by part: its spills and its green-onset
tracker, as ``FIGURE`` lines for ``benchmarks/alternate.py`` (not a test).

Usage: ``python benchmarks/bench_spill.py RSU_FILE OBU_FILE [--repeat 5]``. Two files of a
corpus written by ``glosa-core analyze-corpus``. Each figure is the fastest of
``--repeat`` runs in this process, ``time.process_time`` seconds:

- ``spat_spill_write_s``: the RSU file's SPaT records written to a spill as a split
  writes them (``(key, ids, record)`` entries, pickled in batches);
- ``spat_spill_read_s``: that spill read back, as a bucket reads it;
- ``bsm_fixes_read_s``: the OBU file's BSM spill (written once by ``split_file``) read
  back into the replay's fixes by a bucket holding every vehicle (``_fixes``);
- ``green_onsets_s``: the green onsets of the RSU file's SPaTs (``green_changes``, the
  tracker a bucket runs on its stream).

End to end, the analysis differs from the serial replay by a few per cent, less than this
machine's drift between runs; these parts are short enough to alternate many times. It
uses only what commits since 2026-12-23 also have, so ``alternate.py`` can run it
against an older checkout.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from collections.abc import Callable

from glosa_core.analysis.partition import (
    ReplayOptions,
    _fixes,
    _read_spill,
    _spat_ids,
    _Spill,
    split_file,
)
from glosa_core.analysis.summary import green_changes
from glosa_core.app import AppConfig
from glosa_core.logs import LogReader, LogRecord
from glosa_core.spat import Spat


def _fastest(repeat: int, run: Callable[[], object]) -> float:
    best = float("inf")
    for _ in range(repeat):
        start = time.process_time()
        run()
        best = min(best, time.process_time() - start)
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("rsu")
    parser.add_argument("obu")
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    spats: list[LogRecord] = [r for r in LogReader().read(args.rsu) if isinstance(r.message, Spat)]
    entries = [
        ((r.receive_unix_s, 0, i), _spat_ids(r.message, {}), r)
        for i, r in enumerate(spats)
        if isinstance(r.message, Spat)
    ]
    with tempfile.TemporaryDirectory() as work:
        path = os.path.join(work, "spat.pkl")

        def write() -> None:
            spill = _Spill(path)
            for entry in entries:
                spill.add(entry)
            spill.close()

        print(f"FIGURE spat_spill_write_s {_fastest(args.repeat, write):.4f}")
        read = _fastest(args.repeat, lambda: sum(1 for _ in _read_spill(path)))
        print(f"FIGURE spat_spill_read_s {read:.4f}")
        options = ReplayOptions(work_dir=work, fixes_dir=work, buckets=1, config=AppConfig())
        split = split_file(0, args.obu, options)
        vehicles = frozenset(split.vehicles)
        fixes = _fastest(
            args.repeat, lambda: sum(1 for _ in _fixes(split.spills, vehicles, split.last_keys))
        )
        print(f"FIGURE bsm_fixes_read_s {fixes:.4f}")
    onsets = _fastest(args.repeat, lambda: green_changes(spats, {}))
    print(f"FIGURE green_onsets_s {onsets:.4f}")
    print(f"# {len(entries)} SPaT records, {split.bsm_records} BSM records")


if __name__ == "__main__":
    main()
