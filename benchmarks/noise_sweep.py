"""The demo's five scenarios under GNSS position noise: blanking, warning flips, stories.

Usage::

    python benchmarks/noise_sweep.py                 # 0, 0.5, 1.5 and 3 m; seeds 0..9
    python benchmarks/noise_sweep.py --exact         # no coasting, no warning hold
    python benchmarks/noise_sweep.py --noise 3 --seeds 20 --per-seed

Each run is :func:`glosa_core.sim.scenarios.run_scenario` with seeded white Gaussian
noise on east and north (``GpsNoise(position_m=...)``, as ``glosa-core demo
--gps-noise-m``) and the demo's ``AppConfig(yellow_s=3.0)``; ``--exact`` sets
``lane_coast_fixes=0`` and ``GlosaOptions(warning_min_on_s=0, warning_release_margin_m=0)``
(the behaviour before coasting and the hold). Counted over the steps before the stop line
(true distance > 0):

* ``blanked``: fixes after the first one that showed a lane on which none is shown
  (``no-lane``, ``lane-acquiring`` or ``ambiguous-lane``): the display went blank;
* ``coasted``: fixes shown with ``Evaluation.coasting``;
* ``first lane``: when the first lane is shown, s from the start (median and latest over
  the seeds; ``never`` if not before the line);
* ``flips``: changes of the shown warning (a single warning episode is 2; every
  scenario has exactly one without noise);
* stories: :func:`glosa_core.sim.story.check_story`, PASS when every item passes.

The runs are seeded, so the figures repeat exactly on any machine; they are figures,
not tests (``tests/test_steady.py`` pins the properties at a few seeds).
"""

from __future__ import annotations

import argparse
import itertools
import math
import platform
import sys
from collections.abc import Sequence
from dataclasses import dataclass

from glosa_core.app import AppConfig, Reason
from glosa_core.glosa import GlosaOptions
from glosa_core.sim.gps import GpsNoise
from glosa_core.sim.output import table
from glosa_core.sim.scenarios import SCENARIOS, YELLOW_S, Scenario, ScenarioRun, run_scenario
from glosa_core.sim.story import check_story

_BLANK = frozenset({Reason.NO_LANE, Reason.LANE_ACQUIRING, Reason.AMBIGUOUS_LANE})


@dataclass(frozen=True, slots=True)
class Measure:
    """One run's figures."""

    blanked: int
    coasted: int
    flips: int
    first_lane_s: float | None  # when the first lane was shown, s from the start
    failed: tuple[str, ...]  # the story items that fail


def measure(run: ScenarioRun) -> Measure:
    """Blanked and coasted fixes and warning flips before the line, and failing items."""
    before = [s for s in run.steps if s.distance_m > 0.0]
    shown = False
    blanked = 0
    first: float | None = None
    for s in before:
        e = s.evaluation
        if e.lane_id is not None:
            shown = True
            first = s.t_s if first is None else first
        elif shown and e.reason in _BLANK:
            blanked += 1
    coasted = sum(s.evaluation.coasting for s in before)
    flips = sum(a.evaluation.warning != b.evaluation.warning for a, b in itertools.pairwise(before))
    failed = tuple(c.item for c in check_story(run) if not c.passed)
    return Measure(blanked=blanked, coasted=coasted, flips=flips, first_lane_s=first, failed=failed)


def config(exact: bool) -> AppConfig:
    """The demo's configuration, or the one without coasting and warning hold."""
    if not exact:
        return AppConfig(yellow_s=YELLOW_S)
    glosa = GlosaOptions(warning_min_on_s=0.0, warning_release_margin_m=0.0)
    return AppConfig(yellow_s=YELLOW_S, lane_coast_fixes=0, glosa=glosa)


def run(sc: Scenario, noise_m: float, seed: int, cfg: AppConfig) -> Measure:
    """One scenario at one noise and seed."""
    noise = GpsNoise(position_m=noise_m, seed=seed) if noise_m > 0.0 else None
    return measure(run_scenario(sc, noise=noise, config=cfg))


def _first_lane(ms: Sequence[Measure]) -> str:
    times = sorted(math.inf if m.first_lane_s is None else m.first_lane_s for m in ms)
    median, latest = times[(len(times) - 1) // 2], times[-1]
    return " / ".join("never" if t == math.inf else f"{t:.1f}" for t in (median, latest))


def _cell(m: Measure) -> str:
    return f"{m.blanked}/{m.coasted}/{m.flips} {'PASS' if not m.failed else 'FAIL'}"


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--noise", type=float, action="append", help="sigma, m (repeatable)")
    parser.add_argument("--seeds", type=int, default=10, help="seeds 0..N-1 (default 10)")
    parser.add_argument("--exact", action="store_true", help="no coasting, no warning hold")
    parser.add_argument("--per-seed", action="store_true", help="also one row per seed")
    args = parser.parse_args(argv)
    noises: list[float] = args.noise if args.noise else [0.0, 0.5, 1.5, 3.0]
    cfg = config(args.exact)
    print(f"glosa_core noise sweep; Python {platform.python_version()} on {platform.machine()}")
    print(
        "configuration: "
        + ("exact (lane_coast_fixes=0, no warning hold)" if args.exact else "demo defaults")
        + f"; seeds 0..{args.seeds - 1}; white Gaussian noise on east and north"
    )
    summary: list[list[str]] = []
    per_seed: list[list[str]] = []
    failures: list[str] = []
    for noise in noises:
        seeds = range(args.seeds) if noise > 0.0 else range(1)
        results = {sc.name: [run(sc, noise, seed, cfg) for seed in seeds] for sc in SCENARIOS}
        for sc in SCENARIOS:
            ms = results[sc.name]
            summary.append(
                [
                    f"{noise:g}",
                    sc.name,
                    str(sum(m.blanked for m in ms)),
                    str(sum(m.coasted for m in ms)),
                    str(max(m.flips for m in ms)),
                    str(sum(m.flips > 2 for m in ms)),
                    _first_lane(ms),
                    f"{sum(not m.failed for m in ms)}/{len(ms)}",
                ]
            )
            for seed, m in zip(seeds, ms, strict=True):
                failures += [f"{noise:g} m, {sc.name}, seed {seed}: {item}" for item in m.failed]
        per_seed.extend(
            [f"{noise:g}", str(seed), *(_cell(results[sc.name][seed]) for sc in SCENARIOS)]
            for seed in seeds
        )
    print()
    print("Summary over the seeds (before the stop line)")
    header = ["noise m", "scenario", "blanked", "coasted", "max flips", "runs > 2 flips"]
    header += ["first lane s (median / latest)", "stories passed"]
    print("\n".join(table(header, summary)))
    if args.per_seed:
        print()
        print("Per seed: blanked/coasted/flips and the story result")
        print("\n".join(table(["noise m", "seed", *(sc.name for sc in SCENARIOS)], per_seed)))
    print()
    print("Failing story items" if failures else "Every story item passes.")
    for line in failures:
        print("  " + line)
    return 0


if __name__ == "__main__":
    sys.exit(main())
