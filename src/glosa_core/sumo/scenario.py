"""Generated SUMO scenarios: signalized approaches in series, their exit road and seeded
demand.

What a scenario is: its layout, signal plans and seeded demand. Its files (plain XML:
nodes, edges and connections for ``netconvert``; the signal program, the vehicle type and
the routes for ``sumo``) are written by code into a directory the caller chooses, by
:mod:`glosa_core.sumo.scenario_files`. Nothing is downloaded or shipped.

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
import random
from dataclasses import dataclass
from typing import Final, final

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
    "SignalPlan",
    "SignalSite",
    "actuated_scenario",
    "corridor_scenario",
    "demand",
    "fixed_40_scenario",
    "fixed_time_scenario",
    "queue_scenario",
    "signal_sites",
    "slow_driver_scenario",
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
