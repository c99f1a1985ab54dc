"""``glosa-core analyze``'s buckets replay only the SPaTs their vehicles can use, and the
rows stay the serial replay's: vehicles near different intersections, one intersection
without any SPaT (``no-spat-for-intersection``, which needs some SPaT held), several
bucket counts; the plan's rules on their own (reach boxes, shared SPaT messages)."""

from __future__ import annotations

import array
from pathlib import Path
from typing import Any

import pytest

pa = pytest.importorskip("pyarrow")
pq = pytest.importorskip("pyarrow.parquet")

from glosa_core.analysis.cli import AnalysisResult, analyze  # noqa: E402
from glosa_core.analysis.corpus import CorpusParams, CorpusWritten, write_corpus  # noqa: E402
from glosa_core.analysis.partition import (  # noqa: E402
    SPILL_BATCH_RECORDS,
    FileSpills,
    FileSplit,
    _read_spill,
    _Spill,
    plan_buckets,
)
from glosa_core.app import AppConfig  # noqa: E402
from glosa_core.logs import LogCounts, LogReader  # noqa: E402
from glosa_core.replay_log import (  # noqa: E402
    LogReplaySummary,
    in_time_order,
    replay_records,
    write_parquet,
)
from glosa_core.spat import Spat  # noqa: E402

SORT = [("vehicle_id", "ascending"), ("time_unix_s", "ascending"), ("line", "ascending")]
SILENT = 1004  # the intersection whose SPaTs are taken out of the corpus


@pytest.fixture(scope="module")
def corpus(tmp_path_factory: pytest.TempPathFactory) -> CorpusWritten:
    params = CorpusParams(
        vehicles=24, intersections=4, files=2, duration_s=20.0, fault_rate=0.02, seed=11
    )
    written = write_corpus(tmp_path_factory.mktemp("corpus4"), params)
    rsu = written.rsu_files[3]
    lines = rsu.read_text().splitlines(keepends=True)
    kept = [line for line in lines if "J2735SPAT" not in line]
    assert len(kept) < len(lines)  # the SPaTs of intersection 1004 were there
    rsu.write_text("".join(kept))
    return written


def _logs(corpus: CorpusWritten) -> list[str]:
    return [str(p) for p in corpus.files]


@pytest.fixture(scope="module")
def serial(corpus: CorpusWritten, tmp_path_factory: pytest.TempPathFactory) -> Any:
    """(table, summary) of the serial replay of the corpus."""
    reader = LogReader()
    summary = LogReplaySummary(counts=reader.counts)
    path = tmp_path_factory.mktemp("serial4") / "serial.parquet"
    rows = replay_records(
        in_time_order([reader.read(p) for p in _logs(corpus)]), config=AppConfig(), summary=summary
    )
    write_parquet(rows, str(path))
    return pq.read_table(path).sort_by(SORT), summary


def _table(result: AnalysisResult) -> Any:
    return pa.concat_tables([pq.read_table(p) for p in result.parquet_paths]).sort_by(SORT)


@pytest.mark.parametrize("buckets", [2, 4, 7])
def test_buckets_replaying_fewer_spats_give_the_serial_rows(
    buckets: int, corpus: CorpusWritten, serial: Any, tmp_path: Path
) -> None:
    table, summary = serial
    result = analyze(_logs(corpus), tmp_path, buckets=buckets)
    assert _table(result).equals(table)
    assert result.summary.lines() == summary.lines()
    assert result.summary.spat_ages_s == summary.spat_ages_s  # the serial order, too
    spats = summary.counts.read_by_kind["SPAT"]
    replayed = result.spat_records_replayed
    assert len(replayed) == buckets
    assert max(replayed) < spats  # every bucket left SPaTs out
    assert sum(replayed) < spats * buckets
    vehicles = [p.vehicles for p in result.plans]
    assert sum(len(v) for v in vehicles) == len(frozenset().union(*vehicles))  # disjoint


def test_a_bucket_without_spats_of_its_own_still_tells_no_spat_for_intersection(
    corpus: CorpusWritten, serial: Any, tmp_path: Path
) -> None:
    """The vehicles at the intersection without SPaTs see other intersections' SPaTs
    held in the serial replay (``no-spat-for-intersection``, not
    ``spat-not-received-yet``): a bucket that replays none of those still holds the
    stream's first SPaT."""
    table, _summary = serial
    at_silent = table.filter(pa.compute.equal(table["intersection_id"], SILENT))
    reasons = set(at_silent["reason"].to_pylist())
    assert "no-spat-for-intersection" in reasons
    result = analyze(_logs(corpus), tmp_path, buckets=8)
    assert _table(result).equals(table)
    alone = [p for p in result.plans if p.spat_intersections == {SILENT}]
    assert alone  # the corpus and the cut give such a bucket
    assert result.spat_records_replayed[alone[0].bucket] == 1  # the first SPaT only


def _split(
    index: int,
    vehicles: dict[str, tuple[tuple[float, float, float, float] | None, int]],
    boxes: dict[int, frozenset[tuple[float, float, float, float]]],
    shared: frozenset[tuple[int, ...]] = frozenset(),
) -> FileSplit:
    return FileSplit(
        index=index,
        source=f"f{index}",
        counts=LogCounts(),
        spills=FileSpills(index=index, source=f"f{index}", map_path="", spat_paths={}, bsm_path=""),
        bsm_records=0,
        late_after_window=0,
        vehicles=vehicles,
        reach_boxes=boxes,
        shared_spats=shared,
        first_spat=None,
        spat_ids=frozenset(),
        spat_ages_s=array.array("d"),
        spat_age_receive_s=array.array("d"),
    )


def test_plan_groups_vehicles_by_the_reach_boxes_their_fixes_overlap() -> None:
    boxes = {1: frozenset({(0.0, 1.0, 0.0, 1.0)}), 2: frozenset({(5.0, 6.0, 5.0, 6.0)})}
    vehicles = {
        "a": ((0.5, 0.6, 0.5, 0.6), 10),
        "b": ((5.5, 5.6, 5.5, 5.6), 10),
        "c": ((0.2, 0.3, 0.2, 0.3), 10),
        "d": ((5.1, 5.2, 5.1, 5.2), 10),
        "e": (None, 3),  # BSMs without a fix: in some bucket, near nothing
    }
    plans = plan_buckets([_split(0, vehicles, boxes)], 2)
    by_vehicle = {v: p for p in plans for v in p.vehicles}
    assert set(by_vehicle) == set(vehicles)
    assert by_vehicle["a"] is by_vehicle["c"]
    assert by_vehicle["b"] is by_vehicle["d"]
    assert by_vehicle["a"].spat_intersections == {1}
    assert by_vehicle["b"].spat_intersections == {2}


def test_plan_merges_a_vehicles_extent_over_files_and_takes_shared_spats_together() -> None:
    """A vehicle seen in two files near intersections 1 and 3: its bucket replays both,
    and intersection 4, which shares SPaT messages with 3 (a message replaced under 4
    stops being held under 3); intersection 2, outside the merged extent, stays out."""
    boxes = {
        1: frozenset({(0.0, 1.0, 0.0, 1.0)}),
        2: frozenset({(5.0, 6.0, 50.0, 51.0)}),  # outside the extent's box (0.5..10.6)
        3: frozenset({(10.0, 11.0, 10.0, 11.0)}),
        4: frozenset({(20.0, 21.0, 20.0, 21.0)}),
    }
    first = _split(0, {"a": ((0.5, 0.6, 0.5, 0.6), 5)}, boxes)
    second = _split(1, {"a": ((10.5, 10.6, 10.5, 10.6), 5)}, {}, frozenset({(3, 4)}))
    (plan,) = plan_buckets([second, first], 1)
    assert plan.vehicles == {"a"}
    assert plan.fixes == 10
    assert plan.spat_intersections == {1, 3, 4}


def test_a_spill_gives_back_equal_records_and_shares_repeated_movement_states(
    corpus: CorpusWritten, tmp_path: Path
) -> None:
    """A SPaT spill (written by the split, read by the buckets) gives back records equal
    to those read from the log, in order; a MovementState equal to an earlier one of the
    same batch comes back as that same object (what keeps the buckets' unpickling cheap)."""
    rsu = str(corpus.rsu_files[0])
    records = [r for r in LogReader().read(rsu) if isinstance(r.message, Spat)]
    assert len(records) > 2
    spill = _Spill(str(tmp_path / "spats.pkl"))
    for i, record in enumerate(records):
        spill.add(((record.receive_unix_s, 0, i), (1001,), record))
    spill.close()
    back = [record for _key, _ids, record in _read_spill(spill.path)]
    assert back == records
    for start in range(0, len(back), SPILL_BATCH_RECORDS):
        batch = back[start : start + SPILL_BATCH_RECORDS]
        states = [m for r in batch for s in r.message.intersections for m in s.states]
        assert len({id(m) for m in states}) == len(set(states)) < len(states)
