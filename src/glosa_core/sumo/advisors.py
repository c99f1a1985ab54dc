"""Advisors for the SUMO loop: what an equipped vehicle is told to drive, each step.

An :class:`Advisor` sees one :class:`VehicleObservation` (distance to the stop line from
the MAP geometry, speed, the speed limit, and the signal timing decoded from the SPaT
TimeMarks) and returns a target speed in m/s, or ``None`` for "no advice: the driver
drives as SUMO's driver model would". The loop (``glosa_core.sumo.run``) applies the
target at a comfortable rate and never above the speed limit.

* :class:`NoAdvice`: always ``None`` (the baseline), and :class:`SpeedLimitAdvisor`:
  always the speed limit, whatever the signal shows (a deliberately bad advisor: it
  drives into every red and stops there); both, with :class:`VehicleObservation` and
  :class:`Advisor`, live in :mod:`glosa_core.sumo.observation` and are exported here too.
* :class:`GlosaCoreAdvisor`: :func:`glosa_core.glosa.glosa_advice` on the decoded timing
  (:func:`glosa_core_advice`); the target is the band's upper speed (the earliest arrival
  in green, :attr:`BandTarget.HIGHEST`) or the band speed closest to the current speed
  (:attr:`BandTarget.CLOSEST_TO_CURRENT`), either of them eased into by a driver who
  lifts off (``ease_decel_mps2``), or the speed profile for automated vehicles
  (:attr:`BandTarget.PROFILE`). Where the current green gives no band, the
  adapter asks again for the greens after it (each with the red before it as the phase to
  wait out), so a vehicle that cannot make this green slows for the next one instead of
  stopping; this fallback is the adapter's, not the library's.

* :class:`~glosa_core.sumo.app_advisor.ApplicationLayerAdvisor` (its own module): the
  whole on-board application layer on what an OBU receives (:class:`ObuInputs`).

SUMO's own GLOSA device is not an advisor here: SUMO applies it inside the simulation
(see ``glosa_core.sumo.run.Mode.SUMO_GLOSA``).
"""

from __future__ import annotations

import dataclasses
import enum
import math
from dataclasses import dataclass, field
from typing import Final, final

from glosa_core._check import check_nonnegative, check_positive
from glosa_core._kinematics import arrival_time_s
from glosa_core.errors import InvalidInputError
from glosa_core.follow import NOT_OBSERVED, FollowMemory, follow_update, planning_limit_mps
from glosa_core.glosa import GlosaOptions, SpeedAdvice, glosa_advice
from glosa_core.profile import (
    SpeedProfile,
    profile_for_advice,
    profile_speed_at_distance,
    profile_speed_at_time,
)
from glosa_core.signal import SignalColor
from glosa_core.sumo.observation import (
    Advisor,
    NoAdvice,
    ObuInputs,
    SpeedLimitAdvisor,
    VehicleObservation,
)
from glosa_core.sumo.spat_adapter import DecodedEvent

__all__ = [
    "DEFAULT_ARRIVAL_MARGIN_S",
    "DEFAULT_RANGE_M",
    "STOP_CURVE_CLEAR_MARGIN_S",
    "STOP_CURVE_DECEL_MPS2",
    "STOP_CURVE_STANDOFF_M",
    "Advisor",
    "BandTarget",
    "GlosaCoreAdvisor",
    "NoAdvice",
    "ObuInputs",
    "ProfileLineSpeed",
    "SpeedLimitAdvisor",
    "VehicleObservation",
    "glosa_core_advice",
]

DEFAULT_RANGE_M: Final = 500.0  # advice from 500 m before the stop line (a DSRC/C-V2X range)
# An extra arrival margin on top of the options' (GlosaOptions.road() carries the margins
# chosen from the loop: docs/sumo.md); kept for experiments.
DEFAULT_ARRIVAL_MARGIN_S: Final = 0.0
_HELD_BACK_GAP_M: Final = 10.0  # within this gap a vehicle is held back at any speed
_HELD_BACK_SLOWER_MPS: Final = 1.0  # ... unless this much slower than the one ahead
_HELD_BACK_MARGIN_MPS: Final = 0.5  # planned for the speed ahead plus this, held back
_PLAN_AGE_STEPS: Final = 1.5  # the plan of the car ahead is used up to this many steps old
_DETECTOR_SPARE_S: Final = 0.25  # a pass from the detector to the line within max-gap less this
# Without a band after one was shown (``stop_without_band``): never faster than a stop at
# the line at this deceleration allows (gentler than the options' comfortable 1.5 m/s^2,
# so that the loop's rate limit can hold the car on the curve), the line this far ahead,
# and only where it would not clear on green, with this much to spare.
STOP_CURVE_DECEL_MPS2: Final = 1.0
STOP_CURVE_STANDOFF_M: Final = 0.5
STOP_CURVE_CLEAR_MARGIN_S: Final = 0.5


@enum.unique
class BandTarget(enum.Enum):
    """Which speed of the advised band the driver is told to drive."""

    CLOSEST_TO_CURRENT = "closest"
    """The band speed closest to the current speed: the smallest change."""
    HIGHEST = "highest"
    """The band's maximum (never above the limit): the earliest arrival in green."""
    PROFILE = "profile"
    """The speed profile for automated vehicles (:func:`glosa_core.profile.profile_for_advice`):
    arrive when the band's maximum would, crossing the line at the highest speed it can;
    the target is the profile's speed one step ahead, replanned every step."""


@enum.unique
class ProfileLineSpeed(enum.Enum):
    """How fast the profile (:attr:`BandTarget.PROFILE`) may cross the stop line."""

    LIMIT = "limit"
    """The highest speed it can reach, up to the limit."""
    ADVISED_WITH_QUEUE = "advised-with-queue"
    """No faster than the band's advised speed while the roadside reports a queue (the
    car must not close on the discharging queue), else up to the limit."""
    ADVISED = "advised"
    """Never faster than the band's advised speed: the profile only brakes more gently
    than the band's car, and makes the time up before the line."""
    BAND_WITH_QUEUE = "band-with-queue"
    """No profile while the roadside reports a queue: the band's advised speed (as
    :attr:`BandTarget.HIGHEST`), else up to the limit."""


def _spread(a: DecodedEvent) -> tuple[float, float, float] | None:
    if a.end_min_s is None:
        return None
    lo = a.end_min_s
    hi = a.end_max_s if a.end_max_s is not None else lo
    likely = a.end_likely_s if a.end_likely_s is not None else lo
    return lo, likely, hi


def _waiting_advice(
    red: DecodedEvent,
    green: DecodedEvent,
    obs: VehicleObservation,
    margin_s: float,
    options: GlosaOptions,
    limit_mps: float,
    queue_m: float | None,
) -> SpeedAdvice | None:
    # glosa_advice for "wait out ``red``, arrive in ``green``" (current red, or the red that
    # follows the current green in the fallback). Window start shifted later and end
    # earlier by the margin.
    r = _spread(red)
    g_end = green.end_min_s
    if r is None or g_end is None:
        return None
    lo, likely, hi = (t + margin_s for t in r)
    green_s = g_end - margin_s - lo
    if not green_s > 0.0:
        return None
    return glosa_advice(
        SignalColor.RED,
        obs.distance_m,
        obs.speed_mps,
        speed_limit_mps=limit_mps,
        min_end_s=lo,
        max_end_s=hi,
        likely_end_s=likely,
        likely_confidence=red.likely_confidence,
        green_s=green_s,
        queue_length_m=queue_m,
        options=options,
    )


def _yellow_after(events: tuple[DecodedEvent, ...], i: int) -> float:
    # Duration of the yellow that follows green event i (0 when none is announced).
    g, y = events[i].end_min_s, events[i + 1] if i + 1 < len(events) else None
    if g is None or y is None or y.color is not SignalColor.YELLOW or y.end_min_s is None:
        return 0.0
    return max(0.0, y.end_min_s - g)


def glosa_core_advice(
    obs: VehicleObservation,
    *,
    margin_s: float = DEFAULT_ARRIVAL_MARGIN_S,
    options: GlosaOptions | None = None,
    limit_mps: float | None = None,
) -> SpeedAdvice | None:
    """The :func:`~glosa_core.glosa.glosa_advice` result for one observation.

    ``limit_mps`` replaces the speed limit for planning (a driver who does not follow,
    :func:`~glosa_core.follow.planning_limit_mps`). The queue the roadside reports
    (:attr:`SignalTiming.queue_length_m`) delays the arrival at the first green tried.

    The greens announced in the timing are tried in order, each with the arrival margin
    (window start ``margin_s`` later, end ``margin_s`` earlier):

    * the current green, with :func:`~glosa_core.glosa.glosa_advice` on green;
    * each later green, as "wait out the red before it": ``glosa_advice`` on red with the
      red's ``[minEnd, maxEnd]`` (robust) and the green's shortest duration.

    The first band wins; without one, the last advice tried (no band: the driver drives
    as SUMO's driver would and stops at the red). Trying later greens is the adapter's,
    not the library's. ``None`` without timing or past the line.

    Examples
    --------
    >>> from glosa_core.signal import MovementPhaseState as S, signal_color
    >>> from glosa_core.sumo.spat_adapter import SignalTiming
    >>> ev = lambda s, t: DecodedEvent(state=s, color=signal_color(s), end_min_s=t,
    ...                                end_max_s=t, end_likely_s=t)
    >>> t = SignalTiming(signal_group=1, events=(ev(S.STOP_AND_REMAIN, 20.0),
    ...                  ev(S.PROTECTED_MOVEMENT_ALLOWED, 50.0)))
    >>> a = glosa_core_advice(VehicleObservation(vehicle_id="v", distance_m=210.0,
    ...     speed_mps=13.9, speed_limit_mps=13.9, timing=t))
    >>> a.window_start_s, a.max_speed_mps < 210.0 / 21.0  # green at 20 s, margin 1 s
    (20.0, True)
    """
    opt = GlosaOptions.road() if options is None else options
    timing = obs.timing
    if timing is None or obs.distance_m <= 0.0:
        return None
    limit = _planned_limit(obs, limit_mps)
    events = timing.events
    last: SpeedAdvice | None = None
    queue = timing.queue_length_m  # only for the first green: gone before the next
    for i, event in enumerate(events):
        if event.color is not SignalColor.GREEN:
            continue
        if i == 0:
            advice = _green_advice(events, obs, margin_s, opt, limit, queue)
        elif events[i - 1].color is SignalColor.RED:
            advice = _waiting_advice(events[i - 1], event, obs, margin_s, opt, limit, queue)
        else:
            return last
        queue = None
        if advice is None:
            return last
        if advice.has_band:
            return advice
        last = advice
    return last


def _planned_limit(obs: VehicleObservation, limit_mps: float | None) -> float:
    # The speed a vehicle is planned for: limit_mps (a driver who does not follow, or one
    # held back), never above the speed limit; the speed limit without it.
    return obs.speed_limit_mps if limit_mps is None else min(limit_mps, obs.speed_limit_mps)


def _green_advice(
    events: tuple[DecodedEvent, ...],
    obs: VehicleObservation,
    margin_s: float,
    options: GlosaOptions,
    limit_mps: float,
    queue_m: float | None,
) -> SpeedAdvice | None:
    c = _spread(events[0])
    if c is None:
        return None
    lo, likely, hi = (t - margin_s for t in c)
    return glosa_advice(
        SignalColor.GREEN,
        obs.distance_m,
        obs.speed_mps,
        speed_limit_mps=limit_mps,
        min_end_s=lo,
        max_end_s=hi,
        likely_end_s=likely,
        likely_confidence=events[0].likely_confidence,
        yellow_s=_yellow_after(events, 0),
        queue_length_m=queue_m,
        options=options,
    )


def _closest(v: float, lo: float, hi: float) -> float:
    return min(max(v, lo), hi)


@final
@dataclass(slots=True)
class GlosaCoreAdvisor:
    """glosa_core's GLOSA within ``range_m`` of the stop line (:func:`glosa_core_advice`),
    as one speed of the band: :attr:`BandTarget.HIGHEST` is the advice's
    ``advised_speed_mps``. A driver who stays below the band
    (:func:`glosa_core.follow.follow_update`, per vehicle) is planned for the speed he
    drives from then on (``follow_check``, default on).

    Parameters
    ----------
    range_m : float
        Advice starts this far before the stop line (the SPaT/MAP reception range), m.
    margin_s : float
        Arrival margin inside the green window, s.
    options : GlosaOptions
        Passed to :func:`~glosa_core.glosa.glosa_advice` (default
        :meth:`GlosaOptions.road() <glosa_core.glosa.GlosaOptions.road>`: robust timing,
        acceleration, the loop's arrival margins).
    follow_check : bool
        Watch whether each driver follows (needs the observation's ``time_s``).
    target : BandTarget
        Which speed of the band (default :attr:`BandTarget.HIGHEST`; ``docs/sumo-rounds.md``
        compares them), or :attr:`BandTarget.PROFILE`, the speed profile.
    step_s : float
        The loop's step, s: with :attr:`BandTarget.PROFILE` the target is the profile's
        speed this far ahead (the loop's rate limits are the profile's rates).
    profile_decels_mps2 : tuple of float
        With :attr:`BandTarget.PROFILE`: decelerations of the profile to try first, in
        order (gentlest first: less braking); where none meets the advice's arrival time,
        the options' own, and where that cannot either, the advised speed. Default
        ``()``: the options' deceleration only.
    profile_line_speed : ProfileLineSpeed
        With :attr:`BandTarget.PROFILE`: how fast the profile may cross the line (default
        :attr:`ProfileLineSpeed.LIMIT`).
    blocked_headway_s : float or None
        A vehicle within this time gap of the one ahead (or 10 m, whichever is more) and
        not slower than it by more than 1 m/s is held back by traffic, not ignoring the
        advice: the follow check does not count it as below the band (it is shown no
        band edge for that step). Default ``None``: no such exemption.
    blocked_cap : bool
        With ``blocked_headway_s``: while held back, the vehicle is planned for no more
        than the speed of the one ahead plus 0.5 m/s (a green it can make behind it).
    stop_without_band : bool
        A vehicle that was shown a band on this approach and now has none, and that will
        not clear the line on green, is driven no faster than it can stop at the line
        from (:meth:`stop_target`), instead of being handed to SUMO's driver, who may go
        through on yellow. Default ``False``.
    detector_m : float or None
        An actuated controller's detector, this far before the line, m: it holds a
        green while vehicles keep passing the detector, each for ``max_gap_s`` after
        the pass. On a green whose end is uncertain (``minEndTime < maxEndTime``; the
        current one or one announced later) a vehicle that reaches the line no later
        than the detector's distance at the limit after the green's earliest end has
        passed the detector before that end and so extends the green itself: the
        vehicle is planned and its stop decided for that later end, never past
        ``maxEndTime`` (:meth:`extended`), where its plan passes from the detector to
        the line in ``max_gap_s`` less 0.25 s (:meth:`detector_pass_s`; else the
        announced end). Default ``None``: the announced earliest end.
    max_gap_s : float
        With ``detector_m``: how long the controller holds the green after a pass of
        its detector, s (SUMO's default ``max-gap``, 3 s).
    leader_plan : bool
        With ``detector_m``: such a green also lasts ``max_gap_s`` after the car ahead
        passes the detector, by the plan it sends over V2V (:attr:`plans`, the
        observation's ``leader_id``: when it reaches the line, and its pass from the
        detector). Default ``False``.
    ease_decel_mps2 : float or None
        With a band target (not :attr:`BandTarget.PROFILE`): the driver eases off (lifts
        off the accelerator, in gear) towards the band at this deceleration, m/s². The
        band is planned first with it in place of the options' ``decel_mps2``, and a
        vehicle faster than the target slows by no more than this over a step; where
        that gives no band (no room to ease off), the options' own band. Default
        ``None``: the options' band, reached at the loop's rate.

    Examples
    --------
    >>> from glosa_core.signal import MovementPhaseState as S, signal_color
    >>> from glosa_core.sumo.spat_adapter import SignalTiming
    >>> ev = lambda s, t: DecodedEvent(state=s, color=signal_color(s), end_min_s=t,
    ...                                end_max_s=t, end_likely_s=t)
    >>> t = SignalTiming(signal_group=1, events=(ev(S.PROTECTED_MOVEMENT_ALLOWED, 20.0),))
    >>> obs = VehicleObservation(vehicle_id="v", distance_m=230.0, speed_mps=11.0,
    ...                          speed_limit_mps=13.9, timing=t)
    >>> GlosaCoreAdvisor().advise(obs)  # 230 m in 19 s: not at 11 m/s, at the limit yes
    13.9
    >>> 11.0 < GlosaCoreAdvisor(target=BandTarget.CLOSEST_TO_CURRENT).advise(obs) < 13.9
    True
    >>> GlosaCoreAdvisor(target=BandTarget.PROFILE).advise(obs)  # 0.5 s at 1 m/s^2
    11.5
    >>> red = SignalTiming(signal_group=1, events=(ev(S.STOP_AND_REMAIN, 40.0),
    ...                                            ev(S.PROTECTED_MOVEMENT_ALLOWED, 70.0)))
    >>> far = dataclasses.replace(obs, distance_m=400.0, speed_mps=13.9, timing=red)
    >>> round(GlosaCoreAdvisor().advise(far), 2)  # brake to the band: 400 m in 41 s
    9.61
    >>> eased = GlosaCoreAdvisor(ease_decel_mps2=0.3)  # its band 5.0 to 8.62 m/s
    >>> eased.advise(far)  # lift off: 0.5 s at 0.3 m/s^2
    13.75
    """

    range_m: float = DEFAULT_RANGE_M
    margin_s: float = DEFAULT_ARRIVAL_MARGIN_S
    options: GlosaOptions = field(default_factory=GlosaOptions.road)
    target: BandTarget = BandTarget.HIGHEST
    name: str = "glosa_core"
    follow_check: bool = True
    step_s: float = 0.5
    profile_decels_mps2: tuple[float, ...] = ()
    profile_line_speed: ProfileLineSpeed = ProfileLineSpeed.LIMIT
    blocked_headway_s: float | None = None
    blocked_cap: bool = False
    stop_without_band: bool = False
    detector_m: float | None = None
    max_gap_s: float = 3.0
    leader_plan: bool = False
    ease_decel_mps2: float | None = None
    follow: dict[str, tuple[FollowMemory, float | None]] = field(default_factory=dict)
    """Per vehicle: its follow memory and the lower band edge shown at the last step."""
    banded: set[str] = field(default_factory=set)
    """The vehicles shown a band on their current approach (with ``stop_without_band``)."""
    plans: dict[str, tuple[float, float, float]] = field(default_factory=dict)
    """With ``leader_plan``, per vehicle with a band at its last step: that step's time
    and when it then planned to reach the line, both simulation time, s, and how long
    its plan takes from the detector to the line, s (what it sends over V2V)."""

    def __post_init__(self) -> None:
        check_positive("range_m", self.range_m)
        check_nonnegative("margin_s", self.margin_s)
        check_positive("step_s", self.step_s)
        if not isinstance(self.profile_decels_mps2, tuple):
            raise InvalidInputError(
                "profile_decels_mps2", "a tuple of floats", self.profile_decels_mps2
            )
        for i, b in enumerate(self.profile_decels_mps2):
            check_positive(f"profile_decels_mps2[{i}]", b)
        if not isinstance(self.profile_line_speed, ProfileLineSpeed):
            raise InvalidInputError(
                "profile_line_speed", "a ProfileLineSpeed", self.profile_line_speed
            )
        if not isinstance(self.options, GlosaOptions):
            raise InvalidInputError("options", "a GlosaOptions", self.options)
        if self.blocked_headway_s is not None:
            check_positive("blocked_headway_s", self.blocked_headway_s)
        if self.detector_m is not None:
            check_positive("detector_m", self.detector_m)
        check_positive("max_gap_s", self.max_gap_s)
        if not isinstance(self.target, BandTarget):
            raise InvalidInputError("target", "a BandTarget", self.target)
        if self.ease_decel_mps2 is not None:
            check_positive("ease_decel_mps2", self.ease_decel_mps2)
            if self.target is BandTarget.PROFILE:
                raise InvalidInputError(
                    "ease_decel_mps2", "None with BandTarget.PROFILE", self.ease_decel_mps2
                )

    def _profile(
        self, advice: SpeedAdvice, obs: VehicleObservation, limit_mps: float
    ) -> SpeedProfile | None:
        # The exact profile for the advice's arrival time with the gentlest deceleration
        # that meets it (profile_decels_mps2 in order, then the options' own); None: no
        # exact profile, drive the band's advised speed.
        tries: list[GlosaOptions | None] = [
            dataclasses.replace(self.options, decel_mps2=b) for b in self.profile_decels_mps2
        ]
        tries.append(None)
        for rates in tries:
            profile = profile_for_advice(
                advice,
                obs.distance_m,
                obs.speed_mps,
                speed_limit_mps=limit_mps,
                options=self.options,
                profile_options=rates,
            )
            if profile is not None and profile.reason.is_exact:
                return profile
        return None

    def held_back(self, obs: VehicleObservation) -> bool:
        """True when the vehicle ahead holds this one back (see ``blocked_headway_s``).

        >>> obs = VehicleObservation(vehicle_id="v", distance_m=200.0, speed_mps=8.0,
        ...     speed_limit_mps=13.9, timing=None, leader_gap_m=12.0, leader_speed_mps=8.0)
        >>> GlosaCoreAdvisor(blocked_headway_s=3.0).held_back(obs)  # 12 m <= 3 s x 8 m/s
        True
        >>> GlosaCoreAdvisor().held_back(obs)
        False
        """
        h, gap, lead = self.blocked_headway_s, obs.leader_gap_m, obs.leader_speed_mps
        if h is None or gap is None or lead is None:
            return False
        return gap <= max(h * obs.speed_mps, _HELD_BACK_GAP_M) and (
            obs.speed_mps >= lead - _HELD_BACK_SLOWER_MPS
        )

    def stop_target(self, obs: VehicleObservation, limit_mps: float | None = None) -> float | None:
        """The speed from which the vehicle stops :data:`STOP_CURVE_STANDOFF_M` before
        the line at :data:`STOP_CURVE_DECEL_MPS2`, m/s, and no faster than it drives or
        the minimum advisory speed (it does not speed up towards a stop, and a vehicle
        standing in a queue can close up), for a vehicle that will not clear the line on
        green: on green, one that reaches the line later than
        :data:`STOP_CURVE_CLEAR_MARGIN_S` before the green's earliest end
        (``minEndTime``) even speeding up to ``limit_mps`` (the speed it is planned for,
        default the limit) at the options' acceleration; on yellow or red, any. ``None``
        otherwise (it clears: the driver goes), without timing or a known end of the
        green, at the line, and where the options' comfortable deceleration can no
        longer stop it there (the dilemma zone: the driver decides, as without advice).

        >>> from glosa_core.signal import MovementPhaseState as S, signal_color
        >>> from glosa_core.sumo.spat_adapter import SignalTiming
        >>> ev = lambda s, t: DecodedEvent(state=s, color=signal_color(s), end_min_s=t,
        ...                                end_max_s=t, end_likely_s=t)
        >>> red = SignalTiming(signal_group=1, events=(ev(S.STOP_AND_REMAIN, 20.0),))
        >>> obs = VehicleObservation(vehicle_id="v", distance_m=32.5, speed_mps=8.0,
        ...     speed_limit_mps=13.9, timing=red)
        >>> GlosaCoreAdvisor().stop_target(obs)  # sqrt(2 x 1.0 x 32 m)
        8.0
        >>> GlosaCoreAdvisor().stop_target(dataclasses.replace(obs, distance_m=400.0))
        8.0
        >>> GlosaCoreAdvisor().stop_target(dataclasses.replace(obs, speed_mps=0.0))
        5.0
        >>> GlosaCoreAdvisor().stop_target(dataclasses.replace(obs, distance_m=20.0))
        >>> green = SignalTiming(signal_group=1, events=(ev(S.PROTECTED_MOVEMENT_ALLOWED, 4.0),))
        >>> on_green = dataclasses.replace(obs, timing=green)
        >>> GlosaCoreAdvisor().stop_target(on_green, limit_mps=8.0)  # 4.06 s > 3.5 s
        8.0
        >>> GlosaCoreAdvisor().stop_target(on_green)  # speeding up to 13.9 m/s: 3.4 s
        """
        timing = obs.timing
        room = obs.distance_m - STOP_CURVE_STANDOFF_M
        v = obs.speed_mps
        o = self.options
        if timing is None or room <= 0.0 or v * v > 2.0 * o.decel_mps2 * room:
            return None
        now = timing.events[0] if timing.events else None
        if now is not None and now.color is SignalColor.GREEN:
            end = now.end_min_s
            if end is None:
                return None
            top = max(_planned_limit(obs, limit_mps), v)
            arrival = arrival_time_s(obs.distance_m, v, top, o.accel_mps2, o.decel_mps2)
            if arrival <= end - STOP_CURVE_CLEAR_MARGIN_S:
                return None
        return min(
            obs.speed_limit_mps,
            max(v, o.min_advisory_speed_mps),
            math.sqrt(2.0 * STOP_CURVE_DECEL_MPS2 * room),
        )

    def advise(self, observation: VehicleObservation) -> float | None:
        """The target speed of the band, m/s, or ``None`` without a band or out of range
        (with ``stop_without_band``, a vehicle shown a band before gets
        :meth:`stop_target` instead)."""
        if observation.distance_m > self.range_m:
            return None
        vid = observation.vehicle_id
        limit: float | None = None
        memory = NOT_OBSERVED
        held = self.held_back(observation)
        if self.follow_check and observation.time_s is not None:
            memory, shown_min = self.follow.get(vid, (NOT_OBSERVED, None))
            if held:
                shown_min = None  # held back by traffic: not a driver who does not follow
            memory = follow_update(memory, observation.time_s, observation.speed_mps, shown_min)
            limit = planning_limit_mps(memory, observation.speed_limit_mps)
        if self.blocked_cap and held:
            assert observation.leader_speed_mps is not None
            own = observation.speed_limit_mps if limit is None else limit
            limit = min(own, observation.leader_speed_mps + _HELD_BACK_MARGIN_MPS)
        # The timing as the vehicle's own pass of the detector extends it (for the
        # advice with the end margin it takes off again); where its plan then passes
        # from the detector to the line too slowly to be covered, the announced timing.
        seen = self.extended(observation)
        plan = self._plan(self.extended(observation, self.options.arrival_margin_end_s), limit)
        if (
            seen is not observation
            and plan is not None
            and plan[4] > self.max_gap_s - _DETECTOR_SPARE_S
        ):
            seen = observation
            plan = self._plan(observation, limit)
        if plan is None:
            self.plans.pop(vid, None)
            if self.follow_check and observation.time_s is not None:
                self.follow[vid] = (memory, None)
            if self.stop_without_band and vid in self.banded:
                return self.stop_target(seen, limit)
            return None
        if self.stop_without_band:
            self.banded.add(vid)
        advice, target, shown_min, arrival_s, pass_s, eased = plan
        if self.follow_check and observation.time_s is not None:
            self.follow[vid] = (memory, shown_min)
        if self.leader_plan and observation.time_s is not None:
            self.plans[vid] = (observation.time_s, observation.time_s + arrival_s, pass_s)
        if self.target is BandTarget.CLOSEST_TO_CURRENT:
            assert advice.min_speed_mps is not None
            assert advice.max_speed_mps is not None
            target = _closest(observation.speed_mps, advice.min_speed_mps, advice.max_speed_mps)
        if eased:
            # Planned easing off: slow towards the band no faster than that.
            assert self.ease_decel_mps2 is not None
            target = max(target, observation.speed_mps - self.ease_decel_mps2 * self.step_s)
        return target

    def _plan(
        self, observation: VehicleObservation, limit: float | None
    ) -> tuple[SpeedAdvice, float, float, float, float, bool] | None:
        # The band for the observation and what is driven on it: the advice, the target
        # speed, the lowest speed shown (for the follow check), the planned arrival at
        # the line (s from now), the pass from the detector to the line (s) and whether
        # the band is the one for easing off (ease_decel_mps2). None without a band.
        advice = None
        o = self.options
        eased = False
        if limit is None or limit >= o.min_advisory_speed_mps:
            if self.ease_decel_mps2 is not None:
                gentle = dataclasses.replace(o, decel_mps2=self.ease_decel_mps2)
                advice = glosa_core_advice(
                    observation, margin_s=self.margin_s, options=gentle, limit_mps=limit
                )
                eased = advice is not None and advice.max_speed_mps is not None
                o = gentle if eased else o
            if not eased:
                advice = glosa_core_advice(
                    observation, margin_s=self.margin_s, options=o, limit_mps=limit
                )
        if advice is None or advice.min_speed_mps is None or advice.max_speed_mps is None:
            return None
        shown_min = advice.min_speed_mps
        target = advice.advised_speed_mps
        assert target is not None  # a band has its advised speed
        arrival_s = arrival_time_s(
            observation.distance_m, observation.speed_mps, target, o.accel_mps2, o.decel_mps2
        )
        profile = None
        if self.target is BandTarget.PROFILE:
            v_lim = _planned_limit(observation, limit)
            timing = observation.timing
            queue = None if timing is None else timing.queue_length_m
            cap = self.profile_line_speed
            queued = queue is not None and queue > 0.0
            if cap is ProfileLineSpeed.ADVISED or (
                cap is ProfileLineSpeed.ADVISED_WITH_QUEUE and queued
            ):
                v_lim = min(v_lim, target)
            band_only = cap is ProfileLineSpeed.BAND_WITH_QUEUE and queued
            profile = None if band_only else self._profile(advice, observation, v_lim)
        pass_s = self.detector_pass_s(observation, profile, target)
        if profile is not None:
            arrival_s = profile.arrival_s
            # A profile cruises below the band to cross faster: that is following.
            shown_min = min(shown_min, profile.cruise_speed_mps)
            # Never above the limit, even for a car that drives faster (it slows).
            target = min(profile_speed_at_time(profile, self.step_s), observation.speed_limit_mps)
        return advice, target, shown_min, arrival_s, pass_s, eased

    def detector_pass_s(
        self, obs: VehicleObservation, profile: SpeedProfile | None, speed_mps: float
    ) -> float:
        """How long a plan takes from the detector (``detector_m``) to the line at most,
        s: the detector's distance at the lowest speed it drives there (the profile's,
        else ``speed_mps`` held, and no faster than now once past the detector); 0
        without ``detector_m``, infinite where that speed is 0.

        >>> obs = VehicleObservation(vehicle_id="v", distance_m=100.0, speed_mps=13.9,
        ...     speed_limit_mps=13.9, timing=None)
        >>> GlosaCoreAdvisor(detector_m=27.8).detector_pass_s(obs, None, 13.9)
        2.0
        >>> GlosaCoreAdvisor(detector_m=27.8).detector_pass_s(obs, None, 6.95)
        4.0
        """
        d_det = self.detector_m
        if d_det is None:
            return 0.0
        slowest = speed_mps
        if profile is not None:
            at = min(d_det, profile.start_distance_m)
            slowest = min(profile_speed_at_distance(profile, at), profile.line_speed_mps)
            if profile.cruise_from_m < d_det:
                slowest = min(slowest, profile.cruise_speed_mps)
        if obs.distance_m <= d_det:
            slowest = min(slowest, obs.speed_mps)
        return d_det / slowest if slowest > 0.0 else math.inf

    def leader_detected_s(self, obs: VehicleObservation) -> float | None:
        """When the car ahead (the observation's ``leader_id``) plans to pass the
        detector, s from now (negative: passed), by the plan it sent at this step or
        the one before (:attr:`plans`: its arrival at the line less its pass from the
        detector); ``None`` without ``leader_plan``, the observation's time, the car
        ahead or a plan of it that recent.

        >>> adv = GlosaCoreAdvisor(detector_m=27.8, leader_plan=True)
        >>> adv.plans["a"] = (100.0, 112.0, 2.0)  # at 100 s: line at 112 s, 2 s before it
        >>> obs = VehicleObservation(vehicle_id="b", distance_m=200.0, speed_mps=8.0,
        ...     speed_limit_mps=13.9, timing=None, time_s=100.5, leader_id="a")
        >>> adv.leader_detected_s(obs)
        9.5
        >>> adv.leader_detected_s(dataclasses.replace(obs, time_s=102.0)) is None  # stale
        True
        """
        now, lead = obs.time_s, obs.leader_id
        if not self.leader_plan or now is None or lead is None:
            return None
        plan = self.plans.get(lead)
        if plan is None or now - plan[0] > _PLAN_AGE_STEPS * self.step_s:
            return None
        return plan[1] - plan[2] - now

    def extended(self, obs: VehicleObservation, margin_s: float = 0.0) -> VehicleObservation:
        """The observation with every green of uncertain end (``end_min_s < end_max_s``)
        ending no earlier than the detector's distance at the limit plus ``margin_s``
        after its earliest end: the announced one, or ``max_gap_s`` after the car ahead
        passes the detector where it plans to cross in this green
        (:meth:`leader_detected_s`), whichever is later; never past the latest end
        (likelyTime no earlier than the new earliest end). The same observation without
        ``detector_m``, timing or such a green.

        >>> from glosa_core.signal import MovementPhaseState as S, signal_color
        >>> from glosa_core.sumo.spat_adapter import SignalTiming
        >>> g = DecodedEvent(state=S.PROTECTED_MOVEMENT_ALLOWED, color=SignalColor.GREEN,
        ...                  end_min_s=3.0, end_max_s=40.0, end_likely_s=3.0)
        >>> obs = VehicleObservation(vehicle_id="v", distance_m=100.0, speed_mps=13.9,
        ...     speed_limit_mps=13.9, timing=SignalTiming(signal_group=1, events=(g,)))
        >>> GlosaCoreAdvisor(detector_m=27.8).extended(obs, 2.0).timing.events[0].end_min_s
        7.0
        >>> GlosaCoreAdvisor().extended(obs) is obs
        True
        """
        d_det, timing = self.detector_m, obs.timing
        if d_det is None or timing is None:
            return obs
        after = d_det / obs.speed_limit_mps + margin_s
        detected = self.leader_detected_s(obs)
        events: list[DecodedEvent] = []
        changed = False
        start = 0.0  # when the event starts, s from now
        for ev in timing.events:
            lo, hi = ev.end_min_s, ev.end_max_s
            if ev.color is SignalColor.GREEN and lo is not None and hi is not None and hi > lo:
                base = lo
                if detected is not None and start <= detected <= hi:
                    base = max(base, detected + self.max_gap_s)  # the car ahead passes
                end = min(base + after, hi)
                likely = None if ev.end_likely_s is None else max(ev.end_likely_s, end)
                ev = dataclasses.replace(ev, end_min_s=end, end_likely_s=likely)
                changed = True
            events.append(ev)
            if lo is not None:
                start = lo
        if not changed:
            return obs
        return dataclasses.replace(obs, timing=dataclasses.replace(timing, events=tuple(events)))

    def new_approach(self, vehicle_id: str) -> None:
        """The vehicle has reached the next intersection's approach (a corridor): its
        follow memory starts afresh, one per approach as :mod:`glosa_core.follow` asks.

        >>> adv = GlosaCoreAdvisor()
        >>> adv.follow["v"] = (NOT_OBSERVED, 10.0)
        >>> adv.new_approach("v"); "v" in adv.follow
        False
        """
        self.follow.pop(vehicle_id, None)
        self.banded.discard(vehicle_id)
        self.plans.pop(vehicle_id, None)
