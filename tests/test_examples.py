"""The worked examples (examples/) run and say what docs/integration.md says they say; the
guide's excerpts are verbatim from them; its field-name table names every model field."""

from __future__ import annotations

import dataclasses
import os
import re
import subprocess
import sys
from pathlib import Path
from typing import Final

import pytest

import glosa_core.mapdata
import glosa_core.spat
from tests._samples import require_sample

REPO: Final = Path(__file__).resolve().parents[1]
EXAMPLES: Final = REPO / "examples"
GUIDE: Final = REPO / "docs" / "integration.md"


def _run(script: str, *args: str) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(REPO / "src"), *filter(None, [env.get("PYTHONPATH")])])
    return subprocess.run(
        [sys.executable, str(EXAMPLES / script), *args],
        capture_output=True,
        text=True,
        env=env,
        cwd=REPO,
        timeout=300,
        check=False,
    )


def _guide_blocks(kind: str) -> list[tuple[str, str]]:
    """(tag, body) of each fenced block of the guide preceded by ``<!-- kind of F -->``."""
    text = GUIDE.read_text(encoding="utf-8")
    pattern = rf"<!-- {kind} (examples/[\w.]+) -->\n```\w+\n(.*?)```"
    return [(m.group(1), m.group(2)) for m in re.finditer(pattern, text, flags=re.DOTALL)]


def test_obu_loop_runs_from_bytes_to_display_and_crosses_on_green() -> None:
    """examples/obu_loop.py: exit 0, one display line a second with the RLVW warning first
    and then the speed advisory with a band, and the vehicle crosses on green."""
    done = _run("obu_loop.py")
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    display = lines[:-1]
    assert len(display) >= 10
    assert all(line.startswith("t=") and "lane 1  red" in line for line in display)
    assert "RED LIGHT WARNING  2 RLVW" in display[0]
    advisory = [line for line in display if "3 speed advisory" in line]
    assert len(advisory) >= 5
    assert all(re.search(r"\d+\.\d\.\.\d+\.\d m/s$", line) for line in advisory)
    assert re.fullmatch(r"crossed the stop line at t=\d+\.\d s on green", lines[-1])
    assert done.stderr == ""


def test_replay_recipe_for_the_shipped_samples_takes_the_causes_away_one_by_one() -> None:
    """examples/replay_samples.py on the shipped 12110 MAP and 12111 SPaT: as captured no
    fix is ok; the MAP age, then the alias, then the SPaT age take the causes away, and
    the last step gives ok for every held fix."""
    folder = require_sample("jpo-ode__12110_MAP__ode-json-v8.json").parent
    require_sample("jpo-ode__12111_SPAT__ode-json-v8.json")
    done = _run("replay_samples.py", str(folder))
    assert done.returncode == 0, done.stderr
    steps = {
        line[:26].strip(): line[26:].strip()
        for line in done.stdout.splitlines()
        if line[:2] in ("as", "1.", "2.", "3.")
    }
    assert steps["as captured"] == "no-map x20"
    assert "ok" not in steps["1. max_map_age_s=300"].split()
    assert "lane-acquiring x2" in steps["1. max_map_age_s=300"]
    assert steps["2. + alias 12111->12110"] == "lane-acquiring x2, spat-stale x18"
    assert steps["3. + max_spat_age_s=8"] == "lane-acquiring x2, ok x18"
    fixes = [line.split() for line in done.stdout.splitlines() if re.match(r"\s+\d+\.\d\s", line)]
    assert len(fixes) == 20
    held = [f for f in fixes if f[1] == "ok"]
    assert {(f[2], f[3], f[4]) for f in held} == {("23", "2", "protected-Movement-Allowed")}
    remaining = [float(f[5]) for f in held]
    assert remaining == sorted(remaining, reverse=True)


@pytest.mark.parametrize(
    ("script", "needs"),
    [("obu_loop.py", None), ("replay_samples.py", "jpo-ode__12111_SPAT__ode-json-v8.json")],
)
def test_the_guide_quotes_the_examples_output(script: str, needs: str | None) -> None:
    """Every line of an output block the guide quotes is a line the example prints."""
    args: list[str] = []
    if needs is not None:
        args = [str(require_sample(needs).parent)]
    blocks = [body for tag, body in _guide_blocks("output of") if tag == f"examples/{script}"]
    assert blocks
    done = _run(script, *args)
    assert done.returncode == 0, done.stderr
    printed = set(done.stdout.splitlines())
    for body in blocks:
        for line in body.splitlines():
            assert line in printed, line


def test_the_guides_code_excerpts_are_verbatim_from_the_examples() -> None:
    excerpts = _guide_blocks("excerpt of")
    assert len(excerpts) >= 5
    for tag, body in excerpts:
        source = (REPO / tag).read_text(encoding="utf-8")
        assert body in source, (tag, body)


_MODEL_MODULES: Final = (glosa_core.mapdata, glosa_core.spat)


def _table_sections() -> dict[str, list[tuple[str, str]]]:
    """Class name -> (J2735 name, Python name) rows of the guide's field-name tables."""
    text = GUIDE.read_text(encoding="utf-8")
    start = text.index("## J2735 names and the model's Python names")
    end = text.index("\n## ", start + 1)
    sections: dict[str, list[tuple[str, str]]] = {}
    current: list[tuple[str, str]] | None = None
    for line in text[start:end].splitlines():
        heading = re.fullmatch(r"### [\w-]+: `(\w+)`", line)
        if heading:
            current = sections.setdefault(heading.group(1), [])
            continue
        row = re.fullmatch(r"\| `([^`]+)`[^|]* \| `(\w+)` \|.*\|", line)
        if row and current is not None:
            current.append((row.group(1), row.group(2)))
    return sections


def test_the_field_name_table_names_every_field_of_the_model() -> None:
    """For each J2735 type in the guide's table, its Python names are exactly the fields
    of the dataclass (none missing, none invented); the names integrators guessed wrong
    are not among them."""
    sections = _table_sections()
    assert len(sections) == 16
    for name, rows in sections.items():
        cls = next(getattr(m, name) for m in _MODEL_MODULES if hasattr(m, name))
        fields = {f.name for f in dataclasses.fields(cls)}
        assert {python for _, python in rows} == fields, name
    python_names = {python for rows in sections.values() for _, python in rows}
    assert not {"lane_set", "connecting_lane", "event_state"} & python_names
    assert "GenericLane" not in sections
    assert ("laneSet", "lanes") in sections["IntersectionGeometry"]
    assert ("eventState", "state") in sections["MovementEvent"]
    assert ("connectingLane.lane", "connecting_lane_id") in sections["Connection"]
    assert ("state-time-speed", "events") in sections["MovementState"]
