"""The corridor of three signals in the SUMO loop (issue 16): the network, one MAP and one
SPaT per stop line, advice for each intersection in turn, crossings counted at every line.

The expected signal colours come from the plan itself (30 s green, 4 s yellow, 36 s red,
each signal's cycle starting at its offset), not from the loop; the pure tests run
everywhere, the simulation ones need the ``sumo`` extra and are small (a few cars).
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from dataclasses import dataclass, field
from xml.etree import ElementTree as ET

import pytest

from glosa_core.errors import InvalidInputError
from glosa_core.signal import SignalColor
from glosa_core.sumo.advisors import (
    Advisor,
    GlosaCoreAdvisor,
    SpeedLimitAdvisor,
    VehicleObservation,
)
from glosa_core.sumo.scenario import (
    APPROACH_LANE,
    CORRIDOR_OFFSETS_S,
    MAIN_ROUTE,
    TLS_ID,
    PlanKind,
    Scenario,
    SignalPlan,
    corridor_scenario,
    demand,
    fixed_time_scenario,
    signal_sites,
)
from glosa_core.sumo.scenario_files import ScenarioFiles, program_xml, write_scenario
from glosa_core.sumo.spat_adapter import SignalTiming
from tests._sumo import HAVE_SUMO, needs_sumo

if HAVE_SUMO:
    import libsumo


GREEN_S, YELLOW_S, CYCLE_S = 30.0, 4.0, 70.0  # the corridor's plan, as documented
EDGE_TOL_S = 0.6  # a step (0.5 s) and TimeMark rounding around a colour change
JUMP_M = 100.0  # a distance that grows by more than this: the next intersection's lane


def _plan_color(t_s: float, offset_s: float) -> tuple[SignalColor, float, float]:
    """The main road's colour at ``t_s`` under the plan, the time to its end, and how far
    ``t_s`` is from the nearest change (s)."""
    p = (t_s - offset_s) % CYCLE_S
    if p < GREEN_S:
        color, end = SignalColor.GREEN, GREEN_S
    elif p < GREEN_S + YELLOW_S:
        color, end = SignalColor.YELLOW, GREEN_S + YELLOW_S
    else:
        color, end = SignalColor.RED, CYCLE_S
    edge = min(p - b for b in (0.0, GREEN_S, GREEN_S + YELLOW_S) if b <= p)
    return color, end - p, min(edge, end - p)


# --- the scenario (pure) ---------------------------------------------------------------


def test_corridor_sites_chain_along_the_main_road() -> None:
    scenario = corridor_scenario()
    sites = signal_sites(scenario)
    assert [s.number for s in sites] == [1, 2, 3]
    assert len({s.tls_id for s in sites}) == 3
    assert [s.centre_x_m for s in sites] == [0.0, 400.0, 800.0]
    assert [s.offset_s for s in sites] == list(CORRIDOR_OFFSETS_S) == [0.0, 20.0, 40.0]
    for before, after in itertools.pairwise(sites):
        assert before.exit_edge == after.approach_edge  # one road, signal after signal
    assert len({s.cross_route for s in sites}) == len({s.cross_in_edge for s in sites}) == 3
    # a single intersection keeps the names the loop always had
    (single,) = signal_sites(fixed_time_scenario())
    assert (single.tls_id, single.approach_lane, single.number) == (TLS_ID, APPROACH_LANE, 1)


def test_corridor_demand_is_the_fixed_main_stream_plus_one_cross_stream_per_signal() -> None:
    # The main road's demand is that of ``fixed`` (same seed, same flow): only the cross
    # streets are added, one per signal, with distinct vehicle ids.
    corridor = demand(corridor_scenario(main_vehicles=20, cross_vehicles=5), 4)
    fixed = demand(fixed_time_scenario(main_vehicles=20, cross_vehicles=5), 4)
    assert [d for d in corridor if d.route == MAIN_ROUTE] == [
        d for d in fixed if d.route == MAIN_ROUTE
    ]
    cross = [d for d in corridor if d.route != MAIN_ROUTE]
    assert {d.route for d in cross} == {s.cross_route for s in signal_sites(corridor_scenario())}
    assert all(sum(d.route == r for d in cross) == 5 for r in {d.route for d in cross})
    assert len({d.vehicle_id for d in corridor}) == len(corridor) == 35
    assert [d.depart_s for d in corridor] == sorted(d.depart_s for d in corridor)


@pytest.mark.parametrize(
    "offsets", [(0.0, 20.0), (0.0, 20.0, 70.0), (0.0, -1.0, 5.0), (0.0, math.nan, 1.0)]
)
def test_scenario_refuses_offsets_it_cannot_use(offsets: tuple[float, ...]) -> None:
    with pytest.raises(InvalidInputError, match="offsets_s"):
        dataclasses.replace(corridor_scenario(), offsets_s=offsets)


def test_program_offset_is_when_the_cycle_starts() -> None:
    plan = SignalPlan(kind=PlanKind.FIXED)
    logic = ET.fromstring(program_xml(plan, 0, 1, tls_id="C2", start_s=20.0)).find("tlLogic")
    assert logic is not None
    assert (logic.get("id"), logic.get("offset")) == ("C2", "20")
    with pytest.raises(InvalidInputError, match="start_s"):
        program_xml(plan, 0, 1, start_s=plan.cycle_s)


# --- in the loop (needs the sumo extra) ------------------------------------------------


@dataclass
class _Recorder:
    """Wraps an advisor; records every observation and target, and each fresh approach."""

    inner: Advisor
    name: str = "recorder"
    seen: list[tuple[VehicleObservation, float | None]] = field(default_factory=list)
    fresh: dict[str, int] = field(default_factory=dict)

    def advise(self, observation: VehicleObservation) -> float | None:
        out = self.inner.advise(observation)
        self.seen.append((observation, out))
        return out

    def new_approach(self, vehicle_id: str) -> None:
        self.fresh[vehicle_id] = self.fresh.get(vehicle_id, 0) + 1
        start_afresh = getattr(self.inner, "new_approach", None)
        if callable(start_afresh):
            start_afresh(vehicle_id)


def _segments(rec: _Recorder) -> dict[str, list[list[tuple[VehicleObservation, float | None]]]]:
    # Per car, its observations split where the distance to the line jumps up (the car is
    # on the next intersection's approach).
    out: dict[str, list[list[tuple[VehicleObservation, float | None]]]] = {}
    for obs, target in rec.seen:
        runs = out.setdefault(obs.vehicle_id, [])
        if not runs or obs.distance_m > runs[-1][-1][0].distance_m + JUMP_M:
            runs.append([])
        runs[-1].append((obs, target))
    return out


@pytest.fixture(scope="module")
def corridor_files(tmp_path_factory: pytest.TempPathFactory) -> ScenarioFiles:
    return write_scenario(
        corridor_scenario(main_vehicles=10, cross_vehicles=3), 2, tmp_path_factory.mktemp("c")
    )


@needs_sumo
def test_corridor_network_builds_and_each_signal_runs_its_offset(
    corridor_files: ScenarioFiles,
) -> None:
    net = ET.parse(corridor_files.net_file).getroot()
    lights = {j.get("id") for j in net.iter("junction") if j.get("type") == "traffic_light"}
    assert lights == {"C1", "C2", "C3"}
    route = next(
        r for r in ET.parse(corridor_files.routes_file).getroot().iter("route")
        if r.get("id") == MAIN_ROUTE
    )  # fmt: skip
    assert route.get("edges") == "WC1 C1C2 C2C3 C3E"
    sites = corridor_files.sites
    libsumo.start(
        [
            "sumo", "-n", str(corridor_files.net_file), "-r", str(corridor_files.routes_file),
            "-a", str(corridor_files.program_file), "--step-length", "0.5",
            "--no-step-log", "true", "--no-warnings", "true",
        ]
    )  # fmt: skip
    try:
        index = {}
        for s in sites:
            libsumo.trafficlight.setProgram(s.tls_id, "glosa")
            links = libsumo.trafficlight.getControlledLinks(s.tls_id)
            index[s.tls_id] = next(i for i, x in enumerate(links) if x[0][0] == s.approach_lane)
        checked = 0
        for _ in range(300):
            libsumo.simulationStep()
            t = float(libsumo.simulation.getTime())
            for s in sites:
                color, _, edge = _plan_color(t, s.offset_s)
                if edge < EDGE_TOL_S:
                    continue
                state = libsumo.trafficlight.getRedYellowGreenState(s.tls_id)[index[s.tls_id]]
                assert {"G": SignalColor.GREEN, "y": SignalColor.YELLOW, "r": SignalColor.RED}[
                    state
                ] is color, (s.tls_id, t)
                checked += 1
        assert checked > 700
    finally:
        libsumo.close()


@needs_sumo
def test_each_stop_line_gets_its_own_map_and_spat(corridor_files: ScenarioFiles) -> None:
    from glosa_core.edition import J2735Edition
    from glosa_core.sumo.geometry import distance_to_stop_line_m
    from glosa_core.sumo.sites import plane_frame, roadside_spat, start_site, vehicle_timing
    from glosa_core.timing import TimingMemory

    ed = J2735Edition.J2735_2016
    libsumo.start(
        [
            "sumo", "-n", str(corridor_files.net_file), "-r", str(corridor_files.routes_file),
            "-a", str(corridor_files.program_file), "--step-length", "0.5",
            "--no-step-log", "true", "--no-warnings", "true",
        ]
    )  # fmt: skip
    try:
        limit = float(libsumo.lane.getMaxSpeed(corridor_files.sites[0].approach_lane))
        states = [start_site(libsumo, s, limit) for s in corridor_files.sites]
        assert [st.geometry.id.id for st in states] == [1, 2, 3]
        frame = plane_frame()
        for st in states:
            # each MAP is local to its intersection: its reference point is the centre
            # and its approach's stop line (node 0) a few metres from it
            ref = frame.to_enu(st.geometry.ref_point.lat_deg, st.geometry.ref_point.lon_deg)
            assert ref.east_m == pytest.approx(st.site.centre_x_m, abs=0.02)
            assert ref.north_m == pytest.approx(0.0, abs=0.02)
            x0, y0 = st.points_m[0]
            assert math.hypot(x0, y0) < 10.0
        memories: list[TimingMemory | None] = [None, None, None]
        on_lane = [0, 0, 0]
        spat_checked = 0
        for _ in range(500):
            libsumo.simulationStep()
            t = float(libsumo.simulation.getTime())
            for k, st in enumerate(states):
                st.observe(libsumo, t)
                # the distance from this intersection's MAP is SUMO's own, on its lane
                for vid in libsumo.lane.getLastStepVehicleIDs(st.site.approach_lane):
                    x, y = libsumo.vehicle.getPosition(vid)
                    ox, oy = st.origin_m
                    d = distance_to_stop_line_m(st.points_m, float(x) - ox, float(y) - oy)
                    assert d is not None
                    assert d == pytest.approx(
                        st.approach_length_m - float(libsumo.vehicle.getLanePosition(vid)),
                        abs=0.05,
                    )
                    on_lane[k] += 1
                spat = roadside_spat(
                    libsumo, st, t, start_unix_s=1780300500.0, edition=ed, actuated=False
                )
                assert spat.id.id == st.site.number
                timing, memories[k], _ = vehicle_timing(spat, 1780300500.0 + t, ed, memories[k])
                assert timing is not None
                color, to_end, edge = _plan_color(t, st.site.offset_s)
                if edge >= EDGE_TOL_S:
                    assert timing.current.color is color, (st.site.tls_id, t)
                    assert timing.current.end_min_s == pytest.approx(to_end, abs=EDGE_TOL_S)
                    spat_checked += 1
        assert min(on_lane) > 20  # cars measured on every approach
        assert spat_checked > 1200
    finally:
        libsumo.close()


@needs_sumo
def test_an_advised_car_is_advised_for_each_intersection_in_turn(
    corridor_files: ScenarioFiles,
) -> None:
    from glosa_core.sumo.run import Mode, run_mode

    rec = _Recorder(GlosaCoreAdvisor())
    result = run_mode(corridor_files, Mode.GLOSA_CORE, advisor=rec)
    segments = _segments(rec)
    assert set(segments) == {v.vehicle_id for v in result.vehicles}
    checked = 0
    for vid, runs in segments.items():
        assert len(runs) == 3, vid  # one approach after the other
        assert rec.fresh.get(vid) == 2  # a fresh memory on the 2nd and the 3rd approach
        for k, run in enumerate(runs):
            # advised on every approach, for that intersection's signal
            assert any(target is not None for _, target in run), (vid, k)
            offset = CORRIDOR_OFFSETS_S[k]
            for obs, _ in run:
                timing: SignalTiming | None = obs.timing
                if timing is None:
                    continue
                assert obs.time_s is not None
                color, to_end, edge = _plan_color(obs.time_s, offset)
                if edge >= EDGE_TOL_S:
                    assert timing.current.color is color, (vid, k, obs.time_s)
                    assert timing.current.end_min_s == pytest.approx(to_end, abs=EDGE_TOL_S)
                    checked += 1
    assert checked > 1000
    assert len(result.geometries) == 3
    m = result.metrics
    assert m.red_light_violations == 0
    assert m.advised_yellow_crossings == 0
    assert m.cars_above_limit == 0
    assert m.cars_advised_above_limit == 0
    assert result.timing_issues == ()


@needs_sumo
def test_violations_and_yellow_crossings_are_counted_at_every_stop_line(
    corridor_files: ScenarioFiles,
) -> None:
    # Cars told the limit that ignore red lights: each crossing's colour is known from
    # the plan at the step after the car was last seen on that approach.
    from glosa_core.sumo.run import Mode, RunConfig, run_mode

    rec = _Recorder(SpeedLimitAdvisor())
    cfg = RunConfig(ignore_red_light=True)
    result = run_mode(corridor_files, Mode.SPEED_LIMIT, cfg, advisor=rec)
    sure = {SignalColor.RED: [0, 0, 0], SignalColor.YELLOW: [0, 0, 0]}
    maybe = {SignalColor.RED: [0, 0, 0], SignalColor.YELLOW: [0, 0, 0]}
    for runs in _segments(rec).values():
        assert len(runs) == 3
        for k, run in enumerate(runs):
            last = run[-1][0].time_s
            assert last is not None
            color, _, edge = _plan_color(last + cfg.step_length_s, CORRIDOR_OFFSETS_S[k])
            if color in sure and edge >= EDGE_TOL_S:
                sure[color][k] += 1
            if edge < EDGE_TOL_S:  # next to a change: either colour may count
                for c in sure:
                    maybe[c][k] += 1
            elif color in maybe:
                maybe[color][k] += 1
    reds = result.metrics.red_light_violations_by_signal
    yellows = result.metrics.yellow_crossings_by_signal
    assert len(reds) == len(yellows) == 3
    for k in range(3):
        assert sure[SignalColor.RED][k] <= reds[k] <= maybe[SignalColor.RED][k], k
        assert sure[SignalColor.YELLOW][k] <= yellows[k] <= maybe[SignalColor.YELLOW][k], k
        assert reds[k] > 0  # the count counts at every line, not only the first
    assert sum(reds) == result.metrics.red_light_violations
    assert sum(yellows) == result.metrics.yellow_crossings
    assert sum(v.red_light_violations for v in result.vehicles) == sum(reds)


def test_summary_sums_the_counts_per_signal() -> None:
    from glosa_core.sumo.metrics import VehicleResult, summarize

    v = VehicleResult(
        vehicle_id="m0", fuel_g=80.0, co2_g=250.0, stops=0, halts_counted=0,
        travel_time_s=100.0, delay_s=20.0, route_length_m=1250.0, red_light_violations=2,
        max_speed_mps=13.8, above_limit=False, advised_steps=0, yellow_crossings=1,
        red_light_violations_by_signal=(1, 0, 1), yellow_crossings_by_signal=(0, 1, 0),
    )  # fmt: skip
    m = summarize((v, v), scenario="corridor", mode="none", seed=1, speed_limit_mps=12.5)
    assert m.red_light_violations_by_signal == (2, 0, 2)
    assert m.yellow_crossings_by_signal == (0, 2, 0)
    assert m.red_light_violations == sum(m.red_light_violations_by_signal)


def test_corridor_is_in_the_evaluation_by_default() -> None:
    from glosa_core.sumo.cli import _scenarios

    names = [s.name for s in _scenarios(["all"], 10)]
    assert names[-1] == "corridor"
    assert isinstance(_scenarios(["corridor"], 10)[0], Scenario)
    assert _scenarios(["corridor"], 10)[0].signals == 3
