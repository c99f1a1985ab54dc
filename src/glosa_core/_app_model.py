"""The application layer's values: what :mod:`glosa_core.app` takes, returns and carries.

The public value classes (:class:`~glosa_core.app.Fix`, :class:`~glosa_core.app.PreparedMap`,
:class:`~glosa_core.app.ReceivedSpat`, :class:`~glosa_core.app.AppConfig` and its documented
defaults, :class:`~glosa_core.app.AppState`, :class:`~glosa_core.app.Evaluation`,
:class:`~glosa_core.app.Reason`), each validated at construction, and ``_Work``, the mutable
copy of the state inside one :func:`~glosa_core.app.evaluate` call (the struct a firmware
port updates in place). Private: import them from :mod:`glosa_core.app`, which re-exports
every public name. ``docs/application.md``: "Reasons", "Inputs", "Hysteresis" (the
parameters) and "Trust across phases" (the state it keeps).
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field
from typing import Final, NamedTuple, final

from glosa_core._check import check_finite, check_nonnegative, check_range, check_unix_time
from glosa_core.edition import DEFAULT_EDITION, J2735Edition
from glosa_core.errors import InvalidInputError
from glosa_core.follow import DEFAULT_FOLLOW_TOLERANCE_MPS, DEFAULT_NOT_FOLLOWING_AFTER_S
from glosa_core.geometry import CompiledIntersection
from glosa_core.glosa import ApproachState, GlosaOptions, SpeedAdvice
from glosa_core.greens import NO_CYCLE, CycleMemory
from glosa_core.lanematch import (
    DEFAULT_HEADING_TOLERANCE_DEG,
    DEFAULT_WIDTH_FACTOR,
    signal_group_for,
)
from glosa_core.mapdata import (
    AllowedManeuvers,
    IntersectionGeometry,
    IntersectionReferenceId,
    Lane,
)
from glosa_core.signal import MovementPhaseState, SignalColor
from glosa_core.spat import IntersectionState, Spat
from glosa_core.timemark import (
    DEFAULT_PAST_TOLERANCE_S,
    DSECOND_LEAP_LAST,
    DSECOND_UNAVAILABLE,
    message_time_unix,
)
from glosa_core.timing import DEFAULT_MONOTONIC_SLACK_S, TimingMemory

DEFAULT_MAX_SPAT_AGE_S: Final = 1.0  # ten missed messages at the usual 10 Hz
DEFAULT_MAX_MAP_AGE_S: Final = 30.0  # thirty missed messages at the usual 1 Hz
DEFAULT_MAX_CLOCK_SKEW_S: Final = 1.0  # a message this far "from the future" is accepted
DEFAULT_SPEED_LIMIT_MPS: Final = 13.89  # 50 km/h, where the MAP sends no vehicleMaxSpeed
DEFAULT_LANE_SWITCH_FIXES: Final = 5
DEFAULT_LANE_ACQUIRE_FIXES: Final = 3
DEFAULT_LANE_SWITCH_MARGIN_M: Final = 0.5
DEFAULT_LANE_DROP_FIXES: Final = 5
DEFAULT_LANE_HOLD_WIDTH_FACTOR: Final = 2.0  # a held lane is kept within a full lane width
DEFAULT_LANE_COAST_FIXES: Final = 4  # every miss before the 5th (the drop) is coasted
DEFAULT_LANE_COAST_MAX_S: Final = 1.0  # below a driver's reaction time (ITE: 1.0 s)
DEFAULT_BAND_WIDEN_RATE_MPS_PER_S: Final = 1.0


@enum.unique
class Reason(enum.Enum):
    """Why an :class:`Evaluation` says what it says. ``OK``: lane, timing and algorithms
    all ran on trusted data (the approach state and the advice reason say the rest)."""

    OK = "ok"
    NO_MAP = "no-map"
    MAP_STALE = "map-stale"
    NO_LANE = "no-lane"
    LANE_ACQUIRING = "lane-acquiring"  # a lane matches, not yet for enough fixes in a row
    AMBIGUOUS_LANE = "ambiguous-lane"
    NO_SIGNAL_GROUP = "no-signal-group"  # the matched lane has no connection with one
    SPAT_NOT_RECEIVED_YET = "spat-not-received-yet"  # none held yet, or received after the fix
    NO_SPAT_FOR_INTERSECTION = "no-spat-for-intersection"  # SPaTs held, none names it
    SPAT_TIME_INVALID = "spat-time-invalid"  # timeStamp 61000..65534 (reserved)
    SPAT_CONFLICT = "spat-conflict"  # held SPaTs of the intersection contradict each other
    SPAT_STALE = "spat-stale"
    SPAT_FROM_FUTURE = "spat-from-future"  # message time beyond the allowed clock skew
    SPAT_OUT_OF_ORDER = "spat-out-of-order"  # older than one already used
    SIGNAL_GROUP_ABSENT = "signal-group-absent"
    NO_TIMING = "no-timing"
    END_TIME_UNKNOWN = "end-time-unknown"
    END_TIME_INDEFINITE = "end-time-indefinite"
    END_TIME_PASSED = "end-time-passed"
    MIN_END_MOVED_EARLIER = "min-end-moved-earlier"
    MAX_END_MOVED_LATER = "max-end-moved-later"
    PHASE_CHANGED_BEFORE_MIN_END = "phase-changed-before-min-end"
    UNTRUSTED_AFTER_CONTRADICTION = "untrusted-after-contradiction"  # see "Trust across phases"
    MAX_BEFORE_MIN = "max-end-before-min-end"
    LIKELY_OUTSIDE_RANGE = "likely-outside-min-max"
    YELLOW_MIN_MAX_DIFFER = "yellow-min-max-differ"
    SIGNAL_NOT_NORMAL = "signal-not-normal"
    TIMING_OVERRIDDEN = "timing-overridden"
    MAP_INVALID = "map-invalid"
    SPAT_INVALID = "spat-invalid"
    NOT_TIMED = "not-timed"
    INVALID_TIME_MARK = "invalid-time-mark"


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class Fix:
    """One vehicle fix: UNIX time (UTC, s), WGS-84 position, speed and heading.

    ``heading_deg`` is the course over ground, clockwise from true north in ``[0, 360)``;
    ``None`` where unknown (the heading gate is then skipped). ``elevation_m`` is above the
    WGS-84 ellipsoid, ``None`` if unknown.
    """

    time_unix_s: float
    lat_deg: float
    lon_deg: float
    speed_mps: float
    heading_deg: float | None = None
    elevation_m: float | None = None

    def __post_init__(self) -> None:
        # Each value is stored as the Python float the check returns (numpy scalars are
        # converted here, at the boundary; a float is the same object, so nothing is set).
        _store(self, "time_unix_s", check_unix_time("time_unix_s", self.time_unix_s))
        _store(self, "lat_deg", check_range("lat_deg", self.lat_deg, -90.0, 90.0))
        _store(self, "lon_deg", check_range("lon_deg", self.lon_deg, -180.0, 180.0))
        _store(self, "speed_mps", check_nonnegative("speed_mps", self.speed_mps))
        if self.heading_deg is not None:
            heading = check_range("heading_deg", self.heading_deg, 0.0, 360.0, hi_open=True)
            _store(self, "heading_deg", heading)
        if self.elevation_m is not None:
            _store(self, "elevation_m", check_finite("elevation_m", self.elevation_m))


def _store(obj: object, name: str, value: float) -> None:
    # Replace a frozen field by its checked float where it is another object (an int or
    # a numpy scalar); a Python float passes the checks unchanged.
    if getattr(obj, name) is not value:
        object.__setattr__(obj, name, value)


@final
@dataclass(frozen=True, slots=True, eq=False)
class PreparedMap:
    """One MAP intersection compiled for matching, with when it was received.

    Build with :func:`prepare_map` once per received MAP (compilation costs milliseconds;
    a match then costs microseconds). Equality is identity: it is a cache entry.
    """

    geometry: IntersectionGeometry
    compiled: CompiledIntersection
    receive_unix_s: float
    # Per-lane constants looked up on every fix, computed once here (keyed by lane id, the
    # first lane of an id as IntersectionGeometry.lane finds it).
    _lanes: dict[int, Lane] = field(init=False, repr=False)
    _default_groups: dict[int, int | None] = field(init=False, repr=False)
    _key: tuple[int | None, int] = field(init=False, repr=False)
    # The reach box (lat_lo, lat_hi, lon_lo, lon_hi) in degrees, from
    # CompiledIntersection.reach_box_deg: a fix outside it matches no lane of this MAP, so
    # evaluate skips the MAP without projecting the fix. Empty when the MAP has no
    # segment; the whole globe where no box is computed.
    _box: tuple[float, float, float, float] = field(init=False, repr=False)
    # geometry.vehicle_max_speed_mps(), looked up once here rather than on every fix.
    _vehicle_max_speed_mps: float | None = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if not isinstance(self.geometry, IntersectionGeometry):
            raise InvalidInputError("geometry", "an IntersectionGeometry", self.geometry)
        if not isinstance(self.compiled, CompiledIntersection):
            raise InvalidInputError("compiled", "a CompiledIntersection", self.compiled)
        _store(self, "receive_unix_s", check_unix_time("receive_unix_s", self.receive_unix_s))
        lanes: dict[int, Lane] = {}
        for lane in self.geometry.lanes:
            lanes.setdefault(lane.lane_id, lane)
        groups = {i: signal_group_for(lane, None).signal_group for i, lane in lanes.items()}
        object.__setattr__(self, "_lanes", lanes)
        object.__setattr__(self, "_default_groups", groups)
        object.__setattr__(self, "_key", (self.geometry.id.region, self.geometry.id.id))
        box = self.compiled.reach_box_deg
        object.__setattr__(self, "_box", (-90.0, 90.0, -180.0, 180.0) if box is None else box)
        object.__setattr__(self, "_vehicle_max_speed_mps", self.geometry.vehicle_max_speed_mps())

    @property
    def key(self) -> tuple[int | None, int]:
        """(region, id) of the intersection."""
        return self._key

    def _lane(self, lane_id: int) -> Lane | None:
        # IntersectionGeometry.lane, by dictionary.
        return self._lanes.get(lane_id)

    def _signal_group(self, lane: Lane, maneuver: AllowedManeuvers | None) -> int | None:
        # signal_group_for(lane, maneuver).signal_group; precomputed for maneuver None.
        if maneuver is None and self._lanes.get(lane.lane_id) is lane:
            return self._default_groups[lane.lane_id]
        return signal_group_for(lane, maneuver).signal_group


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class ReceivedSpat:
    """A SPaT message and when the OBU received it (UNIX s, the OBU's clock).

    ``receive_unix_s`` must lie in the years 1970 to 2999 (``[0, 32503680000)``, the range
    message times are resolved in): a receive time outside it is a broken clock or a
    corrupt log (an ODE ``odeReceivedAt`` of 0001-01-01, say), refused here with
    :class:`InvalidInputError` rather than carried into every later fix.
    """

    spat: Spat
    receive_unix_s: float
    # The IntersectionStates by intersection id, in message order, each with its message
    # time (_message_time: fixed by the message and its receive time, so computed once
    # here rather than on every fix it is held for; for _find_spat and _held_conflict).
    _by_id: dict[int, tuple[tuple[IntersectionState, float], ...]] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if not isinstance(self.spat, Spat):
            raise InvalidInputError("spat", "a Spat", self.spat)
        _store(self, "receive_unix_s", check_unix_time("receive_unix_s", self.receive_unix_s))
        by_id: dict[int, list[tuple[IntersectionState, float]]] = {}
        for ist in self.spat.intersections:
            by_id.setdefault(ist.id.id, []).append((ist, _message_time(ist, self)))
        object.__setattr__(self, "_by_id", {k: tuple(v) for k, v in by_id.items()})


def _message_time(ist: IntersectionState, received: ReceivedSpat) -> float:
    """The message time the application layer orders states by: from moy and timeStamp
    (the IntersectionState's moy, else the SPaT's), else the receive time; ``math.inf``
    for a reserved timeStamp (61000..65534), so that such a state is the newest whatever
    the order it is held in, and is refused (``spat-time-invalid``)."""
    ms = ist.timestamp_ms
    if ms is not None and DSECOND_LEAP_LAST < ms < DSECOND_UNAVAILABLE:
        return math.inf
    msg = message_time_unix(
        moy=ist.moy if ist.moy is not None else received.spat.moy,
        timestamp_ms=ms,
        receive_unix_s=received.receive_unix_s,
    )
    return received.receive_unix_s if msg is None else msg


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class AppConfig:
    """Parameters of :func:`evaluate`; every default is documented in ``docs/application.md``.

    Attributes
    ----------
    edition : J2735Edition
        TimeMark semantics of the SPaTs (default :data:`~glosa_core.edition.DEFAULT_EDITION`).
    max_spat_age_s, max_map_age_s : float
        Oldest message used, s (1 s and 30 s).
    max_clock_skew_s : float
        A SPaT whose message time is up to this far after the fix is accepted (1 s).
    past_tolerance_s : float
        TimeMark past tolerance, :func:`~glosa_core.timemark.seconds_until`.
    monotonic_slack_s : float
        Allowed backwards jitter of minEndTime between messages (0.1 s).
    maneuver : AllowedManeuvers or None
        The intended maneuver, where the lane's connections carry several signal groups;
        ``None`` (default) takes the straight connections' group
        (:func:`~glosa_core.lanematch.signal_group_for`).
    speed_limit_mps : float or None
        Overrides the MAP's vehicleMaxSpeed; ``None`` uses the MAP, else
        ``default_speed_limit_mps``.
    yellow_s : float or None
        Yellow duration for equation (1); ``None`` learns it from yellows seen on the
        movement (0 until one is seen, as the paper allows).
    lane_acquire_fixes, lane_switch_fixes, lane_switch_margin_m, lane_drop_fixes,
    lane_hold_width_factor
        Lane hysteresis, see the :mod:`glosa_core.app` docstring.
    lane_coast_fixes : int
        Misses of the held lane in a row that are coasted (dead-reckoned), in
        ``0..1000`` (4; 0 never coasts). See the :mod:`glosa_core.app` docstring.
    lane_coast_max_s : float
        Longest coast, s since the last fix that matched the held lane, in ``[0, 10]``
        (1 s).
    band_widen_rate_mps_per_s
        Band hysteresis, see the :mod:`glosa_core.app` docstring.
    glosa : GlosaOptions
        Passed to :func:`~glosa_core.glosa.glosa_advice`.
    heading_tolerance_deg, width_factor : float
        The lane matcher's heading and width gates
        (:func:`~glosa_core.lanematch.match_lane`).
    use_queue_length : bool
        Queue-aware arrival (GLOSA row G17): the queueLength the SPaT's
        ConnectionManeuverAssist reports for the matched lane's connections delays the
        arrival window (default True; without queue data nothing changes). False ignores
        it. See ``docs/application.md``, "Queue".
    follow_check : bool
        Drivers who do not follow (row G19, :mod:`glosa_core.follow`): once the vehicle
        has stayed below the band shown, the band is planned for the speed it drives
        (default True). See ``docs/application.md``, "Drivers who do not follow".
    follow_tolerance_mps, not_following_after_s : float
        The follow check's ``tolerance_mps`` (1.0 m/s, in ``[0, 10]``) and ``after_s``
        (3.0 s, in ``[0, 60]``), :func:`~glosa_core.follow.follow_update`.
    """

    edition: J2735Edition = DEFAULT_EDITION
    max_spat_age_s: float = DEFAULT_MAX_SPAT_AGE_S
    max_map_age_s: float = DEFAULT_MAX_MAP_AGE_S
    max_clock_skew_s: float = DEFAULT_MAX_CLOCK_SKEW_S
    past_tolerance_s: float = DEFAULT_PAST_TOLERANCE_S
    monotonic_slack_s: float = DEFAULT_MONOTONIC_SLACK_S
    maneuver: AllowedManeuvers | None = None
    speed_limit_mps: float | None = None
    default_speed_limit_mps: float = DEFAULT_SPEED_LIMIT_MPS
    yellow_s: float | None = None
    lane_acquire_fixes: int = DEFAULT_LANE_ACQUIRE_FIXES
    lane_switch_fixes: int = DEFAULT_LANE_SWITCH_FIXES
    lane_switch_margin_m: float = DEFAULT_LANE_SWITCH_MARGIN_M
    lane_drop_fixes: int = DEFAULT_LANE_DROP_FIXES
    lane_hold_width_factor: float = DEFAULT_LANE_HOLD_WIDTH_FACTOR
    lane_coast_fixes: int = DEFAULT_LANE_COAST_FIXES
    lane_coast_max_s: float = DEFAULT_LANE_COAST_MAX_S
    band_widen_rate_mps_per_s: float = DEFAULT_BAND_WIDEN_RATE_MPS_PER_S
    glosa: GlosaOptions = field(default_factory=GlosaOptions)
    heading_tolerance_deg: float = DEFAULT_HEADING_TOLERANCE_DEG
    width_factor: float = DEFAULT_WIDTH_FACTOR
    use_queue_length: bool = True
    follow_check: bool = True
    follow_tolerance_mps: float = DEFAULT_FOLLOW_TOLERANCE_MPS
    not_following_after_s: float = DEFAULT_NOT_FOLLOWING_AFTER_S

    def __post_init__(self) -> None:
        if not isinstance(self.edition, J2735Edition):
            raise InvalidInputError("edition", "a J2735Edition", self.edition)
        check_range("max_spat_age_s", self.max_spat_age_s, 0.0, 3600.0)
        check_range("max_map_age_s", self.max_map_age_s, 0.0, 86400.0)
        check_range("max_clock_skew_s", self.max_clock_skew_s, 0.0, 30.0)
        check_range("past_tolerance_s", self.past_tolerance_s, 0.0, 1800.0)
        check_range("monotonic_slack_s", self.monotonic_slack_s, 0.0, 60.0)
        if self.speed_limit_mps is not None:
            check_range("speed_limit_mps", self.speed_limit_mps, 0.1, 100.0)
        check_range("default_speed_limit_mps", self.default_speed_limit_mps, 0.1, 100.0)
        if self.yellow_s is not None:
            check_range("yellow_s", self.yellow_s, 0.0, 60.0)
        for name in ("lane_acquire_fixes", "lane_switch_fixes", "lane_drop_fixes"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or not 1 <= value <= 1000:
                raise InvalidInputError(name, "an integer in 1..1000", value)
        check_range("lane_switch_margin_m", self.lane_switch_margin_m, 0.0, 10.0)
        check_range("lane_hold_width_factor", self.lane_hold_width_factor, 1.0, 10.0)
        coast = self.lane_coast_fixes
        if isinstance(coast, bool) or not isinstance(coast, int) or not 0 <= coast <= 1000:
            raise InvalidInputError("lane_coast_fixes", "an integer in 0..1000", coast)
        check_range("lane_coast_max_s", self.lane_coast_max_s, 0.0, 10.0)
        check_nonnegative("band_widen_rate_mps_per_s", self.band_widen_rate_mps_per_s)
        check_range("heading_tolerance_deg", self.heading_tolerance_deg, 0.0, 180.0)
        check_range("width_factor", self.width_factor, 0.01, 100.0)
        if not isinstance(self.glosa, GlosaOptions):
            raise InvalidInputError("glosa", "a GlosaOptions", self.glosa)
        for name in ("use_queue_length", "follow_check"):
            if not isinstance(getattr(self, name), bool):
                raise InvalidInputError(name, "a bool", getattr(self, name))
        check_range("follow_tolerance_mps", self.follow_tolerance_mps, 0.0, 10.0)
        check_range("not_following_after_s", self.not_following_after_s, 0.0, 60.0)


@final
class AppState(NamedTuple):
    """What :func:`evaluate` carries from one fix to the next (start with ``AppState()``).

    One approach at a time: the held intersection and lane, the lane-switch candidate,
    the last trusted timing of the held movement (for the monotonic checks), the time
    until which the movement is untrusted after a contradiction (``docs/application.md``,
    "Trust across phases"), the newest SPaT message time used (these four belong to the
    intersection's SPaT stream, ``spat_intersection``, and survive a lane change or drop),
    the learned yellow
    duration, the learned cycle (:mod:`glosa_core.greens`), the last advised band, the last
    along-path distance on the held lane (for coasting), the shown warning's episode
    (for its hold) and whether the driver follows the band (:mod:`glosa_core.follow`).
    """

    intersection: tuple[int | None, int] | None = None
    map_revision: int | None = None
    lane_id: int | None = None
    candidate_lane: tuple[tuple[int | None, int], int] | None = None
    candidate_count: int = 0
    miss_count: int = 0
    signal_group: int | None = None
    timing_memory: TimingMemory | None = None
    untrusted_until_unix_s: float | None = None
    last_spat_message_unix_s: float | None = None
    spat_intersection: tuple[int | None, int] | None = None
    yellow_s: float | None = None
    yellow_seen_state: bool = False
    last_fix_unix_s: float | None = None
    band: tuple[float, float] | None = None
    band_cause: tuple[object, ...] | None = None
    # Coasting: the along-path distance on the held lane (m), the speed (m/s) and the time
    # (UNIX s) of the last fix located on it (matched or coasted); the last fix matched.
    last_distance_m: float | None = None
    last_distance_speed_mps: float | None = None
    last_distance_unix_s: float | None = None
    last_matched_unix_s: float | None = None
    # The shown warning: when it came on, the last fix that showed it, and on what
    # (intersection, lane, signal group, colour).
    warning_on_unix_s: float | None = None
    warning_shown_unix_s: float | None = None
    warning_cause: tuple[object, ...] | None = None
    # The movement's learned cycle (glosa_core.greens), for predicted greens.
    cycle: CycleMemory = NO_CYCLE
    # Whether the driver follows the band (glosa_core.follow, row G19): the fields of its
    # FollowMemory (since when below the band shown, the previous fix's speed, and the
    # speed planned for once the driver is taken not to follow).
    follow_below_since_unix_s: float | None = None
    follow_last_speed_mps: float | None = None
    follow_cap_mps: float | None = None


@final
class Evaluation(NamedTuple):
    """Everything the paper's Figure 3 (RLVW) and Figure 5 (GLOSA) displays show, and why.

    Not-applicable fields are ``None`` (the displays print -1). ``distance_m`` is the
    along-path distance to the stop line (node 0 of the lane); ``straight_distance_m`` is
    the paper's straight line to it.

    ``coasting`` is True on a fix that missed the held lane and was dead-reckoned on it
    (:mod:`glosa_core.app` docstring, "Coasting"): ``distance_m`` is then the predicted
    along-path distance, ``straight_distance_m`` and ``lateral_offset_m`` are ``None``, and
    the rest comes from the SPaT as on any fix. ``warning`` is what the display shows (with its
    hold); ``advice.rlvw_warning`` is equations (1)-(3) of this fix alone.
    """

    time_unix_s: float
    reason: Reason
    speed_mps: float
    intersection: IntersectionReferenceId | None = None
    lane_id: int | None = None
    signal_group: int | None = None
    phase_state: MovementPhaseState | None = None
    color: SignalColor | None = None
    remaining_s: float | None = None
    remaining_max_s: float | None = None
    distance_m: float | None = None
    straight_distance_m: float | None = None
    lateral_offset_m: float | None = None
    warning: bool = False
    approach_state: ApproachState = ApproachState.NO_RECOMMENDATION
    min_speed_mps: float | None = None
    max_speed_mps: float | None = None
    time_to_green_s: float | None = None
    advice: SpeedAdvice | None = None
    spat_age_s: float | None = None
    map_age_s: float | None = None
    coasting: bool = False
    advised_speed_mps: float | None = None


class _Work:
    """The mutable working copy of AppState inside one :func:`evaluate` call (private;
    a firmware port updates its struct in place the same way)."""

    __slots__ = (
        "band",
        "band_cause",
        "candidate_count",
        "candidate_lane",
        "coasting",
        "cycle",
        "follow_below_since_unix_s",
        "follow_cap_mps",
        "follow_last_speed_mps",
        "intersection",
        "lane_id",
        "last_distance_m",
        "last_distance_speed_mps",
        "last_distance_unix_s",
        "last_fix_unix_s",
        "last_matched_unix_s",
        "last_spat_message_unix_s",
        "map_revision",
        "miss_count",
        "signal_group",
        "spat_intersection",
        "timing_memory",
        "untrusted_until_unix_s",
        "warning_cause",
        "warning_on_unix_s",
        "warning_shown_unix_s",
        "yellow_s",
        "yellow_seen_state",
    )

    def __init__(self, s: AppState) -> None:
        self.intersection = s.intersection
        self.map_revision = s.map_revision
        self.lane_id = s.lane_id
        self.candidate_lane = s.candidate_lane
        self.candidate_count = s.candidate_count
        self.miss_count = s.miss_count
        self.signal_group = s.signal_group
        self.timing_memory = s.timing_memory
        self.untrusted_until_unix_s = s.untrusted_until_unix_s
        self.last_spat_message_unix_s = s.last_spat_message_unix_s
        self.spat_intersection = s.spat_intersection
        self.yellow_s = s.yellow_s
        self.yellow_seen_state = s.yellow_seen_state
        self.band = s.band
        self.band_cause = s.band_cause
        self.cycle = s.cycle
        self.last_fix_unix_s = s.last_fix_unix_s
        self.last_distance_m = s.last_distance_m
        self.last_distance_speed_mps = s.last_distance_speed_mps
        self.last_distance_unix_s = s.last_distance_unix_s
        self.last_matched_unix_s = s.last_matched_unix_s
        self.warning_on_unix_s = s.warning_on_unix_s
        self.warning_shown_unix_s = s.warning_shown_unix_s
        self.warning_cause = s.warning_cause
        self.follow_below_since_unix_s = s.follow_below_since_unix_s
        self.follow_last_speed_mps = s.follow_last_speed_mps
        self.follow_cap_mps = s.follow_cap_mps
        self.coasting = False  # this fix only: set by _coast

    def reset_approach(
        self,
        key: tuple[int | None, int] | None,
        lane_id: int | None,
        map_revision: int | None = None,
    ) -> None:
        """A new lane (or none): forget everything tied to the previous approach.

        The SPaT trust memory (signal group, timing memory, distrust, newest message time)
        is about the intersection's SPaT stream, not the lane: it is kept when the lane is
        dropped or changes, and cleared only when a lane of another intersection is held."""
        if key is not None and key != self.spat_intersection:
            self.spat_intersection = key
            self.signal_group = None
            self.timing_memory = None
            self.untrusted_until_unix_s = None
            self.last_spat_message_unix_s = None
        self.intersection = key
        self.map_revision = map_revision
        self.lane_id = lane_id
        self.candidate_lane = None
        self.candidate_count = 0
        self.miss_count = 0
        self.yellow_s = None
        self.yellow_seen_state = False
        self.band = None
        self.band_cause = None
        self.cycle = NO_CYCLE
        self.last_distance_m = None
        self.last_distance_speed_mps = None
        self.last_distance_unix_s = None
        self.last_matched_unix_s = None
        self.warning_on_unix_s = None
        self.warning_shown_unix_s = None
        self.warning_cause = None
        self.follow_below_since_unix_s = None
        self.follow_last_speed_mps = None
        self.follow_cap_mps = None

    def freeze(self, now: float) -> AppState:
        return AppState(
            intersection=self.intersection,
            map_revision=self.map_revision,
            lane_id=self.lane_id,
            candidate_lane=self.candidate_lane,
            candidate_count=self.candidate_count,
            miss_count=self.miss_count,
            signal_group=self.signal_group,
            timing_memory=self.timing_memory,
            untrusted_until_unix_s=self.untrusted_until_unix_s,
            last_spat_message_unix_s=self.last_spat_message_unix_s,
            spat_intersection=self.spat_intersection,
            yellow_s=self.yellow_s,
            yellow_seen_state=self.yellow_seen_state,
            last_fix_unix_s=now,
            band=self.band,
            band_cause=self.band_cause,
            cycle=self.cycle,
            last_distance_m=self.last_distance_m,
            last_distance_speed_mps=self.last_distance_speed_mps,
            last_distance_unix_s=self.last_distance_unix_s,
            last_matched_unix_s=self.last_matched_unix_s,
            warning_on_unix_s=self.warning_on_unix_s,
            warning_shown_unix_s=self.warning_shown_unix_s,
            warning_cause=self.warning_cause,
            follow_below_since_unix_s=self.follow_below_since_unix_s,
            follow_last_speed_mps=self.follow_last_speed_mps,
            follow_cap_mps=self.follow_cap_mps,
        )
