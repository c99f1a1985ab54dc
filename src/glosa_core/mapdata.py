"""The typed MAP model: an intersection's geometry in J2735 integer units.

Values are kept exactly as the message sends them (1/10 micro-degree, cm, 0.1 m, 0.02 m/s)
and validated on construction; conversion to SI happens in the geometry modules. Every
class is a frozen, slotted value: build one from a decoded message with the readers in
``glosa_core.readers``, or directly.

Bit strings are :class:`enum.IntFlag` values in which ASN.1 named bit ``n`` (bit 0 is the
first, most significant bit on the wire) has the value ``1 << n``. ``from_bits`` builds one
from the 0/1 string asn1c XER writes (``"10"`` = ingressPath).

Sentinels (see ``docs/conventions.md``): an unavailable latitude or longitude is refused
(a MAP without a reference point cannot be placed); elevation -4096 becomes ``None``; the
most negative node offset of each node-XY size means "unknown" and becomes ``None`` for
that coordinate (the lane then cannot be placed; the geometry layer says so as a result).
"""

from __future__ import annotations

import enum
from dataclasses import dataclass
from typing import Final, final

from glosa_core._bits import BitString
from glosa_core._check import check_int, check_optional_int
from glosa_core.errors import InvalidInputError

__all__ = [
    "LAT_E7_UNAVAILABLE",
    "LON_E7_UNAVAILABLE",
    "NODE_XY_BITS",
    "AllowedManeuvers",
    "ComputedLane",
    "Connection",
    "IntersectionGeometry",
    "IntersectionReferenceId",
    "Lane",
    "LaneDirection",
    "LaneSharing",
    "LaneType",
    "MapData",
    "Node",
    "NodeKind",
    "Position3D",
    "RegulatorySpeedLimit",
    "SpeedLimitType",
]

LAT_E7_MIN: Final = -900000000
LAT_E7_MAX: Final = 900000000
LAT_E7_UNAVAILABLE: Final = 900000001
# J2735: -1799999999..1800000001 (1800000001 unavailable). ETSI's lower bound is
# -1800000000, one unit lower; both name the antimeridian, so it is accepted.
LON_E7_MIN: Final = -1800000000
LON_E7_MAX: Final = 1800000000
LON_E7_UNAVAILABLE: Final = 1800000001
ELEVATION_DM_MIN: Final = -4095
ELEVATION_DM_MAX: Final = 61439
ELEVATION_DM_UNKNOWN: Final = -4096
SPEED_002MPS_MAX: Final = 8190  # DE_Velocity, 0.02 m/s; 8191 = unavailable
SPEED_002MPS_UNAVAILABLE: Final = 8191


class LaneDirection(BitString):
    """DE_LaneDirection."""

    INGRESS_PATH = 1 << 0
    EGRESS_PATH = 1 << 1


class LaneSharing(BitString):
    """DE_LaneSharing."""

    NONE = 0
    OVERLAPPING_LANE_DESCRIPTION_PROVIDED = 1 << 0
    MULTIPLE_LANES_TREATED_AS_ONE_LANE = 1 << 1
    OTHER_NON_MOTORIZED_TRAFFIC_TYPES = 1 << 2
    INDIVIDUAL_MOTORIZED_VEHICLE_TRAFFIC = 1 << 3
    BUS_VEHICLE_TRAFFIC = 1 << 4
    TAXI_VEHICLE_TRAFFIC = 1 << 5
    PEDESTRIANS_TRAFFIC = 1 << 6
    CYCLIST_VEHICLE_TRAFFIC = 1 << 7
    TRACKED_VEHICLE_TRAFFIC = 1 << 8
    PEDESTRIAN_TRAFFIC = 1 << 9


class AllowedManeuvers(BitString):
    """DE_AllowedManeuvers."""

    STRAIGHT = 1 << 0
    LEFT = 1 << 1
    RIGHT = 1 << 2
    U_TURN = 1 << 3
    LEFT_TURN_ON_RED = 1 << 4
    RIGHT_TURN_ON_RED = 1 << 5
    LANE_CHANGE = 1 << 6
    NO_STOPPING = 1 << 7
    YIELD_ALWAYS_REQUIRED = 1 << 8
    GO_WITH_HALT = 1 << 9
    CAUTION = 1 << 10
    RESERVED1 = 1 << 11


@enum.unique
class LaneType(enum.Enum):
    """The CHOICE alternative of DF_LaneTypeAttributes (its ASN.1 name)."""

    VEHICLE = "vehicle"
    CROSSWALK = "crosswalk"
    BIKE_LANE = "bikeLane"
    SIDEWALK = "sidewalk"
    MEDIAN = "median"
    STRIPING = "striping"
    TRACKED_VEHICLE = "trackedVehicle"
    PARKING = "parking"


@enum.unique
class NodeKind(enum.Enum):
    """The CHOICE alternative of DF_NodeOffsetPointXY."""

    XY1 = "node-XY1"
    XY2 = "node-XY2"
    XY3 = "node-XY3"
    XY4 = "node-XY4"
    XY5 = "node-XY5"
    XY6 = "node-XY6"
    LAT_LON = "node-LatLon"


# Bits of each node-XY offset: the range is -(2^(b-1)) .. 2^(b-1) - 1 cm, and the most
# negative value means "unknown" (J2735 DE_Offset_B10 .. DE_Offset_B16).
NODE_XY_BITS: Final[dict[NodeKind, int]] = {
    NodeKind.XY1: 10,
    NodeKind.XY2: 11,
    NodeKind.XY3: 12,
    NodeKind.XY4: 13,
    NodeKind.XY5: 14,
    NodeKind.XY6: 16,
}


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class IntersectionReferenceId:
    """DF_IntersectionReferenceID: ``region`` (RoadRegulatorID, optional) and ``id``."""

    id: int
    region: int | None = None

    def __post_init__(self) -> None:
        check_int("id", self.id, 0, 65535)
        check_optional_int("region", self.region, 0, 65535)


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class Position3D:
    """DF_Position3D: latitude and longitude in 1/10 micro-degree, elevation in 0.1 m
    above the WGS-84 ellipsoid (``None`` = unknown, J2735 -4096).

    >>> p = Position3D(lat_e7=395952649, lon_e7=-1050914122, elevation_dm=16770)
    >>> (p.lat_deg, p.lon_deg, p.elevation_m)
    (39.5952649, -105.0914122, 1677.0)
    """

    lat_e7: int
    lon_e7: int
    elevation_dm: int | None = None

    def __post_init__(self) -> None:
        if self.lat_e7 == LAT_E7_UNAVAILABLE:
            raise InvalidInputError("lat_e7", "available (900000001 = unavailable)", self.lat_e7)
        if self.lon_e7 == LON_E7_UNAVAILABLE:
            raise InvalidInputError("lon_e7", "available (1800000001 = unavailable)", self.lon_e7)
        check_int("lat_e7", self.lat_e7, LAT_E7_MIN, LAT_E7_MAX)
        check_int("lon_e7", self.lon_e7, LON_E7_MIN, LON_E7_MAX)
        if self.elevation_dm == ELEVATION_DM_UNKNOWN:
            raise InvalidInputError(
                "elevation_dm", "None for unknown (not the wire sentinel -4096)", -4096
            )
        check_optional_int("elevation_dm", self.elevation_dm, ELEVATION_DM_MIN, ELEVATION_DM_MAX)

    @property
    def lat_deg(self) -> float:
        """Latitude, degrees."""
        return self.lat_e7 / 1e7

    @property
    def lon_deg(self) -> float:
        """Longitude, degrees."""
        return self.lon_e7 / 1e7

    @property
    def elevation_m(self) -> float | None:
        """Elevation above the WGS-84 ellipsoid, metres, or ``None``."""
        return None if self.elevation_dm is None else self.elevation_dm / 10.0


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class Node:
    """One DF_NodeXY: an offset choice and the per-node attributes.

    For ``XY1`` .. ``XY6``, ``x_cm`` and ``y_cm`` are the offset from the previous node (from
    the reference point for node 0), east and north, in cm; ``None`` where the message sent
    the "unknown" value (the most negative of the size). For ``LAT_LON`` the node is absolute:
    ``lat_e7``/``lon_e7`` are set and ``x_cm``/``y_cm`` are ``None``; later XY nodes are offsets
    from it.

    ``d_width_cm`` and ``d_elevation_dm`` (DE_Offset_B10 / B09 ... as sent in
    NodeAttributeSetXY) change the lane width and elevation from this node onwards.
    """

    kind: NodeKind
    x_cm: int | None = None
    y_cm: int | None = None
    lat_e7: int | None = None
    lon_e7: int | None = None
    d_width_cm: int | None = None
    d_elevation_dm: int | None = None

    def __post_init__(self) -> None:
        if self.kind is NodeKind.LAT_LON:
            if self.lat_e7 is None or self.lon_e7 is None:
                raise InvalidInputError("lat_e7/lon_e7", "set for a node-LatLon", None)
            if self.x_cm is not None or self.y_cm is not None:
                raise InvalidInputError(
                    "x_cm/y_cm", "None for a node-LatLon", (self.x_cm, self.y_cm)
                )
            check_int("lat_e7", self.lat_e7, LAT_E7_MIN, LAT_E7_MAX)
            check_int("lon_e7", self.lon_e7, LON_E7_MIN, LON_E7_MAX)
        else:
            if self.lat_e7 is not None or self.lon_e7 is not None:
                raise InvalidInputError(
                    "lat_e7/lon_e7", "None for a node-XY", (self.lat_e7, self.lon_e7)
                )
            half = 1 << (NODE_XY_BITS[self.kind] - 1)
            # -half is the wire's "unknown"; it is stored as None, so -half+1 .. half-1.
            check_optional_int("x_cm", self.x_cm, -half + 1, half - 1)
            check_optional_int("y_cm", self.y_cm, -half + 1, half - 1)
        check_optional_int("d_width_cm", self.d_width_cm, -512, 511)
        check_optional_int("d_elevation_dm", self.d_elevation_dm, -512, 511)

    @property
    def is_known(self) -> bool:
        """False if a coordinate of an XY offset was sent as "unknown"."""
        return self.kind is NodeKind.LAT_LON or (self.x_cm is not None and self.y_cm is not None)

    @classmethod
    def xy(cls, x_cm: int, y_cm: int, **attributes: int | None) -> Node:
        """The smallest node-XY choice that holds the offset (as an encoder picks it).

        >>> Node.xy(2225, 808).kind
        <NodeKind.XY4: 'node-XY4'>
        """
        for kind, bits in NODE_XY_BITS.items():
            half = 1 << (bits - 1)
            if -half < x_cm < half and -half < y_cm < half:
                return cls(kind=kind, x_cm=x_cm, y_cm=y_cm, **attributes)
        raise InvalidInputError("x_cm/y_cm", "within +-32767 cm (node-XY6)", (x_cm, y_cm))


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class ComputedLane:
    """DF_ComputedLane: a lane drawn from another lane of the same intersection.

    ``offset_x_cm``/``offset_y_cm`` (DrivenLineOffsetSm/Lg, -32767..32767 cm) translate the
    reference lane's nodes; ``rotate_xy`` (DE_Angle, 0..28799 in 0.0125 degree) rotates them;
    ``scale_x``/``scale_y`` (DE_Scale_B12, -2048..2047 in 0.05 % steps, 0 = 1:1) scale them.
    The order and sense the geometry applies are documented in ``glosa_core.geometry``.
    """

    reference_lane_id: int
    offset_x_cm: int
    offset_y_cm: int
    rotate_xy: int | None = None
    scale_x: int | None = None
    scale_y: int | None = None

    def __post_init__(self) -> None:
        check_int("reference_lane_id", self.reference_lane_id, 0, 255)
        check_int("offset_x_cm", self.offset_x_cm, -32767, 32767)
        check_int("offset_y_cm", self.offset_y_cm, -32767, 32767)
        check_optional_int("rotate_xy", self.rotate_xy, 0, 28799)
        check_optional_int("scale_x", self.scale_x, -2048, 2047)
        check_optional_int("scale_y", self.scale_y, -2048, 2047)


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class Connection:
    """DF_Connection: where a lane leads and which signal group controls it.

    ``signal_group`` is DE_SignalGroupID 1..255 (255 = permanently green); the wire's 0
    ("unknown") and an absent value are ``None``.
    """

    connecting_lane_id: int
    maneuver: AllowedManeuvers | None = None
    remote_intersection: IntersectionReferenceId | None = None
    signal_group: int | None = None
    user_class: int | None = None
    connection_id: int | None = None

    def __post_init__(self) -> None:
        check_int("connecting_lane_id", self.connecting_lane_id, 0, 255)
        check_optional_int("signal_group", self.signal_group, 1, 255)
        check_optional_int("user_class", self.user_class, 0, 255)
        check_optional_int("connection_id", self.connection_id, 0, 255)


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class Lane:
    """DF_GenericLane. Exactly one of ``nodes`` (at least two) and ``computed`` is set.

    Lanes are described from the stop line outwards: node 0 of an ingress lane is its stop
    line.
    """

    lane_id: int
    direction: LaneDirection
    lane_type: LaneType = LaneType.VEHICLE
    type_attributes: int = 0
    shared_with: LaneSharing = LaneSharing.NONE
    ingress_approach: int | None = None
    egress_approach: int | None = None
    maneuvers: AllowedManeuvers | None = None
    nodes: tuple[Node, ...] | None = None
    computed: ComputedLane | None = None
    connections: tuple[Connection, ...] = ()
    name: str | None = None

    def __post_init__(self) -> None:
        check_int("lane_id", self.lane_id, 0, 255)
        check_optional_int("ingress_approach", self.ingress_approach, 0, 15)
        check_optional_int("egress_approach", self.egress_approach, 0, 15)
        if (self.nodes is None) == (self.computed is None):
            raise InvalidInputError("nodes/computed", "exactly one of the two set", self.lane_id)
        if self.nodes is not None and not 2 <= len(self.nodes) <= 63:
            raise InvalidInputError("nodes", "2..63 nodes (NodeSetXY)", len(self.nodes))

    @property
    def is_ingress(self) -> bool:
        """True if the ingressPath direction bit is set."""
        return bool(self.direction & LaneDirection.INGRESS_PATH)

    @property
    def is_egress(self) -> bool:
        """True if the egressPath direction bit is set."""
        return bool(self.direction & LaneDirection.EGRESS_PATH)

    def signal_groups(self) -> tuple[int, ...]:
        """The distinct signal groups of the lane's connections, in message order."""
        seen: list[int] = []
        for c in self.connections:
            if c.signal_group is not None and c.signal_group not in seen:
                seen.append(c.signal_group)
        return tuple(seen)


@enum.unique
class SpeedLimitType(enum.IntEnum):
    """DE_SpeedLimitType."""

    UNKNOWN = 0
    MAX_SPEED_IN_SCHOOL_ZONE = 1
    MAX_SPEED_IN_SCHOOL_ZONE_WHEN_CHILDREN_ARE_PRESENT = 2
    MAX_SPEED_IN_CONSTRUCTION_ZONE = 3
    VEHICLE_MIN_SPEED = 4
    VEHICLE_MAX_SPEED = 5
    VEHICLE_NIGHT_MAX_SPEED = 6
    TRUCK_MIN_SPEED = 7
    TRUCK_MAX_SPEED = 8
    TRUCK_NIGHT_MAX_SPEED = 9
    VEHICLES_WITH_TRAILERS_MIN_SPEED = 10
    VEHICLES_WITH_TRAILERS_MAX_SPEED = 11
    VEHICLES_WITH_TRAILERS_NIGHT_MAX_SPEED = 12


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class RegulatorySpeedLimit:
    """DF_RegulatorySpeedLimit: ``speed_002mps`` in 0.02 m/s (DE_Velocity 0..8190)."""

    kind: SpeedLimitType
    speed_002mps: int

    def __post_init__(self) -> None:
        check_int("speed_002mps", self.speed_002mps, 0, SPEED_002MPS_MAX)

    @property
    def speed_mps(self) -> float:
        """The limit, m/s."""
        return self.speed_002mps * 0.02


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class IntersectionGeometry:
    """DF_IntersectionGeometry. ``lane_width_cm`` is the default lane width (DE_LaneWidth,
    0..32767 cm); ``revision`` is DE_MsgCount 0..127."""

    id: IntersectionReferenceId
    revision: int
    ref_point: Position3D
    lanes: tuple[Lane, ...]
    lane_width_cm: int | None = None
    speed_limits: tuple[RegulatorySpeedLimit, ...] = ()
    name: str | None = None

    def __post_init__(self) -> None:
        check_int("revision", self.revision, 0, 127)
        check_optional_int("lane_width_cm", self.lane_width_cm, 0, 32767)
        if not self.lanes:
            raise InvalidInputError("lanes", "at least one lane (LaneList 1..255)", 0)
        ids = [lane.lane_id for lane in self.lanes]
        if len(set(ids)) != len(ids):
            dup = next(i for i in ids if ids.count(i) > 1)
            raise InvalidInputError("lanes", "unique lane ids", dup)

    def lane(self, lane_id: int) -> Lane | None:
        """The lane with this id, or ``None``."""
        for lane in self.lanes:
            if lane.lane_id == lane_id:
                return lane
        return None

    def vehicle_max_speed_mps(self) -> float | None:
        """The intersection-wide vehicleMaxSpeed limit, m/s, if sent."""
        for limit in self.speed_limits:
            if limit.kind is SpeedLimitType.VEHICLE_MAX_SPEED:
                return limit.speed_mps
        return None


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class MapData:
    """MSG_MapData: ``msg_issue_revision`` (0..127), intersections, optional ``moy``."""

    msg_issue_revision: int
    intersections: tuple[IntersectionGeometry, ...]
    moy: int | None = None

    def __post_init__(self) -> None:
        check_int("msg_issue_revision", self.msg_issue_revision, 0, 127)
        check_optional_int("moy", self.moy, 0, 527040)
