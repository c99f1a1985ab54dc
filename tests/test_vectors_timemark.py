"""TimeMark boundaries independent of double rounding, and the leap-second hour (issue 15,
item 4): regression tests over every tenth, and planted old behaviours the vectors catch."""

from __future__ import annotations

import math
from collections.abc import Mapping
from functools import cache

from glosa_core.edition import J2735Edition
from glosa_core.timemark import encode_time_mark, seconds_since, seconds_until, time_mark_seconds
from glosa_core.vectors import (
    REFERENCE_FUNCTIONS,
    JsonObject,
    JsonValue,
    VectorFile,
    build_vector_files,
    check_results,
    run_reference,
)
from glosa_core.vectors.io import read_example_map
from glosa_core.vectors.reference import CompiledMaps, Evaluator

_ED = J2735Edition.J2735_2016


@cache
def _files() -> tuple[VectorFile, ...]:
    return build_vector_files(generated_on="2026-12-12", example_map=read_example_map())


def _failed_with(function: str, wrapper: Evaluator) -> set[str]:
    functions = {**REFERENCE_FUNCTIONS, function: wrapper}
    return set(check_results(_files(), run_reference(_files(), functions=functions)).failed_ids)


def _num(value: JsonValue) -> float:
    assert isinstance(value, int | float)
    assert not isinstance(value, bool)
    return float(value)


def _mark(value: JsonValue) -> int:
    assert isinstance(value, int)
    return value


# ---------------------------------------------------------------------------------------
# Regression tests, every tenth of the hour
# ---------------------------------------------------------------------------------------


def test_a_mark_exactly_the_tolerance_past_is_never_folded_into_the_next_hour() -> None:
    """For every now on a tenth, the mark exactly 60 s before it is -60 s (before: 720 of
    the 35400 pairs were 3540 s, from 4.4 - 64.4 = -60.00000000000001)."""
    for now_ds in range(600, 36000):
        assert seconds_until(now_ds - 600, now_ds / 10, edition=_ED) == -60.0, now_ds


def test_a_mark_exactly_the_tolerance_ahead_is_never_folded_into_the_previous_hour() -> None:
    for now_ds in range(36000 - 600):
        assert seconds_since(now_ds + 600, now_ds / 10, edition=_ED) == -60.0, now_ds


def test_a_mark_a_tenth_beyond_the_tolerance_is_always_folded() -> None:
    for now_ds in range(601, 36000, 7):
        got = seconds_until(now_ds - 601, now_ds / 10, edition=_ED)
        assert got is not None
        assert math.isclose(got, 3539.9, abs_tol=1e-9), now_ds


def test_encoding_rounds_half_up_on_the_decimal_sum_for_every_tenth() -> None:
    """now on a tenth + 0.05 s is the next tenth (before: 2619 of 36000 rounded down)."""
    for now_ds in range(36000):
        assert encode_time_mark(0.05, now_ds / 10, edition=_ED) == (now_ds + 1) % 36000


def test_seconds_since_inside_a_leap_second_stays_in_its_documented_range() -> None:
    """Inside a leap second the hour is 3601 s: results in [-tol, 3601 - tol)."""
    for now in (3600.0, 3600.5, 3600.9):
        for mark in range(0, 36000, 37):
            got = seconds_since(mark, now, edition=_ED)
            assert got is not None
            assert -60.0 <= got < 3601.0 - 60.0, (mark, now, got)


# ---------------------------------------------------------------------------------------
# The old behaviours, planted: the vectors catch them
# ---------------------------------------------------------------------------------------


def _old_fold(delta: float, tol: float, hour: float) -> float:
    if delta < -tol:
        return delta + hour
    if delta >= hour - tol:
        return delta - hour
    return delta


def test_planted_boundaries_in_double_arithmetic_are_caught() -> None:
    """The hour rule compared in double arithmetic (0.1.0): the decimal cases fail."""

    def until(i: JsonObject, m: Mapping[str, JsonValue], c: CompiledMaps) -> JsonObject:
        mark = _mark(i["mark_ds"])
        if i["edition"] != "2016" or mark > 35999 or _num(i["now_s"]) >= 3600.0:
            return REFERENCE_FUNCTIONS["seconds_until"](i, m, c)
        t = time_mark_seconds(mark, edition=_ED)
        assert t is not None
        now, tol = _num(i["now_s"]), _num(i["past_tolerance_s"])
        return {"until_s": round(_old_fold(t - now, tol, 3600.0), 9)}

    failed = _failed_with("seconds_until", until)
    assert "timemark.seconds_until.past-at-tolerance-decimal" in failed


def test_planted_seconds_since_without_the_leap_hour_is_caught() -> None:
    """0.1.0's seconds_since inside a leap second: now - t, never folded."""

    def since(i: JsonObject, m: Mapping[str, JsonValue], c: CompiledMaps) -> JsonObject:
        now = _num(i["now_s"])
        mark = _mark(i["mark_ds"])
        if now < 3600.0 or mark > 35999:
            return REFERENCE_FUNCTIONS["seconds_since"](i, m, c)
        return {"since_s": round(now - mark / 10, 9)}

    failed = _failed_with("seconds_since", since)
    assert failed == {"timemark.seconds_since.rollover-now-in-leap-second-next-hour"}


def test_planted_encoder_rounding_the_double_sum_is_caught() -> None:
    def encode(i: JsonObject, m: Mapping[str, JsonValue], c: CompiledMaps) -> JsonObject:
        out = REFERENCE_FUNCTIONS["encode_time_mark"](i, m, c)
        if "error" in out or _num(i["seconds_from_now"]) >= 3600.0:
            return out
        total = _num(i["now_s"]) + _num(i["seconds_from_now"])
        return {"mark_ds": math.floor(total * 10.0 + 0.5) % 36000}

    assert "timemark.encode_time_mark.half-up-decimal" in _failed_with("encode_time_mark", encode)
