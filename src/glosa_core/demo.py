"""The demonstration: the paper's five scenarios, its displays and its plots (it prints).

``glosa-core demo`` runs RLVW 1-3 and GLOSA 1-2 (:mod:`glosa_core.sim`) on the built-in
example intersection, shows the Figure 3 (RLVW) or Figure 5 (GLOSA) display step by step,
and ends with a table of story checks (PASS/FAIL). The exit code is 0 when every check
passes, 1 otherwise. A bad flag raises :class:`~glosa_core._command.CliError` naming it
before anything runs (``glosa-core`` prints one line and exits with 2). See
``docs/demo.md``.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Final, TextIO

from glosa_core._command import CliError, naming, reason
from glosa_core.sim.gps import GpsNoise
from glosa_core.sim.output import (
    FIGURE3_HEADER,
    FIGURE5_HEADER,
    Row,
    figure3_line,
    figure5_line,
    step_row,
    table,
    write_csv,
)
from glosa_core.sim.scenarios import (
    SCENARIOS,
    STEP_S,
    Application,
    Scenario,
    ScenarioRun,
    Step,
    run_scenario,
)
from glosa_core.sim.story import StoryCheck, check_story

__all__ = ["add_demo_arguments", "run_demo"]

DEFAULT_EVERY_S: Final = 0.5  # the text display prints a line this often, and on changes
MAX_GPS_NOISE_M: Final = 1000.0  # one sigma; the example intersection is 100 m across
_PLOT_EXTRA: Final = "--plot needs matplotlib: pip install 'glosa-core[plot]'"


def add_demo_arguments(parser: argparse.ArgumentParser) -> None:
    """The ``demo`` subcommand's options."""
    parser.add_argument(
        "--scenario",
        choices=[s.name for s in SCENARIOS],
        action="append",
        help="run only this scenario (repeatable; default: all five)",
    )
    parser.add_argument(
        "--realtime", action="store_true", help="pace the steps at 10 Hz (default: no delay)"
    )
    parser.add_argument(
        "--format",
        choices=["text", "csv", "json"],
        default="text",
        help="per-step output: the paper's displays (text), or every step as CSV or JSON",
    )
    parser.add_argument("--plot", metavar="DIR", help="write one PNG per scenario (needs [plot])")
    parser.add_argument(
        "--every-s",
        type=float,
        default=DEFAULT_EVERY_S,
        metavar="S",
        help=f"text display: a line every S seconds and on changes (default {DEFAULT_EVERY_S})",
    )
    parser.add_argument(
        "--gps-noise-m",
        type=float,
        default=0.0,
        metavar="M",
        help="one-sigma GPS position noise, m, 0 to 1000 (default 0: a perfect receiver)",
    )
    parser.add_argument("--seed", type=int, default=1, help="seed of the GPS noise (default 1)")


def _key(step: Step) -> tuple[object, ...]:
    e = step.evaluation
    return (e.warning, e.approach_state, e.color, e.lane_id, e.reason, e.coasting, step.light)


def _shown(steps: Sequence[Step], every_s: float) -> list[Step]:
    """Steps the text display prints: every ``every_s`` and wherever a field changes."""
    every = max(1, round(every_s / STEP_S))
    out: list[Step] = []
    prev: tuple[object, ...] | None = None
    for k, s in enumerate(steps):
        key = _key(s)
        if k % every == 0 or key != prev:
            out.append(s)
        prev = key
    return out


def _describe(sc: Scenario) -> list[str]:
    figure = "Figure 3" if sc.application is Application.RLVW else "Figure 5"
    return [
        f"=== {sc.title} ({figure} display) ===",
        sc.story,
        f"Start {sc.start_distance_m:.0f} m before the stop line at {sc.start_speed_mps:.1f} m/s;"
        f" light {sc.start_color.value} with {sc.start_remaining_s:.1f} s left"
        f" (green {sc.green_s:.0f} s, yellow {sc.yellow_s:.0f} s, red {sc.red_s:.0f} s).",
        f"Driver: {sc.driver_summary}.",
    ]


def _print_run(run: ScenarioRun, every_s: float, realtime: bool, out: TextIO) -> None:
    sc = run.scenario
    out.write("\n".join(_describe(sc)) + "\n")
    rlvw = sc.application is Application.RLVW
    out.write((FIGURE3_HEADER if rlvw else FIGURE5_HEADER) + "\n")
    shown = {id(s) for s in _shown(run.steps, every_s)}
    for s in run.steps:
        if realtime:
            out.flush()
            time.sleep(STEP_S)
        if id(s) in shown:
            line = figure3_line(s.t_s, s.evaluation) if rlvw else figure5_line(s.t_s, s.evaluation)
            out.write(line + "\n")
    out.write("\n")


def _story_table(checks: Sequence[StoryCheck]) -> list[str]:
    rows = [[c.scenario, "PASS" if c.passed else "FAIL", c.item, c.measured] for c in checks]
    lines = ["Story checks (the paper's scenarios, measured on the runs above)"]
    lines += table(["scenario", "result", "story item", "measured"], rows)
    failed = sum(not c.passed for c in checks)
    lines.append(
        f"All {len(checks)} story checks passed."
        if failed == 0
        else f"{failed} of {len(checks)} story checks FAILED."
    )
    return lines


def _check_row(c: StoryCheck) -> Row:
    return {
        "scenario": c.scenario,
        "item": c.item,
        "expected": c.expected,
        "measured": c.measured,
        "passed": c.passed,
    }


def _parameters(sc: Scenario) -> Row:
    return {
        "start_distance_m": sc.start_distance_m,
        "start_speed_mps": sc.start_speed_mps,
        "start_color": sc.start_color.value,
        "start_remaining_s": sc.start_remaining_s,
        "green_s": sc.green_s,
        "yellow_s": sc.yellow_s,
        "red_s": sc.red_s,
        "driver": sc.driver_summary,
    }


def _noise(gps_noise_m: float, seed: int) -> GpsNoise | None:
    with naming({"position_m": "--gps-noise-m"}):  # finite and >= 0
        noise = GpsNoise(position_m=gps_noise_m, seed=seed)
    if gps_noise_m > MAX_GPS_NOISE_M:
        raise CliError(f"--gps-noise-m must be at most {MAX_GPS_NOISE_M:.0f}, got {gps_noise_m!r}")
    return None if noise.is_perfect else noise


def _plot_dir(directory: str) -> Path:
    """``--plot``'s directory, created, and matplotlib imported: both fail before a run."""
    try:
        import matplotlib  # noqa: F401  (only to fail early and clearly)
    except ImportError:
        raise CliError(_PLOT_EXTRA) from None
    path = Path(directory)
    if path.exists() and not path.is_dir():
        raise CliError(f"--plot {directory}: a file, expected a directory")
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise CliError(f"--plot {directory}: {reason(exc)}") from None
    return path


def run_demo(args: argparse.Namespace, *, out: TextIO, err: TextIO | None = None) -> int:
    """Run the selected scenarios and write their output; 0 if every story check passes.

    Raises
    ------
    CliError
        A flag cannot be used (``--every-s``, ``--gps-noise-m``, ``--plot``, or
        ``--plot`` without matplotlib); checked before any scenario runs.
    """
    err = sys.stderr if err is None else err
    names: list[str] | None = args.scenario
    chosen = [s for s in SCENARIOS if names is None or s.name in names]
    if not (math.isfinite(args.every_s) and args.every_s > 0.0):
        raise CliError(f"--every-s must be a finite number > 0, got {args.every_s!r}")
    noise = _noise(args.gps_noise_m, args.seed)
    plot_dir = None if args.plot is None else _plot_dir(args.plot)
    runs = [run_scenario(sc, noise=noise) for sc in chosen]
    checks = [c for run in runs for c in check_story(run)]
    if args.format == "text":
        for run in runs:
            _print_run(run, args.every_s, args.realtime, out)
        out.write("\n".join(_story_table(checks)) + "\n")
    elif args.format == "csv":
        write_csv((step_row(r.scenario.name, s) for r in runs for s in r.steps), out)
        err.write("\n".join(_story_table(checks)) + "\n")
    else:
        doc = {
            "scenarios": [
                {
                    "name": r.scenario.name,
                    "title": r.scenario.title,
                    "application": r.scenario.application.value,
                    "story": r.scenario.story,
                    "parameters": _parameters(r.scenario),
                    "steps": [step_row(r.scenario.name, s) for s in r.steps],
                    "checks": [_check_row(c) for c in check_story(r)],
                }
                for r in runs
            ],
            "all_passed": all(c.passed for c in checks),
        }
        json.dump(doc, out, indent=1)
        out.write("\n")
    if plot_dir is not None:
        from glosa_core.sim.plot import plot_run  # matplotlib is imported only when drawing

        for run in runs:
            written = plot_run(run, plot_dir / f"{run.scenario.name}.png")
            err.write(f"wrote {written}\n")
    return 0 if all(c.passed for c in checks) else 1
