"""Closed-loop simulation of the paper's scenarios (outside the pure core).

The simulation drives the library as an on-board unit would: a fixed-time signal
controller's roadside unit sends SPaT (:mod:`~glosa_core.sim.controller`), a vehicle
moves along a MAP lane (:mod:`~glosa_core.sim.vehicle`, :mod:`~glosa_core.sim.gps`), the
real :func:`glosa_core.app.evaluate` runs once per 10 Hz fix, and a scripted driver
reacts to what it shows (:mod:`~glosa_core.sim.driver`). The paper's five scenarios and
their story checks are in :mod:`~glosa_core.sim.scenarios` and :mod:`~glosa_core.sim.story`;
figures in :mod:`~glosa_core.sim.plot` (optional extra ``plot``). This package keeps state,
uses a random generator and reads package data; the core does none of these. Its names are
not re-exported from :mod:`glosa_core`.
"""

from glosa_core.sim.controller import FixedTimeController, Phase, spat_clock_fields
from glosa_core.sim.gps import GpsNoise, LanePath
from glosa_core.sim.scenarios import (
    SCENARIOS,
    Application,
    Scenario,
    ScenarioRun,
    Step,
    run_scenario,
    scenario,
)
from glosa_core.sim.story import StoryCheck, check_story
from glosa_core.sim.vehicle import VehicleLimits, VehicleState, step_vehicle

__all__ = [
    "SCENARIOS",
    "Application",
    "FixedTimeController",
    "GpsNoise",
    "LanePath",
    "Phase",
    "Scenario",
    "ScenarioRun",
    "Step",
    "StoryCheck",
    "VehicleLimits",
    "VehicleState",
    "check_story",
    "run_scenario",
    "scenario",
    "spat_clock_fields",
    "step_vehicle",
]
