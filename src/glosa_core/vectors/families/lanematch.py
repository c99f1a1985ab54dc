"""The ``lanematch`` family: both matchers, on a synthetic MAP and the example MAP."""

from __future__ import annotations

import math
from typing import Final

from glosa_core.geometry import compile_intersection
from glosa_core.mapdata import IntersectionGeometry
from glosa_core.vectors.families._common import Builder, field_spec
from glosa_core.vectors.families.maps import (
    boundaries_geometry,
    directions_geometry,
    egress_only_geometry,
    synthetic_geometry,
)
from glosa_core.vectors.model import FieldSpec
from glosa_core.vectors.reference import geometry_to_json

__all__ = ["FIELDS", "build"]

FIELDS: Final[dict[str, FieldSpec]] = {
    "status": field_spec("-", "MatchStatus name"),
    "lane_id": field_spec("-", "matched lane id (-1: none)"),
    "runner_up_lane_id": field_spec("-", "second-best lane id (-1: none)"),
    "distance_to_stop_m": field_spec("m", "along the lane to node 0"),
    "straight_to_stop_m": field_spec("m", "straight line to node 0 (the paper's distance)"),
    "lateral_offset_m": field_spec("m", "signed, + left of the centre line", minus_one=False),
    "heading_error_deg": field_spec(
        "deg", "heading minus lane direction, [-180, 180)", minus_one=False
    ),
    "node_index": field_spec("-", "node at the near end of the segment / the nearest node"),
    "node_distance_m": field_spec("m", "distance to the nearest node"),
    "signal_groups": field_spec("-", "the lane's signal groups in order ([]: none, or no match)"),
}
"""The output fields of ``lanematch.v1.json`` (unit, meaning, "not applicable")."""


def _robust(
    b: Builder,
    name: str,
    what: str,
    map_name: str,
    east_m: float,
    north_m: float,
    heading_deg: float | None,
    *,
    lane_filter: str = "ingress",
    width_factor: float = 1.0,
    heading_tolerance_deg: float = 45.0,
    search_radius_m: float = 6.0,
    ambiguity_margin_m: float = 0.1,
    error: bool = False,
) -> None:
    b.add(
        name,
        what,
        "match_lane",
        {
            "map": map_name,
            "search_radius_m": search_radius_m,
            "east_m": east_m,
            "north_m": north_m,
            "heading_deg": heading_deg,
            "lane_filter": lane_filter,
            "heading_tolerance_deg": heading_tolerance_deg,
            "width_factor": width_factor,
            "ambiguity_margin_m": ambiguity_margin_m,
        },
        error=error,
    )


def _closest(
    b: Builder,
    name: str,
    what: str,
    map_name: str,
    east_m: float,
    north_m: float,
    lane_filter: str = "all",
    *,
    error: bool = False,
) -> None:
    b.add(
        name,
        what,
        "match_lane_closest_node",
        {"map": map_name, "east_m": east_m, "north_m": north_m, "lane_filter": lane_filter},
        error=error,
    )


def _travel_heading_deg(dx: float, dy: float, ingress: bool) -> float:
    tx, ty = (-dx, -dy) if ingress else (dx, dy)
    return round(math.degrees(math.atan2(tx, ty)) % 360.0, 6)


def build(b: Builder, example: IntersectionGeometry) -> None:
    syn = "synthetic"
    b.maps[syn] = geometry_to_json(synthetic_geometry())
    b.maps["egress-only"] = geometry_to_json(egress_only_geometry())
    b.maps["example-map"] = geometry_to_json(example)
    r = _robust
    r(b, "on-centre", "on lane 1's centre line, heading east", syn, -30.0, -1.83, 90.0)
    r(b, "left-of-centre", "0.5 m left of lane 1, second segment", syn, -70.0, -1.33, 90.0)
    r(b, "right-of-centre", "0.5 m right of lane 1", syn, -70.0, -2.33, 90.0)
    r(b, "heading-unknown", "no heading: no gate, heading error null", syn, -30.0, -1.83, None)
    r(b, "heading-gate-edge", "heading 45 deg off: still inside the gate", syn, -30.0, -1.83, 135.0)
    r(b, "heading-gate-other-edge", "heading -45 deg off: inside", syn, -30.0, -1.83, 45.0)
    r(b, "heading-beyond-gate", "heading 45.5 deg off: HEADING_MISMATCH", syn, -30.0, -1.83, 135.5)
    r(b, "wrong-way", "driving the wrong way: HEADING_MISMATCH", syn, -30.0, -1.83, 270.0)
    r(
        b,
        "ambiguous",
        "between lanes 1 and 2, runner-up 0.08 m farther: AMBIGUOUS",
        syn,
        -30.0,
        -3.62,
        90.0,
    )
    r(
        b,
        "outside-width",
        "2.5 m from lane 1 (half width 1.83): OUTSIDE_LANE_WIDTH",
        syn,
        -30.0,
        0.67,
        90.0,
    )
    r(b, "far-away", "500 m away: NO_LANE_NEARBY", syn, 500.0, 500.0, 90.0)
    r(
        b,
        "beyond-search-radius",
        "6.33 m off, width factor 5: radius 6 m wins",
        syn,
        -30.0,
        4.5,
        90.0,
        width_factor=5.0,
    )
    r(
        b,
        "larger-search-radius",
        "same point, radius 7 m: matched",
        syn,
        -30.0,
        4.5,
        90.0,
        width_factor=5.0,
        search_radius_m=7.0,
    )
    r(
        b,
        "past-stop-line",
        "1 m past node 0: projects onto node 0, distance 0",
        syn,
        -9.0,
        -1.83,
        90.0,
    )
    r(b, "beyond-last-node", "1 m beyond the last node: clamped to it", syn, -91.0, -1.83, 90.0)
    r(b, "curved-lane", "curved lane 4: along-path > straight distance", syn, 8.17, 40.0, 225.0)
    r(b, "computed-lane", "computed lane 7 (lane 2 moved south)", syn, -40.0, -9.15, 90.0)
    r(
        b,
        "crosswalk-excluded",
        "on a crosswalk, ingress filter: not a vehicle lane",
        syn,
        -8.0,
        -5.0,
        180.0,
    )
    r(
        b,
        "crosswalk-all",
        "on a crosswalk, filter all: matched",
        syn,
        -8.0,
        -5.0,
        180.0,
        lane_filter="all",
    )
    r(b, "egress-excluded", "on egress lane 3, ingress filter", syn, -30.0, 1.83, 270.0)
    r(b, "egress-all", "on egress lane 3, filter all", syn, -30.0, 1.83, 270.0, lane_filter="all")
    r(
        b,
        "heading-wrap-350",
        "lane 9 runs north; heading 350: error -10",
        syn,
        2.56,
        55.0,
        350.0,
        lane_filter="all",
    )
    r(
        b,
        "heading-wrap-10",
        "lane 9 runs north; heading 10: error +10",
        syn,
        2.56,
        55.0,
        10.0,
        lane_filter="all",
    )
    r(
        b,
        "heading-tolerance-zero",
        "gate 0 deg, exact heading: matched",
        syn,
        -30.0,
        -1.83,
        90.0,
        heading_tolerance_deg=0.0,
    )
    r(b, "heading-out-of-range", "heading 360 is refused", syn, -30.0, -1.83, 360.0, error=True)
    r(
        b,
        "no-ingress-lane",
        "a map without ingress lanes: NO_LANE_NEARBY",
        "egress-only",
        20.0,
        0.0,
        90.0,
    )

    # Issue 15: direction of travel from the path bits, the width-gate edge, a runner-up
    # reported on a MATCHED result.
    b.maps["directions"] = geometry_to_json(directions_geometry())
    r(
        b,
        "both-path-bits",
        "lane with both path bits: travelled towards node 0, like an ingress lane",
        "directions",
        -30.0,
        0.0,
        90.0,
        lane_filter="all",
    )
    r(
        b,
        "both-path-bits-ingress-filter",
        "lane with both path bits passes the ingress filter",
        "directions",
        -30.0,
        0.0,
        90.0,
    )
    r(
        b,
        "neither-path-bit",
        "lane with neither path bit: travelled away from node 0, like an egress lane",
        "directions",
        -30.0,
        20.0,
        270.0,
        lane_filter="all",
    )
    r(
        b,
        "width-gate-edge",
        "exactly half a lane width (1.83 m) from lane 1: inside the gate",
        syn,
        -30.0,
        0.0,
        90.0,
    )
    r(
        b,
        "runner-up-matched",
        "lanes 1 and 2 in the gate (width factor 2), lane 2 0.52 m farther: MATCHED, runner-up 2",
        syn,
        -30.0,
        -3.4,
        90.0,
        width_factor=2.0,
    )

    bnd = "boundaries"
    b.maps[bnd] = geometry_to_json(boundaries_geometry())
    r(
        b,
        "search-radius-edge",
        "exactly 6 m (the search radius) from lane 1, width factor 10: still near",
        bnd,
        -30.0,
        6.0,
        90.0,
        width_factor=10.0,
    )
    r(
        b,
        "ambiguity-margin-edge",
        "runner-up exactly the margin (0.125 m) farther: MATCHED, not AMBIGUOUS",
        bnd,
        -30.0,
        -1.9375,
        90.0,
        width_factor=2.0,
        ambiguity_margin_m=0.125,
    )
    r(
        b,
        "lane-tie-first-lane",
        "equidistant (2 m) from lanes 1 and 2: the first lane, AMBIGUOUS",
        bnd,
        -30.0,
        -2.0,
        90.0,
        width_factor=2.0,
    )
    r(
        b,
        "vertex-tie-first-segment",
        "outside lane 3's corner, equidistant from both segments: the first (node 0)",
        bnd,
        -31.0,
        19.0,
        None,
    )
    r(
        b,
        "vertex-tie-first-segment-heading",
        "the same corner, heading 135: the first segment's heading error (+45)",
        bnd,
        -31.0,
        19.0,
        135.0,
    )

    r(
        b,
        "lane-filter-unknown",
        'lane_filter "egress" is not a filter ("ingress", "all"): refused',
        syn,
        -30.0,
        -1.83,
        90.0,
        lane_filter="egress",
        error=True,
    )

    c = _closest
    c(
        b,
        "lane-filter-unknown",
        'lane_filter "egress" is refused',
        syn,
        -11.0,
        -2.0,
        "egress",
        error=True,
    )
    c(b, "node-0", "nearest is node 0 of lane 1", syn, -11.0, -2.0)
    c(b, "node-1", "nearest is node 1 of lane 1", syn, -49.0, -1.5)
    c(b, "tie-first-lane", "equidistant from node 0 of lanes 1 and 3: first lane", syn, -10.0, 0.0)
    c(b, "egress-all", "near egress lane 3 node 1, filter all", syn, -50.0, 1.83)
    c(b, "egress-ingress-filter", "same point, ingress filter: lane 1", syn, -50.0, 1.83, "ingress")
    c(b, "crosswalk-node", "nearest is the crosswalk's node 0 (filter all)", syn, -8.0, -10.5)
    c(b, "far-away", "500 m away: still the nearest node", syn, 500.0, 500.0)
    c(b, "computed-lane", "nearest is a node of computed lane 10", syn, 10.5, -50.0)
    c(
        b,
        "no-ingress-lane",
        "no node in the filter: NO_LANE_NEARBY",
        "egress-only",
        20.0,
        0.0,
        "ingress",
    )

    # The built-in example MAP: points derived from its own placed lanes.
    compiled = compile_intersection(example)
    c(
        b,
        "example-centre-tie",
        "example MAP: box centre, all six node 0 tie: lane 1",
        "example-map",
        0.0,
        0.0,
    )
    for p in compiled.placements:
        lane_obj = example.lane(p.lane_id)
        assert lane_obj is not None
        assert p.xy_m is not None
        xy = p.xy_m.tolist()
        ing = lane_obj.is_ingress
        dx, dy = xy[2][0] - xy[1][0], xy[2][1] - xy[1][1]
        length = math.hypot(dx, dy)
        heading = _travel_heading_deg(dx, dy, ing)
        # 1/4 along segment 1, 0.3 m to the left of the direction of travel.
        side = -1.0 if ing else 1.0
        nx, ny = -dy / length * side, dx / length * side
        e = round(xy[1][0] + 0.25 * dx + 0.3 * nx, 2)
        n = round(xy[1][1] + 0.25 * dy + 0.3 * ny, 2)
        kind = "ingress" if ing else "egress"
        lid = p.lane_id
        filt = "ingress" if ing else "all"
        r(
            b,
            f"example-lane-{lid}",
            f"example MAP: on {kind} lane {lid}, heading {heading}",
            "example-map",
            e,
            n,
            heading,
            lane_filter=filt,
        )
        r(
            b,
            f"example-lane-{lid}-no-heading",
            f"example MAP: on {kind} lane {lid}, no heading",
            "example-map",
            e,
            n,
            None,
            lane_filter=filt,
        )
        c(b, f"example-lane-{lid}", f"example MAP: on {kind} lane {lid}", "example-map", e, n)
        c(
            b,
            f"example-lane-{lid}-node-0",
            f"example MAP: 0.5 m from node 0 of lane {lid}",
            "example-map",
            round(xy[0][0] + 0.5 * dx / length, 2),
            round(xy[0][1] + 0.5 * dy / length, 2),
        )
    r(
        b,
        "example-box-centre",
        "example MAP: box centre is on no lane",
        "example-map",
        0.0,
        0.0,
        90.0,
    )
