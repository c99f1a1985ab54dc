"""The figures of a SUMO run: per approach vehicle (:class:`VehicleResult`) and per run
(:class:`RunMetrics`, :func:`summarize`). :mod:`glosa_core.sumo.run` fills them from SUMO's
tripinfo and its own per-step checks; :mod:`glosa_core.sumo.report` aggregates them over
seeds."""

from __future__ import annotations

import math
import statistics
from collections.abc import Iterable
from dataclasses import dataclass
from typing import final

from glosa_core.errors import InvalidInputError

__all__ = ["RunMetrics", "VehicleResult", "summarize"]


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class VehicleResult:
    """One approach vehicle: SUMO's tripinfo figures and the loop's checks."""

    vehicle_id: str
    fuel_g: float
    co2_g: float
    stops: int  # tripinfo waitingCount
    halts_counted: int  # the loop's own count of falls to <= HALT_SPEED_MPS
    travel_time_s: float
    delay_s: float  # tripinfo timeLoss
    route_length_m: float
    red_light_violations: int
    max_speed_mps: float
    above_limit: bool
    advised_steps: int
    yellow_crossings: int = 0
    """Stop-line crossings during a step in which the approach shows yellow."""
    yellow_crossings_under_advice: int = 0
    """Of them, those with a target speed from the advisor within the last 2 s."""
    advised_above_limit: bool = False
    """An advisor's target above the limit, before the loop clamps it."""
    fuel_in_range_g: float = 0.0
    fuel_after_line_g: float = 0.0
    fuel_tally_g: float = 0.0
    """Per-step tally of ``vehicle.getFuelConsumption``: within the advice range of the
    stop line, after the stop line (junction and exit), and in all (a cross-check of the
    tripinfo figure, not a replacement)."""
    fuel_sumo_model_g: float | None = None
    fuel_no_cutoff_g: float | None = None
    """The vehicle's drive (speed and acceleration at every step) in SUMO's fuel model
    recomputed (a check of the recording: equals ``fuel_tally_g``) and in the model
    without the coasting-threshold drop (:func:`glosa_core.sumo.fuel.no_cutoff_rates`:
    convex in the acceleration, so a random slow-down is not free fuel); ``None`` unless
    the run asked for them (``RunConfig.other_fuel_models``)."""
    red_light_violations_by_signal: tuple[int, ...] = ()
    yellow_crossings_by_signal: tuple[int, ...] = ()
    """The red-light violations and yellow crossings at each stop line along the main road
    (one entry per signal; they sum to the totals)."""


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class RunMetrics:
    """The figures of one run (approach vehicles; g, s, counts)."""

    scenario: str
    mode: str
    seed: int
    vehicles: int
    fuel_total_g: float
    fuel_per_car_g: float
    co2_total_g: float
    co2_per_car_g: float
    stops_total: int
    stops_per_car: float
    cars_stopped: int
    mean_travel_time_s: float
    mean_delay_s: float
    mean_delay_vs_limit_s: float
    red_light_violations: int
    cars_above_limit: int
    max_speed_mps: float
    speed_limit_mps: float
    yellow_crossings: int = 0
    advised_yellow_crossings: int = 0
    """Yellow crossings by cars that had been advised before crossing."""
    yellow_crossings_under_advice: int = 0
    """Yellow crossings with an advised target within the last 2 s before the line."""
    cars_advised_above_limit: int = 0
    mean_green_s: float | None = None
    fuel_in_range_per_car_g: float | None = None
    fuel_after_line_per_car_g: float | None = None
    fuel_no_cutoff_per_car_g: float | None = None
    """Mean of ``VehicleResult.fuel_no_cutoff_g`` (``None`` where the run has none)."""
    red_light_violations_by_signal: tuple[int, ...] = ()
    yellow_crossings_by_signal: tuple[int, ...] = ()
    """Per stop line along the main road (a corridor has several), summed over the cars."""


def summarize(
    vehicles: tuple[VehicleResult, ...],
    *,
    scenario: str,
    mode: str,
    seed: int,
    speed_limit_mps: float,
    green_durations_s: tuple[float, ...] = (),
) -> RunMetrics:
    """Aggregate per-vehicle results into :class:`RunMetrics`.

    ``mean_delay_vs_limit_s`` is the mean of ``travel_time_s - route_length_m /
    speed_limit_mps`` (the same reference for every driver, unlike SUMO's timeLoss, which
    is measured against each driver's own desired speed).

    >>> v = VehicleResult(vehicle_id="m0", fuel_g=80.0, co2_g=250.0, stops=1,
    ...     halts_counted=1, travel_time_s=100.0, delay_s=20.0, route_length_m=1250.0,
    ...     red_light_violations=0, max_speed_mps=13.8, above_limit=False, advised_steps=10)
    >>> m = summarize((v, v), scenario="s", mode="none", seed=1, speed_limit_mps=12.5)
    >>> (m.fuel_total_g, m.stops_per_car, m.cars_stopped, m.mean_delay_vs_limit_s)
    (160.0, 1.0, 2, 0.0)
    """
    n = len(vehicles)
    if n == 0:
        raise InvalidInputError("vehicles", "at least one vehicle", 0)
    fuel = math.fsum(v.fuel_g for v in vehicles)
    co2 = math.fsum(v.co2_g for v in vehicles)
    stops = sum(v.stops for v in vehicles)
    return RunMetrics(
        scenario=scenario,
        mode=mode,
        seed=seed,
        vehicles=n,
        fuel_total_g=round(fuel, 3),
        fuel_per_car_g=round(fuel / n, 3),
        co2_total_g=round(co2, 3),
        co2_per_car_g=round(co2 / n, 3),
        stops_total=stops,
        stops_per_car=round(stops / n, 4),
        cars_stopped=sum(1 for v in vehicles if v.stops > 0),
        mean_travel_time_s=round(statistics.fmean(v.travel_time_s for v in vehicles), 3),
        mean_delay_s=round(statistics.fmean(v.delay_s for v in vehicles), 3),
        mean_delay_vs_limit_s=round(
            statistics.fmean(
                v.travel_time_s - v.route_length_m / speed_limit_mps for v in vehicles
            ),
            3,
        ),
        red_light_violations=sum(v.red_light_violations for v in vehicles),
        cars_above_limit=sum(1 for v in vehicles if v.above_limit),
        max_speed_mps=round(max(v.max_speed_mps for v in vehicles), 3),
        speed_limit_mps=speed_limit_mps,
        mean_green_s=round(statistics.fmean(green_durations_s), 3) if green_durations_s else None,
        fuel_in_range_per_car_g=round(math.fsum(v.fuel_in_range_g for v in vehicles) / n, 3),
        fuel_after_line_per_car_g=round(math.fsum(v.fuel_after_line_g for v in vehicles) / n, 3),
        fuel_no_cutoff_per_car_g=_mean_or_none([v.fuel_no_cutoff_g for v in vehicles]),
        yellow_crossings=sum(v.yellow_crossings for v in vehicles),
        advised_yellow_crossings=sum(v.yellow_crossings for v in vehicles if v.advised_steps > 0),
        yellow_crossings_under_advice=sum(v.yellow_crossings_under_advice for v in vehicles),
        cars_advised_above_limit=sum(1 for v in vehicles if v.advised_above_limit),
        red_light_violations_by_signal=_per_signal(
            v.red_light_violations_by_signal for v in vehicles
        ),
        yellow_crossings_by_signal=_per_signal(v.yellow_crossings_by_signal for v in vehicles),
    )


def _mean_or_none(values: list[float | None]) -> float | None:
    # The mean, rounded to the milligram; None unless every value is there.
    known = [v for v in values if v is not None]
    if not known or len(known) != len(values):
        return None
    return round(math.fsum(known) / len(known), 3)


def _per_signal(counts: Iterable[tuple[int, ...]]) -> tuple[int, ...]:
    # Element-wise sums of per-signal counts (of equal length; none given: ()).
    out: list[int] = []
    for row in counts:
        if not out:
            out = [0] * len(row)
        for i, n in enumerate(row):
            out[i] += n
    return tuple(out)
