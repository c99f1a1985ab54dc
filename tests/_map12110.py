"""A minimal reader of the 12110 MAP asn1c XER sample, for the geometry tests only.

Takes laneID, directionalUse, node-XY deltas (with dWidth / dElevation), connections,
the reference point and the lane width into the ``glosa_core.mapdata`` model with
``xml.etree.ElementTree``. The library's readers replace it; it is deliberately small.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Final

from glosa_core.mapdata import (
    AllowedManeuvers,
    Connection,
    IntersectionGeometry,
    IntersectionReferenceId,
    Lane,
    LaneDirection,
    Node,
    NodeKind,
    Position3D,
)
from tests._samples import require_sample

XER_12110: Final = "jpo-ode__12110_MAP__uper-hex+asn1c-xer.xml"
GEOJSON_12110: Final = "conflictmonitor__12110_MAP__processed-geojson-latlon-oracle.json"


def _int(elem: ET.Element, path: str) -> int:
    found = elem.find(path)
    assert found is not None, path
    assert found.text is not None, path
    return int(found.text)


def _opt_int(elem: ET.Element, path: str) -> int | None:
    found = elem.find(path)
    return None if found is None or found.text is None else int(found.text)


def _node(elem: ET.Element) -> Node:
    delta = elem.find("delta")
    assert delta is not None
    assert len(delta) == 1
    choice = delta[0]
    kind = NodeKind(choice.tag)
    d_width = _opt_int(elem, "attributes/dWidth")
    d_elev = _opt_int(elem, "attributes/dElevation")
    if kind is NodeKind.LAT_LON:
        return Node(
            kind=kind,
            lat_e7=_int(choice, "lat"),
            lon_e7=_int(choice, "lon"),
            d_width_cm=d_width,
            d_elevation_dm=d_elev,
        )
    return Node(
        kind=kind,
        x_cm=_int(choice, "x"),
        y_cm=_int(choice, "y"),
        d_width_cm=d_width,
        d_elevation_dm=d_elev,
    )


def _connection(elem: ET.Element) -> Connection:
    maneuver = elem.findtext("connectingLane/maneuver")
    return Connection(
        connecting_lane_id=_int(elem, "connectingLane/lane"),
        maneuver=None if maneuver is None else AllowedManeuvers.from_bits(maneuver.strip()),
        signal_group=_opt_int(elem, "signalGroup"),
        connection_id=_opt_int(elem, "connectionID"),
    )


def _lane(elem: ET.Element) -> Lane:
    bits = elem.findtext("laneAttributes/directionalUse")
    assert bits is not None
    maneuvers = elem.findtext("maneuvers")
    return Lane(
        lane_id=_int(elem, "laneID"),
        direction=LaneDirection.from_bits(bits.strip()),
        ingress_approach=_opt_int(elem, "ingressApproach"),
        egress_approach=_opt_int(elem, "egressApproach"),
        maneuvers=None if maneuvers is None else AllowedManeuvers.from_bits(maneuvers.strip()),
        nodes=tuple(_node(n) for n in elem.iterfind("nodeList/nodes/NodeXY")),
        connections=tuple(_connection(c) for c in elem.iterfind("connectsTo/Connection")),
    )


def parse_12110(path: Path) -> IntersectionGeometry:
    """The first IntersectionGeometry of the XER file at ``path``."""
    root = ET.parse(path).getroot()
    geom = root.find(".//intersections/IntersectionGeometry")
    assert geom is not None
    elevation = _opt_int(geom, "refPoint/elevation")
    return IntersectionGeometry(
        id=IntersectionReferenceId(id=_int(geom, "id/id"), region=_opt_int(geom, "id/region")),
        revision=_int(geom, "revision"),
        ref_point=Position3D(
            lat_e7=_int(geom, "refPoint/lat"),
            lon_e7=_int(geom, "refPoint/long"),
            elevation_dm=None if elevation == -4096 else elevation,
        ),
        lane_width_cm=_opt_int(geom, "laneWidth"),
        lanes=tuple(_lane(g) for g in geom.iterfind("laneSet/GenericLane")),
    )


def load_12110() -> IntersectionGeometry:
    """The 12110 MAP from the shared samples (skips where they are absent)."""
    return parse_12110(require_sample(XER_12110))
