"""BasicSafetyMessage coreData from a normalised tree (private; the BSM twin of ``_build``).

The spellings per form are those of ``_build`` (same :class:`Dialect`); BSM-specific ones:

* ``id`` (TemporaryID, OCTET STRING SIZE(4)): 8 hex digits (XER, JER, ODE) or 4 ``bytes``
  (asn1tools).
* ODE JSON writes ``position {latitude, longitude, elevation}`` in degrees and metres,
  ``speed`` m/s, ``heading`` and ``angle`` degrees, ``accuracy`` semi-axes in metres and
  orientation in degrees, ``accelSet {accelLong, accelLat, accelVert, accelYaw}`` in
  m/s^2, G and degree/s; an unavailable value is absent or ``null`` (schema 6 writes the
  nulls, schema 8 omits the field). Each is converted back to the exact J2735 integer
  (orientation: the nearest unit, its LSB 360/65535 degree not being decimal).
* XER and JER spell the elevation ``elev`` (J2735); the sentinels map to ``None``.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Mapping
from decimal import Decimal, InvalidOperation
from typing import Final, TypeVar

from glosa_core.bsm import AccelerationSet4Way as Accel
from glosa_core.bsm import (
    BasicSafetyMessage,
    BsmCoreData,
    PositionalAccuracy,
    TransmissionState,
    VehicleSize,
)
from glosa_core.errors import DecodeError
from glosa_core.readers._build import (
    Dialect,
    _degrees_to_units,
    _enum,
    _exact_units,
    _get,
    _int,
    _join,
    _key,
    _mapping,
    _opt_int,
    _req_int,
    _required,
)
from glosa_core.readers._build import _make as _build_make

__all__ = ["build_bsm"]

_T = TypeVar("_T")
_HEX4: Final = re.compile(r"[0-9A-Fa-f]{8}")
# Wire ranges (sentinels included) and sentinels, J2735 DE_*.
_LAT: Final = (-900000000, 900000001)
_LAT_NA: Final = 900000001
_LON: Final = (-1799999999, 1800000001)
_LON_NA: Final = 1800000001
_ELEV: Final = (-4096, 61439)
_ELEV_NA: Final = -4096
_SEC_MARK_NA: Final = 65535
_SPEED_NA: Final = 8191
_HEADING_NA: Final = 28800
_ANGLE_NA: Final = 127
_AXIS_NA: Final = 255
_ORIENT_NA: Final = 65535
_ACCEL_NA: Final = 2001
_VERT_NA: Final = -127
# ODE units -> J2735 units.
_PER_DEG_E7: Final = Decimal(10_000_000)
_PER_M_DM: Final = Decimal(10)
_PER_MPS: Final = Decimal(50)  # 0.02 m/s
_PER_HEADING_DEG: Final = Decimal(80)  # 0.0125 degree
_PER_ANGLE_DEG: Final = Decimal(2) / Decimal(3)  # 1.5 degree
_PER_AXIS_M: Final = Decimal(20)  # 0.05 m
_PER_ORIENT_DEG: Final = Decimal(65535) / Decimal(360)
_PER_ACCEL: Final = Decimal(100)  # 0.01 m/s^2, 0.01 degree/s
_PER_VERT_G: Final = Decimal(50)  # 0.02 G
_TRANSMISSION_BY_KEY: Final = {_key(t.asn1_name): t for t in TransmissionState}

_FIELD_OF_PARAMETER: Final = {
    "msg_cnt": "msgCnt",
    "temporary_id": "id",
    "sec_mark_ms": "secMark",
    "lat_e7": "lat",
    "lon_e7": "long",
    "elevation_dm": "elev",
    "speed_002mps": "speed",
    "heading_00125deg": "heading",
    "angle_15deg": "angle",
    "semi_major_005m": "semiMajor",
    "semi_minor_005m": "semiMinor",
    "orientation_u": "orientation",
    "long_001mps2": "long",
    "lat_001mps2": "lat",
    "vert_002g": "vert",
    "yaw_001degps": "yaw",
    "width_cm": "width",
    "length_cm": "length",
}


def _make(path: str, factory: Callable[[], _T]) -> _T:
    return _build_make(path, factory, _FIELD_OF_PARAMETER)


def _temporary_id(value: object, path: str) -> bytes:
    if isinstance(value, bytes):
        if len(value) != 4:
            raise DecodeError(path, "a TemporaryID of 4 octets", value)
        return value
    if isinstance(value, str) and _HEX4.fullmatch(value.strip()):
        return bytes.fromhex(value.strip())
    raise DecodeError(path, "a TemporaryID of 4 octets (8 hex digits)", value)


def _wire(
    node: Mapping[str, object],
    name: str,
    path: str,
    bounds: tuple[int, int],
    na: int | None,
    d: Dialect,
    *,
    required: bool = True,
) -> int | None:
    """A J2735 INTEGER field with its sentinel (``na``) read as ``None``."""
    lo, hi = bounds
    if required:
        value: int | None = _req_int(node, name, path, lo, hi, d)
    else:
        value = _opt_int(node, name, path, lo, hi, d)
    return None if value == na else value


def _ode_units(
    node: Mapping[str, object],
    name: str,
    path: str,
    per: Decimal,
    bounds: tuple[int, int],
    na: int | None,
    d: Dialect,
    *,
    nearest: bool = False,
) -> int | None:
    """An ODE value in SI units or degrees -> the J2735 integer; absent/null -> None."""
    raw = _get(node, name, d)
    if raw is None:
        return None
    if not nearest:  # the common case, without building the field's path
        exact = _exact_units(raw, per)
        if exact is not None and bounds[0] <= exact <= bounds[1]:
            return None if exact == na else exact
    field_path = _join(path, name)
    if nearest:
        if isinstance(raw, bool) or not isinstance(raw, int | float):
            raise DecodeError(field_path, "a number", raw)
        try:
            units = int((Decimal(repr(raw)) * per).to_integral_value())
        except (InvalidOperation, ValueError, OverflowError) as exc:
            raise DecodeError(field_path, "a finite number", raw) from exc
    else:
        units = _degrees_to_units(raw, field_path, per)
    value = _int(units, field_path, *bounds, d)
    return None if value == na else value


def _accuracy(value: object, path: str, d: Dialect) -> PositionalAccuracy:
    node = _mapping(value, path)
    if d.ode:
        major = _ode_units(node, "semiMajor", path, _PER_AXIS_M, (0, 255), _AXIS_NA, d)
        minor = _ode_units(node, "semiMinor", path, _PER_AXIS_M, (0, 255), _AXIS_NA, d)
        orient = _ode_units(
            node, "orientation", path, _PER_ORIENT_DEG, (0, 65535), _ORIENT_NA, d, nearest=True
        )
    else:
        major = _wire(node, "semiMajor", path, (0, 255), _AXIS_NA, d)
        minor = _wire(node, "semiMinor", path, (0, 255), _AXIS_NA, d)
        orient = _wire(node, "orientation", path, (0, 65535), _ORIENT_NA, d)
    return _make(
        path,
        lambda: PositionalAccuracy(
            semi_major_005m=major, semi_minor_005m=minor, orientation_u=orient
        ),
    )


def _accel(value: object, path: str, d: Dialect) -> Accel:
    node = _mapping(value, path)
    accel = (-2000, 2001)
    if d.ode:
        lon = _ode_units(node, "accelLong", path, _PER_ACCEL, accel, _ACCEL_NA, d)
        lat = _ode_units(node, "accelLat", path, _PER_ACCEL, accel, _ACCEL_NA, d)
        vert = _ode_units(node, "accelVert", path, _PER_VERT_G, (-127, 127), _VERT_NA, d)
        yaw = _ode_units(node, "accelYaw", path, _PER_ACCEL, (-32767, 32767), None, d)
    else:
        lon = _wire(node, "long", path, accel, _ACCEL_NA, d)
        lat = _wire(node, "lat", path, accel, _ACCEL_NA, d)
        vert = _wire(node, "vert", path, (-127, 127), _VERT_NA, d)
        yaw = _wire(node, "yaw", path, (-32767, 32767), None, d)
    return _make(
        path,
        lambda: Accel(long_001mps2=lon, lat_001mps2=lat, vert_002g=vert, yaw_001degps=yaw),
    )


def _size(value: object, path: str, d: Dialect) -> VehicleSize:
    node = _mapping(value, path)
    width = _wire(node, "width", path, (0, 1023), 0, d, required=not d.ode)
    length = _wire(node, "length", path, (0, 4095), 0, d, required=not d.ode)
    return _make(path, lambda: VehicleSize(width_cm=width, length_cm=length))


def _optional(
    node: Mapping[str, object],
    name: str,
    path: str,
    d: Dialect,
    read: Callable[[object, str, Dialect], _T],
) -> _T | None:
    """A coreData member that ODE may leave out (mandatory in the other forms)."""
    raw = _get(node, name, d) if d.ode else _required(node, name, path, d)
    return None if raw is None else read(raw, _join(path, name), d)


def _transmission(value: object, path: str, _d: Dialect) -> TransmissionState:
    return _enum(value, path, _TRANSMISSION_BY_KEY)


def _core(value: object, path: str, d: Dialect) -> BsmCoreData:
    node = _mapping(value, path)
    msg_cnt = _int(_required(node, "msgCnt", path, d), _join(path, "msgCnt"), 0, 127, d)
    temporary_id = _temporary_id(_required(node, "id", path, d), _join(path, "id"))
    sec_mark = _wire(node, "secMark", path, (0, 65535), _SEC_MARK_NA, d)
    if sec_mark is not None and sec_mark > 60999:
        raise DecodeError(_join(path, "secMark"), "0..60999 or 65535 (reserved)", sec_mark)
    if d.ode:
        p_path = _join(path, "position")
        position = _mapping(_required(node, "position", path, d), p_path)
        lat = _ode_units(position, "latitude", p_path, _PER_DEG_E7, _LAT, _LAT_NA, d)
        lon = _ode_units(position, "longitude", p_path, _PER_DEG_E7, _LON, _LON_NA, d)
        elev = _ode_units(position, "elevation", p_path, _PER_M_DM, _ELEV, _ELEV_NA, d)
        speed = _ode_units(node, "speed", path, _PER_MPS, (0, 8191), _SPEED_NA, d)
        heading = _ode_units(node, "heading", path, _PER_HEADING_DEG, (0, 28800), _HEADING_NA, d)
        angle = _ode_units(node, "angle", path, _PER_ANGLE_DEG, (-126, 127), _ANGLE_NA, d)
    else:
        lat = _wire(node, "lat", path, _LAT, _LAT_NA, d)
        lon = _wire(node, "long", path, _LON, _LON_NA, d)
        elev = _wire(node, "elev", path, _ELEV, _ELEV_NA, d)
        speed = _wire(node, "speed", path, (0, 8191), _SPEED_NA, d)
        heading = _wire(node, "heading", path, (0, 28800), _HEADING_NA, d)
        angle = _wire(node, "angle", path, (-126, 127), _ANGLE_NA, d)
    accuracy = _optional(node, "accuracy", path, d, _accuracy)
    transmission = _optional(node, "transmission", path, d, _transmission)
    accel = _optional(node, "accelSet", path, d, _accel)
    size = _optional(node, "size", path, d, _size)
    return _make(
        path,
        lambda: BsmCoreData(
            msg_cnt=msg_cnt,
            temporary_id=temporary_id,
            sec_mark_ms=sec_mark,
            lat_e7=lat,
            lon_e7=lon,
            elevation_dm=elev,
            speed_002mps=speed,
            heading_00125deg=heading,
            accuracy=accuracy,
            transmission=transmission,
            angle_15deg=angle,
            accel_set=accel,
            size=size,
        ),
    )


def build_bsm(value: object, d: Dialect) -> BasicSafetyMessage:
    """MSG_BasicSafetyMessage from a normalised tree (paths start at ``coreData``)."""
    node = _mapping(value, "BasicSafetyMessage")
    core = _core(_required(node, "coreData", "", d), "coreData", d)
    return BasicSafetyMessage(core_data=core)
