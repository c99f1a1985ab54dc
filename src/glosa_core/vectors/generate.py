"""The conformance vectors, generated from glosa_core (pure: no clock, no I/O).

:func:`build_vector_files` returns one :class:`~glosa_core.vectors.model.VectorFile` per
area. Each case's ``expected`` is glosa_core's own output for its inputs
(:func:`~glosa_core.vectors.reference.evaluate_case`); which cases exist, and which of
them must be refused, is written here by hand, row by row of the documented tables, so a
change of behaviour shows up as a changed vector file (or as a failing generation, for a
case declared as refused that is no longer refused, or the reverse).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Final, final

import numpy as np
import pyproj

from glosa_core.errors import InvalidInputError
from glosa_core.frame import FAST_VS_PROJ_ATOL_M
from glosa_core.geometry import compile_intersection
from glosa_core.mapdata import (
    AllowedManeuvers,
    ComputedLane,
    Connection,
    IntersectionGeometry,
    IntersectionReferenceId,
    Lane,
    LaneDirection,
    LaneType,
    MapData,
    Node,
    NodeKind,
    Position3D,
)
from glosa_core.vectors.model import (
    ERROR_INVALID_INPUT,
    VECTOR_FORMAT_VERSION,
    FieldSpec,
    JsonObject,
    JsonValue,
    Provenance,
    VectorCase,
    VectorFile,
)
from glosa_core.vectors.reference import CompiledMaps, evaluate_case, geometry_to_json

__all__ = [
    "ANGLE_ATOL_DEG",
    "AREAS",
    "ENU_ATOL_M",
    "LATLON_ATOL_DEG",
    "LENGTH_ATOL_M",
    "OFFSET_ATOL_M",
    "PROBABILITY_ATOL",
    "SPEED_ATOL_MPS",
    "TIME_ATOL_S",
    "UNIX_TIME_ATOL_S",
    "build_vector_files",
    "synthetic_geometry",
]

AREAS: Final = ("timemark", "geometry", "lanematch", "rlvw", "glosa")

# Tolerances (absolute). Each is far below the resolution of the J2735 quantity it
# guards (0.1 s, 1 ms, 1 cm, 1e-7 degree, 0.02 m/s) and far above double rounding.
TIME_ATOL_S: Final = 1e-6  # decoded TimeMarks and the times the algorithms return
UNIX_TIME_ATOL_S: Final = 1e-4  # UNIX seconds (~1.7e9) resolve 2.4e-7 s in float64
OFFSET_ATOL_M: Final = 1e-9  # integer cm summed, then / 100: exact up to rounding
ENU_ATOL_M: Final = FAST_VS_PROJ_ATOL_M  # a closed-form port against PROJ (1 micrometre)
LATLON_ATOL_DEG: Final = 1e-9  # about 0.1 mm, 1/100 of the J2735 unit
LENGTH_ATOL_M: Final = 1e-6  # distances along and across lanes, stopping distances
ANGLE_ATOL_DEG: Final = 1e-6
SPEED_ATOL_MPS: Final = 1e-6
PROBABILITY_ATOL: Final = 1e-9


def _f(unit: str, description: str, *, minus_one: bool = True) -> FieldSpec:
    return FieldSpec(unit=unit, description=description, not_applicable=-1 if minus_one else None)


_ERROR_FIELD: Final = FieldSpec(
    unit="-", description='"invalid-input" where the function must refuse the inputs'
)

_FIELDS: Final[dict[str, dict[str, FieldSpec]]] = {
    "timemark": {
        "time_s": _f("s", "seconds after the top of the hour; 'inf' = more than an hour"),
        "until_s": _f("s", "seconds from now to the mark; 'inf' indefinite", minus_one=False),
        "since_s": _f("s", "seconds from the mark to now; '-inf' indefinite", minus_one=False),
        "mark_ds": _f("0.1 s", "the TimeMark a producer sends"),
        "unix_s": _f("s", "UNIX time of the message (-1: timeStamp not sent)"),
    },
    "geometry": {
        "xy_m": _f("m", "[[east, north], ...] node positions in the local frame"),
        "status": _f("-", "PlacementStatus value"),
        "width_m": _f("m", "lane width at each node"),
        "elevation_m": _f("m", "elevation at each node above the ellipsoid (-1: unknown)"),
        "east_m": _f("m", "east in the local frame", minus_one=False),
        "north_m": _f("m", "north in the local frame", minus_one=False),
        "up_m": _f("m", "height difference to the reference point", minus_one=False),
        "lat_deg": _f("deg", "latitude", minus_one=False),
        "lon_deg": _f("deg", "longitude", minus_one=False),
        "h_m": _f("m", "height above the ellipsoid", minus_one=False),
    },
    "lanematch": {
        "status": _f("-", "MatchStatus name"),
        "lane_id": _f("-", "matched lane id (-1: none)"),
        "runner_up_lane_id": _f("-", "second-best lane id (-1: none)"),
        "distance_to_stop_m": _f("m", "along the lane to node 0"),
        "straight_to_stop_m": _f("m", "straight line to node 0 (the paper's distance)"),
        "lateral_offset_m": _f("m", "signed, + left of the centre line", minus_one=False),
        "heading_error_deg": _f(
            "deg", "heading minus lane direction, [-180, 180)", minus_one=False
        ),
        "node_index": _f("-", "node at the near end of the segment / the nearest node"),
        "node_distance_m": _f("m", "distance to the nearest node"),
        "signal_groups": _f("-", "the lane's signal groups in order ([]: none, or no match)"),
    },
    "rlvw": {
        "warning": _f("-", "the paper's warning, equations (1)-(3)"),
        "zone": _f("-", "RlvwZone value"),
        "stopping_distance_m": _f("m", "v t_r + v^2 / (2 a)"),
        "can_stop": _f("-", "stopping distance <= d"),
        "clears": _f("-", "reaches the line when it is not red"),
        "time_to_line_s": _f("s", "d / v (-1: at rest or past the line)"),
    },
    "glosa": {
        "state": _f("-", "ApproachState, the paper's 1..4"),
        "reason": _f("-", "AdviceReason value"),
        "min_speed_mps": _f("m/s", "lower bound of the band (-1: no band)"),
        "max_speed_mps": _f("m/s", "upper bound of the band (-1: no band)"),
        "time_to_green_s": _f("s", "seconds until green starts; 'inf' never"),
        "window_start_s": _f("s", "start of the targeted green window"),
        "window_end_s": _f("s", "end of the targeted green window; 'inf' open"),
        "likely_confidence": _f("-", "probability that likelyTime is right"),
        "rlvw_warning": _f("-", "the paper's warning at the current speed"),
    },
}

_TOLERANCES: Final[dict[str, float]] = {
    "time_s": TIME_ATOL_S,
    "until_s": TIME_ATOL_S,
    "since_s": TIME_ATOL_S,
    "unix_s": UNIX_TIME_ATOL_S,
    "xy_m": OFFSET_ATOL_M,
    "width_m": OFFSET_ATOL_M,
    "elevation_m": OFFSET_ATOL_M,
    "east_m": ENU_ATOL_M,
    "north_m": ENU_ATOL_M,
    "up_m": ENU_ATOL_M,
    "lat_deg": LATLON_ATOL_DEG,
    "lon_deg": LATLON_ATOL_DEG,
    "h_m": ENU_ATOL_M,
    "distance_to_stop_m": LENGTH_ATOL_M,
    "straight_to_stop_m": LENGTH_ATOL_M,
    "lateral_offset_m": LENGTH_ATOL_M,
    "heading_error_deg": ANGLE_ATOL_DEG,
    "node_distance_m": LENGTH_ATOL_M,
    "stopping_distance_m": LENGTH_ATOL_M,
    "time_to_line_s": TIME_ATOL_S,
    "min_speed_mps": SPEED_ATOL_MPS,
    "max_speed_mps": SPEED_ATOL_MPS,
    "time_to_green_s": TIME_ATOL_S,
    "window_start_s": TIME_ATOL_S,
    "window_end_s": TIME_ATOL_S,
    "likely_confidence": PROBABILITY_ATOL,
}
"""Per output field; fields not listed (booleans, enums, ids, marks) are exact."""


@final
@dataclass(slots=True, kw_only=True)
class _Builder:
    """Collects the cases of one area (a local accumulator, never shared)."""

    area: str
    maps: JsonObject = field(default_factory=dict)
    cases: list[VectorCase] = field(default_factory=list)
    cache: CompiledMaps = field(default_factory=dict)

    def add(
        self, name: str, description: str, function: str, inputs: JsonObject, *, error: bool = False
    ) -> None:
        case_id = f"{self.area}.{function}.{name}"
        expected = evaluate_case(function, inputs, self.maps, self.cache)
        refused = expected.get("error") == ERROR_INVALID_INPUT
        if refused != error:  # the case list and the library disagree: say so loudly
            raise InvalidInputError(case_id, "refused" if error else "accepted", inputs)
        tolerance = {k: (0.0 if k == "error" else _TOLERANCES.get(k, 0.0)) for k in expected}
        self.cases.append(
            VectorCase(
                id=case_id,
                description=description,
                function=function,
                inputs=inputs,
                expected=expected,
                tolerance=tolerance,
            )
        )


# ---------------------------------------------------------------------------------------
# timemark
# ---------------------------------------------------------------------------------------


def _timemark(b: _Builder) -> None:
    for ed in ("2016", "2023"):
        marks = [
            (0, "top of the hour"),
            (1, "first tenth"),
            (22120, "ordinary mark (sample 12111)"),
            (35991, "35991, leap-second note of 2016 read as ordinary"),
            (35999, "last ordinary mark"),
        ]
        for mark, what in marks:
            b.add(
                f"e{ed}-m{mark}",
                f"J2735-{ed}: {what}",
                "time_mark_seconds",
                {"mark_ds": mark, "edition": ed},
            )
        b.add(
            f"e{ed}-negative",
            f"J2735-{ed}: -1 is out of range",
            "time_mark_seconds",
            {"mark_ds": -1, "edition": ed},
            error=True,
        )
    t16: list[tuple[int, str, bool]] = [
        (36000, "36000 = more than an hour ahead (inf)", False),
        (36001, "36001 = unknown (-1)", False),
        (36002, "36002 is invalid in 2016", True),
        (36009, "36009 is invalid in 2016", True),
        (36010, "36010 is invalid in 2016", True),
        (36111, "36111 is invalid in 2016", True),
    ]
    for mark, what, err in t16:
        b.add(
            f"e2016-m{mark}",
            f"J2735-2016: {what}",
            "time_mark_seconds",
            {"mark_ds": mark, "edition": "2016"},
            error=err,
        )
    t23: list[tuple[int, str, bool]] = [
        (36000, "36000 = leap second 3600.0 s", False),
        (36001, "36001 = leap second 3600.1 s (not unknown)", False),
        (36009, "36009 = last leap-second mark", False),
        (36010, "36010 is reserved", True),
        (36110, "36110 is reserved", True),
        (36111, "36111 = unknown (-1)", False),
        (36112, "36112 is out of range", True),
    ]
    for mark, what, err in t23:
        b.add(
            f"e2023-m{mark}",
            f"J2735-2023: {what}",
            "time_mark_seconds",
            {"mark_ds": mark, "edition": "2023"},
            error=err,
        )

    def until(
        name: str,
        what: str,
        mark: int,
        now: float,
        ed: str = "2016",
        tol: float = 60.0,
        *,
        error: bool = False,
    ) -> None:
        b.add(
            name,
            what,
            "seconds_until",
            {"mark_ds": mark, "now_s": now, "edition": ed, "past_tolerance_s": tol},
            error=error,
        )

    until("sample-12111", "sample 12111: 136.824 s ahead", 22120, 2075.176)
    until("same-hour", "later in the same hour", 1000, 50.0)
    until("at-now", "the mark is now", 500, 50.0)
    until("rollover-next-hour", "before now: next hour (rollover)", 100, 3590.0)
    until("rollover-at-top", "mark 0 just before the top of the hour (rollover)", 0, 3599.9)
    until("past-within-tolerance", "0.3 s past: negative, not next hour", 9997, 1000.0)
    until("past-at-tolerance", "exactly 60 s past: -60", 9400, 1000.0)
    until("rollover-past-beyond-tolerance", "60.1 s past: next hour (rollover)", 9399, 1000.0)
    until("rollover-previous-hour", "35999 at 0.2 s: 0.3 s ago (rollover back)", 35999, 0.2)
    until("rollover-edge-3540", "3540 s ahead folds to -60 s (rollover back)", 35400, 0.0)
    until("ahead-3539-9", "3539.9 s ahead stays ahead", 35399, 0.0)
    until(
        "rollover-tolerance-zero",
        "tolerance 0: 0.1 s past is next hour (rollover)",
        9999,
        1000.0,
        tol=0.0,
    )
    until("e2016-indefinite", "2016 36000: inf", 36000, 100.0)
    until("e2016-unknown", "2016 36001: unknown (null)", 36001, 100.0)
    until("e2016-invalid", "2016 36005: invalid", 36005, 100.0, error=True)
    until("e2023-leap", "2023 36000 at 3599.5: 0.5 s, current hour", 36000, 3599.5, "2023")
    until(
        "e2023-leap-from-start", "2023 36005 early in the hour: current hour", 36005, 10.0, "2023"
    )
    until("e2023-unknown", "2023 36111: unknown (null)", 36111, 100.0, "2023")
    until("e2023-36000-not-indefinite", "2023 36000 is no 'inf'", 36000, 3000.0, "2023")
    until("e2023-reserved", "2023 36050: reserved", 36050, 100.0, "2023", error=True)
    until(
        "rollover-now-in-leap-second",
        "now 3600.5 (in a leap second), mark 10: 3601-s hour (rollover)",
        100,
        3600.5,
    )
    until("now-negative", "now -0.1 is refused", 100, -0.1, error=True)
    until("now-3601", "now 3601 is refused", 100, 3601.0, error=True)
    until("tolerance-too-large", "tolerance 1800.1 is refused", 100, 0.0, tol=1800.1, error=True)

    def since(
        name: str,
        what: str,
        mark: int,
        now: float,
        ed: str = "2016",
        tol: float = 60.0,
        *,
        error: bool = False,
    ) -> None:
        b.add(
            name,
            what,
            "seconds_since",
            {"mark_ds": mark, "now_s": now, "edition": ed, "future_tolerance_s": tol},
            error=error,
        )

    since("same-hour", "started 50 s ago", 1000, 150.0)
    since("rollover-previous-hour", "started in the previous hour (rollover)", 35950, 10.0)
    since("future-within-tolerance", "0.5 s in the future: -0.5", 1005, 100.0)
    since(
        "rollover-future-beyond-tolerance", "61 s in the future: 59 min ago (rollover)", 1610, 100.0
    )
    since("e2016-indefinite", "2016 36000: -inf", 36000, 100.0)
    since("e2016-unknown", "2016 36001: unknown (null)", 36001, 100.0)
    since("e2023-leap-this-hour", "2023 36003 at 3600.8: 0.5 s ago", 36003, 3600.8, "2023")
    since(
        "rollover-e2023-leap-previous-hour",
        "2023 36000 at 100 s: the previous hour's leap second",
        36000,
        100.0,
        "2023",
    )
    since("now-in-leap-second", "now 3600.4, mark 35990: 1.4 s ago", 35990, 3600.4)
    since("e2023-unknown", "2023 36111: unknown (null)", 36111, 100.0, "2023")

    def encode(
        name: str, what: str, offset: float, now: float, ed: str = "2016", *, error: bool = False
    ) -> None:
        b.add(
            name,
            what,
            "encode_time_mark",
            {"seconds_from_now": offset, "now_s": now, "edition": ed},
            error=error,
        )

    encode("sample-12111", "136.824 s after 2075.176 s: 22120", 136.824, 2075.176)
    encode("rollover", "20 s after 3590 s: 100 (rollover)", 20.0, 3590.0)
    encode("half-up", "rounds half up: 0.05 s after 0 s", 0.05, 0.0)
    encode("negative-offset", "a startTime 10 s ago", -10.0, 5.0)
    encode("e2016-hour-ahead", "2016: an hour ahead is 36000", 3600.0, 10.0)
    encode("e2023-hour-ahead", "2023: an hour ahead is refused", 3600.0, 10.0, "2023", error=True)
    encode("now-3600", "now 3600 is refused", 1.0, 3600.0, error=True)

    def mtime(
        name: str,
        what: str,
        moy: int | None,
        ts: int | None,
        receive: float,
        skew: float = 1.0,
        *,
        error: bool = False,
    ) -> None:
        b.add(
            name,
            what,
            "message_time_unix",
            {"moy": moy, "timestamp_ms": ts, "receive_unix_s": receive, "clock_skew_s": skew},
            error=error,
        )

    recv = 1733852080.359  # 2024-12-10T17:34:40.359Z
    mtime("sample-12111", "no moy: this minute's 35.176 s", None, 35176, recv)
    mtime("moy-invalid", "moy 527040 = not sent: like no moy", 527040, 35176, recv)
    mtime("previous-minute", "no moy, 50.0 s > receive + skew: previous minute", None, 50000, recv)
    mtime("within-skew", "no moy, 0.5 s after receive: this minute", None, 40859, recv)
    mtime(
        "minute-rollover",
        "no moy, 59.9 s received at :00.2: previous minute",
        None,
        59900,
        1733852160.2,
    )
    mtime(
        "with-moy",
        "moy 496413 (2024-12-10T17:33) wins over the receive minute",
        496413,
        35176,
        recv,
    )
    mtime(
        "year-rollover",
        "moy of 2024-12-31T23:59 received 2025-01-01T00:00:10Z",
        527039,
        58000,
        1735689610.0,
    )
    mtime("timestamp-unavailable", "timeStamp 65535: -1 (use the receive time)", None, 65535, recv)
    mtime("timestamp-absent", "no timeStamp: -1", 496413, None, recv)
    mtime(
        "leap-second",
        "timeStamp 60500: first instant of the next minute",
        None,
        60500,
        1733852090.0,
    )
    mtime("timestamp-reserved", "timeStamp 61000 is reserved", None, 61000, recv, error=True)
    mtime("moy-out-of-range", "moy 527041 is refused", 527041, 1000, recv, error=True)


# ---------------------------------------------------------------------------------------
# MAPs
# ---------------------------------------------------------------------------------------

_REF: Final = Position3D(lat_e7=395952649, lon_e7=-1050914122, elevation_dm=16770)
_IN: Final = LaneDirection.INGRESS_PATH
_OUT: Final = LaneDirection.EGRESS_PATH


def _conn(lane_id: int, group: int, maneuver: AllowedManeuvers) -> Connection:
    return Connection(connecting_lane_id=lane_id, signal_group=group, maneuver=maneuver)


def synthetic_geometry() -> IntersectionGeometry:
    """A small synthetic intersection that exercises every gate and placement rule.

    West leg: ingress lanes 1 and 2 (eastbound, lane 2 widens at node 1), computed ingress
    lane 7 (lane 2 moved 3.66 m south), egress lane 3; north leg: curved ingress lane 4,
    node-LatLon egress lane 9; east leg: egress lane 5 (rises at node 1), computed egress
    lane 10 (lane 5 scaled, turned 90 degrees clockwise and moved); a crosswalk (lane 6)
    with the ingress bit; lane 8 with an unknown offset (not placeable).

    >>> [lane.lane_id for lane in synthetic_geometry().lanes]
    [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]
    """
    s, left, right = AllowedManeuvers.STRAIGHT, AllowedManeuvers.LEFT, AllowedManeuvers.RIGHT
    xy = Node.xy
    lanes = (
        Lane(
            lane_id=1,
            direction=_IN,
            nodes=(xy(-1000, -183), xy(-4000, 0), xy(-4000, 0)),
            connections=(_conn(5, 2, s), _conn(9, 3, left)),
        ),
        Lane(
            lane_id=2,
            direction=_IN,
            nodes=(xy(-1000, -549), xy(-4000, 0, d_width_cm=34), xy(-4000, 0)),
            connections=(_conn(5, 4, s),),
        ),
        Lane(lane_id=3, direction=_OUT, nodes=(xy(-1000, 183), xy(-4000, 0))),
        Lane(
            lane_id=4,
            direction=_IN,
            nodes=(xy(-183, 1000), xy(0, 2000), xy(2000, 2000)),
            connections=(_conn(3, 6, right), _conn(5, 6, left)),
        ),
        Lane(lane_id=5, direction=_OUT, nodes=(xy(1000, -183), xy(4000, 0, d_elevation_dm=5))),
        Lane(
            lane_id=6,
            direction=_IN,
            lane_type=LaneType.CROSSWALK,
            nodes=(xy(-800, -1000), xy(0, 2000)),
        ),
        Lane(
            lane_id=7,
            direction=_IN,
            computed=ComputedLane(reference_lane_id=2, offset_x_cm=0, offset_y_cm=-366),
            connections=(_conn(5, 4, s),),
        ),
        Lane(
            lane_id=8,
            direction=_IN,
            nodes=(Node(kind=NodeKind.XY2, x_cm=None, y_cm=0), xy(-4000, 0)),
        ),
        Lane(
            lane_id=9,
            direction=_OUT,
            nodes=(Node(kind=NodeKind.LAT_LON, lat_e7=395955649, lon_e7=-1050913822), xy(0, 3000)),
        ),
        Lane(
            lane_id=10,
            direction=_OUT,
            computed=ComputedLane(
                reference_lane_id=5, offset_x_cm=0, offset_y_cm=-1000, rotate_xy=7200, scale_x=200
            ),
        ),
    )
    return IntersectionGeometry(
        id=IntersectionReferenceId(id=9001),
        revision=0,
        ref_point=_REF,
        lanes=lanes,
        lane_width_cm=366,
    )


def _egress_only_geometry() -> IntersectionGeometry:
    lane = Lane(lane_id=1, direction=_OUT, nodes=(Node.xy(1000, 0), Node.xy(4000, 0)))
    return IntersectionGeometry(
        id=IntersectionReferenceId(id=9002), revision=0, ref_point=_REF, lanes=(lane,)
    )


# ---------------------------------------------------------------------------------------
# geometry
# ---------------------------------------------------------------------------------------


def _geometry(b: _Builder) -> None:
    b.maps["synthetic"] = geometry_to_json(synthetic_geometry())
    offsets: list[tuple[str, str, list[list[int]]]] = [
        (
            "two-nodes",
            "node 0 from the reference, node 1 from node 0",
            [[2225, 808], [10517, -161]],
        ),
        ("negative", "negative offsets", [[-1200, -183], [-4000, 0], [-4000, 0]]),
        (
            "xy6-extremes",
            "largest node-XY6 offsets (+-32767 cm) summed exactly",
            [[32767, -32767], [32767, -32767], [32767, -32767]],
        ),
        ("zero-length", "a repeated node (zero offset)", [[100, 100], [0, 0], [1, -1]]),
    ]
    for name, what, rows in offsets:
        rows_json: list[JsonValue] = [[x, y] for x, y in rows]
        b.add(name, what, "node_offsets_to_enu", {"offsets_cm": rows_json})
    b.add(
        "one-column",
        "offsets must be pairs",
        "node_offsets_to_enu",
        {"offsets_cm": [[1], [2]]},
        error=True,
    )
    placements = [
        (1, "straight XY lane, default width 366 cm"),
        (2, "d_width_cm +34 from node 1 on"),
        (4, "curved lane"),
        (5, "d_elevation_dm +5 from node 1 on"),
        (7, "computed lane: offset only"),
        (8, "unknown offset: not placeable"),
        (9, "node-LatLon anchor, then XY"),
        (10, "computed lane: scale 1.1, rotate 90 deg clockwise, offset"),
    ]
    for lane_id, what in placements:
        b.add(
            f"lane-{lane_id}",
            f"synthetic lane {lane_id}: {what}",
            "lane_placement",
            {"map": "synthetic", "lane_id": lane_id},
        )

    ref: JsonObject = {
        "ref_lat_e7": _REF.lat_e7,
        "ref_lon_e7": _REF.lon_e7,
        "ref_elevation_dm": _REF.elevation_dm,
    }
    points = [
        ("reference", "the reference point itself", 0, 0, 16770, "ellipsoid"),
        ("ne-130m", "about 86 m east, 111 m north, 3 m up", 10000, 10000, 16800, "ellipsoid"),
        ("sw-1km", "about 860 m west, 1 km south", -90000, -100000, 16770, "ellipsoid"),
        ("height-ignored", "east/north do not depend on height", 10000, 10000, 20000, "ellipsoid"),
        ("unknown-height", "unknown height: up 0", 10000, 10000, None, "ellipsoid"),
        (
            "reference-plane",
            "plane at the reference height (grows by (R+h)/R)",
            -90000,
            -100000,
            16770,
            "reference-elevation",
        ),
    ]
    for name, what, dlat, dlon, elev, plane in points:
        b.add(
            name,
            what,
            "local_frame_to_enu",
            {
                **ref,
                "plane": plane,
                "lat_e7": _REF.lat_e7 + dlat,
                "lon_e7": _REF.lon_e7 + dlon,
                "elevation_dm": elev,
            },
        )
    b.add(
        "unknown-ref-elevation",
        "unknown reference elevation counts as 0 m",
        "local_frame_to_enu",
        {
            **ref,
            "ref_elevation_dm": None,
            "plane": "ellipsoid",
            "lat_e7": _REF.lat_e7 + 5000,
            "lon_e7": _REF.lon_e7,
            "elevation_dm": 100,
        },
    )
    b.add(
        "latitude-out-of-range",
        "latitude beyond 90 degrees is refused",
        "local_frame_to_enu",
        {**ref, "plane": "ellipsoid", "lat_e7": 900000010, "lon_e7": 0, "elevation_dm": None},
        error=True,
    )
    for name, what, e, n, u in [
        ("origin", "the origin is the reference point", 0.0, 0.0, 0.0),
        ("ne-130m", "86 m east, 111 m north, 3 m up", 85.895, 111.027, 3.0),
        ("sw-1km", "860 m west, 1 km south", -860.0, -1000.0, -2.5),
    ]:
        b.add(
            name,
            what,
            "local_frame_from_enu",
            {**ref, "plane": "ellipsoid", "east_m": e, "north_m": n, "up_m": u},
        )


# ---------------------------------------------------------------------------------------
# lanematch
# ---------------------------------------------------------------------------------------


def _robust(
    b: _Builder,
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
            "ambiguity_margin_m": 0.1,
        },
        error=error,
    )


def _closest(
    b: _Builder,
    name: str,
    what: str,
    map_name: str,
    east_m: float,
    north_m: float,
    lane_filter: str = "all",
) -> None:
    b.add(
        name,
        what,
        "match_lane_closest_node",
        {"map": map_name, "east_m": east_m, "north_m": north_m, "lane_filter": lane_filter},
    )


def _travel_heading_deg(dx: float, dy: float, ingress: bool) -> float:
    tx, ty = (-dx, -dy) if ingress else (dx, dy)
    return round(math.degrees(math.atan2(tx, ty)) % 360.0, 6)


def _lanematch(b: _Builder, example: IntersectionGeometry) -> None:
    syn = "synthetic"
    b.maps[syn] = geometry_to_json(synthetic_geometry())
    b.maps["egress-only"] = geometry_to_json(_egress_only_geometry())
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

    c = _closest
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


# ---------------------------------------------------------------------------------------
# rlvw
# ---------------------------------------------------------------------------------------

_GREEN: Final = 6  # protected-Movement-Allowed
_YELLOW: Final = 8  # protected-clearance
_RED: Final = 3  # stop-And-Remain


def _rlvw(b: _Builder) -> None:
    def w(
        name: str,
        what: str,
        phase: int,
        d: JsonValue,
        v: JsonValue,
        rem: JsonValue,
        y: JsonValue = 0.0,
        *,
        error: bool = False,
    ) -> None:
        b.add(
            name,
            what,
            "rlvw_warning",
            {
                "phase_state": phase,
                "distance_m": d,
                "speed_mps": v,
                "remaining_s": rem,
                "yellow_s": y,
            },
            error=error,
        )

    w("r1-green-warn", "R1 green: 100 > 10 (5 + 3): warn", _GREEN, 100.0, 10.0, 5.0, 3.0)
    w("r1-green-clear", "R1 green: 50 > 10 (5 + 3) is false", _GREEN, 50.0, 10.0, 5.0, 3.0)
    w(
        "r1-green-equal",
        "R1 green: d = v (t + t_y) exactly: no warning (strict)",
        _GREEN,
        80.0,
        10.0,
        5.0,
        3.0,
    )
    w("r1-green-no-yellow", "R1 green without yellow: 60 > 50: warn", _GREEN, 60.0, 10.0, 5.0)
    w("r1-permissive-green", "R1 permissive green (5) is green", 5, 100.0, 10.0, 5.0, 3.0)
    w(
        "r1-creeping",
        "R1 creeping 0.01 m/s far from the line on green: warn",
        _GREEN,
        100.0,
        0.01,
        5.0,
        3.0,
    )
    w("r2-yellow-warn", "R2 yellow: 30 > 15 x 1: warn", _YELLOW, 30.0, 15.0, 1.0)
    w("r2-yellow-clear", "R2 yellow: 10 > 15 is false", _YELLOW, 10.0, 15.0, 1.0)
    w("r2-yellow-equal", "R2 yellow: d = v t exactly: no warning", _YELLOW, 15.0, 15.0, 1.0)
    w("r2-yellow-ignores-t-y", "R2 yellow: t_y unused", _YELLOW, 30.0, 15.0, 1.0, 5.0)
    w("r2-permissive-yellow", "R2 permissive clearance (7) is yellow", 7, 30.0, 15.0, 1.0)
    w("r3-red-warn", "R3 red: 100 < 10 x 12: warn", _RED, 100.0, 10.0, 12.0)
    w("r3-red-clear", "R3 red: 100 < 80 is false", _RED, 100.0, 10.0, 8.0)
    w("r3-red-equal", "R3 red: d = v t exactly: no warning (strict)", _RED, 100.0, 10.0, 10.0)
    w("r3-red-ignores-t-y", "R3 red: t_y unused", _RED, 100.0, 10.0, 8.0, 5.0)
    w("r3-pre-movement", "R3 pre-movement (4) is red", 4, 100.0, 10.0, 12.0)
    w(
        "r3-creeping",
        "R3 creeping 0.01 m/s far from the line on red: no warning",
        _RED,
        100.0,
        0.01,
        12.0,
    )
    w("r4-at-rest-green", "R4 at rest on green: never warned", _GREEN, 100.0, 0.0, 5.0, 3.0)
    w("r4-at-rest-red", "R4 at rest on red", _RED, 100.0, 0.0, 12.0)
    w("r5-at-line-red", "R5 at the line (d = 0) on red", _RED, 0.0, 10.0, 5.0)
    w("r5-past-line-red", "R5 past the line (d < 0) on red", _RED, -5.0, 10.0, 5.0)
    w("r5-past-line-green", "R5 past the line on green", _GREEN, -5.0, 10.0, 5.0)
    for phase, color in ((_GREEN, "green"), (_YELLOW, "yellow"), (_RED, "red")):
        w(f"r6-unknown-{color}", f"R6 unknown remaining time on {color}", phase, 100.0, 10.0, None)
    w("r7-stale-green", "R7 stale (-1 s) on green: no warning", _GREEN, 100.0, 10.0, -1.0, 3.0)
    w("r7-stale-red", "R7 stale (-0.5 s) on red", _RED, 1.0, 10.0, -0.5)
    w("r7-zero-red", "remaining 0 on red (not stale): 1 < 0 is false", _RED, 1.0, 10.0, 0.0)
    w("r7-zero-green", "remaining 0 on green (not stale): 1 > 0: warn", _GREEN, 1.0, 10.0, 0.0)
    w("r8-indefinite-green", "R8 indefinite green: no warning", _GREEN, 100.0, 10.0, "inf")
    w("r8-indefinite-yellow", "R8 indefinite yellow: no warning", _YELLOW, 100.0, 10.0, "inf")
    w("r8-indefinite-red", "R8 indefinite red, moving: warn", _RED, 100.0, 10.0, "inf")
    w(
        "r8-indefinite-red-at-rest",
        "R8 indefinite red, at rest: no warning",
        _RED,
        100.0,
        0.0,
        "inf",
    )
    for phase, what in (
        (0, "unavailable"),
        (1, "dark"),
        (2, "flashing red"),
        (9, "flashing yellow"),
    ):
        w(f"r9-phase-{phase}", f"R9 {what} ({phase}): no timed phase", phase, 100.0, 10.0, 5.0)
    w("r10-negative-speed", "R10 negative speed is refused", _RED, 100.0, -1.0, 5.0, error=True)
    w("r10-nan-distance", "R10 NaN distance is refused", _RED, "nan", 10.0, 5.0, error=True)
    w("r10-inf-distance", "R10 infinite distance is refused", _RED, "inf", 10.0, 5.0, error=True)
    w("r10-inf-speed", "R10 infinite speed is refused", _RED, 100.0, "inf", 5.0, error=True)
    w("r10-nan-remaining", "R10 NaN remaining is refused", _RED, 100.0, 10.0, "nan", error=True)
    w(
        "r10-minus-inf-remaining",
        "R10 -inf remaining is refused",
        _RED,
        100.0,
        10.0,
        "-inf",
        error=True,
    )
    w(
        "r10-negative-yellow",
        "R10 negative yellow is refused",
        _GREEN,
        100.0,
        10.0,
        5.0,
        -1.0,
        error=True,
    )
    w("r10-phase-10", "R10 MovementPhaseState 10 does not exist", 10, 100.0, 10.0, 5.0, error=True)

    def a(
        name: str,
        what: str,
        phase: int,
        d: float,
        v: float,
        rem: JsonValue,
        y: float = 0.0,
        t_r: float = 1.0,
        dec: float = 3.048,
        *,
        error: bool = False,
    ) -> None:
        b.add(
            name,
            what,
            "rlvw_assessment",
            {
                "phase_state": phase,
                "distance_m": d,
                "speed_mps": v,
                "remaining_s": rem,
                "yellow_s": y,
                "reaction_time_s": t_r,
                "decel_mps2": dec,
            },
            error=error,
        )

    a(
        "r12-dilemma",
        "R12 yellow, 15 m/s, 30 m, 1 s left: warned, 51.9 m to stop: dilemma",
        _YELLOW,
        30.0,
        15.0,
        1.0,
    )
    a(
        "r12-must-stop",
        "R12 yellow, 15 m/s, 60 m, 1 s left: warned, can stop",
        _YELLOW,
        60.0,
        15.0,
        1.0,
    )
    a(
        "r12-option",
        "R12 yellow, 10 m/s, 30 m, 4 s left: clears and can stop",
        _YELLOW,
        30.0,
        10.0,
        4.0,
    )
    a(
        "r12-must-go",
        "R12 yellow, 15 m/s, 20 m, 2 s left: clears, cannot stop",
        _YELLOW,
        20.0,
        15.0,
        2.0,
    )
    a(
        "r11-stop-exactly",
        "R11 stopping distance equal to d: can stop",
        _RED,
        25.0,
        10.0,
        20.0,
        0.0,
        0.5,
        2.5,
    )
    a(
        "r12-red-must-stop",
        "R12 red, 10 m/s, 100 m, 12 s left: warned, can stop",
        _RED,
        100.0,
        10.0,
        12.0,
    )
    a(
        "r12-green-option",
        "R12 green, 10 m/s, 40 m, 10 s left: option",
        _GREEN,
        40.0,
        10.0,
        10.0,
        3.0,
    )
    a("r12-na-at-rest", "R12 at rest: not applicable", _RED, 50.0, 0.0, 10.0)
    a("r12-na-past-line", "R12 past the line: not applicable", _YELLOW, -1.0, 10.0, 1.0)
    a("r12-na-unknown", "R12 unknown timing: not applicable", _GREEN, 50.0, 10.0, None)
    a("r12-na-stale", "R12 stale timing: not applicable", _GREEN, 50.0, 10.0, -2.0)
    a("r12-na-dark", "R12 dark: not applicable", 1, 50.0, 10.0, 5.0)
    a(
        "r12-custom-reaction",
        "R11 reaction 2 s, decel 5 m/s2",
        _YELLOW,
        60.0,
        15.0,
        1.0,
        0.0,
        2.0,
        5.0,
    )
    a("r12-indefinite-red", "R12 indefinite red, moving: must stop", _RED, 100.0, 5.0, "inf")
    a("zero-decel", "deceleration 0 is refused", _RED, 100.0, 10.0, 5.0, 0.0, 1.0, 0.0, error=True)
    a(
        "negative-reaction",
        "negative reaction time is refused",
        _RED,
        100.0,
        10.0,
        5.0,
        0.0,
        -0.1,
        error=True,
    )


# ---------------------------------------------------------------------------------------
# glosa
# ---------------------------------------------------------------------------------------

_ROBUST: Final[JsonObject] = {
    "timing": "robust",
    "use_acceleration": True,
    "accel_mps2": 1.0,
    "decel_mps2": 1.5,
    "min_advisory_speed_mps": 5.0,
    "standstill_speed_mps": 0.5,
    "near_line_m": 30.0,
}
_PAPER: Final[JsonObject] = {**_ROBUST, "timing": "min-end-time", "use_acceleration": False}
_ROBUST_CONSTANT: Final[JsonObject] = {**_ROBUST, "use_acceleration": False}


def _glosa(b: _Builder) -> None:
    def g(
        name: str,
        what: str,
        phase: int,
        d: JsonValue,
        v: JsonValue,
        *,
        limit: JsonValue = 13.9,
        min_end: JsonValue = None,
        max_end: JsonValue = None,
        likely: JsonValue = None,
        conf: JsonValue = None,
        next_green: JsonValue = None,
        yellow: JsonValue = None,
        red: JsonValue = None,
        green: JsonValue = None,
        options: JsonObject = _ROBUST,
        error: bool = False,
    ) -> None:
        b.add(
            name,
            what,
            "glosa_advice",
            {
                "phase_state": phase,
                "distance_m": d,
                "speed_mps": v,
                "speed_limit_mps": limit,
                "min_end_s": min_end,
                "max_end_s": max_end,
                "likely_end_s": likely,
                "likely_confidence": conf,
                "next_green_s": next_green,
                "yellow_s": yellow,
                "red_s": red,
                "green_s": green,
                "options": dict(options),
            },
            error=error,
        )

    for phase, what in (
        (0, "unavailable"),
        (1, "dark"),
        (2, "flashing red"),
        (9, "flashing yellow"),
    ):
        g(f"g1-phase-{phase}", f"G1 {what}: SIGNAL_NOT_TIMED", phase, 100.0, 10.0, min_end=10.0)
    g("g2-at-line", "G2 d = 0 on green: PAST_STOP_LINE", _GREEN, 0.0, 10.0, min_end=10.0)
    g("g2-past-line-red", "G2 past the line on red", _RED, -3.0, 10.0, min_end=10.0)
    g(
        "g3-red-warned-band",
        "G3 red, warned (100 < 150), robust band avoids the red",
        _RED,
        100.0,
        15.0,
        min_end=10.0,
        max_end=12.0,
        green=30.0,
    )
    g(
        "g3-red-warned-band-paper",
        "G3 red, warned, paper band [5, 10]",
        _RED,
        100.0,
        15.0,
        min_end=10.0,
        green=30.0,
        options=_PAPER,
    )
    g(
        "g4-red-warned-no-band",
        "G4 red, warned, green window too late for v_min",
        _RED,
        100.0,
        15.0,
        min_end=100.0,
        max_end=100.0,
        green=1.0,
    )
    g(
        "g4-red-warned-stale-next-green",
        "G4 red, warned, next green in the past: TIMING_STALE",
        _RED,
        100.0,
        15.0,
        min_end=10.0,
        next_green=-1.0,
    )
    g(
        "g4-red-creeping",
        "G4 before G5: 0.3 m/s, 2 m, 60 s of red is warned",
        _RED,
        2.0,
        0.3,
        min_end=60.0,
        max_end=60.0,
    )
    g(
        "g4-red-indefinite",
        "G4 red indefinite, moving: warned, no band, green 'inf'",
        _RED,
        100.0,
        10.0,
        min_end="inf",
    )
    g("g5-waiting", "G5 at rest 10 m before the line on red", _RED, 10.0, 0.0, min_end=20.0)
    g(
        "g5-waiting-edges",
        "G5 at 0.5 m/s and 30 m (both edges included)",
        _RED,
        30.0,
        0.5,
        min_end=20.0,
        max_end=25.0,
    )
    g("g5-waiting-unknown", "G5 at rest on red, timing unknown: time to green -1", _RED, 10.0, 0.0)
    g("g6-stationary-green", "G6 at rest near the line on green", _GREEN, 20.0, 0.2, min_end=10.0)
    g("g7-unknown-green", "G7 green, minEndTime unknown", _GREEN, 100.0, 10.0)
    g(
        "g7-yellow-no-red",
        "G7 yellow without next green or red duration",
        _YELLOW,
        100.0,
        10.0,
        min_end=3.0,
    )
    g("g8-stale-green", "G8 green, minEndTime 1 s in the past", _GREEN, 100.0, 10.0, min_end=-1.0)
    g(
        "g8-stale-next-green-yellow",
        "G8 yellow, next green 0.5 s in the past",
        _YELLOW,
        100.0,
        10.0,
        min_end=3.0,
        next_green=-0.5,
    )
    g(
        "g8-stale-next-green-red",
        "G8 red, not warned, next green in the past",
        _RED,
        200.0,
        5.0,
        min_end=10.0,
        next_green=-2.0,
    )
    g(
        "g9-green-paper",
        "G9 paper scenario 2: green, 120 m, 4 m/s, 12 s: [10, 13.9]",
        _GREEN,
        120.0,
        4.0,
        min_end=12.0,
        options=_PAPER,
    )
    g(
        "g9-green-paper-vmin",
        "G9 paper, green, 50 m, 20 s: band from v_min",
        _GREEN,
        50.0,
        10.0,
        min_end=20.0,
        options=_PAPER,
    )
    g(
        "g9-green-paper-indefinite",
        "G9 paper, indefinite green: [v_min, limit]",
        _GREEN,
        100.0,
        10.0,
        min_end="inf",
        options=_PAPER,
    )
    g(
        "g10-red-paper",
        "G10 paper red, 200 m at 5 m/s, green [30, 50]",
        _RED,
        200.0,
        5.0,
        min_end=30.0,
        green=20.0,
        options=_PAPER,
    )
    g(
        "g10-yellow-paper",
        "G10 paper yellow, green [23, 48] after a 20 s red",
        _YELLOW,
        200.0,
        10.0,
        min_end=3.0,
        red=20.0,
        green=25.0,
        options=_PAPER,
    )
    g(
        "g10-red-paper-open",
        "G10 paper red, unknown green duration: open window",
        _RED,
        200.0,
        5.0,
        min_end=30.0,
        options=_PAPER,
    )
    g(
        "g11-green-robust",
        "G11 green, every end time: [0, minEnd] with acceleration",
        _GREEN,
        100.0,
        10.0,
        min_end=15.0,
        max_end=20.0,
        likely=18.0,
        conf=0.9,
    )
    g(
        "g11-red-robust",
        "G11 red, every end time: [maxEnd, minEnd + g]",
        _RED,
        200.0,
        8.0,
        min_end=20.0,
        max_end=25.0,
        green=30.0,
    )
    g(
        "g11-yellow-robust",
        "G11 yellow: [maxEnd + r, minEnd + r + g]",
        _YELLOW,
        250.0,
        12.0,
        min_end=3.0,
        max_end=4.0,
        red=15.0,
        green=20.0,
        yellow=4.0,
    )
    g(
        "g11-red-robust-constant",
        "G11 red, constant speed",
        _RED,
        200.0,
        8.0,
        min_end=20.0,
        max_end=25.0,
        green=30.0,
        options=_ROBUST_CONSTANT,
    )
    g(
        "g12-red-likely",
        "G12 red, every-end-time window empty: likelyTime band",
        _RED,
        200.0,
        8.0,
        min_end=20.0,
        max_end=60.0,
        likely=25.0,
        conf=0.85,
        green=10.0,
    )
    g(
        "g12-green-likely",
        "G12 green, minEnd too soon, likelyTime reachable",
        _GREEN,
        150.0,
        10.0,
        min_end=5.0,
        max_end=20.0,
        likely=14.0,
        conf=0.7,
    )
    g(
        "g13-red-next-green",
        "G13 red with next green 12 s, green 20 s",
        _RED,
        150.0,
        10.0,
        min_end=5.0,
        next_green=12.0,
        green=20.0,
    )
    g(
        "g13-yellow-next-green",
        "G13 yellow with next green 10 s, open green",
        _YELLOW,
        150.0,
        12.0,
        min_end=2.0,
        next_green=10.0,
    )
    g("g14-green-unreachable", "G14 green, 300 m in 5 s: no band", _GREEN, 300.0, 10.0, min_end=5.0)
    g(
        "g15-green-following-green",
        "G15 green, 300 m in 5 s, following green in 40 s for 20 s: its band",
        _GREEN,
        300.0,
        10.0,
        min_end=5.0,
        next_green=40.0,
        green=20.0,
    )
    g(
        "g15-green-following-green-paper",
        "G15 paper, green, 300 m in 5 s, following green in 40 s for 20 s",
        _GREEN,
        300.0,
        10.0,
        min_end=5.0,
        next_green=40.0,
        green=20.0,
        options=_PAPER,
    )
    g(
        "g14-limit-below-vmin",
        "G14 paper, red, speed limit 4 < v_min 5: no band",
        _RED,
        200.0,
        5.0,
        limit=4.0,
        min_end=30.0,
        options=_PAPER,
    )
    g(
        "g14-red-robust-no-max-end",
        "G14 robust, red without maxEndTime or likelyTime: no window",
        _RED,
        200.0,
        5.0,
        min_end=30.0,
    )
    g(
        "g14-green-paper",
        "G14 paper, green, 300 m in 5 s",
        _GREEN,
        300.0,
        10.0,
        min_end=5.0,
        options=_PAPER,
    )
    g(
        "limit-clamps-band",
        "G9 paper: d / minEnd above the limit is clamped",
        _GREEN,
        50.0,
        10.0,
        min_end=2.0,
        limit=30.0,
        options=_PAPER,
    )
    g(
        "invalid-max-before-min",
        "maxEndTime before minEndTime is refused",
        _GREEN,
        100.0,
        10.0,
        min_end=10.0,
        max_end=5.0,
        error=True,
    )
    g(
        "invalid-likely-before-min",
        "likelyTime before minEndTime is refused",
        _GREEN,
        100.0,
        10.0,
        min_end=10.0,
        likely=5.0,
        error=True,
    )
    g(
        "invalid-likely-after-max",
        "likelyTime after maxEndTime is refused",
        _GREEN,
        100.0,
        10.0,
        min_end=10.0,
        max_end=12.0,
        likely=15.0,
        error=True,
    )
    g(
        "invalid-negative-speed",
        "negative speed is refused",
        _GREEN,
        100.0,
        -1.0,
        min_end=10.0,
        error=True,
    )
    g(
        "invalid-zero-limit",
        "speed limit 0 is refused",
        _GREEN,
        100.0,
        10.0,
        limit=0.0,
        min_end=10.0,
        error=True,
    )
    g(
        "invalid-confidence",
        "confidence 1.5 is refused",
        _GREEN,
        100.0,
        10.0,
        min_end=10.0,
        likely=10.0,
        conf=1.5,
        error=True,
    )
    g(
        "invalid-zero-green",
        "green duration 0 is refused",
        _RED,
        100.0,
        10.0,
        min_end=10.0,
        green=0.0,
        error=True,
    )
    g(
        "invalid-nan-distance",
        "NaN distance is refused",
        _GREEN,
        "nan",
        10.0,
        min_end=10.0,
        error=True,
    )

    def band(
        name: str,
        what: str,
        d: float,
        v: float,
        t_a: JsonValue,
        t_b: JsonValue,
        limit: float,
        options: JsonObject,
    ) -> None:
        b.add(
            name,
            what,
            "glosa_band",
            {
                "distance_m": d,
                "speed_mps": v,
                "window_start_s": t_a,
                "window_end_s": t_b,
                "speed_limit_mps": limit,
                "options": dict(options),
            },
        )

    band(
        "constant",
        "200 m, green [10, 40], constant speed: [5, 20]",
        200.0,
        10.0,
        10.0,
        40.0,
        25.0,
        _PAPER,
    )
    band(
        "acceleration",
        "200 m, green [10, 40], with acceleration",
        200.0,
        10.0,
        10.0,
        40.0,
        25.0,
        _ROBUST,
    )
    band(
        "accelerate-to-limit",
        "window from 0: the limit, reached while accelerating",
        300.0,
        5.0,
        0.0,
        30.0,
        13.9,
        _ROBUST,
    )
    band(
        "slow-down",
        "slow down from 15 m/s for a late window",
        150.0,
        15.0,
        20.0,
        40.0,
        13.9,
        _ROBUST,
    )
    band(
        "line-during-braking",
        "arrives during braking, before the window: no band",
        20.0,
        15.0,
        2.0,
        10.0,
        13.9,
        _ROBUST,
    )
    band(
        "empty-window",
        "window end before start: no band (-1)",
        200.0,
        10.0,
        40.0,
        10.0,
        25.0,
        _PAPER,
    )
    band("window-end-zero", "window [0, 0]: no band", 200.0, 10.0, 0.0, 0.0, 25.0, _PAPER)
    band("open-window", "window [10, inf]", 200.0, 10.0, 10.0, "inf", 25.0, _PAPER)


# ---------------------------------------------------------------------------------------
# The files
# ---------------------------------------------------------------------------------------


def _provenance(generated_on: str, editions: tuple[str, ...]) -> Provenance:
    from glosa_core import __version__

    return Provenance(
        format_version=VECTOR_FORMAT_VERSION,
        glosa_core_version=__version__,
        numpy_version=np.__version__,
        pyproj_version=pyproj.__version__,
        proj_version=pyproj.proj_version_str,
        j2735_editions=editions,
        generated_on=generated_on,
    )


def build_vector_files(*, generated_on: str, example_map: MapData) -> tuple[VectorFile, ...]:
    """The conformance vectors, one file per area (in :data:`AREAS` order).

    Parameters
    ----------
    generated_on : str
        The generation date for the provenance header (ISO 8601, e.g. ``"2026-12-12"``),
        passed in by the caller: the generator reads no clock.
    example_map : MapData
        The built-in example MAP (``glosa_core/data/example_map.jer.json`` read with
        :func:`~glosa_core.readers.read_map`); its first intersection is matched against.

    Returns
    -------
    tuple of VectorFile

    Raises
    ------
    InvalidInputError
        If a case declared as refused is accepted by glosa_core, or the reverse.

    Examples
    --------
    >>> from glosa_core.vectors.io import read_example_map
    >>> files = build_vector_files(generated_on="2026-12-12", example_map=read_example_map())
    >>> [f.file_name for f in files]  # doctest: +NORMALIZE_WHITESPACE
    ['timemark.v1.json', 'geometry.v1.json', 'lanematch.v1.json', 'rlvw.v1.json',
     'glosa.v1.json']
    """
    if not isinstance(example_map, MapData):
        raise InvalidInputError("example_map", "a MapData", example_map)
    if not isinstance(generated_on, str) or not generated_on:
        raise InvalidInputError("generated_on", "a non-empty date string", generated_on)
    example = example_map.intersections[0]
    both = ("2016", "2023")
    builders = {area: _Builder(area=area) for area in AREAS}
    _timemark(builders["timemark"])
    _geometry(builders["geometry"])
    _lanematch(builders["lanematch"], example)
    _rlvw(builders["rlvw"])
    _glosa(builders["glosa"])
    return tuple(
        VectorFile(
            area=area,
            provenance=_provenance(generated_on, both),
            fields={"error": _ERROR_FIELD, **_FIELDS[area]},
            maps=dict(builders[area].maps),
            cases=tuple(builders[area].cases),
        )
        for area in AREAS
    )
