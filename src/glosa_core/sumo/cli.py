"""``glosa-core sumo-eval``: the modes on the same scenarios and seeds, as tables (runs,
means with 95 % intervals, the issue-16 targets as ratios), as JSON and as plots.

:func:`sumo_eval_main` is the command's body; the package's ``glosa-core`` entry point
hooks it in as the ``sumo-eval`` sub-command. Exit status 0 on success; 2 on bad arguments
(argparse's usage, or one line naming the flag: every flag, ``--json`` and ``--workdir``
included, is checked before SUMO is looked for or run); 3 when SUMO is not installed (the
``sumo`` extra); 130 on ^C.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import statistics
import sys
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import Final

from glosa_core._command import CliError, check_output_path, naming, reason, run_command
from glosa_core.glosa import GlosaOptions
from glosa_core.sumo.advisors import DEFAULT_RANGE_M, BandTarget
from glosa_core.sumo.metrics import RunMetrics
from glosa_core.sumo.report import (
    format_intervals,
    format_targets,
    interval_table,
    plot_scenarios,
    target_rows,
)
from glosa_core.sumo.run import Mode, RunConfig, run_mode
from glosa_core.sumo.scenario import SCENARIOS, Scenario, demand
from glosa_core.sumo.scenario_files import write_scenario

__all__ = ["Row", "format_table", "mean_rows", "sumo_eval_main"]

_DEFAULT_MODES: Final = (
    Mode.NONE,
    Mode.SUMO_GLOSA,
    Mode.SUMO_GLOSA_LIMIT,
    Mode.GLOSA_CORE,
    Mode.GLOSA_CORE_PROFILE,
    Mode.GLOSA_CORE_EASE,
)
_EXIT_NO_SUMO: Final = 3
_OPTIONS: Final = {
    "road": GlosaOptions.road,
    "default": GlosaOptions,
    "paper": GlosaOptions.paper,
}
_MEAN_SEED: Final = -1  # the seed of a row that averages the seeds
_FLAG_OF: Final = {  # the parameters of Scenario, RunConfig and demand by their flags
    "main_vehicles": "--vehicles",
    "range_m": "--range-m",
    "step_length_s": "--step-length",
    "seed": "--seeds",
    "arrival_margin_start_s": "--margin-start",
    "arrival_margin_end_s": "--margin-end",
}
_COLUMNS: Final = (
    ("scenario", "scenario", "{}"),
    ("mode", "mode", "{}"),
    ("seed", "seed", "{}"),
    ("cars", "vehicles", "{}"),
    ("fuel kg", "fuel_total_g", "{:.3f}"),
    ("fuel g/car", "fuel_per_car_g", "{:.1f}"),
    ("CO2 g/car", "co2_per_car_g", "{:.1f}"),
    ("stops", "stops_total", "{}"),
    ("cars stopped", "cars_stopped", "{}"),
    ("travel s", "mean_travel_time_s", "{:.1f}"),
    ("delay s", "mean_delay_s", "{:.1f}"),
    ("delay vs limit s", "mean_delay_vs_limit_s", "{:.1f}"),
    ("red viol.", "red_light_violations", "{}"),
    ("cars > limit", "cars_above_limit", "{}"),
)


Row = dict[str, str | int | float | None]
"""One table row: a run's :class:`RunMetrics` as a dict, or the mean over seeds."""


def _cell(row: Row, key: str, fmt: str) -> str:
    value = row[key]
    if value is None:
        return "-"
    if key == "seed" and value == _MEAN_SEED:
        return "mean"
    if key == "fuel_total_g" and isinstance(value, int | float):
        value = value / 1000.0
    if isinstance(value, float) and fmt == "{}":
        return f"{value:.1f}"  # a mean of counts
    return fmt.format(value)


def format_table(rows: Sequence[Row]) -> str:
    """A plain-text table, one row per run (fuel total in kg, the rest as named).

    >>> from glosa_core.sumo.metrics import summarize, VehicleResult
    >>> v = VehicleResult(vehicle_id="m0", fuel_g=80.0, co2_g=250.0, stops=1,
    ...     halts_counted=1, travel_time_s=100.0, delay_s=20.0, route_length_m=1250.0,
    ...     red_light_violations=0, max_speed_mps=13.8, above_limit=False, advised_steps=0)
    >>> m = summarize((v,), scenario="fixed", mode="none", seed=1, speed_limit_mps=12.5)
    >>> format_table([dataclasses.asdict(m)]).splitlines()[2].split()[:6]
    ['fixed', 'none', '1', '1', '0.080', '80.0']
    """
    header = [name for name, _, _ in _COLUMNS]
    body = [[_cell(m, key, fmt) for _, key, fmt in _COLUMNS] for m in rows]
    widths = [max(len(h), *(len(r[i]) for r in body)) for i, h in enumerate(header)]
    lines = ["  ".join(h.ljust(w) for h, w in zip(header, widths, strict=True))]
    lines.append("  ".join("-" * w for w in widths))
    for r in body:
        cells = [
            c.ljust(w) if i < 2 else c.rjust(w)
            for i, (c, w) in enumerate(zip(r, widths, strict=True))
        ]
        lines.append("  ".join(cells))
    return "\n".join(lines)


def mean_rows(rows: Sequence[RunMetrics]) -> list[Row]:
    """One row per scenario and mode: the mean over its seeds of every number (seed
    ``-1``); only where a scenario and mode has at least two runs.

    >>> from glosa_core.sumo.metrics import summarize, VehicleResult
    >>> v = VehicleResult(vehicle_id="m0", fuel_g=80.0, co2_g=250.0, stops=1,
    ...     halts_counted=1, travel_time_s=100.0, delay_s=20.0, route_length_m=1250.0,
    ...     red_light_violations=0, max_speed_mps=13.8, above_limit=False, advised_steps=0)
    >>> a = summarize((v,), scenario="fixed", mode="none", seed=1, speed_limit_mps=12.5)
    >>> b = summarize((v, v), scenario="fixed", mode="none", seed=2, speed_limit_mps=12.5)
    >>> m = mean_rows([a, b])[0]
    >>> m["seed"], m["vehicles"], m["fuel_total_g"]
    (-1, 1.5, 120.0)
    """
    out: list[Row] = []
    keys = list(dict.fromkeys((m.scenario, m.mode) for m in rows))
    for scenario, mode in keys:
        group = [dataclasses.asdict(m) for m in rows if m.scenario == scenario and m.mode == mode]
        if len(group) < 2:
            continue
        row: Row = {}
        for name in group[0]:
            xs = [g[name] for g in group]
            if name in ("scenario", "mode"):
                row[name] = xs[0]
            elif name == "seed":
                row[name] = _MEAN_SEED
            elif all(isinstance(x, int | float) and not isinstance(x, bool) for x in xs):
                row[name] = round(statistics.fmean(float(x) for x in xs), 3)
            else:
                row[name] = None
        out.append(row)
    return out


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="glosa-core sumo-eval",
        description="Run no advice, SUMO's GLOSA device and glosa_core on the same "
        "generated SUMO scenario and seeds; print a table and write JSON.",
    )
    p.add_argument(
        "--scenario",
        nargs="+",
        choices=(*SCENARIOS, "both", "all"),
        default=["all"],
        help="scenarios (both: fixed actuated; all, the default: " + " ".join(SCENARIOS) + ")",
    )
    p.add_argument(
        "--seeds", type=int, nargs="+", default=[1, 2, 3, 4, 5], help="default 1 2 3 4 5"
    )
    p.add_argument("--vehicles", type=int, default=120, help="approach vehicles (default 120)")
    p.add_argument(
        "--range-m",
        type=float,
        default=DEFAULT_RANGE_M,
        help=f"advice range for glosa_core and --device.glosa.range (default {DEFAULT_RANGE_M})",
    )
    p.add_argument("--step-length", type=float, default=0.5, help="SUMO step, s (default 0.5)")
    p.add_argument(
        "--modes",
        nargs="+",
        choices=[m.value for m in Mode],
        default=[m.value for m in _DEFAULT_MODES],
        help="default: " + " ".join(m.value for m in _DEFAULT_MODES),
    )
    p.add_argument(
        "--band-target",
        choices=[t.value for t in BandTarget],
        default=BandTarget.HIGHEST.value,
        help="which speed of glosa_core's band is driven (default highest)",
    )
    p.add_argument(
        "--glosa-options",
        choices=tuple(_OPTIONS),
        default="road",
        help="glosa_core's GlosaOptions: road (GlosaOptions.road(): robust timing, "
        "acceleration, arrival margins; the default), default (GlosaOptions(): no margins) "
        "or paper (GlosaOptions.paper(): minEndTime as exact, constant speed)",
    )
    p.add_argument(
        "--margin-start",
        type=float,
        default=None,
        help="override GlosaOptions.arrival_margin_start_s (s after green starts)",
    )
    p.add_argument(
        "--margin-end",
        type=float,
        default=None,
        help="override GlosaOptions.arrival_margin_end_s (s before green ends)",
    )
    p.add_argument(
        "--other-fuel-models",
        action="store_true",
        help="also every car's fuel in the model without the coasting-threshold drop "
        "(RunConfig.other_fuel_models): a column of the tables and of the targets",
    )
    p.add_argument("--json", type=Path, default=None, help="write the figures here")
    p.add_argument(
        "--plot",
        type=Path,
        default=None,
        help="write one PNG per scenario into this directory (needs the 'plot' extra)",
    )
    p.add_argument(
        "--workdir", type=Path, default=None, help="keep SUMO's files here (default: a temp dir)"
    )
    return p


def _scenarios(names: Sequence[str], vehicles: int) -> list[Scenario]:
    wanted: list[str] = []
    for name in names:
        if name == "all":
            wanted += list(SCENARIOS)
        elif name == "both":
            wanted += ["fixed", "actuated"]
        else:
            wanted.append(name)
    return [SCENARIOS[n](main_vehicles=vehicles) for n in dict.fromkeys(wanted)]


def _config(args: argparse.Namespace) -> RunConfig:
    options = _OPTIONS[args.glosa_options]()
    if args.margin_start is not None:
        options = dataclasses.replace(options, arrival_margin_start_s=args.margin_start)
    if args.margin_end is not None:
        options = dataclasses.replace(options, arrival_margin_end_s=args.margin_end)
    return RunConfig(
        range_m=args.range_m,
        step_length_s=args.step_length,
        band_target=BandTarget(args.band_target),
        glosa_options=options,
        other_fuel_models=args.other_fuel_models,
    )


def _workdir(path: Path, flag: str = "--workdir") -> Path:
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise CliError(f"{flag} {path}: {reason(exc)}") from None
    return path


def _evaluate(argv: Sequence[str]) -> int:
    args = _parser().parse_args(argv)
    with naming(_FLAG_OF):  # every flag before SUMO runs
        scenarios = _scenarios(args.scenario, args.vehicles)
        config = _config(args)
        for seed in args.seeds:
            demand(scenarios[0], seed)  # refuses a seed outside demand's range
    if args.json is not None:
        check_output_path(args.json, "--json")
    workdir = None if args.workdir is None else _workdir(args.workdir)
    plot_dir = None if args.plot is None else _workdir(args.plot, "--plot")
    try:
        import libsumo  # noqa: F401  (only to fail early and clearly)
    except ImportError:
        print("sumo-eval needs the 'sumo' extra: pip install 'glosa-core[sumo]'", file=sys.stderr)
        return _EXIT_NO_SUMO
    modes = [Mode(m) for m in args.modes]
    rows: list[RunMetrics] = []
    with tempfile.TemporaryDirectory(prefix="glosa-sumo-") as tmp:
        for scenario in scenarios:
            for seed in args.seeds:
                files = write_scenario(scenario, seed, Path(tmp) if workdir is None else workdir)
                rows.extend(run_mode(files, mode, config).metrics for mode in modes)
    means = mean_rows(rows)
    print(format_table([dataclasses.asdict(m) for m in rows] + means))
    print()
    print(format_intervals(rows))
    targets = target_rows(rows)
    print()
    print(format_targets(targets))
    if plot_dir is not None:
        try:
            for path in plot_scenarios(rows, plot_dir):
                print(f"wrote {path}")
        except ImportError:
            raise CliError(
                "--plot needs the 'plot' extra: pip install 'glosa-core[plot]'"
            ) from None
    if args.json is not None:
        doc = {
            "config": {
                "range_m": config.range_m,
                "step_length_s": config.step_length_s,
                "margin_s": config.margin_s,
                "band_target": config.band_target.value,
                "glosa_options": args.glosa_options,
                "arrival_margins_s": [
                    config.glosa_options.arrival_margin_start_s,
                    config.glosa_options.arrival_margin_end_s,
                ],
                "start_unix_s": config.start_unix_s,
                "edition": config.edition.name,
                "vehicles": args.vehicles,
                "scenarios": [s.name for s in scenarios],
                "modes": [m.value for m in modes],
                "seeds": list(args.seeds),
                "sumo_glosa_options": {
                    "device.glosa.probability": 1,
                    "device.glosa.range": config.range_m,
                },
                "sumo_glosa_limit_options": {"device.glosa.max-speedfactor": 1.0},
            },
            "runs": [dataclasses.asdict(m) for m in rows],
            "means": means,
            "intervals": interval_table(rows),
            "targets": [dataclasses.asdict(t) for t in targets],
        }
        args.json.write_text(json.dumps(doc, indent=2) + "\n", encoding="utf-8")
    return 0


def sumo_eval_main(argv: Sequence[str] | None = None) -> int:
    """Run the evaluation; returns the exit status.

    Parameters
    ----------
    argv : sequence of str, optional
        Arguments without the program name (``sys.argv[1:]`` when ``None``); ``--help``
        lists them.

    Returns
    -------
    int
        0 on success; 2 for a flag that cannot be used (one line on stderr naming it,
        checked before anything runs); 3 when SUMO (the ``sumo`` extra) is missing; 130
        on ^C. argparse's usage errors exit through ``SystemExit(2)``.
    """
    arguments = list(sys.argv[1:] if argv is None else argv)
    return run_command("glosa-core sumo-eval", lambda: _evaluate(arguments))
