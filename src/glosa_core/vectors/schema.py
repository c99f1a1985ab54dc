"""JSON Schemas of the vector files and of the results file, and the input table behind
them (pure).

:data:`FUNCTION_INPUTS` names every input of every vector function with its JSON type and
unit; the vector-file schema (:func:`vector_file_schema`) is built from it, and the strict
reader (:func:`~glosa_core.vectors.model.vector_file_from_json`) refuses a case whose
inputs differ from it, so the table, the schema and the reader cannot drift apart.
``glosa-core vectors export`` writes both schemas beside the vector files.

Inputs of refused cases may hold values the function refuses (``"nan"`` distances,
phase state 10, ``lane_filter`` ``"egress"``): the schemas give the accepted values in
each description and constrain only the JSON type.
"""

from __future__ import annotations

from typing import Final

from glosa_core.mapdata import LaneType, NodeKind
from glosa_core.vectors.model import (
    RESULTS_FORMAT,
    VECTOR_FORMAT,
    VECTOR_FORMAT_VERSION,
    JsonObject,
    JsonValue,
)

__all__ = [
    "FUNCTION_INPUTS",
    "MAP_KEYS",
    "RESULTS_SCHEMA_FILE",
    "VECTOR_SCHEMA_FILE",
    "results_schema",
    "vector_file_schema",
]

VECTOR_SCHEMA_FILE: Final = f"vectors.v{VECTOR_FORMAT_VERSION}.schema.json"
RESULTS_SCHEMA_FILE: Final = f"results.v{VECTOR_FORMAT_VERSION}.schema.json"

_NUM: Final[JsonObject] = {"$ref": "#/$defs/number"}
_INT: Final[JsonObject] = {"type": "integer"}
_EDITION = '"2016" or "2023" (J2735 edition whose TimeMark semantics apply)'

# name -> (JSON type key, description with unit). Types: number ("inf"/"-inf"/"nan" too),
# integer, string, boolean, object, array; "|null" where null (unknown / absent) is allowed.
_Inputs = dict[str, tuple[str, str]]
_FRAME_REF: Final[_Inputs] = {
    "ref_lat_e7": ("integer", "reference latitude, 1e-7 degree"),
    "ref_lon_e7": ("integer", "reference longitude, 1e-7 degree"),
    "ref_elevation_dm": ("integer|null", "reference elevation, 0.1 m (null: unknown, 0 m)"),
    "plane": ("string", '"ellipsoid" or "reference-elevation"'),
}
_OPTIONS: Final = ("object", "GlosaOptions, every field explicit (#/$defs/glosa_options)")
_PHASE: Final = ("integer", "MovementPhaseState code 0..9")
FUNCTION_INPUTS: Final[dict[str, _Inputs]] = {
    "time_mark_seconds": {
        "mark_ds": ("integer", "TimeMark, 0.1 s"),
        "edition": ("string", _EDITION),
    },
    "seconds_until": {
        "mark_ds": ("integer", "TimeMark, 0.1 s"),
        "now_s": ("number", "now, s since the top of the UTC hour, [0, 3601)"),
        "edition": ("string", _EDITION),
        "past_tolerance_s": ("number", "s, [0, 1800]"),
    },
    "seconds_since": {
        "mark_ds": ("integer", "TimeMark (startTime), 0.1 s"),
        "now_s": ("number", "now, s since the top of the UTC hour, [0, 3601)"),
        "edition": ("string", _EDITION),
        "future_tolerance_s": ("number", "s, [0, 1800]"),
    },
    "encode_time_mark": {
        "seconds_from_now": ("number", "s, [-3600, 3600) (>= 3600: 2016 mark 36000)"),
        "now_s": ("number", "now, s since the top of the UTC hour, [0, 3600)"),
        "edition": ("string", _EDITION),
    },
    "message_time_unix": {
        "moy": ("integer|null", "MinuteOfTheYear, min, 0..527040 (527040: not sent)"),
        "timestamp_ms": ("integer|null", "DSecond, ms, 0..60999 or 65535 (not sent)"),
        "receive_unix_s": ("number", "receive time, UNIX s (UTC), years 1970..2999"),
        "clock_skew_s": ("number", "s, [0, 30]"),
    },
    "node_offsets_to_enu": {
        "offsets_cm": ("array", "[[x_cm, y_cm], ...] integer cm, node 0 from the reference")
    },
    "lane_placement": {
        "map": ("string", "a key of the file's maps"),
        "lane_id": ("integer", "a lane of that MAP"),
    },
    "local_frame_to_enu": {
        **_FRAME_REF,
        "lat_e7": ("integer", "latitude, 1e-7 degree"),
        "lon_e7": ("integer", "longitude, 1e-7 degree"),
        "elevation_dm": ("integer|null", "elevation, 0.1 m (null: unknown, up 0)"),
    },
    "local_frame_from_enu": {
        **_FRAME_REF,
        "east_m": ("number", "m"),
        "north_m": ("number", "m"),
        "up_m": ("number", "m"),
    },
    "match_lane": {
        "map": ("string", "a key of the file's maps"),
        "search_radius_m": ("number", "m, > 0 (the compile-time search radius)"),
        "east_m": ("number", "m, local frame"),
        "north_m": ("number", "m, local frame"),
        "heading_deg": ("number|null", "deg clockwise from north, [0, 360) (null: unknown)"),
        "lane_filter": ("string", '"ingress" or "all"'),
        "heading_tolerance_deg": ("number", "deg, [0, 180]"),
        "width_factor": ("number", "> 0, times the lane width"),
        "ambiguity_margin_m": ("number", "m, >= 0"),
    },
    "match_lane_closest_node": {
        "map": ("string", "a key of the file's maps"),
        "east_m": ("number", "m, local frame"),
        "north_m": ("number", "m, local frame"),
        "lane_filter": ("string", '"ingress" or "all"'),
    },
    "rlvw_warning": {
        "phase_state": _PHASE,
        "distance_m": ("number", "m along the lane to the stop line"),
        "speed_mps": ("number", "m/s, >= 0"),
        "remaining_s": ("number|null", "s until the phase ends (null: unknown)"),
        "yellow_s": ("number", "s, >= 0"),
    },
    "rlvw_assessment": {
        "phase_state": _PHASE,
        "distance_m": ("number", "m along the lane to the stop line"),
        "speed_mps": ("number", "m/s, >= 0"),
        "remaining_s": ("number|null", "s until the phase ends (null: unknown)"),
        "yellow_s": ("number", "s, >= 0"),
        "reaction_time_s": ("number", "s, >= 0"),
        "decel_mps2": ("number", "m/s^2, > 0"),
    },
    "glosa_advice": {
        "phase_state": _PHASE,
        "distance_m": ("number", "m along the lane to the stop line"),
        "speed_mps": ("number", "m/s, >= 0"),
        "speed_limit_mps": ("number", "m/s, > 0"),
        "min_end_s": ("number|null", "s from now (null: unknown)"),
        "max_end_s": ("number|null", "s from now, >= min_end_s"),
        "likely_end_s": ("number|null", "s from now, in [min_end_s, max_end_s]"),
        "likely_confidence": ("number|null", "probability, [0, 1]"),
        "next_green_s": ("number|null", "s from now to the next green"),
        "yellow_s": ("number|null", "s, >= 0"),
        "red_s": ("number|null", "s, >= 0"),
        "green_s": ("number|null", "s, > 0"),
        "options": _OPTIONS,
    },
    "glosa_band": {
        "distance_m": ("number", "m along the lane to the stop line"),
        "speed_mps": ("number", "m/s, >= 0"),
        "window_start_s": ("number", "s from now"),
        "window_end_s": ("number", 's from now ("inf": open)'),
        "speed_limit_mps": ("number", "m/s, > 0"),
        "options": _OPTIONS,
    },
    "time_interval_confidence_probability": {
        "code": ("integer", "TimeIntervalConfidence, 0..15"),
    },
    "evaluate": {
        "maps": (
            "array",
            "MAP intersections received: {map (a key of the file's maps), region, revision,"
            " vehicle_max_speed_002mps (0.02 m/s, null: none), receive_unix_s (UNIX s)}",
        ),
        "spats": (
            "array",
            "SPaTs received, in receive order: {receive_unix_s, moy, intersections: [{"
            "intersection_id, region, revision, status (bit n = 1 << n), moy, timestamp_ms,"
            " states: [{signal_group, events: [{phase_state 0..9, timing: null or"
            " {start_ds, min_end_ds, max_end_ds, likely_ds, confidence, next_ds}}]}]}]}",
        ),
        "fixes": (
            "array",
            "fixes in time order: {time_unix_s, lat_deg, lon_deg, speed_mps, heading_deg"
            " (null: unknown), elevation_m (null), maps, spats (indices of the messages held)}",
        ),
        "config": (
            "object",
            "AppConfig fields the case sets (others: the defaults of docs/porting.md);"
            " glosa: an object of GlosaOptions fields",
        ),
    },
}
"""Every vector function's inputs: JSON type and description (unit, range, values)."""

MAP_KEYS: Final[dict[str, frozenset[str]]] = {
    "map": frozenset({"intersection_id", "ref_point", "lane_width_cm", "lanes"}),
    "ref_point": frozenset({"lat_e7", "lon_e7", "elevation_dm"}),
    "lane": frozenset(
        {"lane_id", "ingress_path", "egress_path", "lane_type", "nodes", "computed", "connections"}
    ),
    "node": frozenset({"kind", "x_cm", "y_cm", "lat_e7", "lon_e7", "d_width_cm", "d_elevation_dm"}),
    "computed": frozenset(
        {"reference_lane_id", "offset_x_cm", "offset_y_cm", "rotate_xy", "scale_x", "scale_y"}
    ),
    "connection": frozenset({"connecting_lane_id", "signal_group", "maneuver"}),
}
"""The keys of each object of a MAP in ``maps`` (all present; see :data:`_MAP_DEFS`)."""


def _typed(kind: str, description: str) -> JsonObject:
    types = kind.split("|")
    alternatives: list[JsonValue] = []
    for t in types:
        if t == "number":
            alternatives.append(_NUM)
        elif t == "null":
            alternatives.append({"type": "null"})
        else:
            alternatives.append({"type": t})
    if len(alternatives) == 1:
        only = alternatives[0]
        assert isinstance(only, dict)
        return {**only, "description": description}
    return {"anyOf": alternatives, "description": description}


def _object(props: dict[str, JsonObject]) -> JsonObject:
    return {
        "type": "object",
        "additionalProperties": False,
        "required": list(props),
        "properties": dict(props),
    }


def _opt_int(description: str) -> JsonObject:
    return _typed("integer|null", description)


_MAP_DEFS: Final[dict[str, JsonObject]] = {
    "map": _object(
        {
            "intersection_id": {**_INT, "description": "IntersectionReferenceID id"},
            "ref_point": {"$ref": "#/$defs/ref_point"},
            "lane_width_cm": _opt_int("default lane width, cm (null: 366 cm)"),
            "lanes": {"type": "array", "items": {"$ref": "#/$defs/lane"}},
        }
    ),
    "ref_point": _object(
        {
            "lat_e7": {**_INT, "description": "1e-7 degree"},
            "lon_e7": {**_INT, "description": "1e-7 degree"},
            "elevation_dm": _opt_int("0.1 m (null: unknown)"),
        }
    ),
    "lane": _object(
        {
            "lane_id": _INT,
            "ingress_path": {"type": "boolean"},
            "egress_path": {"type": "boolean"},
            "lane_type": {"enum": [t.value for t in LaneType]},
            "nodes": {
                "anyOf": [
                    {"type": "array", "items": {"$ref": "#/$defs/node"}},
                    {"type": "null"},
                ],
                "description": "null for a computed lane",
            },
            "computed": {"anyOf": [{"$ref": "#/$defs/computed"}, {"type": "null"}]},
            "connections": {"type": "array", "items": {"$ref": "#/$defs/connection"}},
        }
    ),
    "node": _object(
        {
            "kind": {"enum": [k.value for k in NodeKind]},
            "x_cm": _opt_int("offset east from the previous node, cm (null: unknown)"),
            "y_cm": _opt_int("offset north from the previous node, cm (null: unknown)"),
            "lat_e7": _opt_int("node-LatLon only, 1e-7 degree"),
            "lon_e7": _opt_int("node-LatLon only, 1e-7 degree"),
            "d_width_cm": _opt_int("lane width change from this node on, cm"),
            "d_elevation_dm": _opt_int("elevation change from this node on, 0.1 m"),
        }
    ),
    "computed": _object(
        {
            "reference_lane_id": _INT,
            "offset_x_cm": {**_INT, "description": "cm"},
            "offset_y_cm": {**_INT, "description": "cm"},
            "rotate_xy": _opt_int("1.5 degree units, clockwise"),
            "scale_x": _opt_int("0.05 % units"),
            "scale_y": _opt_int("0.05 % units"),
        }
    ),
    "connection": _object(
        {
            "connecting_lane_id": _INT,
            "signal_group": _opt_int("SignalGroupID"),
            "maneuver": _opt_int("AllowedManeuvers bit string as an integer (bit n = 1 << n)"),
        }
    ),
}


def _glosa_options() -> JsonObject:
    return _object(
        {
            "timing": _typed("string", '"robust" or "min-end-time"'),
            "use_acceleration": _typed("boolean", "accelerate / brake to the band speed"),
            "accel_mps2": _typed("number", "m/s^2, > 0"),
            "decel_mps2": _typed("number", "m/s^2, > 0"),
            "min_advisory_speed_mps": _typed("number", "m/s, > 0"),
            "standstill_speed_mps": _typed("number", "m/s, >= 0"),
            "near_line_m": _typed("number", "m, >= 0"),
        }
    )


def vector_file_schema(functions: tuple[str, ...], areas: tuple[str, ...]) -> JsonObject:
    """The JSON Schema (draft 2020-12) of a vector file.

    >>> s = vector_file_schema(("rlvw_warning",), ("rlvw",))
    >>> s["properties"]["area"], s["additionalProperties"]
    ({'enum': ['rlvw']}, False)
    """
    inputs = {
        f"inputs_{name}": _object({k: _typed(*v) for k, v in FUNCTION_INPUTS[name].items()})
        for name in functions
    }
    case_rules: list[JsonValue] = [
        {
            "if": {"properties": {"function": {"const": name}}},
            "then": {"properties": {"inputs": {"$ref": f"#/$defs/inputs_{name}"}}},
        }
        for name in functions
    ]
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "$id": VECTOR_SCHEMA_FILE,
        "title": "glosa_core conformance vectors, one file per area",
        "type": "object",
        "additionalProperties": False,
        "required": ["provenance", "area", "fields", "maps", "cases"],
        "properties": {
            "provenance": _object(
                {
                    "format": {"const": VECTOR_FORMAT},
                    "format_version": {"const": VECTOR_FORMAT_VERSION},
                    "glosa_core_version": {"type": "string"},
                    "numpy_version": {"type": "string"},
                    "pyproj_version": {"type": "string"},
                    "proj_version": {"type": "string"},
                    "j2735_editions": {"type": "array", "items": {"enum": ["2016", "2023"]}},
                    "generated_on": {"type": "string", "description": "ISO 8601 date"},
                }
            ),
            "area": {"enum": list(areas)},
            "fields": {"type": "object", "additionalProperties": {"$ref": "#/$defs/field"}},
            "maps": {"type": "object", "additionalProperties": {"$ref": "#/$defs/map"}},
            "cases": {"type": "array", "items": {"$ref": "#/$defs/case"}},
        },
        "$defs": {
            "number": {
                "anyOf": [{"type": "number"}, {"enum": ["inf", "-inf", "nan"]}],
                "description": 'a JSON number, or "inf", "-inf", "nan" (JSON has none)',
            },
            "field": _object(
                {
                    "unit": {"type": "string"},
                    "description": {"type": "string"},
                    "not_applicable": {"enum": [-1, None]},
                }
            ),
            "case": {
                **_object(
                    {
                        "id": {"type": "string", "pattern": r"^\S+$"},
                        "description": {"type": "string"},
                        "function": {"enum": list(functions)},
                        "inputs": {"type": "object"},
                        "expected": {"type": "object"},
                        "tolerance": {
                            "type": "object",
                            "additionalProperties": {"type": "number", "minimum": 0},
                        },
                    }
                ),
                "allOf": case_rules,
            },
            "glosa_options": _glosa_options(),
            **_MAP_DEFS,
            **inputs,
        },
    }


def results_schema() -> JsonObject:
    """The JSON Schema (draft 2020-12) of a results file.

    >>> results_schema()["properties"]["format"]
    {'const': 'glosa-core-vector-results'}
    """
    output: JsonObject = {
        "anyOf": [
            {"type": ["number", "string", "boolean", "null"]},
            {"type": "array", "items": {"$ref": "#/$defs/output"}},
        ]
    }
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "$id": RESULTS_SCHEMA_FILE,
        "title": "outputs of an implementation for the glosa_core conformance vectors",
        "type": "object",
        "additionalProperties": False,
        "required": ["format", "format_version", "implementation", "results"],
        "properties": {
            "format": {"const": RESULTS_FORMAT},
            "format_version": {"const": VECTOR_FORMAT_VERSION},
            "implementation": {"type": "string", "description": "name and version"},
            "results": {
                "type": "object",
                "description": "case id -> outputs, encoded as the case's expected",
                "additionalProperties": {
                    "type": "object",
                    "additionalProperties": {"$ref": "#/$defs/output"},
                },
            },
        },
        "$defs": {"output": output},
    }
