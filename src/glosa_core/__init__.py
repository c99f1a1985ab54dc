"""glosa_core: reference Red Light Violation Warning and Green Light Optimized Speed Advisory.

Pure, strictly typed functions that turn SAE J2735 MAP and SPaT data plus a vehicle's
position and speed into lane, distance, signal timing, a red-light warning and a speed
band. Units are in the names (``_m``, ``_mps``, ``_s``, ``_deg``, ``_ds``, ``_cm``); the
conventions are written once in ``docs/conventions.md``.
"""

from glosa_core.edition import DEFAULT_EDITION, J2735Edition
from glosa_core.errors import DecodeError, GlosaError, InvalidInputError
from glosa_core.frame import (
    EnuArray,
    EnuPoint,
    GeodeticArray,
    GeodeticPoint,
    HorizontalPlane,
    LocalFrame,
)
from glosa_core.geometry import (
    CompiledIntersection,
    LaneFilter,
    LanePlacement,
    PlacementStatus,
    compile_intersection,
    frame_for,
    lane_placement,
    node_offsets_to_enu,
)
from glosa_core.lanematch import (
    ClosestNodeMatch,
    ClosestNodeMatchArray,
    LaneMatch,
    LaneMatchArray,
    MatchStatus,
    SignalGroupSelection,
    SignalGroupStatus,
    match_lane,
    match_lane_array,
    match_lane_closest_node,
    match_lane_closest_node_array,
    signal_group_for,
)
from glosa_core.signal import (
    MovementPhaseState,
    SignalColor,
    signal_color,
    time_interval_confidence_probability,
)
from glosa_core.timemark import (
    DEFAULT_PAST_TOLERANCE_S,
    encode_time_mark,
    message_time_unix,
    seconds_of_hour,
    seconds_since,
    seconds_since_array,
    seconds_until,
    seconds_until_array,
    time_mark_seconds,
    time_mark_seconds_array,
    time_mark_unknown,
)

__version__ = "0.1.0"

__all__ = [
    "DEFAULT_EDITION",
    "DEFAULT_PAST_TOLERANCE_S",
    "ClosestNodeMatch",
    "ClosestNodeMatchArray",
    "CompiledIntersection",
    "DecodeError",
    "EnuArray",
    "EnuPoint",
    "GeodeticArray",
    "GeodeticPoint",
    "GlosaError",
    "HorizontalPlane",
    "InvalidInputError",
    "J2735Edition",
    "LaneFilter",
    "LaneMatch",
    "LaneMatchArray",
    "LanePlacement",
    "LocalFrame",
    "MatchStatus",
    "MovementPhaseState",
    "PlacementStatus",
    "SignalColor",
    "SignalGroupSelection",
    "SignalGroupStatus",
    "__version__",
    "compile_intersection",
    "encode_time_mark",
    "frame_for",
    "lane_placement",
    "match_lane",
    "match_lane_array",
    "match_lane_closest_node",
    "match_lane_closest_node_array",
    "message_time_unix",
    "node_offsets_to_enu",
    "seconds_of_hour",
    "seconds_since",
    "seconds_since_array",
    "seconds_until",
    "seconds_until_array",
    "signal_color",
    "signal_group_for",
    "time_interval_confidence_probability",
    "time_mark_seconds",
    "time_mark_seconds_array",
    "time_mark_unknown",
]
