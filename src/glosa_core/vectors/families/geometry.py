"""The ``geometry`` family: node offsets, lane placement, the local frame."""

from __future__ import annotations

from typing import Final

from glosa_core.vectors.families._common import Builder, field_spec
from glosa_core.vectors.families.maps import REF, placement_geometry, synthetic_geometry
from glosa_core.vectors.model import FieldSpec, JsonObject, JsonValue
from glosa_core.vectors.reference import geometry_to_json

__all__ = ["FIELDS", "build"]

_REF_LAT: Final = REF.lat_e7
_REF_LON: Final = REF.lon_e7

FIELDS: Final[dict[str, FieldSpec]] = {
    "xy_m": field_spec("m", "[[east, north], ...] node positions in the local frame"),
    "status": field_spec("-", "PlacementStatus value"),
    "width_m": field_spec("m", "lane width at each node"),
    "elevation_m": field_spec("m", "elevation at each node above the ellipsoid (-1: unknown)"),
    "east_m": field_spec("m", "east in the local frame", minus_one=False),
    "north_m": field_spec("m", "north in the local frame", minus_one=False),
    "up_m": field_spec("m", "height difference to the reference point", minus_one=False),
    "lat_deg": field_spec("deg", "latitude", minus_one=False),
    "lon_deg": field_spec("deg", "longitude", minus_one=False),
    "h_m": field_spec("m", "height above the ellipsoid", minus_one=False),
}
"""The output fields of ``geometry.v1.json`` (unit, meaning, "not applicable")."""


def build(b: Builder) -> None:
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

    # Issue 15: a node-LatLon after XY nodes, a computed lane of a computed lane, the
    # other not-placed statuses, negative running widths, an unknown reference elevation.
    b.maps["placement"] = geometry_to_json(placement_geometry())
    b.maps["placement-no-elevation"] = geometry_to_json(
        placement_geometry(ref_elevation_known=False)
    )
    corner_cases = [
        ("placement", 1, "latlon-after-xy", "XY, XY, node-LatLon, XY: the XY sum restarts"),
        ("placement", 2, "computed-of-computed", "computed from a computed lane: not placed"),
        ("placement", 3, "computed-once", "computed from a node lane: placed"),
        ("placement", 4, "negative-running-width", "running width -34 cm, then +66 cm"),
        ("placement", 5, "missing-reference", "computed from a lane the MAP lacks"),
        ("placement", 6, "reference-not-placed", "computed from a lane with an unknown offset"),
        ("placement-no-elevation", 4, "unknown-ref-elevation", "no reference elevation"),
        ("placement-no-elevation", 1, "unknown-ref-elevation-latlon", "no elevation, LatLon"),
    ]
    for map_name, lane_id, name, what in corner_cases:
        b.add(
            name,
            f"{map_name} lane {lane_id}: {what}",
            "lane_placement",
            {"map": map_name, "lane_id": lane_id},
        )

    ref: JsonObject = {
        "ref_lat_e7": REF.lat_e7,
        "ref_lon_e7": REF.lon_e7,
        "ref_elevation_dm": REF.elevation_dm,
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
                "lat_e7": REF.lat_e7 + dlat,
                "lon_e7": REF.lon_e7 + dlon,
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
            "lat_e7": REF.lat_e7 + 5000,
            "lon_e7": REF.lon_e7,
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
    b.add(
        "plane-unknown",
        'plane "geoid" is not a plane ("ellipsoid", "reference-elevation"): refused',
        "local_frame_to_enu",
        {**ref, "plane": "geoid", "lat_e7": _REF_LAT, "lon_e7": _REF_LON, "elevation_dm": None},
        error=True,
    )
    b.add(
        "empty",
        "an empty offset list is refused (a lane has at least one node)",
        "node_offsets_to_enu",
        {"offsets_cm": []},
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
