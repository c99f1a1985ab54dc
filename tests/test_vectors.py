"""Conformance vectors: export -> run-reference -> check, coverage of the documented
tables, the checker's rules, and deliberately wrong implementations that must fail on the
right cases."""

from __future__ import annotations

import json
import math
import re
import subprocess
import sys
from collections.abc import Callable
from functools import cache
from pathlib import Path
from typing import Final

import pytest

from glosa_core.edition import J2735Edition
from glosa_core.geometry import LaneFilter, compile_intersection
from glosa_core.mapdata import LaneType
from glosa_core.timemark import time_mark_seconds
from glosa_core.vectors import (
    AREAS,
    ERROR_INVALID_INPUT,
    FieldSpec,
    JsonObject,
    JsonValue,
    Provenance,
    VectorCase,
    VectorFile,
    build_vector_files,
    check_results,
    evaluate_case,
    format_report,
    run_reference,
    vector_file_from_json,
)
from glosa_core.vectors.io import (
    load_results,
    load_vector_files,
    read_example_map,
    results_document,
    write_json,
    write_vector_files,
)
from glosa_core.vectors.reference import geometry_from_json

_REPO: Final = Path(__file__).resolve().parents[1]
_DATE: Final = "2026-12-12"
_SUMMARY: Final = re.compile(r"^(\d+) passed, (\d+) failed$")
_RED_CODES: Final = (3, 4)


@cache
def _files() -> tuple[VectorFile, ...]:
    return build_vector_files(generated_on=_DATE, example_map=read_example_map())


@cache
def _reference() -> dict[str, JsonObject]:
    return run_reference(_files())


def _file(area: str) -> VectorFile:
    return next(f for f in _files() if f.area == area)


def _case(case_id: str) -> VectorCase:
    return next(c for f in _files() for c in f.cases if c.id == case_id)


def _num(value: JsonValue) -> float:
    assert isinstance(value, int | float | str)
    assert not isinstance(value, bool)
    return float(value)


# ---------------------------------------------------------------------------------------
# Export -> run-reference -> check
# ---------------------------------------------------------------------------------------


def test_exported_files_read_back_equal(tmp_path: Path) -> None:
    """Writing and reading a vector file is lossless (JSON round trip of every case)."""
    write_vector_files(tmp_path, _files())
    schemas = ["results.v1.schema.json", "vectors.v1.schema.json"]
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == sorted([*(f"{a}.v1.json" for a in AREAS), *schemas])
    loaded = load_vector_files(tmp_path)
    by_area = {f.area: f for f in loaded}
    for f in _files():
        assert by_area[f.area].to_json() == f.to_json()


def test_library_passes_its_own_exported_vectors(tmp_path: Path) -> None:
    write_vector_files(tmp_path, _files())
    loaded = load_vector_files(tmp_path)
    results = run_reference(loaded)
    results_path = tmp_path / "results.json"
    write_json(results_path, results_document("glosa_core", results))
    report = check_results(loaded, load_results(results_path))
    total = sum(len(f.cases) for f in loaded)
    assert report.ok, format_report(report)[:20]
    assert (report.passed, report.failed) == (total, 0)


def test_closed_form_frame_passes_the_frame_vectors() -> None:
    """A second implementation of the frame (glosa_core's closed form, not PROJ) passes:
    the ENU tolerance is attainable by a port."""
    from glosa_core.frame import HorizontalPlane, LocalFrame

    f = _file("geometry")
    results = dict(_reference())
    for case in f.cases:
        if case.function != "local_frame_to_enu" or "error" in case.expected:
            continue
        i = case.inputs
        ref_dm = i["ref_elevation_dm"]
        frame = LocalFrame(
            lat_deg=_num(i["ref_lat_e7"]) / 1e7,
            lon_deg=_num(i["ref_lon_e7"]) / 1e7,
            h_m=0.0 if ref_dm is None else _num(ref_dm) / 10.0,
            plane=HorizontalPlane(i["plane"]),
        )
        dm = i["elevation_dm"]
        p = frame.to_enu_fast(
            _num(i["lat_e7"]) / 1e7, _num(i["lon_e7"]) / 1e7, None if dm is None else _num(dm) / 10
        )
        results[case.id] = {"east_m": p.east_m, "north_m": p.north_m, "up_m": p.up_m}
    assert check_results((f,), results).ok


def test_generation_reads_no_clock() -> None:
    """Two generations differ only in the date they are given."""
    other = build_vector_files(generated_on="1999-01-01", example_map=read_example_map())
    for a, b in zip(_files(), other, strict=True):
        assert a.provenance.generated_on == _DATE
        assert b.provenance.generated_on == "1999-01-01"
        ja, jb = a.to_json(), b.to_json()
        ja.pop("provenance")
        jb.pop("provenance")
        assert ja == jb


def test_provenance_header_names_versions_and_editions() -> None:
    import numpy as np
    import pyproj

    import glosa_core

    prov = _file("timemark").to_json()["provenance"]
    assert isinstance(prov, dict)
    assert prov["format"] == "glosa-core-vectors"
    assert prov["format_version"] == 1
    assert prov["glosa_core_version"] == glosa_core.__version__
    assert prov["numpy_version"] == np.__version__
    assert prov["pyproj_version"] == pyproj.__version__
    assert prov["j2735_editions"] == ["2016", "2023"]


def test_every_case_has_description_and_tolerance_per_expected_field() -> None:
    for f in _files():
        assert f.cases, f.area
        for c in f.cases:
            assert c.id.startswith(f"{f.area}.{c.function}.")
            assert c.description
            assert "\n" not in c.description
            assert set(c.tolerance) == set(c.expected)
            assert set(c.expected) <= set(f.fields)


def test_exported_json_has_no_nan_or_infinity(tmp_path: Path) -> None:
    """JSON has no inf/NaN: they are written as strings (json.dumps(allow_nan=False))."""
    write_vector_files(tmp_path, _files())
    for p in tmp_path.iterdir():
        text = p.read_text(encoding="utf-8")
        assert re.search(r"[:\[,]\s*-?(NaN|Infinity)", text) is None
        json.loads(text)


# ---------------------------------------------------------------------------------------
# Coverage of the documented tables
# ---------------------------------------------------------------------------------------


def _ids(area: str, function: str | None = None) -> list[str]:
    return [c.id for c in _file(area).cases if function is None or c.function == function]


@pytest.mark.parametrize("row", range(1, 15))
def test_every_glosa_decision_row_has_a_case(row: int) -> None:
    assert any(f".g{row}-" in i for i in _ids("glosa", "glosa_advice")), row


@pytest.mark.parametrize("row", range(1, 13))
def test_every_rlvw_row_has_a_case(row: int) -> None:
    assert any(f".r{row}-" in i for i in _ids("rlvw")), row


def test_glosa_cases_reach_every_reason_and_state() -> None:
    from glosa_core.glosa import AdviceReason, ApproachState

    got = [c.expected for c in _file("glosa").cases if c.function == "glosa_advice"]
    reasons = {e.get("reason") for e in got}
    states = {e.get("state") for e in got}
    # The v1 inputs carry no later or predicted greens (glosa_advice's later_greens,
    # predicted_greens): those two reasons have no vector case yet (tests/test_glosa.py).
    no_v1_input = {AdviceReason.BAND_FOR_LATER_GREEN, AdviceReason.BAND_FOR_PREDICTED_GREEN}
    assert {r.value for r in AdviceReason if r not in no_v1_input} <= reasons
    assert {int(s) for s in ApproachState} <= states


def test_glosa_row_cases_give_their_rows_reason() -> None:
    """The id's row and the expected reason agree (hand-written table below)."""
    row_reasons = {
        1: {"signal-not-timed"},
        2: {"past-stop-line"},
        5: {"waiting-at-red"},
        6: {"stationary-near-line-on-green"},
        7: {"timing-unknown"},
        8: {"timing-stale"},
        9: {"band-for-min-end-time"},
        10: {"band-for-min-end-time"},
        11: {"band-for-all-switch-times"},
        12: {"band-for-likely-time"},
        13: {"band-for-next-green-time"},
        14: {"no-feasible-band"},
    }
    for c in _file("glosa").cases:
        m = re.search(r"\.g(\d+)-", c.id)
        if m and int(m.group(1)) in row_reasons:
            assert c.expected["reason"] in row_reasons[int(m.group(1))], c.id
        if m and int(m.group(1)) in (3, 4):
            assert c.expected["state"] == 2, c.id  # RLVW


@pytest.mark.parametrize("edition", ["2016", "2023"])
def test_every_timemark_sentinel_and_boundary_has_a_case(edition: str) -> None:
    marks = {
        c.inputs["mark_ds"]
        for c in _file("timemark").cases
        if c.function == "time_mark_seconds" and c.inputs["edition"] == edition
    }
    wanted = {-1, 0, 35999, 36000, 36001, 36009, 36010, 36111}
    if edition == "2023":
        wanted |= {36110, 36112}
    assert wanted <= marks


def test_both_matchers_run_on_the_example_map_and_the_synthetic_map() -> None:
    for function in ("match_lane", "match_lane_closest_node"):
        maps = {c.inputs["map"] for c in _file("lanematch").cases if c.function == function}
        assert {"synthetic", "example-map"} <= maps


def test_example_map_in_the_vectors_is_the_built_in_example() -> None:
    raw = _file("lanematch").maps["example-map"]
    assert isinstance(raw, dict)
    example = read_example_map().intersections[0]
    got = geometry_from_json(raw)
    assert got.ref_point == example.ref_point
    assert got.lane_width_cm == example.lane_width_cm
    for a, b in zip(got.lanes, example.lanes, strict=True):
        assert (a.lane_id, a.direction, a.lane_type) == (b.lane_id, b.direction, b.lane_type)
        assert (a.nodes, a.computed) == (b.nodes, b.computed)
        assert a.signal_groups() == b.signal_groups()


def test_sentinel_cases_use_the_minus_one_convention() -> None:
    assert _case("timemark.time_mark_seconds.e2016-m36001").expected == {"time_s": -1}
    assert _case("timemark.time_mark_seconds.e2016-m36000").expected == {"time_s": "inf"}
    assert _case("timemark.seconds_until.e2016-unknown").expected == {"until_s": None}
    assert _case("timemark.message_time_unix.timestamp-unavailable").expected == {"unix_s": -1}
    no_band = _case("glosa.glosa_advice.g1-phase-1").expected
    assert no_band["min_speed_mps"] == -1
    assert no_band["window_end_s"] == -1


def test_hand_derived_values() -> None:
    """Values worked out by hand from the specifications, not from the library."""
    exp = _case("timemark.seconds_until.rollover-next-hour").expected  # 10 s - 3590 s + 3600
    assert exp == {"until_s": 20.0}
    exp = _case("timemark.seconds_since.rollover-previous-hour").expected  # 10 + 3600 - 3595
    assert exp == {"since_s": 15.0}
    assert _case("rlvw.rlvw_warning.r3-red-warn").expected == {"warning": True}  # 100 < 120
    assert _case("rlvw.rlvw_warning.r3-red-equal").expected == {"warning": False}  # strict
    g9 = _case("glosa.glosa_advice.g9-green-paper").expected  # 120 m / 12 s = 10 m/s
    assert (g9["state"], g9["min_speed_mps"], g9["max_speed_mps"]) == (3, 10.0, 13.9)
    m = _case("lanematch.match_lane.on-centre").expected  # node 0 at x = -10 m
    assert (m["lane_id"], m["distance_to_stop_m"], m["lateral_offset_m"]) == (1, 20.0, 0.0)
    tie = _case("lanematch.match_lane_closest_node.tie-first-lane").expected
    assert (tie["lane_id"], tie["node_index"]) == (1, 0)
    xy = _case("geometry.node_offsets_to_enu.two-nodes").expected["xy_m"]
    assert xy == [[22.25, 8.08], [127.42, 6.47]]


def test_generation_refuses_a_case_list_that_disagrees_with_the_library() -> None:
    from glosa_core.errors import InvalidInputError
    from glosa_core.vectors.families._common import Builder

    b = Builder(area="timemark")
    with pytest.raises(InvalidInputError, match="refused"):
        b.add("x", "an ordinary mark", "time_mark_seconds", {"mark_ds": 5, "edition": "2016"},
              error=True)  # fmt: skip


# ---------------------------------------------------------------------------------------
# The checker's rules
# ---------------------------------------------------------------------------------------

_PROV: Final = Provenance(
    format_version=1,
    glosa_core_version="0",
    numpy_version="0",
    pyproj_version="0",
    proj_version="0",
    j2735_editions=("2016",),
    generated_on=_DATE,
)


def _one(expected: JsonObject, tolerance: dict[str, float], na: int | None = -1) -> VectorFile:
    case = VectorCase(
        id="t.f.c", description="d", function="f", inputs={}, expected=expected,
        tolerance=tolerance,
    )  # fmt: skip
    fields = {
        k: FieldSpec(unit="-", description="d", not_applicable=-1 if na == -1 else None)
        for k in (*expected, "error")
    }
    return VectorFile(area="t", provenance=_PROV, fields=fields, maps={}, cases=(case,))


@pytest.mark.parametrize(
    ("expected", "tol", "got", "ok"),
    [
        ({"x": 1.0}, 1e-6, {"x": 1.0000009}, True),
        ({"x": 1.0}, 1e-6, {"x": 1.0000011}, False),
        ({"x": "inf"}, 1e-6, {"x": "inf"}, True),
        ({"x": "inf"}, 1e-6, {"x": 1e300}, False),
        ({"x": 5.0}, 1e-6, {"x": "inf"}, False),
        ({"x": -1}, 0.0, {"x": None}, True),
        ({"x": -1}, 1e-6, {"x": 0.0}, False),
        ({"x": True}, 0.0, {"x": 1}, False),
        ({"x": 1}, 0.0, {"x": True}, False),
        ({"x": "matched"}, 0.0, {"x": "MATCHED"}, False),
        ({"x": [2, 3]}, 0.0, {"x": [2, 3]}, True),
        ({"x": [2, 3]}, 0.0, {"x": [2]}, False),
        ({"x": [[1.0, 2.0]]}, 1e-9, {"x": [[1.0, 2.0 + 1e-10]]}, True),
        ({"x": [[1.0, 2.0]]}, 1e-9, {"x": [[1.0, 2.1]]}, False),
        ({"x": 1.0}, 1e-6, {}, False),
        ({"x": 1.0}, 1e-6, {"x": 1.0, "error": "invalid-input"}, False),
        ({"error": ERROR_INVALID_INPUT}, 0.0, {"x": 1.0}, False),
        ({"error": ERROR_INVALID_INPUT}, 0.0, {"error": ERROR_INVALID_INPUT}, True),
    ],
)
def test_checker_comparison_rules(
    expected: JsonObject, tol: float, got: JsonObject, ok: bool
) -> None:
    f = _one(expected, dict.fromkeys(expected, tol))
    report = check_results((f,), {"t.f.c": got})
    assert report.ok is ok
    assert (report.passed, report.failed) == ((1, 0) if ok else (0, 1))


def test_checker_null_is_not_applicable_only_where_the_field_says_minus_one() -> None:
    f = _one({"x": -1}, {"x": 0.0}, na=None)  # a signed field: -1 is a value
    assert not check_results((f,), {"t.f.c": {"x": None}}).ok


def test_missing_case_counts_as_failed_and_unknown_ids_are_noted() -> None:
    f = _one({"x": 1.0}, {"x": 0.0})
    report = check_results((f,), {"other": {"x": 1.0}})
    assert (report.passed, report.failed) == (0, 1)
    assert report.failures[0].field == "(case)"
    lines = format_report(report)
    assert lines[-1] == "0 passed, 1 failed"
    assert "1 result(s) for unknown case ids ignored" in lines[-2]


def test_report_lines_name_id_field_expected_got_tolerance() -> None:
    f = _one({"x": 1.0}, {"x": 1e-6})
    lines = format_report(check_results((f,), {"t.f.c": {"x": 2.5}}))
    assert lines == ["FAIL t.f.c x: expected 1.0, got 2.5, tolerance 1e-06", "0 passed, 1 failed"]


def test_vector_file_reader_refuses_another_format() -> None:
    from glosa_core.errors import InvalidInputError

    doc = _file("rlvw").to_json()
    prov = doc["provenance"]
    assert isinstance(prov, dict)
    prov["format_version"] = 2
    with pytest.raises(InvalidInputError, match="format_version"):
        vector_file_from_json(doc)


# ---------------------------------------------------------------------------------------
# Deliberately wrong implementations
# ---------------------------------------------------------------------------------------

Producer = Callable[[VectorCase, VectorFile], JsonObject | None]


def _mutant_results(producer: Producer) -> dict[str, JsonObject]:
    """The reference results, with the mutant's outputs where it returns some."""
    out = dict(_reference())
    for f in _files():
        for case in f.cases:
            got = producer(case, f)
            if got is not None:
                out[case.id] = got
    return out


def _no_rollover_decoder(case: VectorCase, _f: VectorFile) -> JsonObject | None:
    # A TimeMark decoder that forgets the current-or-next-hour rule.
    if case.function not in ("seconds_until", "seconds_since") or "error" in case.expected:
        return None
    i = case.inputs
    mark = i["mark_ds"]
    assert isinstance(mark, int)
    t = time_mark_seconds(mark, edition=J2735Edition(i["edition"]))
    now = _num(i["now_s"])
    key = "until_s" if case.function == "seconds_until" else "since_s"
    if t is None:
        return {key: None}
    if math.isinf(t):
        return {key: "inf" if key == "until_s" else "-inf"}
    return {key: round(t - now if key == "until_s" else now - t, 9)}


def test_mutant_timemark_without_hour_rollover_fails_the_rollover_cases() -> None:
    report = check_results(_files(), _mutant_results(_no_rollover_decoder))
    rollover = {
        c.id
        for c in _file("timemark").cases
        if c.function in ("seconds_until", "seconds_since") and "rollover" in c.id
    }
    assert len(rollover) >= 8
    assert set(report.failed_ids) == rollover
    assert {f.field for f in report.failures} == {"until_s", "since_s"}


def _reversed_red(case: VectorCase, _f: VectorFile) -> JsonObject | None:
    # equation (3) written d > v t instead of d < v t
    if case.function not in ("rlvw_warning", "rlvw_assessment") or "error" in case.expected:
        return None
    ref = dict(_reference()[case.id])
    i = case.inputs
    d, v = _num(i["distance_m"]), _num(i["speed_mps"])
    rem = i["remaining_s"]
    if i["phase_state"] not in _RED_CODES or rem is None or _num(rem) < 0 or d <= 0 or v == 0:
        return ref
    w = d > v * _num(rem)
    ref["warning"] = w
    if case.function == "rlvw_assessment":
        can_stop = ref["can_stop"]
        ref["zone"] = ("must-stop" if can_stop else "dilemma") if w else (
            "option" if can_stop else "must-go"
        )  # fmt: skip
        ref["clears"] = not w
    return ref


def test_mutant_reversed_red_inequality_fails_the_red_cases() -> None:
    report = check_results(_files(), _mutant_results(_reversed_red))
    expected = set()
    for c in _file("rlvw").cases:
        i = c.inputs
        if "error" in c.expected or i["phase_state"] not in _RED_CODES:
            continue
        d, v, rem = _num(i["distance_m"]), _num(i["speed_mps"]), i["remaining_s"]
        if rem is not None and _num(rem) >= 0 and d > 0 and v > 0 and d != v * _num(rem):
            expected.add(c.id)
    assert "rlvw.rlvw_warning.r3-red-warn" in expected
    assert "rlvw.rlvw_warning.r8-indefinite-red" in expected
    assert set(report.failed_ids) == expected
    assert "warning" in {f.field for f in report.failures}
    # The strict equality case passes under both directions: it cannot tell them apart.
    assert "rlvw.rlvw_warning.r3-red-equal" not in report.failed_ids


def _no_speed_limit(case: VectorCase, f: VectorFile) -> JsonObject | None:
    # The band is never clamped to the speed limit.
    if f.area != "glosa" or "error" in case.expected:
        return None
    inputs = {**case.inputs, "speed_limit_mps": 1.0e4}
    return evaluate_case(case.function, inputs, f.maps)


def test_mutant_glosa_band_ignoring_the_speed_limit_fails_the_clamped_cases() -> None:
    report = check_results(_files(), _mutant_results(_no_speed_limit))
    clamped = {
        c.id
        for c in _file("glosa").cases
        if "speed_limit_mps" in c.inputs
        and c.expected.get("max_speed_mps") == c.inputs["speed_limit_mps"]
    }
    assert len(clamped) >= 8
    failed = set(report.failed_ids)
    assert clamped <= failed
    assert "glosa.glosa_advice.g14-limit-below-vmin" in failed  # now gets a band
    assert all(i.startswith("glosa.") for i in failed)
    by_id = {(x.case_id, x.field) for x in report.failures}
    assert all((i, "max_speed_mps") in by_id for i in clamped)
    # a band below the limit is unaffected
    assert "glosa.glosa_advice.g10-red-paper" not in failed


def _closest_node_skipping_node0(case: VectorCase, f: VectorFile) -> JsonObject | None:
    # The paper's matcher, brute force, that never looks at node 0 of a lane.
    if case.function != "match_lane_closest_node" or "error" in case.expected:
        return None
    raw = f.maps[str(case.inputs["map"])]
    assert isinstance(raw, dict)
    compiled = compile_intersection(geometry_from_json(raw))
    filt = LaneFilter(case.inputs["lane_filter"])
    e, n = _num(case.inputs["east_m"]), _num(case.inputs["north_m"])
    best, best_d2 = -1, math.inf
    for k in range(len(compiled.node_x_m)):
        lane_i = compiled.node_lane[k]
        lane = compiled.geometry.lane(compiled.lane_ids[lane_i])
        assert lane is not None
        if filt is LaneFilter.INGRESS and not (
            lane.is_ingress and lane.lane_type is LaneType.VEHICLE
        ):
            continue
        if compiled.node_index[k] == 0:
            continue  # the bug
        d2 = (e - compiled.node_x_m[k]) ** 2 + (n - compiled.node_y_m[k]) ** 2
        if d2 < best_d2:
            best, best_d2 = k, d2
    if best < 0:
        return dict(_reference()[case.id])
    lane_i = compiled.node_lane[best]
    sx, sy = e - compiled.lane_node0_x_m[lane_i], n - compiled.lane_node0_y_m[lane_i]
    return {
        "status": "MATCHED",
        "lane_id": compiled.lane_ids[lane_i],
        "node_index": compiled.node_index[best],
        "node_distance_m": math.sqrt(best_d2),
        "straight_to_stop_m": math.hypot(sx, sy),
        "signal_groups": list(compiled.lane_signal_groups[lane_i]),
    }


def test_mutant_closest_node_skipping_node0_fails_the_node0_cases() -> None:
    report = check_results(_files(), _mutant_results(_closest_node_skipping_node0))
    node0 = {
        c.id
        for c in _file("lanematch").cases
        if c.function == "match_lane_closest_node" and c.expected.get("node_index") == 0
    }
    assert "lanematch.match_lane_closest_node.example-centre-tie" in node0
    assert "lanematch.match_lane_closest_node.tie-first-lane" in node0
    assert set(report.failed_ids) == node0
    assert "node_index" in {f.field for f in report.failures}
    lines = format_report(report)
    assert any(
        line.startswith("FAIL lanematch.match_lane_closest_node.node-0 node_index: expected 0,")
        for line in lines
    )
    m = _SUMMARY.match(lines[-1])
    assert m is not None
    assert int(m.group(2)) == len(node0)
    assert int(m.group(1)) == sum(len(f.cases) for f in _files()) - len(node0)


# ---------------------------------------------------------------------------------------
# The command line and the porting guide's worked example
# ---------------------------------------------------------------------------------------


def _cli(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "glosa_core", "vectors", *args],
        capture_output=True,
        text=True,
        check=False,
        cwd=_REPO,
    )


def test_cli_export_run_reference_check(tmp_path: Path) -> None:
    vec = tmp_path / "vectors"
    res = tmp_path / "results.json"
    done = _cli("export", str(vec), "--date", _DATE)
    assert done.returncode == 0, done.stderr
    assert len(done.stdout.splitlines()) == len(AREAS)
    assert _cli("run-reference", str(res), "--vectors", str(vec)).returncode == 0
    done = _cli("check", str(res), "--vectors", str(vec))
    total = sum(len(f.cases) for f in _files())
    assert (done.returncode, done.stdout.splitlines()) == (0, [f"{total} passed, 0 failed"])

    doc = json.loads(res.read_text(encoding="utf-8"))
    doc["results"]["rlvw.rlvw_warning.r3-red-warn"] = {"warning": False}
    del doc["results"]["glosa.glosa_advice.g9-green-paper"]
    res.write_text(json.dumps(doc), encoding="utf-8")
    done = _cli("check", str(res), "--vectors", str(vec))
    assert done.returncode == 1
    lines = done.stdout.splitlines()
    assert (
        "FAIL rlvw.rlvw_warning.r3-red-warn warning: expected true, got false, tolerance 0.0"
        in (lines)
    )
    assert any(line.startswith("FAIL glosa.glosa_advice.g9-green-paper (case)") for line in lines)
    assert lines[-1] == f"{total - 2} passed, 2 failed"


def test_cli_reports_a_bad_results_file(tmp_path: Path) -> None:
    bad = tmp_path / "bad.json"
    bad.write_text("{}", encoding="utf-8")
    done = _cli("check", str(bad))
    assert done.returncode == 2
    assert "glosa-core vectors:" in done.stderr


def test_porting_guide_worked_example_runs_and_passes(tmp_path: Path) -> None:
    """docs/examples/rlvw_port_check.py (an RLVW port that does not import glosa_core)
    passes the RLVW vectors, and docs/porting.md shows that very script."""
    script = _REPO / "docs" / "examples" / "rlvw_port_check.py"
    write_vector_files(tmp_path, _files())
    done = subprocess.run(
        [sys.executable, str(script), str(tmp_path), str(tmp_path / "rlvw_results.json")],
        capture_output=True,
        text=True,
        check=False,
        cwd=_REPO,
    )
    n = len(_file("rlvw").cases)
    assert (done.returncode, done.stdout.splitlines()) == (0, [f"{n} passed, 0 failed"])
    guide = (_REPO / "docs" / "porting.md").read_text(encoding="utf-8")
    assert script.read_text(encoding="utf-8").strip() in guide


def test_porting_guide_case_counts_are_the_exported_counts() -> None:
    guide = (_REPO / "docs" / "porting.md").read_text(encoding="utf-8")
    for f in _files():
        row = re.search(rf"^\| `{f.area}\.v1\.json` \|(.*)$", guide, flags=re.MULTILINE)
        assert row is not None, f.area
        refused = sum("error" in c.expected for c in f.cases)
        assert row.group(1).rstrip().endswith(f"| {len(f.cases)} ({refused} refused) |"), f.area
        for function in {c.function for c in f.cases}:
            n = sum(c.function == function for c in f.cases)
            assert f"`{function}` {n}" in row.group(1), (f.area, function)
