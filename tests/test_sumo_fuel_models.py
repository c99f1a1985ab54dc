"""The runs' fuel in a second model: every car's drive recorded (speed and acceleration at
every step) and evaluated without the coasting-threshold drop (``RunConfig
.other_fuel_models``, ``sumo-eval --other-fuel-models``), beside SUMO's own figures."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from glosa_core.errors import InvalidInputError
from glosa_core.sumo.metrics import RunMetrics, VehicleResult, summarize
from glosa_core.sumo.report import (
    format_intervals,
    format_targets,
    interval_table,
    plot_scenarios,
    target_rows,
)
from tests._sumo import needs_sumo_emissions

SHORT_VEHICLES = 10
SEED = 3


def _vehicle(vid: str, fuel: float, no_cutoff: float | None) -> VehicleResult:
    return VehicleResult(
        vehicle_id=vid,
        fuel_g=fuel,
        co2_g=3.0 * fuel,
        stops=0,
        halts_counted=0,
        travel_time_s=100.0,
        delay_s=5.0,
        route_length_m=1250.0,
        red_light_violations=0,
        max_speed_mps=13.0,
        above_limit=False,
        advised_steps=10,
        fuel_no_cutoff_g=no_cutoff,
    )


def _run(mode: str, seed: int, fuel: float, no_cutoff: float | None) -> RunMetrics:
    v = _vehicle("m0", fuel, no_cutoff)
    return summarize((v, v), scenario="s", mode=mode, seed=seed, speed_limit_mps=13.88)


def test_the_run_mean_in_the_second_model_needs_every_car() -> None:
    """The per-car mean is over every car; one car without the figure makes it None."""
    a, b = _vehicle("a", 80.0, 90.0), _vehicle("b", 70.0, 81.0)
    m = summarize((a, b), scenario="s", mode="none", seed=1, speed_limit_mps=13.88)
    assert m.fuel_no_cutoff_per_car_g == 85.5
    c = _vehicle("c", 70.0, None)
    m = summarize((a, c), scenario="s", mode="none", seed=1, speed_limit_mps=13.88)
    assert m.fuel_no_cutoff_per_car_g is None


def test_targets_and_tables_carry_the_second_model_only_where_every_run_has_it() -> None:
    rows = [
        _run("none", 1, 75.0, 85.0),
        _run("sumo-glosa-limit", 1, 72.0, 84.0),
        _run("glosa_core-profile", 1, 71.0, 80.0),
    ]
    (t,) = target_rows(rows)
    assert t.fuel_vs_device_limit == pytest.approx(71.0 / 72.0)
    assert t.fuel_met is False  # -1.4 % in SUMO's model
    assert t.fuel_no_cutoff_vs_device_limit == pytest.approx(80.0 / 84.0)
    assert t.fuel_no_cutoff_met is True  # -4.8 % without the drop
    assert "fuel no cut-off / device@limit" in format_targets([t])
    assert "0.9524 met" in format_targets([t])
    assert "fuel no cut-off g/car" in format_intervals(rows)
    assert interval_table(rows)["s/none"]["fuel_no_cutoff_per_car_g"] == [85.0, None]

    without = [dataclasses.replace(r, fuel_no_cutoff_per_car_g=None) for r in rows]
    (t,) = target_rows(without)
    assert t.fuel_no_cutoff_vs_device_limit is None
    assert t.fuel_no_cutoff_met is None
    assert "no cut-off" not in format_targets([t])
    assert "no cut-off" not in format_intervals(without)
    assert "fuel_no_cutoff_per_car_g" not in interval_table(without)["s/none"]
    # one device run without it: no ratio (not a ratio of unequal sets of runs)
    mixed = [*rows, dataclasses.replace(rows[1], seed=2, fuel_no_cutoff_per_car_g=None)]
    assert target_rows(mixed)[0].fuel_no_cutoff_vs_device_limit is None


@needs_sumo_emissions
def test_drive_fuel_is_the_sum_of_the_rates_over_the_steps() -> None:
    from glosa_core.sumo.fuel import drive_fuel_g, no_cutoff_rates, sumo_fuel_rates

    v1, a1 = [0.0, 1.3, 2.6, 5.0, 8.0, 7.9], [0.0, 2.6, 2.6, 1.2, 0.6, -0.2]
    v2, a2 = [13.0, 12.85, 12.85], [0.0, -0.3, 0.0]
    for model, rates in (("sumo", sumo_fuel_rates), ("no-cutoff", no_cutoff_rates)):
        got = drive_fuel_g([(v1, a1), (v2, a2), ([], [])], step_s=0.5, model=model)
        want = [
            float(np.sum(rates(np.array(v), np.array(a)))) * 0.5 / 1000.0
            for v, a in ((v1, a1), (v2, a2))
        ]
        assert got[:2] == pytest.approx(want, rel=1e-12)
        assert got[2] == 0.0
    # a gentle slow-down (-0.3 m/s², past the threshold) is free in SUMO's model only
    sumo, no_cut = (drive_fuel_g([(v2, a2)], step_s=0.5, model=m)[0] for m in ("sumo", "no-cutoff"))
    assert no_cut > sumo
    with pytest.raises(InvalidInputError, match=r"drives\[1\]"):
        drive_fuel_g([(v1, a1), ([1.0], [])], step_s=0.5)
    with pytest.raises(InvalidInputError, match="model"):
        drive_fuel_g([(v1, a1)], step_s=0.5, model="copert")


@needs_sumo_emissions
def test_in_the_loop_the_recorded_drive_reproduces_sumos_fuel_and_never_costs_less_without_the_drop(
    tmp_path_factory: pytest.TempPathFactory,
) -> None:
    """Property of the recording: each car's drive in SUMO's model recomputed equals the
    loop's per-step tally of SUMO's own fuel rate (so the speeds and accelerations are
    those SUMO used); and the model without the drop is never below SUMO's (its rate is
    at least SUMO's at every speed and acceleration). Without the switch: no figures."""
    from glosa_core.sumo.run import Mode, RunConfig, run_mode
    from glosa_core.sumo.scenario import fixed_time_scenario
    from glosa_core.sumo.scenario_files import write_scenario

    files = write_scenario(
        fixed_time_scenario(main_vehicles=SHORT_VEHICLES, cross_vehicles=4),
        SEED,
        tmp_path_factory.mktemp("sumo-fuel"),
    )
    for mode in (Mode.NONE, Mode.GLOSA_CORE_PROFILE):
        result = run_mode(files, mode, RunConfig(other_fuel_models=True))
        assert len(result.vehicles) == SHORT_VEHICLES
        for v in result.vehicles:
            assert v.fuel_sumo_model_g is not None
            assert v.fuel_no_cutoff_g is not None
            assert v.fuel_sumo_model_g == pytest.approx(v.fuel_tally_g, rel=1e-5)
            assert v.fuel_no_cutoff_g >= v.fuel_sumo_model_g * (1.0 - 1e-9)
        m = result.metrics
        assert m.fuel_no_cutoff_per_car_g is not None
        assert m.fuel_no_cutoff_per_car_g == pytest.approx(
            math.fsum(v.fuel_no_cutoff_g or 0.0 for v in result.vehicles) / SHORT_VEHICLES,
            abs=1e-3,
        )
    plain = run_mode(files, Mode.NONE)
    assert all(v.fuel_no_cutoff_g is None for v in plain.vehicles)
    assert plain.metrics.fuel_no_cutoff_per_car_g is None


def _png_size(path: Path) -> tuple[int, int]:
    head = path.read_bytes()[:24]
    assert head[:8] == b"\x89PNG\r\n\x1a\n"
    return int.from_bytes(head[16:20], "big"), int.from_bytes(head[20:24], "big")


def test_the_plots_get_a_panel_for_the_second_model_only_where_every_run_has_it(
    tmp_path: Path,
) -> None:
    """Four panels (fuel in both models, stops, travel time) where every run has the
    fuel without the drop, else three: the figure is 4.2 inches wide per panel."""
    pytest.importorskip("matplotlib")
    rows = [_run("none", 1, 75.0, 85.0), _run("glosa_core", 1, 71.0, 80.0)]
    with_it, without = tmp_path / "with", tmp_path / "without"
    with_it.mkdir()
    without.mkdir()
    (four,) = plot_scenarios(rows, with_it)
    plain = [dataclasses.replace(r, fuel_no_cutoff_per_car_g=None) for r in rows]
    (three,) = plot_scenarios(plain, without)
    (w4, h4), (w3, h3) = _png_size(four), _png_size(three)
    assert h4 == h3
    assert w4 / w3 == pytest.approx(4 / 3, rel=0.01)
