"""The on-board application layer: one call per GPS fix.

:func:`evaluate` takes one vehicle :class:`Fix`, the MAPs and SPaTs the OBU holds, the
previous :class:`AppState` and an :class:`AppConfig`, and returns an :class:`Evaluation`
(every field of the paper's Figure 3 and Figure 5 displays, plus a reason code and the
message ages) and the next state. It is a pure function: no clock (time comes in with the
fix and the receive times), no hidden state (the state is an immutable value passed in and
returned, a struct in a firmware port), no I/O.

Trust. A warning or an advice is only ever produced from data the layer trusts: any
stale, unknown, indefinite or inconsistent timing, a flashing or failed signal, a MAP or
SPaT marked invalid, or a signal group the SPaT does not carry gives
``ApproachState.NO_RECOMMENDATION``, ``warning=False`` and the reason, never a guess.

Hysteresis (documented parameters in :class:`AppConfig`):

* Lane: a lane is first held once it has been the best match for ``lane_acquire_fixes``
  consecutive fixes (``lane-acquiring`` until then). A held lane keeps matching within
  ``lane_hold_width_factor`` times the usual width gate (the heading gate unchanged);
  another lane replaces it only after being the best match for ``lane_switch_fixes``
  consecutive fixes while the vehicle lies outside the held lane's half width plus
  ``lane_switch_margin_m``. A held lane is dropped after ``lane_drop_fixes`` consecutive
  fixes on which even the widened gate fails (``no-lane`` on those fixes).
* Band: the advised band never contains a speed outside the band computed for this fix
  (so smoothing never makes advice unsafe); within it, each bound may move outwards by at
  most ``band_widen_rate_mps_per_s`` times the time since the previous fix. Narrowing is
  immediate. Any cause (new lane, new phase, new end times, a first fix) resets it.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Final, final

from glosa_core._check import check_finite, check_nonnegative, check_range, check_unix_time
from glosa_core.edition import DEFAULT_EDITION, J2735Edition
from glosa_core.errors import InvalidInputError
from glosa_core.frame import MATCH_RANGE_M
from glosa_core.geometry import CompiledIntersection, LaneFilter, compile_intersection
from glosa_core.glosa import ApproachState, GlosaOptions, SpeedAdvice, _advice
from glosa_core.greens import NO_CYCLE, CycleMemory, _advice_greens, _learn_cycle
from glosa_core.lanematch import (
    DEFAULT_AMBIGUITY_MARGIN_M,
    DEFAULT_HEADING_TOLERANCE_DEG,
    DEFAULT_WIDTH_FACTOR,
    MatchStatus,
    _FixMatch,
    _match_lane_core,
    _match_on_lane_core,
    signal_group_for,
)
from glosa_core.mapdata import (
    AllowedManeuvers,
    IntersectionGeometry,
    IntersectionReferenceId,
    Lane,
    MapData,
)
from glosa_core.signal import (
    MovementPhaseState,
    SignalColor,
    time_interval_confidence_probability,
)
from glosa_core.spat import IntersectionState, Spat
from glosa_core.timemark import (
    DEFAULT_PAST_TOLERANCE_S,
    DSECOND_LEAP_LAST,
    DSECOND_UNAVAILABLE,
    message_time_unix,
)
from glosa_core.timing import (
    DEFAULT_MONOTONIC_SLACK_S,
    TimingIssue,
    TimingMemory,
    _consistency_issue,
    _movement_timing_core,
    _Timing,
)

__all__ = [
    "AppConfig",
    "AppState",
    "Evaluation",
    "Fix",
    "PreparedMap",
    "Reason",
    "ReceivedSpat",
    "evaluate",
    "prepare_map",
]

DEFAULT_MAX_SPAT_AGE_S: Final = 1.0  # ten missed messages at the usual 10 Hz
DEFAULT_MAX_MAP_AGE_S: Final = 30.0  # thirty missed messages at the usual 1 Hz
DEFAULT_MAX_CLOCK_SKEW_S: Final = 1.0  # a message this far "from the future" is accepted
DEFAULT_SPEED_LIMIT_MPS: Final = 13.89  # 50 km/h, where the MAP sends no vehicleMaxSpeed
DEFAULT_LANE_SWITCH_FIXES: Final = 5
DEFAULT_LANE_ACQUIRE_FIXES: Final = 3
DEFAULT_LANE_SWITCH_MARGIN_M: Final = 0.5
DEFAULT_LANE_DROP_FIXES: Final = 5
DEFAULT_LANE_HOLD_WIDTH_FACTOR: Final = 2.0  # a held lane is kept within a full lane width
DEFAULT_BAND_WIDEN_RATE_MPS_PER_S: Final = 1.0
_MATCH_RANGE_SQ_M2: Final = MATCH_RANGE_M * MATCH_RANGE_M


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


_FROM_ISSUE: Final[dict[TimingIssue, Reason]] = {
    issue: Reason(issue.value) for issue in TimingIssue if issue is not TimingIssue.NONE
}
# The issues that say two messages of the movement cannot both be true: each starts a
# period of distrust ("Trust across phases" in docs/application.md).
_CONTRADICTIONS: Final = frozenset(
    {
        TimingIssue.MIN_END_MOVED_EARLIER,
        TimingIssue.MAX_END_MOVED_LATER,
        TimingIssue.PHASE_CHANGED_BEFORE_MIN_END,
    }
)
# An older held message is compared with the newest only where its own timing was sound
# (its end may have passed since).
_COMPARABLE: Final = frozenset({TimingIssue.NONE, TimingIssue.END_TIME_PASSED})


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

    @property
    def key(self) -> tuple[int | None, int]:
        """(region, id) of the intersection."""
        return (self.geometry.id.region, self.geometry.id.id)

    def _lane(self, lane_id: int) -> Lane | None:
        # IntersectionGeometry.lane, by dictionary.
        return self._lanes.get(lane_id)

    def _signal_group(self, lane: Lane, maneuver: AllowedManeuvers | None) -> int | None:
        # signal_group_for(lane, maneuver).signal_group; precomputed for maneuver None.
        if maneuver is None and self._lanes.get(lane.lane_id) is lane:
            return self._default_groups[lane.lane_id]
        return signal_group_for(lane, maneuver).signal_group


def prepare_map(message: MapData, *, receive_unix_s: float) -> tuple[PreparedMap, ...]:
    """Compile every intersection of a MAP message (explicit cache for :func:`evaluate`).

    ``receive_unix_s`` is when the OBU received it, UNIX s on the OBU's clock, in the
    years 1970 to 2999 (``[0, 32503680000)``); outside that, :class:`InvalidInputError`.
    """
    if not isinstance(message, MapData):
        raise InvalidInputError("message", "a MapData", message)
    receive = check_unix_time("receive_unix_s", receive_unix_s)
    return tuple(
        PreparedMap(geometry=g, compiled=compile_intersection(g), receive_unix_s=receive)
        for g in message.intersections
    )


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

    def __post_init__(self) -> None:
        if not isinstance(self.spat, Spat):
            raise InvalidInputError("spat", "a Spat", self.spat)
        _store(self, "receive_unix_s", check_unix_time("receive_unix_s", self.receive_unix_s))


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
        Lane hysteresis, see the module docstring.
    band_widen_rate_mps_per_s
        Band hysteresis, see the module docstring.
    glosa : GlosaOptions
        Passed to :func:`~glosa_core.glosa.glosa_advice`.
    heading_tolerance_deg, width_factor : float
        The lane matcher's heading and width gates
        (:func:`~glosa_core.lanematch.match_lane`).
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
    band_widen_rate_mps_per_s: float = DEFAULT_BAND_WIDEN_RATE_MPS_PER_S
    glosa: GlosaOptions = field(default_factory=GlosaOptions)
    heading_tolerance_deg: float = DEFAULT_HEADING_TOLERANCE_DEG
    width_factor: float = DEFAULT_WIDTH_FACTOR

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
        check_nonnegative("band_widen_rate_mps_per_s", self.band_widen_rate_mps_per_s)
        check_range("heading_tolerance_deg", self.heading_tolerance_deg, 0.0, 180.0)
        check_range("width_factor", self.width_factor, 0.01, 100.0)
        if not isinstance(self.glosa, GlosaOptions):
            raise InvalidInputError("glosa", "a GlosaOptions", self.glosa)


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class AppState:
    """What :func:`evaluate` carries from one fix to the next (start with ``AppState()``).

    One approach at a time: the held intersection and lane, the lane-switch candidate,
    the last trusted timing of the held movement (for the monotonic checks), the time
    until which the movement is untrusted after a contradiction (``docs/application.md``,
    "Trust across phases"), the newest SPaT message time used, the learned yellow
    duration, the learned cycle (:mod:`glosa_core.greens`) and the last advised band.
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
    yellow_s: float | None = None
    yellow_seen_state: bool = False
    last_fix_unix_s: float | None = None
    band: tuple[float, float] | None = None
    band_cause: tuple[object, ...] | None = None
    cycle: CycleMemory = NO_CYCLE


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class Evaluation:
    """Everything the paper's Figure 3 (RLVW) and Figure 5 (GLOSA) displays show, and why.

    Not-applicable fields are ``None`` (the displays print -1). ``distance_m`` is the
    along-path distance to the stop line (node 0 of the lane); ``straight_distance_m`` is
    the paper's straight line to it.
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
    advised_speed_mps: float | None = None


# ---------------------------------------------------------------------------------------
# evaluate
# ---------------------------------------------------------------------------------------


class _Work:
    """The mutable working copy of AppState inside one :func:`evaluate` call (private;
    a firmware port updates its struct in place the same way)."""

    __slots__ = (
        "band",
        "band_cause",
        "candidate_count",
        "candidate_lane",
        "cycle",
        "intersection",
        "lane_id",
        "last_fix_unix_s",
        "last_spat_message_unix_s",
        "map_revision",
        "miss_count",
        "signal_group",
        "timing_memory",
        "untrusted_until_unix_s",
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
        self.yellow_s = s.yellow_s
        self.yellow_seen_state = s.yellow_seen_state
        self.band = s.band
        self.band_cause = s.band_cause
        self.last_fix_unix_s = s.last_fix_unix_s
        self.cycle = s.cycle

    def reset_approach(
        self,
        key: tuple[int | None, int] | None,
        lane_id: int | None,
        map_revision: int | None = None,
    ) -> None:
        """A new lane (or none): forget everything tied to the previous approach."""
        if key != self.intersection:
            self.last_spat_message_unix_s = None
        self.intersection = key
        self.map_revision = map_revision
        self.lane_id = lane_id
        self.candidate_lane = None
        self.candidate_count = 0
        self.miss_count = 0
        self.signal_group = None
        self.timing_memory = None
        self.untrusted_until_unix_s = None
        self.yellow_s = None
        self.yellow_seen_state = False
        self.band = None
        self.band_cause = None
        self.cycle = NO_CYCLE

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
            yellow_s=self.yellow_s,
            yellow_seen_state=self.yellow_seen_state,
            last_fix_unix_s=now,
            band=self.band,
            band_cause=self.band_cause,
            cycle=self.cycle,
        )


def _lateral(m: _FixMatch) -> float:
    return 0.0 if m.lateral_offset_m is None else m.lateral_offset_m


def _locate(
    fix: Fix, maps: Sequence[PreparedMap], w: _Work, config: AppConfig
) -> tuple[PreparedMap | None, Lane | None, _FixMatch | None, Reason]:
    """Match the fix against every fresh MAP and apply the lane hysteresis to ``w``."""
    best_map: PreparedMap | None = None
    best: _FixMatch | None = None
    held_map: PreparedMap | None = None
    held: _FixMatch | None = None
    ambiguous = False
    for prepared in maps:
        if prepared.key == w.intersection and prepared.geometry.revision != w.map_revision:
            w.reset_approach(None, None)  # a new MAP revision: lane ids may mean other lanes
        # to_enu_fast without its checks (the Fix has checked latitude, longitude and
        # elevation) and without building an EnuPoint: only east and north are used.
        east, north, up = prepared.compiled.frame._east_north_up_fast(fix.lat_deg, fix.lon_deg)
        if _beyond_match_range(east, north, up):
            continue  # no lane of this MAP (the far side of the Earth included)
        # match_lane without re-checking its arguments (the Fix and the AppConfig are
        # validated, the position is finite) and without building a LaneMatch.
        compiled = prepared.compiled
        core = _match_lane_core(
            compiled,
            east,
            north,
            fix.heading_deg,
            LaneFilter.INGRESS,
            config.heading_tolerance_deg,
            config.width_factor,
            DEFAULT_AMBIGUITY_MARGIN_M,
        )
        m = _FixMatch(compiled, core, east, north)
        if m.status is MatchStatus.MATCHED:
            if best is None or abs(_lateral(m)) < abs(_lateral(best)):
                best, best_map = m, prepared
        elif m.status is MatchStatus.AMBIGUOUS:
            ambiguous = True
        if w.lane_id is not None and prepared.key == w.intersection:
            if m.lane_id == w.lane_id and m.status is MatchStatus.MATCHED:
                held, held_map = m, prepared  # the best match is the held lane: no rework
            else:
                held_core = _match_on_lane_core(
                    compiled,
                    w.lane_id,
                    east,
                    north,
                    fix.heading_deg,
                    config.heading_tolerance_deg,
                    config.width_factor * config.lane_hold_width_factor,
                )
                h = _FixMatch(compiled, held_core, east, north)
                if h.status is MatchStatus.MATCHED:
                    held, held_map = h, prepared
    if held is not None and held_map is not None:
        w.miss_count = 0
        if best is None or best_map is None or (best_map, best.lane_id) == (held_map, w.lane_id):
            w.candidate_lane = None
            w.candidate_count = 0
            return (held_map, held_map._lane(w.lane_id or 0), held, Reason.OK)
        candidate = (best_map.key, best.lane_id or 0)
        w.candidate_count = w.candidate_count + 1 if w.candidate_lane == candidate else 1
        w.candidate_lane = candidate
        half_width = held.half_width_m if held.half_width_m is not None else 0.0
        outside = abs(_lateral(held)) > half_width + config.lane_switch_margin_m
        if w.candidate_count >= config.lane_switch_fixes and outside:
            w.reset_approach(best_map.key, best.lane_id, best_map.geometry.revision)
            return (best_map, best_map._lane(best.lane_id or 0), best, Reason.OK)
        return (held_map, held_map._lane(w.lane_id or 0), held, Reason.OK)
    if w.lane_id is not None:
        w.miss_count += 1
        if w.miss_count < config.lane_drop_fixes:
            return (None, None, None, Reason.NO_LANE)  # the held lane may come back
        w.reset_approach(None, None)
    # Acquisition: a lane is first held after lane_acquire_fixes consecutive best matches.
    if best is None or best_map is None:
        w.candidate_lane = None
        w.candidate_count = 0
        return (None, None, None, Reason.AMBIGUOUS_LANE if ambiguous else Reason.NO_LANE)
    candidate = (best_map.key, best.lane_id or 0)
    w.candidate_count = w.candidate_count + 1 if w.candidate_lane == candidate else 1
    w.candidate_lane = candidate
    if w.candidate_count >= config.lane_acquire_fixes:
        w.reset_approach(best_map.key, best.lane_id, best_map.geometry.revision)
        return (best_map, best_map._lane(best.lane_id or 0), best, Reason.OK)
    return (None, None, None, Reason.LANE_ACQUIRING)


def _newest_per_intersection(
    maps: Sequence[PreparedMap], now: float, max_age_s: float
) -> list[PreparedMap]:
    """The fresh MAPs, one per intersection: the newest received (a new revision replaces
    the old one as soon as it arrives)."""
    out: list[PreparedMap] = []
    for m in maps:
        if now - m.receive_unix_s > max_age_s:
            continue
        for i, other in enumerate(out):
            if other.key == m.key:
                if m.receive_unix_s > other.receive_unix_s:
                    out[i] = m
                break
        else:
            out.append(m)
    return out


def _find_spat(
    key: tuple[int | None, int], spats: Sequence[ReceivedSpat]
) -> tuple[IntersectionState, float, float, ReceivedSpat] | None:
    """The newest IntersectionState for the intersection: (state, receive, message time,
    the message it came in)."""
    region, ident = key
    best: tuple[IntersectionState, float, float, ReceivedSpat] | None = None
    for received in spats:
        for ist in received.spat.intersections:
            if ist.id.id != ident:
                continue
            if region is not None and ist.id.region is not None and ist.id.region != region:
                continue
            t = _message_time(ist, received)
            if best is None or t > best[2]:
                best = (ist, received.receive_unix_s, t, received)
    return best


def _message_time(ist: IntersectionState, received: ReceivedSpat) -> float:
    """The message time ``_find_spat`` orders states by: from moy and timeStamp (the
    IntersectionState's moy, else the SPaT's), else the receive time; ``math.inf`` for a
    reserved timeStamp (61000..65534), so that such a state is the newest whatever the
    order it is held in, and is refused (``spat-time-invalid``)."""
    ms = ist.timestamp_ms
    if ms is not None and DSECOND_LEAP_LAST < ms < DSECOND_UNAVAILABLE:
        return math.inf
    msg = message_time_unix(
        moy=ist.moy if ist.moy is not None else received.spat.moy,
        timestamp_ms=ms,
        receive_unix_s=received.receive_unix_s,
    )
    return received.receive_unix_s if msg is None else msg


def _beyond_match_range(east_m: float, north_m: float, up_m: float) -> bool:
    """Whether a position lies farther than MATCH_RANGE_M from the MAP's reference point
    (straight line between the feet on the ellipsoid): never matched."""
    return east_m * east_m + north_m * north_m + up_m * up_m > _MATCH_RANGE_SQ_M2


def _check_items(name: str, items: object, kind: type, allowed: str) -> None:
    """``items`` is a sequence of ``kind`` (raises naming the argument and the index)."""
    if not isinstance(items, tuple | list) and (
        isinstance(items, str | bytes) or not isinstance(items, Sequence)
    ):
        raise InvalidInputError(name, f"a sequence of {kind.__name__}", items)
    for i, item in enumerate(items):
        if type(item) is not kind:
            raise InvalidInputError(f"{name}[{i}]", allowed, item)


def _timing_message_time(ist: IntersectionState, received: ReceivedSpat, t: float) -> float | None:
    """The message time movement_timing resolves the marks against: from the
    IntersectionState's own moy (not the SPaT's). Where that is the moy ``_find_spat``
    used, it is the time ``t`` already computed (``None`` if it came from the receive
    time); else it is computed here, exactly as movement_timing would."""
    if ist.moy is not None or received.spat.moy is None:
        return None if ist.timestamp_ms is None or ist.timestamp_ms == DSECOND_UNAVAILABLE else t
    return message_time_unix(
        moy=None, timestamp_ms=ist.timestamp_ms, receive_unix_s=received.receive_unix_s
    )


def _speed_limit(geometry: IntersectionGeometry, config: AppConfig) -> float:
    if config.speed_limit_mps is not None:
        return config.speed_limit_mps
    limit = geometry.vehicle_max_speed_mps()
    return config.default_speed_limit_mps if limit is None or limit <= 0.0 else limit


def evaluate(
    fix: Fix,
    maps: Sequence[PreparedMap],
    spats: Sequence[ReceivedSpat],
    state: AppState,
    config: AppConfig,
) -> tuple[Evaluation, AppState]:
    """One application step for one GPS fix.

    Parameters
    ----------
    fix : Fix
        The vehicle's fix (its time is "now").
    maps : sequence of PreparedMap
        The MAP intersections held (from :func:`prepare_map`); stale ones are skipped.
    spats : sequence of ReceivedSpat
        The SPaTs held; for the matched intersection the newest by message time is used.
    state : AppState
        The previous step's state (``AppState()`` at start).
    config : AppConfig
        Parameters.

    Returns
    -------
    (Evaluation, AppState)
        What to display, and the state for the next fix.

    Raises
    ------
    InvalidInputError
        Only for arguments of the wrong type, naming the argument (and the index, for an
        item of ``maps`` or ``spats``); data problems are reasons.
    """
    if not isinstance(fix, Fix):
        raise InvalidInputError("fix", "a Fix", fix)
    if not isinstance(state, AppState):
        raise InvalidInputError("state", "an AppState", state)
    if not isinstance(config, AppConfig):
        raise InvalidInputError("config", "an AppConfig", config)
    _check_items("maps", maps, PreparedMap, "a PreparedMap (prepare_map's tuple, unpacked)")
    _check_items("spats", spats, ReceivedSpat, "a ReceivedSpat (a Spat with its receive time)")
    now = fix.time_unix_s
    w = _Work(state)
    fresh = _newest_per_intersection(maps, now, config.max_map_age_s)
    if not fresh:
        reason = Reason.MAP_STALE if maps else Reason.NO_MAP
        w.reset_approach(None, None)
        return (Evaluation(time_unix_s=now, reason=reason, speed_mps=fix.speed_mps), w.freeze(now))
    prepared, lane, match, reason = _locate(fix, fresh, w, config)
    if prepared is None or lane is None or match is None:
        return (Evaluation(time_unix_s=now, reason=reason, speed_mps=fix.speed_mps), w.freeze(now))
    return (_approach(fix, prepared, lane, match, spats, w, config), w.freeze(now))


def _approach(
    fix: Fix,
    prepared: PreparedMap,
    lane: Lane,
    match: _FixMatch,
    spats: Sequence[ReceivedSpat],
    w: _Work,
    config: AppConfig,
) -> Evaluation:
    """From a located lane to the Evaluation: signal group, SPaT, timing, algorithms."""
    now = fix.time_unix_s
    map_age = now - prepared.receive_unix_s
    group = prepared._signal_group(lane, config.maneuver)
    spat_age: float | None = None
    timing: _Timing | None = None
    reason = Reason.OK
    found = None if group is None else _find_spat(prepared.key, spats)
    if group is None:
        reason = Reason.NO_SIGNAL_GROUP
    elif found is None:
        # Nothing held at all: nothing received yet. SPaTs held, none for this
        # intersection: most often an id mismatch between MAP and SPaT.
        reason = Reason.NO_SPAT_FOR_INTERSECTION if spats else Reason.SPAT_NOT_RECEIVED_YET
    else:
        ist, receive, message_t, received = found
        spat_age = None if message_t == math.inf else now - message_t
        if spat_age is None:
            reason = Reason.SPAT_TIME_INVALID  # a reserved timeStamp sorts newest: refused
        elif spat_age > config.max_spat_age_s:
            reason = Reason.SPAT_STALE
        elif spat_age < -config.max_clock_skew_s:
            reason = Reason.SPAT_FROM_FUTURE
        elif receive - now > config.max_clock_skew_s:
            reason = Reason.SPAT_NOT_RECEIVED_YET  # received after the fix (a replay's error)
        elif w.last_spat_message_unix_s is not None and message_t < w.last_spat_message_unix_s:
            reason = _out_of_order(ist, received, message_t, group, now, w, config)
        else:
            w.last_spat_message_unix_s = message_t
            # movement_timing without re-checking its arguments (the fix, the ReceivedSpat
            # and the AppConfig are validated), recomputing the message time or building
            # a MovementTiming.
            timing = _movement_timing_core(
                ist,
                group,
                float(now),
                float(receive),
                _timing_message_time(ist, received, message_t),
                config.edition,
                float(config.past_tolerance_s),
            )
            conflict = _held_conflict(prepared.key, ist, message_t, timing, spats, config)
            reason = _check_timing(timing, group, message_t, w, config, conflict)
    warning = False
    advice: SpeedAdvice | None = None
    band: tuple[float, float] | None = None
    if timing is not None and reason is Reason.OK:
        _learn_yellow(w, timing, config)
        w.cycle = _learn_cycle(w.cycle, timing.color, timing.at_unix_s)
        later, predicted = _advice_greens(
            ist,
            timing.signal_group,
            timing.color,
            timing.at_unix_s,
            timing.message_unix_s,
            timing.min_end_unix_s,
            timing.next_green_start_unix_s,
            w.cycle,
            config.edition,
            float(config.past_tolerance_s),
        )
        distance = 0.0 if match.distance_to_stop_m is None else match.distance_to_stop_m
        yellow = config.yellow_s if config.yellow_s is not None else (w.yellow_s or 0.0)
        confidence = _confidence(timing)
        # glosa_advice's decision table without re-checking its arguments: the Fix, the
        # AppConfig and the MAP's speed limit are validated, the match gives a finite
        # distance, and a timing with Reason.OK has its end times in order
        # (_own_issue). The advice's own rlvw_warning is equations (1)-(3) on the same
        # colour, distance, speed, minEndTime and yellow: the layer's warning.
        advice = _advice(
            timing.color,
            float(distance),
            float(fix.speed_mps),
            float(_speed_limit(prepared.geometry, config)),
            timing.remaining_min_s,
            timing.remaining_max_s,
            timing.remaining_likely_s,
            _next_green_s(timing),
            None if confidence is None else float(confidence),
            float(yellow),
            None,
            _next_green_duration(timing),
            config.glosa,
            later=later,
            predicted=predicted,
        )
        warning = advice.rlvw_warning
        band = _smooth_band(advice, timing, w, fix, config)
    else:
        w.band = None
        w.band_cause = None
    return Evaluation(
        time_unix_s=now,
        reason=reason,
        speed_mps=fix.speed_mps,
        intersection=prepared.geometry.id,
        lane_id=lane.lane_id,
        signal_group=group,
        phase_state=None if timing is None else timing.state,
        color=None if timing is None else timing.color,
        remaining_s=None if timing is None else timing.remaining_min_s,
        remaining_max_s=None if timing is None else timing.remaining_max_s,
        distance_m=match.distance_to_stop_m,
        straight_distance_m=match.straight_to_stop_m,
        lateral_offset_m=match.lateral_offset_m,
        warning=warning,
        approach_state=ApproachState.NO_RECOMMENDATION if advice is None else advice.state,
        min_speed_mps=None if band is None else band[0],
        max_speed_mps=None if band is None else band[1],
        time_to_green_s=None if advice is None else advice.time_to_green_s,
        advice=advice,
        spat_age_s=spat_age,
        map_age_s=map_age,
        advised_speed_mps=None if band is None else band[1],
    )


def _check_timing(
    timing: _Timing | None,
    group: int,
    message_t: float,
    w: _Work,
    config: AppConfig,
    conflict: float | None,
) -> Reason:
    """The trust checks on a decoded movement; updates the consistency memory and the
    distrust after a contradiction (``docs/application.md``, "Trust across phases").

    ``conflict`` is :func:`_held_conflict`'s result: ``None``, or the latest end time the
    conflicting held message promised."""
    if timing is None:
        w.timing_memory = None
        return Reason.SIGNAL_GROUP_ABSENT
    same_group = w.signal_group == group
    memory = w.timing_memory if same_group else None
    slack = config.monotonic_slack_s
    until = w.untrusted_until_unix_s if same_group else None
    if until is not None:
        if message_t < until - slack:
            # Still untrusted: every promise made meanwhile must expire too.
            w.untrusted_until_unix_s = _latest_end(until, timing)
            if conflict is not None:
                w.untrusted_until_unix_s = max(w.untrusted_until_unix_s, conflict)
                return Reason.SPAT_CONFLICT
            if timing.issue is not TimingIssue.NONE:
                return _FROM_ISSUE[timing.issue]
            return Reason.UNTRUSTED_AFTER_CONTRADICTION
        w.untrusted_until_unix_s = None  # every promise has expired: start afresh
        memory = None
    issue = timing.issue
    if conflict is not None:
        _distrust(w, group, max(conflict, _latest_end(-math.inf, timing)), memory)
        return Reason.SPAT_CONFLICT
    if issue is TimingIssue.NONE:
        issue = _consistency_issue(  # check_timing_consistency (slack validated)
            memory,
            timing.state,
            timing.message_unix_s,
            timing.min_end_unix_s,
            timing.max_end_unix_s,
            slack,
        )
        if issue in _CONTRADICTIONS:
            _distrust(w, group, _latest_end(-math.inf, timing), memory)
            return _FROM_ISSUE[issue]
    if issue is not TimingIssue.NONE:
        # The memory keeps the last trusted promise: an untrusted message never becomes
        # the reference.
        return _FROM_ISSUE[issue]
    w.signal_group = group
    w.timing_memory = TimingMemory(
        state=timing.state,
        message_unix_s=message_t,
        min_end_unix_s=timing.min_end_unix_s,
        max_end_unix_s=timing.max_end_unix_s,
    )
    return Reason.OK


def _out_of_order(
    ist: IntersectionState,
    received: ReceivedSpat,
    message_t: float,
    group: int,
    now: float,
    w: _Work,
    config: AppConfig,
) -> Reason:
    """A state older than one already used is never used; but where the movement's last
    trusted message breaks a promise this older one made (another source, say), the two
    contradict each other: ``spat-conflict``, and the movement is untrusted as after any
    contradiction. Otherwise ``spat-out-of-order``."""
    same_group = w.signal_group == group
    memory = w.timing_memory if same_group else None
    until = w.untrusted_until_unix_s if same_group else None
    older = _movement_timing_core(
        ist,
        group,
        float(now),
        float(received.receive_unix_s),
        _timing_message_time(ist, received, message_t),
        config.edition,
        float(config.past_tolerance_s),
    )
    if older is None:
        return Reason.SPAT_OUT_OF_ORDER
    if until is not None:
        w.untrusted_until_unix_s = _latest_end(until, older)  # its promises must expire too
        return Reason.SPAT_OUT_OF_ORDER
    if older.issue not in _COMPARABLE:
        return Reason.SPAT_OUT_OF_ORDER
    if memory is None:
        # Nothing trusted to compare with: the older state's promise becomes the reference
        # that later states are checked against (it is never displayed), so a second
        # source's opposite state cannot slip in behind it.
        if older.issue is TimingIssue.NONE:
            w.signal_group = group
            w.timing_memory = TimingMemory(
                state=older.state,
                message_unix_s=older.message_unix_s,
                min_end_unix_s=older.min_end_unix_s,
                max_end_unix_s=older.max_end_unix_s,
            )
        return Reason.SPAT_OUT_OF_ORDER
    previous = TimingMemory(
        state=older.state,
        message_unix_s=older.message_unix_s,
        min_end_unix_s=older.min_end_unix_s,
        max_end_unix_s=older.max_end_unix_s,
    )
    issue = _consistency_issue(
        previous,
        memory.state,
        memory.message_unix_s,
        memory.min_end_unix_s,
        memory.max_end_unix_s,
        config.monotonic_slack_s,
    )
    if issue is TimingIssue.NONE:
        return Reason.SPAT_OUT_OF_ORDER
    _distrust(w, group, _latest_end(-math.inf, older), memory)
    return Reason.SPAT_CONFLICT


def _latest_end(until: float, timing: _Timing) -> float:
    """The later of ``until`` and the timing's finite minEndTime and maxEndTime: when
    every promise of the message has expired."""
    for end in (timing.min_end_unix_s, timing.max_end_unix_s):
        if end is not None and math.isfinite(end) and end > until:
            until = end
    return until


def _distrust(w: _Work, group: int, until: float, memory: TimingMemory | None) -> None:
    """A contradiction: the movement is untrusted until ``until`` and every promise of the
    last trusted message (``memory``) has expired; the memory is dropped."""
    if memory is not None:
        for end in (memory.min_end_unix_s, memory.max_end_unix_s):
            if end is not None and math.isfinite(end) and end > until:
                until = end
    w.signal_group = group
    w.timing_memory = None
    w.untrusted_until_unix_s = until
    w.band = None
    w.band_cause = None


def _held_conflict(
    key: tuple[int | None, int],
    chosen: IntersectionState,
    chosen_t: float,
    timing: _Timing | None,
    spats: Sequence[ReceivedSpat],
    config: AppConfig,
) -> float | None:
    """Whether another held IntersectionState of the intersection contradicts the chosen
    (newest) one, whatever the order they are held in: one with the same message time and
    other content, or an older one whose promise for the movement the chosen one's
    ``timing`` breaks (as :func:`~glosa_core.timing.check_timing_consistency` would say,
    had the older one come first). ``None`` if none does; else the latest finite end time
    the other promised (``-inf`` if none). Where one state is held per intersection, this
    costs one identity test."""
    region, ident = key
    for received in spats:
        for ist in received.spat.intersections:
            if ist is chosen or ist.id.id != ident:
                continue
            if region is not None and ist.id.region is not None and ist.id.region != region:
                continue
            t = _message_time(ist, received)
            if t > chosen_t:
                continue  # only where the chosen time is invalid (inf): refused already
            if t == chosen_t and ist == chosen:
                continue  # the same message held twice
            older = (
                None
                if timing is None
                else _movement_timing_core(
                    ist,
                    timing.signal_group,
                    timing.at_unix_s,
                    float(received.receive_unix_s),
                    _timing_message_time(ist, received, t),
                    config.edition,
                    float(config.past_tolerance_s),
                )
            )
            latest = -math.inf if older is None else _latest_end(-math.inf, older)
            if t == chosen_t:
                return latest  # one time, two contents
            if timing is None or older is None or older.issue not in _COMPARABLE:
                continue
            previous = TimingMemory(
                state=older.state,
                message_unix_s=older.message_unix_s,
                min_end_unix_s=older.min_end_unix_s,
                max_end_unix_s=older.max_end_unix_s,
            )
            issue = _consistency_issue(
                previous,
                timing.state,
                timing.message_unix_s,
                timing.min_end_unix_s,
                timing.max_end_unix_s,
                config.monotonic_slack_s,
            )
            if issue is not TimingIssue.NONE:
                return latest
    return None


def _learn_yellow(w: _Work, timing: _Timing, config: AppConfig) -> None:
    """Remember the longest yellow seen on the movement ("previously encountered")."""
    if config.yellow_s is not None:
        return
    is_yellow = timing.color is SignalColor.YELLOW
    if is_yellow and not w.yellow_seen_state and timing.remaining_min_s is not None:
        seen = timing.remaining_min_s + max(0.0, timing.at_unix_s - timing.message_unix_s)
        w.yellow_s = seen if w.yellow_s is None else max(w.yellow_s, seen)
    w.yellow_seen_state = is_yellow


def _next_green_s(timing: _Timing) -> float | None:
    """The next green's start, s from the fix, for the band: on yellow the derived start
    (red's end is not sent); on green the following green where predicted (the band for it
    when this green cannot be made); on red ``None`` (the band uses min/maxEndTime)."""
    if timing.color is SignalColor.YELLOW:
        return timing.time_to_green_s
    if timing.color is SignalColor.GREEN and timing.next_green_start_unix_s is not None:
        return timing.next_green_start_unix_s - timing.at_unix_s
    return None


def _next_green_duration(timing: _Timing) -> float | None:
    """How long the next green lasts, where the SPaT predicts its start and end (a later
    MovementEvent): bounds the window the band aims at, so the advice does not crawl
    towards a green that will be over."""
    start, end = timing.next_green_start_unix_s, timing.next_green_end_unix_s
    if start is None or end is None or not (math.isfinite(end) and end > start):
        return None
    return end - start


def _confidence(timing: _Timing) -> float | None:
    if timing.confidence is None or timing.likely_end_unix_s is None:
        return None
    return time_interval_confidence_probability(timing.confidence)


def _smooth_band(
    advice: SpeedAdvice,
    timing: _Timing,
    w: _Work,
    fix: Fix,
    config: AppConfig,
) -> tuple[float, float] | None:
    if advice.min_speed_mps is None or advice.max_speed_mps is None:
        w.band = None
        w.band_cause = None
        return None
    lo, hi = advice.min_speed_mps, advice.max_speed_mps
    cause = (
        w.intersection,
        w.lane_id,
        timing.signal_group,
        timing.state,
        advice.state,
        advice.reason,
        None if timing.min_end_unix_s is None else round(timing.min_end_unix_s, 1),
        None if timing.max_end_unix_s is None else round(timing.max_end_unix_s, 1),
    )
    if w.band is not None and w.band_cause == cause and w.last_fix_unix_s is not None:
        step = config.band_widen_rate_mps_per_s * max(0.0, fix.time_unix_s - w.last_fix_unix_s)
        prev_lo, prev_hi = w.band
        # Inside this fix's band always; outwards from the previous band by `step` at most.
        new_lo = max(lo, prev_lo - step)
        new_hi = min(hi, prev_hi + step)
        if new_lo <= new_hi:
            lo, hi = new_lo, new_hi
    w.band = (lo, hi)
    w.band_cause = cause
    return (lo, hi)
