"""Variants of the speed profile and of the eased band in the SUMO loop (docs/sumo.md,
"Speed profile for automated vehicles" and "The band, eased into"): SUMO's device held to
the limit, glosa_core's band, the profile with several decelerations and line-speed caps,
and the band for a driver who eases off, on the same scenarios and seeds.

    PYTHONPATH=src python benchmarks/sumo_profile_variants.py \\
        --scenario fixed fixed40 actuated queue900 --seeds 1 2 --vehicles 60

Prints one row per run and the means per scenario and variant (fuel g/car, within the
advice range and after the line, stops, yellow crossings, red violations, cars above the
limit, travel time). Needs the ``sumo`` extra.
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import tempfile
from pathlib import Path

from glosa_core.glosa import GlosaOptions
from glosa_core.sumo.advisors import Advisor, BandTarget, GlosaCoreAdvisor, ProfileLineSpeed
from glosa_core.sumo.cli import _scenarios
from glosa_core.sumo.metrics import RunMetrics
from glosa_core.sumo.run import (
    EASE_DECEL_MPS2,
    Mode,
    RunConfig,
    advisor_for,
    run_mode,
)
from glosa_core.sumo.scenario_files import write_scenario

_L, _Q = ProfileLineSpeed.LIMIT, ProfileLineSpeed.ADVISED_WITH_QUEUE


def _profile(
    name: str,
    decels: tuple[float, ...],
    cap: ProfileLineSpeed,
    *,
    min_speed_mps: float | None = None,
    held_back_s: float | None = None,
    held_back_cap: bool = False,
) -> GlosaCoreAdvisor:
    options = GlosaOptions.road()
    if min_speed_mps is not None:
        options = dataclasses.replace(options, min_advisory_speed_mps=min_speed_mps)
    return GlosaCoreAdvisor(
        target=BandTarget.PROFILE,
        profile_decels_mps2=decels,
        profile_line_speed=cap,
        name=name,
        options=options,
        blocked_headway_s=held_back_s,
        blocked_cap=held_back_cap,
    )


def _variants() -> list[tuple[str, Mode, Advisor | None]]:
    # (name, mode, advisor; None: the mode's own). New advisors at every call: a run must
    # start without the per-vehicle memory of the one before (follow check, bands shown,
    # plans), as advisor_for's advisors do, though its vehicles have the same ids.
    return [
        ("device@limit", Mode.SUMO_GLOSA_LIMIT, None),
        ("band", Mode.GLOSA_CORE, None),
        (
            "profile b0.3 band-queue",
            Mode.GLOSA_CORE,
            _profile("profile b0.3 band-queue", (0.3,), ProfileLineSpeed.BAND_WITH_QUEUE),
        ),
        ("profile b1.5 limit", Mode.GLOSA_CORE, _profile("profile b1.5 limit", (), _L)),
        (
            "profile b0.2-1.0 limit",
            Mode.GLOSA_CORE,
            _profile("profile b0.2-1.0 limit", (0.2, 0.3, 0.5, 1.0), _L),
        ),
        ("profile b0.3 limit", Mode.GLOSA_CORE, _profile("profile b0.3 limit", (0.3,), _L)),
        (
            "profile b0.3-1.0 limit",
            Mode.GLOSA_CORE,
            _profile("profile b0.3-1.0 limit", (0.3, 0.5, 1.0), _L),
        ),
        ("profile b0.3 queue", Mode.GLOSA_CORE, _profile("profile b0.3 queue", (0.3,), _Q)),
        (
            "profile b0.3 advised",
            Mode.GLOSA_CORE,
            _profile("profile b0.3 advised", (0.3,), ProfileLineSpeed.ADVISED),
        ),
        # Round 4 (docs/sumo-rounds.md, "Queues and slow drivers"): held back by the car ahead
        # (the follow check exempt), cruising down to 3 m/s, planned for the speed ahead.
        (
            "profile held",
            Mode.GLOSA_CORE,
            _profile("profile held", (0.3,), _Q, held_back_s=3.0),
        ),
        (
            "profile held v3",
            Mode.GLOSA_CORE,
            _profile("profile held v3", (0.3,), _Q, held_back_s=3.0, min_speed_mps=3.0),
        ),
        ("glosa_core-profile", Mode.GLOSA_CORE_PROFILE, None),
        # Round 8 (docs/sumo-rounds.md, "The band, eased into"): the band held back by the
        # car ahead and planned for its speed; the band for a driver who eases off at
        # 0.3 m/s², alone, with the profile mode's reading of traffic and the band's own
        # 5 m/s floor, and the mode (that, advised down to 3 m/s).
        (
            "band held",
            Mode.GLOSA_CORE,
            GlosaCoreAdvisor(blocked_headway_s=3.0, blocked_cap=True, name="band held"),
        ),
        (
            "band eased",
            Mode.GLOSA_CORE,
            GlosaCoreAdvisor(ease_decel_mps2=EASE_DECEL_MPS2, name="band eased"),
        ),
        ("ease v5", Mode.GLOSA_CORE, _ease_v5()),
        ("glosa_core-ease", Mode.GLOSA_CORE_EASE, None),
    ]


def _ease_v5() -> GlosaCoreAdvisor:
    # The mode's advisor with the band's own floor (GlosaOptions.road(): 5 m/s).
    ease = advisor_for(Mode.GLOSA_CORE_EASE, RunConfig())
    assert isinstance(ease, GlosaCoreAdvisor)
    return dataclasses.replace(ease, options=GlosaOptions.road(), name="ease v5")


def _row(name: str, m: RunMetrics) -> str:
    return (
        f"{m.scenario:9} {name:22} {m.seed:>4} {m.fuel_per_car_g:7.2f} "
        f"{m.fuel_in_range_per_car_g or 0.0:7.2f} {m.fuel_after_line_per_car_g or 0.0:7.2f} "
        f"{m.stops_total:5} {m.advised_yellow_crossings:3}/{m.yellow_crossings:<3} "
        f"{m.red_light_violations:3} {m.cars_above_limit:4} {m.mean_travel_time_s:7.1f}"
    )


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--scenario", nargs="+", default=["fixed", "fixed40", "actuated", "queue900"])
    p.add_argument("--seeds", nargs="+", type=int, default=[1, 2])
    p.add_argument("--vehicles", type=int, default=60)
    p.add_argument("--only", nargs="*", default=None, help="variant names to run")
    args = p.parse_args()
    names = {v[0] for v in _variants() if args.only is None or v[0] in args.only}
    header = (
        "scenario  variant                seed    fuel   range   after stops yel(adv/all) "
        "red >lim travel"
    )
    print(header)
    rows: dict[tuple[str, str], list[RunMetrics]] = {}
    config = RunConfig()
    with tempfile.TemporaryDirectory(prefix="glosa-profile-") as tmp:
        for scenario in _scenarios(args.scenario, args.vehicles):
            for seed in args.seeds:
                files = write_scenario(scenario, seed, Path(tmp))
                for name, mode, advisor in (v for v in _variants() if v[0] in names):
                    m = run_mode(files, mode, config, advisor=advisor).metrics
                    rows.setdefault((m.scenario, name), []).append(m)
                    print(_row(name, m), flush=True)
    print()
    print("means " + header)
    for (_, name), ms in rows.items():
        # Fuel and travel time: means over the seeds; counts: sums; "seed": the runs.
        mean = dataclasses.replace(
            ms[0],
            seed=len(ms),
            fuel_per_car_g=statistics.fmean(x.fuel_per_car_g for x in ms),
            fuel_in_range_per_car_g=statistics.fmean(x.fuel_in_range_per_car_g or 0.0 for x in ms),
            fuel_after_line_per_car_g=statistics.fmean(
                x.fuel_after_line_per_car_g or 0.0 for x in ms
            ),
            stops_total=sum(x.stops_total for x in ms),
            advised_yellow_crossings=sum(x.advised_yellow_crossings for x in ms),
            yellow_crossings=sum(x.yellow_crossings for x in ms),
            red_light_violations=sum(x.red_light_violations for x in ms),
            cars_above_limit=sum(x.cars_above_limit for x in ms),
            mean_travel_time_s=statistics.fmean(x.mean_travel_time_s for x in ms),
        )
        print("      " + _row(name, mean))


if __name__ == "__main__":
    main()
