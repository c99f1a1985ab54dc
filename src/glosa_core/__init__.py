"""glosa_core: reference Red Light Violation Warning and Green Light Optimized Speed Advisory.

Pure, strictly typed functions that turn SAE J2735 MAP and SPaT data plus a vehicle's
position and speed into lane, distance, signal timing, a red-light warning and a speed
band. Units are in the names (``_m``, ``_mps``, ``_s``, ``_deg``, ``_ds``, ``_cm``); the
conventions are written once in ``docs/conventions.md``.
"""

import importlib.machinery as _machinery

from glosa_core import timemark as _timemark_module
from glosa_core.app import (
    AppConfig,
    AppState,
    Evaluation,
    Fix,
    PreparedMap,
    Reason,
    ReceivedSpat,
    evaluate,
    prepare_map,
)
from glosa_core.batch import (
    ApproachArrays,
    ApproachOne,
    GroupSignal,
    approach_array,
    approach_geodetic_array,
    approach_one,
)
from glosa_core.bsm import BasicSafetyMessage, BsmCoreData, fix_from_bsm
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
from glosa_core.glosa import (
    AdviceReason,
    ApproachState,
    GlosaOptions,
    SpeedAdvice,
    SpeedBand,
    SpeedBandArrays,
    TimingPolicy,
    glosa_advice,
    glosa_band,
    glosa_band_array,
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
    match_on_lane,
    signal_group_for,
)
from glosa_core.profile import (
    ProfileReason,
    ProfileSegment,
    SpeedProfile,
    profile_for_advice,
    profile_speed_at_distance,
    profile_speed_at_time,
    speed_profile,
)
from glosa_core.readers import (
    DecodedMessage,
    MessageForm,
    read_bsm,
    read_map,
    read_map_csv,
    read_message,
    read_spat,
)
from glosa_core.rlvw import (
    RlvwAssessment,
    RlvwZone,
    rlvw_assessment,
    rlvw_warning,
    rlvw_warning_array,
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
from glosa_core.vectors import (
    CheckReport,
    VectorCase,
    VectorFile,
    build_vector_files,
    check_results,
    run_reference,
)

__version__ = "0.1.0"

#: ``True`` when the mypyc-compiled core modules are in use (a wheel built with
#: ``GLOSA_CORE_COMPILE=1``), ``False`` for the pure-Python build; see docs/performance.md.
COMPILED: bool = (_timemark_module.__file__ or "").endswith(tuple(_machinery.EXTENSION_SUFFIXES))

if COMPILED:  # compiled value classes pickle through their constructors (_pickle)
    import sys as _sys

    from glosa_core._pickle import register_compiled_reducers as _register

    _register(
        name
        for name, module in list(_sys.modules.items())
        if name.startswith("glosa_core.")
        and (getattr(module, "__file__", None) or "").endswith(tuple(_machinery.EXTENSION_SUFFIXES))
    )

__all__ = [
    "COMPILED",
    "DEFAULT_EDITION",
    "DEFAULT_PAST_TOLERANCE_S",
    "AdviceReason",
    "AppConfig",
    "AppState",
    "ApproachArrays",
    "ApproachOne",
    "ApproachState",
    "BasicSafetyMessage",
    "BsmCoreData",
    "CheckReport",
    "ClosestNodeMatch",
    "ClosestNodeMatchArray",
    "CompiledIntersection",
    "DecodeError",
    "DecodedMessage",
    "EnuArray",
    "EnuPoint",
    "Evaluation",
    "Fix",
    "GeodeticArray",
    "GeodeticPoint",
    "GlosaError",
    "GlosaOptions",
    "GroupSignal",
    "HorizontalPlane",
    "InvalidInputError",
    "J2735Edition",
    "LaneFilter",
    "LaneMatch",
    "LaneMatchArray",
    "LanePlacement",
    "LocalFrame",
    "MatchStatus",
    "MessageForm",
    "MovementPhaseState",
    "PlacementStatus",
    "PreparedMap",
    "ProfileReason",
    "ProfileSegment",
    "Reason",
    "ReceivedSpat",
    "RlvwAssessment",
    "RlvwZone",
    "SignalColor",
    "SignalGroupSelection",
    "SignalGroupStatus",
    "SpeedAdvice",
    "SpeedBand",
    "SpeedBandArrays",
    "SpeedProfile",
    "TimingPolicy",
    "VectorCase",
    "VectorFile",
    "__version__",
    "approach_array",
    "approach_geodetic_array",
    "approach_one",
    "build_vector_files",
    "check_results",
    "compile_intersection",
    "encode_time_mark",
    "evaluate",
    "fix_from_bsm",
    "frame_for",
    "glosa_advice",
    "glosa_band",
    "glosa_band_array",
    "lane_placement",
    "match_lane",
    "match_lane_array",
    "match_lane_closest_node",
    "match_lane_closest_node_array",
    "match_on_lane",
    "message_time_unix",
    "node_offsets_to_enu",
    "prepare_map",
    "profile_for_advice",
    "profile_speed_at_distance",
    "profile_speed_at_time",
    "read_bsm",
    "read_map",
    "read_map_csv",
    "read_message",
    "read_spat",
    "rlvw_assessment",
    "rlvw_warning",
    "rlvw_warning_array",
    "run_reference",
    "seconds_of_hour",
    "seconds_since",
    "seconds_since_array",
    "seconds_until",
    "seconds_until_array",
    "signal_color",
    "signal_group_for",
    "speed_profile",
    "time_interval_confidence_probability",
    "time_mark_seconds",
    "time_mark_seconds_array",
    "time_mark_unknown",
]
