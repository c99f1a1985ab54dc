"""Software in the loop with Eclipse SUMO (optional extra ``sumo``).

Outside the pure core: nothing in ``glosa_core`` imports this package, and this package
imports SUMO (``libsumo``, in-process, no sockets; ``netconvert`` from ``eclipse-sumo``)
only when a simulation is built or run, so importing it needs neither.

* :mod:`glosa_core.sumo.scenario`: generated scenarios (a 1 km approach at 50 km/h into
  one signalized intersection, fixed-time or actuated, or a corridor of several in
  series; seeded demand).
* :mod:`glosa_core.sumo.spat_adapter`: SUMO's signal program as J2735 MovementStates with
  TimeMarks (min, max and likely end times), and their decoding.
* :mod:`glosa_core.sumo.geometry`: the approach as a MAP IntersectionGeometry, and the
  distance to the stop line from it.
* :mod:`glosa_core.sumo.observation`: what a vehicle knows at a step, the advisor
  protocol, no advice and the speed limit.
* :mod:`glosa_core.sumo.advisors`: glosa_core's GLOSA (the band, eased into or not, and
  the speed profile); :mod:`glosa_core.sumo.app_advisor`: the whole application layer.
* :mod:`glosa_core.sumo.sites`: each signalized intersection of a run: its MAP, its
  roadside SPaT and the vehicle's decode of it.
* :mod:`glosa_core.sumo.run`: the loop and the metrics from SUMO's outputs.
* :mod:`glosa_core.sumo.report`: mean and 95 % interval over seeds, the targets, plots.
* :mod:`glosa_core.sumo.cli`: ``sumo_eval_main``, the ``glosa-core sumo-eval`` command.
* :mod:`glosa_core.sumo.fuel`, :mod:`glosa_core.sumo.bound`, :mod:`glosa_core.sumo.sweep`:
  SUMO's fuel model from SUMO, the perfect-information fuel bound (a DP), and the
  single-car sweep across the cycle, ``glosa-core sumo-bound``.

See ``docs/sumo.md`` for the scenario, the modes, the metric definitions and results.
"""

from glosa_core.sumo.advisors import BandTarget, GlosaCoreAdvisor, glosa_core_advice
from glosa_core.sumo.app_advisor import ApplicationLayerAdvisor
from glosa_core.sumo.cli import sumo_eval_main
from glosa_core.sumo.metrics import RunMetrics, VehicleResult
from glosa_core.sumo.observation import (
    Advisor,
    NoAdvice,
    ObuInputs,
    SpeedLimitAdvisor,
    VehicleObservation,
)
from glosa_core.sumo.run import (
    Mode,
    RunConfig,
    RunResult,
    advisor_for,
    run_mode,
)
from glosa_core.sumo.scenario import (
    PlanKind,
    Scenario,
    SignalPlan,
    actuated_scenario,
    fixed_time_scenario,
)
from glosa_core.sumo.scenario_files import ScenarioFiles, write_scenario

__all__ = [
    "Advisor",
    "ApplicationLayerAdvisor",
    "BandTarget",
    "GlosaCoreAdvisor",
    "Mode",
    "NoAdvice",
    "ObuInputs",
    "PlanKind",
    "RunConfig",
    "RunMetrics",
    "RunResult",
    "Scenario",
    "ScenarioFiles",
    "SignalPlan",
    "SpeedLimitAdvisor",
    "VehicleObservation",
    "VehicleResult",
    "actuated_scenario",
    "advisor_for",
    "fixed_time_scenario",
    "glosa_core_advice",
    "run_mode",
    "sumo_eval_main",
    "write_scenario",
]
