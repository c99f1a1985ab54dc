"""The partitions of an analysis and the tasks that run them (I/O: spill files, Parquet).

Two kinds of task, the same whether they run in this process or on Dask workers:

1. :func:`split_file`, one per log file: the file read by
   :class:`~glosa_core.logs.LogReader` and put in receive-time order exactly as the serial
   replay does (:func:`~glosa_core.replay_log.in_time_order` of that one file); each
   record gets the key ``(receive_unix_s, file_index, position)``. MAP and SPaT records
   go to one spill file, BSM records to one spill file per vehicle bucket
   (``crc32(vehicle_id) mod buckets``).
2. :func:`replay_bucket`, one per bucket: every MAP/SPaT spill and the bucket's BSM
   spills merged by key and run through :func:`~glosa_core.replay_log.replay_records`,
   the one implementation of the log replay. Its rows go to ``fixes/part-NNNNN.parquet``
   and into the per-approach counters (the green onsets the time-to-green error needs
   are collected from the same stream as it passes). What the MAP/SPaT stream says on
   its own (intersections, SPaT ages, MAPs that do not compile) is the same in every
   bucket's summary; the caller takes it from bucket 0.

The key order is the serial replay's order (``heapq.merge`` by receive time, earlier
files first for equal times) whenever each file's records are in order after its
reorder window (:data:`~glosa_core.replay_log.REORDER_WINDOW`); :class:`FileSplit` counts
the records that are not (``late_after_window``). Vehicles are independent (each has its
own ``AppState``; the held MAPs and SPaTs do not depend on BSMs), so a bucket's rows equal
the serial replay's rows of its vehicles. Memory per task: the reorder window, one batch
of each spill, the bucket's vehicle states and the held messages; never a whole file.
"""

from __future__ import annotations

import copyreg
import dataclasses
import heapq
import os
import pickle
import zlib
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, BinaryIO, Final, final

from glosa_core.analysis.summary import SummaryAccumulator
from glosa_core.app import AppConfig
from glosa_core.bsm import BasicSafetyMessage
from glosa_core.logs import MAX_PROBLEMS_KEPT, LogCounts, LogReader, LogRecord
from glosa_core.mapdata import MapData
from glosa_core.replay_log import LogReplaySummary, _write_parquet, in_time_order, replay_records

__all__ = [
    "SPILL_BATCH_RECORDS",
    "BucketResult",
    "FileSplit",
    "ReplayOptions",
    "bucket_of",
    "merge_counts",
    "replay_bucket",
    "split_file",
]

SPILL_BATCH_RECORDS: Final = 500  # records pickled together (a merge holds one per spill)

_Key = tuple[float, int, int]
_Entry = tuple[_Key, LogRecord]


def bucket_of(vehicle_id: str, buckets: int) -> int:
    """The bucket of a vehicle: ``crc32(vehicle_id) mod buckets`` (stable across processes).

    >>> bucket_of("0A0B0C0D", 8), bucket_of("0A0B0C0D", 8) == bucket_of("0A0B0C0D", 8)
    (7, True)
    """
    return zlib.crc32(vehicle_id.encode("utf-8")) % buckets


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class ReplayOptions:
    """What every task needs to know: the work folder, the buckets and the replay's
    parameters (as ``replay --log``)."""

    work_dir: str
    fixes_dir: str
    buckets: int
    config: AppConfig
    aliases: Mapping[int, int] = field(default_factory=dict)
    script_start_unix_s: float = 0.0


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class FileSplit:
    """What :func:`split_file` read from one file and where it spilled it."""

    index: int
    source: str
    counts: LogCounts
    control_path: str
    bucket_paths: tuple[str, ...]
    bsm_records: int
    late_after_window: int


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class BucketResult:
    """One bucket's replay: its summary (BSM side), counters and Parquet file."""

    bucket: int
    summary: LogReplaySummary
    accumulator: SummaryAccumulator
    parquet_path: str | None
    rows: int


_FIELDS: dict[type, tuple[str, ...]] = {}


def _field_names(cls: type) -> tuple[str, ...]:
    names = _FIELDS.get(cls)
    if names is None:
        names = _FIELDS[cls] = tuple(f.name for f in dataclasses.fields(cls))
    return names


def _rebuild(cls: type, values: tuple[object, ...]) -> object:
    """A dataclass instance from its field values, as pickled (already validated once)."""
    obj: object = object.__new__(cls)
    for name, value in zip(_field_names(cls), values, strict=True):
        object.__setattr__(obj, name, value)
    return obj


class _Pickler(pickle.Pickler):
    """Pickles slotted dataclasses as ``(_rebuild, (cls, values))``: the standard
    ``__setstate__`` of a slotted dataclass looks its fields up for every instance,
    which made unpickling the spills a quarter of the run time."""

    def reducer_override(self, obj: object) -> Any:
        cls = type(obj)
        # A compiled (mypyc) class has its own reducer (glosa_core._pickle): use it.
        if dataclasses.is_dataclass(cls) and cls not in copyreg.dispatch_table:
            return _rebuild, (cls, tuple(getattr(obj, n) for n in _field_names(cls)))
        return NotImplemented


class _Spill:
    """A pickle stream of batches of entries (append only)."""

    __slots__ = ("_batch", "_handle", "_pickler", "count")

    def __init__(self, path: str) -> None:
        self._handle: BinaryIO = open(path, "wb")  # noqa: SIM115
        self._pickler = _Pickler(self._handle, protocol=pickle.HIGHEST_PROTOCOL)
        self._batch: list[_Entry] = []
        self.count = 0

    def add(self, entry: _Entry) -> None:
        self._batch.append(entry)
        self.count += 1
        if len(self._batch) >= SPILL_BATCH_RECORDS:
            self._flush()

    def _flush(self) -> None:
        if self._batch:
            self._pickler.dump(self._batch)
            self._pickler.clear_memo()
            self._batch = []

    def close(self) -> None:
        self._flush()
        self._handle.close()


def _read_spill(path: str) -> Iterator[_Entry]:
    with open(path, "rb") as handle:
        while True:
            try:
                batch: list[_Entry] = pickle.load(handle)  # our own spill files only
            except EOFError:
                return
            yield from batch


def split_file(index: int, source: str, options: ReplayOptions) -> FileSplit:
    """Task 1: read one log file and spill its records (see the module docstring)."""
    reader = LogReader(script_start_unix_s=options.script_start_unix_s)
    stem = os.path.join(options.work_dir, f"{index:05d}")
    control = _Spill(f"{stem}.ctl.pkl")
    paths = tuple(f"{stem}.b{b:04d}.pkl" for b in range(options.buckets))
    spills = [_Spill(p) for p in paths]
    late = 0
    latest = float("-inf")
    last_map: dict[object, MapData] = {}
    try:
        for seq, record in enumerate(in_time_order([reader.read(source)])):
            t = record.receive_unix_s
            if t < latest:
                late += 1
            latest = max(latest, t)
            entry = ((t, index, seq), record)
            message = record.message
            if isinstance(message, BasicSafetyMessage):
                spills[bucket_of(message.vehicle_id, options.buckets)].add(entry)
                continue
            if isinstance(message, MapData):
                # A MAP repeats (1 Hz): the same object again pickles as a reference.
                same = last_map.get(message.intersections)
                if same is not None:
                    entry = (entry[0], dataclasses.replace(record, message=same))
                else:
                    last_map.clear()
                    last_map[message.intersections] = message
            control.add(entry)
    finally:
        control.close()
        for s in spills:
            s.close()
    return FileSplit(
        index=index,
        source=source,
        counts=reader.counts,
        control_path=f"{stem}.ctl.pkl",
        bucket_paths=paths,
        bsm_records=sum(s.count for s in spills),
        late_after_window=late,
    )


def _merged(paths: Sequence[str]) -> Iterator[LogRecord]:
    streams = [_read_spill(p) for p in paths]
    for _key, record in heapq.merge(*streams, key=lambda e: e[0]):
        yield record


def replay_bucket(bucket: int, splits: Sequence[FileSplit], options: ReplayOptions) -> BucketResult:
    """Task 3: the replay of one bucket's vehicles, to Parquet and counters (the green
    onsets for the time-to-green error are collected from the same merged stream)."""
    ordered = sorted(splits, key=lambda s: s.index)
    paths = [s.control_path for s in ordered] + [s.bucket_paths[bucket] for s in ordered]
    summary = LogReplaySummary()
    accumulator = SummaryAccumulator()
    records = accumulator.watch(_merged(paths), options.aliases)
    rows = replay_records(records, config=options.config, aliases=options.aliases, summary=summary)
    path = os.path.join(options.fixes_dir, f"part-{bucket:05d}.parquet")
    n = _write_parquet(accumulator.tap(rows), path)
    accumulator.finish()
    accumulator.changes = {}  # not needed by the caller: the control pass has them
    for p in paths[len(ordered) :]:
        Path(p).unlink(missing_ok=True)  # a bucket's BSM spills are read once
    return BucketResult(
        bucket=bucket,
        summary=summary,
        accumulator=accumulator,
        parquet_path=path if n else None,
        rows=n,
    )


def merge_counts(counts: Sequence[LogCounts]) -> LogCounts:
    """The sum of several readers' counts (problems kept up to MAX_PROBLEMS_KEPT)."""
    total = LogCounts()
    for c in counts:
        for mine, theirs in (
            (total.read_by_kind, c.read_by_kind),
            (total.skipped_by_kind, c.skipped_by_kind),
            (total.skipped_by_reason, c.skipped_by_reason),
        ):
            for k, n in theirs.items():
                mine[k] = mine.get(k, 0) + n
        total.blank_lines += c.blank_lines
        room = MAX_PROBLEMS_KEPT - len(total.problems)
        total.problems.extend(c.problems[: max(room, 0)])
    return total
