"""GLOSA's values: what :mod:`glosa_core.glosa` takes and returns, and its documented
defaults.

The approach states (:class:`~glosa_core.glosa.ApproachState`, the paper's numbers), the
decision table's reasons (:class:`~glosa_core.glosa.AdviceReason`), the timing policy,
:class:`~glosa_core.glosa.GlosaOptions` (validated at construction),
:class:`~glosa_core.glosa.SpeedBand` and :class:`~glosa_core.glosa.SpeedAdvice`. Private:
import them from :mod:`glosa_core.glosa`, which re-exports every public name; the band and
the advice (the formulas) stay there. ``docs/algorithms.md`` has the table.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass
from typing import Final, NamedTuple, final

from glosa_core._check import check_nonnegative, check_positive, check_range
from glosa_core.errors import InvalidInputError

__all__ = [
    "DEFAULT_ACCEL_MPS2",
    "DEFAULT_DECEL_MPS2",
    "DEFAULT_MIN_ADVISORY_SPEED_MPS",
    "DEFAULT_NEAR_LINE_M",
    "DEFAULT_QUEUED_VEHICLE_SPACING_M",
    "DEFAULT_SATURATION_HEADWAY_S",
    "DEFAULT_STANDSTILL_SPEED_MPS",
    "DEFAULT_STARTUP_LOST_TIME_S",
    "DEFAULT_WARNING_MIN_ON_S",
    "DEFAULT_WARNING_RELEASE_MARGIN_M",
    "ROAD_ARRIVAL_MARGIN_END_S",
    "ROAD_ARRIVAL_MARGIN_START_S",
    "AdviceReason",
    "ApproachState",
    "GlosaOptions",
    "SpeedAdvice",
    "SpeedBand",
    "TimingPolicy",
]

# glosa_core's choices; the paper gives no values. Gentle rates suit an advisory a driver
# follows for comfort and fuel, not an emergency manoeuvre.
DEFAULT_ACCEL_MPS2: Final = 1.0  # comfortable acceleration
DEFAULT_DECEL_MPS2: Final = 1.5  # comfortable deceleration
DEFAULT_MIN_ADVISORY_SPEED_MPS: Final = 5.0  # 18 km/h: slower advice would obstruct traffic
DEFAULT_STANDSTILL_SPEED_MPS: Final = 0.5  # 1.8 km/h: GNSS speed noise of a vehicle at rest
DEFAULT_NEAR_LINE_M: Final = 30.0  # "close to the intersection": about four queued cars
# Display hysteresis of the RLVW warning across fixes (read by glosa_core.app.evaluate;
# docs/application.md, "Hysteresis"). It only ever holds a warning on, never off.
DEFAULT_WARNING_MIN_ON_S: Final = 1.0  # a warning shown stays at least this long
DEFAULT_WARNING_RELEASE_MARGIN_M: Final = 1.0  # about the along-path GNSS error at 1 sigma
# HCM queue discharge: start-up lost time and saturation headway (1,800 veh/h/lane).
DEFAULT_STARTUP_LOST_TIME_S: Final = 2.0
DEFAULT_SATURATION_HEADWAY_S: Final = 2.0
DEFAULT_QUEUED_VEHICLE_SPACING_M: Final = 7.5  # metres of queue per vehicle at rest
# GlosaOptions.road(): arrival margins chosen from the SUMO loop (docs/sumo.md).
ROAD_ARRIVAL_MARGIN_START_S: Final = 1.0
ROAD_ARRIVAL_MARGIN_END_S: Final = 2.0


@enum.unique
class ApproachState(enum.IntEnum):
    """The paper's approaching states, with its numbers."""

    WAITING_FOR_GREEN = 1
    RLVW = 2
    SPEED_ADVISORY = 3
    NO_RECOMMENDATION = 4


@enum.unique
class AdviceReason(enum.Enum):
    """Why a :class:`SpeedAdvice` says what it says (one per row of the decision table)."""

    SIGNAL_NOT_TIMED = "signal-not-timed"
    """Dark, flashing or unknown: no timed phase to advise on."""
    PAST_STOP_LINE = "past-stop-line"
    """``distance_m <= 0``."""
    WAITING_AT_RED = "waiting-at-red"
    """At rest near the line on red."""
    STATIONARY_NEAR_LINE_ON_GREEN = "stationary-near-line-on-green"
    """At rest near the line on green: the driver just goes."""
    TIMING_UNKNOWN = "timing-unknown"
    """No minEndTime, or on yellow no way to know when green starts."""
    TIMING_STALE = "timing-stale"
    """minEndTime (or the given next green start) lies in the past."""
    NO_FEASIBLE_BAND = "no-feasible-band"
    """No speed in ``[min advisory, limit]`` reaches the line in green."""
    BAND_FOR_ALL_SWITCH_TIMES = "band-for-all-switch-times"
    """The band arrives in green for every end time in ``[minEndTime, maxEndTime]``."""
    BAND_FOR_LIKELY_TIME = "band-for-likely-time"
    """No band for every end time: the band for likelyTime (confidence reported)."""
    BAND_FOR_MIN_END_TIME = "band-for-min-end-time"
    """The paper's band: minEndTime taken as the exact end time."""
    BAND_FOR_NEXT_GREEN_TIME = "band-for-next-green-time"
    """The band for the caller's ``next_green_s``, taken as exact."""
    BAND_FOR_FOLLOWING_GREEN = "band-for-following-green"
    """On green, no band reaches the line in this green: the band for the following green
    (``next_green_s``, with ``green_s``), its start taken as exact."""
    BAND_FOR_LATER_GREEN = "band-for-later-green"
    """No band for the next green (on green: this one and the following one): the band for
    a later green the SPaT announces (``later_greens``, from later MovementEvents), the
    first one the vehicle can make, its start taken as exact."""
    BAND_FOR_PREDICTED_GREEN = "band-for-predicted-green"
    """No band for any announced green: the band for a green predicted from the observed
    cycle (``predicted_greens``). A prediction, never certain: a display must say so."""


@enum.unique
class TimingPolicy(enum.Enum):
    """How the end time of the current phase is used for the band."""

    ROBUST = "robust"
    """Every end time in ``[minEndTime, maxEndTime]``, else likelyTime (beyond the paper)."""
    MIN_END_TIME = "min-end-time"
    """minEndTime as the exact end time (the paper)."""


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class GlosaOptions:
    """Tuning of :func:`glosa_advice` and :func:`glosa_band`.

    Attributes
    ----------
    timing : TimingPolicy
        Default :attr:`TimingPolicy.ROBUST`.
    use_acceleration : bool
        True: arrival times include the speed change from the current speed at
        ``accel_mps2`` / ``decel_mps2``. False: constant speed from now (the paper).
    accel_mps2, decel_mps2 : float
        Comfortable acceleration and deceleration, m/s², finite ``> 0``.
    min_advisory_speed_mps : float
        Lowest speed ever advised, m/s, finite ``> 0``.
    standstill_speed_mps : float
        At or below this speed the vehicle counts as at rest for the waiting and
        stationary rows, m/s, finite ``>= 0``.
    near_line_m : float
        "Close to the intersection" for those rows, m, finite ``>= 0``.
    warning_min_on_s : float
        Display hysteresis of the RLVW warning, read by :func:`glosa_core.app.evaluate`
        only (a single-fix function such as :func:`glosa_advice` always returns the exact
        equations): once shown, the warning stays on for at least this long while the
        lane, signal group and colour stay the same, s, in ``[0, 10]``. 0 with
        :meth:`paper`.
    warning_release_margin_m : float
        Likewise: once shown, the warning also stays on while equations (1)-(3) would
        warn at a distance up to this much nearer (red) or farther (green, yellow) than the
        measured one, m, in ``[0, 50]``. 0 with :meth:`paper`. Neither ever turns a
        warning off that the equations give.
    arrival_margin_start_s, arrival_margin_end_s : float
        Arrive at least this long after a green window starts and before it ends, s,
        finite ``>= 0`` (row G16). 0 in the default and the paper's options (the band for
        the exact window); :meth:`road` sets the values chosen from the SUMO loop.
    startup_lost_time_s, saturation_headway_s : float
        Queue discharge (row G17, used only where the queue length is known): the queue of
        ``n`` vehicles ahead has cleared ``startup_lost_time_s + n *
        saturation_headway_s`` after its green starts, s, finite ``>= 0``. Defaults are the
        HCM's: 2.0 s start-up lost time, 2.0 s saturation headway (1,800 veh/h/lane).
    queued_vehicle_spacing_m : float
        Length of queue per vehicle (J2735 sends the queue in metres), m, finite ``> 0``;
        default 7.5 m (a 5 m car and a 2.5 m gap, SUMO's passenger car at rest).

    Examples
    --------
    >>> GlosaOptions.paper().timing
    <TimingPolicy.MIN_END_TIME: 'min-end-time'>
    """

    timing: TimingPolicy = TimingPolicy.ROBUST
    use_acceleration: bool = True
    accel_mps2: float = DEFAULT_ACCEL_MPS2
    decel_mps2: float = DEFAULT_DECEL_MPS2
    min_advisory_speed_mps: float = DEFAULT_MIN_ADVISORY_SPEED_MPS
    standstill_speed_mps: float = DEFAULT_STANDSTILL_SPEED_MPS
    near_line_m: float = DEFAULT_NEAR_LINE_M
    warning_min_on_s: float = DEFAULT_WARNING_MIN_ON_S
    warning_release_margin_m: float = DEFAULT_WARNING_RELEASE_MARGIN_M
    arrival_margin_start_s: float = 0.0
    arrival_margin_end_s: float = 0.0
    startup_lost_time_s: float = DEFAULT_STARTUP_LOST_TIME_S
    saturation_headway_s: float = DEFAULT_SATURATION_HEADWAY_S
    queued_vehicle_spacing_m: float = DEFAULT_QUEUED_VEHICLE_SPACING_M

    def __post_init__(self) -> None:
        if not isinstance(self.timing, TimingPolicy):
            raise InvalidInputError("timing", "a TimingPolicy", self.timing)
        if not isinstance(self.use_acceleration, bool):
            raise InvalidInputError("use_acceleration", "a bool", self.use_acceleration)
        check_positive("accel_mps2", self.accel_mps2)
        check_positive("decel_mps2", self.decel_mps2)
        check_positive("min_advisory_speed_mps", self.min_advisory_speed_mps)
        check_nonnegative("standstill_speed_mps", self.standstill_speed_mps)
        check_nonnegative("near_line_m", self.near_line_m)
        check_range("warning_min_on_s", self.warning_min_on_s, 0.0, 10.0)
        check_range("warning_release_margin_m", self.warning_release_margin_m, 0.0, 50.0)
        check_nonnegative("arrival_margin_start_s", self.arrival_margin_start_s)
        check_nonnegative("arrival_margin_end_s", self.arrival_margin_end_s)
        check_nonnegative("startup_lost_time_s", self.startup_lost_time_s)
        check_nonnegative("saturation_headway_s", self.saturation_headway_s)
        check_positive("queued_vehicle_spacing_m", self.queued_vehicle_spacing_m)

    @classmethod
    def paper(cls) -> GlosaOptions:
        """The paper's behaviour: minEndTime as exact, constant-speed band, and the exact
        warning of equations (1)-(3) on every fix (no display hysteresis).

        >>> o = GlosaOptions.paper()
        >>> o.warning_min_on_s, o.warning_release_margin_m
        (0.0, 0.0)
        """
        return cls(
            timing=TimingPolicy.MIN_END_TIME,
            use_acceleration=False,
            warning_min_on_s=0.0,
            warning_release_margin_m=0.0,
        )

    @classmethod
    def road(cls) -> GlosaOptions:
        """Robust timing with the arrival margins chosen from the SUMO loop
        (``docs/sumo.md``): arrive :data:`ROAD_ARRIVAL_MARGIN_START_S` after green starts
        and :data:`ROAD_ARRIVAL_MARGIN_END_S` before it ends.

        >>> GlosaOptions.road().arrival_margin_end_s > 0.0
        True
        """
        return cls(
            arrival_margin_start_s=ROAD_ARRIVAL_MARGIN_START_S,
            arrival_margin_end_s=ROAD_ARRIVAL_MARGIN_END_S,
        )


_DEFAULT_OPTIONS: Final[GlosaOptions] = GlosaOptions()


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class SpeedBand:
    """Target speeds that reach the stop line inside a green window (both bounds
    inclusive), already clamped to ``[min advisory, limit]``."""

    min_speed_mps: float
    max_speed_mps: float

    def __post_init__(self) -> None:
        _check_band(self.min_speed_mps, self.max_speed_mps)


def _check_band(lo: float, hi: float) -> None:
    """SpeedBand's invariant (``_band`` checks it on the tuple it returns)."""
    if not (0.0 < lo <= hi < math.inf):
        raise InvalidInputError("min_speed_mps, max_speed_mps", "0 < min <= max < inf", (lo, hi))


@final
class SpeedAdvice(NamedTuple):
    """Result of :func:`glosa_advice`. Not-applicable fields are ``None`` (the paper's
    display shows -1 for them).

    Attributes
    ----------
    state : ApproachState
        The approach state.
    reason : AdviceReason
        Which row of the decision table gave it; for a band, which timing it used.
    min_speed_mps, max_speed_mps : float or None
        The advised band, m/s; both ``None`` when there is none.
    time_to_green_s : float or None
        On yellow and red, seconds until green starts: the start of the window the band
        targets, or the earliest start where there is no band; ``None`` on green or
        where it is not known.
    window_start_s, window_end_s : float or None
        The green window the band targets, s from now (``window_end_s`` may be
        ``math.inf``); ``None`` without a band.
    likely_confidence : float or None
        Probability (0..1) that likelyTime is right, for a band from likelyTime.
    rlvw_warning : bool
        The paper's warning (:func:`~glosa_core.rlvw.rlvw_warning`) at the current
        speed, whatever the colour; only on red does it make the state RLVW.
    advised_speed_mps : float or None
        The one speed to follow (row G18): the band's fastest speed, the earliest arrival
        after the window start plus the margin and the queue; ``None`` without a band.

    Invariant (every advice :func:`glosa_advice` and :func:`~glosa_core.app.evaluate`
    return; a result record like ``Evaluation``, built by the library and not validated
    again at construction, ``docs/conventions.md``): the band, the window and the
    advised speed are all ``None`` or all set, with ``0 < min <= advised <= max < inf``;
    the state is ``SPEED_ADVISORY`` exactly when there is a band, unless it is ``RLVW``.
    """

    state: ApproachState
    reason: AdviceReason
    min_speed_mps: float | None
    max_speed_mps: float | None
    time_to_green_s: float | None
    window_start_s: float | None = None
    window_end_s: float | None = None
    likely_confidence: float | None = None
    rlvw_warning: bool = False
    advised_speed_mps: float | None = None

    @property
    def has_band(self) -> bool:
        """True when a band is advised."""
        return self.min_speed_mps is not None

    @property
    def is_prediction(self) -> bool:
        """True when the band targets a green predicted from the observed cycle, not one
        the SPaT announces (:attr:`AdviceReason.BAND_FOR_PREDICTED_GREEN`)."""
        return self.reason is AdviceReason.BAND_FOR_PREDICTED_GREEN


def _check_options(options: object) -> GlosaOptions:
    if not isinstance(options, GlosaOptions):
        raise InvalidInputError("options", "a GlosaOptions", options)
    return options
