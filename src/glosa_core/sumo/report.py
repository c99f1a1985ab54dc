"""The evaluation's summary: mean and 95 % interval over the seeds, the targets as ratios
per scenario, and a plot per scenario.

The interval is Student's t: ``mean +- t(0.975, n - 1) * s / sqrt(n)`` over the ``n``
seeds (``s`` the sample standard deviation); none for one seed.
"""

from __future__ import annotations

import math
import statistics
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Final, final

from glosa_core.sumo.metrics import RunMetrics

__all__ = [
    "BASELINE_MODE",
    "DEVICE_LIMIT_MODE",
    "GLOSA_MODE",
    "Interval",
    "TargetRow",
    "format_intervals",
    "format_targets",
    "interval",
    "interval_table",
    "plot_scenarios",
    "target_rows",
]

GLOSA_MODE: Final = "glosa_core"
DEVICE_LIMIT_MODE: Final = "sumo-glosa-limit"
BASELINE_MODE: Final = "none"
FUEL_TARGET_RATIO: Final = 0.98  # fuel at least 2 % below the device held to the limit

# t(0.975, df) for df = 1..30 (two-sided 95 %); 1.96 beyond.
_T975: Final = (
    12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
    2.201, 2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086,
    2.080, 2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042,
)  # fmt: skip

_METRICS: Final = (
    ("fuel g/car", "fuel_per_car_g"),
    ("CO2 g/car", "co2_per_car_g"),
    ("stops", "stops_total"),
    ("travel s", "mean_travel_time_s"),
    ("time loss s", "mean_delay_s"),
    ("red viol.", "red_light_violations"),
    ("yellow cross.", "yellow_crossings"),
    ("advised yellow", "advised_yellow_crossings"),
    ("yellow under advice", "yellow_crossings_under_advice"),
    ("cars > limit", "cars_above_limit"),
    ("advised > limit", "cars_advised_above_limit"),
)


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class Interval:
    """A mean over seeds and the half-width of its 95 % interval (``None`` for one seed)."""

    mean: float
    half_width: float | None
    n: int


def interval(values: Sequence[float]) -> Interval:
    """Mean and 95 % Student-t half-width.

    >>> i = interval([1.0, 2.0, 3.0])
    >>> i.mean, round(i.half_width, 3)
    (2.0, 2.484)
    >>> interval([5.0]).half_width is None
    True
    """
    n = len(values)
    if n == 0:
        raise ValueError("interval of no values")
    mean = statistics.fmean(values)
    if n == 1:
        return Interval(mean=mean, half_width=None, n=1)
    t = _T975[n - 2] if n - 1 <= len(_T975) else 1.96
    return Interval(mean=mean, half_width=t * statistics.stdev(values) / math.sqrt(n), n=n)


def _groups(rows: Sequence[RunMetrics]) -> dict[tuple[str, str], list[RunMetrics]]:
    out: dict[tuple[str, str], list[RunMetrics]] = {}
    for m in rows:
        out.setdefault((m.scenario, m.mode), []).append(m)
    return out


def _value(m: RunMetrics, key: str) -> float:
    value = getattr(m, key)
    return float(value)


_NO_CUTOFF: Final = ("fuel no cut-off g/car", "fuel_no_cutoff_per_car_g")


def _has_no_cutoff(rows: Sequence[RunMetrics]) -> bool:
    # Every run computed the fuel without the cut-off's drop (sumo-eval
    # --other-fuel-models).
    return bool(rows) and all(m.fuel_no_cutoff_per_car_g is not None for m in rows)


def _metrics(rows: Sequence[RunMetrics]) -> tuple[tuple[str, str], ...]:
    # The metrics every row has.
    if _has_no_cutoff(rows):
        return (*_METRICS[:1], _NO_CUTOFF, *_METRICS[1:])
    return _METRICS


def interval_table(rows: Sequence[RunMetrics]) -> dict[str, dict[str, list[float | None]]]:
    """For JSON: ``{"scenario/mode": {metric: [mean, half-width]}}``."""
    out: dict[str, dict[str, list[float | None]]] = {}
    for (scenario, mode), group in _groups(rows).items():
        entry: dict[str, list[float | None]] = {}
        for _, key in _metrics(rows):
            i = interval([_value(m, key) for m in group])
            entry[key] = [
                round(i.mean, 4),
                None if i.half_width is None else round(i.half_width, 4),
            ]
        out[f"{scenario}/{mode}"] = entry
    return out


def format_intervals(rows: Sequence[RunMetrics]) -> str:
    """One line per scenario and mode: each metric as ``mean +- half-width`` over the
    seeds."""
    metrics = _metrics(rows)
    header = ["scenario", "mode", "seeds", *(name for name, _ in metrics)]
    body: list[list[str]] = []
    for (scenario, mode), group in _groups(rows).items():
        cells = [scenario, mode, str(len(group))]
        for _, key in metrics:
            i = interval([_value(m, key) for m in group])
            cells.append(
                f"{i.mean:.1f}" if i.half_width is None else f"{i.mean:.1f}+-{i.half_width:.1f}"
            )
        body.append(cells)
    widths = [max(len(h), *(len(r[k]) for r in body)) for k, h in enumerate(header)]
    lines = ["  ".join(h.ljust(w) for h, w in zip(header, widths, strict=True))]
    lines.append("  ".join("-" * w for w in widths))
    lines += ["  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)) for r in body]
    return "\n".join(lines)


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class TargetRow:
    """The issue's targets for one scenario and one of glosa_core's modes (``mode``:
    ``glosa_core``, ``glosa_core-profile``...), from the means over the seeds.

    Ratios are the mode's mean over the reference's mean (``None`` where a mode did
    not run or the reference is 0); counts are totals over the seeds.
    """

    scenario: str
    mode: str = GLOSA_MODE
    seeds: int
    fuel_vs_device_limit: float | None
    stops_glosa: float | None
    stops_device_limit: float | None
    travel_vs_none: float | None
    red_violations: int
    advised_yellow_crossings: int
    cars_advised_above_limit: int
    fuel_no_cutoff_vs_device_limit: float | None = None
    """The fuel ratio in the model without the coasting-threshold drop (``None`` where the
    runs did not compute it): the same drives, a slow-down is no longer free fuel."""

    @property
    def fuel_met(self) -> bool | None:
        """Fuel at least 2 % below SUMO's device held to the limit."""
        r = self.fuel_vs_device_limit
        return None if r is None else r <= FUEL_TARGET_RATIO

    @property
    def fuel_no_cutoff_met(self) -> bool | None:
        """Fuel at least 2 % below the device's in the model without the drop."""
        r = self.fuel_no_cutoff_vs_device_limit
        return None if r is None else r <= FUEL_TARGET_RATIO

    @property
    def stops_met(self) -> bool | None:
        """Stops no more than the device's."""
        if self.stops_glosa is None or self.stops_device_limit is None:
            return None
        return self.stops_glosa <= self.stops_device_limit

    @property
    def travel_met(self) -> bool | None:
        """Travel time no worse than no advice."""
        r = self.travel_vs_none
        return None if r is None else r <= 1.0

    @property
    def safety_met(self) -> bool:
        """0 red violations, 0 yellow crossings and 0 advised speeds above the limit."""
        return (
            self.red_violations == 0
            and self.advised_yellow_crossings == 0
            and self.cars_advised_above_limit == 0
        )


def _mean(group: list[RunMetrics] | None, key: str) -> float | None:
    # The mean over the runs; None without runs or where a run lacks the figure (a mean
    # of fewer runs would not compare with the other mode's).
    if not group or any(getattr(m, key) is None for m in group):
        return None
    return statistics.fmean(_value(m, key) for m in group)


def _ratio(a: float | None, b: float | None) -> float | None:
    if a is None or b is None or b == 0.0:
        return None
    return a / b


def target_rows(rows: Sequence[RunMetrics]) -> list[TargetRow]:
    """The targets per scenario and glosa_core mode (each mode whose name starts with
    ``glosa_core``, in the order they ran, against the device held to the limit and
    against no advice).

    >>> target_rows([])
    []
    """
    groups = _groups(rows)
    modes = [m for m in dict.fromkeys(r.mode for r in rows) if m.startswith(GLOSA_MODE)]
    out = []
    for scenario, mode in ((s, m) for s in dict.fromkeys(r.scenario for r in rows) for m in modes):
        gc = groups.get((scenario, mode))
        dev = groups.get((scenario, DEVICE_LIMIT_MODE))
        none = groups.get((scenario, BASELINE_MODE))
        if not gc:
            continue
        out.append(
            TargetRow(
                scenario=scenario,
                mode=mode,
                seeds=len(gc),
                fuel_vs_device_limit=_ratio(
                    _mean(gc, "fuel_per_car_g"), _mean(dev, "fuel_per_car_g")
                ),
                stops_glosa=_mean(gc, "stops_total"),
                stops_device_limit=_mean(dev, "stops_total"),
                travel_vs_none=_ratio(
                    _mean(gc, "mean_travel_time_s"), _mean(none, "mean_travel_time_s")
                ),
                red_violations=sum(m.red_light_violations for m in gc),
                advised_yellow_crossings=sum(m.advised_yellow_crossings for m in gc),
                cars_advised_above_limit=sum(m.cars_advised_above_limit for m in gc),
                fuel_no_cutoff_vs_device_limit=_ratio(
                    _mean(gc, "fuel_no_cutoff_per_car_g"),
                    _mean(dev, "fuel_no_cutoff_per_car_g"),
                ),
            )
        )
    return out


def _mark(ok: bool | None) -> str:
    return "-" if ok is None else ("met" if ok else "NOT met")


def _num(x: float | None, fmt: str) -> str:
    return "-" if x is None else fmt.format(x)


def _target_cells(t: TargetRow, no_cutoff: bool) -> list[str]:
    extra = (
        [f"{_num(t.fuel_no_cutoff_vs_device_limit, '{:.4f}')} {_mark(t.fuel_no_cutoff_met)}"]
        if no_cutoff
        else []
    )
    return [
        t.scenario,
        t.mode,
        str(t.seeds),
        f"{_num(t.fuel_vs_device_limit, '{:.4f}')} {_mark(t.fuel_met)}",
        *extra,
        f"{_num(t.stops_glosa, '{:.1f}')} / {_num(t.stops_device_limit, '{:.1f}')} "
        f"{_mark(t.stops_met)}",
        f"{_num(t.travel_vs_none, '{:.4f}')} {_mark(t.travel_met)}",
        f"{t.red_violations}, {t.advised_yellow_crossings}, "
        f"{t.cars_advised_above_limit} {_mark(t.safety_met)}",
    ]


def format_targets(targets: Sequence[TargetRow]) -> str:
    """The targets as a table: ratios and whether each is met (with the fuel in the model
    without the cut-off's drop where any row has it)."""
    no_cutoff = any(t.fuel_no_cutoff_vs_device_limit is not None for t in targets)
    header = [
        "scenario",
        "mode",
        "seeds",
        "fuel / device@limit",
        *(["fuel no cut-off / device@limit"] if no_cutoff else []),
        "stops (mode / device@limit)",
        "travel / none",
        "red, yellow, >limit (advised)",
    ]
    body = [_target_cells(t, no_cutoff) for t in targets]
    widths = [
        max(len(h), *(len(r[k]) for r in body)) if body else len(h) for k, h in enumerate(header)
    ]
    lines = ["  ".join(h.ljust(w) for h, w in zip(header, widths, strict=True))]
    lines.append("  ".join("-" * w for w in widths))
    lines += ["  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)) for r in body]
    return "\n".join(lines)


def plot_scenarios(rows: Sequence[RunMetrics], directory: Path) -> list[Path]:
    """One PNG per scenario (fuel per car, in the model without the cut-off's drop too
    where every run has it, stops, travel time by mode, with the 95 % intervals as error
    bars) into ``directory``; needs matplotlib (the ``plot`` extra).

    Raises
    ------
    ImportError
        Without matplotlib.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    groups = _groups(rows)
    written = []
    panels: tuple[tuple[str, str], ...] = (
        ("fuel g/car", "fuel_per_car_g"),
        ("stops per run", "stops_total"),
        ("travel time s", "mean_travel_time_s"),
    )
    if _has_no_cutoff(rows):
        panels = (panels[0], ("fuel g/car, no cut-off", _NO_CUTOFF[1]), *panels[1:])
    for scenario in dict.fromkeys(m.scenario for m in rows):
        modes = [mode for (s, mode) in groups if s == scenario]
        fig, axes = plt.subplots(1, len(panels), figsize=(4.2 * len(panels), 3.6))
        for ax, (title, key) in zip(axes, panels, strict=True):
            ivs = [interval([_value(m, key) for m in groups[(scenario, mode)]]) for mode in modes]
            errs = [0.0 if i.half_width is None else i.half_width for i in ivs]
            ax.bar(range(len(modes)), [i.mean for i in ivs], yerr=errs, capsize=4)
            ax.set_xticks(range(len(modes)), modes, rotation=30, ha="right", fontsize=8)
            ax.set_title(title)
            if key != "stops_total":
                lo = min(i.mean - e for i, e in zip(ivs, errs, strict=True))
                ax.set_ylim(bottom=max(0.0, 0.9 * lo))
        fig.suptitle(f"{scenario}: mean over {ivs[0].n} seed(s), 95 % interval")
        fig.tight_layout()
        path = directory / f"sumo-{scenario}.png"
        fig.savefig(path, dpi=110)
        plt.close(fig)
        written.append(path)
    return written
