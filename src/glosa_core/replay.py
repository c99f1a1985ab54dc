"""``glosa-core replay``: a recorded drive against a MAP and SPaT, step by step (it does I/O).

The drive is a UTF-8 CSV file with a header naming at least ``time``, ``lat``, ``lon``,
``speed`` and ``heading`` (any order, any case, extra columns ignored): ``time`` in UNIX
seconds or ISO 8601 (``2024-12-10T17:34:40.359Z``), in the years 1970 to 2999 (UNIX s
``[0, 32503680000)``, the receive times glosa_core takes); ``lat``/``lon`` in WGS-84
degrees, ``speed`` in m/s, ``heading`` in degrees clockwise from true north in
``[0, 360]`` (360 is north, as some receivers write it; empty: unknown). Each row becomes a
:class:`~glosa_core.app.Fix` and one call of :func:`~glosa_core.app.evaluate`; the output
has one row per fix (CSV or JSON).

MAP: one file in any supported form; it is taken as held, and fresh, for the whole drive
(an RSU rebroadcasts it every second). SPaT: one or more files in any supported form. The
receive time of each is its ODE envelope's ``odeReceivedAt``
(``DecodedMessage.received_at_unix_s``) or, for a single file, ``--spat-time``; a fix
uses the newest SPaT received at or before it. One SPaT is a snapshot: fixes more than
``--max-spat-age-s`` (default 1 s, as ``AppConfig``) after its message time get the
reason ``spat-stale``; lane and distance are reported regardless.

Unusable input raises :class:`ReplayInputError` naming the flag, the file and the line
(``glosa-core`` prints it as one line and exits with 2). The output file (``--out``) is
opened once every input has been read, before the run.
"""

from __future__ import annotations

import argparse
import bisect
import csv
import datetime as dt
import io
import json
import sys
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import Final, TextIO, final

from glosa_core._command import CliError, naming, open_output, reason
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
from glosa_core.readers import DecodedMessage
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
_COLUMN_OF: Final = {  # Fix's parameters by the drive CSV's column names
    "time_unix_s": "time",
    "lat_deg": "lat",
    "lon_deg": "lon",
    "speed_mps": "speed",
    "heading_deg": "heading",
}
_MAX_UNIX_S: Final = 32503680000.0  # 3000-01-01T00:00:00Z: the years 1970 to 2999
_FULL_CIRCLE_DEG: Final = 360.0
_FLAG_OF: Final = {  # AppConfig's parameters by their flags
    "max_spat_age_s": "--max-spat-age-s",
    "yellow_s": "--yellow-s",
    "lane_acquire_fixes": "--lane-acquire-fixes",
}


class ReplayInputError(CliError, ValueError):
    """A replay input file or flag cannot be used (the message names it, and the line)."""


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class DriveRow:
    """One row of a recorded drive, with its line number in the CSV file."""

    line: int
    fix: Fix


def parse_time(text: str) -> float:
    """UNIX seconds from a number or an ISO 8601 time (naive times are UTC), in the years
    1970 to 2999.

    >>> parse_time("1733852080.359"), parse_time("2024-12-10T17:34:40.359Z")
    (1733852080.359, 1733852080.359)
    >>> parse_time("1e300")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    glosa_core.replay.ReplayInputError: time '1e300': outside the years 1970 to 2999 ...
    """
    s = text.strip()
    try:
        unix_s = float(s)
    except ValueError:
        unix_s = _iso_time(text)
    if not 0.0 <= unix_s < _MAX_UNIX_S:  # also refuses nan
        raise ReplayInputError(
            f"time {text!r}: outside the years 1970 to 2999 (UNIX s 0 to {_MAX_UNIX_S:.0f})"
        )
    return unix_s


def _iso_time(text: str) -> float:
    try:
        moment = dt.datetime.fromisoformat(text.strip())
        if moment.tzinfo is None:
            moment = moment.replace(tzinfo=dt.UTC)
        return round(moment.timestamp(), 6)
    except (ValueError, OverflowError):  # years 0 and 10000 are not ISO 8601 to Python
        raise ReplayInputError(f"time {text!r}: not UNIX seconds or ISO 8601") from None


def _number(column: str, text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise ReplayInputError(f"{column} {text!r}: not a number") from None


def _heading(text: str) -> float | None:
    """Degrees in ``[0, 360)`` from a cell in ``[0, 360]`` (empty: unknown)."""
    if not text:
        return None
    deg = _number("heading", text)
    if not 0.0 <= deg <= _FULL_CIRCLE_DEG:  # also refuses nan; inf is reported as inf
        raise ReplayInputError(f"heading must be degrees in [0, 360], got {deg!r}")
    return 0.0 if deg == _FULL_CIRCLE_DEG else deg + 0.0  # 360 is north; -0.0 becomes 0.0


def _records(text: str, source: str) -> Iterator[tuple[int, list[str]]]:
    """(line number, cells) of each CSV record; a record the csv module refuses (a field
    past its size limit, say) is a ReplayInputError naming the line."""
    reader = csv.reader(io.StringIO(text, newline=""))
    while True:
        try:
            cells = next(reader)
        except StopIteration:
            return
        except csv.Error as exc:
            raise ReplayInputError(f"{source} line {reader.line_num}: {exc}") from None
        yield reader.line_num, cells


def read_drive(text: str, *, source: str = "drive") -> list[DriveRow]:
    """The fixes of a drive CSV (see the module docstring).

    >>> rows = read_drive("time,lat,lon,speed,heading\\n1733852080.0,40.0,-83.0,5.5,90\\n")
    >>> rows[0].fix.speed_mps, rows[0].fix.heading_deg
    (5.5, 90.0)
    >>> read_drive("time,lat,lon,speed,heading\\n1733852080.0,40.0\\n", source="d.csv")
    Traceback (most recent call last):
    ...
    glosa_core.replay.ReplayInputError: d.csv line 2: 2 cells, no lon, speed, heading
    """
    records = _records(text, source)
    first = next(records, None)
    if first is None:
        raise ReplayInputError(f"{source}: empty, expected a header {','.join(_COLUMNS)}")
    names = [h.strip().lower() for h in first[1]]
    missing = [c for c in _COLUMNS if c not in names]
    if missing:
        raise ReplayInputError(f"{source}: header lacks {', '.join(missing)}")
    col = {c: names.index(c) for c in _COLUMNS}
    rows: list[DriveRow] = []
    for line, cells in records:
        if not any(c.strip() for c in cells):
            continue
        try:
            fix = _fix(cells, col)
        except GlosaError as exc:
            raise ReplayInputError(f"{source} line {line}: {exc}") from None
        rows.append(DriveRow(line=line, fix=fix))
    return rows


def _fix(cells: Sequence[str], col: dict[str, int]) -> Fix:
    short = [c for c in _COLUMNS if col[c] >= len(cells)]
    if short:
        raise ReplayInputError(f"{len(cells)} cells, no {', '.join(short)}")
    get = {c: cells[i].strip() for c, i in col.items()}
    with naming(_COLUMN_OF):
        return Fix(
            time_unix_s=parse_time(get["time"]),
            lat_deg=_number("lat", get["lat"]),
            lon_deg=_number("lon", get["lon"]),
            speed_mps=_number("speed", get["speed"]),
            heading_deg=_heading(get["heading"]),
        )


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
    received at or before it (none: reason ``no-spat``). ``progress`` gets a progress bar
    when the drive has at least :data:`PROGRESS_MIN_FIXES` fixes.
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
    add_log_arguments(parser)  # --log, --strict, --intersection-alias (replay_log)
    parser.add_argument("--out", metavar="FILE", help="write the output here (default stdout)")


def _message(path: str, flag: str) -> DecodedMessage:
    """Read one message file; a file that cannot be read or decoded names the flag."""
    try:
        return read_message_file(path)
    except (GlosaError, OSError) as exc:
        raise ReplayInputError(f"{flag} {path}: {reason(exc)}") from None


def _map(path: str) -> MapData:
    decoded = _message(path, "--map")
    if not isinstance(decoded.message, MapData):
        raise ReplayInputError(f"--map {path}: a SPaT, expected a MAP")
    return decoded.message


def _flag_time(text: str, flag: str) -> float:
    try:
        return parse_time(text)
    except ReplayInputError as exc:
        raise ReplayInputError(f"{flag}: {exc}") from None


def _spats(paths: Sequence[str], spat_time: str | None) -> list[ReceivedSpat]:
    if spat_time is not None and len(paths) != 1:
        raise ReplayInputError("--spat-time applies to a single --spat file only")
    given = None if spat_time is None else _flag_time(spat_time, "--spat-time")
    out: list[ReceivedSpat] = []
    for path in paths:
        decoded = _message(path, "--spat")
        if not isinstance(decoded.message, Spat):
            raise ReplayInputError(f"--spat {path}: a MAP, expected a SPaT")
        try:
            if given is not None:
                receive = given
            elif decoded.received_at_unix_s is not None:
                receive = decoded.received_at_unix_s
            else:
                raise ReplayInputError("no receive time (no ODE envelope); give --spat-time")
            out.append(ReceivedSpat(spat=decoded.message, receive_unix_s=receive))
        except GlosaError as exc:
            raise ReplayInputError(f"--spat {path}: {exc}") from None
    return out


def _drive(path: str) -> list[DriveRow]:
    """The drive CSV's fixes; unreadable or non-UTF-8 bytes name the file and the line."""
    try:
        with open(path, "rb") as handle:
            data = handle.read()
    except OSError as exc:
        raise ReplayInputError(f"--drive {path}: {reason(exc)}") from None
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        raise ReplayInputError(
            f"--drive {path} line {line}: byte 0x{data[exc.start]:02x} is not UTF-8 text"
        ) from None
    return read_drive(text, source=f"--drive {path}")


def _write(rows: Sequence[Row], output_format: str, stream: TextIO) -> None:
    if output_format == "csv":
        write_csv(rows, stream)
    else:
        json.dump({"fixes": rows}, stream, indent=1)
        stream.write("\n")


def run_replay(args: argparse.Namespace, *, out: TextIO, err: TextIO | None = None) -> int:
    """The ``replay`` subcommand; 0 on success.

    Every input is read and checked first, then ``--out`` is opened, then the drive runs.

    Raises
    ------
    ReplayInputError
        An input file, a line of it, or a flag cannot be used; the message names it
        (``glosa-core`` prints it as one line and exits with 2).
    """
    err = sys.stderr if err is None else err
    if args.log:
        return run_log_replay(args, out=out, err=err)
    if not (args.map and args.spat and args.drive) or args.format == "parquet":
        raise ReplayInputError("give --map, --spat and --drive (csv or json), or --log")
    map_message = _map(args.map)
    spats = _spats(args.spat, args.spat_time)
    drive = _drive(args.drive)
    with naming(_FLAG_OF):
        config = AppConfig(
            max_spat_age_s=args.max_spat_age_s,
            yellow_s=args.yellow_s,
            lane_acquire_fixes=args.lane_acquire_fixes,
        )
    target = open_output(args.out, "--out") if args.out else None
    try:
        rows = replay(drive, map_message, spats, config=config, progress=err)
        _write(rows, args.format, target if target is not None else out)
    finally:
        if target is not None:
            target.close()
    return 0
