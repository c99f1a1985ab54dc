"""``glosa-core analyze``'s buckets replay only the SPaTs their vehicles can use, and the
rows stay the serial replay's: vehicles near different intersections, one intersection
without any SPaT (``no-spat-for-intersection``, which needs some SPaT held), several
bucket counts; the plan's rules on their own (reach boxes, shared SPaT messages)."""

from __future__ import annotations

import array
import dataclasses
from pathlib import Path
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

pa = pytest.importorskip("pyarrow")
pq = pytest.importorskip("pyarrow.parquet")

from glosa_core.analysis.cli import AnalysisResult, analyze  # noqa: E402
from glosa_core.analysis.corpus import CorpusParams, CorpusWritten, write_corpus  # noqa: E402
from glosa_core.analysis.partition import (  # noqa: E402
    _FIX_VALUES,
    SHARED_MAPS_KEPT,
    SPILL_BATCH_RECORDS,
    FileSpills,
    FileSplit,
    ReplayOptions,
    _fixes,
    _read_spill,
    _restore,
    _shared_maps,
    _Spill,
    plan_buckets,
    split_file,
)
from glosa_core.app import AppConfig, Fix, Reason  # noqa: E402
from glosa_core.bsm import BasicSafetyMessage, fix_from_bsm  # noqa: E402
from glosa_core.errors import InvalidInputError  # noqa: E402
from glosa_core.logs import LogCounts, LogReader  # noqa: E402
from glosa_core.mapdata import MapData  # noqa: E402
from glosa_core.replay_log import (  # noqa: E402
    FixRecord,
    LogReplaySummary,
    VehicleDone,
    _Replayer,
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
    last_keys: dict[str, tuple[float, int, int]] | None = None,
) -> FileSplit:
    return FileSplit(
        index=index,
        source=f"f{index}",
        counts=LogCounts(),
        spills=FileSpills(index=index, source=f"f{index}", map_path="", spat_paths={}, bsm_path=""),
        bsm_records=0,
        late_after_window=0,
        vehicles=vehicles,
        last_keys={v: (float(index), index, k) for k, v in enumerate(vehicles)}
        if last_keys is None
        else last_keys,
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


_BOX = st.tuples(*[st.floats(0.0, 10.0)] * 4).map(
    lambda b: (min(b[0], b[1]), max(b[0], b[1]), min(b[2], b[3]), max(b[2], b[3]))
)


@settings(max_examples=200, deadline=None)
@given(
    extents=st.lists(st.tuples(st.none() | _BOX, st.integers(1, 50)), max_size=60),
    buckets=st.integers(1, 6),
    max_vehicles=st.integers(1, 25),
)
def test_plan_puts_every_vehicle_in_one_bucket_of_at_most_max_vehicles(
    extents: list[tuple[tuple[float, float, float, float] | None, int]],
    buckets: int,
    max_vehicles: int,
) -> None:
    """Property of ``plan_buckets``' cap: every vehicle is in exactly one bucket, no bucket
    holds more than ``max_vehicles``, there are at least ``buckets`` buckets and at least
    the smallest multiple of it the vehicles need; with a cap no bucket reaches, the plan
    is the uncapped one (same vehicles and SPaTs per bucket)."""
    boxes = {
        1: frozenset({(0.0, 3.0, 0.0, 3.0)}),
        2: frozenset({(4.0, 7.0, 4.0, 7.0)}),
        3: frozenset({(6.0, 10.0, 0.0, 2.0)}),
    }
    vehicles = {f"v{i:03d}": e for i, e in enumerate(extents)}
    split = _split(0, vehicles, boxes)
    plans = plan_buckets([split], buckets, max_vehicles=max_vehicles)
    assert [p.bucket for p in plans] == list(range(len(plans)))
    assert len(plans) >= max(buckets, -(-len(vehicles) // max_vehicles))
    runs = buckets * max(1, -(-len(vehicles) // (buckets * max_vehicles)))  # a multiple
    assert len(plans) >= runs
    assert all(len(p.vehicles) <= max_vehicles for p in plans)
    members = [v for p in plans for v in p.vehicles]
    assert sorted(members) == sorted(vehicles)
    assert sum(p.fixes for p in plans) == sum(n for _box, n in extents)
    uncapped = plan_buckets([split], buckets, max_vehicles=10**9)
    if all(len(p.vehicles) <= max_vehicles for p in uncapped):
        assert [(p.vehicles, p.spat_intersections) for p in plans] == [
            (p.vehicles, p.spat_intersections) for p in uncapped
        ]


def test_plan_refuses_no_buckets_and_no_vehicles_per_bucket() -> None:
    split = _split(0, {"a": (None, 1)}, {})
    with pytest.raises(InvalidInputError, match="buckets"):
        plan_buckets([split], 0)
    with pytest.raises(InvalidInputError, match="max_vehicles"):
        plan_buckets([split], 1, max_vehicles=0)


def test_buckets_capped_by_vehicles_give_the_serial_rows(
    corpus: CorpusWritten, serial: Any, tmp_path: Path
) -> None:
    """One bucket asked for, at most 5 vehicles each: the corpus's 24 vehicles make at
    least 5 buckets, and the rows and summary stay the serial replay's."""
    table, summary = serial
    result = analyze(_logs(corpus), tmp_path, buckets=1, max_bucket_vehicles=5)
    assert len(result.plans) >= 5
    assert all(len(p.vehicles) <= 5 for p in result.plans)
    assert _table(result).equals(table)
    assert result.summary.lines() == summary.lines()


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


def test_a_spill_gives_back_every_value_as_pickled_and_fixes_restore_from_their_values(
    corpus: CorpusWritten, tmp_path: Path
) -> None:
    """Read back, every spill entry equals the one written, whatever its shape: a
    dataclass of six fields (``Fix``), of one field (``VehicleDone``), an enum, ``None``
    and plain values, in one batch and across batches. And a fix's field values, as the
    BSM spill holds them, restore to an equal ``Fix`` of plain floats (``_restore``: its
    slots set in the pure build, its constructor in the compiled one)."""
    obu = str(corpus.obu_files[0])
    entries: list[tuple[object, ...]] = []
    fixes: list[Fix] = []
    for i, record in enumerate(LogReader().read(obu)):
        assert isinstance(record.message, BasicSafetyMessage)
        fix = fix_from_bsm(record.message, record.receive_unix_s)
        assert fix is not None
        fixes.append(fix)
        entries.append((record.receive_unix_s, 0, i, "v", record.line, fix))
        if i % 7 == 0:
            entries.append((VehicleDone(f"v{i}"), Reason.NO_LANE, None, 1.5, "x"))
    assert len(entries) > SPILL_BATCH_RECORDS
    spill = _Spill(str(tmp_path / "entries.pkl"))
    for entry in entries:
        spill.add(entry)
    spill.close()
    assert list(_read_spill(spill.path)) == entries
    restored = [_restore(Fix, _FIX_VALUES(f)) for f in fixes]
    assert restored == fixes
    assert any(f.heading_deg is not None for f in restored)
    assert all(type(f.lat_deg) is float and type(f.time_unix_s) is float for f in restored)


def test_a_split_reads_one_object_per_repeated_map_and_otherwise_the_same_records(
    corpus: CorpusWritten,
) -> None:
    """Property of ``_shared_maps`` (what keeps the reorder window small): the records
    come out in order and value-equal to those read (a MAP's intersections equal), and
    MAPs with equal intersections are one object, also when two MAPs alternate."""
    rsu = str(corpus.rsu_files[0])
    records = list(LogReader().read(rsu))
    maps = [r for r in records if isinstance(r.message, MapData)]
    assert len(maps) > 2
    # Two MAPs alternating: every other one with a second revision of the geometry.
    first = maps[0].message
    assert isinstance(first, MapData)
    other = dataclasses.replace(
        first,
        intersections=tuple(
            dataclasses.replace(g, revision=(g.revision + 1) % 128) for g in first.intersections
        ),
    )
    mixed = [
        dataclasses.replace(r, message=other) if isinstance(r.message, MapData) and i % 2 else r
        for i, r in enumerate(records)
    ]
    for read in (records, mixed):
        out = list(_shared_maps(iter(read)))
        assert len(out) == len(read)
        for a, b in zip(read, out, strict=True):
            if isinstance(a.message, MapData):
                assert isinstance(b.message, MapData)
                assert b.message.intersections == a.message.intersections
                assert dataclasses.replace(b, message=a.message) == a
            else:
                assert b is a
        messages = [r.message for r in out if isinstance(r.message, MapData)]
        distinct = {m.intersections for m in messages}
        assert len({id(m) for m in messages}) == len(distinct) < len(messages)
    assert SHARED_MAPS_KEPT >= 2


def test_the_plan_knows_each_vehicles_last_record_over_all_files() -> None:
    """A vehicle's last key is the latest of its files' last keys (its state is dropped
    after it); each bucket gets its own vehicles' keys only."""
    boxes = {1: frozenset({(0.0, 1.0, 0.0, 1.0)}), 2: frozenset({(5.0, 6.0, 5.0, 6.0)})}
    first = _split(
        0,
        {"a": ((0.5, 0.6, 0.5, 0.6), 5), "b": ((5.5, 5.6, 5.5, 5.6), 5)},
        boxes,
        last_keys={"a": (9.0, 0, 40), "b": (3.0, 0, 7)},
    )
    second = _split(1, {"a": ((0.5, 0.6, 0.5, 0.6), 5)}, {}, last_keys={"a": (9.0, 1, 2)})
    plans = plan_buckets([first, second], 2)
    by_vehicle = {v: p for p in plans for v in p.vehicles}
    assert by_vehicle["a"].last_keys == {"a": (9.0, 1, 2)}  # equal times: the later file
    assert by_vehicle["b"].last_keys == {"b": (3.0, 0, 7)}


def test_a_vehicle_is_done_right_after_its_last_fix(corpus: CorpusWritten, tmp_path: Path) -> None:
    """The bucket's fix stream carries one VehicleDone per vehicle, keyed right after the
    vehicle's last fix (before any later key), and no fix of it follows."""
    options = ReplayOptions(
        work_dir=str(tmp_path), fixes_dir=str(tmp_path), buckets=1, config=AppConfig()
    )
    split = split_file(0, str(corpus.obu_files[0]), options)
    vehicles = frozenset(split.vehicles)
    stream = list(_fixes(split.spills, vehicles, split.last_keys))
    keys = [k for k, _item in stream]
    assert keys == sorted(keys)
    done = [i for i, (_k, item) in enumerate(stream) if isinstance(item, VehicleDone)]
    assert len(done) == len(vehicles) > 1
    for i in done:
        item = stream[i][1]
        assert isinstance(item, VehicleDone)
        before = stream[i - 1][1]
        assert isinstance(before, FixRecord)
        assert before.vehicle_id == item.vehicle_id
        assert stream[i][0][:3] == stream[i - 1][0] == split.last_keys[item.vehicle_id]
        later = [it for _k, it in stream[i + 1 :] if isinstance(it, FixRecord)]
        assert all(it.vehicle_id != item.vehicle_id for it in later)


def test_vehicle_done_drops_the_state_and_changes_no_row(corpus: CorpusWritten) -> None:
    """Property of ``VehicleDone``: the replay's rows are the same with and without a
    VehicleDone after each vehicle's last record, and the state is gone after it."""
    records = list(in_time_order([LogReader().read(p) for p in _logs(corpus)]))
    last: dict[str, int] = {}
    for i, r in enumerate(records):
        vehicle = getattr(r.message, "vehicle_id", None)
        if isinstance(vehicle, str):
            last[vehicle] = i
    with_done: list[Any] = []
    for i, r in enumerate(records):
        with_done.append(r)
        vehicle = getattr(r.message, "vehicle_id", None)
        if isinstance(vehicle, str) and last[vehicle] == i:
            with_done.append(VehicleDone(vehicle))
    assert len(with_done) == len(records) + len(last)
    plain = list(replay_records(iter(records), config=AppConfig()))
    assert list(replay_records(iter(with_done), config=AppConfig())) == plain
    replayer = _Replayer(AppConfig(), {}, (), LogReplaySummary())
    for r in records:
        replayer.step(r)
    some = next(iter(last))
    assert some in replayer._states
    replayer.step(VehicleDone(some))
    assert some not in replayer._states
