"""The case ids, inputs and output fields of the published vector families stay stable
(issue 15, item 8): ``tests/vector_case_ids_v1.txt`` lists every case of format 1 as
first published; new cases may be added, none may disappear or change its fields."""

from __future__ import annotations

from functools import cache
from pathlib import Path
from typing import Final

from glosa_core.vectors import VectorFile, build_vector_files
from glosa_core.vectors.io import read_example_map

_PINNED: Final = Path(__file__).with_name("vector_case_ids_v1.txt")


@cache
def _files() -> tuple[VectorFile, ...]:
    return build_vector_files(generated_on="2026-12-12", example_map=read_example_map())


def _pinned() -> dict[str, tuple[str, str]]:
    out = {}
    for line in _PINNED.read_text(encoding="utf-8").splitlines():
        if line.startswith("#") or not line.strip():
            continue
        case_id, inputs, fields = line.split(" ")
        out[case_id] = (inputs, fields)
    return out


def test_every_published_case_id_still_exists() -> None:
    ids = {c.id for f in _files() for c in f.cases}
    missing = sorted(set(_pinned()) - ids)
    assert len(_pinned()) >= 282
    assert missing == []


def test_published_cases_keep_their_input_names_and_output_fields() -> None:
    pinned = _pinned()
    changed = []
    for f in _files():
        for c in f.cases:
            if c.id in pinned:
                now = (",".join(sorted(c.inputs)), ",".join(sorted(c.expected)))
                if now != pinned[c.id]:
                    changed.append((c.id, pinned[c.id], now))
    assert changed == []


def test_published_cases_keep_their_order_within_each_file() -> None:
    """New cases may be added anywhere, but the published ones keep their relative order
    (a diff of two exports then shows additions, not moves)."""
    pinned = list(_pinned())
    order = [c.id for f in _files() for c in f.cases if c.id in set(pinned)]
    assert order == pinned
