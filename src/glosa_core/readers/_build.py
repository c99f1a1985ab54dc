"""The one place that knows J2735 structure: a normalised tree -> the typed model (private).

Every form's reader turns its input into a tree of plain Python values and hands it here
with a :class:`Dialect` that says which syntactic spellings the form uses:

* SEQUENCE: a ``Mapping`` keyed by the ASN.1 field name (ODE aliases accepted in the ODE
  dialect, e.g. ``shareWith`` for ``sharedWith``).
* SEQUENCE OF: a ``list`` (JSON forms, asn1tools); in XER an :class:`XerList` of the
  repeated items (each item's element name must be the item type) or, for one item, a
  one-key mapping ``{ItemType: item}``; in ODE a one-key wrapper mapping
  ``{"GenericLane": [...]}`` or a bare list.
* CHOICE: a one-key mapping ``{alternative: value}`` (XER, JER, ODE; ODE drops the dashes
  and schema 6 writes the other alternatives as ``null``) or a tuple
  ``(alternative, value)`` (asn1tools).
* ENUMERATED: the ASN.1 identifier as a string, or (XER) a one-key mapping with an empty
  element; ODE spells it upper case with underscores.
* BIT STRING: :class:`XerText` of 0/1 (XER), a hex string or ``{"value": hex, "length": n}``
  (JER), ``(bytes, nbits)`` (asn1tools) or a mapping of named booleans (ODE).
* INTEGER: ``int`` (``bool`` refused); in XER an :class:`XerText` of decimal digits.

Errors are :class:`~glosa_core.errors.DecodeError` with a path in J2735 field names
(``intersections[0].laneSet[3].nodeList.nodes[0].delta``). Model validation errors are
caught where each model object is built and re-raised with the path of that object.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from decimal import Decimal, InvalidOperation
from typing import Final, TypeVar, final

from glosa_core._bits import BitString
from glosa_core.edition import J2735Edition
from glosa_core.errors import DecodeError, InvalidInputError
from glosa_core.mapdata import (
    NODE_XY_BITS,
    AllowedManeuvers,
    ComputedLane,
    Connection,
    IntersectionGeometry,
    IntersectionReferenceId,
    Lane,
    LaneDirection,
    LaneSharing,
    LaneType,
    MapData,
    Node,
    NodeKind,
    Position3D,
    RegulatorySpeedLimit,
    SpeedLimitType,
)
from glosa_core.signal import MovementPhaseState
from glosa_core.spat import (
    AdvisorySpeed,
    AdvisorySpeedType,
    ConnectionManeuverAssist,
    IntersectionState,
    IntersectionStatus,
    MovementEvent,
    MovementState,
    Spat,
    TimeChangeDetails,
)
from glosa_core.timemark import time_mark_max

__all__ = ["Dialect", "XerList", "XerText", "build_map", "build_spat", "xer_int"]

_T = TypeVar("_T")
_B = TypeVar("_B", bound=BitString)

# An XER INTEGER: at most 20 digits (every J2735 integer fits in 11), so the text is never
# long enough for int() to be slow or to refuse it (Python refuses above 4300 digits).
_INT_TEXT: Final = re.compile(r"[+-]?[0-9]{1,20}")
_SURROGATE: Final = re.compile("[\ud800-\udfff]")
# ODE degrees and metres are far below this; larger numbers are refused unconverted.
_ODE_NUMBER_MAX: Final = 1e15
_HEX_TEXT: Final = re.compile(r"(?:[0-9A-Fa-f]{2})*")
_E7_PER_DEG: Final = Decimal(10_000_000)  # 1/10 micro-degree per degree (DE_Latitude)
_DM_PER_M: Final = Decimal(10)  # 0.1 m per metre (DE_Elevation)

# J2735 ranges checked here (the model checks them again).
_LAT_WIRE: Final = (-900000000, 900000001)
_LON_WIRE: Final = (-1800000000, 1800000001)
_ELEVATION_WIRE: Final = (-4096, 61439)
_ELEVATION_UNKNOWN: Final = -4096
_SPEED_ADVICE_UNAVAILABLE: Final = 501
_ODE_STATUS_EXPECTED: Final = (
    "an object of the named status booleans (ODE schemas 6 and 8); the older one-name "
    "string form loses bits and is refused"
)
_SIGNAL_GROUP_UNKNOWN: Final = 0


class XerText(str):
    """The text of an XER leaf element (distinguishes XER text from a JSON string)."""

    __slots__ = ()


@final
class XerList(list[object]):
    """The children of an XER element whose child names repeat (a SEQUENCE OF), with
    their element names in ``tags``."""

    __slots__ = ("tags",)

    def __init__(self, items: list[object], tags: tuple[str, ...]) -> None:
        super().__init__(items)
        self.tags = tags


def xer_int(text: str) -> int | None:
    """The value of XER INTEGER text (surrounding blanks allowed), or ``None`` if it is
    not one: a sign and 1..20 ASCII digits.

    >>> xer_int(" -12 "), xer_int("1" * 21), xer_int("١٢")
    (-12, None, None)
    """
    stripped = text.strip()
    return int(stripped) if _INT_TEXT.fullmatch(stripped) else None


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class Dialect:
    """How a form spells the tree (see the module docstring)."""

    ode: bool = False
    xer: bool = False
    edition: J2735Edition = J2735Edition.J2735_2016


# ---------------------------------------------------------------- named bits (J2735)

_LANE_DIRECTION_BITS: Final = ("ingressPath", "egressPath")
_LANE_SHARING_BITS: Final = (
    "overlappingLaneDescriptionProvided",
    "multipleLanesTreatedAsOneLane",
    "otherNonMotorizedTrafficTypes",
    "individualMotorizedVehicleTraffic",
    "busVehicleTraffic",
    "taxiVehicleTraffic",
    "pedestriansTraffic",
    "cyclistVehicleTraffic",
    "trackedVehicleTraffic",
    "pedestrianTraffic",
)
_MANEUVER_BITS: Final = (
    "maneuverStraightAllowed",
    "maneuverLeftAllowed",
    "maneuverRightAllowed",
    "maneuverUTurnAllowed",
    "maneuverLeftTurnOnRedAllowed",
    "maneuverRightTurnOnRedAllowed",
    "maneuverLaneChangeAllowed",
    "maneuverNoStoppingAllowed",
    "yieldAllwaysRequired",
    "goWithHalt",
    "caution",
    "reserved1",
)
_STATUS_BITS: Final = (
    "manualControlIsEnabled",
    "stopTimeIsActivated",
    "failureFlash",
    "preemptIsActive",
    "signalPriorityIsActive",
    "fixedTimeOperation",
    "trafficDependentOperation",
    "standbyOperation",
    "failureMode",
    "off",
    "recentMAPmessageUpdate",
    "recentChangeInMAPassignedLanesIDsUsed",
    "noValidMAPisAvailableAtThisTime",
    "noValidSPATisAvailableAtThisTime",
)
# DF_LaneTypeAttributes: alternative -> (named bits, SIZE); vehicle is SIZE(8, ...).
_LANE_TYPE_BITS: Final[dict[LaneType, tuple[tuple[str, ...], int]]] = {
    LaneType.VEHICLE: (
        (
            "isVehicleRevocableLane",
            "isVehicleFlyOverLane",
            "hovLaneUseOnly",
            "restrictedToBusUse",
            "restrictedToTaxiUse",
            "restrictedFromPublicUse",
            "hasIRbeaconCoverage",
            "permissionOnRequest",
        ),
        8,
    ),
    LaneType.CROSSWALK: (
        (
            "crosswalkRevocableLane",
            "bicyleUseAllowed",
            "isXwalkFlyOverLane",
            "fixedCycleTime",
            "biDirectionalCycleTimes",
            "hasPushToWalkButton",
            "audioSupport",
            "rfSignalRequestPresent",
            "unsignalizedSegmentsPresent",
        ),
        16,
    ),
    LaneType.BIKE_LANE: (
        (
            "bikeRevocableLane",
            "pedestrianUseAllowed",
            "isBikeFlyOverLane",
            "fixedCycleTime",
            "biDirectionalCycleTimes",
            "isolatedByBarrier",
            "unsignalizedSegmentsPresent",
        ),
        16,
    ),
    LaneType.SIDEWALK: (
        ("sidewalk-RevocableLane", "bicyleUseAllowed", "isSidewalkFlyOverLane", "walkBikes"),
        16,
    ),
    LaneType.MEDIAN: (
        (
            "median-RevocableLane",
            "median",
            "whiteLineHashing",
            "stripeLines",
            "doubleStripeLines",
            "trafficCones",
            "constructionBarrier",
            "trafficChannels",
            "lowCurbs",
            "highCurbs",
        ),
        16,
    ),
    LaneType.STRIPING: (
        (
            "stripeToConnectingLanesRevocableLane",
            "stripeDrawOnLeft",
            "stripeDrawOnRight",
            "stripeToConnectingLanesLeft",
            "stripeToConnectingLanesRight",
            "stripeToConnectingLanesAhead",
        ),
        16,
    ),
    LaneType.TRACKED_VEHICLE: (
        (
            "spec-RevocableLane",
            "spec-commuterRailRoadTrack",
            "spec-lightRailRoadTrack",
            "spec-heavyRailRoadTrack",
            "spec-otherRailType",
        ),
        16,
    ),
    LaneType.PARKING: (
        (
            "parkingRevocableLane",
            "parallelParkingInUse",
            "headInParkingInUse",
            "doNotParkZone",
            "parkingForBusUse",
            "parkingForTaxiUse",
            "noPublicParkingUse",
        ),
        16,
    ),
}
# DE_SpeedConfidence, in code order.
_SPEED_CONFIDENCE: Final = (
    "unavailable",
    "prec100ms",
    "prec10ms",
    "prec5ms",
    "prec1ms",
    "prec0-1ms",
    "prec0-05ms",
    "prec0-01ms",
)
_SPEED_LIMIT_NAMES: Final[dict[SpeedLimitType, str]] = {
    SpeedLimitType.UNKNOWN: "unknown",
    SpeedLimitType.MAX_SPEED_IN_SCHOOL_ZONE: "maxSpeedInSchoolZone",
    SpeedLimitType.MAX_SPEED_IN_SCHOOL_ZONE_WHEN_CHILDREN_ARE_PRESENT: (
        "maxSpeedInSchoolZoneWhenChildrenArePresent"
    ),
    SpeedLimitType.MAX_SPEED_IN_CONSTRUCTION_ZONE: "maxSpeedInConstructionZone",
    SpeedLimitType.VEHICLE_MIN_SPEED: "vehicleMinSpeed",
    SpeedLimitType.VEHICLE_MAX_SPEED: "vehicleMaxSpeed",
    SpeedLimitType.VEHICLE_NIGHT_MAX_SPEED: "vehicleNightMaxSpeed",
    SpeedLimitType.TRUCK_MIN_SPEED: "truckMinSpeed",
    SpeedLimitType.TRUCK_MAX_SPEED: "truckMaxSpeed",
    SpeedLimitType.TRUCK_NIGHT_MAX_SPEED: "truckNightMaxSpeed",
    SpeedLimitType.VEHICLES_WITH_TRAILERS_MIN_SPEED: "vehiclesWithTrailersMinSpeed",
    SpeedLimitType.VEHICLES_WITH_TRAILERS_MAX_SPEED: "vehiclesWithTrailersMaxSpeed",
    SpeedLimitType.VEHICLES_WITH_TRAILERS_NIGHT_MAX_SPEED: "vehiclesWithTrailersNightMaxSpeed",
}
_ADVISORY_NAMES: Final[dict[AdvisorySpeedType, str]] = {
    AdvisorySpeedType.NONE: "none",
    AdvisorySpeedType.GREENWAVE: "greenwave",
    AdvisorySpeedType.ECO_DRIVE: "ecoDrive",
    AdvisorySpeedType.TRANSIT: "transit",
}
_NODE_XY_NAMES: Final = tuple(kind.value for kind in NODE_XY_BITS)


def _key(name: str) -> str:
    """Spelling-insensitive key: ODE drops dashes and upper-cases enumerations."""
    return name.replace("-", "").replace("_", "").lower()


def _table(names: Mapping[_T, str]) -> dict[str, _T]:
    return {_key(name): value for value, name in names.items()}


_PHASE_BY_KEY: Final = _table({s: s.asn1_name for s in MovementPhaseState})
_SPEED_LIMIT_BY_KEY: Final = _table(_SPEED_LIMIT_NAMES)
_ADVISORY_BY_KEY: Final = _table(_ADVISORY_NAMES)
_CONFIDENCE_BY_KEY: Final = _table(dict(enumerate(_SPEED_CONFIDENCE)))
_LANE_TYPE_BY_KEY: Final = _table({t: t.value for t in LaneType})
_NODE_BY_KEY: Final = _table({k: k.value for k in NodeKind})


def _bit_index(names: tuple[str, ...]) -> dict[str, int]:
    """Named bit -> index, under the ASN.1 name and its spelling-insensitive key."""
    return {**{_key(n): i for i, n in enumerate(names)}, **{n: i for i, n in enumerate(names)}}


_BIT_INDEX: Final[dict[tuple[str, ...], dict[str, int]]] = {
    names: _bit_index(names)
    for names in (
        _LANE_DIRECTION_BITS,
        _LANE_SHARING_BITS,
        _MANEUVER_BITS,
        _STATUS_BITS,
        *(bits for bits, _size in _LANE_TYPE_BITS.values()),
    )
}
_FLAG_SIZES: Final[dict[type[BitString], int]] = {
    LaneDirection: 2,
    LaneSharing: 10,
    AllowedManeuvers: 12,
    IntersectionStatus: 16,
}

# Model parameter -> J2735 field, for re-raising model validation errors.
_FIELD_OF_PARAMETER: Final[dict[str, str]] = {
    "lat_e7": "lat",
    "lon_e7": "long",
    "elevation_dm": "elevation",
    "lat_e7/lon_e7": "delta",
    "x_cm": "x",
    "y_cm": "y",
    "x_cm/y_cm": "delta",
    "d_width_cm": "attributes.dWidth",
    "d_elevation_dm": "attributes.dElevation",
    "lane_id": "laneID",
    "ingress_approach": "ingressApproach",
    "egress_approach": "egressApproach",
    "nodes/computed": "nodeList",
    "nodes": "nodeList.nodes",
    "lanes": "laneSet",
    "lane_width_cm": "laneWidth",
    "msg_issue_revision": "msgIssueRevision",
    "reference_lane_id": "referenceLaneId",
    "offset_x_cm": "offsetXaxis",
    "offset_y_cm": "offsetYaxis",
    "rotate_xy": "rotateXY",
    "scale_x": "scaleXaxis",
    "scale_y": "scaleYaxis",
    "connecting_lane_id": "connectingLane.lane",
    "signal_group": "signalGroup",
    "user_class": "userClass",
    "connection_id": "connectionID",
    "speed_002mps": "speed",
    "min_end_ds": "minEndTime",
    "start_ds": "startTime",
    "max_end_ds": "maxEndTime",
    "likely_ds": "likelyTime",
    "next_ds": "nextTime",
    "speed_01mps": "speed",
    "distance_m": "distance",
    "states": "states",
    "events": "state-time-speed",
    "timestamp_ms": "timeStamp",
}


def _make(
    path: str, factory: Callable[[], _T], field_of: Mapping[str, str] = _FIELD_OF_PARAMETER
) -> _T:
    """Build a model object; a validation error becomes a DecodeError at ``path``, the
    model's parameter named as its J2735 field (``field_of``)."""
    try:
        return factory()
    except InvalidInputError as exc:
        field = field_of.get(exc.parameter, exc.parameter)
        raise DecodeError(f"{path}.{field}" if path else field, exc.allowed, exc.value) from exc


# ---------------------------------------------------------------- primitive readers


def _join(path: str, name: str) -> str:
    return f"{path}.{name}" if path else name


def _mapping(value: object, path: str) -> Mapping[str, object]:
    if not isinstance(value, Mapping):
        if isinstance(value, XerList):  # a field repeated, or several items: never a SEQUENCE
            raise DecodeError(path, "a SEQUENCE (elements of distinct names)", value.tags)
        raise DecodeError(path, "a SEQUENCE (mapping)", value)
    return value


def _get(node: Mapping[str, object], name: str, d: Dialect, *aliases: str) -> object:
    """The value of a field, or ``None`` if absent (ODE schema 6 writes ``null``)."""
    value = node.get(name)
    if value is None and d.ode:
        for alias in aliases:
            value = node.get(alias)
            if value is not None:
                break
    return value


def _required(
    node: Mapping[str, object], name: str, path: str, d: Dialect, *aliases: str
) -> object:
    value = _get(node, name, d, *aliases)
    if value is None:
        raise DecodeError(_join(path, name), "a value (mandatory field)", None)
    return value


def _ode_degrees(
    node: Mapping[str, object], ode_names: tuple[str, ...], path: str, field: str, d: Dialect
) -> object:
    """An ODE field spelt differently from J2735 (``latitude`` for ``lat``); a missing one
    is reported under its J2735 name."""
    for name in ode_names:
        value = _get(node, name, d)
        if value is not None:
            return value
    raise DecodeError(_join(path, field), "a value (mandatory field)", None)


def _int(value: object, path: str, lo: int, hi: int, d: Dialect) -> int:
    if isinstance(value, XerText) and d.xer:
        parsed = xer_int(value)
        if parsed is None:
            raise DecodeError(path, f"an INTEGER in {lo}..{hi}", str(value))
        number = parsed
    elif isinstance(value, int) and not isinstance(value, bool):
        number = value
    else:
        raise DecodeError(path, f"an INTEGER in {lo}..{hi}", value)
    if not lo <= number <= hi:
        raise DecodeError(path, f"an INTEGER in {lo}..{hi}", number)
    return number


def _opt_int(
    node: Mapping[str, object], name: str, path: str, lo: int, hi: int, d: Dialect, *aliases: str
) -> int | None:
    value = _get(node, name, d, *aliases)
    return None if value is None else _int(value, _join(path, name), lo, hi, d)


def _req_int(
    node: Mapping[str, object], name: str, path: str, lo: int, hi: int, d: Dialect, *aliases: str
) -> int:
    return _int(_required(node, name, path, d, *aliases), _join(path, name), lo, hi, d)


def _text(value: object, path: str, max_len: int) -> str:
    if not isinstance(value, str) or not 1 <= len(value) <= max_len:
        raise DecodeError(path, f"a string of 1..{max_len} characters", value)
    if _SURROGATE.search(value):  # a JSON "\ud800" escape: not text, cannot be encoded
        raise DecodeError(path, "text without lone surrogates", value)
    return str(value)


def _opt_name(node: Mapping[str, object], name: str, path: str, d: Dialect) -> str | None:
    value = _get(node, name, d)
    return None if value is None else _text(value, _join(path, name), 63)


# SIZE of each SEQUENCE OF, by item type (J2735 DF_*List / DF_NodeSetXY).
_SEQ_SIZES: Final[dict[str, tuple[int, int]]] = {
    "IntersectionGeometry": (1, 32),
    "GenericLane": (1, 255),
    "NodeXY": (2, 63),
    "Connection": (1, 16),
    "RegulatorySpeedLimit": (1, 9),
    "IntersectionState": (1, 32),
    "MovementState": (1, 255),
    "MovementEvent": (1, 16),
    "AdvisorySpeed": (1, 16),
    "ConnectionManeuverAssist": (1, 16),
    "LaneID": (1, 16),
}


def _seq_of(value: object, path: str, item: str, d: Dialect) -> list[object]:
    """A SEQUENCE OF within its SIZE, unwrapping XER's ``{ItemType: ...}`` and ODE's
    wrapper objects."""
    items: list[object] | None = None
    if isinstance(value, XerList) and d.xer:
        for i, tag in enumerate(value.tags):
            if tag != item:
                raise DecodeError(f"{path}[{i}]", f"a {item} element", tag)
        items = value
    elif isinstance(value, list):
        items = value
    elif isinstance(value, Mapping) and d.xer:  # children of distinct names
        for i, key in enumerate(value):
            if key != item:
                raise DecodeError(f"{path}[{i}]", f"a {item} element", key)
        items = list(value.values())  # one item: two would be an XerList
    elif isinstance(value, Mapping) and len(value) == 1 and d.ode:
        ((_key, inner),) = value.items()
        if isinstance(inner, list):
            items = inner
    lo, hi = _SEQ_SIZES[item]
    if items is None:
        raise DecodeError(path, f"a SEQUENCE OF {item}", value)
    if not lo <= len(items) <= hi:
        raise DecodeError(path, f"a SEQUENCE OF {lo}..{hi} {item}", len(items))
    return items


def _choice(value: object, path: str) -> tuple[str, object, str]:
    """A CHOICE as ``(alternative, value, path of the alternative)``."""
    if isinstance(value, tuple) and len(value) == 2 and isinstance(value[0], str):
        alt, inner = value
        return alt, inner, _join(path, alt)
    if isinstance(value, Mapping):
        present = [(k, v) for k, v in value.items() if v is not None]
        if len(present) == 1 and isinstance(present[0][0], str):
            alt, inner = present[0]
            return alt, inner, _join(path, alt)
    raise DecodeError(path, "a CHOICE (one alternative)", value)


def _enum(value: object, path: str, table: Mapping[str, _T]) -> _T:
    name: object = value
    if isinstance(value, Mapping) and len(value) == 1:  # XER: <eventState><dark/></eventState>
        ((name, empty),) = value.items()
        if empty not in ("", None):
            raise DecodeError(path, "an ENUMERATED value", value)
    if isinstance(name, str):
        found = table.get(_key(name))
        if found is not None:
            return found
    raise DecodeError(path, "one of the ENUMERATED identifiers", value)


def _bits(value: object, path: str, names: tuple[str, ...], size: int, d: Dialect) -> int:
    """A BIT STRING of ``size`` bits (``size`` or more if extensible, as a lower bound)
    as an integer in which named bit ``n`` is ``1 << n``; bits past the names are dropped."""
    flags: list[bool]
    if isinstance(value, XerText) and d.xer:
        text = value.strip()
        if len(text) < size or any(c not in "01" for c in text):
            raise DecodeError(path, f"a BIT STRING of {size} 0/1 characters", str(value))
        flags = [c == "1" for c in text]
    elif isinstance(value, tuple) and len(value) == 2:  # asn1tools: (bytes, nbits)
        data, nbits = value
        if (
            not isinstance(data, bytes)
            or isinstance(nbits, bool)
            or not isinstance(nbits, int)
            or nbits < size
            or len(data) != (nbits + 7) // 8
        ):
            raise DecodeError(path, f"(bytes, nbits) with nbits >= {size}", value)
        flags = _flags_of(data, nbits)
    elif isinstance(value, Mapping) and d.ode:
        by_name = _BIT_INDEX[names]
        result = 0
        for bit_name, flag in value.items():
            index = by_name.get(bit_name)
            if index is None and isinstance(bit_name, str):
                index = by_name.get(_key(bit_name))
            if index is None:
                raise DecodeError(_join(path, str(bit_name)), "a named bit", flag)
            if not isinstance(flag, bool):
                raise DecodeError(_join(path, bit_name), "a boolean", flag)
            if flag:
                result |= 1 << index
        return result
    elif isinstance(value, str | Mapping) and not d.xer and not d.ode:  # pycrate JER
        flags = _jer_flags(value, path, size)
    else:
        raise DecodeError(path, f"a BIT STRING of {size} bits", value)
    result = 0
    for index in range(min(len(names), len(flags))):
        if flags[index]:
            result |= 1 << index
    return result


def _flags_of(data: bytes, nbits: int) -> list[bool]:
    return [bool(data[i >> 3] >> (7 - (i & 7)) & 1) for i in range(nbits)]


def _jer_flags(value: str | Mapping[str, object], path: str, size: int) -> list[bool]:
    """JER: a hex string (the bit length is the type's SIZE, padded to whole bytes) or
    ``{"value": hex, "length": n}``. Padding bits past the length must be 0."""
    if isinstance(value, Mapping):
        hex_text, nbits = value.get("value"), value.get("length")
        if isinstance(nbits, bool) or not isinstance(nbits, int) or nbits < size:
            raise DecodeError(_join(path, "length"), f"an integer >= {size}", nbits)
        hex_path = _join(path, "value")
    else:
        hex_text, nbits, hex_path = value, size, path
    if not isinstance(hex_text, str) or not _HEX_TEXT.fullmatch(hex_text):
        raise DecodeError(hex_path, "a hex string of whole bytes", hex_text)
    data = bytes.fromhex(hex_text)
    if len(data) != (nbits + 7) // 8:
        raise DecodeError(hex_path, f"{(nbits + 7) // 8} bytes for {nbits} bits", hex_text)
    flags = _flags_of(data, len(data) * 8)
    if any(flags[nbits:]):
        raise DecodeError(hex_path, f"padding bits after bit {nbits - 1} set to 0", hex_text)
    return flags[:nbits]


def _flag(cls: type[_B], value: object, path: str, names: tuple[str, ...], d: Dialect) -> _B:
    return cls(_bits(value, path, names, _FLAG_SIZES[cls], d))


def _degrees_to_units(value: object, path: str, per_degree: Decimal) -> int:
    """ODE degrees (or metres) -> exact J2735 integer units; refuses inexact values."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise DecodeError(path, "a number", value)
    if not abs(value) <= _ODE_NUMBER_MAX:  # also NaN; never converts a huge int to text
        raise DecodeError(path, f"a finite number of magnitude <= {_ODE_NUMBER_MAX:g}", value)
    try:
        # The shortest decimal that round-trips: the number as the sender wrote it.
        exact = Decimal(int(value)) if isinstance(value, int) else Decimal(float.__repr__(value))
        scaled = exact * per_degree
    except InvalidOperation as exc:
        raise DecodeError(path, "a finite number", value) from exc
    if not scaled.is_finite() or scaled != scaled.to_integral_value():
        raise DecodeError(path, f"a multiple of {1 / per_degree}", value)
    return int(scaled)


# ---------------------------------------------------------------- MAP


def _reference_id(value: object, path: str, d: Dialect) -> IntersectionReferenceId:
    node = _mapping(value, path)
    region = _opt_int(node, "region", path, 0, 65535, d)
    ident = _req_int(node, "id", path, 0, 65535, d)
    return _make(path, lambda: IntersectionReferenceId(id=ident, region=region))


def _position(value: object, path: str, d: Dialect) -> Position3D:
    node = _mapping(value, path)
    if d.ode:
        lat = _degrees_to_units(
            _ode_degrees(node, ("latitude",), path, "lat", d), _join(path, "lat"), _E7_PER_DEG
        )
        lon = _degrees_to_units(
            _ode_degrees(node, ("longitude",), path, "long", d), _join(path, "long"), _E7_PER_DEG
        )
        raw_el = _get(node, "elevation", d)
        elevation = (
            None
            if raw_el is None
            else _degrees_to_units(raw_el, _join(path, "elevation"), _DM_PER_M)
        )
        lat = _int(lat, _join(path, "lat"), *_LAT_WIRE, d)
        lon = _int(lon, _join(path, "long"), *_LON_WIRE, d)
        if elevation is not None:
            elevation = _int(elevation, _join(path, "elevation"), *_ELEVATION_WIRE, d)
    else:
        lat = _req_int(node, "lat", path, *_LAT_WIRE, d)
        lon = _req_int(node, "long", path, *_LON_WIRE, d)
        elevation = _opt_int(node, "elevation", path, *_ELEVATION_WIRE, d)
    el_dm = None if elevation == _ELEVATION_UNKNOWN else elevation
    return _make(path, lambda: Position3D(lat_e7=lat, lon_e7=lon, elevation_dm=el_dm))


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


# ---------------------------------------------------------------- SPaT


def _timing(value: object, path: str, d: Dialect) -> TimeChangeDetails:
    node = _mapping(value, path)
    hi = time_mark_max(d.edition)  # the edition's TimeMark range (0..36001 or 0..36111)
    start = _opt_int(node, "startTime", path, 0, hi, d)
    min_end = _req_int(node, "minEndTime", path, 0, hi, d)
    max_end = _opt_int(node, "maxEndTime", path, 0, hi, d)
    likely = _opt_int(node, "likelyTime", path, 0, hi, d)
    confidence = _opt_int(node, "confidence", path, 0, 15, d)
    next_time = _opt_int(node, "nextTime", path, 0, hi, d)
    return _make(
        path,
        lambda: TimeChangeDetails(
            min_end_ds=min_end,
            start_ds=start,
            max_end_ds=max_end,
            likely_ds=likely,
            confidence=confidence,
            next_ds=next_time,
        ),
    )


def _advisory(value: object, path: str, d: Dialect) -> AdvisorySpeed:
    node = _mapping(value, path)
    kind = _enum(_required(node, "type", path, d), _join(path, "type"), _ADVISORY_BY_KEY)
    speed = _opt_int(node, "speed", path, 0, _SPEED_ADVICE_UNAVAILABLE, d)
    raw_conf = _get(node, "confidence", d)
    confidence = (
        None if raw_conf is None else _enum(raw_conf, _join(path, "confidence"), _CONFIDENCE_BY_KEY)
    )
    distance = _opt_int(node, "distance", path, 0, 10000, d)
    user_class = _opt_int(node, "class", path, 0, 255, d, "classId")
    return _make(
        path,
        lambda: AdvisorySpeed(
            type=kind,
            speed_01mps=None if speed == _SPEED_ADVICE_UNAVAILABLE else speed,
            confidence=confidence,
            distance_m=distance,
            user_class=user_class,
        ),
    )


def _event(value: object, path: str, d: Dialect) -> MovementEvent:
    node = _mapping(value, path)
    state = _enum(_required(node, "eventState", path, d), _join(path, "eventState"), _PHASE_BY_KEY)
    raw_timing = _get(node, "timing", d)
    timing = None if raw_timing is None else _timing(raw_timing, _join(path, "timing"), d)
    speeds: tuple[AdvisorySpeed, ...] = ()
    raw_speeds = _get(node, "speeds", d)
    if raw_speeds is not None:
        sp_path = _join(path, "speeds")
        items = _seq_of(raw_speeds, sp_path, "AdvisorySpeed", d)
        speeds = tuple(_advisory(x, f"{sp_path}[{i}]", d) for i, x in enumerate(items))
    return _make(path, lambda: MovementEvent(state=state, timing=timing, speeds=speeds))


def _opt_bool(node: Mapping[str, object], name: str, path: str, d: Dialect) -> bool | None:
    # BOOLEAN: a JSON/asn1tools bool, or XER's empty element <true/> / <false/>.
    value = _get(node, name, d)
    if value is None:
        return None
    if isinstance(value, bool):
        return value
    if d.xer and isinstance(value, Mapping) and len(value) == 1:
        ((key, empty),) = value.items()
        if key in ("true", "false") and empty in ("", None):
            return bool(key == "true")
    raise DecodeError(_join(path, name), "a BOOLEAN", value)


def _zone_length(node: Mapping[str, object], name: str, path: str, d: Dialect) -> int | None:
    # DE_ZoneLength 0..10000 m, 0 "unknown".
    value = _opt_int(node, name, path, 0, 10000, d)
    return None if value == 0 else value


def _maneuver_assist(value: object, path: str, d: Dialect) -> ConnectionManeuverAssist:
    node = _mapping(value, path)
    connection = _req_int(node, "connectionID", path, 0, 255, d)
    queue = _zone_length(node, "queueLength", path, d)
    storage = _zone_length(node, "availableStorageLength", path, d)
    wait = _opt_bool(node, "waitOnStop", path, d)
    ped = _opt_bool(node, "pedBicycleDetect", path, d)
    return _make(
        path,
        lambda: ConnectionManeuverAssist(
            connection_id=connection,
            queue_length_m=queue,
            available_storage_m=storage,
            wait_on_stop=wait,
            ped_bicycle_detect=ped,
        ),
    )


def _movement(value: object, path: str, d: Dialect) -> MovementState:
    node = _mapping(value, path)
    name = _opt_name(node, "movementName", path, d)
    group = _req_int(node, "signalGroup", path, 0, 255, d)
    e_path = _join(path, "state-time-speed")
    raw_events = _required(node, "state-time-speed", path, d, "state_time_speed")
    items = _seq_of(raw_events, e_path, "MovementEvent", d)
    events = tuple(_event(x, f"{e_path}[{i}]", d) for i, x in enumerate(items))
    assist: tuple[ConnectionManeuverAssist, ...] = ()
    raw_assist = _get(node, "maneuverAssistList", d)
    if raw_assist is not None:
        a_path = _join(path, "maneuverAssistList")
        a_items = _seq_of(raw_assist, a_path, "ConnectionManeuverAssist", d)
        assist = tuple(_maneuver_assist(x, f"{a_path}[{i}]", d) for i, x in enumerate(a_items))
    return _make(
        path,
        lambda: MovementState(signal_group=group, events=events, name=name, maneuver_assist=assist),
    )


def _intersection_state(value: object, path: str, d: Dialect) -> IntersectionState:
    node = _mapping(value, path)
    name = _opt_name(node, "name", path, d)
    ident = _reference_id(_required(node, "id", path, d), _join(path, "id"), d)
    revision = _req_int(node, "revision", path, 0, 127, d)
    raw_status = _required(node, "status", path, d)
    if d.ode and isinstance(raw_status, str):
        # Early ODE versions wrote one IntersectionStatusObject name here, taken from the
        # BIT STRING read as a number: at most one bit survives, and "all bits clear"
        # became "manualControlIsEnabled". Schemas 6 and 8 write named booleans.
        raise DecodeError(_join(path, "status"), _ODE_STATUS_EXPECTED, raw_status)
    status = _flag(IntersectionStatus, raw_status, _join(path, "status"), _STATUS_BITS, d)
    moy = _opt_int(node, "moy", path, 0, 527040, d)
    stamp = _opt_int(node, "timeStamp", path, 0, 65535, d)
    enabled: tuple[int, ...] = ()
    raw_enabled = _get(node, "enabledLanes", d)
    if raw_enabled is not None:
        en_path = _join(path, "enabledLanes")
        items = _seq_of(raw_enabled, en_path, "LaneID", d)
        enabled = tuple(_int(x, f"{en_path}[{i}]", 0, 255, d) for i, x in enumerate(items))
    st_path = _join(path, "states")
    raw_states = _seq_of(_required(node, "states", path, d), st_path, "MovementState", d)
    states = tuple(_movement(x, f"{st_path}[{i}]", d) for i, x in enumerate(raw_states))
    return _make(
        path,
        lambda: IntersectionState(
            id=ident,
            revision=revision,
            status=status,
            states=states,
            moy=moy,
            timestamp_ms=stamp,
            enabled_lanes=enabled,
            name=name,
        ),
    )


def build_spat(value: object, d: Dialect) -> Spat:
    """MSG_SPAT from a normalised tree (paths start at the SPAT fields)."""
    node = _mapping(value, "SPAT")
    moy = _opt_int(node, "timeStamp", "", 0, 527040, d)
    name = _opt_name(node, "name", "", d)
    raw = _required(node, "intersections", "", d, "intersectionStateList")
    items = _seq_of(raw, "intersections", "IntersectionState", d)
    states = tuple(_intersection_state(x, f"intersections[{i}]", d) for i, x in enumerate(items))
    return _make("", lambda: Spat(intersections=states, moy=moy, name=name))
