"""The tolerance of every quantity in the conformance vectors, written once (pure).

Each bound is absolute. It is far below the resolution of the J2735 quantity it guards
(0.1 s, 1 ms, 1 cm, 1e-7 degree, 0.02 m/s) and far above what double-precision rounding
in any summation order can produce, so a port in IEEE double passes and a real mistake
does not. ``docs/porting.md`` tabulates them with the reasoning; the vector files write the
bound of each output field into every case (:data:`FIELD_TOLERANCES`).
"""

from __future__ import annotations

from typing import Final

from glosa_core.frame import FAST_VS_PROJ_ATOL_M

__all__ = [
    "ANGLE_ATOL_DEG",
    "ENU_ATOL_M",
    "EVALUATE_SPEED_ATOL_MPS",
    "EVALUATE_TIME_ATOL_S",
    "FIELD_TOLERANCES",
    "LATLON_ATOL_DEG",
    "LENGTH_ATOL_M",
    "OFFSET_ATOL_M",
    "PROBABILITY_ATOL",
    "SPEED_ATOL_MPS",
    "TIME_ATOL_S",
    "UNIX_TIME_ATOL_S",
    "tolerance_for",
]

TIME_ATOL_S: Final = 1e-6  # decoded TimeMarks and the times the algorithms return
UNIX_TIME_ATOL_S: Final = 1e-4  # UNIX seconds (~1.7e9) resolve 2.4e-7 s in float64
OFFSET_ATOL_M: Final = 1e-9  # integer cm summed, then / 100: exact up to rounding
ENU_ATOL_M: Final = FAST_VS_PROJ_ATOL_M  # a closed-form port against PROJ (1 micrometre)
LATLON_ATOL_DEG: Final = 1e-9  # about 0.1 mm, 1/100 of the J2735 unit
LENGTH_ATOL_M: Final = 1e-6  # distances along and across lanes, stopping distances
ANGLE_ATOL_DEG: Final = 1e-6
SPEED_ATOL_MPS: Final = 1e-9  # band roots without cancellation: ~1e-14 m/s in double
PROBABILITY_ATOL: Final = 1e-9
# evaluate (scenario vectors): times are differences of UNIX seconds (float64 resolves
# 2.4e-7 s at 1.7e9 s; a few subtractions in another order stay below 1e-5 s); the band
# divides distances (through the local frame, 1e-6 m) by times from those: 1e-4 m/s, 1/200
# of the 0.02 m/s J2735 speed unit.
EVALUATE_TIME_ATOL_S: Final = 1e-5
EVALUATE_SPEED_ATOL_MPS: Final = 1e-4

FIELD_TOLERANCES: Final[dict[str, float]] = {
    "time_s": TIME_ATOL_S,
    "until_s": TIME_ATOL_S,
    "since_s": TIME_ATOL_S,
    "unix_s": UNIX_TIME_ATOL_S,
    "xy_m": OFFSET_ATOL_M,
    "width_m": OFFSET_ATOL_M,
    "elevation_m": OFFSET_ATOL_M,
    "east_m": ENU_ATOL_M,
    "north_m": ENU_ATOL_M,
    "up_m": ENU_ATOL_M,
    "lat_deg": LATLON_ATOL_DEG,
    "lon_deg": LATLON_ATOL_DEG,
    "h_m": ENU_ATOL_M,
    "distance_to_stop_m": LENGTH_ATOL_M,
    "straight_to_stop_m": LENGTH_ATOL_M,
    "lateral_offset_m": LENGTH_ATOL_M,
    "heading_error_deg": ANGLE_ATOL_DEG,
    "node_distance_m": LENGTH_ATOL_M,
    "stopping_distance_m": LENGTH_ATOL_M,
    "time_to_line_s": TIME_ATOL_S,
    "min_speed_mps": SPEED_ATOL_MPS,
    "max_speed_mps": SPEED_ATOL_MPS,
    "time_to_green_s": TIME_ATOL_S,
    "window_start_s": TIME_ATOL_S,
    "window_end_s": TIME_ATOL_S,
    "likely_confidence": PROBABILITY_ATOL,
}
"""Per output field; fields not listed (booleans, enums, ids, marks) are exact."""

_FUNCTION_FIELD_TOLERANCES: Final[dict[tuple[str, str], float]] = {
    # A placed lane's positions go through the local frame (node-LatLon anchors, computed
    # lanes' rotation): the frame's bound, not the integer-cm bound of node offsets.
    ("lane_placement", "xy_m"): ENU_ATOL_M,
    ("evaluate", "remaining_s"): EVALUATE_TIME_ATOL_S,
    ("evaluate", "time_to_green_s"): EVALUATE_TIME_ATOL_S,
    ("evaluate", "distance_m"): LENGTH_ATOL_M,
    ("evaluate", "min_speed_mps"): EVALUATE_SPEED_ATOL_MPS,
    ("evaluate", "max_speed_mps"): EVALUATE_SPEED_ATOL_MPS,
}


def tolerance_for(function: str, field: str) -> float:
    """The tolerance of output ``field`` of ``function`` (0 for exact fields).

    >>> tolerance_for("node_offsets_to_enu", "xy_m"), tolerance_for("lane_placement", "xy_m")
    (1e-09, 1e-06)
    >>> tolerance_for("rlvw_warning", "warning")
    0.0
    """
    return _FUNCTION_FIELD_TOLERANCES.get((function, field), FIELD_TOLERANCES.get(field, 0.0))
