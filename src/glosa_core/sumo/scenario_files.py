"""The files of a generated SUMO scenario: the network (``netconvert`` from plain XML
nodes, edges and connections), the signal programs, the vehicle type and the routes, and
where SUMO's binaries are.

:func:`write_scenario` writes them for one :class:`~glosa_core.sumo.scenario.Scenario` and
seed into a directory the caller chooses; nothing is downloaded or shipped. The layout and
the plans they encode are described in :mod:`glosa_core.sumo.scenario`.
"""

from __future__ import annotations

import os
import shutil
import subprocess
from dataclasses import dataclass
from pathlib import Path
from typing import final
from xml.etree import ElementTree as ET

from glosa_core._check import check_range
from glosa_core.errors import InvalidInputError
from glosa_core.sumo.scenario import (
    ALL_RED_S,
    EMISSION_CLASS,
    MAIN_ROUTE,
    PROGRAM_ID,
    TLS_ID,
    VTYPE_ID,
    Departure,
    PlanKind,
    Scenario,
    SignalPlan,
    SignalSite,
    demand,
    signal_sites,
)

__all__ = ["ScenarioFiles", "netconvert_binary", "program_xml", "sumo_binary", "write_scenario"]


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
