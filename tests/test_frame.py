"""LocalFrame against independent oracles (pymap3d, geographiclib), round trips, types."""

from __future__ import annotations

import math

import numpy as np
import pymap3d
import pytest
from geographiclib.geodesic import Geodesic
from hypothesis import given, settings
from hypothesis import strategies as st

from glosa_core.errors import InvalidInputError
from glosa_core.frame import (
    ACCURACY_RADIUS_M,
    ENU_ORACLE_ATOL_M,
    FAST_VS_PROJ_ATOL_M,
    ROUND_TRIP_ATOL_M,
    EnuArray,
    HorizontalPlane,
    LocalFrame,
)

REF_12110 = (39.5952649, -105.0914122, 1677.0)

references = st.tuples(st.floats(-85.0, 85.0), st.floats(-180.0, 180.0), st.floats(-400.0, 5000.0))
polar = st.tuples(st.floats(0.0, 360.0, exclude_max=True), st.floats(0.0, ACCURACY_RADIUS_M))
heights = st.floats(-100.0, 100.0)


def _point(lat0: float, lon0: float, azimuth_deg: float, distance_m: float) -> tuple[float, float]:
    r = Geodesic.WGS84.Direct(lat0, lon0, azimuth_deg, distance_m)
    lon2 = (float(r["lon2"]) + 180.0) % 360.0 - 180.0
    return float(r["lat2"]), lon2


@settings(max_examples=150, deadline=None)
@given(references, polar, heights)
def test_to_enu_matches_pymap3d_within_bound(
    ref: tuple[float, float, float], pol: tuple[float, float], dh: float
) -> None:
    """Within 1 km, east/north equal pymap3d's ENU of the point's foot on the plane's
    height (0 for ELLIPSOID, ref height for REFERENCE_ELEVATION) within 1 mm; up = h - h0."""
    lat0, lon0, h0 = ref
    lat, lon = _point(lat0, lon0, *pol)
    for plane, foot_h in (
        (HorizontalPlane.ELLIPSOID, 0.0),
        (HorizontalPlane.REFERENCE_ELEVATION, h0),
    ):
        frame = LocalFrame(lat_deg=lat0, lon_deg=lon0, h_m=h0, plane=plane)
        p = frame.to_enu(lat, lon, h_m=h0 + dh)
        e, n, _ = pymap3d.geodetic2enu(lat, lon, foot_h, lat0, lon0, foot_h)
        assert abs(p.east_m - float(e)) <= ENU_ORACLE_ATOL_M
        assert abs(p.north_m - float(n)) <= ENU_ORACLE_ATOL_M
        assert p.up_m == pytest.approx(dh, abs=1e-9)


@settings(max_examples=150, deadline=None)
@given(references, polar)
def test_tangent_plane_matches_geodesic_polar_coordinates(
    ref: tuple[float, float, float], pol: tuple[float, float]
) -> None:
    """A point at geodesic distance s and azimuth a from the reference lies at
    (s sin a, s cos a) in the ellipsoid tangent plane within 1 mm (within 1 km)."""
    lat0, lon0, h0 = ref
    az, s = pol
    lat, lon = _point(lat0, lon0, az, s)
    p = LocalFrame(lat_deg=lat0, lon_deg=lon0, h_m=h0).to_enu(lat, lon)
    err = math.hypot(
        p.east_m - s * math.sin(math.radians(az)), p.north_m - s * math.cos(math.radians(az))
    )
    assert err <= ENU_ORACLE_ATOL_M


@settings(max_examples=150, deadline=None)
@given(references, polar, heights, st.sampled_from(HorizontalPlane))
def test_round_trip_geodetic_enu_geodetic_under_1_mm(
    ref: tuple[float, float, float], pol: tuple[float, float], dh: float, plane: HorizontalPlane
) -> None:
    """lat/lon -> ENU -> lat/lon returns to within 1 mm (geodesic distance)."""
    lat0, lon0, h0 = ref
    lat, lon = _point(lat0, lon0, *pol)
    frame = LocalFrame(lat_deg=lat0, lon_deg=lon0, h_m=h0, plane=plane)
    p = frame.to_enu(lat, lon, h_m=h0 + dh)
    q = frame.from_enu(p.east_m, p.north_m, p.up_m)
    s12 = float(Geodesic.WGS84.Inverse(lat, lon, q.lat_deg, q.lon_deg)["s12"])
    assert s12 <= ROUND_TRIP_ATOL_M
    assert q.h_m == pytest.approx(h0 + dh, abs=1e-6)


@settings(max_examples=200, deadline=None)
@given(
    references,
    st.tuples(st.floats(0.0, 360.0, exclude_max=True), st.floats(0.0, 10_000.0)),
    st.sampled_from(HorizontalPlane),
)
def test_fast_path_agrees_with_proj_within_bound(
    ref: tuple[float, float, float], pol: tuple[float, float], plane: HorizontalPlane
) -> None:
    """The closed-form path equals PROJ within FAST_VS_PROJ_ATOL_M (within 10 km), scalar
    and array."""
    lat0, lon0, h0 = ref
    lat, lon = _point(lat0, lon0, *pol)
    frame = LocalFrame(lat_deg=lat0, lon_deg=lon0, h_m=h0, plane=plane)
    a = frame.to_enu(lat, lon)
    b = frame.to_enu_fast(lat, lon)
    c = frame.to_enu_fast_array(np.array([lat]), np.array([lon]))
    assert abs(a.east_m - b.east_m) <= FAST_VS_PROJ_ATOL_M
    assert abs(a.north_m - b.north_m) <= FAST_VS_PROJ_ATOL_M
    assert float(c.east_m[0]) == b.east_m
    assert float(c.north_m[0]) == b.north_m


def test_scalar_in_gives_float_out_and_arrays_in_give_arrays_out() -> None:
    frame = LocalFrame(lat_deg=REF_12110[0], lon_deg=REF_12110[1], h_m=REF_12110[2])
    for p in (frame.to_enu(39.596, -105.09, 1680.0), frame.to_enu_fast(39.596, -105.09, 1680.0)):
        assert type(p.east_m) is float
        assert type(p.north_m) is float
        assert type(p.up_m) is float
    q = frame.from_enu(10.0, 20.0, 1.0)
    assert type(q.lat_deg) is float
    assert type(q.lon_deg) is float
    assert type(q.h_m) is float
    lat = np.array([39.596, 39.595, 39.5952649])
    lon = np.array([-105.09, -105.092, -105.0914122])
    for arr in (frame.to_enu_array(lat, lon), frame.to_enu_fast_array(lat, lon)):
        assert isinstance(arr, EnuArray)
        assert arr.east_m.shape == (3,)
        assert arr.east_m.dtype == np.float64
        assert arr.up_m.tolist() == [0.0, 0.0, 0.0]
    back = frame.from_enu_array(
        frame.to_enu_array(lat, lon).east_m, frame.to_enu_array(lat, lon).north_m
    )
    np.testing.assert_allclose(back.lat_deg, lat, atol=1e-10)
    np.testing.assert_allclose(back.lon_deg, lon, atol=1e-10)


def test_array_twin_equals_scalar() -> None:
    frame = LocalFrame(lat_deg=REF_12110[0], lon_deg=REF_12110[1], h_m=REF_12110[2])
    rng = np.random.default_rng(12110)
    lat = REF_12110[0] + rng.uniform(-0.005, 0.005, 50)
    lon = REF_12110[1] + rng.uniform(-0.005, 0.005, 50)
    arr = frame.to_enu_array(lat, lon)
    for i in range(50):
        p = frame.to_enu(float(lat[i]), float(lon[i]))
        assert p.east_m == pytest.approx(float(arr.east_m[i]), abs=1e-9)
        assert p.north_m == pytest.approx(float(arr.north_m[i]), abs=1e-9)


def test_reference_elevation_plane_scales_by_r_plus_h_over_r() -> None:
    """The documented effect of the option: (R + h) / R, about 12.7 cm at 480 m for 1677 m."""
    lat0, lon0, h0 = REF_12110
    lat, lon = _point(lat0, lon0, 90.0, 480.0)
    a = LocalFrame(lat_deg=lat0, lon_deg=lon0, h_m=h0).to_enu(lat, lon)
    b = LocalFrame(
        lat_deg=lat0, lon_deg=lon0, h_m=h0, plane=HorizontalPlane.REFERENCE_ELEVATION
    ).to_enu(lat, lon)
    assert b.east_m - a.east_m == pytest.approx(0.127, abs=0.002)


@pytest.mark.parametrize(
    ("lat", "lon"), [(90.5, 0.0), (-91.0, 0.0), (0.0, 180.5), (math.nan, 0.0), (0.0, math.inf)]
)
def test_out_of_range_coordinates_raise(lat: float, lon: float) -> None:
    frame = LocalFrame(lat_deg=REF_12110[0], lon_deg=REF_12110[1])
    with pytest.raises(InvalidInputError):
        frame.to_enu(lat, lon)
    with pytest.raises(InvalidInputError):
        frame.to_enu_fast(lat, lon)
    with pytest.raises(InvalidInputError):
        frame.to_enu_array([lat], [lon])


def test_bad_reference_raises() -> None:
    with pytest.raises(InvalidInputError):
        LocalFrame(lat_deg=91.0, lon_deg=0.0)
    with pytest.raises(InvalidInputError):
        LocalFrame(lat_deg=0.0, lon_deg=0.0, h_m=math.nan)
