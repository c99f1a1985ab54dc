"""The log readers: ODE JSON lines and KIND,<ms offset>,<json> script lines, streamed,
with every skipped line counted and reported with file:line and the field path."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from glosa_core.bsm import BasicSafetyMessage
from glosa_core.edition import J2735Edition
from glosa_core.logs import (
    LogProblem,
    LogReader,
    LogRecord,
    LogRecordError,
    MessageKind,
    SkipReason,
)
from glosa_core.mapdata import MapData
from glosa_core.spat import Spat
from tests._log_util import (
    CORRUPT_SPEED,
    VEHICLE_A,
    SyntheticLog,
    ode_map_body,
    write_synthetic_log,
)
from tests._readers_util import CSV_MAPS
from tests._samples import require_sample
from tests.test_bsm import BSM_ID_HEX, BSM_RECEIVED_UNIX_S, ODE_V8_BSM

# Facts of the conflict monitor script (SOURCES.md and the file's first column).
CSV_OFFSETS_MS = (124, 323, 615, 699, 779, 944)
CSV_IDS = {12108, 12109, 12110, 12111, 12112, 12113, 12114}


@pytest.fixture(scope="module")
def log(tmp_path_factory: pytest.TempPathFactory) -> SyntheticLog:
    return write_synthetic_log(tmp_path_factory.mktemp("log"))


def test_ode_json_lines_are_counted_by_kind_and_bad_lines_by_reason(log: SyntheticLog) -> None:
    reader = LogReader()
    records = [*reader.read(log.messages), *reader.read(log.vehicles)]
    c = reader.counts
    assert c.read_by_kind == {"MAP": log.maps, "SPAT": log.spats, "BSM": 2 * log.bsms_per_vehicle}
    assert len(records) == c.read
    assert c.skipped_by_reason == {"not-a-record": log.garbage_lines, "decode-error": 1}
    assert c.skipped_by_kind == {"unknown": 1, "BSM": log.corrupt_bsms}
    assert c.blank_lines == 1  # the vehicles file ends with an empty line


def test_a_bad_record_is_reported_with_file_line_and_field_path(log: SyntheticLog) -> None:
    seen: list[LogProblem] = []
    reader = LogReader(on_problem=seen.append)
    records = list(reader.read(log.vehicles))
    (problem,) = seen
    assert problem.source == str(log.vehicles)
    assert problem.line == 4  # the corrupt BSM is the fourth line
    assert problem.kind == "BSM"
    assert problem.reason is SkipReason.DECODE_ERROR
    assert problem.path == "coreData.speed"
    assert str(CORRUPT_SPEED) in str(problem)
    assert str(problem).startswith(f"{log.vehicles}:4: ")
    assert reader.counts.problems == [problem]
    assert all(r.line != 4 for r in records)


def test_strict_mode_stops_at_the_first_bad_record(log: SyntheticLog) -> None:
    reader = LogReader(strict=True)
    read: list[LogRecord] = []
    with pytest.raises(LogRecordError) as info:
        read.extend(reader.read(log.vehicles))
    assert len(read) == 3  # the lines before it
    assert info.value.problem.line == 4
    assert info.value.problem.path == "coreData.speed"
    assert str(info.value).startswith(f"{log.vehicles}:4: BSM decode-error")


def test_records_carry_the_ode_receive_time_and_where(log: SyntheticLog) -> None:
    first = next(LogReader().read(log.vehicles))
    assert first.kind is MessageKind.BSM
    assert isinstance(first.message, BasicSafetyMessage)
    assert first.message.vehicle_id == VEHICLE_A
    assert first.where == f"{log.vehicles}:1"
    assert first.receive_unix_s > 1.7e9


def test_the_reader_is_lazy_one_record_read_per_record_taken(log: SyntheticLog) -> None:
    reader = LogReader()
    stream = reader.read(log.vehicles)
    next(stream)
    next(stream)
    assert reader.counts.read == 2
    stream.close()


def test_conflict_monitor_script_lines_read_with_offsets_as_receive_times() -> None:
    path = require_sample(CSV_MAPS)
    reader = LogReader(script_start_unix_s=1000.0)
    records = list(reader.read(path))
    assert [r.receive_unix_s for r in records] == [1000.0 + ms / 1000 for ms in CSV_OFFSETS_MS]
    assert all(r.kind is MessageKind.MAP for r in records)
    ids = {
        g.id.id for r in records if isinstance(r.message, MapData) for g in r.message.intersections
    }
    assert ids <= CSV_IDS
    assert len(ids) == len(CSV_OFFSETS_MS)
    assert reader.counts.skipped == 0


def test_an_ode_bsm_line_reads_with_its_receive_time() -> None:
    one_line = json.dumps(json.loads(require_sample(ODE_V8_BSM).read_text(encoding="utf-8")))
    (record,) = LogReader().read_lines([one_line], source="bsm.jsonl")
    assert isinstance(record.message, BasicSafetyMessage)
    assert record.message.vehicle_id == BSM_ID_HEX
    assert record.receive_unix_s == pytest.approx(BSM_RECEIVED_UNIX_S, abs=1e-6)


def _script(kind: str, offset_ms: int, data: object) -> str:
    return f"{kind},{offset_ms}," + json.dumps(
        {"metadata": {"odeReceivedAt": "@X@"}, "payload": {"data": data}}
    )


@pytest.mark.parametrize(
    ("line", "reason"),
    [
        (_script("SPAT", 10, ode_map_body()), SkipReason.KIND_MISMATCH),
        (_script("TIM", 10, {}), SkipReason.UNKNOWN_KIND),
        ("MAP,10,{not json", SkipReason.DECODE_ERROR),
        ('{"messageId": 18, "value": {"msgIssueRevision": 0}}', SkipReason.NO_RECEIVE_TIME),
        ("[1, 2]", SkipReason.NOT_A_RECORD),
        ("{[", SkipReason.DECODE_ERROR),
    ],
)
def test_each_kind_of_bad_line_is_skipped_with_its_reason(line: str, reason: SkipReason) -> None:
    good = _script("MAP", 20, ode_map_body())
    reader = LogReader()
    records = list(reader.read_lines([line, good], source="x.csv"))
    assert [r.line for r in records] == [2]
    assert reader.counts.skipped_by_reason == {reason.value: 1}
    assert reader.counts.problems[0].line == 1


def test_a_too_long_line_is_skipped_without_losing_the_next(tmp_path: Path) -> None:
    good = _script("MAP", 20, ode_map_body())
    path = tmp_path / "long.csv"
    path.write_bytes(b"MAP,1," + b"x" * 100_000 + b"\n" + good.encode() + b"\n")
    reader = LogReader(max_line_bytes=len(good) + 10)
    records = list(reader.read(path))
    assert [r.line for r in records] == [2]
    assert reader.counts.skipped_by_reason == {"line-too-long": 1}


def test_a_line_that_is_not_utf8_is_skipped(tmp_path: Path) -> None:
    path = tmp_path / "bin.jsonl"
    path.write_bytes(b"\xff\xfe{}\n")
    reader = LogReader()
    assert list(reader.read(path)) == []
    assert reader.counts.skipped_by_reason == {"not-utf8": 1}


def test_log_reader_refuses_bad_parameters() -> None:
    from glosa_core.errors import InvalidInputError

    with pytest.raises(InvalidInputError, match="max_line_bytes"):
        LogReader(max_line_bytes=0)
    with pytest.raises(InvalidInputError, match="script_start_unix_s"):
        LogReader(script_start_unix_s=float("inf"))


_BSM_LINE = json.dumps(
    {
        "metadata": {"odeReceivedAt": "2024-12-10T17:30:48.095Z", "schemaVersion": 8},
        "payload": {
            "dataType": "us.dot.its.jpo.ode.plugin.j2735.J2735Bsm",
            "data": {
                "coreData": {
                    "msgCnt": 1,
                    "id": "0A0B0C0D",
                    "secMark": 100,
                    "position": {"latitude": 40.0, "longitude": -83.0},
                    "speed": 1.0,
                    "heading": 90.0,
                }
            },
        },
    }
)
_LINES = st.sampled_from(
    [
        _BSM_LINE,
        _BSM_LINE.replace('"speed": 1.0', '"speed": 1.001'),  # decode error
        "",
        "   ",
        "garbage",
        "{",
        "MAP,5,{}",
        "TIM,5,{}",
        "x" * 3000,  # longer than the bound below
        '{"messageId": 18, "value": {"msgIssueRevision": 0}}',
    ]
)


@settings(max_examples=150, deadline=None)
@given(lines=st.lists(_LINES, max_size=12))
def test_every_line_is_a_record_a_counted_skip_or_a_counted_blank(lines: list[str]) -> None:
    """Property (nothing is dropped silently): records read + lines skipped + blank lines
    equals the number of lines, and every skip is reported once with its line number."""
    seen: list[LogProblem] = []
    reader = LogReader(max_line_bytes=2000, on_problem=seen.append)
    records = list(reader.read_lines(lines, source="p.jsonl"))
    c = reader.counts
    assert len(records) == c.read
    assert c.read + c.skipped + c.blank_lines == len(lines)
    assert sum(c.skipped_by_kind.values()) == c.skipped == len(seen)
    lines_seen = sorted([r.line for r in records] + [p.line for p in seen])
    assert len(set(lines_seen)) == len(lines_seen)


# ---------------------------------------------------------------- the MAP memo


def _map_line(receive: str, body: dict[str, object], *, script: bool = False) -> str:
    envelope = {
        "metadata": {"odeReceivedAt": receive, "schemaVersion": 8},
        "payload": {"dataType": "us.dot.its.jpo.ode.plugin.j2735.J2735MAP", "data": body},
    }
    return ("MAP,250," if script else "") + json.dumps(envelope)


def _map_lines() -> list[str]:
    body = ode_map_body()
    revised = {**body, "msgIssueRevision": 2}  # another MAP: its own object
    bad_body = {**body, "msgIssueRevision": 999}  # beyond 0..127: a decode error
    return [
        _map_line("2025-06-01T14:59:44.950Z", body),
        _map_line("2025-06-01T14:59:45.950Z", body),
        _map_line("2025-06-01T14:59:46.950Z", revised),
        _map_line("no time", body),  # the body decoded before, the metadata bad
        _map_line("2025-06-01T14:59:47.950Z", bad_body),
        _map_line("", body),  # no receive time: refused after decoding
        _map_line("@ISO_DATE_TIME@", body, script=True),  # script line: payload only
        _BSM_LINE,
    ]


_MAP_LINES = _map_lines()


@settings(max_examples=60, deadline=None)
@given(
    picks=st.lists(st.integers(0, len(_MAP_LINES) - 1), max_size=14),
    entries=st.integers(1, 3),
)
def test_a_map_read_from_the_memo_is_the_map_decoded_from_its_line(
    picks: list[int], entries: int
) -> None:
    """Property (the memo changes no record): whatever the order of repeated, changed, badly
    enveloped and undecodable MAP lines, and however few payloads the memo keeps (so that
    it evicts), the records, the counts and the problems equal those of a reader that
    decodes every line."""
    lines = [_MAP_LINES[i] for i in picks]
    memo = LogReader(map_memo_entries=entries)
    plain = LogReader(map_memo_entries=0)
    assert list(memo.read_lines(lines)) == list(plain.read_lines(lines))
    assert memo.counts == plain.counts


def test_a_repeated_map_is_one_object_and_a_changed_one_another() -> None:
    """The point of the memo: a MAP repeated unchanged is decoded once (the same object
    comes back, received at each line's own time); a changed payload is decoded anew."""
    lines = [_MAP_LINES[0], _MAP_LINES[1], _MAP_LINES[2], _MAP_LINES[0]]
    first, second, revised, again = LogReader().read_lines(lines)
    assert second.message is first.message
    assert again.message is first.message
    assert second.receive_unix_s == first.receive_unix_s + 1.0
    assert revised.message is not first.message
    assert isinstance(revised.message, MapData)
    assert revised.message.msg_issue_revision == 2
    decoded_each = list(LogReader(map_memo_entries=0).read_lines(lines))
    assert decoded_each[1].message is not decoded_each[0].message


def test_the_memo_keeps_the_most_recent_payloads_only() -> None:
    """With room for one payload, a MAP read after another payload is decoded anew."""
    lines = [_MAP_LINES[0], _MAP_LINES[2], _MAP_LINES[0]]
    first, _, third = LogReader(map_memo_entries=1).read_lines(lines)
    assert third.message is not first.message
    assert third.message == first.message


def test_map_memo_entries_is_checked() -> None:
    from glosa_core.errors import InvalidInputError

    with pytest.raises(InvalidInputError, match="map_memo_entries"):
        LogReader(map_memo_entries=-1)


# ---------------------------------------------------------------- the movement memo

_TIMING = {"startTime": 35783, "minEndTime": 35983, "maxEndTime": 35983}
_MOVEMENTS: list[dict[str, object]] = [
    {
        "signalGroup": 2,
        "state_time_speed": {
            "movementEventList": [{"eventState": "STOP_AND_REMAIN", "timing": _TIMING}]
        },
    },
    {  # the same but for its last value: another movement
        "signalGroup": 2,
        "state_time_speed": {
            "movementEventList": [
                {"eventState": "STOP_AND_REMAIN", "timing": {**_TIMING, "maxEndTime": 36000}}
            ]
        },
    },
    {  # the same but for the type of its last value (a float): undecodable
        "signalGroup": 2,
        "state_time_speed": {
            "movementEventList": [
                {"eventState": "STOP_AND_REMAIN", "timing": {**_TIMING, "maxEndTime": 35983.0}}
            ]
        },
    },
    {  # the same movement, its fields in another order: another key, the same value
        "state_time_speed": {
            "movementEventList": [{"timing": _TIMING, "eventState": "STOP_AND_REMAIN"}]
        },
        "signalGroup": 2,
    },
    {  # J2735's spelling of the events: read in every form
        "signalGroup": 2,
        "state-time-speed": [{"eventState": "PROTECTED_MOVEMENT_ALLOWED", "timing": _TIMING}],
    },
    {  # the ODE spelling without the list wrapper
        "signalGroup": 4,
        "state_time_speed": [{"eventState": "STOP_AND_REMAIN"}],
    },
    {"signalGroup": 2.0, "state-time-speed": [{"eventState": "STOP_AND_REMAIN"}]},  # not int
    {"signalGroup": True, "state-time-speed": [{"eventState": "STOP_AND_REMAIN"}]},  # bool
    {"signalGroup": 999, "state-time-speed": [{"eventState": "STOP_AND_REMAIN"}]},  # range
    {"signalGroup": 3, "state-time-speed": [{"eventState": "GREENISH"}]},  # no such state
    {
        "signalGroup": 3,
        "state-time-speed": [{"eventState": "STOP_AND_REMAIN", "timing": {"minEndTime": 36050}}],
    },  # beyond the 2016 edition's TimeMarks, within 2023's
]


def _spat_line(movements: list[dict[str, object]], *, ode: bool, at: int) -> str:
    if not ode:  # JER (a MessageFrame): read, then refused for want of a receive time
        states = [{"id": {"id": 7}, "revision": 0, "status": "0000", "states": movements}]
        return json.dumps({"messageId": 19, "value": {"intersections": states}})
    intersection = {
        "id": {"id": 7},
        "revision": 0,
        "status": {"fixedTimeOperation": True},
        "states": {"movementList": movements},
    }
    envelope = {
        "metadata": {"odeReceivedAt": f"2025-06-01T14:59:{at:02d}.000Z", "schemaVersion": 8},
        "payload": {
            "dataType": "us.dot.its.jpo.ode.plugin.j2735.J2735SPAT",
            "data": {"intersectionStateList": {"intersectionStatelist": [intersection]}},
        },
    }
    return json.dumps(envelope)


@settings(max_examples=80, deadline=None)
@given(
    messages=st.lists(
        st.tuples(
            st.lists(st.integers(0, len(_MOVEMENTS) - 1), min_size=1, max_size=4), st.booleans()
        ),
        max_size=10,
    ),
    entries=st.integers(1, 3),
    edition=st.sampled_from(list(J2735Edition)),
)
def test_a_movement_read_from_the_memo_is_the_movement_decoded_from_its_tree(
    messages: list[tuple[list[int], bool]], entries: int, edition: J2735Edition
) -> None:
    """Property (the movement memo changes no record): whatever the SPaT lines' movements
    (repeated, reordered, spelt in ODE's or J2735's way, undecodable for their type, range
    or edition) and forms (ODE JSON, with the memo; JER, read without it), and however few
    movements the memo keeps, the records, counts and problems equal those of a reader
    that decodes every movement."""
    lines = [
        _spat_line([_MOVEMENTS[i] for i in picks], ode=ode, at=n % 60)
        for n, (picks, ode) in enumerate(messages)
    ]
    memo = LogReader(movement_memo_entries=entries, edition=edition)
    plain = LogReader(movement_memo_entries=0, edition=edition)
    assert list(memo.read_lines(lines)) == list(plain.read_lines(lines))
    assert memo.counts == plain.counts


def test_a_repeated_movement_is_one_object() -> None:
    """The point of the movement memo: a movement repeated from one SPaT to the next is
    decoded once (the same object comes back); a changed one is decoded anew."""
    lines = [
        _spat_line([_MOVEMENTS[0], _MOVEMENTS[5]], ode=True, at=0),
        _spat_line([_MOVEMENTS[0], {**_MOVEMENTS[5], "signalGroup": 6}], ode=True, at=1),
    ]
    first, second = (r.message for r in LogReader().read_lines(lines))
    assert isinstance(first, Spat)
    assert isinstance(second, Spat)
    a, b = first.intersections[0].states, second.intersections[0].states
    assert b[0] is a[0]
    assert b[1] is not a[1]
    assert b[1].signal_group == 6
    plain = [r.message for r in LogReader(movement_memo_entries=0).read_lines(lines)]
    assert isinstance(plain[1], Spat)
    assert isinstance(plain[0], Spat)
    assert plain[1].intersections[0].states[0] is not plain[0].intersections[0].states[0]
    assert plain == [first, second]


def test_movement_memo_entries_and_edition_are_checked() -> None:
    from glosa_core.errors import InvalidInputError

    with pytest.raises(InvalidInputError, match="movement_memo_entries"):
        LogReader(movement_memo_entries=-1)
    with pytest.raises(InvalidInputError, match="edition"):
        LogReader(edition="2016")  # type: ignore[arg-type]
