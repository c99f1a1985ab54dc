"""``glosa-core replay``: a recorded drive against a MAP and SPaT, step by step (it does I/O).

The drive is a CSV file with a header naming at least ``time``, ``lat``, ``lon``,
``speed`` and ``heading`` (any order, any case, extra columns ignored): ``time`` in UNIX
seconds or ISO 8601 (``2024-12-10T17:34:40.359Z``), ``lat``/``lon`` in WGS-84 degrees,
``speed`` in m/s, ``heading`` in degrees clockwise from true north (empty: unknown). Each
row becomes a :class:`~glosa_core.app.Fix` and one call of
:func:`~glosa_core.app.evaluate`; the output has one row per fix (CSV or JSON).

MAP: one file in any supported form; it is taken as held, and fresh, for the whole drive
(an RSU rebroadcasts it every second). SPaT: one or more files in any supported form. The
receive time of each is its ODE envelope's ``odeReceivedAt``
(``DecodedMessage.received_at_unix_s``) or, for a single file, ``--spat-time``; a fix
uses the newest SPaT received at or before it. One SPaT is a snapshot: fixes more than
``--max-spat-age-s`` (default 1 s, as ``AppConfig``) after its message time get the
reason ``spat-stale``; lane and distance are reported regardless.
"""

from __future__ import annotations

import argparse
import bisect
import csv
import datetime as dt
import json
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Final, TextIO, final

from glosa_core.app import (
    AppConfig,
    AppState,
    Fix,
    PreparedMap,
    ReceivedSpat,
    evaluate,
    prepare_map,
)
from glosa_core.errors import GlosaError
from glosa_core.files import read_message_file
from glosa_core.mapdata import MapData
from glosa_core.replay_log import add_log_arguments, run_log_replay
from glosa_core.sim.output import Row, evaluation_row, utc_iso, write_csv
from glosa_core.spat import Spat

__all__ = [
    "PROGRESS_MIN_FIXES",
    "DriveRow",
    "ReplayInputError",
    "add_replay_arguments",
    "parse_time",
    "read_drive",
    "replay",
    "run_replay",
]

PROGRESS_MIN_FIXES: Final = 1000  # drives at least this long show a progress bar on stderr
_PROGRESS_WIDTH: Final = 30
_COLUMNS: Final = ("time", "lat", "lon", "speed", "heading")


class ReplayInputError(GlosaError, ValueError):
    """A replay input file cannot be used (the message names the file and line)."""


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class DriveRow:
    """One row of a recorded drive, with its line number in the CSV file."""

    line: int
    fix: Fix


def parse_time(text: str) -> float:
    """UNIX seconds from a number or an ISO 8601 time (naive times are UTC).

    >>> parse_time("1733852080.359"), parse_time("2024-12-10T17:34:40.359Z")
    (1733852080.359, 1733852080.359)
    """
    s = text.strip()
    try:
        return float(s)
    except ValueError:
        pass
    try:
        moment = dt.datetime.fromisoformat(s)
    except ValueError:
        raise ReplayInputError(f"time {text!r}: not UNIX seconds or ISO 8601") from None
    if moment.tzinfo is None:
        moment = moment.replace(tzinfo=dt.UTC)
    return round(moment.timestamp(), 6)


def read_drive(text: str, *, source: str = "drive") -> list[DriveRow]:
    """The fixes of a drive CSV (see the module docstring).

    >>> rows = read_drive("time,lat,lon,speed,heading\\n1733852080.0,40.0,-83.0,5.5,90\\n")
    >>> rows[0].fix.speed_mps, rows[0].fix.heading_deg
    (5.5, 90.0)
    """
    reader = csv.reader(text.splitlines())
    header = next(reader, None)
    if header is None:
        raise ReplayInputError(f"{source}: empty, expected a header {','.join(_COLUMNS)}")
    names = [h.strip().lower() for h in header]
    missing = [c for c in _COLUMNS if c not in names]
    if missing:
        raise ReplayInputError(f"{source}: header lacks {', '.join(missing)}")
    col = {c: names.index(c) for c in _COLUMNS}
    rows: list[DriveRow] = []
    for line, cells in enumerate(reader, start=2):
        if not any(c.strip() for c in cells):
            continue
        try:
            get = {c: cells[i].strip() for c, i in col.items()}
            heading = float(get["heading"]) % 360.0 if get["heading"] else None
            fix = Fix(
                time_unix_s=parse_time(get["time"]),
                lat_deg=float(get["lat"]),
                lon_deg=float(get["lon"]),
                speed_mps=float(get["speed"]),
                heading_deg=heading,
            )
        except (IndexError, ValueError) as exc:
            raise ReplayInputError(f"{source} line {line}: {exc}") from None
        rows.append(DriveRow(line=line, fix=fix))
    return rows


class _Progress:
    """A one-line progress bar on a text stream (``\\r`` updates, one per percent)."""

    __slots__ = ("_last", "_stream", "_total")

    def __init__(self, total: int, stream: TextIO) -> None:
        self._total = total
        self._stream = stream
        self._last = -1

    def update(self, done: int) -> None:
        pct = 100 * done // self._total
        if pct == self._last:
            return
        self._last = pct
        filled = _PROGRESS_WIDTH * done // self._total
        bar = "#" * filled + "-" * (_PROGRESS_WIDTH - filled)
        self._stream.write(f"\rreplay [{bar}] {pct:3d}% {done}/{self._total}")
        if done == self._total:
            self._stream.write("\n")
        self._stream.flush()


def replay(
    drive: Sequence[DriveRow],
    map_message: MapData,
    spats: Sequence[ReceivedSpat],
    *,
    config: AppConfig,
    progress: TextIO | None = None,
) -> list[Row]:
    """One output row per fix: the fix and its Evaluation.

    The MAP is held as freshly received at every fix; each fix uses the newest SPaT
    received at or before it (none yet: reason ``spat-not-received-yet``). ``progress``
    gets a progress bar when the drive has at least :data:`PROGRESS_MIN_FIXES` fixes.
    """
    compiled = prepare_map(map_message, receive_unix_s=0.0)
    ordered = sorted(spats, key=lambda r: r.receive_unix_s)
    receive_times = [r.receive_unix_s for r in ordered]
    bar = (
        _Progress(len(drive), progress)
        if progress is not None and len(drive) >= PROGRESS_MIN_FIXES
        else None
    )
    state = AppState()
    out: list[Row] = []
    for n, row in enumerate(drive, start=1):
        fix = row.fix
        maps = tuple(
            PreparedMap(geometry=p.geometry, compiled=p.compiled, receive_unix_s=fix.time_unix_s)
            for p in compiled
        )
        k = bisect.bisect_right(receive_times, fix.time_unix_s)
        held = (ordered[k - 1],) if k > 0 else ()
        evaluation, state = evaluate(fix, maps, held, state, config)
        record: Row = {
            "line": row.line,
            "time_unix_s": round(fix.time_unix_s, 3),
            "time_utc": utc_iso(fix.time_unix_s),
            "lat_deg": fix.lat_deg,
            "lon_deg": fix.lon_deg,
            "heading_deg": fix.heading_deg,
        }
        record.update(evaluation_row(evaluation))
        out.append(record)
        if bar is not None:
            bar.update(n)
    return out


def add_replay_arguments(parser: argparse.ArgumentParser) -> None:
    """The ``replay`` subcommand's options."""
    parser.add_argument("--map", metavar="FILE", help="MAP file, any supported form")
    parser.add_argument(
        "--spat",
        action="append",
        metavar="FILE",
        help="SPaT file, any supported form (repeatable: a log of SPaTs)",
    )
    parser.add_argument("--drive", metavar="CSV", help="drive CSV: time, lat, lon, speed, heading")
    parser.add_argument(
        "--spat-time",
        metavar="TIME",
        help="receive time of a single SPaT without an ODE envelope (UNIX s or ISO 8601)",
    )
    parser.add_argument(
        "--max-spat-age-s",
        type=float,
        default=AppConfig().max_spat_age_s,
        metavar="S",
        help="oldest SPaT used, s (default 1, as AppConfig)",
    )
    parser.add_argument(
        "--lane-acquire-fixes",
        type=int,
        default=AppConfig().lane_acquire_fixes,
        metavar="N",
        help="fixes in a row a lane must match before it is held (default 3, as AppConfig;"
        " 1 for sparse logs)",
    )
    parser.add_argument(
        "--yellow-s",
        type=float,
        metavar="S",
        help="yellow duration for equation (1), s (default: learned from yellows seen)",
    )
    parser.add_argument(
        "--format",
        choices=["csv", "json", "parquet"],
        default="csv",
        help="output format (with --log: json is JSON lines; parquet needs pyarrow)",
    )
    parser.add_argument("--out", metavar="FILE", help="write the output here (default stdout)")
    add_log_arguments(parser)  # --log, --strict, --intersection-alias (replay_log)


def _spats(paths: Sequence[str], spat_time: str | None) -> list[ReceivedSpat]:
    if spat_time is not None and len(paths) != 1:
        raise ReplayInputError("--spat-time applies to a single --spat file only")
    out: list[ReceivedSpat] = []
    for path in paths:
        decoded = read_message_file(path)
        if not isinstance(decoded.message, Spat):
            raise ReplayInputError(f"{path}: a MAP, expected a SPaT")
        if spat_time is not None:
            receive = parse_time(spat_time)
        elif decoded.received_at_unix_s is not None:
            receive = decoded.received_at_unix_s
        else:
            raise ReplayInputError(f"{path}: no receive time (no ODE envelope); give --spat-time")
        out.append(ReceivedSpat(spat=decoded.message, receive_unix_s=receive))
    return out


def run_replay(args: argparse.Namespace, *, out: TextIO, err: TextIO | None = None) -> int:
    """The ``replay`` subcommand: 0 on success, 2 for unusable input (message on stderr)."""
    err = sys.stderr if err is None else err
    if args.log:
        return run_log_replay(args, out=out, err=err)
    try:
        if not (args.map and args.spat and args.drive) or args.format == "parquet":
            raise ReplayInputError("give --map, --spat and --drive (csv or json), or --log")
        decoded = read_message_file(args.map)
        if not isinstance(decoded.message, MapData):
            raise ReplayInputError(f"{args.map}: a SPaT, expected a MAP")
        spats = _spats(args.spat, args.spat_time)
        with open(args.drive, encoding="utf-8-sig") as handle:
            drive = read_drive(handle.read(), source=args.drive)
        config = AppConfig(
            max_spat_age_s=args.max_spat_age_s,
            yellow_s=args.yellow_s,
            lane_acquire_fixes=args.lane_acquire_fixes,
        )
        rows = replay(drive, decoded.message, spats, config=config, progress=err)
    except (GlosaError, OSError) as exc:
        err.write(f"glosa-core replay: {exc}\n")
        return 2
    target = open(args.out, "w", encoding="utf-8", newline="") if args.out else None  # noqa: SIM115
    try:
        stream = target if target is not None else out
        if args.format == "csv":
            write_csv(rows, stream)
        else:
            json.dump({"fixes": rows}, stream, indent=1)
            stream.write("\n")
    finally:
        if target is not None:
            target.close()
    return 0
