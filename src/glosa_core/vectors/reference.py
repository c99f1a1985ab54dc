"""glosa_core as an implementation under test: each vector case's inputs (JSON) in, its
outputs (JSON, encoded as the vectors are) out (pure).

:func:`evaluate_case` is used twice: the generator calls it to write ``expected``, and
``glosa-core vectors run-reference`` calls it on the exported inputs, so the library's own
outputs are checked against the exported files in CI. A port's driver does the same with
its own functions (``docs/porting.md``).
"""

from __future__ import annotations

import enum
from collections.abc import Callable, Mapping
from typing import Final, TypeVar

from glosa_core._check import check_int
from glosa_core.edition import J2735Edition
from glosa_core.errors import InvalidInputError
from glosa_core.frame import HorizontalPlane, LocalFrame
from glosa_core.geometry import (
    CompiledIntersection,
    LaneFilter,
    compile_intersection,
    lane_placement,
    node_offsets_to_enu,
)
from glosa_core.glosa import GlosaOptions, TimingPolicy, glosa_advice, glosa_band
from glosa_core.lanematch import match_lane, match_lane_closest_node
from glosa_core.mapdata import (
    AllowedManeuvers,
    ComputedLane,
    Connection,
    IntersectionGeometry,
    IntersectionReferenceId,
    Lane,
    LaneDirection,
    LaneType,
    Node,
    NodeKind,
    Position3D,
)
from glosa_core.rlvw import rlvw_assessment, rlvw_warning
from glosa_core.signal import (
    MovementPhaseState,
    SignalColor,
    signal_color,
    time_interval_confidence_probability,
)
from glosa_core.timemark import (
    encode_time_mark,
    message_time_unix,
    seconds_since,
    seconds_until,
    time_mark_seconds,
)
from glosa_core.vectors.model import (
    ERROR_INVALID_INPUT,
    JsonObject,
    JsonValue,
    VectorFile,
    decode_float,
    encode_float,
)

__all__ = [
    "REFERENCE_FUNCTIONS",
    "CompiledMaps",
    "Evaluator",
    "evaluate_case",
    "geometry_from_json",
    "geometry_to_json",
    "run_reference",
]

CompiledMaps = dict[tuple[str, float], CompiledIntersection]
"""An explicit cache of compiled MAPs, keyed by (map name, search radius)."""

# ---------------------------------------------------------------------------------------
# Reading inputs
# ---------------------------------------------------------------------------------------


def _num(inputs: Mapping[str, JsonValue], name: str) -> float:
    return decode_float(name, inputs.get(name))


def _opt_num(inputs: Mapping[str, JsonValue], name: str) -> float | None:
    value = inputs.get(name)
    return None if value is None else decode_float(name, value)


def _as_int(name: str, value: JsonValue) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise InvalidInputError(name, "an integer", value)
    return value


def _int(inputs: Mapping[str, JsonValue], name: str) -> int:
    return _as_int(name, inputs.get(name))


def _opt_int(inputs: Mapping[str, JsonValue], name: str) -> int | None:
    return None if inputs.get(name) is None else _int(inputs, name)


def _str(inputs: Mapping[str, JsonValue], name: str) -> str:
    value = inputs.get(name)
    if not isinstance(value, str):
        raise InvalidInputError(name, "a string", value)
    return value


def _bool(inputs: Mapping[str, JsonValue], name: str) -> bool:
    value = inputs.get(name)
    if not isinstance(value, bool):
        raise InvalidInputError(name, "true or false", value)
    return value


def _obj(inputs: Mapping[str, JsonValue], name: str) -> JsonObject:
    value = inputs.get(name)
    if not isinstance(value, dict):
        raise InvalidInputError(name, "an object", value)
    return value


def _list(inputs: Mapping[str, JsonValue], name: str) -> list[JsonValue]:
    value = inputs.get(name)
    if not isinstance(value, list):
        raise InvalidInputError(name, "a list", value)
    return value


_E = TypeVar("_E", bound=enum.Enum)


def _enum(cls: type[_E], inputs: Mapping[str, JsonValue], name: str) -> _E:
    """A string input naming a value of ``cls``; any other value is refused (invalid input,
    never a traceback)."""
    text = _str(inputs, name)
    try:
        return cls(text)
    except ValueError:
        raise InvalidInputError(name, f"one of {[m.value for m in cls]}", text) from None


def _edition(inputs: Mapping[str, JsonValue]) -> J2735Edition:
    text = _str(inputs, "edition")
    try:
        return J2735Edition(text)
    except ValueError:
        raise InvalidInputError("edition", '"2016" or "2023"', text) from None


def _color(inputs: Mapping[str, JsonValue]) -> SignalColor:
    code = check_int("phase_state", inputs.get("phase_state"), 0, len(MovementPhaseState) - 1)
    return signal_color(MovementPhaseState(code))


def _na(value: float | None) -> JsonValue:
    """An output that is never negative: -1 when it does not apply."""
    return -1 if value is None else encode_float(value)


def _signed(value: float | None) -> JsonValue:
    """A signed output: null when it does not apply."""
    return None if value is None else encode_float(value)


def _floats(rows: list[list[float]]) -> JsonValue:
    return [[encode_float(x) for x in row] for row in rows]


# ---------------------------------------------------------------------------------------
# MAPs as JSON (J2735 integer units)
# ---------------------------------------------------------------------------------------


def _node_to_json(node: Node) -> JsonObject:
    return {
        "kind": node.kind.value,
        "x_cm": node.x_cm,
        "y_cm": node.y_cm,
        "lat_e7": node.lat_e7,
        "lon_e7": node.lon_e7,
        "d_width_cm": node.d_width_cm,
        "d_elevation_dm": node.d_elevation_dm,
    }


def _lane_to_json(lane: Lane) -> JsonObject:
    computed: JsonValue = None
    if lane.computed is not None:
        c = lane.computed
        computed = {
            "reference_lane_id": c.reference_lane_id,
            "offset_x_cm": c.offset_x_cm,
            "offset_y_cm": c.offset_y_cm,
            "rotate_xy": c.rotate_xy,
            "scale_x": c.scale_x,
            "scale_y": c.scale_y,
        }
    return {
        "lane_id": lane.lane_id,
        "ingress_path": lane.is_ingress,
        "egress_path": lane.is_egress,
        "lane_type": lane.lane_type.value,
        "nodes": None if lane.nodes is None else [_node_to_json(n) for n in lane.nodes],
        "computed": computed,
        "connections": [
            {
                "connecting_lane_id": c.connecting_lane_id,
                "signal_group": c.signal_group,
                "maneuver": None if c.maneuver is None else int(c.maneuver),
            }
            for c in lane.connections
        ],
    }


def geometry_to_json(geometry: IntersectionGeometry) -> JsonObject:
    """An intersection as the vectors write it: only what geometry and matching use.

    Node ``kind`` is the node-XY choice (or ``node-LatLon``); ``null`` offsets are the
    wire's "unknown"; ``maneuver`` is the AllowedManeuvers bit string as an integer (named
    bit n = ``1 << n``).
    """
    ref = geometry.ref_point
    return {
        "intersection_id": geometry.id.id,
        "ref_point": {"lat_e7": ref.lat_e7, "lon_e7": ref.lon_e7, "elevation_dm": ref.elevation_dm},
        "lane_width_cm": geometry.lane_width_cm,
        "lanes": [_lane_to_json(lane) for lane in geometry.lanes],
    }


def _node_from_json(raw: JsonValue) -> Node:
    if not isinstance(raw, dict):
        raise InvalidInputError("nodes[]", "an object", raw)
    return Node(
        kind=_enum(NodeKind, raw, "kind"),
        x_cm=_opt_int(raw, "x_cm"),
        y_cm=_opt_int(raw, "y_cm"),
        lat_e7=_opt_int(raw, "lat_e7"),
        lon_e7=_opt_int(raw, "lon_e7"),
        d_width_cm=_opt_int(raw, "d_width_cm"),
        d_elevation_dm=_opt_int(raw, "d_elevation_dm"),
    )


def _lane_from_json(raw: JsonValue) -> Lane:
    if not isinstance(raw, dict):
        raise InvalidInputError("lanes[]", "an object", raw)
    direction = LaneDirection(0)
    if _bool(raw, "ingress_path"):
        direction |= LaneDirection.INGRESS_PATH
    if _bool(raw, "egress_path"):
        direction |= LaneDirection.EGRESS_PATH
    nodes = None if raw.get("nodes") is None else tuple(map(_node_from_json, _list(raw, "nodes")))
    computed = None
    if raw.get("computed") is not None:
        c = _obj(raw, "computed")
        computed = ComputedLane(
            reference_lane_id=_int(c, "reference_lane_id"),
            offset_x_cm=_int(c, "offset_x_cm"),
            offset_y_cm=_int(c, "offset_y_cm"),
            rotate_xy=_opt_int(c, "rotate_xy"),
            scale_x=_opt_int(c, "scale_x"),
            scale_y=_opt_int(c, "scale_y"),
        )
    connections = []
    for conn in _list(raw, "connections"):
        if not isinstance(conn, dict):
            raise InvalidInputError("connections[]", "an object", conn)
        maneuver = _opt_int(conn, "maneuver")
        connections.append(
            Connection(
                connecting_lane_id=_int(conn, "connecting_lane_id"),
                signal_group=_opt_int(conn, "signal_group"),
                maneuver=None if maneuver is None else AllowedManeuvers(maneuver),
            )
        )
    return Lane(
        lane_id=_int(raw, "lane_id"),
        direction=direction,
        lane_type=_enum(LaneType, raw, "lane_type"),
        nodes=nodes,
        computed=computed,
        connections=tuple(connections),
    )


def geometry_from_json(raw: JsonObject) -> IntersectionGeometry:
    """The inverse of :func:`geometry_to_json` (for the fields it writes).

    >>> from glosa_core.vectors.generate import synthetic_geometry
    >>> g = synthetic_geometry()
    >>> geometry_from_json(geometry_to_json(g)).lanes == g.lanes
    True
    """
    ref = _obj(raw, "ref_point")
    return IntersectionGeometry(
        id=IntersectionReferenceId(id=_int(raw, "intersection_id")),
        revision=0,
        ref_point=Position3D(
            lat_e7=_int(ref, "lat_e7"),
            lon_e7=_int(ref, "lon_e7"),
            elevation_dm=_opt_int(ref, "elevation_dm"),
        ),
        lanes=tuple(_lane_from_json(lane) for lane in _list(raw, "lanes")),
        lane_width_cm=_opt_int(raw, "lane_width_cm"),
    )


def _compiled(
    inputs: Mapping[str, JsonValue], maps: Mapping[str, JsonValue], cache: CompiledMaps
) -> CompiledIntersection:
    name = _str(inputs, "map")
    radius = _num(inputs, "search_radius_m") if "search_radius_m" in inputs else 6.0
    key = (name, radius)
    if key not in cache:
        raw = maps.get(name)
        if not isinstance(raw, dict):
            raise InvalidInputError("map", f"one of {sorted(maps)}", name)
        cache[key] = compile_intersection(geometry_from_json(raw), search_radius_m=radius)
    return cache[key]


# ---------------------------------------------------------------------------------------
# One evaluator per function
# ---------------------------------------------------------------------------------------

Evaluator = Callable[[JsonObject, Mapping[str, JsonValue], CompiledMaps], JsonObject]
"""One function under test: (inputs, the file's MAPs, compiled-MAP cache) -> outputs."""


def _time_mark_seconds(i: JsonObject, _m: Mapping[str, JsonValue], _c: CompiledMaps) -> JsonObject:
    return {"time_s": _na(time_mark_seconds(_int(i, "mark_ds"), edition=_edition(i)))}


def _seconds_until(i: JsonObject, _m: Mapping[str, JsonValue], _c: CompiledMaps) -> JsonObject:
    t = seconds_until(
        _int(i, "mark_ds"),
        _num(i, "now_s"),
        edition=_edition(i),
        past_tolerance_s=_num(i, "past_tolerance_s"),
    )
    return {"until_s": _signed(t)}


def _seconds_since(i: JsonObject, _m: Mapping[str, JsonValue], _c: CompiledMaps) -> JsonObject:
    t = seconds_since(
        _int(i, "mark_ds"),
        _num(i, "now_s"),
        edition=_edition(i),
        future_tolerance_s=_num(i, "future_tolerance_s"),
    )
    return {"since_s": _signed(t)}


def _encode_time_mark(i: JsonObject, _m: Mapping[str, JsonValue], _c: CompiledMaps) -> JsonObject:
    mark = encode_time_mark(_num(i, "seconds_from_now"), _num(i, "now_s"), edition=_edition(i))
    return {"mark_ds": mark}


def _message_time_unix(i: JsonObject, _m: Mapping[str, JsonValue], _c: CompiledMaps) -> JsonObject:
    t = message_time_unix(
        moy=_opt_int(i, "moy"),
        timestamp_ms=_opt_int(i, "timestamp_ms"),
        receive_unix_s=_num(i, "receive_unix_s"),
        clock_skew_s=_num(i, "clock_skew_s"),
    )
    return {"unix_s": _na(t)}


def _node_offsets(i: JsonObject, _m: Mapping[str, JsonValue], _c: CompiledMaps) -> JsonObject:
    rows = _list(i, "offsets_cm")
    offsets: list[list[int]] = []
    for row in rows:
        if not (isinstance(row, list) and len(row) == 2):
            raise InvalidInputError("offsets_cm[]", "[x_cm, y_cm]", row)
        offsets.append([_as_int("offsets_cm[][0]", row[0]), _as_int("offsets_cm[][1]", row[1])])
    return {"xy_m": _floats(node_offsets_to_enu(offsets).tolist())}


def _lane_placement(i: JsonObject, m: Mapping[str, JsonValue], _c: CompiledMaps) -> JsonObject:
    raw = m.get(_str(i, "map"))
    if not isinstance(raw, dict):
        raise InvalidInputError("map", f"one of {sorted(m)}", i.get("map"))
    geometry = geometry_from_json(raw)
    lane = geometry.lane(_int(i, "lane_id"))
    if lane is None:
        raise InvalidInputError("lane_id", "a lane of the map", i.get("lane_id"))
    p = lane_placement(lane, geometry)
    return {
        "status": p.status.value,
        "xy_m": -1 if p.xy_m is None else _floats(p.xy_m.tolist()),
        "width_m": -1 if p.width_m is None else [encode_float(x) for x in p.width_m.tolist()],
        "elevation_m": -1
        if p.elevation_m is None
        else [encode_float(x) for x in p.elevation_m.tolist()],
    }


def _frame(i: JsonObject) -> LocalFrame:
    elevation_dm = _opt_int(i, "ref_elevation_dm")
    return LocalFrame(
        lat_deg=_int(i, "ref_lat_e7") / 1e7,
        lon_deg=_int(i, "ref_lon_e7") / 1e7,
        h_m=0.0 if elevation_dm is None else elevation_dm / 10.0,
        plane=_enum(HorizontalPlane, i, "plane"),
    )


def _to_enu(i: JsonObject, _m: Mapping[str, JsonValue], _c: CompiledMaps) -> JsonObject:
    elevation_dm = _opt_int(i, "elevation_dm")
    p = _frame(i).to_enu(
        _int(i, "lat_e7") / 1e7,
        _int(i, "lon_e7") / 1e7,
        None if elevation_dm is None else elevation_dm / 10.0,
    )
    return {"east_m": p.east_m, "north_m": p.north_m, "up_m": p.up_m}


def _from_enu(i: JsonObject, _m: Mapping[str, JsonValue], _c: CompiledMaps) -> JsonObject:
    q = _frame(i).from_enu(_num(i, "east_m"), _num(i, "north_m"), _num(i, "up_m"))
    return {"lat_deg": q.lat_deg, "lon_deg": q.lon_deg, "h_m": q.h_m}


def _match_lane(i: JsonObject, m: Mapping[str, JsonValue], c: CompiledMaps) -> JsonObject:
    r = match_lane(
        _compiled(i, m, c),
        _num(i, "east_m"),
        _num(i, "north_m"),
        _opt_num(i, "heading_deg"),
        lane_filter=_enum(LaneFilter, i, "lane_filter"),
        heading_tolerance_deg=_num(i, "heading_tolerance_deg"),
        width_factor=_num(i, "width_factor"),
        ambiguity_margin_m=_num(i, "ambiguity_margin_m"),
    )
    return {
        "status": r.status.name,
        "lane_id": -1 if r.lane_id is None else r.lane_id,
        "runner_up_lane_id": -1 if r.runner_up_lane_id is None else r.runner_up_lane_id,
        "distance_to_stop_m": _na(r.distance_to_stop_m),
        "straight_to_stop_m": _na(r.straight_to_stop_m),
        "lateral_offset_m": _signed(r.lateral_offset_m),
        "heading_error_deg": _signed(r.heading_error_deg),
        "node_index": -1 if r.node_index is None else r.node_index,
        "signal_groups": list(r.signal_groups),
    }


def _closest_node(i: JsonObject, m: Mapping[str, JsonValue], c: CompiledMaps) -> JsonObject:
    r = match_lane_closest_node(
        _compiled(i, m, c),
        _num(i, "east_m"),
        _num(i, "north_m"),
        lane_filter=_enum(LaneFilter, i, "lane_filter"),
    )
    return {
        "status": r.status.name,
        "lane_id": -1 if r.lane_id is None else r.lane_id,
        "node_index": -1 if r.node_index is None else r.node_index,
        "node_distance_m": _na(r.node_distance_m),
        "straight_to_stop_m": _na(r.straight_to_stop_m),
        "signal_groups": list(r.signal_groups),
    }


def _rlvw_warning(i: JsonObject, _m: Mapping[str, JsonValue], _c: CompiledMaps) -> JsonObject:
    w = rlvw_warning(
        _color(i),
        _num(i, "distance_m"),
        _num(i, "speed_mps"),
        _opt_num(i, "remaining_s"),
        _num(i, "yellow_s"),
    )
    return {"warning": w}


def _rlvw_assessment(i: JsonObject, _m: Mapping[str, JsonValue], _c: CompiledMaps) -> JsonObject:
    a = rlvw_assessment(
        _color(i),
        _num(i, "distance_m"),
        _num(i, "speed_mps"),
        _opt_num(i, "remaining_s"),
        _num(i, "yellow_s"),
        reaction_time_s=_num(i, "reaction_time_s"),
        decel_mps2=_num(i, "decel_mps2"),
    )
    return {
        "warning": a.warning,
        "zone": a.zone.value,
        "stopping_distance_m": a.stopping_distance_m,
        "can_stop": a.can_stop,
        "clears": a.clears,
        "time_to_line_s": _na(a.time_to_line_s),
    }


def _options(i: JsonObject) -> GlosaOptions:
    o = _obj(i, "options")
    return GlosaOptions(
        timing=_enum(TimingPolicy, o, "timing"),
        use_acceleration=_bool(o, "use_acceleration"),
        accel_mps2=_num(o, "accel_mps2"),
        decel_mps2=_num(o, "decel_mps2"),
        min_advisory_speed_mps=_num(o, "min_advisory_speed_mps"),
        standstill_speed_mps=_num(o, "standstill_speed_mps"),
        near_line_m=_num(o, "near_line_m"),
    )


def _glosa_advice(i: JsonObject, _m: Mapping[str, JsonValue], _c: CompiledMaps) -> JsonObject:
    a = glosa_advice(
        _color(i),
        _num(i, "distance_m"),
        _num(i, "speed_mps"),
        speed_limit_mps=_num(i, "speed_limit_mps"),
        min_end_s=_opt_num(i, "min_end_s"),
        max_end_s=_opt_num(i, "max_end_s"),
        likely_end_s=_opt_num(i, "likely_end_s"),
        likely_confidence=_opt_num(i, "likely_confidence"),
        next_green_s=_opt_num(i, "next_green_s"),
        yellow_s=_opt_num(i, "yellow_s"),
        red_s=_opt_num(i, "red_s"),
        green_s=_opt_num(i, "green_s"),
        options=_options(i),
    )
    return {
        "state": int(a.state),
        "reason": a.reason.value,
        "min_speed_mps": _na(a.min_speed_mps),
        "max_speed_mps": _na(a.max_speed_mps),
        "time_to_green_s": _na(a.time_to_green_s),
        "window_start_s": _na(a.window_start_s),
        "window_end_s": _na(a.window_end_s),
        "likely_confidence": _na(a.likely_confidence),
        "rlvw_warning": a.rlvw_warning,
    }


def _glosa_band(i: JsonObject, _m: Mapping[str, JsonValue], _c: CompiledMaps) -> JsonObject:
    b = glosa_band(
        _num(i, "distance_m"),
        _num(i, "speed_mps"),
        _num(i, "window_start_s"),
        _num(i, "window_end_s"),
        speed_limit_mps=_num(i, "speed_limit_mps"),
        options=_options(i),
    )
    return {
        "min_speed_mps": -1 if b is None else b.min_speed_mps,
        "max_speed_mps": -1 if b is None else b.max_speed_mps,
    }


def _confidence(i: JsonObject, _m: Mapping[str, JsonValue], _c: CompiledMaps) -> JsonObject:
    return {"likely_confidence": time_interval_confidence_probability(_int(i, "code"))}


def _evaluate(i: JsonObject, m: Mapping[str, JsonValue], c: CompiledMaps) -> JsonObject:
    from glosa_core.vectors.replay import replay_scenario  # it reads MAPs with this module

    return replay_scenario(i, m, c)


REFERENCE_FUNCTIONS: Final[dict[str, Evaluator]] = {
    "time_mark_seconds": _time_mark_seconds,
    "seconds_until": _seconds_until,
    "seconds_since": _seconds_since,
    "encode_time_mark": _encode_time_mark,
    "message_time_unix": _message_time_unix,
    "node_offsets_to_enu": _node_offsets,
    "lane_placement": _lane_placement,
    "local_frame_to_enu": _to_enu,
    "local_frame_from_enu": _from_enu,
    "match_lane": _match_lane,
    "match_lane_closest_node": _closest_node,
    "rlvw_warning": _rlvw_warning,
    "rlvw_assessment": _rlvw_assessment,
    "glosa_advice": _glosa_advice,
    "glosa_band": _glosa_band,
    "time_interval_confidence_probability": _confidence,
    "evaluate": _evaluate,
}
"""The vector ``function`` names and glosa_core's evaluator for each."""


def evaluate_case(
    function: str,
    inputs: JsonObject,
    maps: Mapping[str, JsonValue],
    cache: CompiledMaps | None = None,
    *,
    functions: Mapping[str, Evaluator] | None = None,
) -> JsonObject:
    """glosa_core's outputs for one case, encoded as the vectors write them.

    Parameters
    ----------
    function : str
        A key of :data:`REFERENCE_FUNCTIONS`.
    inputs : dict
        The case's inputs (JSON values).
    maps : mapping
        The vector file's MAPs by name (lane-matching and placement cases).
    cache : dict, optional
        Compiled MAPs to reuse across calls (filled as needed).
    functions : mapping, optional
        Evaluators to use instead of :data:`REFERENCE_FUNCTIONS` (a wrapped reference:
        the tests plant behaviour changes this way and check that the vectors catch them).

    Returns
    -------
    dict
        The outputs; ``{"error": "invalid-input"}`` where glosa_core refuses the inputs
        with :class:`~glosa_core.errors.InvalidInputError`.

    Examples
    --------
    >>> evaluate_case("seconds_until", {"mark_ds": 100, "now_s": 3590.0, "edition": "2016",
    ...               "past_tolerance_s": 60.0}, {})
    {'until_s': 20.0}
    >>> evaluate_case("time_mark_seconds", {"mark_ds": 36002, "edition": "2016"}, {})
    {'error': 'invalid-input'}
    """
    table = REFERENCE_FUNCTIONS if functions is None else functions
    evaluator = table.get(function)
    if evaluator is None:
        raise InvalidInputError("function", f"one of {sorted(table)}", function)
    try:
        return evaluator(inputs, maps, {} if cache is None else cache)
    except InvalidInputError:
        return {"error": ERROR_INVALID_INPUT}


def run_reference(
    files: tuple[VectorFile, ...], *, functions: Mapping[str, Evaluator] | None = None
) -> dict[str, JsonObject]:
    """glosa_core's outputs for every case of ``files``: a results mapping (case id ->
    outputs) for :func:`~glosa_core.vectors.check.check_results`. ``functions`` replaces
    evaluators as in :func:`evaluate_case`.

    >>> from glosa_core.vectors.check import check_results
    >>> from glosa_core.vectors.generate import build_vector_files
    >>> from glosa_core.vectors.io import read_example_map
    >>> files = build_vector_files(generated_on="2026-12-12", example_map=read_example_map())
    >>> check_results(files, run_reference(files)).failed
    0
    """
    out: dict[str, JsonObject] = {}
    for f in files:
        cache: CompiledMaps = {}
        for case in f.cases:
            out[case.id] = evaluate_case(
                case.function, case.inputs, f.maps, cache, functions=functions
            )
    return out
