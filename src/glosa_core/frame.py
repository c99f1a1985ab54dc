"""The local east-north-up frame about a MAP reference point.

A :class:`LocalFrame` turns WGS-84 geodetic positions (latitude, longitude in degrees,
height above the ellipsoid in metres) into the flat local frame in which J2735 node
offsets are given, and back.

The horizontal plane
--------------------
J2735 gives node offsets in "a flat earth projection centered on" the reference point and
does not name the projection. glosa_core uses the plane tangent to the WGS-84 ellipsoid at
the reference point (:attr:`HorizontalPlane.ELLIPSOID`, the default): a point's
``east_m``/``north_m`` are the east and north components, in the topocentric frame at the
reference point, of the point's foot on the ellipsoid (the point moved along its own
ellipsoid normal to height 0). Horizontal coordinates therefore do not depend on the
point's height, so GNSS height noise never stretches a position. Within 500 m this agrees
with an azimuthal equidistant projection to 0.001 mm.

:attr:`HorizontalPlane.REFERENCE_ELEVATION` instead takes the foot at the reference
point's height: distances grow by ``(R + h) / R`` (12.7 cm at 480 m for 1677 m).

``up_m`` is the height difference ``h_m - ref_h_m`` along the ellipsoid normal (J2735
elevations are heights above the ellipsoid), not the topocentric up component.

Two implementations
-------------------
:meth:`LocalFrame.to_enu` / :meth:`LocalFrame.to_enu_array` go through PROJ (``cart`` then
``topocentric``, one reusable :class:`pyproj.Transformer`): they define the frame.
:meth:`LocalFrame.to_enu_fast` / :meth:`LocalFrame.to_enu_fast_array` compute the same
thing in closed form in plain ``math`` / numpy (geodetic to ECEF, rotated about the
precomputed reference); their agreement with PROJ is :data:`FAST_VS_PROJ_ATOL_M`, tested.
The inverse (:meth:`LocalFrame.from_enu`) goes through PROJ.

Accuracy bounds (tested; see ``docs/conventions.md``): :data:`ENU_ORACLE_ATOL_M` against
pymap3d and geographiclib within :data:`ACCURACY_RADIUS_M` of the reference point,
:data:`ROUND_TRIP_ATOL_M` for geodetic -> ENU -> geodetic.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass
from typing import Final, final

import numpy as np
import numpy.typing as npt
import pyproj

from glosa_core._check import check_finite, check_range
from glosa_core.errors import InvalidInputError

__all__ = [
    "ACCURACY_RADIUS_M",
    "ENU_ORACLE_ATOL_M",
    "FAST_VS_PROJ_ATOL_M",
    "MATCH_RANGE_M",
    "ROUND_TRIP_ATOL_M",
    "WGS84_A_M",
    "WGS84_F",
    "EnuArray",
    "EnuPoint",
    "GeodeticArray",
    "GeodeticPoint",
    "HorizontalPlane",
    "LocalFrame",
]

FloatArray = npt.NDArray[np.float64]

WGS84_A_M: Final = 6378137.0  # WGS-84 semi-major axis (NGA.STND.0036)
WGS84_F: Final = 1.0 / 298.257223563  # WGS-84 flattening (NGA.STND.0036)
_E2: Final = WGS84_F * (2.0 - WGS84_F)  # first eccentricity squared
_MEAN_RADIUS_M: Final = 6371008.8  # IUGG mean Earth radius, only for a starting guess

ACCURACY_RADIUS_M: Final = 1000.0  # the bounds below hold within this distance
ENU_ORACLE_ATOL_M: Final = 1e-3  # 1 mm against pymap3d / geographiclib
ROUND_TRIP_ATOL_M: Final = 1e-3  # 1 mm geodetic -> ENU -> geodetic
FAST_VS_PROJ_ATOL_M: Final = 1e-6  # 1 micrometre: closed form against PROJ
# Positions farther than this from the reference point (straight line between the feet on
# the ellipsoid) are never matched to a lane: the tangent plane's east and north alone
# cannot tell a point near the reference from one near its antipode. 10 km: the distance
# FAST_VS_PROJ_ATOL_M is tested to, far beyond any intersection's extent.
MATCH_RANGE_M: Final = 10_000.0

_INVERSE_ITERATIONS: Final = 3  # fixed-point steps in from_enu (error shrinks ~1e-7 each)


@enum.unique
class HorizontalPlane(enum.Enum):
    """Where the horizontal plane of a :class:`LocalFrame` touches the vertical.

    ``ELLIPSOID``: tangent to the WGS-84 ellipsoid at the reference point (height 0).
    ``REFERENCE_ELEVATION``: the same orientation, at the reference point's height.
    """

    ELLIPSOID = "ellipsoid"
    REFERENCE_ELEVATION = "reference-elevation"


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class EnuPoint:
    """A position in a :class:`LocalFrame`: metres east, north, and up (height difference)."""

    east_m: float
    north_m: float
    up_m: float

    def __post_init__(self) -> None:
        if not (math.isfinite(self.east_m) and math.isfinite(self.north_m)):
            raise InvalidInputError("east_m/north_m", "finite", (self.east_m, self.north_m))


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class GeodeticPoint:
    """A WGS-84 position: degrees and metres above the ellipsoid."""

    lat_deg: float
    lon_deg: float
    h_m: float


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class EnuArray:
    """Positions in a :class:`LocalFrame`: three float64 arrays of one shape."""

    east_m: FloatArray
    north_m: FloatArray
    up_m: FloatArray

    def __post_init__(self) -> None:
        if not self.east_m.shape == self.north_m.shape == self.up_m.shape:
            raise InvalidInputError("east_m/north_m/up_m", "one shape", self.east_m.shape)


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class GeodeticArray:
    """WGS-84 positions: three float64 arrays of one shape (degrees, metres)."""

    lat_deg: FloatArray
    lon_deg: FloatArray
    h_m: FloatArray


def _proj_transform(
    transformer: pyproj.Transformer,
    x: FloatArray,
    y: FloatArray,
    z: FloatArray,
    *,
    inverse: bool,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    # pyproj's transform returns Any: wrapped here once, typed and checked finite.
    direction = pyproj.enums.TransformDirection.INVERSE if inverse else "FORWARD"
    a, b, c = transformer.transform(x, y, z, direction=direction)
    out = (
        np.asarray(a, dtype=np.float64),
        np.asarray(b, dtype=np.float64),
        np.asarray(c, dtype=np.float64),
    )
    for arr in out:
        if not np.all(np.isfinite(arr)):
            raise InvalidInputError("position", "a position PROJ can transform", arr)
    return out


def _proj_transform_scalar(
    transformer: pyproj.Transformer, x: float, y: float, z: float, *, inverse: bool
) -> tuple[float, float, float]:
    # Scalar twin of _proj_transform: floats in, floats out (PROJ's cheap scalar path).
    direction = pyproj.enums.TransformDirection.INVERSE if inverse else "FORWARD"
    a, b, c = transformer.transform(x, y, z, direction=direction)
    out = (float(a), float(b), float(c))
    if not (math.isfinite(out[0]) and math.isfinite(out[1]) and math.isfinite(out[2])):
        raise InvalidInputError("position", "a position PROJ can transform", (x, y, z))
    return out


def _coerce(name: str, value: npt.ArrayLike) -> FloatArray:
    arr = np.asarray(value, dtype=np.float64)
    if not np.all(np.isfinite(arr)):
        raise InvalidInputError(name, "finite values", value)
    return arr


@final
class LocalFrame:
    """The local frame about a reference point (see the module docstring).

    Parameters
    ----------
    lat_deg, lon_deg : float
        Reference latitude in [-90, 90] and longitude in [-180, 180], degrees (WGS-84).
    h_m : float
        Reference height above the ellipsoid, metres (0 if unknown).
    plane : HorizontalPlane
        Where the horizontal plane lies; default the ellipsoid's tangent plane.

    Examples
    --------
    >>> frame = LocalFrame(lat_deg=39.5952649, lon_deg=-105.0914122, h_m=1677.0)
    >>> p = frame.to_enu(39.5962649, -105.0904122, h_m=1680.0)
    >>> (round(p.east_m, 3), round(p.north_m, 3), p.up_m)
    (85.895, 111.027, 3.0)
    >>> q = frame.from_enu(p.east_m, p.north_m, p.up_m)
    >>> (round(q.lat_deg, 9), round(q.lon_deg, 9), round(q.h_m, 6))
    (39.5962649, -105.0904122, 1680.0)
    """

    __slots__ = (
        "_cos_lat0",
        "_plane_h_m",
        "_sin_lat0",
        "_transformer",
        "_x0_m",
        "_z0_m",
        "h_m",
        "lat_deg",
        "lon_deg",
        "plane",
    )

    def __init__(
        self,
        *,
        lat_deg: float,
        lon_deg: float,
        h_m: float = 0.0,
        plane: HorizontalPlane = HorizontalPlane.ELLIPSOID,
    ) -> None:
        self.lat_deg: Final = check_range("lat_deg", lat_deg, -90.0, 90.0)
        self.lon_deg: Final = check_range("lon_deg", lon_deg, -180.0, 180.0)
        self.h_m: Final = check_finite("h_m", h_m)
        if not isinstance(plane, HorizontalPlane):
            raise InvalidInputError("plane", "a HorizontalPlane", plane)
        self.plane: Final = plane
        plane_h = 0.0 if plane is HorizontalPlane.ELLIPSOID else self.h_m
        self._plane_h_m: Final = plane_h
        self._transformer: Final = pyproj.Transformer.from_pipeline(
            "+proj=pipeline +step +proj=cart +ellps=WGS84 "
            f"+step +proj=topocentric +ellps=WGS84 +lat_0={self.lat_deg!r} "
            f"+lon_0={self.lon_deg!r} +h_0={plane_h!r}"
        )
        phi0 = math.radians(self.lat_deg)
        self._sin_lat0: Final = math.sin(phi0)
        self._cos_lat0: Final = math.cos(phi0)
        n0 = WGS84_A_M / math.sqrt(1.0 - _E2 * self._sin_lat0 * self._sin_lat0)
        # The reference in ECEF rotated about z by -lon0 (so its y is 0).
        self._x0_m: Final = (n0 + plane_h) * self._cos_lat0
        self._z0_m: Final = (n0 * (1.0 - _E2) + plane_h) * self._sin_lat0

    def __repr__(self) -> str:
        return (
            f"LocalFrame(lat_deg={self.lat_deg!r}, lon_deg={self.lon_deg!r}, "
            f"h_m={self.h_m!r}, plane={self.plane})"
        )

    def to_enu(self, lat_deg: float, lon_deg: float, h_m: float | None = None) -> EnuPoint:
        """Geodetic to local, through PROJ (the defining implementation).

        Parameters
        ----------
        lat_deg, lon_deg : float
            Latitude in [-90, 90], longitude in [-180, 180], degrees.
        h_m : float or None
            Height above the ellipsoid, metres; ``None`` = the reference height (up 0).

        Returns
        -------
        EnuPoint
            ``east_m``, ``north_m`` in the horizontal plane, ``up_m = h_m - ref h_m``.

        Raises
        ------
        InvalidInputError
            A coordinate outside its range or not finite.
        """
        lat = check_range("lat_deg", lat_deg, -90.0, 90.0)
        lon = check_range("lon_deg", lon_deg, -180.0, 180.0)
        up = 0.0 if h_m is None else check_finite("h_m", h_m) - self.h_m
        e, n, _ = _proj_transform_scalar(
            self._transformer, lon, lat, self._plane_h_m, inverse=False
        )
        return EnuPoint(east_m=e, north_m=n, up_m=up)

    def to_enu_fast(self, lat_deg: float, lon_deg: float, h_m: float | None = None) -> EnuPoint:
        """Geodetic to local in closed form (plain ``math``), within
        :data:`FAST_VS_PROJ_ATOL_M` of :meth:`to_enu`. Same parameters and result.

        Examples
        --------
        >>> frame = LocalFrame(lat_deg=39.5952649, lon_deg=-105.0914122)
        >>> p = frame.to_enu_fast(39.5962649, -105.0904122)
        >>> (round(p.east_m, 3), round(p.north_m, 3))
        (85.895, 111.027)
        """
        if not (-90.0 <= lat_deg <= 90.0):
            raise InvalidInputError("lat_deg", "a finite number in [-90.0, 90.0]", lat_deg)
        if not (-180.0 <= lon_deg <= 180.0):
            raise InvalidInputError("lon_deg", "a finite number in [-180.0, 180.0]", lon_deg)
        up = 0.0
        if h_m is not None:
            if not math.isfinite(h_m):
                raise InvalidInputError("h_m", "a finite number", h_m)
            up = h_m - self.h_m
        east, north = self._east_north_fast(lat_deg, lon_deg)
        return EnuPoint(east_m=east, north_m=north, up_m=up)

    def _east_north_fast(self, lat_deg: float, lon_deg: float) -> tuple[float, float]:
        # The closed form of to_enu_fast on checked latitude and longitude.
        east, north, _ = self._east_north_up_fast(lat_deg, lon_deg)
        return (east, north)

    def _east_north_up_fast(self, lat_deg: float, lon_deg: float) -> tuple[float, float, float]:
        # East, north and the topocentric up of the point's foot (on the plane's height),
        # on checked latitude and longitude (private: the application layer's hot path,
        # whose Fix has checked them; finite for any latitude in [-90, 90], since
        # 1 - e^2 sin^2(phi) > 0). east^2 + north^2 + up^2 is the squared straight-line
        # distance between the feet, which MATCH_RANGE_M bounds.
        phi = math.radians(lat_deg)
        dlam = math.radians(lon_deg - self.lon_deg)
        sin_phi = math.sin(phi)
        cos_phi = math.cos(phi)
        n = WGS84_A_M / math.sqrt(1.0 - _E2 * sin_phi * sin_phi)  # prime vertical radius
        r = (n + self._plane_h_m) * cos_phi  # distance from the polar axis
        dx = r * math.cos(dlam) - self._x0_m
        dz = (n * (1.0 - _E2) + self._plane_h_m) * sin_phi - self._z0_m
        east = r * math.sin(dlam)
        north = self._cos_lat0 * dz - self._sin_lat0 * dx
        up = self._cos_lat0 * dx + self._sin_lat0 * dz
        return (east, north, up)

    def to_enu_array(
        self,
        lat_deg: npt.ArrayLike,
        lon_deg: npt.ArrayLike,
        h_m: npt.ArrayLike | None = None,
    ) -> EnuArray:
        """Numpy twin of :meth:`to_enu` (through PROJ); arrays of one shape in and out.

        ``h_m`` ``None`` means the reference height (``up_m`` 0).

        Examples
        --------
        >>> frame = LocalFrame(lat_deg=39.5952649, lon_deg=-105.0914122)
        >>> p = frame.to_enu_array([39.5952649, 39.5962649], [-105.0914122, -105.0904122])
        >>> p.east_m.round(3).tolist(), p.north_m.round(3).tolist()
        ([0.0, 85.895], [0.0, 111.027])
        """
        lat, lon, up = self._coerce_geodetic(lat_deg, lon_deg, h_m)
        e, n, _ = _proj_transform(
            self._transformer, lon, lat, np.full(lat.shape, self._plane_h_m), inverse=False
        )
        return EnuArray(east_m=e, north_m=n, up_m=up)

    def to_enu_fast_array(
        self,
        lat_deg: npt.ArrayLike,
        lon_deg: npt.ArrayLike,
        h_m: npt.ArrayLike | None = None,
    ) -> EnuArray:
        """Numpy twin of :meth:`to_enu_fast` (same formulas, element by element).

        Examples
        --------
        >>> frame = LocalFrame(lat_deg=39.5952649, lon_deg=-105.0914122)
        >>> frame.to_enu_fast_array([39.5962649], [-105.0904122]).east_m.round(3).tolist()
        [85.895]
        """
        lat, lon, up = self._coerce_geodetic(lat_deg, lon_deg, h_m)
        east, north, _ = self._east_north_up_fast_array(lat, lon)
        return EnuArray(east_m=east, north_m=north, up_m=up)

    def _east_north_up_fast_array(
        self, lat: FloatArray, lon: FloatArray
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        # Numpy twin of _east_north_up_fast on coerced, checked arrays.
        phi = np.radians(lat)
        dlam = np.radians(lon - self.lon_deg)
        sin_phi = np.sin(phi)
        cos_phi = np.cos(phi)
        n = WGS84_A_M / np.sqrt(1.0 - _E2 * sin_phi * sin_phi)
        r = (n + self._plane_h_m) * cos_phi
        dx = r * np.cos(dlam) - self._x0_m
        dz = (n * (1.0 - _E2) + self._plane_h_m) * sin_phi - self._z0_m
        east = r * np.sin(dlam)
        north = self._cos_lat0 * dz - self._sin_lat0 * dx
        foot_up = self._cos_lat0 * dx + self._sin_lat0 * dz
        return (east, north, foot_up)

    def from_enu(self, east_m: float, north_m: float, up_m: float = 0.0) -> GeodeticPoint:
        """Local to geodetic, through PROJ: the inverse of :meth:`to_enu`.

        Parameters
        ----------
        east_m, north_m : float
            Horizontal coordinates, metres.
        up_m : float
            Height above the reference height, metres.

        Returns
        -------
        GeodeticPoint
            ``lat_deg``, ``lon_deg`` and ``h_m = ref h_m + up_m``.
        """
        e = check_finite("east_m", east_m)
        n = check_finite("north_m", north_m)
        up = check_finite("up_m", up_m)
        # Find the point at the plane's height whose horizontal components are (e, n):
        # iterate on the topocentric up component u until PROJ's inverse returns that height.
        u = -(e * e + n * n) / (2.0 * _MEAN_RADIUS_M)
        lon = lat = 0.0
        for _ in range(_INVERSE_ITERATIONS):
            lon, lat, h = _proj_transform_scalar(self._transformer, e, n, u, inverse=True)
            u = u + (self._plane_h_m - h)
        return GeodeticPoint(lat_deg=lat, lon_deg=lon, h_m=self.h_m + up)

    def from_enu_array(
        self,
        east_m: npt.ArrayLike,
        north_m: npt.ArrayLike,
        up_m: npt.ArrayLike | None = None,
    ) -> GeodeticArray:
        """Numpy twin of :meth:`from_enu`; arrays of one shape in and out.

        Examples
        --------
        >>> frame = LocalFrame(lat_deg=39.5952649, lon_deg=-105.0914122, h_m=1677.0)
        >>> g = frame.from_enu_array([85.894644725], [111.027352395])
        >>> g.lat_deg.round(7).tolist(), g.lon_deg.round(7).tolist(), g.h_m.tolist()
        ([39.5962649], [-105.0904122], [1677.0])
        """
        e = _coerce("east_m", east_m)
        n = _coerce("north_m", north_m)
        up = np.zeros(e.shape) if up_m is None else _coerce("up_m", up_m)
        if not e.shape == n.shape == up.shape:
            raise InvalidInputError("east_m/north_m/up_m", "one shape", (e.shape, n.shape))
        lat, lon = self._inverse(e, n)
        return GeodeticArray(lat_deg=lat, lon_deg=lon, h_m=self.h_m + up)

    def _coerce_geodetic(
        self, lat_deg: npt.ArrayLike, lon_deg: npt.ArrayLike, h_m: npt.ArrayLike | None
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        lat = _coerce("lat_deg", lat_deg)
        lon = _coerce("lon_deg", lon_deg)
        if np.any(np.abs(lat) > 90.0):
            raise InvalidInputError("lat_deg", "in [-90, 90]", lat_deg)
        if np.any(np.abs(lon) > 180.0):
            raise InvalidInputError("lon_deg", "in [-180, 180]", lon_deg)
        up = np.zeros(lat.shape) if h_m is None else _coerce("h_m", h_m) - self.h_m
        if not lat.shape == lon.shape == up.shape:
            raise InvalidInputError("lat_deg/lon_deg/h_m", "one shape", (lat.shape, lon.shape))
        return lat, lon, up

    def _inverse(self, east: FloatArray, north: FloatArray) -> tuple[FloatArray, FloatArray]:
        # Array twin of the iteration in from_enu.
        u = -(east * east + north * north) / (2.0 * _MEAN_RADIUS_M)
        lon = lat = h = u
        for _ in range(_INVERSE_ITERATIONS):
            lon, lat, h = _proj_transform(self._transformer, east, north, u, inverse=True)
            u = u + (self._plane_h_m - h)
        return lat, lon
