"""SAE J2735 BasicSafetyMessage (BSM) coreData: the vehicle's own position report.

The model holds integer J2735 units, as sent, with unit-named accessors (``speed_mps``,
``heading_deg``); the J2735 "unavailable" sentinels become ``None`` at the boundary
(``docs/conventions.md``). Only ``coreData`` is modelled (``brakes`` and ``partII`` are not
read). :func:`fix_from_bsm` turns a BSM and its receive time into an
:class:`~glosa_core.app.Fix`; the time rule is in ``docs/conventions.md`` ("BSM time").

========================  ======================  =====================  ================
J2735 field               model field             unit                   sentinel -> None
========================  ======================  =====================  ================
id (TemporaryID)          temporary_id            4 octets               -
msgCnt                    msg_cnt                 0..127                 -
secMark (DSecond)         sec_mark_ms             ms in the minute       65535
lat / long                lat_e7 / lon_e7         1e-7 degree            900000001 /
                                                                         1800000001
elev                      elevation_dm            0.1 m                  -4096
accuracy.semiMajor/Minor  semi_major/minor_005m   0.05 m                 255
accuracy.orientation      orientation_u           360/65535 degree       65535
transmission              transmission            TransmissionState      (an enum value)
speed                     speed_002mps            0.02 m/s               8191
heading                   heading_00125deg        0.0125 degree          28800
angle                     angle_15deg             1.5 degree             127
accelSet.long / lat       long/lat_001mps2        0.01 m/s^2             2001
accelSet.vert             vert_002g               0.02 G                 -127
accelSet.yaw              yaw_001degps            0.01 degree/s          (ODE: absent)
size.width / length       width_cm / length_cm    cm                     0
========================  ======================  =====================  ================
"""

from __future__ import annotations

import enum
from dataclasses import dataclass
from typing import Final, final

from glosa_core._check import check_finite, check_int, check_optional_int
from glosa_core.app import Fix
from glosa_core.errors import InvalidInputError
from glosa_core.timemark import message_time_unix

__all__ = [
    "BSM_TIME_WINDOW_S",
    "AccelerationSet4Way",
    "BasicSafetyMessage",
    "BsmCoreData",
    "PositionalAccuracy",
    "TransmissionState",
    "VehicleSize",
    "fix_from_bsm",
]

BSM_TIME_WINDOW_S: Final = 30.0
"""A BSM's secMark is placed in the minute that puts it within this many seconds of the
receive time (the nearest such instant; see :func:`fix_from_bsm`)."""

# J2735 ranges of the values the model holds (the sentinels are outside them: None).
LAT_E7_MAX: Final = 900000000  # DE_Latitude; 900000001 unavailable
LON_E7_MIN: Final = -1799999999  # DE_Longitude; 1800000001 unavailable
LON_E7_MAX: Final = 1800000000
ELEVATION_DM_MIN: Final = -4095  # DE_Elevation; -4096 unknown
ELEVATION_DM_MAX: Final = 61439
SEC_MARK_MS_MAX: Final = 60999  # DE_DSecond 60000..60999 leap second; 65535 unavailable
SPEED_002MPS_MAX: Final = 8190  # DE_Speed; 8191 unavailable
HEADING_00125DEG_MAX: Final = 28799  # DE_Heading; 28800 unavailable
ANGLE_15DEG_MIN: Final = -126  # DE_SteeringWheelAngle; 127 unavailable
ANGLE_15DEG_MAX: Final = 126
SEMI_AXIS_005M_MAX: Final = 254  # DE_SemiMajorAxisAccuracy (254: >= 12.7 m); 255 unavailable
ORIENTATION_U_MAX: Final = 65534  # DE_SemiMajorAxisOrientation; 65535 unavailable
ACCEL_001MPS2_MAX: Final = 2000  # DE_Acceleration -2000..2000; 2001 unavailable
VERT_002G_MIN: Final = -126  # DE_VerticalAcceleration -126..127; -127 unavailable
VERT_002G_MAX: Final = 127
YAW_001DEGPS_MAX: Final = 32767  # DE_YawRate -32767..32767
WIDTH_CM_MAX: Final = 1023  # DE_VehicleWidth; 0 unavailable
LENGTH_CM_MAX: Final = 4095  # DE_VehicleLength; 0 unavailable
_ORIENTATION_DEG_PER_U: Final = 360.0 / 65535.0  # DE_SemiMajorAxisOrientation LSB


@enum.unique
class TransmissionState(enum.Enum):
    """DE_TransmissionState, by its J2735 code.

    >>> TransmissionState.UNAVAILABLE.asn1_name
    'unavailable'
    """

    NEUTRAL = 0
    PARK = 1
    FORWARD_GEARS = 2
    REVERSE_GEARS = 3
    RESERVED1 = 4
    RESERVED2 = 5
    RESERVED3 = 6
    UNAVAILABLE = 7

    @property
    def asn1_name(self) -> str:
        """The ASN.1 identifier (``forwardGears``)."""
        head, *rest = self.name.lower().split("_")
        return head + "".join(part.capitalize() for part in rest)


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class PositionalAccuracy:
    """DF_PositionalAccuracy: the 1-sigma error ellipse of the position.

    >>> PositionalAccuracy(semi_major_005m=186, semi_minor_005m=241).semi_major_m
    9.3
    """

    semi_major_005m: int | None
    semi_minor_005m: int | None
    orientation_u: int | None = None

    def __post_init__(self) -> None:
        check_optional_int("semi_major_005m", self.semi_major_005m, 0, SEMI_AXIS_005M_MAX)
        check_optional_int("semi_minor_005m", self.semi_minor_005m, 0, SEMI_AXIS_005M_MAX)
        check_optional_int("orientation_u", self.orientation_u, 0, ORIENTATION_U_MAX)

    @property
    def semi_major_m(self) -> float | None:
        """Semi-major axis, m (``None`` unavailable)."""
        return None if self.semi_major_005m is None else self.semi_major_005m / 20.0

    @property
    def semi_minor_m(self) -> float | None:
        """Semi-minor axis, m (``None`` unavailable)."""
        return None if self.semi_minor_005m is None else self.semi_minor_005m / 20.0

    @property
    def orientation_deg(self) -> float | None:
        """Orientation of the semi-major axis, degrees clockwise from true north."""
        return None if self.orientation_u is None else self.orientation_u * _ORIENTATION_DEG_PER_U


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class AccelerationSet4Way:
    """DF_AccelerationSet4Way (``None``: unavailable).

    >>> AccelerationSet4Way(long_001mps2=27, lat_001mps2=0, vert_002g=0, yaw_001degps=0).long_mps2
    0.27
    """

    long_001mps2: int | None
    lat_001mps2: int | None
    vert_002g: int | None
    yaw_001degps: int | None

    def __post_init__(self) -> None:
        check_optional_int("long_001mps2", self.long_001mps2, -2000, ACCEL_001MPS2_MAX)
        check_optional_int("lat_001mps2", self.lat_001mps2, -2000, ACCEL_001MPS2_MAX)
        check_optional_int("vert_002g", self.vert_002g, VERT_002G_MIN, VERT_002G_MAX)
        check_optional_int("yaw_001degps", self.yaw_001degps, -YAW_001DEGPS_MAX, YAW_001DEGPS_MAX)

    @property
    def long_mps2(self) -> float | None:
        """Longitudinal acceleration, m/s^2 (forward positive)."""
        return None if self.long_001mps2 is None else self.long_001mps2 / 100.0

    @property
    def lat_mps2(self) -> float | None:
        """Lateral acceleration, m/s^2 (right positive)."""
        return None if self.lat_001mps2 is None else self.lat_001mps2 / 100.0

    @property
    def yaw_rate_degps(self) -> float | None:
        """Yaw rate, degrees per second (clockwise positive; ``None``: absent in ODE)."""
        return None if self.yaw_001degps is None else self.yaw_001degps / 100.0


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class VehicleSize:
    """DF_VehicleSize, cm (``None``: unavailable, J2735's 0)."""

    width_cm: int | None
    length_cm: int | None

    def __post_init__(self) -> None:
        check_optional_int("width_cm", self.width_cm, 1, WIDTH_CM_MAX)
        check_optional_int("length_cm", self.length_cm, 1, LENGTH_CM_MAX)


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class BsmCoreData:
    """DF_BSMcoreData in J2735 units (table in the module docstring).

    ``accuracy``, ``transmission``, ``angle_15deg``, ``accel_set`` and ``size`` are
    ``None`` also where an ODE JSON record leaves them out.

    >>> core = BsmCoreData(msg_cnt=37, temporary_id=bytes.fromhex("31325433"),
    ...     sec_mark_ms=25399, lat_e7=405659938, lon_e7=-1050317754, elevation_dm=14409,
    ...     speed_002mps=14, heading_00125deg=25060)
    >>> core.id_hex, core.lat_deg, core.speed_mps, core.heading_deg
    ('31325433', 40.5659938, 0.28, 313.25)
    """

    msg_cnt: int
    temporary_id: bytes
    sec_mark_ms: int | None
    lat_e7: int | None
    lon_e7: int | None
    elevation_dm: int | None
    speed_002mps: int | None
    heading_00125deg: int | None
    accuracy: PositionalAccuracy | None = None
    transmission: TransmissionState | None = None
    angle_15deg: int | None = None
    accel_set: AccelerationSet4Way | None = None
    size: VehicleSize | None = None

    def __post_init__(self) -> None:
        check_int("msg_cnt", self.msg_cnt, 0, 127)
        if not isinstance(self.temporary_id, bytes) or len(self.temporary_id) != 4:
            raise InvalidInputError("temporary_id", "4 octets (bytes)", self.temporary_id)
        check_optional_int("sec_mark_ms", self.sec_mark_ms, 0, SEC_MARK_MS_MAX)
        check_optional_int("lat_e7", self.lat_e7, -LAT_E7_MAX, LAT_E7_MAX)
        check_optional_int("lon_e7", self.lon_e7, LON_E7_MIN, LON_E7_MAX)
        check_optional_int("elevation_dm", self.elevation_dm, ELEVATION_DM_MIN, ELEVATION_DM_MAX)
        check_optional_int("speed_002mps", self.speed_002mps, 0, SPEED_002MPS_MAX)
        check_optional_int("heading_00125deg", self.heading_00125deg, 0, HEADING_00125DEG_MAX)
        check_optional_int("angle_15deg", self.angle_15deg, ANGLE_15DEG_MIN, ANGLE_15DEG_MAX)
        if self.accuracy is not None and not isinstance(self.accuracy, PositionalAccuracy):
            raise InvalidInputError("accuracy", "a PositionalAccuracy or None", self.accuracy)
        if self.transmission is not None and not isinstance(self.transmission, TransmissionState):
            raise InvalidInputError("transmission", "a TransmissionState", self.transmission)
        if self.accel_set is not None and not isinstance(self.accel_set, AccelerationSet4Way):
            raise InvalidInputError("accel_set", "an AccelerationSet4Way or None", self.accel_set)
        if self.size is not None and not isinstance(self.size, VehicleSize):
            raise InvalidInputError("size", "a VehicleSize or None", self.size)

    @property
    def id_hex(self) -> str:
        """The TemporaryID as 8 upper-case hex digits (the vehicle id of a log)."""
        return self.temporary_id.hex().upper()

    @property
    def lat_deg(self) -> float | None:
        """Latitude, WGS-84 degrees."""
        return None if self.lat_e7 is None else self.lat_e7 / 1e7

    @property
    def lon_deg(self) -> float | None:
        """Longitude, WGS-84 degrees."""
        return None if self.lon_e7 is None else self.lon_e7 / 1e7

    @property
    def elevation_m(self) -> float | None:
        """Elevation, m."""
        return None if self.elevation_dm is None else self.elevation_dm / 10.0

    @property
    def speed_mps(self) -> float | None:
        """Speed, m/s."""
        return None if self.speed_002mps is None else self.speed_002mps / 50.0

    @property
    def heading_deg(self) -> float | None:
        """Heading, degrees clockwise from true north, in [0, 360)."""
        return None if self.heading_00125deg is None else self.heading_00125deg / 80.0

    @property
    def steering_angle_deg(self) -> float | None:
        """Steering wheel angle, degrees (clockwise positive)."""
        return None if self.angle_15deg is None else self.angle_15deg * 1.5


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class BasicSafetyMessage:
    """MSG_BasicSafetyMessage (J2735 messageId 20): its coreData (partII is not read)."""

    core_data: BsmCoreData

    def __post_init__(self) -> None:
        if not isinstance(self.core_data, BsmCoreData):
            raise InvalidInputError("core_data", "a BsmCoreData", self.core_data)

    @property
    def vehicle_id(self) -> str:
        """The TemporaryID in hex (``core_data.id_hex``)."""
        return self.core_data.id_hex


def fix_from_bsm(bsm: BasicSafetyMessage, receive_unix_s: float) -> Fix | None:
    """The :class:`~glosa_core.app.Fix` a BSM reports, or ``None`` if it cannot be one.

    Parameters
    ----------
    bsm : BasicSafetyMessage
        The message.
    receive_unix_s : float
        When it was received, UNIX seconds (UTC), ``[0, 32503680000)``.

    Returns
    -------
    Fix or None
        Time: the instant whose second-of-minute is ``secMark`` nearest the receive time,
        i.e. in ``(receive - 30 s, receive + 30 s]`` (:data:`BSM_TIME_WINDOW_S`; the
        disambiguation of :func:`~glosa_core.timemark.message_time_unix`); secMark
        unavailable: the receive time. ``None`` when the position or the speed is
        unavailable (no fix to evaluate). An unavailable heading is ``None`` in the fix.

    Raises
    ------
    InvalidInputError
        ``bsm`` is not a BasicSafetyMessage, or ``receive_unix_s`` is out of range.

    Examples
    --------
    The shipped sample: secMark 25399 ms, received 2024-12-10T17:30:48.095Z.

    >>> core = BsmCoreData(msg_cnt=37, temporary_id=bytes.fromhex("31325433"),
    ...     sec_mark_ms=25399, lat_e7=405659938, lon_e7=-1050317754, elevation_dm=14409,
    ...     speed_002mps=14, heading_00125deg=25060)
    >>> fix = fix_from_bsm(BasicSafetyMessage(core_data=core), 1733851848.095)
    >>> from glosa_core.sim.output import utc_iso
    >>> utc_iso(fix.time_unix_s), fix.speed_mps, fix.heading_deg
    ('2024-12-10T17:30:25.399Z', 0.28, 313.25)
    """
    if not isinstance(bsm, BasicSafetyMessage):
        raise InvalidInputError("bsm", "a BasicSafetyMessage", bsm)
    receive = check_finite("receive_unix_s", receive_unix_s)
    core = bsm.core_data
    # The one DSecond rule (timemark), with its window centred on the receive time.
    t = message_time_unix(
        moy=None,
        timestamp_ms=core.sec_mark_ms,
        receive_unix_s=receive,
        clock_skew_s=BSM_TIME_WINDOW_S,
    )
    lat, lon, speed = core.lat_deg, core.lon_deg, core.speed_mps
    if lat is None or lon is None or speed is None:
        return None
    return Fix(
        time_unix_s=receive if t is None else t,
        lat_deg=lat,
        lon_deg=lon,
        speed_mps=speed,
        heading_deg=core.heading_deg,
        elevation_m=core.elevation_m,
    )
