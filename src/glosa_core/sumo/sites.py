"""The signalized intersections of a loop run, as the roadside and the vehicle see them.

Each intersection of a scenario (:class:`~glosa_core.sumo.scenario.SignalSite`) gets, for
the run, a :class:`SiteState`:

* its MAP: an :class:`~glosa_core.mapdata.IntersectionGeometry` built from SUMO's lane
  shapes (:func:`site_geometry`), whose intersection id is the site's number and whose
  reference point is the intersection's centre (:func:`site_reference`; SUMO's origin is
  :data:`REF_POINT`, the first intersection's centre);
* its roadside SPaT (:func:`roadside_spat`): the approach's MovementState with its own
  TimeMarks, the queue the roadside counts on the approach lane, and the phase history its
  likelyTime is learned from (:class:`PhaseHistory`);
* the vehicle's decode of that SPaT (:func:`vehicle_timing`): the library's
  ``movement_timing`` trust checks and ``check_timing_consistency`` against the previous
  message of the same intersection.

A single-intersection scenario has one site with the names and the reference point the
loop always had, so its runs are unchanged.
"""

from __future__ import annotations

import dataclasses
import datetime as _dt
from typing import Final, final

from glosa_core.edition import J2735Edition
from glosa_core.frame import LocalFrame
from glosa_core.mapdata import IntersectionGeometry, IntersectionReferenceId, Position3D
from glosa_core.signal import SignalColor, signal_color
from glosa_core.spat import IntersectionState, IntersectionStatus
from glosa_core.sumo.geometry import LaneShape, intersection_geometry, lane_points_m
from glosa_core.sumo.scenario import PROGRAM_ID, SignalSite
from glosa_core.sumo.spat_adapter import (
    ProgramPhase,
    SignalTiming,
    decode_timing,
    movement_state,
    phase_state,
    predict_runs,
    queue_assist,
)
from glosa_core.timemark import seconds_of_hour
from glosa_core.timing import (
    TimingIssue,
    TimingMemory,
    check_timing_consistency,
    movement_timing,
)

__all__ = [
    "APPROACH_CONNECTION_ID",
    "APPROACH_SIGNAL_GROUP",
    "CROSS_SIGNAL_GROUP",
    "REF_POINT",
    "GreenTimer",
    "PhaseHistory",
    "SiteState",
    "moy_and_dsecond",
    "plane_frame",
    "program_phases",
    "roadside_spat",
    "site_geometry",
    "site_reference",
    "start_site",
    "vehicle_timing",
]

APPROACH_SIGNAL_GROUP: Final = 1
APPROACH_CONNECTION_ID: Final = 1  # the approach's MAP connection (its lane id)
CROSS_SIGNAL_GROUP: Final = 2
# MAP lane ids, the same in every intersection's MAP.
_APPROACH_LANE_ID: Final = 1
_EXIT_LANE_ID: Final = 2
_CROSS_IN_LANE_ID: Final = 3
_CROSS_OUT_LANE_ID: Final = 4
# Where SUMO's origin lies (any point works; the MAP needs one).
REF_POINT: Final = Position3D(lat_e7=481351000, lon_e7=115820000, elevation_dm=5200)


def plane_frame() -> LocalFrame:
    """The local frame of SUMO's plane: east-north about :data:`REF_POINT`."""
    h = REF_POINT.elevation_m
    return LocalFrame(
        lat_deg=REF_POINT.lat_deg, lon_deg=REF_POINT.lon_deg, h_m=0.0 if h is None else h
    )


def site_reference(site: SignalSite) -> tuple[Position3D, tuple[float, float]]:
    """An intersection's MAP reference point and where it lies in SUMO's plane (m).

    The centre of the intersection, rounded to the reference point's 1e-7 degrees; the
    plane position is that of the rounded point, so lanes and vehicles are measured from
    the point the MAP states. The intersection at SUMO's origin has :data:`REF_POINT`.
    """
    if site.centre_x_m == 0.0:
        return REF_POINT, (0.0, 0.0)
    frame = plane_frame()
    where = frame.from_enu(site.centre_x_m, 0.0)
    ref = Position3D(
        lat_e7=round(where.lat_deg * 1e7),
        lon_e7=round(where.lon_deg * 1e7),
        elevation_dm=REF_POINT.elevation_dm,
    )
    back = frame.to_enu(ref.lat_deg, ref.lon_deg)
    return ref, (back.east_m, back.north_m)


def site_geometry(
    sim: object,
    speed_limit_mps: float,
    site: SignalSite,
    *,
    ref_point: Position3D = REF_POINT,
    origin_m: tuple[float, float] = (0.0, 0.0),
) -> IntersectionGeometry:
    """The intersection's MAP from SUMO's lane shapes (``sim``: libsumo, started).

    The approach (lane 1, signal group 1) and the cross street (lane 3, signal group 2)
    are ingress lanes connected to their egress lanes 2 and 4; points are SUMO's, less
    ``origin_m`` (where ``ref_point`` lies in SUMO's plane); the intersection id is the
    site's number.
    """
    lane_api = sim.lane  # type: ignore[attr-defined]
    ox, oy = origin_m
    lanes = (
        (site.approach_lane, _APPROACH_LANE_ID, APPROACH_SIGNAL_GROUP, _EXIT_LANE_ID),
        (site.exit_lane, _EXIT_LANE_ID, None, None),
        (site.cross_in_lane, _CROSS_IN_LANE_ID, CROSS_SIGNAL_GROUP, _CROSS_OUT_LANE_ID),
        (site.cross_out_lane, _CROSS_OUT_LANE_ID, None, None),
    )
    shapes = []
    for sumo_lane, lane_id, signal_group, connects_to in lanes:
        pts = tuple((float(x) - ox, float(y) - oy) for x, y in lane_api.getShape(sumo_lane))
        shapes.append(
            LaneShape(
                lane_id=lane_id,
                points_m=pts,
                ingress=signal_group is not None,
                signal_group=signal_group,
                connects_to=connects_to,
            )
        )
    return intersection_geometry(
        tuple(shapes),
        ref_point=ref_point,
        speed_limit_mps=speed_limit_mps,
        intersection_id=site.number,
    )


def program_phases(sim: object, tls_id: str, link_index: int) -> tuple[ProgramPhase, ...]:
    """The active program's phases as one link of the traffic light sees them."""
    tls = sim.trafficlight  # type: ignore[attr-defined]
    program = str(tls.getProgram(tls_id))
    for logic in tls.getAllProgramLogics(tls_id):
        if str(logic.programID) != program:
            continue
        static = int(logic.type) == 0
        out = []
        for p in logic.phases:
            duration = float(p.duration)
            lo = duration if static else min(float(p.minDur), duration)
            hi = duration if static else max(float(p.maxDur), duration)
            out.append(
                ProgramPhase(
                    link_state=str(p.state)[link_index],
                    duration_s=duration,
                    min_duration_s=lo,
                    max_duration_s=hi,
                )
            )
        return tuple(out)
    raise RuntimeError(f"program {program!r} of {tls_id} not found")


class GreenTimer:
    """Durations of an approach's greens, seen from their start to their end."""

    __slots__ = ("_durations", "_previous", "_since")

    def __init__(self) -> None:
        self._durations: list[float] = []
        self._previous: SignalColor | None = None
        self._since: float | None = None

    def observe(self, color: SignalColor, now_s: float) -> None:
        """The colour at this step."""
        if color is self._previous:
            return
        if color is SignalColor.GREEN:
            self._since = now_s
        elif self._previous is SignalColor.GREEN and self._since is not None:
            self._durations.append(now_s - self._since)
        self._previous = color

    def durations_s(self) -> tuple[float, ...]:
        """The greens seen whole."""
        return tuple(self._durations[1:])  # the first green may have begun before t = 0


class PhaseHistory:
    """The roadside's likelyTime predictor: the mean duration seen so far for each phase
    (the program's nominal duration until one has been seen), within [minDur, maxDur]."""

    __slots__ = ("_current", "_phases", "_since", "_sums")

    def __init__(self, phases: tuple[ProgramPhase, ...]) -> None:
        self._phases = phases
        self._sums = [(0.0, 0) for _ in phases]
        self._current: int | None = None
        self._since = 0.0

    def observe(self, index: int, now_s: float) -> None:
        """The phase index at this step."""
        if index == self._current:
            return
        if self._current is not None and now_s > self._since:
            total, n = self._sums[self._current]
            self._sums[self._current] = (total + (now_s - self._since), n + 1)
        self._current = index
        self._since = now_s

    def likely_phases(self) -> tuple[ProgramPhase, ...]:
        """The program with each variable phase's learned likely duration."""
        out = []
        for p, (total, n) in zip(self._phases, self._sums, strict=True):
            if n == 0 or p.min_duration_s == p.max_duration_s:
                out.append(p)
                continue
            mean = min(max(total / n, p.min_duration_s), p.max_duration_s)
            out.append(dataclasses.replace(p, duration_s=mean))
        return tuple(out)


@final
class SiteState:
    """One signalized intersection during a run: its MAP, its program as the approach
    sees it, the roadside's phase history, and what the vehicles last decoded.

    ``color`` is the approach's colour at the current step, ``timing`` the timing the
    vehicles on the approach decoded this step (``None``: nobody on it, or not trusted),
    ``memory`` the previous message for the consistency check.
    """

    __slots__ = (
        "approach_length_m",
        "color",
        "geometry",
        "greens",
        "history",
        "link_index",
        "memory",
        "origin_m",
        "phases",
        "points_m",
        "site",
        "timing",
    )

    def __init__(
        self,
        site: SignalSite,
        link_index: int,
        geometry: IntersectionGeometry,
        origin_m: tuple[float, float],
        approach_length_m: float,
        phases: tuple[ProgramPhase, ...],
    ) -> None:
        self.site = site
        self.link_index = link_index
        self.geometry = geometry
        self.origin_m = origin_m
        approach = geometry.lane(_APPROACH_LANE_ID)
        assert approach is not None
        self.points_m = lane_points_m(approach)
        self.approach_length_m = approach_length_m
        self.phases = phases
        self.history = PhaseHistory(phases)
        self.greens = GreenTimer()
        self.memory: TimingMemory | None = None
        self.color = SignalColor.UNKNOWN
        self.timing: SignalTiming | None = None

    def observe(self, sim: object, now_s: float) -> SignalColor:
        """Read this step's phase and colour from SUMO; returns the colour."""
        tls = sim.trafficlight  # type: ignore[attr-defined]
        tls_id = self.site.tls_id
        self.history.observe(int(tls.getPhase(tls_id)), now_s)
        state = str(tls.getRedYellowGreenState(tls_id))[self.link_index]
        self.color = signal_color(phase_state(state))
        self.greens.observe(self.color, now_s)
        return self.color


def start_site(sim: object, site: SignalSite, speed_limit_mps: float) -> SiteState:
    """Switch the site's traffic light to the scenario's program and read its MAP and
    phases (``sim``: libsumo, started)."""
    tls = sim.trafficlight  # type: ignore[attr-defined]
    tls.setProgram(site.tls_id, PROGRAM_ID)
    link_index = next(
        i
        for i, links in enumerate(tls.getControlledLinks(site.tls_id))
        if links and str(links[0][0]) == site.approach_lane
    )
    ref_point, origin = site_reference(site)
    geometry = site_geometry(sim, speed_limit_mps, site, ref_point=ref_point, origin_m=origin)
    length = float(sim.lane.getLength(site.approach_lane))  # type: ignore[attr-defined]
    return SiteState(
        site, link_index, geometry, origin, length, program_phases(sim, site.tls_id, link_index)
    )


def roadside_spat(
    sim: object,
    state: SiteState,
    now_sim_s: float,
    *,
    start_unix_s: float,
    edition: J2735Edition,
    actuated: bool,
) -> IntersectionState:
    """What the site's roadside unit sends at this step: the approach's MovementState with
    TimeMarks (from the learned phases), the halting vehicles on the approach as its
    queueLength, and the message time as moy and timeStamp."""
    tls = sim.trafficlight  # type: ignore[attr-defined]
    tls_id = state.site.tls_id
    to_switch = max(0.0, float(tls.getNextSwitch(tls_id)) - now_sim_s)
    runs = predict_runs(
        state.history.likely_phases(),
        int(tls.getPhase(tls_id)),
        time_to_switch_s=to_switch,
        spent_s=max(0.0, float(tls.getSpentDuration(tls_id))),
        count=8,
    )
    unix_s = start_unix_s + now_sim_s
    # Stop-bar detection: the halting vehicles on the approach as its queueLength.
    halting = int(sim.lane.getLastStepHaltingNumber(state.site.approach_lane))  # type: ignore[attr-defined]
    movement = movement_state(
        runs,
        seconds_of_hour(unix_s),
        signal_group=APPROACH_SIGNAL_GROUP,
        edition=edition,
        maneuver_assist=(queue_assist(APPROACH_CONNECTION_ID, halting),),
    )
    moy, timestamp_ms = moy_and_dsecond(unix_s)
    return IntersectionState(
        id=IntersectionReferenceId(id=state.site.number),
        revision=1,
        status=IntersectionStatus.TRAFFIC_DEPENDENT_OPERATION
        if actuated
        else IntersectionStatus.FIXED_TIME_OPERATION,
        states=(movement,),
        moy=moy,
        timestamp_ms=timestamp_ms,
    )


def moy_and_dsecond(unix_s: float) -> tuple[int, int]:
    """DE_MinuteOfTheYear and DE_DSecond (ms in the minute) of a UNIX time (UTC).

    >>> moy_and_dsecond(1780300500.0)  # 2026-06-01T07:55:00Z
    (217915, 0)
    """
    t = _dt.datetime.fromtimestamp(unix_s, tz=_dt.UTC)
    year_start = _dt.datetime(t.year, 1, 1, tzinfo=_dt.UTC)
    since_s = unix_s - year_start.timestamp()
    minute = int(since_s // 60.0)
    return minute, min(59999, round((since_s - 60.0 * minute) * 1000.0))


def vehicle_timing(
    spat: IntersectionState,
    now_unix_s: float,
    edition: J2735Edition,
    previous: TimingMemory | None,
) -> tuple[SignalTiming | None, TimingMemory | None, TimingIssue]:
    """What the vehicle makes of the SPaT: the library's ``movement_timing`` (message
    time, trust checks) and its consistency check against the previous message; the
    per-event end times for the advisor from the same TimeMarks. The timing is ``None``
    when it is not trusted."""
    mt = movement_timing(
        spat,
        APPROACH_SIGNAL_GROUP,
        at_unix_s=now_unix_s,
        receive_unix_s=now_unix_s,
        edition=edition,
    )
    if mt is None:
        return None, previous, TimingIssue.SIGNAL_GROUP_ABSENT
    issue = mt.issue
    if issue is TimingIssue.NONE:
        issue = check_timing_consistency(previous, mt)
    memory = TimingMemory(
        state=mt.state,
        message_unix_s=mt.message_unix_s,
        min_end_unix_s=mt.min_end_unix_s,
        max_end_unix_s=mt.max_end_unix_s,
    )
    if issue is not TimingIssue.NONE:
        return None, memory, issue
    movement = spat.movement(APPROACH_SIGNAL_GROUP)
    assert movement is not None  # movement_timing found it
    timing = decode_timing(
        movement,
        seconds_of_hour(mt.message_unix_s),
        edition=edition,
        connection_id=APPROACH_CONNECTION_ID,
    )
    return timing, memory, issue
