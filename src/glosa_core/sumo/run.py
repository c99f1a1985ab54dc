"""The software-in-the-loop run: SUMO (libsumo, in-process), the SPaT and MAP adapters,
an advisor per mode, and the metrics from SUMO's own outputs.

Each step of SUMO, for every signalized intersection of the scenario (one, or a
corridor's several; :mod:`glosa_core.sumo.sites`: each with its own MAP, SPaT and
TimeMarks):

1. the signal program is turned into a SPaT IntersectionState: the approach's
   MovementState with TimeMarks (:mod:`glosa_core.sumo.spat_adapter`) for "now"
   (``start_unix_s`` plus simulation time, so runs cross the top of an hour), and the
   message time as ``moy`` and ``timeStamp``. The vehicle decodes it with the library:
   :func:`glosa_core.timing.movement_timing` (message time, trust checks) and
   :func:`glosa_core.timing.check_timing_consistency` against the previous message; only
   trusted timing is advised on. The per-event end times the advisor uses come from the
   same TimeMarks through :func:`glosa_core.timemark.seconds_until`;
2. each approach vehicle's distance to the stop line is taken from the MAP-like geometry
   (:mod:`glosa_core.sumo.geometry`), not from SUMO;
3. the mode's advisor gives a target speed or ``None``; a target is applied with
   ``vehicle.setSpeed`` stepwise at the comfortable rates of the options
   (:data:`APPLY_ACCEL_MPS2`, :data:`APPLY_DECEL_MPS2`) and never above the MAP's speed
   limit. SUMO never lets a vehicle exceed its driver's desired speed (speed factor times
   the lane limit), even on command, so while advised a driver whose speed factor is
   below 1 gets factor 1 (a driver who follows the advice; SUMO's own GLOSA device has
   its max-speedfactor for the same purpose). ``None`` hands the
   vehicle back to SUMO's driver (``setSpeed(-1)``, its own speed factor again). The
   advisor also gets the gap to the car ahead and its speed (``getLeader``, what the
   car's radar measures). SUMO's
   safety checks stay on (speed mode 31): the simulated driver still brakes for a red
   light and for the car ahead, whatever the advice;
4. the stop-line crossing of every approach vehicle is checked against the signal state of
   that step (red-light violations), and every speed against the limit.

A vehicle is advised for the intersection whose approach lane it is on (within range):
after it crosses a stop line, inside the junction, it has no advice (SUMO's driver, held
to the limit in the advised modes), and once on the next approach lane it is advised for
the next intersection, with a fresh per-approach memory (``new_approach``). Metrics are
per car over its whole route; crossings are counted at every stop line.

Modes: :attr:`Mode.NONE` (SUMO's drivers alone), :attr:`Mode.SUMO_GLOSA` (SUMO's GLOSA
device, ``--device.glosa.probability 1 --device.glosa.range <range_m>``, its other options
at their defaults: max-speedfactor 1.1, min-speed 5 m/s), :attr:`Mode.GLOSA_CORE`
(:class:`~glosa_core.sumo.advisors.GlosaCoreAdvisor`) and :attr:`Mode.SPEED_LIMIT` (the
deliberately bad advisor). In the two advised modes the equipped driver also keeps the
speed limit when there is no advice (``vehicle.setMaxSpeed(limit)``), as the advisory's
display of the limit asks; in the other two, SUMO's drivers keep their own speed factor
(SUMO's default spread of 10 %), some of them above the limit.

Metrics (:class:`RunMetrics`), for the approach vehicles only (the cross street is not
measured): fuel and CO2 from the tripinfo ``emissions`` element (SUMO's emissions device,
HBEFA 4.2 petrol Euro 4, mg converted to g); stops = tripinfo ``waitingCount`` (times the
speed fell to 0.1 m/s or below); travel time = tripinfo ``duration``; delay = tripinfo
``timeLoss``; red-light violations and cars above the limit from the loop's own checks.
"""

from __future__ import annotations

import dataclasses
import enum
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Final, final
from xml.etree import ElementTree as ET

from glosa_core._check import check_nonnegative, check_positive, check_range
from glosa_core.app import AppConfig, Fix, PreparedMap, ReceivedSpat, prepare_map
from glosa_core.edition import J2735Edition
from glosa_core.errors import InvalidInputError
from glosa_core.frame import LocalFrame
from glosa_core.glosa import GlosaOptions
from glosa_core.mapdata import IntersectionGeometry, MapData
from glosa_core.signal import SignalColor
from glosa_core.spat import IntersectionState, Spat
from glosa_core.sumo.advisors import (
    DEFAULT_ARRIVAL_MARGIN_S,
    DEFAULT_RANGE_M,
    Advisor,
    BandTarget,
    GlosaCoreAdvisor,
    NoAdvice,
    ObuInputs,
    ProfileLineSpeed,
    SpeedLimitAdvisor,
    VehicleObservation,
)
from glosa_core.sumo.app_advisor import ApplicationLayerAdvisor
from glosa_core.sumo.fuel import drive_fuel_g
from glosa_core.sumo.geometry import distance_to_stop_line_m
from glosa_core.sumo.metrics import RunMetrics, VehicleResult, summarize
from glosa_core.sumo.scenario import PlanKind
from glosa_core.sumo.scenario_files import ScenarioFiles
from glosa_core.sumo.sites import (
    SiteState,
    plane_frame,
    roadside_spat,
    start_site,
    vehicle_timing,
)

__all__ = [
    "APPLY_ACCEL_MPS2",
    "APPLY_DECEL_MPS2",
    "DEFAULT_START_UNIX_S",
    "EASE_DECEL_MPS2",
    "EASE_MIN_SPEED_MPS",
    "HALT_SPEED_MPS",
    "PROFILE_BLOCKED_HEADWAY_S",
    "PROFILE_DECELS_MPS2",
    "PROFILE_DETECTOR_M",
    "PROFILE_LINE_SPEED",
    "PROFILE_MIN_SPEED_MPS",
    "SPEEDING_TOLERANCE_MPS",
    "Mode",
    "RunConfig",
    "RunResult",
    "advisor_for",
    "run_mode",
]

# 2026-06-01T07:55:00Z: the top of the hour comes 300 s into every run, so the TimeMarks
# roll over while vehicles are being advised.
DEFAULT_START_UNIX_S: Final = 1780300500.0
APPLY_ACCEL_MPS2: Final = 1.0  # = glosa_core.glosa.DEFAULT_ACCEL_MPS2
APPLY_DECEL_MPS2: Final = 1.5  # = glosa_core.glosa.DEFAULT_DECEL_MPS2
HALT_SPEED_MPS: Final = 0.1  # SUMO's halting threshold (waitingCount, jam detectors)
SPEEDING_TOLERANCE_MPS: Final = 0.01  # numerical slack only: 0.036 km/h
_MG_PER_G: Final = 1000.0
_UNDER_ADVICE_S: Final = 2.0  # a crossing this soon after an advised target is the advice's
_SENSOR_RANGE_M: Final = 150.0  # the vehicle ahead is seen this far (radar)
_SPEED_MODE_IGNORE_RED: Final = 7  # safe speed, max accel and decel; no junction checks
# The profile brakes at 0.3 m/s² where that meets the arrival time, else at the options'
# 1.5 m/s², and crosses no faster than the band while a queue is reported (chosen from
# the loop: docs/sumo.md, "Speed profile for automated vehicles").
PROFILE_DECELS_MPS2: Final = (0.3,)
PROFILE_LINE_SPEED: Final = ProfileLineSpeed.ADVISED_WITH_QUEUE
# The profile's automated vehicle may cruise down to 3 m/s (the band's drivers: 5 m/s),
# and a vehicle within 3 s of the one ahead, not slower than it, is held back by traffic:
# the follow check does not count it, and it is planned for the speed of the one ahead
# (chosen from the loop: docs/sumo-rounds.md, "Queues and slow drivers").
PROFILE_MIN_SPEED_MPS: Final = 3.0
PROFILE_BLOCKED_HEADWAY_S: Final = 3.0
# On an actuated green the profile's vehicle counts on its own pass of the controller's
# detector, and on the car ahead's by that car's plan over V2V, holding the green for
# SUMO's default max-gap (3 s); SUMO puts the detector its default detector-gap (2 s) at
# the lane's limit (13.89 m/s) before the line (docs/sumo.md).
PROFILE_DETECTOR_M: Final = 27.8
# The driver of glosa_core-ease lifts off towards the band at 0.3 m/s² (the profile's
# gentle braking) where a band for that exists, and is advised down to 3 m/s (a crawl up
# to the line rather than a stop: stops first, as issue 16 orders the aims); chosen from
# the loop (docs/sumo-rounds.md, "The band, eased into").
EASE_DECEL_MPS2: Final = 0.3
EASE_MIN_SPEED_MPS: Final = 3.0


@enum.unique
class Mode(enum.Enum):
    """Who advises the approach vehicles."""

    NONE = "none"
    SUMO_GLOSA = "sumo-glosa"
    SUMO_GLOSA_LIMIT = "sumo-glosa-limit"
    """SUMO's device held to the limit: ``--device.glosa.max-speedfactor 1.0`` and the
    equipped drivers keep the limit (``setMaxSpeed``), as in the advised modes."""
    GLOSA_CORE = "glosa_core"
    SPEED_LIMIT = "speed-limit"
    GLOSA_CORE_APP = "glosa_core-app"
    GLOSA_CORE_PROFILE = "glosa_core-profile"
    """glosa_core's advisor driving the speed profile (:attr:`BandTarget.PROFILE`)."""
    GLOSA_CORE_EASE = "glosa_core-ease"
    """glosa_core's band for a driver who eases off towards it (``ease_decel_mps2``),
    with the profile mode's reading of traffic and of an actuated green."""


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class RunConfig:
    """Settings of a run.

    Attributes
    ----------
    step_length_s : float
        SUMO step, s (``--step-length``).
    range_m : float
        Advice range before the stop line, m: glosa_core's and SUMO's device
        (``--device.glosa.range``).
    start_unix_s : float
        UNIX time of simulation time 0 (the SPaT clock).
    edition : J2735Edition
        TimeMark semantics of the SPaT adapter.
    max_time_s : float
        The run stops here even if vehicles remain.
    margin_s : float
        glosa_core's arrival margin inside green.
    glosa_options : GlosaOptions
        glosa_core's algorithm options.
    band_target : BandTarget
        Which speed of glosa_core's band is driven (default the highest).
    ignore_red_light : bool
        Test hook: approach vehicles get a speed mode that does not stop for red lights
        (checks that the violation count can count).
    extra_sumo_args : tuple of str
        More of SUMO's options, appended to its command line.
    other_fuel_models : bool
        Also the fuel of every approach vehicle's drive (its speed and acceleration at
        every step) in SUMO's model recomputed and in the model without the
        coasting-threshold drop (:func:`~glosa_core.sumo.fuel.drive_fuel_g`;
        ``VehicleResult.fuel_sumo_model_g``, ``fuel_no_cutoff_g``). One call of SUMO's
        ``emissionsDrivingCycle`` per model and run.
    """

    step_length_s: float = 0.5
    range_m: float = DEFAULT_RANGE_M
    start_unix_s: float = DEFAULT_START_UNIX_S
    edition: J2735Edition = J2735Edition.J2735_2016
    max_time_s: float = 7200.0
    margin_s: float = DEFAULT_ARRIVAL_MARGIN_S
    glosa_options: GlosaOptions = field(default_factory=GlosaOptions.road)
    band_target: BandTarget = BandTarget.HIGHEST
    ignore_red_light: bool = False
    extra_sumo_args: tuple[str, ...] = ()
    """Appended to SUMO's command line (e.g. ``--emission-output``: the bound's sweep)."""
    other_fuel_models: bool = False

    def __post_init__(self) -> None:
        check_range("step_length_s", self.step_length_s, 0.05, 1.0)
        check_positive("range_m", self.range_m)
        check_nonnegative("start_unix_s", self.start_unix_s)
        check_positive("max_time_s", self.max_time_s)
        check_nonnegative("margin_s", self.margin_s)
        if not isinstance(self.edition, J2735Edition):
            raise InvalidInputError("edition", "a J2735Edition", self.edition)
        if not isinstance(self.band_target, BandTarget):
            raise InvalidInputError("band_target", "a BandTarget", self.band_target)


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class RunResult:
    """A run's metrics, its vehicles and where SUMO wrote its tripinfo."""

    metrics: RunMetrics
    vehicles: tuple[VehicleResult, ...]
    tripinfo_file: Path
    geometry: IntersectionGeometry
    """The first intersection's MAP (the only one outside a corridor)."""
    timing_samples: int
    uncertain_timing_samples: int
    timing_issues: tuple[tuple[str, int], ...]
    """Steps with a SPaT read (per intersection); of them, those whose current minEnd and
    maxEnd differ; and the steps the library's trust checks refused (no advice then), by
    TimingIssue value."""
    geometries: tuple[IntersectionGeometry, ...] = ()
    """Every intersection's MAP, along the main road."""


def _reading_traffic(
    mode: Mode,
    config: RunConfig,
    *,
    min_speed_mps: float,
    target: BandTarget,
    ease_decel_mps2: float | None = None,
) -> GlosaCoreAdvisor:
    # glosa_core's advisor with the reading of traffic of the modes glosa_core-profile and
    # glosa_core-ease: held back by the car ahead and planned for its speed, a stop
    # without band, the actuated detector and the car ahead's plan.
    return GlosaCoreAdvisor(
        range_m=config.range_m,
        margin_s=config.margin_s,
        options=dataclasses.replace(config.glosa_options, min_advisory_speed_mps=min_speed_mps),
        blocked_headway_s=PROFILE_BLOCKED_HEADWAY_S,
        blocked_cap=True,
        stop_without_band=True,
        detector_m=PROFILE_DETECTOR_M,
        leader_plan=True,
        ease_decel_mps2=ease_decel_mps2,
        target=target,
        name=mode.value,
        step_s=config.step_length_s,
        profile_decels_mps2=PROFILE_DECELS_MPS2,
        profile_line_speed=PROFILE_LINE_SPEED,
    )


def advisor_for(mode: Mode, config: RunConfig) -> Advisor | None:
    """The advisor of a mode (``None`` for the SUMO device, which SUMO applies itself).

    >>> advisor_for(Mode.SPEED_LIMIT, RunConfig()).name
    'speed-limit'
    """
    if mode is Mode.NONE:
        return NoAdvice()
    if mode is Mode.SPEED_LIMIT:
        return SpeedLimitAdvisor()
    if mode is Mode.GLOSA_CORE_APP:
        return ApplicationLayerAdvisor(
            range_m=config.range_m,
            config=AppConfig(edition=config.edition, glosa=config.glosa_options),
            target=config.band_target,
        )
    if mode is Mode.GLOSA_CORE:
        return GlosaCoreAdvisor(
            range_m=config.range_m,
            margin_s=config.margin_s,
            options=config.glosa_options,
            target=config.band_target,
            step_s=config.step_length_s,
            profile_decels_mps2=PROFILE_DECELS_MPS2,
            profile_line_speed=PROFILE_LINE_SPEED,
        )
    if mode is Mode.GLOSA_CORE_PROFILE:
        return _reading_traffic(
            mode, config, min_speed_mps=PROFILE_MIN_SPEED_MPS, target=BandTarget.PROFILE
        )
    if mode is Mode.GLOSA_CORE_EASE:
        return _reading_traffic(
            mode,
            config,
            min_speed_mps=EASE_MIN_SPEED_MPS,
            target=BandTarget.HIGHEST,
            ease_decel_mps2=EASE_DECEL_MPS2,
        )
    return None


@dataclass(slots=True)
class _Track:
    # Mutable per-vehicle bookkeeping of one run (private, never returned).
    on_approach: SiteState | None = None  # the intersection whose approach lane it is on
    last_approach: SiteState | None = None  # the last one it was on
    halted: bool = False
    halts: int = 0
    violations: int = 0
    yellow_crossings: int = 0
    violations_at: dict[int, int] = field(default_factory=dict)  # by signal number
    yellow_at: dict[int, int] = field(default_factory=dict)
    yellow_under_advice: int = 0
    last_advised_s: float | None = None
    advised_above_limit: bool = False
    max_speed_mps: float = 0.0
    controlled: bool = False
    advised_steps: int = 0
    speed_factor: float = 1.0
    fuel_in_range_mg: float = 0.0
    fuel_after_line_mg: float = 0.0
    fuel_mg: float = 0.0
    drive: tuple[list[float], list[float]] = field(default_factory=lambda: ([], []))
    """Speed and acceleration at every step (with ``other_fuel_models``)."""


def _fix(frame: LocalFrame, x_m: float, y_m: float, unix_s: float, speed_mps: float) -> Fix:
    # A GPS fix from SUMO's plane (the MAP's local frame), without heading.
    where = frame.from_enu(x_m, y_m)
    return Fix(
        time_unix_s=unix_s, lat_deg=where.lat_deg, lon_deg=where.lon_deg, speed_mps=speed_mps
    )


def _apply(
    sim: object,
    vid: str,
    track: _Track,
    target: float | None,
    speed_mps: float,
    limit_mps: float,
    dt_s: float,
) -> None:
    # Drive a target speed (or hand the car back to SUMO's driver on None).
    vehicle = sim.vehicle  # type: ignore[attr-defined]
    if target is None:
        if track.controlled:
            vehicle.setSpeed(vid, -1.0)
            vehicle.setSpeedFactor(vid, track.speed_factor)
            track.controlled = False
        return
    goal = min(max(target, 0.0), limit_mps)
    if not track.controlled:
        # SUMO caps even a commanded speed at the driver's own desired speed (speed factor
        # x lane limit): a driver who follows the advice may drive up to the limit.
        vehicle.setSpeedFactor(vid, max(track.speed_factor, 1.0))
    step = min(max(goal - speed_mps, -APPLY_DECEL_MPS2 * dt_s), APPLY_ACCEL_MPS2 * dt_s)
    vehicle.setSpeed(vid, speed_mps + step)
    track.controlled = True
    track.advised_steps += 1


def _new_approach(adv: Advisor | None, vehicle_id: str) -> None:
    # The vehicle is on the next intersection's approach: an advisor that keeps memory
    # per approach (a ``new_approach(vehicle_id)`` method, as GlosaCoreAdvisor's) starts
    # it afresh.
    start_afresh = getattr(adv, "new_approach", None)
    if callable(start_afresh):
        start_afresh(vehicle_id)


def _sumo_args(files: ScenarioFiles, mode: Mode, config: RunConfig, tripinfo: Path) -> list[str]:
    args = [
        "sumo",
        "--net-file", str(files.net_file),
        "--route-files", str(files.routes_file),
        "--additional-files", str(files.program_file),
        "--step-length", f"{config.step_length_s}",
        "--seed", str(files.seed),
        "--tripinfo-output", str(tripinfo),
        "--device.emissions.probability", "1",
        "--time-to-teleport", "-1",
        "--no-step-log", "true",
        "--no-warnings", "true",
        "--duration-log.disable", "true",
        "--xml-validation", "never",
    ]  # fmt: skip
    if mode in (Mode.SUMO_GLOSA, Mode.SUMO_GLOSA_LIMIT):
        args += [
            "--device.glosa.probability", "1",
            "--device.glosa.range", f"{config.range_m}",
        ]  # fmt: skip
    if mode is Mode.SUMO_GLOSA_LIMIT:
        args += ["--device.glosa.max-speedfactor", "1.0"]
    return args + list(config.extra_sumo_args)


def _read_tripinfo(path: Path, wanted: frozenset[str]) -> dict[str, ET.Element]:
    out: dict[str, ET.Element] = {}
    for trip in ET.parse(path).getroot().iter("tripinfo"):
        vid = trip.get("id", "")
        if vid in wanted:
            out[vid] = trip
    return out


def run_mode(
    files: ScenarioFiles,
    mode: Mode,
    config: RunConfig | None = None,
    *,
    advisor: Advisor | None = None,
    output_dir: Path | None = None,
) -> RunResult:
    """Run one mode of one written scenario in libsumo and measure it.

    Parameters
    ----------
    files : ScenarioFiles
        From :func:`~glosa_core.sumo.scenario_files.write_scenario`.
    mode : Mode
    config : RunConfig, optional
    advisor : Advisor, optional
        Replaces the mode's advisor; for :attr:`Mode.SUMO_GLOSA` it is added on top of
        SUMO's device. A given advisor makes the run an advised one: the equipped drivers
        keep the limit (``setMaxSpeed``) as in :attr:`Mode.GLOSA_CORE`, and the metrics'
        ``mode`` is the advisor's name. ``Mode.SUMO_GLOSA`` with ``NoAdvice(name=...)`` is
        SUMO's device with the limit kept (``docs/sumo.md``).
    output_dir : pathlib.Path, optional
        Where SUMO writes its tripinfo; default the scenario's directory.

    Returns
    -------
    RunResult

    Raises
    ------
    ImportError
        Without the ``sumo`` extra (libsumo).
    """
    import libsumo  # the optional extra: the core never imports it

    cfg = RunConfig() if config is None else config
    adv = advisor if advisor is not None else advisor_for(mode, cfg)
    out_dir = files.directory if output_dir is None else output_dir
    tripinfo = out_dir / f"{files.scenario.name}-{mode.value}-{files.seed}.tripinfo.xml"
    main_ids = files.main_vehicle_ids
    tracks: dict[str, _Track] = {}
    dt = cfg.step_length_s
    sim = libsumo
    sim.start(_sumo_args(files, mode, cfg, tripinfo))
    try:
        lane_limit_mps = float(sim.lane.getMaxSpeed(files.sites[0].approach_lane))
        # One state per signalized intersection (its MAP, SPaT and phase history), and
        # which one each approach lane leads to.
        sites = tuple(start_site(sim, site, lane_limit_mps) for site in files.sites)
        by_lane = {st.site.approach_lane: st for st in sites}
        map_limit = sites[0].geometry.vehicle_max_speed_mps()
        limit_mps = lane_limit_mps if map_limit is None else map_limit
        advised = (
            mode
            in (
                Mode.GLOSA_CORE,
                Mode.GLOSA_CORE_PROFILE,
                Mode.GLOSA_CORE_EASE,
                Mode.SPEED_LIMIT,
                Mode.GLOSA_CORE_APP,
                Mode.SUMO_GLOSA_LIMIT,
            )
            or advisor is not None
        )
        obu = isinstance(adv, ApplicationLayerAdvisor)
        # The OBU's inputs, only where the application layer runs (PROJ and the MAP
        # compilation cost time): one MAP message with every intersection.
        frame = plane_frame() if obu else None
        prepared = (
            prepare_map(
                MapData(msg_issue_revision=1, intersections=tuple(st.geometry for st in sites)),
                receive_unix_s=cfg.start_unix_s,
            )
            if obu
            else ()
        )
        received_spat: ReceivedSpat | None = None
        maps: tuple[PreparedMap, ...] = prepared
        samples = uncertain = 0
        issues: dict[str, int] = {}
        actuated = files.scenario.plan.kind is PlanKind.ACTUATED
        while sim.simulation.getMinExpectedNumber() > 0:
            sim.simulationStep()
            now = float(sim.simulation.getTime())
            if now > cfg.max_time_s:
                break
            for st in sites:
                st.observe(sim, now)
            for vid in sim.simulation.getDepartedIDList():
                if vid in main_ids:
                    tracks[vid] = _Track(speed_factor=float(sim.vehicle.getSpeedFactor(vid)))
                    if advised:
                        sim.vehicle.setMaxSpeed(vid, limit_mps)
                    if files.scenario.is_slow_driver(vid):  # whatever it is told
                        sim.vehicle.setMaxSpeed(vid, files.scenario.slow_driver_max_mps)
                    if cfg.ignore_red_light:
                        sim.vehicle.setSpeedMode(vid, _SPEED_MODE_IGNORE_RED)
            spats: list[IntersectionState] = []
            for st in sites:
                st.timing = None
                if adv is None:
                    continue
                if int(sim.lane.getLastStepVehicleNumber(st.site.approach_lane)) == 0:
                    st.memory = None  # nobody on the approach receives: the next car starts afresh
                    continue
                # The SPaT is broadcast every step (10 Hz and more in the field) and read
                # while cars are on the approach, so the consistency check compares
                # consecutive messages of the same intersection.
                spat = roadside_spat(
                    sim, st, now, start_unix_s=cfg.start_unix_s, edition=cfg.edition,
                    actuated=actuated,
                )  # fmt: skip
                st.timing, st.memory, issue = vehicle_timing(
                    spat, cfg.start_unix_s + now, cfg.edition, st.memory
                )
                spats.append(spat)
                samples += 1
                if st.timing is None:
                    issues[issue.value] = issues.get(issue.value, 0) + 1
                else:
                    cur = st.timing.current
                    uncertain += int(cur.end_min_s != cur.end_max_s)
            if obu and spats:  # what the OBU holds: this step's SPaT, the MAP (1 Hz, fresh)
                received_spat = ReceivedSpat(
                    spat=Spat(intersections=tuple(spats)), receive_unix_s=cfg.start_unix_s + now
                )
                maps = tuple(
                    dataclasses.replace(p, receive_unix_s=cfg.start_unix_s + math.floor(now))
                    for p in prepared
                )
            for vid in sim.vehicle.getIDList():
                track = tracks.get(vid)
                if track is None:
                    continue
                speed = max(0.0, float(sim.vehicle.getSpeed(vid)))
                track.max_speed_mps = max(track.max_speed_mps, speed)
                halted = speed <= HALT_SPEED_MPS
                if halted and not track.halted:
                    track.halts += 1
                track.halted = halted
                here = by_lane.get(str(sim.vehicle.getLaneID(vid)))  # the approach it is on
                left = track.on_approach
                if left is not None and here is not left:
                    # crossed left's stop line during this step: counted by its colour
                    number = left.site.number
                    if left.color is SignalColor.RED:
                        track.violations += 1
                        track.violations_at[number] = track.violations_at.get(number, 0) + 1
                    if left.color is SignalColor.YELLOW:
                        track.yellow_crossings += 1
                        track.yellow_at[number] = track.yellow_at.get(number, 0) + 1
                        last = track.last_advised_s
                        if last is not None and now - last <= _UNDER_ADVICE_S:
                            track.yellow_under_advice += 1
                if here is not None and track.last_approach not in (None, here):
                    _new_approach(adv, vid)  # the next intersection's advice starts afresh
                track.on_approach = here
                if here is not None:
                    track.last_approach = here
                fuel_mg = float(sim.vehicle.getFuelConsumption(vid)) * dt  # mg/s x s
                track.fuel_mg += fuel_mg
                if cfg.other_fuel_models:
                    track.drive[0].append(speed)
                    track.drive[1].append(float(sim.vehicle.getAcceleration(vid)))
                if here is None:
                    track.fuel_after_line_mg += fuel_mg
                else:
                    to_line_m = here.approach_length_m - float(sim.vehicle.getLanePosition(vid))
                    if to_line_m <= cfg.range_m:
                        track.fuel_in_range_mg += fuel_mg
                if adv is None:
                    continue
                target: float | None = None
                if here is not None:
                    x, y = sim.vehicle.getPosition(vid)
                    ox, oy = here.origin_m
                    d = distance_to_stop_line_m(here.points_m, float(x) - ox, float(y) - oy)
                    if d is not None:
                        inputs = None
                        if frame is not None and received_spat is not None:
                            fix = _fix(frame, float(x), float(y), cfg.start_unix_s + now, speed)
                            heading = float(sim.vehicle.getAngle(vid)) % 360.0
                            inputs = ObuInputs(
                                fix=dataclasses.replace(fix, heading_deg=heading),
                                maps=maps,
                                spats=(received_spat,),
                            )
                        # The vehicle ahead, as the car's own sensors see it.
                        found = sim.vehicle.getLeader(vid, _SENSOR_RANGE_M)
                        gap_m = lead_mps = None
                        if found and found[0]:
                            gap_m = max(0.0, float(found[1]))
                            lead_mps = max(0.0, float(sim.vehicle.getSpeed(found[0])))
                        obs = VehicleObservation(
                            vehicle_id=vid,
                            distance_m=d,
                            speed_mps=speed,
                            speed_limit_mps=limit_mps,
                            timing=here.timing if d <= cfg.range_m else None,
                            obu=inputs,
                            time_s=now,
                            leader_gap_m=gap_m,
                            leader_speed_mps=lead_mps,
                            leader_id=str(found[0]) if found and found[0] else None,
                        )
                        target = adv.advise(obs)
                if target is not None and target > limit_mps + SPEEDING_TOLERANCE_MPS:
                    track.advised_above_limit = True
                if target is not None:
                    track.last_advised_s = now
                _apply(sim, vid, track, target, speed, limit_mps, dt)
    finally:
        sim.close()
    trips = _read_tripinfo(tripinfo, main_ids)
    order = sorted(trips)
    other: dict[str, list[float]] = {}
    if cfg.other_fuel_models:
        drives = [tracks.get(vid, _Track()).drive for vid in order]
        for model in ("sumo", "no-cutoff"):
            other[model] = drive_fuel_g(drives, step_s=cfg.step_length_s, model=model)
    vehicles = []
    for k, vid in enumerate(order):
        trip = trips[vid]
        em = trip.find("emissions")
        if em is None:
            raise RuntimeError(f"{tripinfo}: {vid} has no emissions (device missing)")
        track = tracks.get(vid, _Track())
        vehicles.append(
            VehicleResult(
                vehicle_id=vid,
                fuel_g=float(em.get("fuel_abs", "nan")) / _MG_PER_G,
                co2_g=float(em.get("CO2_abs", "nan")) / _MG_PER_G,
                stops=int(trip.get("waitingCount", "0")),
                halts_counted=track.halts,
                travel_time_s=float(trip.get("duration", "nan")),
                delay_s=float(trip.get("timeLoss", "nan")),
                route_length_m=float(trip.get("routeLength", "nan")),
                red_light_violations=track.violations,
                max_speed_mps=track.max_speed_mps,
                above_limit=track.max_speed_mps > lane_limit_mps + SPEEDING_TOLERANCE_MPS,
                advised_steps=track.advised_steps,
                yellow_crossings=track.yellow_crossings,
                yellow_crossings_under_advice=track.yellow_under_advice,
                advised_above_limit=track.advised_above_limit,
                fuel_in_range_g=track.fuel_in_range_mg / _MG_PER_G,
                fuel_after_line_g=track.fuel_after_line_mg / _MG_PER_G,
                fuel_tally_g=track.fuel_mg / _MG_PER_G,
                fuel_sumo_model_g=other["sumo"][k] if other else None,
                fuel_no_cutoff_g=other["no-cutoff"][k] if other else None,
                red_light_violations_by_signal=tuple(
                    track.violations_at.get(st.site.number, 0) for st in sites
                ),
                yellow_crossings_by_signal=tuple(
                    track.yellow_at.get(st.site.number, 0) for st in sites
                ),
            )
        )
    result_vehicles = tuple(vehicles)
    metrics = summarize(
        result_vehicles,
        scenario=files.scenario.name,
        mode=mode.value if advisor is None else advisor.name,
        seed=files.seed,
        speed_limit_mps=lane_limit_mps,
        green_durations_s=tuple(d for st in sites for d in st.greens.durations_s()),
    )
    return RunResult(
        metrics=metrics,
        vehicles=result_vehicles,
        tripinfo_file=tripinfo,
        geometry=sites[0].geometry,
        geometries=tuple(st.geometry for st in sites),
        timing_samples=samples,
        uncertain_timing_samples=uncertain,
        timing_issues=tuple(sorted(issues.items())),
    )
