"""The MAP half of the tree -> model builder (private): ``build_map`` and the lane,
node and connection builders it calls. The tree conventions, the :class:`Dialect` and the
primitive readers are in :mod:`glosa_core.readers._build`."""

from __future__ import annotations

from collections.abc import Mapping

from glosa_core.errors import DecodeError
from glosa_core.mapdata import (
    NODE_XY_BITS,
    AllowedManeuvers,
    ComputedLane,
    Connection,
    IntersectionGeometry,
    Lane,
    LaneDirection,
    LaneSharing,
    MapData,
    Node,
    NodeKind,
    RegulatorySpeedLimit,
)
from glosa_core.readers._build import (
    _E7_PER_DEG,
    _LANE_DIRECTION_BITS,
    _LANE_SHARING_BITS,
    _LANE_TYPE_BITS,
    _LANE_TYPE_BY_KEY,
    _MANEUVER_BITS,
    _NODE_BY_KEY,
    _SIGNAL_GROUP_UNKNOWN,
    _SPEED_LIMIT_BY_KEY,
    Dialect,
    _bits,
    _choice,
    _degrees_to_units,
    _enum,
    _flag,
    _get,
    _int,
    _join,
    _key,
    _make,
    _mapping,
    _ode_degrees,
    _opt_int,
    _opt_name,
    _position,
    _reference_id,
    _req_int,
    _required,
    _seq_of,
)


def _node(value: object, path: str, d: Dialect) -> Node:
    node = _mapping(value, path)
    delta_path = _join(path, "delta")
    alt, inner, alt_path = _choice(_required(node, "delta", path, d), delta_path)
    kind = _NODE_BY_KEY.get(_key(alt))
    if kind is None:
        raise DecodeError(delta_path, "a node-XY1..6 or node-LatLon alternative", alt)
    offset = _mapping(inner, alt_path)
    d_width: int | None = None
    d_elevation: int | None = None
    attributes = _get(node, "attributes", d)
    if attributes is not None:
        attr_path = _join(path, "attributes")
        attr = _mapping(attributes, attr_path)
        d_width = _opt_int(attr, "dWidth", attr_path, -512, 511, d)
        d_elevation = _opt_int(attr, "dElevation", attr_path, -512, 511, d)
    if kind is NodeKind.LAT_LON:
        if d.ode:
            lat = _degrees_to_units(
                _ode_degrees(offset, ("latitude", "lat"), alt_path, "lat", d),
                _join(alt_path, "lat"),
                _E7_PER_DEG,
            )
            lon = _degrees_to_units(
                _ode_degrees(offset, ("longitude", "lon"), alt_path, "lon", d),
                _join(alt_path, "lon"),
                _E7_PER_DEG,
            )
        else:
            lat = _req_int(offset, "lat", alt_path, -900000000, 900000000, d)
            lon = _req_int(offset, "lon", alt_path, -1800000000, 1800000000, d)
        return _make(
            path,
            lambda: Node(
                kind=kind, lat_e7=lat, lon_e7=lon, d_width_cm=d_width, d_elevation_dm=d_elevation
            ),
        )
    half = 1 << (NODE_XY_BITS[kind] - 1)
    x = _req_int(offset, "x", alt_path, -half, half - 1, d)
    y = _req_int(offset, "y", alt_path, -half, half - 1, d)
    # The most negative value of each size means "unknown" (J2735 DE_Offset_B10..B16).
    x_cm = None if x == -half else x
    y_cm = None if y == -half else y
    return _make(
        path,
        lambda: Node(
            kind=kind, x_cm=x_cm, y_cm=y_cm, d_width_cm=d_width, d_elevation_dm=d_elevation
        ),
    )


def _driven_offset(node: Mapping[str, object], name: str, path: str, d: Dialect) -> int:
    value = _required(node, name, path, d)
    field_path = _join(path, name)
    if d.ode and not isinstance(value, Mapping):
        return _int(value, field_path, -32767, 32767, d)
    alt, inner, alt_path = _choice(value, field_path)
    if alt == "small":
        return _int(inner, alt_path, -2047, 2047, d)
    if alt == "large":
        return _int(inner, alt_path, -32767, 32767, d)
    raise DecodeError(field_path, "a small or large alternative", alt)


def _computed(value: object, path: str, d: Dialect) -> ComputedLane:
    node = _mapping(value, path)
    ref = _req_int(node, "referenceLaneId", path, 0, 255, d)
    off_x = _driven_offset(node, "offsetXaxis", path, d)
    off_y = _driven_offset(node, "offsetYaxis", path, d)
    rotate = _opt_int(node, "rotateXY", path, 0, 28799, d)
    scale_x = _opt_int(node, "scaleXaxis", path, -2048, 2047, d)
    scale_y = _opt_int(node, "scaleYaxis", path, -2048, 2047, d)
    return _make(
        path,
        lambda: ComputedLane(
            reference_lane_id=ref,
            offset_x_cm=off_x,
            offset_y_cm=off_y,
            rotate_xy=rotate,
            scale_x=scale_x,
            scale_y=scale_y,
        ),
    )


def _connection(value: object, path: str, d: Dialect) -> Connection:
    node = _mapping(value, path)
    cl_path = _join(path, "connectingLane")
    connecting = _mapping(_required(node, "connectingLane", path, d), cl_path)
    lane = _req_int(connecting, "lane", cl_path, 0, 255, d)
    raw_maneuver = _get(connecting, "maneuver", d)
    maneuver = (
        None
        if raw_maneuver is None
        else _flag(AllowedManeuvers, raw_maneuver, _join(cl_path, "maneuver"), _MANEUVER_BITS, d)
    )
    raw_remote = _get(node, "remoteIntersection", d)
    remote = (
        None
        if raw_remote is None
        else _reference_id(raw_remote, _join(path, "remoteIntersection"), d)
    )
    group = _opt_int(node, "signalGroup", path, 0, 255, d)
    user_class = _opt_int(node, "userClass", path, 0, 255, d)
    connection_id = _opt_int(node, "connectionID", path, 0, 255, d)
    return _make(
        path,
        lambda: Connection(
            connecting_lane_id=lane,
            maneuver=maneuver,
            remote_intersection=remote,
            signal_group=None if group == _SIGNAL_GROUP_UNKNOWN else group,
            user_class=user_class,
            connection_id=connection_id,
        ),
    )


def _lane(value: object, path: str, d: Dialect) -> Lane:
    node = _mapping(value, path)
    lane_id = _req_int(node, "laneID", path, 0, 255, d)
    name = _opt_name(node, "name", path, d)
    ingress = _opt_int(node, "ingressApproach", path, 0, 15, d)
    egress = _opt_int(node, "egressApproach", path, 0, 15, d)
    attr_path = _join(path, "laneAttributes")
    attr = _mapping(_required(node, "laneAttributes", path, d), attr_path)
    direction = _flag(
        LaneDirection,
        _required(attr, "directionalUse", attr_path, d),
        _join(attr_path, "directionalUse"),
        _LANE_DIRECTION_BITS,
        d,
    )
    shared = _flag(
        LaneSharing,
        _required(attr, "sharedWith", attr_path, d, "shareWith"),
        _join(attr_path, "sharedWith"),
        _LANE_SHARING_BITS,
        d,
    )
    type_path = _join(attr_path, "laneType")
    alt, inner, alt_path = _choice(_required(attr, "laneType", attr_path, d), type_path)
    lane_type = _LANE_TYPE_BY_KEY.get(_key(alt))
    if lane_type is None:
        raise DecodeError(type_path, "a LaneTypeAttributes alternative", alt)
    type_names, type_size = _LANE_TYPE_BITS[lane_type]
    type_attributes = _bits(inner, alt_path, type_names, type_size, d)
    raw_maneuvers = _get(node, "maneuvers", d)
    maneuvers = (
        None
        if raw_maneuvers is None
        else _flag(AllowedManeuvers, raw_maneuvers, _join(path, "maneuvers"), _MANEUVER_BITS, d)
    )
    list_path = _join(path, "nodeList")
    nl_alt, nl_inner, nl_path = _choice(_required(node, "nodeList", path, d), list_path)
    nodes: tuple[Node, ...] | None = None
    computed: ComputedLane | None = None
    if nl_alt == "nodes":
        items = _seq_of(nl_inner, nl_path, "NodeXY", d)
        nodes = tuple(_node(item, f"{nl_path}[{i}]", d) for i, item in enumerate(items))
    elif nl_alt == "computed":
        computed = _computed(nl_inner, nl_path, d)
    else:
        raise DecodeError(list_path, "a nodes or computed alternative", nl_alt)
    raw_connections = _get(node, "connectsTo", d)
    connections: tuple[Connection, ...] = ()
    if raw_connections is not None:
        c_path = _join(path, "connectsTo")
        items = _seq_of(raw_connections, c_path, "Connection", d)
        connections = tuple(_connection(c, f"{c_path}[{i}]", d) for i, c in enumerate(items))
    return _make(
        path,
        lambda: Lane(
            lane_id=lane_id,
            direction=direction,
            lane_type=lane_type,
            type_attributes=type_attributes,
            shared_with=shared,
            ingress_approach=ingress,
            egress_approach=egress,
            maneuvers=maneuvers,
            nodes=nodes,
            computed=computed,
            connections=connections,
            name=name,
        ),
    )


def _speed_limit(value: object, path: str, d: Dialect) -> RegulatorySpeedLimit:
    node = _mapping(value, path)
    kind = _enum(_required(node, "type", path, d), _join(path, "type"), _SPEED_LIMIT_BY_KEY)
    speed = _req_int(node, "speed", path, 0, 8191, d)
    return _make(path, lambda: RegulatorySpeedLimit(kind=kind, speed_002mps=speed))


def _intersection_geometry(value: object, path: str, d: Dialect) -> IntersectionGeometry:
    node = _mapping(value, path)
    name = _opt_name(node, "name", path, d)
    ident = _reference_id(_required(node, "id", path, d), _join(path, "id"), d)
    revision = _req_int(node, "revision", path, 0, 127, d)
    ref = _position(_required(node, "refPoint", path, d), _join(path, "refPoint"), d)
    lane_width = _opt_int(node, "laneWidth", path, 0, 32767, d)
    limits: tuple[RegulatorySpeedLimit, ...] = ()
    raw_limits = _get(node, "speedLimits", d)
    if raw_limits is not None:
        l_path = _join(path, "speedLimits")
        items = _seq_of(raw_limits, l_path, "RegulatorySpeedLimit", d)
        limits = tuple(_speed_limit(x, f"{l_path}[{i}]", d) for i, x in enumerate(items))
    s_path = _join(path, "laneSet")
    lanes_raw = _seq_of(_required(node, "laneSet", path, d), s_path, "GenericLane", d)
    lanes = tuple(_lane(x, f"{s_path}[{i}]", d) for i, x in enumerate(lanes_raw))
    return _make(
        path,
        lambda: IntersectionGeometry(
            id=ident,
            revision=revision,
            ref_point=ref,
            lanes=lanes,
            lane_width_cm=lane_width,
            speed_limits=limits,
            name=name,
        ),
    )


def build_map(value: object, d: Dialect) -> MapData:
    """MSG_MapData from a normalised tree (paths start at the MapData fields)."""
    node = _mapping(value, "MapData")
    moy = _opt_int(node, "timeStamp", "", 0, 527040, d)
    revision = _req_int(node, "msgIssueRevision", "", 0, 127, d)
    intersections: tuple[IntersectionGeometry, ...] = ()
    raw = _get(node, "intersections", d)
    if raw is not None:
        items = _seq_of(raw, "intersections", "IntersectionGeometry", d)
        intersections = tuple(
            _intersection_geometry(x, f"intersections[{i}]", d) for i, x in enumerate(items)
        )
    return _make(
        "",
        lambda: MapData(msg_issue_revision=revision, intersections=intersections, moy=moy),
    )
