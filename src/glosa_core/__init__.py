"""glosa_core: reference Red Light Violation Warning and Green Light Optimized Speed Advisory.

Pure, strictly typed functions that turn SAE J2735 MAP and SPaT data plus a vehicle's
position and speed into lane, distance, signal timing, a red-light warning and a speed
band. Units are in the names (``_m``, ``_mps``, ``_s``, ``_deg``, ``_ds``, ``_cm``); the
conventions are written once in ``docs/conventions.md``.
"""

from glosa_core.edition import DEFAULT_EDITION, J2735Edition
from glosa_core.errors import DecodeError, GlosaError, InvalidInputError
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
from glosa_core.readers import (
    DecodedMessage,
    MessageForm,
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

__version__ = "0.1.0"

__all__ = [
    "DEFAULT_EDITION",
    "DEFAULT_PAST_TOLERANCE_S",
    "AdviceReason",
    "ApproachState",
    "DecodeError",
    "DecodedMessage",
    "GlosaError",
    "GlosaOptions",
    "InvalidInputError",
    "J2735Edition",
    "MessageForm",
    "MovementPhaseState",
    "RlvwAssessment",
    "RlvwZone",
    "SignalColor",
    "SpeedAdvice",
    "SpeedBand",
    "SpeedBandArrays",
    "TimingPolicy",
    "__version__",
    "encode_time_mark",
    "glosa_advice",
    "glosa_band",
    "glosa_band_array",
    "message_time_unix",
    "read_map",
    "read_map_csv",
    "read_message",
    "read_spat",
    "rlvw_assessment",
    "rlvw_warning",
    "rlvw_warning_array",
    "seconds_of_hour",
    "seconds_since",
    "seconds_since_array",
    "seconds_until",
    "seconds_until_array",
    "signal_color",
    "time_interval_confidence_probability",
    "time_mark_seconds",
    "time_mark_seconds_array",
    "time_mark_unknown",
]
