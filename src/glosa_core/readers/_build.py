"""The one place that knows J2735 structure: a normalised tree -> the typed model (private).

This module holds the tree conventions, the :class:`Dialect`, the J2735 name tables and
the primitive readers; the MAP builder (``build_map``) is in
:mod:`glosa_core.readers._build_map` and the SPaT builder (``build_spat``) in
:mod:`glosa_core.readers._build_spat`, both over these primitives.

Every form's reader turns its input into a tree of plain Python values and hands it to a
builder with a :class:`Dialect` that says which syntactic spellings the form uses:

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

import functools
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from decimal import Decimal, InvalidOperation
from typing import Final, Generic, TypeVar, final

from glosa_core._bits import BitString
from glosa_core.edition import J2735Edition
from glosa_core.errors import DecodeError, InvalidInputError
from glosa_core.mapdata import (
    NODE_XY_BITS,
    AllowedManeuvers,
    IntersectionReferenceId,
    LaneDirection,
    LaneSharing,
    LaneType,
    NodeKind,
    Position3D,
    SpeedLimitType,
)
from glosa_core.signal import MovementPhaseState
from glosa_core.spat import (
    AdvisorySpeedType,
    IntersectionStatus,
    MovementState,
)

__all__ = ["Dialect", "Memo", "XerList", "XerText", "xer_int"]

_T = TypeVar("_T")
_V = TypeVar("_V")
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
class Memo(Generic[_V]):
    """The last ``entries`` values put, by text key (private: the MAP and movement memos
    of :class:`~glosa_core.logs.LogReader`). :meth:`get` makes what it finds the most
    recent; :meth:`put` forgets the least recently used past ``entries``."""

    __slots__ = ("_held", "entries")

    def __init__(self, entries: int) -> None:
        self.entries = entries
        self._held: dict[str, _V] = {}  # least recently used first

    def get(self, key: str) -> _V | None:
        """The value held under ``key`` (now the most recent), or ``None``."""
        held = self._held.pop(key, None)
        if held is not None:
            self._held[key] = held
        return held

    def put(self, key: str, value: _V) -> None:
        """Hold ``value`` under ``key``, forgetting the least recently used past
        ``entries``."""
        self._held[key] = value
        if len(self._held) > self.entries:
            del self._held[next(iter(self._held))]

    def __len__(self) -> int:
        return len(self._held)


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class Dialect:
    """How a form spells the tree (see the module docstring). ``movements``: a memo of
    decoded movements by the ``repr`` of their tree, for trees parsed from JSON and all
    read in this dialect (``_build_spat._movement_of``; ``None``: every one decoded)."""

    ode: bool = False
    xer: bool = False
    edition: J2735Edition = J2735Edition.J2735_2016
    movements: Memo[MovementState] | None = field(default=None, compare=False, repr=False)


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
    if type(value) is dict:  # a parsed JSON object: the common case, without the ABC check
        return value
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
    if type(value) is int and lo <= value <= hi:  # the common case, checked at once
        return value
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
    if type(value) is int and lo <= value <= hi:  # as _int, without building the path
        return value
    return None if value is None else _int(value, _join(path, name), lo, hi, d)


def _req_int(
    node: Mapping[str, object], name: str, path: str, lo: int, hi: int, d: Dialect, *aliases: str
) -> int:
    value = _required(node, name, path, d, *aliases)
    if type(value) is int and lo <= value <= hi:  # as _int, without building the path
        return value
    return _int(value, _join(path, name), lo, hi, d)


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


# Powers of ten by the fraction digits of a float's repr without exponent (at most 21).
_POW10: Final[tuple[int, ...]] = tuple(10**i for i in range(24))


@functools.cache  # called with the readers' few scale constants
def _whole_scale(per_degree: Decimal) -> int | None:
    """``per_degree`` as an int where it is whole and small enough that the decimal
    product of a 17-digit number by it (28 digits of precision) is never rounded."""
    whole = per_degree == per_degree.to_integral_value() and 0 < per_degree <= 10**10
    return int(per_degree) if whole else None


def _exact_units(value: object, per_degree: Decimal) -> int | None:
    """:func:`_degrees_to_units` in integer arithmetic where that gives its result;
    ``None`` where it cannot tell (the caller then takes :func:`_decimal_units`).

    That is where ``per_degree`` is a whole number up to 1e10, and the value an ``int`` or
    a ``float`` whose ``repr`` has no exponent, of magnitude up to 1e15, and a whole
    number of units: the digits of ``repr`` times the scale, divided by the power of ten
    of its fraction. The decimal product of :func:`_decimal_units` is exact there too
    (17 significant digits times 11 at most fits its 28), so both are equal.
    """
    if type(value) is float and -_ODE_NUMBER_MAX <= value <= _ODE_NUMBER_MAX:
        scale = _whole_scale(per_degree)
        if scale is not None:
            text = float.__repr__(value)
            if "e" not in text:
                whole, _, fraction = text.partition(".")
                units, rest = divmod(int(whole + fraction) * scale, _POW10[len(fraction)])
                if rest == 0:
                    return units
    elif type(value) is int and -_ODE_NUMBER_MAX <= value <= _ODE_NUMBER_MAX:
        scale = _whole_scale(per_degree)
        if scale is not None:
            return value * scale
    return None


def _degrees_to_units(value: object, path: str, per_degree: Decimal) -> int:
    """ODE degrees (or metres) -> exact J2735 integer units; refuses inexact values.

    The units are the number as its sender wrote it (the shortest decimal that
    round-trips, ``repr``) times ``per_degree``, exactly (:func:`_decimal_units`, its
    definition; :func:`_exact_units` where integer arithmetic gives the same).
    """
    units = _exact_units(value, per_degree)
    return _decimal_units(value, path, per_degree) if units is None else units


def _decimal_units(value: object, path: str, per_degree: Decimal) -> int:
    """:func:`_degrees_to_units` in decimal arithmetic (its definition, and its errors)."""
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
