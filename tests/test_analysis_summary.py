"""The analysis summary (green onsets, time-to-green error, warnings, exact merging) and
the corpus generator (seeded, every line a record or a counted skip, both forms)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from glosa_core.analysis.cli import analyze
from glosa_core.analysis.corpus import CorpusParams, write_corpus
from glosa_core.analysis.summary import (
    MAX_CHANGE_GAP_S,
    ApproachStats,
    SummaryAccumulator,
    green_changes,
)
from glosa_core.logs import LogReader, LogRecord, MessageKind
from glosa_core.readers import MessageForm
from glosa_core.signal import MovementPhaseState, SignalColor, signal_color
from glosa_core.sim.controller import FixedTimeController
from glosa_core.sim.output import Row, Value
from glosa_core.spat import Spat

T0 = 1_000_000_000.0  # a multiple of the 40 s cycle below
CONTROLLER = FixedTimeController(
    green_s=20.0, yellow_s=3.0, red_s=17.0, offset_s=0.0, intersection_id=7, signal_group=2
)


def _spat_record(t: float, *, stamped: float | None = None, line: int = 1) -> LogRecord:
    spat = CONTROLLER.spat_at(t if stamped is None else stamped)
    return LogRecord(
        source="s",
        line=line,
        kind=MessageKind.SPAT,
        message=spat,
        receive_unix_s=t + 0.02,
        form=MessageForm.ODE_JSON,
    )


def _stream(t_from: float, t_to: float) -> list[LogRecord]:
    n = round((t_to - t_from) / 0.1)
    return [_spat_record(round(t_from + i * 0.1, 3), line=i + 1) for i in range(n)]


def test_green_onsets_are_the_first_spat_showing_green_after_a_recent_non_green() -> None:
    changes = green_changes(_stream(T0 - 5.0, T0 + 100.0), {})
    onsets = changes[(7, 2)]
    assert onsets == [T0, T0 + 40.0, T0 + 80.0]  # every cycle's green start, to the ms
    for t in onsets:
        assert CONTROLLER.phase_at(t).color is SignalColor.GREEN
        assert CONTROLLER.phase_at(t - 0.1).color is not SignalColor.GREEN


@pytest.mark.parametrize("state", list(MovementPhaseState))
def test_a_green_onset_is_a_change_into_a_state_signal_color_calls_green(
    state: MovementPhaseState,
) -> None:
    """For every MovementPhaseState: a red SPaT then one showing that state gives an onset
    exactly where ``signal_color`` calls the state green (the tracker's own set of green
    states is that classification)."""
    red = _spat_record(T0 - 1.0)
    shown = _spat_record(T0 - 0.9, line=2)
    assert isinstance(red.message, Spat)
    assert isinstance(shown.message, Spat)
    first = red.message.intersections[0].states
    assert signal_color(first[0].current.state) is SignalColor.RED
    moved = tuple(
        dataclasses.replace(m, events=(dataclasses.replace(m.current, state=state),))
        for m in shown.message.intersections[0].states
    )
    spat = dataclasses.replace(
        shown.message,
        intersections=(dataclasses.replace(shown.message.intersections[0], states=moved),),
    )
    changes = green_changes([red, dataclasses.replace(shown, message=spat)], {})
    expected = {(7, 2): [round(T0 - 0.9, 3)]} if signal_color(state) is SignalColor.GREEN else {}
    assert changes == expected


def test_green_onsets_use_the_alias_and_ignore_late_spats() -> None:
    records = _stream(T0 - 5.0, T0 - 0.05)
    records.append(_spat_record(T0 - 0.05, stamped=T0 - 30.0))  # late: stamped in the green
    records += _stream(T0, T0 + 1.0)
    changes = green_changes(records, {7: 70})
    assert changes == {(70, 2): [T0]}


def test_no_green_onset_is_counted_across_a_gap_in_the_spats() -> None:
    before = _stream(T0 - 5.0, T0 - MAX_CHANGE_GAP_S - 0.5)
    after = _stream(T0 + 0.5, T0 + 2.0)
    assert green_changes(before + after, {}) == {}


def _row(vehicle: str, t: float, **values: Value) -> Row:
    row: Row = {
        "vehicle_id": vehicle,
        "time_unix_s": t,
        "reason": "ok",
        "intersection_id": 7,
        "lane_id": 1,
        "signal_group": 2,
        "warning": False,
        "approach_state": 4,
        "time_to_green_s": None,
    }
    row.update(values)
    return row


def test_time_to_green_error_is_predicted_minus_the_next_green_onset() -> None:
    acc = SummaryAccumulator(changes={(7, 2): [T0 + 5.5, T0 + 45.5]})
    acc.add(_row("a", T0, time_to_green_s=5.0))  # predicted T0+5.0, actual T0+5.5
    acc.add(_row("a", T0 + 6.0, time_to_green_s=40.0))  # predicted T0+46.0, actual T0+45.5
    acc.add(_row("a", T0 + 50.0, time_to_green_s=3.0))  # no later green in the log
    acc.finish()
    stats = acc.approaches[(7, 1)]
    assert stats.ttg_error_ms == {-500: 1, 500: 1}
    assert stats.ttg_without_actual == 1
    assert stats.ttg_error() == {
        "n": 2,
        "mean_s": 0.0,
        "median_s": -0.5,
        "p95_abs_s": 0.5,
        "max_abs_s": 0.5,
    }


def test_warning_onsets_count_each_vehicles_warning_going_on() -> None:
    acc = SummaryAccumulator()
    for i, w in enumerate([False, True, True, False, True]):
        acc.add(_row("a", T0 + i, warning=w, approach_state=2 if w else 4))
    acc.add(_row("b", T0, warning=True, approach_state=3))
    stats = acc.approaches[(7, 1)]
    assert (stats.fixes, stats.warning_fixes, stats.warning_onsets) == (6, 4, 3)
    assert (stats.advice_fixes, stats.speed_advice_fixes) == (4, 1)


_rows = st.lists(
    st.tuples(
        st.sampled_from(["a", "b", "c", "d"]),
        st.sampled_from(["ok", "spat-stale", "no-lane"]),
        st.booleans(),
        st.sampled_from([1, 2, 3, 4]),
        st.one_of(st.none(), st.floats(min_value=0.0, max_value=60.0).map(lambda x: round(x, 3))),
        st.sampled_from([1, 2]),
    ),
    max_size=40,
)


@settings(max_examples=60, deadline=None)
@given(_rows)
def test_merging_partitions_by_vehicle_equals_one_accumulator(
    rows: list[tuple[str, str, bool, int, float | None, int]],
) -> None:
    """Property: the counters of vehicle partitions, merged, equal those of all rows."""
    changes = {(7, 2): [T0 + 10.0, T0 + 50.0]}
    whole = SummaryAccumulator(changes=changes)
    parts = [SummaryAccumulator(changes=changes), SummaryAccumulator(changes=changes)]
    for i, (vehicle, reason, warning, state, ttg, lane) in enumerate(rows):
        row = _row(
            vehicle,
            T0 + i * 0.1,
            reason=reason,
            warning=warning,
            approach_state=state,
            time_to_green_s=ttg,
            lane_id=lane,
        )
        whole.add(row)
        parts[vehicle in ("b", "d")].add(row)
    whole.finish()
    for p in parts:
        p.finish()
    merged = SummaryAccumulator()
    for p in reversed(parts):
        merged.merge(p)
    assert merged.approaches == whole.approaches


def test_approach_stats_merge_adds_every_counter() -> None:
    a = ApproachStats(fixes=2, by_reason={"ok": 2}, warning_fixes=1, ttg_error_ms={0: 1})
    b = ApproachStats(fixes=1, by_reason={"ok": 1}, warning_onsets=1, ttg_error_ms={0: 2, 5: 1})
    a.merge(b)
    assert a == ApproachStats(
        fixes=3, by_reason={"ok": 3}, warning_fixes=1, warning_onsets=1, ttg_error_ms={0: 3, 5: 1}
    )


# ----------------------------------------------------------------------------- corpus

SMALL = CorpusParams(vehicles=6, intersections=2, files=2, duration_s=10.0, fault_rate=0.03)


def test_the_corpus_is_seeded(tmp_path: Path) -> None:
    one = write_corpus(tmp_path / "one", SMALL)
    two = write_corpus(tmp_path / "two", SMALL)
    other = write_corpus(tmp_path / "other", dataclasses.replace(SMALL, seed=1))
    assert [p.read_bytes() for p in one.files] == [p.read_bytes() for p in two.files]
    assert [p.read_bytes() for p in one.files] != [p.read_bytes() for p in other.files]
    assert sum(one.faults.values()) > 0


def test_every_corpus_line_is_a_record_or_a_counted_skip(tmp_path: Path) -> None:
    written = write_corpus(tmp_path, SMALL)
    reader = LogReader()
    lines = 0
    for path in written.files:
        lines += sum(1 for line in path.read_text().splitlines() if line.strip())
        for _record in reader.read(path):
            pass
    c = reader.counts
    assert c.read + c.skipped == lines
    assert c.read_by_kind["MAP"] == written.maps
    assert c.read_by_kind["SPAT"] == written.spats
    assert 0 < written.bsms - c.read_by_kind["BSM"] <= written.faults["corrupt"]
    assert {"decode-error", "not-a-record"} <= set(c.skipped_by_reason)


def test_script_lines_analyse_like_ode_json_lines(tmp_path: Path) -> None:
    params = dataclasses.replace(SMALL, fault_rate=0.0)
    ode = write_corpus(tmp_path / "ode", params)
    script = write_corpus(tmp_path / "script", dataclasses.replace(params, form="script"))
    assert script.files[0].read_text().startswith("MAP,")
    a = analyze([str(p) for p in ode.files], tmp_path / "a", buckets=1)
    b = analyze(
        [str(p) for p in script.files],
        tmp_path / "b",
        buckets=1,
        script_start_unix_s=params.start_unix_s,
    )
    assert a.rows > 0
    assert b.summary.fixes_by_reason == a.summary.fixes_by_reason
    assert b.accumulator.approaches == a.accumulator.approaches


def test_corpus_refuses_bad_parameters(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="intersections"):
        write_corpus(tmp_path, dataclasses.replace(SMALL, intersections=0))
    with pytest.raises(ValueError, match="form"):
        write_corpus(tmp_path, dataclasses.replace(SMALL, form="xml"))


@settings(max_examples=80, deadline=None)
@given(
    st.lists(
        st.tuples(
            st.floats(min_value=0.0, max_value=200.0).map(lambda x: round(x, 1)),
            st.floats(min_value=0.0, max_value=90.0).map(lambda x: round(x, 2)),
            st.sampled_from([1, 2]),
        ),
        max_size=60,
    ),
    st.lists(st.floats(min_value=1.0, max_value=210.0).map(lambda x: round(x, 1)), max_size=6),
)
def test_onsets_seen_while_streaming_count_as_onsets_known_in_advance(
    fixes: list[tuple[float, float, int]], onsets: list[float]
) -> None:
    """Property: a fix waiting for its green onset (the onset arrives later in the stream)
    is counted as if every onset had been known in advance: the same errors per
    millisecond per approach, and the same fixes without an actual green at the end."""
    key = (7, 2)
    greens = sorted(set(onsets))
    known = SummaryAccumulator(changes={key: [T0 + g for g in greens]})
    streamed = SummaryAccumulator()
    events: list[tuple[float, int, tuple[float, int] | None]] = [
        (t, 1, (ttg, lane)) for t, ttg, lane in fixes
    ]
    events += [(g, 0, None) for g in greens]  # an onset at time g passes before fixes at g
    for t, _kind, fix in sorted(events, key=lambda e: (e[0], e[1])):
        if fix is None:
            streamed.changes.setdefault(key, []).append(T0 + t)
            streamed._onset(key, T0 + t)
            continue
        ttg, lane = fix
        row = _row("a", T0 + t, time_to_green_s=ttg, lane_id=lane)
        known.add(row)
        streamed.add(row)
    known.finish()
    streamed.finish()
    assert streamed.approaches.keys() == known.approaches.keys()
    for approach, stats in known.approaches.items():
        mine = streamed.approaches[approach]
        assert mine.ttg_error_ms == stats.ttg_error_ms
        assert mine.ttg_without_actual == stats.ttg_without_actual
    assert sum(s.ttg_without_actual for s in known.approaches.values()) == sum(
        1 for t, _ttg, _lane in fixes if not any(g > t for g in greens)
    )
