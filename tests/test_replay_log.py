"""``glosa-core replay --log``: the synthetic log (tests/_log_util.py) through evaluate, in
time order and per vehicle, with its summary, strict mode, the alias and each format."""

from __future__ import annotations

import argparse
import csv
import io
import json
from pathlib import Path

import pytest

from glosa_core import replay_log
from glosa_core._command import run_command
from glosa_core.replay import add_replay_arguments, run_replay
from glosa_core.replay_log import parse_alias
from glosa_core.sim.output import Row
from tests._log_util import MAP_ID, SPAT_ID, VEHICLE_A, VEHICLE_B, SyntheticLog, write_synthetic_log

ALIAS = f"{SPAT_ID}={MAP_ID}"


@pytest.fixture(scope="module")
def log(tmp_path_factory: pytest.TempPathFactory) -> SyntheticLog:
    return write_synthetic_log(tmp_path_factory.mktemp("log"))


def _run(*argv: str, err: io.StringIO | None = None) -> tuple[int, str, str]:
    parser = argparse.ArgumentParser()
    add_replay_arguments(parser)
    out = io.StringIO()
    err = io.StringIO() if err is None else err
    args = parser.parse_args(list(argv))
    stream = err
    code = run_command("glosa-core replay", lambda: run_replay(args, out=out, err=stream), err=err)
    return code, out.getvalue(), err.getvalue()


def _rows(text: str) -> list[dict[str, str]]:
    return list(csv.DictReader(io.StringIO(text)))


def _summary(err: str) -> list[str]:
    return [
        line.removeprefix("summary: ") for line in err.splitlines() if line.startswith("summary: ")
    ]


def test_log_replay_writes_one_row_per_fix_with_vehicle_and_time_first(log: SyntheticLog) -> None:
    code, out, _err = _run(
        "--log", str(log.messages), str(log.vehicles), "--intersection-alias", ALIAS
    )
    assert code == 0
    rows = _rows(out)
    assert list(rows[0])[:4] == ["vehicle_id", "time_unix_s", "log_file", "line"]
    assert "reason" in rows[0]
    assert "lane_id" in rows[0]
    assert len(rows) == 2 * log.bsms_per_vehicle
    per_vehicle = {v: [r for r in rows if r["vehicle_id"] == v] for v in (VEHICLE_A, VEHICLE_B)}
    assert {v: len(r) for v, r in per_vehicle.items()} == {
        VEHICLE_A: log.bsms_per_vehicle,
        VEHICLE_B: log.bsms_per_vehicle,
    }


def test_log_replay_rows_are_in_time_order(log: SyntheticLog) -> None:
    # The messages file lists MAPs before SPaTs: only the merge puts them in time order.
    _code, out, _err = _run(
        "--log", str(log.vehicles), str(log.messages), "--intersection-alias", ALIAS
    )
    times = [float(r["time_unix_s"]) for r in _rows(out)]
    assert times == sorted(times)


def test_each_vehicle_has_its_own_state(log: SyntheticLog, tmp_path: Path) -> None:
    # Vehicle A alone gives the same rows as vehicle A beside vehicle B.
    only_a = tmp_path / "a.jsonl"
    only_a.write_text(
        "".join(line for line in log.vehicles.read_text().splitlines(True) if VEHICLE_A in line)
    )
    _c, both, _e = _run(
        "--log", str(log.messages), str(log.vehicles), "--intersection-alias", ALIAS
    )
    _c, alone, _e = _run("--log", str(log.messages), str(only_a), "--intersection-alias", ALIAS)
    drop = ("log_file", "line")

    def strip(rows: list[dict[str, str]]) -> list[dict[str, str]]:
        return [{k: v for k, v in r.items() if k not in drop} for r in rows]

    a_rows = [r for r in _rows(both) if r["vehicle_id"] == VEHICLE_A]
    assert strip(a_rows) == strip(_rows(alone))
    assert any(r["reason"] == "ok" for r in a_rows)


def test_summary_counts_records_fixes_ids_and_spat_ages(log: SyntheticLog) -> None:
    _code, out, err = _run(
        "--log", str(log.messages), str(log.vehicles), "--intersection-alias", ALIAS
    )
    lines = _summary(err)
    bsms = 2 * log.bsms_per_vehicle
    assert lines[0] == f"records read: BSM {bsms}, MAP {log.maps}, SPAT {log.spats}"
    assert lines[1] == "records skipped: 2 (BSM 1, unknown 1; decode-error 1, not-a-record 1)"
    reasons: dict[str, int] = {}
    for r in _rows(out):
        reasons[r["reason"]] = reasons.get(r["reason"], 0) + 1
    per_reason = ", ".join(f"{k} {v}" for k, v in sorted(reasons.items()))
    assert lines[2] == f"fixes: {bsms} from 2 vehicle(s); per reason: {per_reason}"
    assert f"intersections: MAP {MAP_ID}; SPaT {SPAT_ID}->{MAP_ID}" in lines
    assert not any(line.startswith("intersection mismatch") for line in lines)
    (ages,) = [line for line in lines if line.startswith("SPaT ages seen")]
    assert f": {log.spats}," in ages
    assert "min 0.020 s" in ages  # the synthetic SPaT latency
    # The skipped records are reported one by one, with file:line.
    assert f"{log.vehicles}:4: BSM decode-error: coreData.speed" in err


def test_without_the_alias_the_mismatch_is_named_and_no_fix_has_a_spat(log: SyntheticLog) -> None:
    _code, out, err = _run("--log", str(log.messages), str(log.vehicles))
    lines = _summary(err)
    (mismatch,) = [line for line in lines if line.startswith("intersection mismatch")]
    assert f"SPaT for {SPAT_ID} without a MAP" in mismatch
    assert f"MAP for {MAP_ID} without a SPaT" in mismatch
    assert "--intersection-alias" in mismatch
    assert not any(r["reason"] == "ok" for r in _rows(out))
    assert any(r["reason"] == "no-spat-for-intersection" for r in _rows(out))


def test_strict_mode_stops_with_exit_2_naming_file_and_line(log: SyntheticLog) -> None:
    code, out, err = _run("--log", str(log.vehicles), "--strict")
    assert code == 2
    assert f"{log.vehicles}:4: BSM decode-error" in err
    assert "summary:" not in err
    assert "Traceback" not in err
    assert out == ""


def test_json_lines_format_has_the_same_rows_as_csv(log: SyntheticLog) -> None:
    args = ("--log", str(log.messages), str(log.vehicles), "--intersection-alias", ALIAS)
    _c, as_csv, _e = _run(*args)
    _c, as_json, _e = _run(*args, "--format", "json")
    rows = [json.loads(line) for line in as_json.splitlines()]
    assert [(r["vehicle_id"], r["reason"]) for r in rows] == [
        (r["vehicle_id"], r["reason"]) for r in _rows(as_csv)
    ]


def test_parquet_format_has_the_same_rows_as_csv(log: SyntheticLog, tmp_path: Path) -> None:
    pq = pytest.importorskip("pyarrow.parquet", reason="pyarrow (the parquet extra) not installed")
    args = ("--log", str(log.messages), str(log.vehicles), "--intersection-alias", ALIAS)
    _c, as_csv, _e = _run(*args)
    target = tmp_path / "out.parquet"
    code, _out, _err = _run(*args, "--format", "parquet", "--out", str(target))
    assert code == 0
    table = pq.read_table(target)
    expected = _rows(as_csv)
    assert table.num_rows == len(expected)
    assert table.column("vehicle_id").to_pylist() == [r["vehicle_id"] for r in expected]
    assert table.column("reason").to_pylist() == [r["reason"] for r in expected]
    assert table.column("time_unix_s").to_pylist() == [float(r["time_unix_s"]) for r in expected]


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_progress_goes_to_a_terminal_only(
    log: SyntheticLog, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(replay_log, "PROGRESS_EVERY_RECORDS", 100)
    args = ("--log", str(log.messages), str(log.vehicles))
    _c, _o, to_file = _run(*args)
    _c, _o, to_terminal = _run(*args, err=_Terminal())
    assert "\rreplay: 100 records" in to_terminal
    assert "\rreplay" not in to_file


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (("--drive", "d.csv"), "--log replaces --spat and --drive"),
        (("--intersection-alias", "12111"), "SPAT_ID=MAP_ID"),
        (("--format", "parquet"), "--format parquet needs --out"),
    ],
)
def test_unusable_log_arguments_exit_2_with_a_message(
    log: SyntheticLog, extra: tuple[str, ...], message: str
) -> None:
    code, _out, err = _run("--log", str(log.vehicles), *extra)
    assert code == 2
    assert message in err


def test_a_missing_log_file_exits_2_naming_it(tmp_path: Path) -> None:
    missing = tmp_path / "nope.jsonl"
    code, _out, err = _run("--log", str(missing))
    assert code == 2
    assert str(missing) in err


def test_replay_without_log_still_needs_map_spat_and_drive() -> None:
    code, _out, err = _run("--map", "m.json")
    assert code == 2
    assert "--log" in err


def test_a_map_file_with_log_is_held_for_every_fix(log: SyntheticLog, tmp_path: Path) -> None:
    # The vehicles file alone has no MAP: --map supplies it (the example MAP, JER).
    from importlib import resources

    map_file = tmp_path / "map.json"
    map_file.write_bytes(
        resources.files("glosa_core.data").joinpath("example_map.jer.json").read_bytes()
    )
    _c, without, _e = _run("--log", str(log.vehicles))
    _c, with_map, err = _run("--log", str(log.vehicles), "--map", str(map_file))
    assert {r["reason"] for r in _rows(without)} == {"no-map"}
    assert any(r["lane_id"] for r in _rows(with_map))
    assert f"intersections: MAP {MAP_ID}; SPaT none" in _summary(err)


def test_parse_alias_refuses_malformed_pairs() -> None:
    assert parse_alias("1=2") == (1, 2)
    for bad in ("1", "a=b", "1=70000", "=2"):
        with pytest.raises(ValueError, match="SPAT_ID=MAP_ID"):
            parse_alias(bad)


def test_without_noting_spats_the_rows_are_the_same_and_no_spat_is_noted(
    log: SyntheticLog,
) -> None:
    """``note_spats=False`` (what the analysis's buckets use) leaves the SPaT ids and ages
    out of the summary and changes no row."""
    from glosa_core.app import AppConfig
    from glosa_core.logs import LogReader

    def replay(note_spats: bool) -> tuple[list[dict[str, object]], replay_log.LogReplaySummary]:
        summary = replay_log.LogReplaySummary()
        records = replay_log.in_time_order(
            [LogReader().read(str(p)) for p in (log.messages, log.vehicles)]
        )
        rows = replay_log.replay_records(
            records,
            config=AppConfig(),
            aliases=dict([parse_alias(ALIAS)]),
            summary=summary,
            note_spats=note_spats,
        )
        return [dict(r) for r in rows], summary

    noted_rows, noted = replay(True)
    rows, summary = replay(False)
    assert rows == noted_rows
    assert any(r["spat_age_s"] is not None for r in rows)  # the SPaTs were replayed
    assert noted.spat_ids
    assert noted.spat_ages_s
    assert not summary.spat_ids
    assert not summary.spat_ages_s
    assert summary.fixes_by_reason == noted.fixes_by_reason


def test_parquet_of_several_batches_holds_every_row_in_order(tmp_path: Path) -> None:
    """``write_parquet`` writes in batches (a bounded number of rows held at once): rows
    spanning several batches and a partial last one all come back, in order."""
    pq = pytest.importorskip("pyarrow.parquet")
    n = 2 * replay_log._PARQUET_BATCH_ROWS + 17
    rows: list[Row] = [
        {"vehicle_id": f"v{i % 7}", "time_unix_s": 1.0e9 + i / 10, "line": i, "warning": i % 3 == 0}
        for i in range(n)
    ]
    path = tmp_path / "rows.parquet"
    assert replay_log.write_parquet(iter(rows), str(path)) == n
    back = pq.read_table(path)
    assert back.num_rows == n
    assert back.to_pylist() == rows


def test_parquet_row_groups_are_large_though_few_rows_are_held_as_dicts(tmp_path: Path) -> None:
    """Rows are held as dicts in batches of ``_PARQUET_BATCH_ROWS`` only, but written in
    row groups of ``_PARQUET_ROW_GROUP_ROWS`` (the last one partial): every row back, in
    order."""
    pq = pytest.importorskip("pyarrow.parquet")
    group = replay_log._PARQUET_ROW_GROUP_ROWS
    assert group > replay_log._PARQUET_BATCH_ROWS
    n = group + replay_log._PARQUET_BATCH_ROWS + 17
    rows: list[Row] = [{"line": i, "lat_deg": i / 3.0} for i in range(n)]
    path = tmp_path / "rows.parquet"
    assert replay_log.write_parquet(iter(rows), str(path)) == n
    meta = pq.ParquetFile(path).metadata
    sizes = [meta.row_group(k).num_rows for k in range(meta.num_row_groups)]
    assert sizes == [group, n - group]
    assert pq.read_table(path).to_pylist() == rows
