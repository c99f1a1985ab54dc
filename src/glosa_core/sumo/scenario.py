"""Generated SUMO scenarios: signalized approaches in series, their exit road and seeded
demand.

Everything here is written by code into a directory the caller chooses, from plain XML
(nodes, edges and connections for ``netconvert``; the signal program, the vehicle type and
the routes for ``sumo``). Nothing is downloaded or shipped.

The layout, in metres of SUMO's plane (x east, y north; the intersection centre is the
origin, which is also the reference point of the MAP-like geometry)::

                      N (0, +cross_length_m)
                      |
    W (-approach_length_m, 0) ----> C (0, 0) ----> E (+exit_length_m, 0)
                      |
                      S (0, -cross_length_m)

The measured traffic drives W -> C -> E (the approach lane ``WC_0`` is the one the
advisors act on); the cross street N -> S only takes the signal's other half and, under an
actuated program, makes the approach's red end time uncertain.

A corridor (``Scenario.signals`` > 1) puts ``signals`` such intersections in series on
the main road, ``spacing_m`` apart, each with its own cross street and its own signal
program (the same plan, shifted by its offset)::

    W ----> C1 ----> C2 ----> C3 ----> E        (C1 at the origin, Ck at (k-1) * spacing)
            |        |        |
            N1/S1    N2/S2    N3/S3

Its names carry the signal's number (:func:`signal_sites`): signal ``C2``, approach edge
``C1C2``, cross street ``N2C2`` -> ``C2S2``, cross route ``cross2``, cross cars
``x2_0000``, ...; a single intersection keeps the names above.

Signal plans. A fixed-time plan shows the approach green ``green_s``, yellow ``yellow_s``
and red ``red_s``; the red holds an all-red clearance of ``ALL_RED_S`` at each end and the
cross street's green and yellow between them. An actuated plan gives each green a
``[min_green_s, max_green_s]`` range around ``green_s`` (SUMO's gap-based actuation, with
the induction loops SUMO places itself), so both the approach's green and red end times
move from cycle to cycle.

Demand. Arrivals on each road are a Poisson stream (exponential headways from a seeded
:class:`random.Random`, never closer than ``MIN_HEADWAY_S``); the same seed gives the same
vehicles in every mode.
"""

from __future__ import annotations

import enum
import math
import os
import random
import shutil
import subprocess
from dataclasses import dataclass
from pathlib import Path
from typing import Final, final
from xml.etree import ElementTree as ET

from glosa_core._check import check_int, check_positive, check_range
from glosa_core.errors import InvalidInputError

__all__ = [
    "ALL_RED_S",
    "APPROACH_EDGE",
    "APPROACH_LANE",
    "CROSS_ROUTE",
    "EMISSION_CLASS",
    "MAIN_ROUTE",
    "MIN_HEADWAY_S",
    "SCENARIOS",
    "TLS_ID",
    "Departure",
    "PlanKind",
    "Scenario",
    "ScenarioFiles",
    "SignalPlan",
    "SignalSite",
    "actuated_scenario",
    "corridor_scenario",
    "demand",
    "fixed_40_scenario",
    "fixed_time_scenario",
    "netconvert_binary",
    "program_xml",
    "queue_scenario",
    "signal_sites",
    "slow_driver_scenario",
    "sumo_binary",
    "write_scenario",
]

TLS_ID: Final = "C"
APPROACH_EDGE: Final = "WC"
APPROACH_LANE: Final = "WC_0"
EXIT_EDGE: Final = "CE"
CROSS_EDGE: Final = "NC"
MAIN_ROUTE: Final = "main"
CROSS_ROUTE: Final = "cross"
VTYPE_ID: Final = "car"
PROGRAM_ID: Final = "glosa"
ALL_RED_S: Final = 1.0  # all-red clearance at each end of the approach's red
MIN_HEADWAY_S: Final = 2.0  # shortest gap between two departures on one road
SPEED_LIMIT_50_KPH_MPS: Final = 50.0 / 3.6
# SUMO >= 1.23 defaults to HBEFA 4.2; named here so results do not change with SUMO's default.
EMISSION_CLASS: Final = "HBEFA4/PC_petrol_Euro-4"


@enum.unique
class PlanKind(enum.Enum):
    """How the signal decides when a phase ends."""

    FIXED = "static"  # SUMO tlLogic type
    ACTUATED = "actuated"


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class SignalPlan:
    """The approach's signal program (seconds).

    ``green_s``, ``yellow_s`` and ``red_s`` are the nominal durations the approach shows;
    the cross street gets ``red_s - 2 * ALL_RED_S - yellow_s`` of green. For
    :attr:`PlanKind.ACTUATED` each green (approach and cross street) may end anywhere in
    ``[min_green_s, max_green_s]``.

    >>> SignalPlan(kind=PlanKind.FIXED).cycle_s
    70.0
    """

    kind: PlanKind
    green_s: float = 30.0
    yellow_s: float = 4.0
    red_s: float = 36.0
    min_green_s: float = 10.0
    max_green_s: float = 50.0

    def __post_init__(self) -> None:
        if not isinstance(self.kind, PlanKind):
            raise InvalidInputError("kind", "a PlanKind", self.kind)
        check_positive("green_s", self.green_s)
        check_range("yellow_s", self.yellow_s, 1.0, 10.0)
        cross_green = self.red_s - 2.0 * ALL_RED_S - self.yellow_s
        if not (math.isfinite(cross_green) and cross_green > 0.0):
            raise InvalidInputError(
                "red_s",
                f"> {2.0 * ALL_RED_S + self.yellow_s} s (room for a cross green)",
                self.red_s,
            )
        check_positive("min_green_s", self.min_green_s)
        if not self.min_green_s <= self.green_s <= self.max_green_s:
            raise InvalidInputError(
                "green_s", "within [min_green_s, max_green_s]", (self.min_green_s, self.green_s)
            )

    @property
    def cycle_s(self) -> float:
        """Nominal cycle length, seconds."""
        return self.green_s + self.yellow_s + self.red_s

    @property
    def cross_green_s(self) -> float:
        """Nominal cross-street green, seconds."""
        return self.red_s - 2.0 * ALL_RED_S - self.yellow_s


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class Scenario:
    """One generated scenario: road lengths, speed limit, signal plan and demand.

    Defaults: a 1 km approach at 50 km/h, 120 cars at 360 per hour on it, 60 per hour on
    the cross street.

    >>> fixed_time_scenario().main_vehicles
    120
    """

    name: str
    plan: SignalPlan
    approach_length_m: float = 1000.0
    exit_length_m: float = 300.0
    cross_length_m: float = 300.0
    speed_limit_mps: float = SPEED_LIMIT_50_KPH_MPS
    main_vehicles: int = 120
    main_flow_vph: float = 360.0
    cross_vehicles: int = 20
    cross_flow_vph: float = 60.0
    slow_driver_every: int = 0
    """Every n-th approach car (ids ending ``n - 1``, ``2n - 1``, ...) cannot or will not
    drive faster than ``slow_driver_max_mps``, advised or not; 0: none."""
    slow_driver_max_mps: float = 8.0
    signals: int = 1
    """Signalized intersections in series on the main road: 1, the single approach; more,
    a corridor (:func:`signal_sites`), each with its own cross street."""
    spacing_m: float = 400.0
    """A corridor's distance between consecutive intersection centres, m."""
    offsets_s: tuple[float, ...] = ()
    """Per signal, when its cycle (the main road's green) starts: seconds after simulation
    time 0, modulo the cycle; empty: all 0."""
    first_depart_s: float = 0.0
    """Departure time of the first vehicle on each road, s (the perfect-information sweep
    places a single car in the cycle with it)."""

    def __post_init__(self) -> None:
        if not self.name.isidentifier():
            raise InvalidInputError("name", "an identifier (used in file names)", self.name)
        if not isinstance(self.plan, SignalPlan):
            raise InvalidInputError("plan", "a SignalPlan", self.plan)
        check_range("approach_length_m", self.approach_length_m, 100.0, 5000.0)
        check_range("exit_length_m", self.exit_length_m, 50.0, 5000.0)
        check_range("cross_length_m", self.cross_length_m, 50.0, 5000.0)
        check_range("speed_limit_mps", self.speed_limit_mps, 1.0, 40.0)
        check_int("main_vehicles", self.main_vehicles, 1, 100000)
        check_int("cross_vehicles", self.cross_vehicles, 0, 100000)
        check_range("main_flow_vph", self.main_flow_vph, 1.0, 3600.0 / MIN_HEADWAY_S)
        check_range("cross_flow_vph", self.cross_flow_vph, 1.0, 3600.0 / MIN_HEADWAY_S)
        check_int("slow_driver_every", self.slow_driver_every, 0, 100000)
        check_range("slow_driver_max_mps", self.slow_driver_max_mps, 1.0, 40.0)
        check_int("signals", self.signals, 1, 9)
        check_range("spacing_m", self.spacing_m, 100.0, 5000.0)
        if not isinstance(self.offsets_s, tuple) or len(self.offsets_s) not in (
            0,
            self.signals,
        ):
            raise InvalidInputError(
                "offsets_s", f"a tuple of 0 or {self.signals} offsets", self.offsets_s
            )
        for offset in self.offsets_s:
            check_range("offsets_s", offset, 0.0, self.plan.cycle_s, hi_open=True)
        check_range("first_depart_s", self.first_depart_s, 0.0, 86400.0)

    def offset_s(self, index: int) -> float:
        """When signal ``index`` (0-based) starts its cycle, s (:attr:`offsets_s`).

        >>> corridor_scenario().offset_s(2)
        40.0
        """
        i = check_int("index", index, 0, self.signals - 1)
        return self.offsets_s[i] if self.offsets_s else 0.0

    def is_slow_driver(self, vehicle_id: str) -> bool:
        """True for an approach car that does not drive above ``slow_driver_max_mps``.

        >>> s = Scenario(name="s", plan=SignalPlan(kind=PlanKind.FIXED), slow_driver_every=4)
        >>> [s.is_slow_driver(f"m{i:04d}") for i in range(4)]
        [False, False, False, True]
        """
        n = self.slow_driver_every
        if n == 0 or not vehicle_id.startswith("m") or not vehicle_id[1:].isdigit():
            return False
        return int(vehicle_id[1:]) % n == n - 1


def fixed_time_scenario(
    *, main_vehicles: int = 120, cross_vehicles: int = 20, name: str = "fixed"
) -> Scenario:
    """The fixed-time scenario: green 30 s, yellow 4 s, red 36 s.

    >>> fixed_time_scenario(main_vehicles=5).plan.kind
    <PlanKind.FIXED: 'static'>
    """
    return Scenario(
        name=name,
        plan=SignalPlan(kind=PlanKind.FIXED),
        main_vehicles=main_vehicles,
        cross_vehicles=cross_vehicles,
    )


def actuated_scenario(
    *, main_vehicles: int = 120, cross_vehicles: int = 40, name: str = "actuated"
) -> Scenario:
    """The actuated scenario: each green 10..50 s (nominal 30 s), yellow 4 s; the cross
    street carries 120 cars per hour so that its green, and with it the approach's red,
    varies.

    >>> actuated_scenario().plan.max_green_s
    50.0
    """
    return Scenario(
        name=name,
        plan=SignalPlan(kind=PlanKind.ACTUATED),
        main_vehicles=main_vehicles,
        cross_vehicles=cross_vehicles,
        cross_flow_vph=120.0,
    )


def fixed_40_scenario(
    *, main_vehicles: int = 120, cross_vehicles: int = 20, name: str = "fixed40"
) -> Scenario:
    """The second fixed-time plan: green 40 s, yellow 3 s, red 27 s (cycle 70 s).

    >>> fixed_40_scenario().plan.cross_green_s
    22.0
    """
    return Scenario(
        name=name,
        plan=SignalPlan(kind=PlanKind.FIXED, green_s=40.0, yellow_s=3.0, red_s=27.0),
        main_vehicles=main_vehicles,
        cross_vehicles=cross_vehicles,
    )


def queue_scenario(
    *, main_vehicles: int = 120, cross_vehicles: int = 20, name: str = "queue900"
) -> Scenario:
    """The fixed-time plan 30/4/36 at 900 cars per hour on the approach: above the
    green's capacity (30/70 x 1,800 = 771 per hour), so queues form and grow.

    >>> queue_scenario().main_flow_vph
    900.0
    """
    return Scenario(
        name=name,
        plan=SignalPlan(kind=PlanKind.FIXED),
        main_vehicles=main_vehicles,
        cross_vehicles=cross_vehicles,
        main_flow_vph=900.0,
    )


def slow_driver_scenario(
    *, main_vehicles: int = 120, cross_vehicles: int = 20, name: str = "slow"
) -> Scenario:
    """The fixed-time plan 30/4/36 where every fourth approach driver does not drive
    above 8 m/s (29 km/h), whatever the advice: the follow check's case.

    >>> slow_driver_scenario().slow_driver_every
    4
    """
    return Scenario(
        name=name,
        plan=SignalPlan(kind=PlanKind.FIXED),
        main_vehicles=main_vehicles,
        cross_vehicles=cross_vehicles,
        slow_driver_every=4,
    )


CORRIDOR_OFFSETS_S: Final = (0.0, 20.0, 40.0)
"""The corridor's offsets: each green starts 20 s after the one before, a green wave for
400 m / 20 s = 20 m/s (72 km/h) on a 50 km/h road, so the tail of a platoon that drives
the limit meets the next red (``docs/sumo.md``)."""


def corridor_scenario(
    *, main_vehicles: int = 120, cross_vehicles: int = 20, name: str = "corridor"
) -> Scenario:
    """Three signalized intersections 400 m apart, each on the 30/4/36 plan, offsets
    0 / 20 / 40 s (:data:`CORRIDOR_OFFSETS_S`); the main road's demand as ``fixed``, each
    cross street ``cross_vehicles`` cars at 60 per hour.

    >>> s = corridor_scenario()
    >>> (s.signals, s.spacing_m, s.offsets_s, s.plan.cycle_s)
    (3, 400.0, (0.0, 20.0, 40.0), 70.0)
    """
    return Scenario(
        name=name,
        plan=SignalPlan(kind=PlanKind.FIXED),
        main_vehicles=main_vehicles,
        cross_vehicles=cross_vehicles,
        signals=3,
        spacing_m=400.0,
        offsets_s=CORRIDOR_OFFSETS_S,
    )


SCENARIOS: Final = {
    "fixed": fixed_time_scenario,
    "fixed40": fixed_40_scenario,
    "actuated": actuated_scenario,
    "queue900": queue_scenario,
    "slow": slow_driver_scenario,
    "corridor": corridor_scenario,
}
"""The evaluation's scenarios by name (``docs/sumo.md``)."""


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class SignalSite:
    """One signalized intersection of a scenario: its SUMO names and where it is.

    ``number`` counts from 1 along the main road and is also the MAP's and the SPaT's
    intersection id; ``centre_x_m`` is the centre's x in SUMO's plane (y = 0);
    ``offset_s`` when its cycle starts (:meth:`Scenario.offset_s`).
    """

    number: int
    tls_id: str
    approach_edge: str
    exit_edge: str
    cross_in_edge: str
    cross_out_edge: str
    north_node: str
    south_node: str
    cross_route: str
    cross_prefix: str
    centre_x_m: float
    offset_s: float

    @property
    def approach_lane(self) -> str:
        """The main road's ingress lane (the one the advisors act on)."""
        return f"{self.approach_edge}_0"

    @property
    def exit_lane(self) -> str:
        """The main road's egress lane (the next signal's approach in a corridor)."""
        return f"{self.exit_edge}_0"

    @property
    def cross_in_lane(self) -> str:
        """The cross street's ingress lane."""
        return f"{self.cross_in_edge}_0"

    @property
    def cross_out_lane(self) -> str:
        """The cross street's egress lane."""
        return f"{self.cross_out_edge}_0"


def signal_sites(scenario: Scenario) -> tuple[SignalSite, ...]:
    """The scenario's signalized intersections along the main road, first one first.

    >>> [s.approach_lane for s in signal_sites(corridor_scenario())]
    ['WC1_0', 'C1C2_0', 'C2C3_0']
    >>> signal_sites(fixed_time_scenario())[0].tls_id
    'C'
    """
    if scenario.signals == 1:
        return (
            SignalSite(
                number=1,
                tls_id=TLS_ID,
                approach_edge=APPROACH_EDGE,
                exit_edge=EXIT_EDGE,
                cross_in_edge=CROSS_EDGE,
                cross_out_edge="CS",
                north_node="N",
                south_node="S",
                cross_route=CROSS_ROUTE,
                cross_prefix="x",
                centre_x_m=0.0,
                offset_s=scenario.offset_s(0),
            ),
        )
    n = scenario.signals
    out: list[SignalSite] = []
    for k in range(1, n + 1):
        centre = f"C{k}"
        before = "W" if k == 1 else f"C{k - 1}"
        after = "E" if k == n else f"C{k + 1}"
        out.append(
            SignalSite(
                number=k,
                tls_id=centre,
                approach_edge=before + centre,
                exit_edge=centre + after,
                cross_in_edge=f"N{k}{centre}",
                cross_out_edge=f"{centre}S{k}",
                north_node=f"N{k}",
                south_node=f"S{k}",
                cross_route=f"{CROSS_ROUTE}{k}",
                cross_prefix=f"x{k}_",
                centre_x_m=(k - 1) * scenario.spacing_m,
                offset_s=scenario.offset_s(k - 1),
            )
        )
    return tuple(out)


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class Departure:
    """One vehicle of the demand: its id, route and departure time (s)."""

    vehicle_id: str
    route: str
    depart_s: float


def _arrivals(
    rng: random.Random, count: int, flow_vph: float, prefix: str, route: str, start_s: float
) -> list[Departure]:
    out: list[Departure] = []
    t = start_s
    mean_gap_s = 3600.0 / flow_vph
    for i in range(count):
        if i > 0:
            t += max(MIN_HEADWAY_S, rng.expovariate(1.0 / mean_gap_s))
        out.append(Departure(vehicle_id=f"{prefix}{i:04d}", route=route, depart_s=round(t, 1)))
    return out


def demand(scenario: Scenario, seed: int) -> tuple[Departure, ...]:
    """Seeded departures on both roads, sorted by time (SUMO needs them sorted).

    Approach vehicles are named ``m0000``, ``m0001``, ...; cross-street ones ``x0000``, ...

    Parameters
    ----------
    scenario : Scenario
        Counts and flows.
    seed : int
        Seed of the random stream, 0..2**31-1; the same seed gives the same demand.

    Returns
    -------
    tuple of Departure

    Examples
    --------
    >>> d = demand(fixed_time_scenario(main_vehicles=3, cross_vehicles=0), 1)
    >>> [x.vehicle_id for x in d]
    ['m0000', 'm0001', 'm0002']
    >>> d == demand(fixed_time_scenario(main_vehicles=3, cross_vehicles=0), 1)
    True
    """
    s = check_int("seed", seed, 0, 2**31 - 1)
    main = _arrivals(
        random.Random(s),
        scenario.main_vehicles,
        scenario.main_flow_vph,
        "m",
        MAIN_ROUTE,
        scenario.first_depart_s,
    )
    # A separate stream for each cross street: changing its count leaves the approach alone.
    cross: list[Departure] = []
    for site in signal_sites(scenario):
        cross += _arrivals(
            random.Random(s + 7919 * site.number),
            scenario.cross_vehicles,
            scenario.cross_flow_vph,
            site.cross_prefix,
            site.cross_route,
            scenario.first_depart_s,
        )
    return tuple(sorted(main + cross, key=lambda d: (d.depart_s, d.vehicle_id)))


def _pretty(root: ET.Element) -> str:
    ET.indent(root)
    return ET.tostring(root, encoding="unicode") + "\n"


def _network_xml(scenario: Scenario) -> tuple[str, str, str]:
    v = f"{scenario.speed_limit_mps:.4f}"
    sites = signal_sites(scenario)
    nodes = ET.Element("nodes")
    points = [
        ("W", -scenario.approach_length_m, 0.0),
        ("E", sites[-1].centre_x_m + scenario.exit_length_m, 0.0),
    ]
    for site in sites:
        points.append((site.north_node, site.centre_x_m, scenario.cross_length_m))
        points.append((site.south_node, site.centre_x_m, -scenario.cross_length_m))
    for node_id, x, y in points:
        ET.SubElement(nodes, "node", id=node_id, x=f"{x:.2f}", y=f"{y:.2f}")
    for site in sites:
        ET.SubElement(
            nodes,
            "node",
            id=site.tls_id,
            x=f"{site.centre_x_m:.2f}",
            y="0.00",
            type="traffic_light",
            tl=site.tls_id,
        )
    edges = ET.Element("edges")
    before = ["W", *(site.tls_id for site in sites)]
    links = [(site.approach_edge, before[i], site.tls_id) for i, site in enumerate(sites)]
    links.append((sites[-1].exit_edge, sites[-1].tls_id, "E"))
    for site in sites:
        links.append((site.cross_in_edge, site.north_node, site.tls_id))
        links.append((site.cross_out_edge, site.tls_id, site.south_node))
    for edge_id, a, b in links:
        ET.SubElement(
            edges, "edge", id=edge_id, attrib={"from": a, "to": b, "numLanes": "1", "speed": v}
        )
    cons = ET.Element("connections")
    pairs = [(site.approach_edge, site.exit_edge) for site in sites]
    pairs += [(site.cross_in_edge, site.cross_out_edge) for site in sites]
    for a, b in pairs:
        ET.SubElement(
            cons, "connection", attrib={"from": a, "to": b, "fromLane": "0", "toLane": "0"}
        )
    return _pretty(nodes), _pretty(edges), _pretty(cons)


def program_xml(
    plan: SignalPlan,
    approach_index: int,
    cross_index: int,
    *,
    tls_id: str = TLS_ID,
    start_s: float = 0.0,
) -> str:
    """The tlLogic (an additional file) for the plan, given the two link indices.

    Parameters
    ----------
    plan : SignalPlan
    approach_index, cross_index : int
        The TLS link indices of the approach and of the cross street (0 and 1 in some order;
        ``netconvert`` assigns them).
    tls_id : str, optional
        The traffic light's id (default the single intersection's, ``C``).
    start_s : float, optional
        When the cycle (the approach's green) starts, s after simulation time 0, in
        ``[0, cycle)``: a corridor's offset (:meth:`Scenario.offset_s`).

    Returns
    -------
    str
        An ``<additional>`` document with one ``<tlLogic>`` whose programID is ``glosa``.

    Examples
    --------
    >>> xml = program_xml(SignalPlan(kind=PlanKind.FIXED), 1, 0)
    >>> '<phase duration="30.0" state="rG" />' in xml
    True
    """
    root = ET.Element("additional")
    _add_program(root, plan, approach_index, cross_index, tls_id, start_s)
    return _pretty(root)


def _add_program(
    root: ET.Element,
    plan: SignalPlan,
    approach_index: int,
    cross_index: int,
    tls_id: str,
    start_s: float,
) -> None:
    if {approach_index, cross_index} != {0, 1}:
        raise InvalidInputError(
            "approach_index/cross_index", "0 and 1", (approach_index, cross_index)
        )
    start = check_range("start_s", start_s, 0.0, plan.cycle_s, hi_open=True)

    def state(approach: str, cross: str) -> str:
        chars = ["", ""]
        chars[approach_index] = approach
        chars[cross_index] = cross
        return "".join(chars)

    actuated = plan.kind is PlanKind.ACTUATED
    # SUMO's offset: at time t the program is at (t - offset) modulo the cycle, so the
    # cycle starts at t = offset (checked in the tests).
    logic = ET.SubElement(
        root, "tlLogic", id=tls_id, type=plan.kind.value, programID=PROGRAM_ID, offset=f"{start:g}"
    )
    rows: list[tuple[float, str, bool]] = [
        (plan.green_s, state("G", "r"), actuated),
        (plan.yellow_s, state("y", "r"), False),
        (ALL_RED_S, state("r", "r"), False),
        (plan.cross_green_s, state("r", "G"), actuated),
        (plan.yellow_s, state("r", "y"), False),
        (ALL_RED_S, state("r", "r"), False),
    ]
    for duration_s, st, variable in rows:
        attrib = {"duration": f"{duration_s:.1f}", "state": st}
        if variable:
            attrib["minDur"] = f"{plan.min_green_s:.1f}"
            attrib["maxDur"] = f"{plan.max_green_s:.1f}"
        ET.SubElement(logic, "phase", attrib=attrib)


def _routes_xml(scenario: Scenario, departures: tuple[Departure, ...]) -> str:
    root = ET.Element("routes")
    # speedFactor/speedDev are SUMO's defaults (drivers differ, some exceed the limit),
    # written out so that a change of SUMO default does not change the scenario.
    ET.SubElement(
        root,
        "vType",
        id=VTYPE_ID,
        emissionClass=EMISSION_CLASS,
        speedFactor="1.0",
        speedDev="0.1",
        accel="2.6",
        decel="4.5",
        sigma="0.5",
    )
    sites = signal_sites(scenario)
    main = " ".join([*(site.approach_edge for site in sites), sites[-1].exit_edge])
    ET.SubElement(root, "route", id=MAIN_ROUTE, edges=main)
    for site in sites:
        ET.SubElement(
            root, "route", id=site.cross_route, edges=f"{site.cross_in_edge} {site.cross_out_edge}"
        )
    for d in departures:
        ET.SubElement(
            root,
            "vehicle",
            id=d.vehicle_id,
            type=VTYPE_ID,
            route=d.route,
            depart=f"{d.depart_s:.1f}",
            departSpeed="speedLimit",
            departLane="best",
        )
    return _pretty(root)


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class ScenarioFiles:
    """Paths of a written scenario, and the demand it holds."""

    scenario: Scenario
    seed: int
    directory: Path
    net_file: Path
    routes_file: Path
    program_file: Path
    departures: tuple[Departure, ...]

    @property
    def main_vehicle_ids(self) -> frozenset[str]:
        """The ids of the vehicles on the approach (the measured ones)."""
        return frozenset(d.vehicle_id for d in self.departures if d.route == MAIN_ROUTE)

    @property
    def sites(self) -> tuple[SignalSite, ...]:
        """The signalized intersections along the main road (:func:`signal_sites`)."""
        return signal_sites(self.scenario)


def netconvert_binary() -> str:
    """Path of SUMO's ``netconvert`` (see :func:`sumo_binary`)."""
    return sumo_binary("netconvert")


def sumo_binary(name: str) -> str:
    """Path of one of SUMO's programs (``netconvert``, ``emissionsDrivingCycle``, ...):
    ``$SUMO_HOME/bin``, then the ``eclipse-sumo`` package, then ``PATH``. Raises
    :class:`FileNotFoundError` when none has it."""
    candidates: list[str] = []
    home = os.environ.get("SUMO_HOME")
    if home:
        candidates.append(os.path.join(home, "bin", name))
    try:
        import sumo  # the eclipse-sumo wheel

        candidates.append(os.path.join(str(sumo.SUMO_HOME), "bin", name))
    except ImportError:
        pass
    found = shutil.which(name)
    if found:
        candidates.append(found)
    for path in candidates:
        if os.path.isfile(path) and os.access(path, os.X_OK):
            return path
    raise FileNotFoundError(f"{name} not found: install the 'sumo' extra (eclipse-sumo)")


def _link_indices(net_file: Path, site: SignalSite) -> tuple[int, int]:
    approach = cross = -1
    for con in ET.parse(net_file).getroot().iter("connection"):
        if con.get("tl") != site.tls_id:
            continue
        index = int(con.get("linkIndex", "-1"))
        if con.get("from") == site.approach_edge:
            approach = index
        elif con.get("from") == site.cross_in_edge:
            cross = index
    if approach < 0 or cross < 0:
        raise RuntimeError(f"{net_file}: netconvert did not signalize both links of {site.tls_id}")
    return approach, cross


def write_scenario(scenario: Scenario, seed: int, directory: Path) -> ScenarioFiles:
    """Write the scenario's files into ``directory`` and build the network.

    Runs ``netconvert`` (see :func:`netconvert_binary`) on generated nodes, edges and
    connections (coordinates kept as given: ``--offset.disable-normalization``), then writes
    the signal program for the link indices it assigned, and the routes.

    Parameters
    ----------
    scenario : Scenario
    seed : int
        Demand seed (see :func:`demand`).
    directory : pathlib.Path
        An existing, writable directory.

    Returns
    -------
    ScenarioFiles
    """
    departures = demand(scenario, seed)
    stem = directory / scenario.name
    nod, edg, con = _network_xml(scenario)
    files = {".nod.xml": nod, ".edg.xml": edg, ".con.xml": con}
    for suffix, text in files.items():
        Path(f"{stem}{suffix}").write_text(text, encoding="utf-8")
    net_file = Path(f"{stem}.net.xml")
    subprocess.run(
        [
            netconvert_binary(),
            "--node-files", f"{stem}.nod.xml",
            "--edge-files", f"{stem}.edg.xml",
            "--connection-files", f"{stem}.con.xml",
            "--offset.disable-normalization", "true",
            "--no-turnarounds", "true",
            "--no-warnings", "true",
            "--xml-validation", "never",
            "--output-file", str(net_file),
        ],
        check=True,
        capture_output=True,
        text=True,
    )  # fmt: skip
    programs = ET.Element("additional")
    for site in signal_sites(scenario):
        approach, cross = _link_indices(net_file, site)
        _add_program(programs, scenario.plan, approach, cross, site.tls_id, site.offset_s)
    program_file = Path(f"{stem}.tll.xml")
    program_file.write_text(_pretty(programs), encoding="utf-8")
    routes_file = Path(f"{stem}.rou.xml")
    routes_file.write_text(_routes_xml(scenario, departures), encoding="utf-8")
    return ScenarioFiles(
        scenario=scenario,
        seed=seed,
        directory=directory,
        net_file=net_file,
        routes_file=routes_file,
        program_file=program_file,
        departures=departures,
    )
