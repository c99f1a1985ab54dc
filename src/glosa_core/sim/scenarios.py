"""The paper's five test scenarios as closed-loop simulations (simulation).

Each :class:`Scenario` fixes a start (distance, speed), the signal timing and the phase
at the start, and a scripted driver. :func:`run_scenario` steps it at 10 Hz: the
controller's roadside unit sends a SPaT, the MAP is rebroadcast every second, the GPS
gives a fix, the real :func:`glosa_core.app.evaluate` runs once per fix, and the driver
reacts to what it shows. The parameters are chosen (``docs/demo.md``) so that each
scenario's story from the paper happens; :mod:`glosa_core.sim.story` checks it.
"""

from __future__ import annotations

import enum
import math
import random
from collections.abc import Callable
from dataclasses import dataclass
from typing import Final, final

from glosa_core.app import (
    AppConfig,
    AppState,
    Evaluation,
    Fix,
    PreparedMap,
    ReceivedSpat,
    evaluate,
)
from glosa_core.errors import InvalidInputError
from glosa_core.signal import SignalColor
from glosa_core.sim.controller import FixedTimeController
from glosa_core.sim.driver import (
    Driver,
    DriverMode,
    GlosaAdviceDriver,
    Observation,
    SlowStartDriver,
    SpeedUpOnRedDriver,
    StopAndGoDriver,
)
from glosa_core.sim.example import EXAMPLE_LANE_ID, example_intersection
from glosa_core.sim.gps import GpsNoise, LanePath
from glosa_core.sim.vehicle import VehicleLimits, VehicleState, step_vehicle

__all__ = [
    "DEFAULT_START_UNIX_S",
    "SCENARIOS",
    "STEP_S",
    "Application",
    "Scenario",
    "ScenarioRun",
    "Step",
    "run_scenario",
    "scenario",
]

STEP_S: Final = 0.1  # 10 Hz, the usual GPS and SPaT rate
DEFAULT_START_UNIX_S: Final = 1748789985.0  # 2025-06-01T14:59:45Z: every run crosses 15:00
SPAT_LATENCY_S: Final = 0.02  # roadside unit stamp -> OBU receive
SPAT_STAMP_BEFORE_FIX_S: Final = 0.04  # the SPaT used at a fix was stamped this much earlier
MAP_PERIOD_S: Final = 1.0  # MAPs are broadcast at 1 Hz
PAST_LINE_END_M: Final = 15.0  # a run ends this far past the stop line
YELLOW_S: Final = 3.0  # yellow of every scenario's controller (and the OBU knows it)


@enum.unique
class Application(enum.Enum):
    """Which display a scenario shows: the paper's Figure 3 or Figure 5."""

    RLVW = "rlvw"
    GLOSA = "glosa"


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class Scenario:
    """One scenario: who starts where, the light's timing and phase, and the driver."""

    name: str
    title: str
    application: Application
    story: str
    start_distance_m: float
    start_speed_mps: float
    start_color: SignalColor
    start_remaining_s: float
    green_s: float
    yellow_s: float
    red_s: float
    max_duration_s: float
    make_driver: Callable[[], Driver]
    driver_summary: str

    def controller(self, start_unix_s: float) -> FixedTimeController:
        """The signal controller, in the given phase at ``start_unix_s``."""
        lane = example_intersection().geometry.lane(EXAMPLE_LANE_ID)
        group = lane.connections[0].signal_group if lane is not None else None
        return FixedTimeController.starting_in(
            self.start_color,
            self.start_remaining_s,
            at_unix_s=start_unix_s,
            green_s=self.green_s,
            yellow_s=self.yellow_s,
            red_s=self.red_s,
            intersection_id=example_intersection().geometry.id.id,
            signal_group=group if group is not None else 1,
        )


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class Step:
    """One 10 Hz step: the truth (distance, speed, light) and what the OBU showed."""

    t_s: float
    distance_m: float
    speed_mps: float
    accel_mps2: float
    light: SignalColor
    light_remaining_s: float
    driver_mode: DriverMode
    fix: Fix
    evaluation: Evaluation


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class ScenarioRun:
    """A finished run: the scenario, its start time and its steps."""

    scenario: Scenario
    start_unix_s: float
    steps: tuple[Step, ...]


def run_scenario(
    sc: Scenario,
    *,
    start_unix_s: float = DEFAULT_START_UNIX_S,
    noise: GpsNoise | None = None,
    config: AppConfig | None = None,
    limits: VehicleLimits | None = None,
) -> ScenarioRun:
    """Simulate one scenario at 10 Hz until the vehicle is past the line or time is up.

    Parameters
    ----------
    sc : Scenario
        The scenario (see :data:`SCENARIOS`).
    start_unix_s : float
        UTC start of the run, UNIX s (default 2025-06-01T14:59:45Z, so the top of the hour
        falls inside every run and the TimeMark hour rule is exercised).
    noise : GpsNoise, optional
        GPS noise (default: none); seeded, so runs repeat exactly.
    config : AppConfig, optional
        The application layer's parameters (default: ``AppConfig(yellow_s=3.0)``, the
        yellow "previously known", as the paper assumes).
    limits : VehicleLimits, optional
        Vehicle limits (default :class:`VehicleLimits`).

    Returns
    -------
    ScenarioRun

    Examples
    --------
    >>> run = run_scenario(scenario("glosa2"))
    >>> held = next(s for s in run.steps if s.evaluation.lane_id is not None)
    >>> held.t_s, held.evaluation.lane_id, held.evaluation.signal_group
    (0.2, 1, 2)
    """
    if not isinstance(sc, Scenario):
        raise InvalidInputError("sc", "a Scenario", sc)
    cfg = config if config is not None else AppConfig(yellow_s=YELLOW_S)
    lim = limits if limits is not None else VehicleLimits()
    compiled = example_intersection()
    path = LanePath(compiled, lane_id=EXAMPLE_LANE_ID)
    controller = sc.controller(start_unix_s)
    rng = random.Random(noise.seed if noise is not None else 0)
    driver = sc.make_driver()
    vehicle = VehicleState(distance_to_stop_m=sc.start_distance_m, speed_mps=sc.start_speed_mps)
    state = AppState()
    steps: list[Step] = []
    n_steps = round(sc.max_duration_s / STEP_S)
    for k in range(n_steps + 1):
        t = k * STEP_S
        now = start_unix_s + t
        map_rx = start_unix_s + math.floor(t / MAP_PERIOD_S) * MAP_PERIOD_S
        maps = (PreparedMap(geometry=compiled.geometry, compiled=compiled, receive_unix_s=map_rx),)
        stamped = now - SPAT_STAMP_BEFORE_FIX_S
        spats = (
            ReceivedSpat(spat=controller.spat_at(stamped), receive_unix_s=stamped + SPAT_LATENCY_S),
        )
        fix = path.fix(
            time_unix_s=now,
            distance_to_stop_m=vehicle.distance_to_stop_m,
            speed_mps=vehicle.speed_mps,
            noise=noise,
            rng=rng,
        )
        evaluation, state = evaluate(fix, maps, spats, state, cfg)
        phase = controller.phase_at(now)
        obs = Observation(t_s=t, vehicle=vehicle, light=phase.color, evaluation=evaluation)
        accel = driver.command(obs)
        steps.append(
            Step(
                t_s=round(t, 6),
                distance_m=vehicle.distance_to_stop_m,
                speed_mps=vehicle.speed_mps,
                accel_mps2=accel,
                light=phase.color,
                light_remaining_s=phase.end_unix_s - now,
                driver_mode=driver.mode,
                fix=fix,
                evaluation=evaluation,
            )
        )
        if vehicle.distance_to_stop_m < -PAST_LINE_END_M:
            break
        vehicle = step_vehicle(vehicle, accel, STEP_S, lim)
    return ScenarioRun(scenario=sc, start_unix_s=start_unix_s, steps=tuple(steps))


_REACTION_S: Final = 0.5  # the drivers notice a display change after half a second
_GO_REACTION_S: Final = 1.0  # and move off a second after the light turns green

SCENARIOS: Final[tuple[Scenario, ...]] = (
    Scenario(
        name="rlvw1",
        title="RLVW 1",
        application=Application.RLVW,
        story=(
            "From standstill on red the driver speeds up and gets the warning (paper: about"
            " 2.5 s); he slows down until it goes off (about 6.5 s), holds that speed and"
            " passes on green without stopping."
        ),
        start_distance_m=60.0,
        start_speed_mps=0.0,
        start_color=SignalColor.RED,
        start_remaining_s=14.0,
        green_s=20.0,
        yellow_s=YELLOW_S,
        red_s=20.0,
        max_duration_s=30.0,
        make_driver=lambda: SpeedUpOnRedDriver(
            accel_mps2=2.0, decel_mps2=0.4, top_speed_mps=9.0, reaction_s=_REACTION_S
        ),
        driver_summary="accelerates 2.0 m/s²; on warning brakes 0.4 m/s²; holds speed once off",
    ),
    Scenario(
        name="rlvw2",
        title="RLVW 2",
        application=Application.RLVW,
        story=(
            "At high speed towards a green with little green left the driver is warned; he"
            " slows down close to the intersection, stops for the red, and crosses in the"
            " next green."
        ),
        start_distance_m=110.0,
        start_speed_mps=11.0,
        start_color=SignalColor.GREEN,
        start_remaining_s=3.0,
        green_s=20.0,
        yellow_s=YELLOW_S,
        red_s=12.0,
        max_duration_s=40.0,
        make_driver=lambda: StopAndGoDriver(
            cue="warning",
            brake_at_decel_mps2=2.0,
            stop_margin_m=2.0,
            go_accel_mps2=2.0,
            go_speed_mps=11.0,
            reaction_s=_REACTION_S,
        ),
        driver_summary=(
            "holds 11 m/s; on warning brakes late (from 2.0 m/s² needed) to stop 2 m before"
            " the line; moves off 1 s after green at 2.0 m/s²"
        ),
    ),
    Scenario(
        name="rlvw3",
        title="RLVW 3",
        application=Application.RLVW,
        story=(
            "From standstill on green the driver moves off slowly and is warned (paper:"
            " about 1.25 s); he accelerates to 20-24 km/h and crosses on green (or yellow)"
            " without stopping."
        ),
        start_distance_m=55.0,
        start_speed_mps=0.0,
        start_color=SignalColor.GREEN,
        start_remaining_s=14.0,
        green_s=20.0,
        yellow_s=YELLOW_S,
        red_s=20.0,
        max_duration_s=30.0,
        make_driver=lambda: SlowStartDriver(
            start_after_s=1.1,
            creep_accel_mps2=0.5,
            creep_speed_mps=1.5,
            accel_mps2=1.5,
            target_speed_mps=6.4,
            reaction_s=_REACTION_S,
        ),
        driver_summary=(
            "waits 1.1 s, creeps at 0.5 m/s² (to 1.5 m/s); on warning accelerates 1.5 m/s²"
            " to 6.4 m/s (23 km/h)"
        ),
    ),
    Scenario(
        name="glosa1",
        title="GLOSA 1",
        application=Application.GLOSA,
        story=(
            "Fast towards a red: approach state 2 (RLVW); the driver stops near the line:"
            " state 1 (Waiting for Green, paper: about 6 s); the light turns green while"
            " he is stationary near the line: state 4 (No Recommendation); he accelerates"
            " and crosses on green."
        ),
        start_distance_m=40.0,
        start_speed_mps=11.0,
        start_color=SignalColor.RED,
        start_remaining_s=12.0,
        green_s=20.0,
        yellow_s=YELLOW_S,
        red_s=20.0,
        max_duration_s=30.0,
        make_driver=lambda: StopAndGoDriver(
            cue="approach-state-2",
            brake_at_decel_mps2=0.0,
            stop_margin_m=3.0,
            go_accel_mps2=2.0,
            go_speed_mps=11.0,
            reaction_s=_REACTION_S,
        ),
        driver_summary=(
            "holds 11 m/s; on state 2 brakes at once to stop 3 m before the line; moves off"
            " 1 s after green at 2.0 m/s²"
        ),
    ),
    Scenario(
        name="glosa2",
        title="GLOSA 2",
        application=Application.GLOSA,
        story=(
            "Slowly towards a green it cannot make at that speed: state 3 (Speed Advisory)"
            " with a minimum speed; the driver accelerates above the minimum and crosses on"
            " green (paper: about 8 s)."
        ),
        start_distance_m=55.0,
        start_speed_mps=3.0,
        start_color=SignalColor.GREEN,
        start_remaining_s=9.5,
        green_s=20.0,
        yellow_s=YELLOW_S,
        red_s=20.0,
        max_duration_s=30.0,
        make_driver=lambda: GlosaAdviceDriver(
            accel_mps2=1.5, margin_mps=1.0, reaction_s=_REACTION_S
        ),
        driver_summary=(
            "holds 3 m/s; when a minimum above that is advised, accelerates 1.5 m/s² to it"
            " plus 1 m/s"
        ),
    ),
)


def scenario(name: str) -> Scenario:
    """The scenario of that name (``rlvw1`` .. ``rlvw3``, ``glosa1``, ``glosa2``).

    >>> scenario("rlvw1").title
    'RLVW 1'
    """
    for sc in SCENARIOS:
        if sc.name == name:
            return sc
    raise InvalidInputError("name", ", ".join(s.name for s in SCENARIOS), name)
