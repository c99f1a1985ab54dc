"""The vectors' tolerances follow the documented bounds, written once (issue 15, item 3)."""

from __future__ import annotations

from functools import cache
from pathlib import Path
from typing import Final

import pytest

from glosa_core.vectors import JsonObject, JsonValue, VectorFile, build_vector_files, check_results
from glosa_core.vectors import tolerances as tol
from glosa_core.vectors.io import read_example_map
from glosa_core.vectors.reference import run_reference

_REPO: Final = Path(__file__).resolve().parents[1]


@cache
def _files() -> tuple[VectorFile, ...]:
    return build_vector_files(generated_on="2026-12-12", example_map=read_example_map())


def test_every_case_tolerance_is_its_quantitys_bound() -> None:
    for f in _files():
        for c in f.cases:
            for name, value in c.tolerance.items():
                assert value == tol.tolerance_for(c.function, name), (c.id, name)


def _shift(value: JsonValue, by: float) -> JsonValue:
    if isinstance(value, float):
        return value + by
    if isinstance(value, list):
        return [_shift(v, by) for v in value]
    return value


def _positions_off_by(by: float) -> dict[str, JsonObject]:
    """The reference results with every local-frame position moved by ``by`` metres."""
    out = dict(run_reference(_files()))
    for f in _files():
        for c in f.cases:
            if c.function in ("lane_placement", "local_frame_to_enu") and "error" not in c.expected:
                got = dict(out[c.id])
                for name in ("xy_m", "east_m", "north_m"):
                    if name in got:
                        got[name] = _shift(got[name], by)
                out[c.id] = got
    return out


def test_positions_within_the_frame_bound_pass_in_every_position_case() -> None:
    """A port 0.3 um off (inside the frame's 1 um bound) passes placement and frame cases
    alike; before, it failed only the one lane with a node-LatLon anchor."""
    assert check_results(_files(), _positions_off_by(0.3 * tol.ENU_ATOL_M)).ok


def test_positions_beyond_the_frame_bound_fail_in_every_position_case() -> None:
    report = check_results(_files(), _positions_off_by(3.0 * tol.ENU_ATOL_M))
    failed = set(report.failed_ids)
    placed = {
        c.id
        for f in _files()
        for c in f.cases
        if c.function in ("lane_placement", "local_frame_to_enu")
        and "error" not in c.expected
        and (c.expected.get("xy_m", -1) != -1 or "east_m" in c.expected)
    }
    assert len(placed) >= 15
    assert failed == placed


@pytest.mark.parametrize(
    "name",
    [
        "TIME_ATOL_S",
        "UNIX_TIME_ATOL_S",
        "OFFSET_ATOL_M",
        "ENU_ATOL_M",
        "LATLON_ATOL_DEG",
        "LENGTH_ATOL_M",
        "ANGLE_ATOL_DEG",
        "SPEED_ATOL_MPS",
        "PROBABILITY_ATOL",
    ],
)
def test_porting_guide_gives_each_bound_with_its_name_and_value(name: str) -> None:
    guide = (_REPO / "docs" / "porting.md").read_text(encoding="utf-8")
    value = getattr(tol, name)
    rows = [line for line in guide.splitlines() if line.startswith("|") and f"`{name}`" in line]
    assert len(rows) == 1, name
    written = f"{value:.0e}".replace("e-0", "e-")  # 1e-09 -> 1e-9, as the guide writes it
    assert f"| {written} " in rows[0], (name, written, rows[0])
