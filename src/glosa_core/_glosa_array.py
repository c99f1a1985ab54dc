"""numpy twin of :func:`glosa_core.glosa.glosa_band` (private; public through
:mod:`glosa_core.glosa`): the same operations in the same order, element by element."""

from __future__ import annotations

from dataclasses import dataclass
from typing import final

import numpy as np
import numpy.typing as npt

from glosa_core._glosa_model import _DEFAULT_OPTIONS, GlosaOptions, _check_options
from glosa_core._kinematics import check_array
from glosa_core.errors import InvalidInputError

__all__ = ["SpeedBandArrays", "glosa_band_array"]

_FloatArray = npt.NDArray[np.float64]


@final
@dataclass(frozen=True, slots=True, kw_only=True, eq=False)
class SpeedBandArrays:
    """Result of :func:`glosa_band_array`: NaN in both arrays where there is no band."""

    min_speed_mps: _FloatArray
    max_speed_mps: _FloatArray

    def __post_init__(self) -> None:
        if self.min_speed_mps.shape != self.max_speed_mps.shape:
            raise InvalidInputError(
                "max_speed_mps", "the shape of min_speed_mps", self.max_speed_mps.shape
            )


def _arrival_time_array(
    d: _FloatArray, v0: _FloatArray, u: _FloatArray, a: float, b: float
) -> _FloatArray:
    # Twin of _kinematics.arrival_time_s, the same operations in the same order.
    change_up = (u * u - v0 * v0) / (2.0 * a)
    line_up = 2.0 * d / (v0 + np.sqrt(v0 * v0 + 2.0 * a * d))
    cruise_up = (u - v0) / a + (d - change_up) / u
    change_dn = (v0 * v0 - u * u) / (2.0 * b)
    line_dn = 2.0 * d / (v0 + np.sqrt(v0 * v0 - 2.0 * b * d))
    cruise_dn = np.where(u == 0.0, np.inf, (v0 - u) / b + (d - change_dn) / u)
    up = np.where(change_up >= d, line_up, cruise_up)
    dn = np.where(change_dn >= d, line_dn, cruise_dn)
    return np.asarray(np.where(u >= v0, up, dn), dtype=np.float64)


def _target_speed_array(
    d: _FloatArray, v0: _FloatArray, t: _FloatArray, a: float, b: float
) -> _FloatArray:
    # Twin of _kinematics.target_speed_for_arrival_mps.
    p_up = v0 + a * t
    c_up = v0 * v0 + 2.0 * a * d
    u_up = c_up / (p_up + np.sqrt(np.maximum(p_up * p_up - c_up, 0.0)))
    p_dn = v0 - b * t
    c_dn = v0 * v0 - 2.0 * b * d
    root_dn = np.sqrt(np.maximum(p_dn * p_dn - c_dn, 0.0))
    u_dn = np.where(p_dn >= 0.0, p_dn + root_dn, c_dn / (p_dn - root_dn))
    return np.asarray(np.where(v0 * t <= d, u_up, u_dn), dtype=np.float64)


def glosa_band_array(
    distance_m: npt.ArrayLike,
    speed_mps: npt.ArrayLike,
    window_start_s: npt.ArrayLike,
    window_end_s: npt.ArrayLike,
    *,
    speed_limit_mps: npt.ArrayLike,
    options: GlosaOptions = _DEFAULT_OPTIONS,
) -> SpeedBandArrays:
    """Array twin of :func:`glosa_band`; the five arrays broadcast, ``options`` is shared.

    Returns
    -------
    SpeedBandArrays
        Float arrays of the broadcast shape; NaN in both where :func:`glosa_band` gives
        ``None``.

    Raises
    ------
    InvalidInputError
        Naming the first bad flat index, for the ranges of :func:`glosa_band`.

    Examples
    --------
    >>> r = glosa_band_array([200.0, 200.0], 10.0, [10.0, 50.0], [40.0, 60.0],
    ...                      speed_limit_mps=25.0, options=GlosaOptions.paper())
    >>> r.min_speed_mps, r.max_speed_mps
    (array([ 5., nan]), array([20., nan]))
    """
    opt = _check_options(options)
    d = np.asarray(distance_m, dtype=np.float64)
    check_array("distance_m", d, np.isfinite(d) & (d > 0.0), "a finite number > 0")
    v0 = np.asarray(speed_mps, dtype=np.float64)
    check_array("speed_mps", v0, np.isfinite(v0) & (v0 >= 0.0), "a finite number >= 0")
    t_a = np.asarray(window_start_s, dtype=np.float64)
    check_array("window_start_s", t_a, t_a >= 0.0, "a number >= 0 or inf")
    t_b = np.asarray(window_end_s, dtype=np.float64)
    check_array("window_end_s", t_b, t_b >= 0.0, "a number >= 0 or inf")
    v_lim = np.asarray(speed_limit_mps, dtype=np.float64)
    check_array("speed_limit_mps", v_lim, np.isfinite(v_lim) & (v_lim > 0.0), "a finite number > 0")
    d, v0, t_a, t_b, v_lim = np.broadcast_arrays(d, v0, t_a, t_b, v_lim)
    v_min = np.full_like(d, opt.min_advisory_speed_mps)
    invalid = (t_b < t_a) | (t_b == 0.0) | (t_a == np.inf) | (v_lim < v_min)
    with np.errstate(all="ignore"):  # lanes masked out below may overflow or be NaN
        if not opt.use_acceleration:
            hi = np.where(t_a == 0.0, v_lim, np.minimum(d / t_a, v_lim))
            lo = np.where(t_b == np.inf, v_min, np.maximum(d / t_b, v_min))
        else:
            a = opt.accel_mps2
            b = opt.decel_mps2
            t_fast = _arrival_time_array(d, v0, v_lim, a, b)
            t_slow = _arrival_time_array(d, v0, v_min, a, b)
            hi = np.where(
                t_fast >= t_a,
                v_lim,
                np.where(t_slow < t_a, np.nan, _target_speed_array(d, v0, t_a, a, b)),
            )
            lo = np.where(
                t_slow <= t_b,
                v_min,
                np.where(t_fast > t_b, np.nan, _target_speed_array(d, v0, t_b, a, b)),
            )
            hi = np.minimum(hi, v_lim)
            lo = np.maximum(lo, v_min)
        none = invalid | np.isnan(hi) | np.isnan(lo) | (lo > hi)
    lo = np.where(none, np.nan, lo).astype(np.float64)
    hi = np.where(none, np.nan, hi).astype(np.float64)
    return SpeedBandArrays(min_speed_mps=lo, max_speed_mps=hi)
