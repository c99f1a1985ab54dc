"""The application layer's queue and follow switches in the SUMO loop (the sumo extra).

Usage::

    python benchmarks/app_loop_ab.py                       # the docs' table (60 cars)
    python benchmarks/app_loop_ab.py --scenario slow --seeds 1 2 --vehicles 120

Each run is :func:`glosa_core.sumo.run.run_mode` of ``Mode.GLOSA_CORE_APP`` (the whole OBU
layer, ``glosa_core.app.evaluate``, per car and step) with one of these ``AppConfig``
variants as its ``ApplicationLayerAdvisor``, on the same written scenario and seed:

* ``road-off``: ``GlosaOptions.road()``, ``use_queue_length=False``, ``follow_check=False``
  (the layer before both);
* ``road-queue``, ``road-follow``: one of the two on;
* ``road-both``: both on (the defaults), ``GlosaOptions.road()``;
* ``default-both``: ``AppConfig()`` as shipped (``GlosaOptions()``, no arrival margins).

Printed per scenario and variant: runs, mean fuel per car (g), stops per run, mean travel
time (s), and over all runs the yellow crossings of advised cars, red-light violations and
cars advised above the limit (``glosa_core.sumo.metrics.RunMetrics``). SUMO and the demand are
seeded, so the figures repeat on a machine with the same SUMO. Nothing is asserted.
``docs/application.md`` ("Drivers who do not follow") quotes the default run.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
from pathlib import Path

from glosa_core.app import AppConfig
from glosa_core.glosa import GlosaOptions
from glosa_core.sumo.app_advisor import ApplicationLayerAdvisor
from glosa_core.sumo.metrics import RunMetrics
from glosa_core.sumo.run import Mode, RunConfig, run_mode
from glosa_core.sumo.scenario import SCENARIOS
from glosa_core.sumo.scenario_files import write_scenario


def _variants() -> dict[str, AppConfig]:
    road = GlosaOptions.road()
    return {
        "road-off": AppConfig(glosa=road, follow_check=False, use_queue_length=False),
        "road-queue": AppConfig(glosa=road, follow_check=False),
        "road-follow": AppConfig(glosa=road, use_queue_length=False),
        "road-both": AppConfig(glosa=road),
        "default-both": AppConfig(),
    }


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", nargs="+", default=["slow", "queue900", "fixed", "actuated"])
    parser.add_argument("--seeds", nargs="+", type=int, default=[1, 2, 3])
    parser.add_argument("--vehicles", type=int, default=60)
    args = parser.parse_args()
    config = RunConfig()
    variants = _variants()
    print("| scenario | variant | runs | fuel g/car | stops per run | travel s | "
          "advised yellow | red | advised above limit |")  # fmt: skip
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|")
    for name in args.scenario:
        scenario = SCENARIOS[name](main_vehicles=args.vehicles)
        rows: dict[str, list[RunMetrics]] = {v: [] for v in variants}
        for seed in args.seeds:
            with tempfile.TemporaryDirectory() as tmp:
                files = write_scenario(scenario, seed, Path(tmp))
                for v, app_config in variants.items():
                    advisor = ApplicationLayerAdvisor(
                        range_m=config.range_m, config=app_config, name=v
                    )
                    rows[v].append(
                        run_mode(files, Mode.GLOSA_CORE_APP, config, advisor=advisor).metrics
                    )
        for v, ms in rows.items():
            print(
                f"| {name} | {v} | {len(ms)} "
                f"| {statistics.mean(m.fuel_per_car_g for m in ms):.2f} "
                f"| {statistics.mean(m.stops_total for m in ms):.1f} "
                f"| {statistics.mean(m.mean_travel_time_s for m in ms):.1f} "
                f"| {sum(m.advised_yellow_crossings for m in ms)} "
                f"| {sum(m.red_light_violations for m in ms)} "
                f"| {sum(m.cars_advised_above_limit for m in ms)} |"
            )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
