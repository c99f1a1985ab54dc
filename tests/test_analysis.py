"""``glosa-core analyze``: the partitioned replay equals the serial ``replay --log``, in
this process and on Dask (1 and 2 workers); the per-approach summary; the CLI."""

from __future__ import annotations

import io
import json
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

pa = pytest.importorskip("pyarrow")
pq = pytest.importorskip("pyarrow.parquet")
distributed = pytest.importorskip("distributed")

from glosa_core.analysis.cli import AnalysisResult, analyze, local_cluster  # noqa: E402
from glosa_core.analysis.corpus import CorpusParams, CorpusWritten, write_corpus  # noqa: E402
from glosa_core.app import AppConfig  # noqa: E402
from glosa_core.cli import main  # noqa: E402
from glosa_core.logs import LogReader  # noqa: E402
from glosa_core.replay_log import (  # noqa: E402
    LogReplaySummary,
    in_time_order,
    replay_records,
    write_parquet,
)
from tests._log_util import MAP_ID, SPAT_ID, write_synthetic_log  # noqa: E402

SORT = [("vehicle_id", "ascending"), ("time_unix_s", "ascending"), ("line", "ascending")]
CLUSTER_TIMEOUT_S = 60  # a cluster test that takes longer than this has hung


@pytest.fixture(scope="module")
def corpus(tmp_path_factory: pytest.TempPathFactory) -> CorpusWritten:
    params = CorpusParams(
        vehicles=16, intersections=2, files=2, duration_s=20.0, fault_rate=0.02, seed=7
    )
    return write_corpus(tmp_path_factory.mktemp("corpus"), params)


def _logs(corpus: CorpusWritten) -> list[str]:
    return [str(p) for p in corpus.files]


@pytest.fixture(scope="module")
def serial(corpus: CorpusWritten, tmp_path_factory: pytest.TempPathFactory) -> Any:
    """The serial replay (replay_log, one process, one pass) of the corpus as a table."""
    reader = LogReader()
    path = tmp_path_factory.mktemp("serial") / "serial.parquet"
    rows = replay_records(
        in_time_order([reader.read(p) for p in _logs(corpus)]),
        config=AppConfig(),
        summary=LogReplaySummary(counts=reader.counts),
    )
    write_parquet(rows, str(path))
    return pq.read_table(path).sort_by(SORT)


def _table(result: AnalysisResult) -> Any:
    return pa.concat_tables([pq.read_table(p) for p in result.parquet_paths]).sort_by(SORT)


@pytest.fixture(scope="module")
def in_process(corpus: CorpusWritten, tmp_path_factory: pytest.TempPathFactory) -> AnalysisResult:
    return analyze(_logs(corpus), tmp_path_factory.mktemp("inproc"), buckets=3)


def test_partitioned_replay_in_process_equals_the_serial_replay(
    in_process: AnalysisResult, serial: Any
) -> None:
    table = _table(in_process)
    assert table.num_rows > 1000
    assert table.equals(serial)
    assert len(in_process.parquet_paths) == 3


def test_fix_table_starts_with_vehicle_and_time(in_process: AnalysisResult) -> None:
    names = pq.read_schema(in_process.parquet_paths[0]).names
    assert names[:2] == ["vehicle_id", "time_unix_s"]
    assert {"reason", "lane_id", "warning", "time_to_green_s"} <= set(names)


def test_each_bucket_holds_only_its_planned_vehicles(in_process: AnalysisResult) -> None:
    seen: set[str] = set()
    for path in in_process.parquet_paths:
        bucket = int(Path(path).stem.removeprefix("part-"))
        vehicles = set(pq.read_table(path, columns=["vehicle_id"]).column(0).to_pylist())
        assert vehicles
        assert vehicles <= in_process.plans[bucket].vehicles
        assert not vehicles & seen  # a vehicle in one bucket only
        seen |= vehicles


def test_summary_counts_equal_the_serial_replays(
    in_process: AnalysisResult, corpus: CorpusWritten
) -> None:
    reader = LogReader()
    summary = LogReplaySummary(counts=reader.counts)
    for _row in replay_records(
        in_time_order([reader.read(p) for p in _logs(corpus)]),
        config=AppConfig(),
        summary=summary,
    ):
        pass
    assert in_process.summary.lines() == summary.lines()
    assert in_process.rows == summary.fixes
    assert in_process.late_after_window == 0


@pytest.fixture
def local_client(request: pytest.FixtureRequest) -> Iterator[object]:
    workers: int = request.param
    cluster = distributed.LocalCluster(
        n_workers=workers, threads_per_worker=1, processes=False, dashboard_address=":0"
    )
    client = distributed.Client(cluster)
    try:
        yield client
    finally:
        client.close()
        cluster.close()


@pytest.mark.parametrize("local_client", [1, 2], indirect=True, ids=["1-worker", "2-workers"])
def test_dask_replay_equals_the_serial_replay_whatever_the_workers(
    local_client: object,
    corpus: CorpusWritten,
    serial: Any,
    in_process: AnalysisResult,
    tmp_path: Path,
) -> None:
    bar = io.StringIO()
    result = analyze(_logs(corpus), tmp_path, buckets=4, client=local_client, progress=bar)  # type: ignore[arg-type]
    assert "100% Completed" in bar.getvalue()  # Dask's progress bar, where it was asked
    assert _table(result).equals(serial)
    assert result.summary.lines() == in_process.summary.lines()
    assert result.accumulator.approaches == in_process.accumulator.approaches
    assert not (tmp_path / "_work").exists()  # spill files removed


@pytest.fixture(scope="module")
def cli_serial(corpus: CorpusWritten, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """``glosa-core analyze --workers 0`` (no Dask) into a folder."""
    out = tmp_path_factory.mktemp("cli-serial")
    assert main(["analyze", "--workers", "0", "--out", str(out), *_logs(corpus)]) == 0
    return out


def _folder_table(folder: Path) -> Any:
    parts = sorted((folder / "fixes").glob("*.parquet"))
    return pa.concat_tables([pq.read_table(p) for p in parts]).sort_by(SORT)


def test_cli_on_a_worker_process_writes_identical_fixes_and_summary(
    corpus: CorpusWritten,
    tmp_path: Path,
    serial: Any,
    cli_serial: Path,
    capsys: pytest.CaptureFixture[str],
) -> None:
    """One real LocalCluster of a worker process: the tasks and results cross a process."""
    assert main(["analyze", "--workers", "1", "--out", str(tmp_path), *_logs(corpus)]) == 0
    assert _folder_table(tmp_path).equals(serial)
    assert _folder_table(cli_serial).equals(serial)
    for name in ("summary.json", "summary.csv"):
        assert (tmp_path / name).read_text() == (cli_serial / name).read_text()
    err = capsys.readouterr().err
    assert "summary: fixes:" in err
    assert "[#" not in err  # no progress bar: stderr is not a terminal


def _profiler_enabled() -> bool:
    import dask

    return bool(dask.config.get("distributed.worker.profile.enabled"))


def test_analyze_own_cluster_runs_its_workers_without_dasks_profiler() -> None:
    """``local_cluster`` (what ``analyze --workers N`` starts): its worker process runs
    with Dask's profiler off, whose history grew a worker's memory with its run time;
    the caller's own setting is back after it."""
    before = _profiler_enabled()
    for profiler in (False, True):  # on only where asked (the benchmark's comparison)
        with local_cluster(1, profiler=profiler) as cluster, distributed.Client(cluster) as c:
            enabled = c.run(_profiler_enabled)
            assert list(enabled.values()) == [profiler]
        assert _profiler_enabled() == before


def test_summary_json_and_csv_name_every_approach(cli_serial: Path) -> None:
    document = json.loads((cli_serial / "summary.json").read_text())
    approaches = document["approaches"]
    lanes = {(a["intersection_id"], a["lane_id"]) for a in approaches}
    assert {(1001 + k, lane) for k in range(2) for lane in (1, 2)} <= lanes
    assert sum(a["fixes"] for a in approaches) == document["fixes"]
    for a in approaches:
        assert sum(a["reason_share"].values()) == pytest.approx(1.0, abs=1e-5)
        assert 0.0 <= a["warning_share"] <= 1.0
        assert a["warning_onsets"] <= a["warning_fixes"]
    trust = {r for a in approaches for r in a["spat_trust_problems"]}
    assert "spat-stale" in trust  # the corpus's stale SPaTs and outages
    measured = [a for a in approaches if a["ttg_error"]["n"]]
    assert measured  # the fixed-time controllers' greens are in the log
    csv_lines = (cli_serial / "summary.csv").read_text().splitlines()
    assert len(csv_lines) == 1 + len(approaches)
    assert csv_lines[0].startswith("intersection_id,lane_id,fixes,")


def test_the_issue_17_log_with_an_alias_equals_replay_log(tmp_path: Path) -> None:
    log = write_synthetic_log(tmp_path)
    logs = [str(log.messages), str(log.vehicles)]
    reader = LogReader()
    serial_path = tmp_path / "serial.parquet"
    rows = replay_records(
        in_time_order([reader.read(p) for p in logs]),
        config=AppConfig(),
        aliases={SPAT_ID: MAP_ID},
    )
    write_parquet(rows, str(serial_path))
    result = analyze(logs, tmp_path / "out", aliases={SPAT_ID: MAP_ID}, buckets=2)
    assert _table(result).equals(pq.read_table(serial_path).sort_by(SORT))
    assert result.summary.counts.skipped_by_reason == reader.counts.skipped_by_reason
    assert {k[0] for k in result.accumulator.approaches} >= {MAP_ID}


def test_a_run_removes_an_earlier_runs_parts(
    corpus: CorpusWritten, tmp_path: Path, serial: Any
) -> None:
    (tmp_path / "fixes").mkdir()
    (tmp_path / "fixes" / "part-00007.parquet").write_bytes(b"an earlier run's bucket")
    result = analyze(_logs(corpus), tmp_path, buckets=2)
    assert sorted(p.name for p in (tmp_path / "fixes").glob("*.parquet")) == [
        "part-00000.parquet",
        "part-00001.parquet",
    ]
    assert _table(result).equals(serial)


def test_unusable_arguments_exit_2_with_a_message(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    missing = str(tmp_path / "absent.jsonl")
    assert main(["analyze", "--workers", "0", "--out", str(tmp_path), missing]) == 2
    assert "absent.jsonl" in capsys.readouterr().err
    log = tmp_path / "empty.jsonl"
    log.write_text("")
    assert main(["analyze", "--workers", "-1", "--out", str(tmp_path), str(log)]) == 2
    assert "--workers" in capsys.readouterr().err
    assert main(["analyze", "--partitions", "0", "--out", str(tmp_path), str(log)]) == 2
    assert "--partitions" in capsys.readouterr().err
