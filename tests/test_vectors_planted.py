"""Planted behaviour changes that the pure vectors must catch (issue 15, item 2).

Each test wraps one reference evaluator (``run_reference(..., functions=...)``), plants
one realistic porting bug in the wrapper, and checks that the checker fails, on the cases
written to catch it. A behaviour change that passes every case would be a hole in the
conformance suite.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Callable, Mapping
from functools import cache
from typing import Final

import numpy as np
import pytest

from glosa_core.signal import TIME_INTERVAL_CONFIDENCE_PERCENT
from glosa_core.vectors import (
    REFERENCE_FUNCTIONS,
    JsonObject,
    JsonValue,
    VectorFile,
    build_vector_files,
    check_results,
)
from glosa_core.vectors.io import read_example_map
from glosa_core.vectors.reference import CompiledMaps, Evaluator
from tests._build import COMPILED

_DATE: Final = "2026-12-12"


@cache
def _files() -> tuple[VectorFile, ...]:
    return build_vector_files(generated_on=_DATE, example_map=read_example_map())


def _failed_with(function: str, wrapper: Evaluator) -> set[str]:
    """The ids of the failing cases when ``function`` is replaced by ``wrapper``."""
    from glosa_core.vectors import run_reference

    functions = {**REFERENCE_FUNCTIONS, function: wrapper}
    report = check_results(_files(), run_reference(_files(), functions=functions))
    return set(report.failed_ids)


def _ref(function: str) -> Evaluator:
    return REFERENCE_FUNCTIONS[function]


def _map_edit(edit: Callable[[JsonObject], None], function: str = "match_lane") -> Evaluator:
    """``function`` on MAPs whose lanes are changed by ``edit`` first."""

    def edit_all(raw: JsonObject) -> None:
        for lane in _lanes(raw):
            edit(lane)

    return _maps_edit(edit_all, function)


def _lanes(raw: JsonObject) -> list[JsonObject]:
    lanes = raw["lanes"]
    assert isinstance(lanes, list)
    out = []
    for lane in lanes:
        assert isinstance(lane, dict)
        out.append(lane)
    return out


def _maps_edit(edit: Callable[[JsonObject], object], function: str) -> Evaluator:
    """``function`` on MAPs changed by ``edit`` (each MAP, in place, on a copy)."""

    def wrapper(i: JsonObject, m: Mapping[str, JsonValue], _c: CompiledMaps) -> JsonObject:
        maps = copy.deepcopy(dict(m))
        for raw in maps.values():
            assert isinstance(raw, dict)
            edit(raw)
        return _ref(function)(i, maps, {})

    return wrapper


def _nodes(lane: JsonObject) -> list[JsonObject]:
    nodes = lane["nodes"]
    if nodes is None:
        return []
    assert isinstance(nodes, list)
    return [n for n in nodes if isinstance(n, dict)]


def _int(value: JsonValue) -> int:
    assert isinstance(value, int)
    return value


# ---------------------------------------------------------------------------------------
# Lane placement
# ---------------------------------------------------------------------------------------


def test_planted_xy_sum_not_restarted_after_latlon_is_caught() -> None:
    """A port that keeps summing XY offsets across a node-LatLon (emulated: the sum before
    the LatLon node is added to the next XY node)."""

    def edit(lane: JsonObject) -> None:
        sx = sy = 0
        carry: tuple[int, int] | None = None
        for node in _nodes(lane):
            if node["kind"] == "node-LatLon":
                carry = (sx, sy)
                continue
            if node["x_cm"] is None or node["y_cm"] is None:
                return
            if carry is not None:
                node["x_cm"] = _int(node["x_cm"]) + carry[0]
                node["y_cm"] = _int(node["y_cm"]) + carry[1]
                carry = None
            sx += _int(node["x_cm"])
            sy += _int(node["y_cm"])

    failed = _failed_with("lane_placement", _map_edit(edit, "lane_placement"))
    assert "geometry.lane_placement.latlon-after-xy" in failed


def test_planted_computed_lane_of_a_computed_lane_placed_is_caught() -> None:
    """A port that chains computed lanes (emulated: the reference's reference, offsets
    added) instead of reporting ``reference-lane-computed``."""

    def edit(raw: JsonObject) -> None:
        by_id = {_int(lane["lane_id"]): lane for lane in _lanes(raw)}
        for lane in _lanes(raw):
            comp = lane["computed"]
            if not isinstance(comp, dict):
                continue
            ref = by_id.get(_int(comp["reference_lane_id"]))
            if ref is not None and isinstance(ref["computed"], dict):
                inner = ref["computed"]
                comp["reference_lane_id"] = inner["reference_lane_id"]
                comp["offset_x_cm"] = _int(comp["offset_x_cm"]) + _int(inner["offset_x_cm"])
                comp["offset_y_cm"] = _int(comp["offset_y_cm"]) + _int(inner["offset_y_cm"])

    failed = _failed_with("lane_placement", _maps_edit(edit, "lane_placement"))
    assert "geometry.lane_placement.computed-of-computed" in failed


def test_planted_wrong_not_placed_status_names_are_caught() -> None:
    def wrapper(i: JsonObject, m: Mapping[str, JsonValue], c: CompiledMaps) -> JsonObject:
        out = _ref("lane_placement")(i, m, c)
        if out["status"] not in ("placed", "unknown-offset"):
            out["status"] = "reference-lane-not-placed"
        return out

    failed = _failed_with("lane_placement", wrapper)
    assert {
        "geometry.lane_placement.computed-of-computed",
        "geometry.lane_placement.missing-reference",
    } <= failed


def test_planted_running_width_clamped_is_caught() -> None:
    """A port that clamps the running width at 0 (emulated: widths rewritten so the
    reference's running sum is the clamped one), instead of only the reported width."""

    def edit(raw: JsonObject) -> None:
        default = raw["lane_width_cm"]
        for lane in _lanes(raw):
            width = 366 if default is None else _int(default)
            for node in _nodes(lane):
                d = node["d_width_cm"]
                if d is None:
                    continue
                clamped = max(width + _int(d), 0)
                node["d_width_cm"] = clamped - width
                width = clamped

    failed = _failed_with("lane_placement", _maps_edit(edit, "lane_placement"))
    assert "geometry.lane_placement.negative-running-width" in failed


def test_planted_unknown_reference_elevation_as_zero_is_caught() -> None:
    def edit(raw: JsonObject) -> None:
        ref = raw["ref_point"]
        assert isinstance(ref, dict)
        if ref["elevation_dm"] is None:
            ref["elevation_dm"] = 0

    failed = _failed_with("lane_placement", _maps_edit(edit, "lane_placement"))
    assert {
        "geometry.lane_placement.unknown-ref-elevation",
        "geometry.lane_placement.unknown-ref-elevation-latlon",
    } <= failed


# ---------------------------------------------------------------------------------------
# Lanes and matching
# ---------------------------------------------------------------------------------------


def test_planted_both_path_bits_read_as_egress_is_caught() -> None:
    def edit(lane: JsonObject) -> None:
        if lane["ingress_path"] and lane["egress_path"]:
            lane["ingress_path"] = False

    failed = _failed_with("match_lane", _map_edit(edit))
    assert "lanematch.match_lane.both-path-bits" in failed
    assert "lanematch.match_lane.both-path-bits-ingress-filter" in failed


def test_planted_neither_path_bit_read_as_ingress_is_caught() -> None:
    def edit(lane: JsonObject) -> None:
        if not lane["ingress_path"] and not lane["egress_path"]:
            lane["ingress_path"] = True

    assert "lanematch.match_lane.neither-path-bit" in _failed_with("match_lane", _map_edit(edit))


def test_planted_strict_width_gate_is_caught() -> None:
    """``d < half width`` instead of ``<=``: the gate shrunk by one part in 1e12."""

    def wrapper(i: JsonObject, m: Mapping[str, JsonValue], c: CompiledMaps) -> JsonObject:
        factor = i["width_factor"]
        assert isinstance(factor, float)
        return _ref("match_lane")({**i, "width_factor": factor * (1.0 - 1e-12)}, m, c)

    assert "lanematch.match_lane.width-gate-edge" in _failed_with("match_lane", wrapper)


def _scaled(name: str, factor: float) -> Evaluator:
    def wrapper(i: JsonObject, m: Mapping[str, JsonValue], c: CompiledMaps) -> JsonObject:
        value = i[name]
        assert isinstance(value, float)
        return _ref("match_lane")({**i, name: value * factor}, m, c)

    return wrapper


def test_planted_strict_search_radius_is_caught() -> None:
    """``d < radius`` instead of ``<=``: the radius shrunk by one part in 1e12."""
    failed = _failed_with("match_lane", _scaled("search_radius_m", 1.0 - 1e-12))
    assert "lanematch.match_lane.search-radius-edge" in failed


def test_planted_ambiguity_margin_inclusive_is_caught() -> None:
    """``gap <= margin`` is ambiguous instead of ``gap < margin``."""
    failed = _failed_with("match_lane", _scaled("ambiguity_margin_m", 1.0 + 1e-12))
    assert "lanematch.match_lane.ambiguity-margin-edge" in failed


def test_planted_lane_tie_to_the_last_lane_is_caught() -> None:
    """A port that lets the later lane win a tie (emulated: lanes in reverse order)."""

    def edit(raw: JsonObject) -> None:
        lanes = raw["lanes"]
        assert isinstance(lanes, list)
        lanes.reverse()

    failed = _failed_with("match_lane", _maps_edit(edit, "match_lane"))
    assert "lanematch.match_lane.lane-tie-first-lane" in failed


@pytest.mark.xfail(
    COMPILED,
    strict=True,
    reason="compiled build: a monkeypatched module function does not reach compiled callers",
)
def test_planted_vertex_tie_to_the_last_segment_is_caught(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """A port whose nearest-segment search keeps the later of two equidistant segments."""
    from glosa_core import lanematch

    original = lanematch._nearest_on_lane

    def last_wins(
        segs: tuple[tuple[int, float, float, float, float, float], ...], e: float, n: float
    ) -> tuple[float, int, float]:
        best = original(segs, e, n)
        for row in reversed(segs):
            one = original((row,), e, n)
            if one[0] == best[0]:
                return one
        return best

    monkeypatch.setattr(lanematch, "_nearest_on_lane", last_wins)
    failed = _failed_with("match_lane", _ref("match_lane"))
    assert {
        "lanematch.match_lane.vertex-tie-first-segment",
        "lanematch.match_lane.vertex-tie-first-segment-heading",
    } <= failed


def test_planted_runner_up_only_when_ambiguous_is_caught() -> None:
    def wrapper(i: JsonObject, m: Mapping[str, JsonValue], c: CompiledMaps) -> JsonObject:
        out = _ref("match_lane")(i, m, c)
        if out.get("status") == "MATCHED":
            out["runner_up_lane_id"] = -1
        return out

    assert _failed_with("match_lane", wrapper) == {
        "lanematch.match_lane.runner-up-matched",
        "lanematch.match_lane.ambiguity-margin-edge",
    }


# ---------------------------------------------------------------------------------------
# GLOSA
# ---------------------------------------------------------------------------------------


def _advice_with(change: Callable[[JsonObject], JsonObject]) -> Evaluator:
    def wrapper(i: JsonObject, m: Mapping[str, JsonValue], c: CompiledMaps) -> JsonObject:
        return _ref("glosa_advice")(change(dict(i)), m, c)

    return wrapper


def test_planted_glosa_warning_without_yellow_is_caught() -> None:
    failed = _failed_with("glosa_advice", _advice_with(lambda i: {**i, "yellow_s": None}))
    assert "glosa.glosa_advice.g11-green-yellow-in-warning" in failed


def test_planted_waiting_at_red_at_any_distance_is_caught() -> None:
    def change(i: JsonObject) -> JsonObject:
        options = i["options"]
        assert isinstance(options, dict)
        return {**i, "options": {**options, "near_line_m": 1.0e9}}

    failed = _failed_with("glosa_advice", _advice_with(change))
    assert "glosa.glosa_advice.g14-red-at-rest-beyond-near-line" in failed


def test_planted_max_end_preferred_to_next_green_is_caught() -> None:
    def change(i: JsonObject) -> JsonObject:
        if i["max_end_s"] is not None and i["next_green_s"] is not None:
            return {**i, "next_green_s": None}
        return i

    failed = _failed_with("glosa_advice", _advice_with(change))
    assert "glosa.glosa_advice.g13-red-next-green-with-max-end" in failed


def test_planted_following_green_unchecked_is_caught() -> None:
    """A port that takes any following green on green (before minEnd, or in the past)."""

    def wrapper(i: JsonObject, m: Mapping[str, JsonValue], c: CompiledMaps) -> JsonObject:
        out = _ref("glosa_advice")(i, m, c)
        nxt, green = i["next_green_s"], i["green_s"]
        if i["phase_state"] != 6 or not isinstance(nxt, float) or not isinstance(green, float):
            return out
        band = _ref("glosa_band")(
            {
                "distance_m": i["distance_m"],
                "speed_mps": i["speed_mps"],
                "window_start_s": max(nxt, 0.0),
                "window_end_s": nxt + green,
                "speed_limit_mps": i["speed_limit_mps"],
                "options": i["options"],
            },
            m,
            c,
        )
        if out["reason"] == "no-feasible-band" and band["min_speed_mps"] != -1:
            out = {**out, **band, "state": 3, "reason": "band-for-following-green"}
        return out

    failed = _failed_with("glosa_advice", wrapper)
    assert "glosa.glosa_advice.g15-green-following-green-before-min-end" in failed
    assert "glosa.glosa_advice.g15-green-following-green-stale" in failed


def test_planted_single_point_band_refused_is_caught() -> None:
    def wrapper(i: JsonObject, m: Mapping[str, JsonValue], c: CompiledMaps) -> JsonObject:
        out = _ref("glosa_band")(i, m, c)
        if out["min_speed_mps"] != -1 and out["min_speed_mps"] == out["max_speed_mps"]:
            return {"min_speed_mps": -1, "max_speed_mps": -1}
        return out

    assert "glosa.glosa_band.single-point" in _failed_with("glosa_band", wrapper)


def test_planted_confidence_table_interpolated_is_caught() -> None:
    """A port that interpolates 21 % .. 100 % linearly instead of the table."""

    def wrapper(i: JsonObject, m: Mapping[str, JsonValue], c: CompiledMaps) -> JsonObject:
        code = i["code"]
        assert isinstance(code, int)
        if not 0 <= code <= 15:
            return _ref("time_interval_confidence_probability")(i, m, c)
        return {"likely_confidence": 0.21 + code * (1.0 - 0.21) / 15.0}

    failed = _failed_with("time_interval_confidence_probability", wrapper)
    wrong = {
        f"glosa.time_interval_confidence_probability.code-{k}"
        for k, pct in enumerate(TIME_INTERVAL_CONFIDENCE_PERCENT)
        if abs(0.21 + k * 0.79 / 15.0 - pct / 100.0) > 1e-9
    }
    assert len(wrong) >= 12
    assert failed == wrong


# ---------------------------------------------------------------------------------------
# Precision: float32 arithmetic in RLVW and GLOSA
# ---------------------------------------------------------------------------------------


def _f32(value: JsonValue) -> JsonValue:
    if isinstance(value, float) and math.isfinite(value):
        return float(np.float32(value))
    if isinstance(value, dict):
        return {k: _f32(v) for k, v in value.items()}
    return value


def _float32(function: str) -> Evaluator:
    """The reference with every float input and output rounded to float32."""

    def wrapper(i: JsonObject, m: Mapping[str, JsonValue], c: CompiledMaps) -> JsonObject:
        inputs = _f32(i)
        assert isinstance(inputs, dict)
        out = _f32(_ref(function)(inputs, m, c))
        assert isinstance(out, dict)
        return out

    return wrapper


def test_planted_float32_rlvw_is_caught() -> None:
    failed = _failed_with("rlvw_warning", _float32("rlvw_warning"))
    assert {"rlvw.rlvw_warning.r1-green-just-over", "rlvw.rlvw_warning.r3-red-just-under"} <= (
        failed
    )


def test_planted_float32_glosa_is_caught() -> None:
    advice = _failed_with("glosa_advice", _float32("glosa_advice"))
    band = _failed_with("glosa_band", _float32("glosa_band"))
    assert "glosa.glosa_advice.g9-green-paper" in advice  # 13.9 is not a float32
    assert {"glosa.glosa_band.slow-down", "glosa.glosa_band.accelerate-to-limit"} <= band
    assert len(advice) >= 10


def test_naive_band_roots_differ_from_the_reference_below_the_speed_tolerance() -> None:
    """Why no vector catches a port that writes the band's quadratic roots naively (with
    cancellation): in double, over d <= 100 m, v <= 15 m/s and windows up to an hour (the
    most a TimeMark names), it differs by less than 1e-12 m/s, far inside SPEED_ATOL_MPS.
    The cancellation-free form matters for float32 ports, which the speeds do catch."""
    from glosa_core._kinematics import target_speed_for_arrival_mps
    from glosa_core.vectors.tolerances import SPEED_ATOL_MPS

    def naive(d: float, v0: float, t: float, a: float, b: float) -> float:
        if v0 * t <= d:
            p, c = v0 + a * t, v0 * v0 + 2.0 * a * d
            return p - math.sqrt(max(p * p - c, 0.0))
        p, c = v0 - b * t, v0 * v0 - 2.0 * b * d
        return p + math.sqrt(max(p * p - c, 0.0))

    worst = 0.0
    for d in (1.0, 5.0, 30.0, 100.0):
        for v0 in (0.0, 2.0, 10.0, 15.0):
            for t in (100.0, 1000.0, 2000.0, 3600.0):
                ref = target_speed_for_arrival_mps(d, v0, t, 1.0, 1.5)
                worst = max(worst, abs(naive(d, v0, t, 1.0, 1.5) - ref))
    assert 0.0 < worst < 1e-12 < SPEED_ATOL_MPS
