"""Scenario vectors for ``evaluate`` (issue 15, item 1): what they cover, that a port's
results written through the results file pass, and that planted bugs in the per-fix
function (a hysteresis count, a trust check, yellow learning, band smoothing) fail."""

from __future__ import annotations

import dataclasses
import json
import re
from collections.abc import Mapping, Sequence
from functools import cache
from pathlib import Path
from typing import Final

import pytest

from glosa_core.app import (
    AppConfig,
    AppState,
    Evaluation,
    Fix,
    PreparedMap,
    Reason,
    ReceivedSpat,
    evaluate,
)
from glosa_core.errors import InvalidInputError
from glosa_core.vectors import (
    REFERENCE_FUNCTIONS,
    JsonObject,
    JsonValue,
    VectorFile,
    build_vector_files,
    check_record,
    check_results,
    format_report,
    run_reference,
    vector_file_from_json,
)
from glosa_core.vectors.families.scenarios import BASE_CONFIG
from glosa_core.vectors.io import (
    load_results_document,
    read_captures,
    read_example_map,
    results_document,
    write_json,
)
from glosa_core.vectors.reference import CompiledMaps, Evaluator
from glosa_core.vectors.replay import PER_FIX_FIELDS, Step, replay_scenario
from glosa_core.vectors.tolerances import EVALUATE_SPEED_ATOL_MPS
from tests._samples import samples_dir

_DATE: Final = "2026-12-12"
_REPO: Final = Path(__file__).resolve().parents[1]


@cache
def _files() -> tuple[VectorFile, ...]:
    return build_vector_files(generated_on=_DATE, example_map=read_example_map())


def _scenarios() -> VectorFile:
    return next(f for f in _files() if f.area == "scenarios")


def _case(name: str) -> tuple[JsonObject, JsonObject]:
    c = next(c for c in _scenarios().cases if c.id == f"scenarios.evaluate.{name}")
    return c.inputs, c.expected


def _column(expected: JsonObject, name: str) -> list[JsonValue]:
    value = expected[name]
    assert isinstance(value, list)
    return value


def _failures_with(evaluator: Evaluator, *, only: str | None = None) -> tuple[set[str], list[str]]:
    """Failing scenario case ids and report lines with ``evaluate`` replaced (on every
    scenario case, or only on case ``only``)."""
    functions = {**REFERENCE_FUNCTIONS, "evaluate": evaluator}
    f = _scenarios()
    if only is not None:
        f = dataclasses.replace(f, cases=tuple(c for c in f.cases if c.id.endswith(only)))
    files = (f,)
    report = check_results(files, run_reference(files, functions=functions))
    return set(report.failed_ids), format_report(report)


def _with_config(**changes: JsonValue) -> Evaluator:
    """The reference on inputs whose config is changed (a port with other parameters)."""

    def wrapper(i: JsonObject, m: Mapping[str, JsonValue], c: CompiledMaps) -> JsonObject:
        config = i["config"]
        assert isinstance(config, dict)
        return replay_scenario({**i, "config": {**config, **changes}}, m, c)

    return wrapper


def _with_step(step: Step) -> Evaluator:
    def wrapper(i: JsonObject, m: Mapping[str, JsonValue], c: CompiledMaps) -> JsonObject:
        return replay_scenario(i, m, c, step=step)

    return wrapper


# ---------------------------------------------------------------------------------------
# Coverage
# ---------------------------------------------------------------------------------------


def test_scenario_cases_reach_every_reason_code() -> None:
    """The union of the per-fix reasons over the scenario cases is the set of Reason
    members: a new reason needs a scenario."""
    seen = {r for c in _scenarios().cases for r in _column(c.expected, "reason")}
    assert seen == {r.value for r in Reason}


def test_every_scenario_case_has_one_entry_per_fix_in_every_column() -> None:
    for c in _scenarios().cases:
        fixes = c.inputs["fixes"]
        assert isinstance(fixes, list), c.id
        assert fixes, c.id
        assert list(c.expected) == list(PER_FIX_FIELDS), c.id
        for name in PER_FIX_FIELDS:
            assert len(_column(c.expected, name)) == len(fixes), (c.id, name)


def test_every_case_writes_the_base_config_explicitly() -> None:
    """A new default cannot change what a case tests: every case names the fields of
    BASE_CONFIG (with its own values where it sets them)."""
    for c in _scenarios().cases:
        config = c.inputs["config"]
        assert isinstance(config, dict)
        assert set(BASE_CONFIG) <= set(config), c.id


def test_base_config_values_are_the_documented_defaults_where_not_overridden() -> None:
    """BASE_CONFIG equals AppConfig's defaults except yellow_s (3 s known, as the paper),
    and the defaults table of docs/porting.md lists every AppConfig field with its
    default."""
    default = AppConfig()
    for name, value in BASE_CONFIG.items():
        if name == "yellow_s":
            continue
        got = getattr(default, name)
        assert (got.value if name == "edition" else got) == value, name
    guide = (_REPO / "docs" / "porting.md").read_text(encoding="utf-8")
    for f in dataclasses.fields(AppConfig):
        assert re.search(rf"^\| `{f.name}` \|", guide, flags=re.MULTILINE), f.name


def test_porting_guide_names_every_app_state_field() -> None:
    guide = (_REPO / "docs" / "porting.md").read_text(encoding="utf-8")
    for name in AppState._fields:
        assert re.search(rf"^\| `{name}` \|", guide, flags=re.MULTILINE), name


def test_lane_cases_acquire_hold_switch_and_drop() -> None:
    _, e = _case("lane-acquire-hold-drop")
    reasons = _column(e, "reason")
    assert reasons[:4] == ["no-lane", "lane-acquiring", "lane-acquiring", "ok"]
    coasting = _column(e, "coasting")
    # lane_drop_fixes - 1 misses: still held, and coasted (lane_coast_fixes 4, within 1 s)
    assert reasons[8:12] == ["ok"] * 4
    assert coasting[8:12] == [True] * 4
    assert reasons[12:15] == ["ok"] * 3
    assert coasting[12:15] == [False] * 3
    assert reasons[15:19] == ["ok"] * 4  # coasted again
    assert coasting[15:19] == [True] * 4
    assert reasons[19] == "no-lane"  # dropped at the 5th miss
    assert not coasting[19]
    assert reasons[20:23] == ["lane-acquiring", "lane-acquiring", "ok"]
    _, e = _case("lane-hold-and-switch")
    lanes = _column(e, "lane_id")
    # held through the 8 fixes inside half width + margin, switched at the first outside;
    # back after lane_switch_fixes (5) fixes nearer lane 1
    assert lanes == [-1, -1] + [1] * 11 + [2] * 5 + [2] * 4 + [1] * 6


def test_band_case_is_narrower_than_the_band_of_each_fix_somewhere() -> None:
    """The band hysteresis decides the output: replayed without it (a huge widening
    rate), the maximum differs at some fixes, and is never narrower there."""
    i, e = _case("band-hysteresis")
    config = i["config"]
    assert isinstance(config, dict)
    raw = replay_scenario({**i, "config": {**config, "band_widen_rate_mps_per_s": 1e6}}, {
        **_scenarios().maps})  # fmt: skip
    smooth, free = _column(e, "max_speed_mps"), _column(raw, "max_speed_mps")
    differ = [
        k
        for k, (a, b) in enumerate(zip(smooth, free, strict=True))
        if isinstance(a, float) and isinstance(b, float) and abs(a - b) > 0.01
    ]
    assert len(differ) >= 5
    assert all(_num(smooth[k]) < _num(free[k]) for k in differ)


def _num(value: JsonValue) -> float:
    assert isinstance(value, int | float)
    assert not isinstance(value, bool)
    return float(value)


# ---------------------------------------------------------------------------------------
# A port through the results file
# ---------------------------------------------------------------------------------------


def test_reference_results_written_through_the_results_file_pass(tmp_path: Path) -> None:
    path = tmp_path / "results.json"
    files = (_scenarios(),)
    write_json(path, results_document("replay", run_reference(files)))
    implementation, results = load_results_document(path)
    report = check_results(files, results)
    assert implementation == "replay"
    assert (report.passed, report.failed) == (len(_scenarios().cases), 0)


def test_vector_file_round_trips_through_json_strictly() -> None:
    f = _scenarios()
    doc = json.loads(json.dumps(f.to_json()))
    assert vector_file_from_json(doc) == f
    doc["cases"][0]["inputs"]["fixes"][1]["speed"] = 1.0
    with pytest.raises(InvalidInputError, match=r"cases\[0\]\.inputs\.fixes\[1\]"):
        vector_file_from_json(doc)
    doc = json.loads(json.dumps(f.to_json()))
    doc["cases"][2]["inputs"]["spats"][0]["intersections"][0]["states"][0]["events"][0]["phase"] = 3
    with pytest.raises(InvalidInputError, match=r"cases\[2\]\.inputs\.spats\[0\]"):
        vector_file_from_json(doc)
    doc = json.loads(json.dumps(f.to_json()))
    doc["cases"][0]["inputs"]["config"]["lane_aquire_fixes"] = 3
    with pytest.raises(InvalidInputError, match="lane_aquire_fixes"):
        vector_file_from_json(doc)


def test_a_wrong_entry_is_reported_with_case_fix_index_and_field() -> None:
    files = (_scenarios(),)
    results = run_reference(files)
    case_id = "scenarios.evaluate.lane-hold-and-switch"
    lanes = results[case_id]["lane_id"]
    assert isinstance(lanes, list)
    lanes[13] = 1
    speeds = results[case_id]["max_speed_mps"]
    assert isinstance(speeds, list)
    speeds[15] = _num(speeds[15]) + 2 * EVALUATE_SPEED_ATOL_MPS
    warnings = results["scenarios.evaluate.paper-rlvw1"]["warning"]
    assert isinstance(warnings, list)
    warnings.pop()
    report = check_results(files, results)
    lines = format_report(report)
    assert f"FAIL {case_id} fix 13 lane_id: expected 2, got 1, tolerance 0.0" in lines
    assert any(line.startswith(f"FAIL {case_id} fix 15 max_speed_mps:") for line in lines)
    n = len(_column(_case("paper-rlvw1")[1], "warning"))
    assert any(
        line.startswith(f"FAIL scenarios.evaluate.paper-rlvw1 fix {n - 1} warning:")
        for line in lines
    )
    record = check_record(files, report, implementation="x")
    failures = record["failures"]
    assert isinstance(failures, list)
    assert {"case_id": case_id, "fix_index": 13, "field": "lane_id"}.items() <= _obj(
        failures[0]
    ).items()


def _obj(value: JsonValue) -> JsonObject:
    assert isinstance(value, dict)
    return value


def test_a_null_not_applicable_entry_passes_where_minus_one_is_expected() -> None:
    files = (_scenarios(),)
    results = run_reference(files)
    for outputs in results.values():
        for name in ("lane_id", "distance_m", "min_speed_mps"):
            column = outputs[name]
            assert isinstance(column, list)
            outputs[name] = [None if v == -1 else v for v in column]
    assert check_results(files, results).ok


# ---------------------------------------------------------------------------------------
# Planted bugs in the per-fix function
# ---------------------------------------------------------------------------------------


def test_planted_lane_acquire_count_off_by_one_is_caught() -> None:
    failed, lines = _failures_with(
        _with_config(lane_acquire_fixes=_int(BASE_CONFIG["lane_acquire_fixes"]) + 1)
    )
    assert "scenarios.evaluate.lane-acquire-hold-drop" in failed
    assert len(failed) >= 15
    assert any(' fix 3 reason: expected "ok", got "lane-acquiring"' in line for line in lines)


def test_planted_lane_switch_and_drop_counts_off_by_one_are_caught() -> None:
    switch = _int(BASE_CONFIG["lane_switch_fixes"])
    for wrong in (switch - 1, switch + 1):
        failed, _ = _failures_with(
            _with_config(lane_switch_fixes=wrong), only="lane-hold-and-switch"
        )
        assert "scenarios.evaluate.lane-hold-and-switch" in failed, wrong
    drop = _int(BASE_CONFIG["lane_drop_fixes"])
    for wrong in (drop - 1, drop + 1):
        failed, _ = _failures_with(
            _with_config(lane_drop_fixes=wrong), only="lane-acquire-hold-drop"
        )
        assert "scenarios.evaluate.lane-acquire-hold-drop" in failed, wrong


def _int(value: JsonValue) -> int:
    assert isinstance(value, int)
    return value


def _ignoring(reason: Reason) -> Step:
    """A port that misses one trust check: where the reference gives ``reason``, it
    evaluates the fix as if no earlier message had been trusted (nothing to contradict)."""

    def step(
        fix: Fix,
        maps: Sequence[PreparedMap],
        spats: Sequence[ReceivedSpat],
        state: AppState,
        config: AppConfig,
    ) -> tuple[Evaluation, AppState]:
        ev, new = evaluate(fix, maps, spats, state, config)
        if ev.reason is reason:
            fresh = state._replace(timing_memory=None, untrusted_until_unix_s=None)
            return evaluate(fix, maps, spats, fresh, config)
        return ev, new

    return step


def test_planted_missed_phase_change_check_is_caught() -> None:
    failed, lines = _failures_with(_with_step(_ignoring(Reason.PHASE_CHANGED_BEFORE_MIN_END)))
    assert failed == {"scenarios.evaluate.phase-changed-before-min-end"}
    case = "scenarios.evaluate.phase-changed-before-min-end"
    assert (
        f'FAIL {case} fix 5 reason: expected "phase-changed-before-min-end", got "ok",'
        " tolerance 0.0" in lines
    )


@pytest.mark.parametrize(
    ("reason", "case"),
    [
        (Reason.MIN_END_MOVED_EARLIER, "min-end-moved-earlier"),
        (Reason.MAX_END_MOVED_LATER, "max-end-moved-later"),
        (Reason.UNTRUSTED_AFTER_CONTRADICTION, "phase-changed-before-min-end"),
    ],
)
def test_planted_missed_consistency_checks_are_caught(reason: Reason, case: str) -> None:
    failed, _ = _failures_with(_with_step(_ignoring(reason)), only=case)
    assert failed == {f"scenarios.evaluate.{case}"}


def test_planted_yellow_never_learned_is_caught() -> None:
    """A port that keeps yellow 0 s instead of learning it warns in the green."""
    failed, _ = _failures_with(_with_config(yellow_s=0.0), only="yellow-learning")
    assert "scenarios.evaluate.yellow-learning" in failed


def test_planted_band_without_hysteresis_is_caught() -> None:
    failed, _ = _failures_with(_with_config(band_widen_rate_mps_per_s=1e6), only="band-hysteresis")
    assert "scenarios.evaluate.band-hysteresis" in failed


def test_planted_stale_spat_accepted_is_caught() -> None:
    failed, lines = _failures_with(_with_config(max_spat_age_s=2.0), only="spat-age-skew-order")
    assert "scenarios.evaluate.spat-age-skew-order" in failed
    assert any('fix 7 reason: expected "spat-stale"' in line for line in lines)


# ---------------------------------------------------------------------------------------
# The captures' case (where the samples are present)
# ---------------------------------------------------------------------------------------


def _samples() -> Path:
    d = samples_dir()
    if d is None:
        pytest.skip("J2735 samples not found (set GLOSA_SAMPLES or place ../shared)")
    return d


def test_capture_case_from_the_samples_passes_and_embeds_the_values() -> None:
    captures = read_captures(_samples())
    files = build_vector_files(
        generated_on=_DATE, example_map=read_example_map(), captures=captures
    )
    f = next(f for f in files if f.area == "scenarios")
    case = next(c for c in f.cases if c.id == "scenarios.evaluate.capture-12110-12111")
    assert len(f.cases) == len(_scenarios().cases) + 1
    reasons = _column(case.expected, "reason")
    assert "no-spat-for-intersection" in reasons
    assert reasons[-1] == "ok"
    assert "capture-12110" in f.maps
    text = json.dumps(f.to_json())
    assert "samples" not in text  # values embedded, no file named
    assert ".json" not in text
    assert check_results((f,), run_reference((f,))).ok


def test_cli_export_with_samples_adds_the_capture_case_and_a_bad_folder_is_one_line(
    tmp_path: Path,
) -> None:
    import subprocess
    import sys

    def cli(*args: str) -> subprocess.CompletedProcess[str]:
        return subprocess.run(
            [sys.executable, "-m", "glosa_core", "vectors", *args],
            capture_output=True,
            text=True,
            check=False,
            cwd=_REPO,
        )

    done = cli("export", str(tmp_path / "none"), "--date", _DATE, "--samples", str(tmp_path))
    assert done.returncode == 2
    assert len(done.stderr.strip().splitlines()) == 1
    assert "--samples" in done.stderr
    samples = _samples()
    out = tmp_path / "vectors"
    done = cli("export", str(out), "--date", _DATE, "--samples", str(samples))
    assert done.returncode == 0, done.stderr
    n = len(_scenarios().cases) + 1
    assert f"{out / 'scenarios.v1.json'}: {n} cases" in done.stdout.splitlines()
    res = tmp_path / "results.json"
    assert cli("run-reference", str(res), "--vectors", str(out)).returncode == 0
    done = cli("check", str(res), "--vectors", str(out), "--only", "evaluate")
    assert (done.returncode, done.stdout.splitlines()) == (0, [f"{n} passed, 0 failed"])
