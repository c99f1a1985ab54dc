"""``glosa-core replay --log FILE [FILE...]``: a deployment log through ``evaluate`` (I/O).

The MAP, SPaT and BSM records of the logs (:mod:`glosa_core.logs`) are replayed in
receive-time order (files merged; records out of order within a file by up to
:data:`REORDER_WINDOW` records are put back in order). The application holds, as an OBU
would, the newest MAP per intersection (compiled once per distinct geometry) and the newest
SPaT per intersection; each BSM becomes a :class:`~glosa_core.app.Fix`
(:func:`~glosa_core.bsm.fix_from_bsm`) and one :func:`~glosa_core.app.evaluate` call with
that vehicle's own :class:`~glosa_core.app.AppState` (one per BSM id). A MAP given with
``--map`` is held, fresh, for every fix as in the single-file replay.

Output: one row per fix, ``vehicle_id``, ``time_unix_s`` (the fix time), ``log_file``,
``line``, then the columns of the single-file replay. A summary goes to stderr; a
progress line too, only when stderr is a terminal.
"""

from __future__ import annotations

import argparse
import dataclasses
import heapq
import json
import statistics
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Final, TextIO, final

from glosa_core.app import (
    AppConfig,
    AppState,
    Fix,
    PreparedMap,
    ReceivedSpat,
    _evaluate,
    prepare_map,
)
from glosa_core.bsm import fix_from_bsm
from glosa_core.errors import GlosaError
from glosa_core.geometry import compile_intersection
from glosa_core.logs import LogCounts, LogProblem, LogReader, LogRecord
from glosa_core.mapdata import IntersectionReferenceId, MapData
from glosa_core.sim.output import Row, evaluation_row, utc_iso, write_csv
from glosa_core.spat import Spat
from glosa_core.timemark import message_time_unix

__all__ = [
    "PROGRESS_EVERY_RECORDS",
    "REORDER_WINDOW",
    "FixRecord",
    "LogReplayInputError",
    "LogReplaySummary",
    "ReplayRecord",
    "VehicleDone",
    "add_log_arguments",
    "in_time_order",
    "note_spat",
    "parse_alias",
    "replay_records",
    "run_log_replay",
    "write_parquet",
]

REORDER_WINDOW: Final = 10_000  # records of one file held to restore receive-time order
PROGRESS_EVERY_RECORDS: Final = 1000
_PARQUET_BATCH_ROWS: Final = 8192  # rows held as dicts, then columnar: ~15 MB (65 536: ~117 MB)
_PARQUET_ROW_GROUP_ROWS: Final = 65536  # rows per Parquet row group (8192: files 33 % larger)
_MAX_PROBLEMS_PRINTED: Final = 20  # further problems are counted, not printed

_Key = tuple[int | None, int]


class LogReplayInputError(GlosaError, ValueError):
    """An argument of ``replay --log`` cannot be used (the message names the flag)."""


@final
@dataclass(frozen=True, slots=True)
class FixRecord:
    """A BSM record already made into its fix (:func:`~glosa_core.bsm.fix_from_bsm` of the
    message and its receive time; ``None``: no position or speed): all the replay needs of
    a BSM, so a partitioned replay can spill BSMs as plain values."""

    source: str
    line: int
    vehicle_id: str
    fix: Fix | None


@final
@dataclass(frozen=True, slots=True)
class VehicleDone:
    """No record of this vehicle follows in the stream: :func:`replay_records` drops its
    state (what a partitioned replay that knows each vehicle's last record sends after it,
    so that a replay's memory follows the vehicles on the road, not all the vehicles of
    the log). The rows are the same with or without it."""

    vehicle_id: str


ReplayRecord = LogRecord | FixRecord | VehicleDone
"""What :func:`replay_records` consumes: log records, fixes already made, and the end of a
vehicle."""


@dataclass(slots=True)
class LogReplaySummary:
    """What a log replay read, skipped and found (see :meth:`lines`)."""

    counts: LogCounts = field(default_factory=LogCounts)
    fixes_by_reason: dict[str, int] = field(default_factory=dict)
    vehicles: set[str] = field(default_factory=set)
    bsm_without_fix: int = 0
    out_of_order_fixes: int = 0
    unusable_maps: int = 0
    map_ids: set[int] = field(default_factory=set)
    spat_ids: set[int] = field(default_factory=set)  # as received, before aliases
    aliases: dict[int, int] = field(default_factory=dict)
    spat_ages_s: list[float] = field(default_factory=list)

    @property
    def fixes(self) -> int:
        """Rows written."""
        return sum(self.fixes_by_reason.values())

    def lines(self) -> list[str]:
        """The summary, one line each."""
        c = self.counts
        kinds = sorted(set(c.read_by_kind) | (set(c.skipped_by_kind) - {"unknown"}))
        read = ", ".join(f"{k} {c.read_by_kind.get(k, 0)}" for k in kinds) or "none"
        out = [f"records read: {read}"]
        if c.skipped:
            by_kind = ", ".join(f"{k} {n}" for k, n in sorted(c.skipped_by_kind.items()))
            why = ", ".join(f"{r} {n}" for r, n in sorted(c.skipped_by_reason.items()))
            out.append(f"records skipped: {c.skipped} ({by_kind}; {why})")
        else:
            out.append("records skipped: none")
        reasons = ", ".join(f"{r} {n}" for r, n in sorted(self.fixes_by_reason.items()))
        out.append(
            f"fixes: {self.fixes} from {len(self.vehicles)} vehicle(s)"
            + (f"; per reason: {reasons}" if reasons else "")
        )
        if self.bsm_without_fix or self.out_of_order_fixes or self.unusable_maps:
            out.append(
                f"not evaluated: {self.bsm_without_fix} BSM without position or speed,"
                f" {self.out_of_order_fixes} fix(es) older than the vehicle's last,"
                f" {self.unusable_maps} MAP intersection(s) that did not compile"
            )
        spat_shown = ", ".join(
            f"{i}->{self.aliases[i]}" if i in self.aliases else str(i)
            for i in sorted(self.spat_ids)
        )
        out.append(
            "intersections: MAP "
            + (", ".join(map(str, sorted(self.map_ids))) or "none")
            + "; SPaT "
            + (spat_shown or "none")
        )
        spat_mapped = {self.aliases.get(i, i) for i in self.spat_ids}
        no_map = sorted(spat_mapped - self.map_ids)
        no_spat = sorted(self.map_ids - spat_mapped)
        if no_map or no_spat:
            parts = []
            if no_map:
                parts.append("SPaT for " + ", ".join(map(str, no_map)) + " without a MAP")
            if no_spat:
                parts.append("MAP for " + ", ".join(map(str, no_spat)) + " without a SPaT")
            hint = " (--intersection-alias SPAT_ID=MAP_ID)" if no_map and no_spat else ""
            out.append("intersection mismatch: " + "; ".join(parts) + hint)
        if self.spat_ages_s:
            ages = self.spat_ages_s
            out.append(
                f"SPaT ages seen (receive - message time): {len(ages)},"
                f" min {min(ages):.3f} s, median {statistics.median(ages):.3f} s,"
                f" max {max(ages):.3f} s"
            )
        else:
            out.append("SPaT ages seen: none (no SPaT with a timeStamp)")
        return out


def parse_alias(text: str) -> tuple[int, int]:
    """``SPAT_ID=MAP_ID`` as a pair of intersection ids (0..65535).

    >>> parse_alias("12111=12110")
    (12111, 12110)
    """
    spat_id, sep, map_id = text.partition("=")
    try:
        pair = (int(spat_id), int(map_id))
    except ValueError:
        pair = (-1, -1)
    if not sep or not all(0 <= i <= 65535 for i in pair):
        raise LogReplayInputError(
            f"--intersection-alias {text!r}: expected SPAT_ID=MAP_ID (ids 0..65535)"
        )
    return pair


def _reorder(records: Iterable[LogRecord], window: int) -> Iterator[LogRecord]:
    heap: list[tuple[float, int, LogRecord]] = []
    for seq, record in enumerate(records):
        heapq.heappush(heap, (record.receive_unix_s, seq, record))
        if len(heap) > window:
            yield heapq.heappop(heap)[2]
    while heap:
        yield heapq.heappop(heap)[2]


def in_time_order(
    streams: Sequence[Iterable[LogRecord]], *, window: int = REORDER_WINDOW
) -> Iterator[LogRecord]:
    """The records of several streams merged by receive time (stable for equal times).

    Each stream is put in order within a window of ``window`` records; memory is bounded
    by ``window`` records per stream.
    """
    ordered = [_reorder(s, window) for s in streams]
    return heapq.merge(*ordered, key=lambda r: r.receive_unix_s)


def note_spat(summary: LogReplaySummary, message: Spat, receive_unix_s: float) -> None:
    """What the summary says of one SPaT: its intersection ids (as received) and, for each
    intersection state with a valid timeStamp, its age (receive - message time, s)."""
    for s in message.intersections:
        summary.spat_ids.add(s.id.id)
        try:
            t = message_time_unix(
                moy=s.moy, timestamp_ms=s.timestamp_ms, receive_unix_s=receive_unix_s
            )
        except GlosaError:
            t = None
        if t is not None:
            summary.spat_ages_s.append(round(receive_unix_s - t, 6))


def _alias_spat(spat: Spat, aliases: Mapping[int, int]) -> Spat:
    if not any(s.id.id in aliases for s in spat.intersections):
        return spat
    states = tuple(
        dataclasses.replace(s, id=IntersectionReferenceId(id=aliases[s.id.id], region=s.id.region))
        if s.id.id in aliases
        else s
        for s in spat.intersections
    )
    return dataclasses.replace(spat, intersections=states)


class _Replayer:
    """The application state of a log replay (held messages, one AppState per vehicle)."""

    __slots__ = (
        "_config",
        "_maps",
        "_note_spats",
        "_spats",
        "_states",
        "_static",
        "aliases",
        "summary",
    )

    def __init__(
        self,
        config: AppConfig,
        aliases: Mapping[int, int],
        static_maps: Sequence[PreparedMap],
        summary: LogReplaySummary,
        note_spats: bool = True,
    ) -> None:
        self._config = config
        self._note_spats = note_spats
        self.aliases = dict(aliases)
        self._static = tuple(static_maps)
        self._maps: dict[_Key, PreparedMap] = {}
        self._spats: dict[_Key, ReceivedSpat] = {}
        self._states: dict[str, tuple[float, AppState]] = {}
        self.summary = summary
        summary.aliases.update(self.aliases)
        summary.map_ids.update(p.geometry.id.id for p in self._static)

    def _map(self, message: MapData, receive: float) -> None:
        for g in message.intersections:
            key = (g.id.region, g.id.id)
            self.summary.map_ids.add(g.id.id)
            held = self._maps.get(key)
            if held is not None and held.geometry == g:
                compiled = held.compiled  # the same geometry: no recompilation
            else:
                try:
                    compiled = compile_intersection(g)
                except GlosaError:
                    self.summary.unusable_maps += 1
                    continue
            self._maps[key] = PreparedMap(geometry=g, compiled=compiled, receive_unix_s=receive)

    def _spat(self, message: Spat, receive: float) -> None:
        if self._note_spats:
            note_spat(self.summary, message, receive)
        spat = _alias_spat(message, self.aliases)
        received = ReceivedSpat(spat=spat, receive_unix_s=receive)
        for s in spat.intersections:
            self._spats[(s.id.region, s.id.id)] = received

    def _fix(self, vehicle: str, fix: Fix | None, source: str, line: int) -> Row | None:
        if fix is None:
            self.summary.bsm_without_fix += 1
            return None
        last_time, state = self._states.get(vehicle, (float("-inf"), AppState()))
        if fix.time_unix_s < last_time:
            self.summary.out_of_order_fixes += 1
            return None
        maps = tuple(self._maps.values()) + tuple(
            PreparedMap(geometry=p.geometry, compiled=p.compiled, receive_unix_s=fix.time_unix_s)
            for p in self._static
        )
        spats = tuple({id(r): r for r in self._spats.values()}.values())
        evaluation, state = _evaluate(fix, maps, spats, state, self._config)
        self._states[vehicle] = (fix.time_unix_s, state)
        self.summary.vehicles.add(vehicle)
        reason = evaluation.reason.value
        self.summary.fixes_by_reason[reason] = self.summary.fixes_by_reason.get(reason, 0) + 1
        row: Row = {
            "vehicle_id": vehicle,
            "time_unix_s": round(fix.time_unix_s, 3),
            "log_file": source,
            "line": line,
            "time_utc": utc_iso(fix.time_unix_s),
            "lat_deg": fix.lat_deg,
            "lon_deg": fix.lon_deg,
            "heading_deg": fix.heading_deg,
        }
        row.update(evaluation_row(evaluation))
        return row

    def step(self, record: ReplayRecord) -> Row | None:
        if isinstance(record, FixRecord):
            return self._fix(record.vehicle_id, record.fix, record.source, record.line)
        if isinstance(record, VehicleDone):
            self._states.pop(record.vehicle_id, None)
            return None
        message = record.message
        if isinstance(message, MapData):
            self._map(message, record.receive_unix_s)
            return None
        if isinstance(message, Spat):
            self._spat(message, record.receive_unix_s)
            return None
        fix = fix_from_bsm(message, record.receive_unix_s)
        return self._fix(message.vehicle_id, fix, record.source, record.line)


def replay_records(
    records: Iterable[ReplayRecord],
    *,
    config: AppConfig,
    aliases: Mapping[int, int] | None = None,
    static_maps: Sequence[PreparedMap] = (),
    summary: LogReplaySummary | None = None,
    progress: TextIO | None = None,
    note_spats: bool = True,
) -> Iterator[Row]:
    """One row per evaluated fix, as the records (in time order) are consumed.

    A BSM may come as its :class:`LogRecord` or already made into a :class:`FixRecord`
    (the same row either way). A :class:`VehicleDone` after a vehicle's last record drops
    its state.

    ``summary`` (if given) accumulates what was seen; ``progress`` gets a progress line
    every :data:`PROGRESS_EVERY_RECORDS` records. ``note_spats=False`` leaves the SPaT
    ids and ages out of ``summary`` (:func:`note_spat`; a caller that noted them already,
    as the analysis's split does, saves the time); the rows are the same.
    """
    replayer = _Replayer(
        config,
        aliases or {},
        static_maps,
        summary if summary is not None else LogReplaySummary(),
        note_spats,
    )
    n = 0
    for n, record in enumerate(records, start=1):
        row = replayer.step(record)
        if row is not None:
            yield row
        if progress is not None and n % PROGRESS_EVERY_RECORDS == 0:
            progress.write(f"\rreplay: {n} records, {replayer.summary.fixes} fixes")
            progress.flush()
    if progress is not None and n >= PROGRESS_EVERY_RECORDS:
        progress.write(f"\rreplay: {n} records, {replayer.summary.fixes} fixes\n")


def add_log_arguments(parser: argparse.ArgumentParser) -> None:
    """The ``replay --log`` options (added by ``replay.add_replay_arguments``)."""
    parser.add_argument(
        "--log",
        nargs="+",
        metavar="FILE",
        help="log file(s): ODE JSON lines or KIND,<ms offset>,<json> lines (MAP, SPaT, BSM);"
        " replaces --spat and --drive",
    )
    parser.add_argument(
        "--strict", action="store_true", help="with --log: stop at the first bad record"
    )
    parser.add_argument(
        "--intersection-alias",
        action="append",
        default=[],
        metavar="SPAT_ID=MAP_ID",
        help="with --log: read SPaTs of intersection SPAT_ID as of MAP_ID (repeatable)",
    )


_FLOAT_COLUMNS: Final = frozenset(
    {
        "time_unix_s",
        "lat_deg",
        "lon_deg",
        "heading_deg",
        "remaining_s",
        "distance_m",
        "speed_mps",
        "min_speed_mps",
        "max_speed_mps",
        "time_to_green_s",
        "spat_age_s",
    }
)
_INT_COLUMNS: Final = frozenset(
    {"line", "intersection_id", "lane_id", "signal_group", "approach_state"}
)


def write_parquet(rows: Iterable[Row], path: str) -> int:
    """Rows to a Parquet file in batches (pyarrow, the ``parquet`` extra); the row count.

    At most :data:`_PARQUET_BATCH_ROWS` rows are held as dicts; each such batch becomes
    an Arrow record batch (columnar), and :data:`_PARQUET_ROW_GROUP_ROWS` rows of those
    are written as one row group (small row groups compress worse)."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    def arrow_type(name: str) -> object:
        if name in _FLOAT_COLUMNS:
            return pa.float64()
        if name in _INT_COLUMNS:
            return pa.int64()
        return pa.bool_() if name in ("warning", "coasting") else pa.string()

    writer = None
    batch: list[Row] = []
    group: list[Any] = []  # pyarrow RecordBatches of the row group being gathered
    group_rows = 0
    total = 0

    def columnar() -> None:
        nonlocal writer, group_rows
        if not batch:
            return
        if writer is None:
            schema = pa.schema([(name, arrow_type(name)) for name in batch[0]])
            writer = pq.ParquetWriter(path, schema)
        group.append(pa.RecordBatch.from_pylist(batch, schema=writer.schema))
        group_rows += len(batch)
        batch.clear()

    def write_group() -> None:
        nonlocal group_rows
        if writer is not None and group:
            table = pa.Table.from_batches(group, schema=writer.schema)
            writer.write_table(table, row_group_size=_PARQUET_ROW_GROUP_ROWS)
        group.clear()
        group_rows = 0

    try:
        for row in rows:
            batch.append(row)
            total += 1
            if len(batch) >= _PARQUET_BATCH_ROWS:
                columnar()
                if group_rows >= _PARQUET_ROW_GROUP_ROWS:
                    write_group()
        columnar()
        write_group()
    finally:
        if writer is not None:
            writer.close()
    return total


def run_log_replay(args: argparse.Namespace, *, out: TextIO, err: TextIO) -> int:
    """``replay --log``: 0 on success, 2 for unusable input (message on stderr)."""
    printed = 0

    def report(problem: LogProblem) -> None:
        nonlocal printed
        printed += 1
        if printed <= _MAX_PROBLEMS_PRINTED:
            err.write(f"glosa-core replay: skipped {problem}\n")

    try:
        if args.spat or args.drive:
            raise LogReplayInputError("--log replaces --spat and --drive: give one or the other")
        if args.format == "parquet" and not args.out:
            raise LogReplayInputError("--format parquet needs --out FILE")
        aliases = dict(parse_alias(a) for a in args.intersection_alias)
        static: tuple[PreparedMap, ...] = ()
        if args.map:
            from glosa_core.files import read_message_file

            decoded = read_message_file(args.map)
            if not isinstance(decoded.message, MapData):
                raise LogReplayInputError(f"{args.map}: not a MAP")
            static = prepare_map(decoded.message, receive_unix_s=0.0)
        config = AppConfig(
            max_spat_age_s=args.max_spat_age_s,
            yellow_s=args.yellow_s,
            lane_acquire_fixes=args.lane_acquire_fixes,
        )
        for path in args.log:
            with open(path, "rb"):
                pass  # fail early, naming the file, before any output
        reader = LogReader(strict=args.strict, on_problem=report)
        summary = LogReplaySummary(counts=reader.counts)
        records = in_time_order([reader.read(p) for p in args.log])
        rows = replay_records(
            records,
            config=config,
            aliases=aliases,
            static_maps=static,
            summary=summary,
            progress=err if err.isatty() else None,
        )
        if args.format == "parquet":
            write_parquet(rows, args.out)
        else:
            target = open(args.out, "w", encoding="utf-8", newline="") if args.out else None  # noqa: SIM115
            try:
                stream = target if target is not None else out
                if args.format == "csv":
                    write_csv(rows, stream)
                else:
                    for row in rows:
                        stream.write(json.dumps(row) + "\n")
            finally:
                if target is not None:
                    target.close()
    except ImportError as exc:
        err.write(f"glosa-core replay: --format parquet needs pyarrow (the parquet extra): {exc}\n")
        return 2
    except (GlosaError, OSError) as exc:
        err.write(f"glosa-core replay: {exc}\n")
        return 2
    if printed > _MAX_PROBLEMS_PRINTED:
        err.write(f"glosa-core replay: {printed - _MAX_PROBLEMS_PRINTED} more skipped\n")
    for line in summary.lines():
        err.write(f"summary: {line}\n")
    return 0
