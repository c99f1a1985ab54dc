"""Log readers: files of many MAP, SPaT and BSM messages, streamed (it does I/O).

Two line formats, recognised line by line (a file may mix them):

* **ODE JSON lines**: one ODE envelope (``{"metadata": ..., "payload": ...}``, schema 6
  or 8) per line, MAP, SPaT and BSM mixed. The receive time is the envelope's
  ``metadata.odeReceivedAt``; a line without one is refused (``no-receive-time``). Any
  other JSON form :func:`~glosa_core.readers.read_message` accepts is read too, but
  only an ODE envelope carries a receive time.
* **Script lines** ``KIND,<ms offset>,<json>`` (KIND ``MAP``, ``SPAT`` or ``BSM``), as in
  the ODE conflict monitor's test scripts: the JSON is an ODE envelope whose metadata
  holds template placeholders (``"@ISO_DATE_TIME@"``), so only its ``payload`` is read.
  The receive time is ``script_start_unix_s + offset / 1000``.

A roadside unit repeats its MAP, unchanged, at 1 Hz: a MAP line whose ODE payload
(``dataType`` and ``data``) is the same JSON value as one of the last
:data:`MAP_MEMO_ENTRIES` MAPs the reader decoded is not decoded again but read as that
MAP's object (its envelope's metadata is still read and checked). The decoders are pure
functions of the payload, so the records are those of decoding every line; a MAP that
failed to decode is not remembered, so its repeats fail the same way. Likewise a SPaT
repeats most of its movements from one message to the next: a movement whose JSON tree is
that of one of the last :data:`MOVEMENT_MEMO_ENTRIES` distinct movements decoded is read
as that movement's object.

Blank lines are skipped and counted. Memory is bounded: a file is read one line at a
time, and a line longer than ``max_line_bytes`` is refused (``line-too-long``) without
being held. A bad record is reported (``on_problem``), counted by kind and reason in
:class:`LogCounts`, and skipped; with ``strict=True`` the first one raises
:class:`LogRecordError` instead. Nothing is dropped silently: every non-blank line is
either a :class:`LogRecord` or a counted :class:`LogProblem`.

Example
-------
>>> import json
>>> spat = {"intersections": [{"id": {"id": 7}, "revision": 0, "status": {"off": False},
...     "states": [{"signalGroup": 2, "state-time-speed": [{"eventState": "STOP_AND_REMAIN"}]}]}]}
>>> line = "SPAT,1500," + json.dumps({"metadata": {}, "payload": {"data": spat}})
>>> reader = LogReader()
>>> records = list(reader.read_lines(["", line, "SPAT,x,{}"], source="demo.csv"))
>>> records[0].kind, records[0].receive_unix_s, records[0].where
(<MessageKind.SPAT: 'SPAT'>, 1.5, 'demo.csv:2')
>>> reader.counts.read_by_kind, reader.counts.skipped_by_reason, reader.counts.blank_lines
({'SPAT': 1}, {'not-a-record': 1}, 1)
"""

from __future__ import annotations

import enum
import json
import os
import re
from collections.abc import Callable, Generator, Iterable, Mapping
from dataclasses import dataclass, field
from typing import Final, final

from glosa_core._check import check_finite, check_int
from glosa_core.bsm import BasicSafetyMessage
from glosa_core.edition import DEFAULT_EDITION, J2735Edition
from glosa_core.errors import DecodeError, GlosaError, InvalidInputError
from glosa_core.mapdata import MapData
from glosa_core.readers import DEFAULT_MAX_INPUT_BYTES, MessageForm, _read_tree
from glosa_core.readers._build import Dialect, Memo
from glosa_core.readers._envelope import read_ode_metadata
from glosa_core.spat import MovementState, Spat

__all__ = [
    "DEFAULT_MAX_LINE_BYTES",
    "MAP_MEMO_ENTRIES",
    "MAX_PROBLEMS_KEPT",
    "MOVEMENT_MEMO_ENTRIES",
    "LogCounts",
    "LogProblem",
    "LogReader",
    "LogRecord",
    "LogRecordError",
    "MessageKind",
    "SkipReason",
]

DEFAULT_MAX_LINE_BYTES: Final = DEFAULT_MAX_INPUT_BYTES
"""Longest line read, bytes (4 MiB, the readers' input bound)."""
MAX_PROBLEMS_KEPT: Final = 1000
"""Problems kept in :attr:`LogCounts.problems` (all are counted)."""
MAP_MEMO_ENTRIES: Final = 64
"""Distinct MAP bodies a :class:`LogReader` remembers decoded (the most recently read)."""
MOVEMENT_MEMO_ENTRIES: Final = 4096
"""Distinct SPaT movements (MovementState trees) a :class:`LogReader` remembers decoded
(the most recently read). A few are alive at a time per signal group of each intersection
in the log; where more are, the memo misses and the key (a ``repr`` of the tree) is made
for nothing. A city of 300 intersections of 8 signal groups, read through one reader,
keeps about 2 400 alive."""

_SCRIPT_LINE: Final = re.compile(r"([A-Za-z]+),([0-9]{1,15}),")
_CHUNK_BYTES: Final = 1 << 16  # read size while discarding the rest of a too-long line


@enum.unique
class MessageKind(enum.Enum):
    """The kind of message a log record holds."""

    MAP = "MAP"
    SPAT = "SPAT"
    BSM = "BSM"


@enum.unique
class SkipReason(enum.Enum):
    """Why a log line was skipped."""

    LINE_TOO_LONG = "line-too-long"
    NOT_UTF8 = "not-utf8"
    NOT_A_RECORD = "not-a-record"  # neither JSON nor KIND,<ms>,<json>
    UNKNOWN_KIND = "unknown-kind"  # a script line of another KIND
    DECODE_ERROR = "decode-error"  # the message is malformed (DecodeError)
    KIND_MISMATCH = "kind-mismatch"  # the script KIND is not the message's
    NO_RECEIVE_TIME = "no-receive-time"  # JSON without odeReceivedAt


def _kind_of(message: MapData | Spat | BasicSafetyMessage) -> MessageKind:
    if isinstance(message, MapData):
        return MessageKind.MAP
    return MessageKind.SPAT if isinstance(message, Spat) else MessageKind.BSM


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class LogRecord:
    """One message of a log, where it came from and when it was received."""

    source: str
    line: int
    kind: MessageKind
    message: MapData | Spat | BasicSafetyMessage
    receive_unix_s: float
    form: MessageForm

    def __post_init__(self) -> None:
        check_int("line", self.line, 1, 1 << 62)
        check_finite("receive_unix_s", self.receive_unix_s)
        if _kind_of(self.message) is not self.kind:
            raise InvalidInputError(
                "kind", f"the message's kind {_kind_of(self.message)}", self.kind
            )

    @property
    def where(self) -> str:
        """``file:line``."""
        return f"{self.source}:{self.line}"


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class LogProblem:
    """A skipped log line: where, the kind if known, why, and the field path."""

    source: str
    line: int
    kind: str
    reason: SkipReason
    path: str
    detail: str

    def __str__(self) -> str:
        return f"{self.source}:{self.line}: {self.kind} {self.reason.value}: {self.detail}"


@final
class LogRecordError(GlosaError, ValueError):
    """A bad log record in strict mode: :attr:`problem` says where (``file:line``), the
    field path and why; the message reads ``file:line: KIND reason: detail``."""

    __slots__ = ("problem",)

    def __init__(self, problem: LogProblem) -> None:
        self.problem = problem
        super().__init__(str(problem))


@dataclass(slots=True)
class LogCounts:
    """What a :class:`LogReader` read and skipped (accumulates over its reads)."""

    read_by_kind: dict[str, int] = field(default_factory=dict)
    skipped_by_kind: dict[str, int] = field(default_factory=dict)
    skipped_by_reason: dict[str, int] = field(default_factory=dict)
    blank_lines: int = 0
    problems: list[LogProblem] = field(default_factory=list)

    @property
    def read(self) -> int:
        """Records read."""
        return sum(self.read_by_kind.values())

    @property
    def skipped(self) -> int:
        """Lines skipped (blank lines not included)."""
        return sum(self.skipped_by_reason.values())


def _bump(counter: dict[str, int], key: str) -> None:
    counter[key] = counter.get(key, 0) + 1


def _reject_constant(name: str) -> object:
    raise ValueError(f"{name} is not a JSON number")


def _guess_kind(tree: Mapping[str, object]) -> str:
    """The kind named by an ODE payload's dataType, for counting a bad record."""
    payload = tree.get("payload")
    data_type = payload.get("dataType") if isinstance(payload, Mapping) else None
    if isinstance(data_type, str):
        for kind in ("MAP", "SPAT", "BSM"):
            if data_type.upper().endswith(kind):
                return kind
    return "unknown"


def _map_payload_key(tree: Mapping[str, object], form: MessageForm | None) -> str | None:
    """The text that decides what an ODE envelope's MAP decodes to: its payload's
    ``dataType`` and ``data``, as ``json.dumps`` writes them (``None`` for any other form).

    The tree comes from ``json.loads`` (string keys, JSON values), on which ``json.dumps``
    is one-to-one: equal texts are equal payloads, so they decode alike.
    """
    if form not in (None, MessageForm.ODE_JSON) or "metadata" not in tree:
        return None
    payload = tree.get("payload")
    if not isinstance(payload, Mapping):
        return None
    try:
        return json.dumps([payload.get("dataType"), payload.get("data")], separators=(",", ":"))
    except (TypeError, ValueError):  # not a JSON tree: decoded as it is, every time
        return None


class LogReader:
    """Streams the records of log files (see the module docstring).

    Parameters
    ----------
    strict : bool
        Raise :class:`LogRecordError` at the first bad record (default: skip and count).
    edition : J2735Edition
        Passed to :func:`~glosa_core.readers.read_message`.
    max_line_bytes : int
        Longest line read, bytes; ``1 .. 2**40``.
    script_start_unix_s : float
        The time of offset 0 of script lines, UNIX s (default 0).
    map_memo_entries : int
        Distinct MAP payloads remembered decoded (module docstring), ``0 .. 2**20``;
        default :data:`MAP_MEMO_ENTRIES`, 0 decodes every line.
    movement_memo_entries : int
        Distinct SPaT movements remembered decoded, ``0 .. 2**20``; default
        :data:`MOVEMENT_MEMO_ENTRIES`, 0 decodes every movement.
    on_problem : callable, optional
        Called with each :class:`LogProblem` as it is found (e.g. to print it).
    """

    __slots__ = (
        "_edition",
        "_maps",
        "_max_line",
        "_movements",
        "_on_problem",
        "_start",
        "_strict",
        "counts",
    )

    def __init__(
        self,
        *,
        strict: bool = False,
        edition: J2735Edition = DEFAULT_EDITION,
        max_line_bytes: int = DEFAULT_MAX_LINE_BYTES,
        script_start_unix_s: float = 0.0,
        map_memo_entries: int = MAP_MEMO_ENTRIES,
        movement_memo_entries: int = MOVEMENT_MEMO_ENTRIES,
        on_problem: Callable[[LogProblem], None] | None = None,
    ) -> None:
        if not isinstance(edition, J2735Edition):
            raise InvalidInputError("edition", "a J2735Edition", edition)
        self._strict = bool(strict)
        self._edition = edition
        self._max_line = check_int("max_line_bytes", max_line_bytes, 1, 1 << 40)
        self._start = check_finite("script_start_unix_s", script_start_unix_s)
        map_entries = check_int("map_memo_entries", map_memo_entries, 0, 1 << 20)
        self._on_problem = on_problem
        # payload text -> its MAP; movement tree -> its MovementState (None: off)
        self._maps: Memo[MapData] | None = Memo(map_entries) if map_entries else None
        entries = check_int("movement_memo_entries", movement_memo_entries, 0, 1 << 20)
        self._movements: Memo[MovementState] | None = Memo(entries) if entries else None
        self.counts = LogCounts()

    # ------------------------------------------------------------------ problems

    def _problem(
        self, source: str, line: int, kind: str, reason: SkipReason, path: str, detail: str
    ) -> None:
        problem = LogProblem(
            source=source, line=line, kind=kind, reason=reason, path=path, detail=detail[:200]
        )
        if self._strict:
            raise LogRecordError(problem)
        _bump(self.counts.skipped_by_kind, kind)
        _bump(self.counts.skipped_by_reason, reason.value)
        if len(self.counts.problems) < MAX_PROBLEMS_KEPT:
            self.counts.problems.append(problem)
        if self._on_problem is not None:
            self._on_problem(problem)

    # ------------------------------------------------------------------ reading

    def read(self, path: str | os.PathLike[str]) -> Generator[LogRecord, None, None]:
        """The records of one log file, in file order (opened lazily, closed at the end)."""
        source = os.fspath(path)
        with open(path, "rb") as handle:
            number = 0
            while True:
                raw = handle.readline(self._max_line + 1)
                if not raw:
                    return
                number += 1
                if len(raw) > self._max_line and not raw.endswith(b"\n"):
                    while raw and not raw.endswith(b"\n"):  # discard the rest of the line
                        raw = handle.readline(_CHUNK_BYTES)
                    self._problem(
                        source,
                        number,
                        "unknown",
                        SkipReason.LINE_TOO_LONG,
                        "",
                        f"longer than {self._max_line} bytes",
                    )
                    continue
                try:
                    text = raw.decode("utf-8-sig" if number == 1 else "utf-8")
                except UnicodeDecodeError as exc:
                    self._problem(source, number, "unknown", SkipReason.NOT_UTF8, "", str(exc))
                    continue
                record = self._line(text, source, number)
                if record is not None:
                    yield record

    def read_lines(
        self, lines: Iterable[str], *, source: str = "log"
    ) -> Generator[LogRecord, None, None]:
        """The records of lines already in memory (numbered from 1)."""
        for number, text in enumerate(lines, start=1):
            if len(text) > self._max_line:
                self._problem(
                    source,
                    number,
                    "unknown",
                    SkipReason.LINE_TOO_LONG,
                    "",
                    f"longer than {self._max_line} characters",
                )
                continue
            record = self._line(text, source, number)
            if record is not None:
                yield record

    def _line(self, text: str, source: str, number: int) -> LogRecord | None:
        stripped = text.strip()
        if not stripped:
            self.counts.blank_lines += 1
            return None
        script = _SCRIPT_LINE.match(stripped)
        if script is not None:
            return self._script(script, stripped, source, number)
        if stripped.startswith("{"):
            return self._json(stripped, source, number)
        self._problem(
            source,
            number,
            "unknown",
            SkipReason.NOT_A_RECORD,
            "",
            f"neither JSON nor KIND,<ms offset>,<json>: {stripped[:40]!r}",
        )
        return None

    def _parse(self, text: str, source: str, number: int, kind: str) -> dict[str, object] | None:
        try:
            tree: object = json.loads(text, parse_constant=_reject_constant)
        except (ValueError, RecursionError) as exc:
            self._problem(source, number, kind, SkipReason.DECODE_ERROR, "(document)", str(exc))
            return None
        if not isinstance(tree, dict):
            self._problem(
                source, number, kind, SkipReason.DECODE_ERROR, "(document)", "not a JSON object"
            )
            return None
        return tree

    def _decode(
        self, tree: Mapping[str, object], form: MessageForm | None, where: tuple[str, int, str]
    ) -> tuple[MapData | Spat | BasicSafetyMessage, MessageForm, float | None] | None:
        source, number, kind = where
        maps = self._maps
        key = _map_payload_key(tree, form) if kind == "MAP" and maps is not None else None
        try:
            held = None if maps is None or key is None else maps.get(key)
            if held is not None:  # decoded before: read the metadata
                d = Dialect(ode=True, edition=self._edition)
                return held, MessageForm.ODE_JSON, read_ode_metadata(tree.get("metadata"), d)[0]
            decoded = _read_tree(tree, form, self._edition, self._movements)
        except DecodeError as exc:
            self._problem(source, number, kind, SkipReason.DECODE_ERROR, exc.path, str(exc))
            return None
        if maps is not None and key is not None and isinstance(decoded.message, MapData):
            maps.put(key, decoded.message)
        return decoded.message, decoded.form, decoded.received_at_unix_s

    def _json(self, text: str, source: str, number: int) -> LogRecord | None:
        tree = self._parse(text, source, number, "unknown")
        if tree is None:
            return None
        kind = _guess_kind(tree)
        result = self._decode(tree, None, (source, number, kind))
        if result is None:
            return None
        message, form, received = result
        found = _kind_of(message)
        if received is None:
            self._problem(
                source,
                number,
                found.value,
                SkipReason.NO_RECEIVE_TIME,
                "metadata.odeReceivedAt",
                "metadata.odeReceivedAt absent: a log line needs the receive time",
            )
            return None
        return self._record(source, number, found, message, received, form)

    def _script(
        self, match: re.Match[str], text: str, source: str, number: int
    ) -> LogRecord | None:
        name, offset = match.group(1).upper(), int(match.group(2))
        if name not in MessageKind.__members__:
            self._problem(
                source, number, name, SkipReason.UNKNOWN_KIND, "", f"KIND {name!r} is not read"
            )
            return None
        tree = self._parse(text[match.end() :], source, number, name)
        if tree is None:
            return None
        payload_only = {"metadata": None, "payload": tree.get("payload")}
        result = self._decode(payload_only, MessageForm.ODE_JSON, (source, number, name))
        if result is None:
            return None
        message, form, _received = result
        found = _kind_of(message)
        if found.value != name:
            self._problem(
                source,
                number,
                name,
                SkipReason.KIND_MISMATCH,
                "payload",
                f"KIND {name} but the payload is a {found.value}",
            )
            return None
        return self._record(source, number, found, message, self._start + offset / 1000.0, form)

    def _record(
        self,
        source: str,
        number: int,
        kind: MessageKind,
        message: MapData | Spat | BasicSafetyMessage,
        receive: float,
        form: MessageForm,
    ) -> LogRecord:
        _bump(self.counts.read_by_kind, kind.value)
        return LogRecord(
            source=source,
            line=number,
            kind=kind,
            message=message,
            receive_unix_s=receive,
            form=form,
        )
