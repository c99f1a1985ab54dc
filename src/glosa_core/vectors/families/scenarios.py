"""Scenario vectors for :func:`glosa_core.app.evaluate` (file ``scenarios.v1.json``, pure).

Each case is a stream: MAPs and SPaTs with their receive times, and fixes that name the
messages held at each (:mod:`glosa_core.vectors.replay`); its ``expected`` is glosa_core's
per-fix output, one column per field. The cases cover every :class:`~glosa_core.app.Reason`
(a test checks it), the lane and band hysteresis, message age, clock skew and order, the
trust checks across phases, yellow learning, two MAPs and a new MAP revision, both
editions, the paper's five scenarios (:mod:`glosa_core.sim.scenarios`, every 5th step) and,
where the caller passes them, the shipped 12110 MAP and 12111 SPaT captures.

Every case writes the AppConfig fields its meaning depends on (:data:`BASE_CONFIG`, plus
its own), so a change of a default does not silently change what a case tests.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Final, final

from glosa_core.edition import J2735Edition
from glosa_core.errors import InvalidInputError
from glosa_core.frame import LocalFrame
from glosa_core.geometry import compile_intersection
from glosa_core.mapdata import (
    AllowedManeuvers,
    Connection,
    IntersectionGeometry,
    IntersectionReferenceId,
    Lane,
    LaneDirection,
    MapData,
    Node,
    Position3D,
)
from glosa_core.signal import MovementPhaseState
from glosa_core.spat import (
    IntersectionState,
    IntersectionStatus,
    MovementEvent,
    MovementState,
    Spat,
    TimeChangeDetails,
)
from glosa_core.timemark import encode_time_mark, seconds_of_hour
from glosa_core.vectors.families._common import Builder, field_spec
from glosa_core.vectors.families.maps import REF
from glosa_core.vectors.model import FieldSpec, JsonObject, JsonValue
from glosa_core.vectors.reference import geometry_to_json
from glosa_core.vectors.replay import spat_to_json

__all__ = ["BASE_CONFIG", "FIELDS", "build", "build_captures"]

FIELDS: Final[dict[str, FieldSpec]] = {
    "reason": field_spec("-", "per fix: the Reason code (glosa_core.app.Reason value)"),
    "intersection_id": field_spec("-", "per fix: IntersectionReferenceID id of the approach"),
    "lane_id": field_spec("-", "per fix: the held ingress lane"),
    "signal_group": field_spec("-", "per fix: the lane's signal group"),
    "color": field_spec("-", 'per fix: SignalColor value ("green", "yellow", "red", ...)'),
    "remaining_s": field_spec(
        "s", "per fix: until the phase's minEndTime (negative once passed)", minus_one=False
    ),
    "distance_m": field_spec("m", "per fix: along the lane to the stop line"),
    "warning": field_spec("-", "per fix: the RLVW warning (false when not applicable)"),
    "coasting": field_spec(
        "-", "per fix: true where the held lane is coasted (dead reckoning on a missed fix)"
    ),
    "approach_state": field_spec("-", "per fix: ApproachState 1..4 (4: no recommendation)"),
    "min_speed_mps": field_spec("m/s", "per fix: lower bound of the advised band"),
    "max_speed_mps": field_spec("m/s", "per fix: upper bound of the advised band"),
    "time_to_green_s": field_spec("s", "per fix: until the next green"),
}

BASE_CONFIG: Final[JsonObject] = {
    "edition": "2016",
    "max_spat_age_s": 1.0,
    "max_map_age_s": 30.0,
    "max_clock_skew_s": 1.0,
    "past_tolerance_s": 60.0,
    "monotonic_slack_s": 0.1,
    "yellow_s": 3.0,
    "speed_limit_mps": None,
    "lane_acquire_fixes": 3,
    "lane_switch_fixes": 5,
    "lane_switch_margin_m": 0.5,
    "lane_drop_fixes": 5,
    "lane_hold_width_factor": 2.0,
    "lane_coast_fixes": 4,
    "lane_coast_max_s": 1.0,
    "band_widen_rate_mps_per_s": 1.0,
    "width_factor": 1.0,
    "heading_tolerance_deg": 45.0,
}
"""The AppConfig fields every scenario case writes (its own settings override them)."""

T0: Final = 1765810790.0  # 2025-12-15T14:59:50Z: ten seconds before the top of an hour
GREEN, YELLOW, RED = 6, 8, 3
_FIXED: Final = int(IntersectionStatus.FIXED_TIME_OPERATION)
_IN: Final = LaneDirection.INGRESS_PATH
_OUT: Final = LaneDirection.EGRESS_PATH
_S: Final = AllowedManeuvers.STRAIGHT
SPEED_LIMIT_002MPS: Final = 695  # 13.9 m/s vehicleMaxSpeed


def _geometry(ident: int, ref: Position3D, lane_base: int) -> IntersectionGeometry:
    """West leg: ingress lanes +1 (y = -1.83 m, group 2) and +2 (y = -5.49 m, group 4),
    from x = -10 m to -210 m; east leg: egress lane +3; north leg: ingress lane +5
    (southbound, x = -1.83 m) whose connection has no signal group."""
    xy = Node.xy
    b = lane_base
    lanes = (
        Lane(
            lane_id=b + 1,
            direction=_IN,
            nodes=(xy(-1000, -183), xy(-20000, 0)),
            connections=(Connection(connecting_lane_id=b + 3, signal_group=2, maneuver=_S),),
        ),
        Lane(
            lane_id=b + 2,
            direction=_IN,
            nodes=(xy(-1000, -549), xy(-20000, 0)),
            connections=(Connection(connecting_lane_id=b + 3, signal_group=4, maneuver=_S),),
        ),
        Lane(lane_id=b + 3, direction=_OUT, nodes=(xy(1000, -183), xy(20000, 0))),
        Lane(
            lane_id=b + 5,
            direction=_IN,
            nodes=(xy(-183, 1000), xy(0, 20000)),
            connections=(Connection(connecting_lane_id=b + 3, maneuver=AllowedManeuvers.LEFT),),
        ),
    )
    return IntersectionGeometry(
        id=IntersectionReferenceId(id=ident),
        revision=0,
        ref_point=ref,
        lanes=lanes,
        lane_width_cm=366,
    )


_REF2: Final = Position3D(lat_e7=REF.lat_e7, lon_e7=REF.lon_e7 + 35000, elevation_dm=16770)


@functools.cache
def _s1_frame() -> LocalFrame:
    """The local frame of map s1 (fix positions are given in it)."""
    return compile_intersection(_geometry(9101, REF, 0)).frame


def _maps() -> dict[str, IntersectionGeometry]:
    return {
        "s1": _geometry(9101, REF, 0),
        "s1-renumbered": _geometry(9101, REF, 10),
        "s2": _geometry(9102, _REF2, 0),
    }


@final
@dataclass(frozen=True, slots=True)
class Mark:
    """A raw TimeMark written as is (an invalid or sentinel value)."""

    ds: int


When = float | Mark | None


@final
@dataclass(frozen=True, slots=True)
class Ev:
    """One MovementEvent: phase code and UNIX end times (``Mark`` for raw marks);
    ``max_end`` defaults to ``min_end``; ``timed`` false sends no TimeChangeDetails."""

    state: int
    min_end: When = None
    max_end: When | str = "same"
    start: When = None
    likely: When = None
    confidence: int | None = None
    timed: bool = True


Groups = Mapping[int, Sequence[Ev]]
"""Signal group -> its MovementEvents (current first)."""


def _mark(when: When, stamped: float, edition: J2735Edition) -> int | None:
    if when is None:
        return None
    if isinstance(when, Mark):
        return when.ds
    return encode_time_mark(when - stamped, seconds_of_hour(stamped), edition=edition)


def _event(ev: Ev, stamped: float, edition: J2735Edition) -> MovementEvent:
    if not ev.timed:
        return MovementEvent(state=MovementPhaseState(ev.state))
    max_end = ev.min_end if ev.max_end == "same" else ev.max_end
    assert not isinstance(max_end, str)
    min_end = _mark(ev.min_end, stamped, edition)
    return MovementEvent(
        state=MovementPhaseState(ev.state),
        timing=TimeChangeDetails(
            min_end_ds=36001 if min_end is None else min_end,
            start_ds=_mark(ev.start, stamped, edition),
            max_end_ds=_mark(max_end, stamped, edition),
            likely_ds=_mark(ev.likely, stamped, edition),
            confidence=ev.confidence,
        ),
    )


def _clock(unix_s: float) -> tuple[int, int]:
    from glosa_core.sim.controller import spat_clock_fields

    return spat_clock_fields(unix_s)


def spat_message(
    stamped: float,
    groups: Groups,
    *,
    edition: J2735Edition = J2735Edition.J2735_2016,
    intersection: int = 9101,
    status: int = _FIXED,
    timestamp_ms: int | None = None,
) -> Spat:
    """A SPaT stamped at ``stamped`` (UNIX s): moy and timeStamp from it (or the given
    timeStamp), one MovementState per signal group."""
    moy, ms = _clock(stamped)
    states = tuple(
        MovementState(signal_group=g, events=tuple(_event(e, stamped, edition) for e in evs))
        for g, evs in groups.items()
    )
    ist = IntersectionState(
        id=IntersectionReferenceId(id=intersection),
        revision=0,
        status=IntersectionStatus(status),
        states=states,
        moy=moy,
        timestamp_ms=ms if timestamp_ms is None else timestamp_ms,
    )
    return Spat(intersections=(ist,))


@final
@dataclass(slots=True, kw_only=True)
class Stream:
    """The messages and fixes of one case, as they are added (a local accumulator)."""

    frame: LocalFrame = field(default_factory=_s1_frame)
    maps: list[JsonObject] = field(default_factory=list)
    spats: list[JsonObject] = field(default_factory=list)
    spat_rx: list[tuple[float, int]] = field(default_factory=list)  # (receive, intersection)
    fixes: list[JsonObject] = field(default_factory=list)

    def add_map(
        self, name: str, receive: float, *, revision: int = 0, region: int | None = None
    ) -> int:
        self.maps.append(
            {
                "map": name,
                "region": region,
                "revision": revision,
                "vehicle_max_speed_002mps": SPEED_LIMIT_002MPS,
                "receive_unix_s": receive,
            }
        )
        return len(self.maps) - 1

    def add_spat(self, spat: Spat, receive: float) -> int:
        self.spats.append(spat_to_json(spat, receive))
        self.spat_rx.append((receive, spat.intersections[0].id.id))
        return len(self.spats) - 1

    def fix(
        self,
        t: float,
        east_m: float,
        north_m: float,
        speed_mps: float,
        *,
        heading_deg: float | None = 90.0,
        maps: Sequence[int] | None = None,
        spats: Sequence[int] | None = None,
    ) -> None:
        """A fix at local (east, north) of map s1's frame. Held by default: every MAP
        received by ``t``, and the last SPaT received by ``t`` per intersection."""
        g = self.frame.from_enu(east_m, north_m, 0.0)
        if maps is None:
            maps = [k for k, m in enumerate(self.maps) if _num(m["receive_unix_s"]) <= t]
        if spats is None:
            last: dict[int, int] = {}
            for k, (rx, ident) in enumerate(self.spat_rx):
                if rx <= t:
                    last[ident] = k
            spats = sorted(last.values())
        self.fixes.append(
            {
                "time_unix_s": t,
                "lat_deg": g.lat_deg,
                "lon_deg": g.lon_deg,
                "speed_mps": speed_mps,
                "heading_deg": heading_deg,
                "elevation_m": None,
                "maps": list(maps),
                "spats": list(spats),
            }
        )

    def inputs(self, **config: JsonValue) -> JsonObject:
        return {
            "maps": list(self.maps),
            "spats": list(self.spats),
            "fixes": list(self.fixes),
            "config": {**BASE_CONFIG, **config},
        }


def _num(value: JsonValue) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise InvalidInputError("receive_unix_s", "a number", value)
    return float(value)


def _red_until(end: float) -> Groups:
    return {2: (Ev(RED, end), Ev(GREEN, end + 20.0, start=end)), 4: (Ev(GREEN, end),)}


# ---------------------------------------------------------------------------------------
# The cases
# ---------------------------------------------------------------------------------------


def _lane_cases(b: Builder) -> None:
    s = Stream()
    s.add_map("s1", T0 - 0.5)
    groups = _red_until(T0 + 25.0)
    s.add_spat(spat_message(T0 - 0.04, groups), T0 - 0.02)
    s.fix(T0, -80.0, 40.0, 10.0)  # off every lane: no-lane
    for k in range(1, 30):
        t = T0 + 0.1 * k
        x = -80.0 + k
        # thirty metres north of the lanes: lane_drop_fixes - 1 misses (held), then
        # lane_drop_fixes misses (dropped)
        off = 8 <= k <= 11 or 15 <= k <= 19
        s.add_spat(spat_message(t - 0.04, groups), t - 0.02)
        s.fix(t, x, 30.0 if off else -1.83, 10.0)
    b.add(
        "lane-acquire-hold-drop",
        "no lane, lane-acquiring for 2 fixes, held; 4 fixes off the lanes (no-lane), back:"
        " still held; 5 off: dropped after lane_drop_fixes, acquired again",
        "evaluate",
        s.inputs(),
    )

    s = Stream()
    s.add_map("s1", T0 - 0.5)
    for k in range(28):
        t = T0 + 0.1 * k
        y = -1.83 if k < 5 else (-3.9 if k < 13 else (-5.2 if k < 18 else -2.0))
        s.add_spat(spat_message(t - 0.04, groups), t - 0.02)
        s.fix(t, -90.0 + k, y, 10.0)
    b.add(
        "lane-hold-and-switch",
        "lane 1 held; 8 fixes nearer lane 2 but within lane 1's half width + margin (held),"
        " then outside it: switch to lane 2 (group 4); back nearer lane 1: switch back after"
        " lane_switch_fixes",
        "evaluate",
        s.inputs(),
    )

    s = Stream()
    s.add_map("s1", T0 - 0.5)
    s.add_spat(spat_message(T0 - 0.04, groups), T0 - 0.02)
    for k in range(4):
        s.fix(T0 + 0.1 * k, -60.0 + k, -3.66, 10.0)
    for k in range(4):
        s.fix(T0 + 0.4 + 0.1 * k, -1.83, 60.0 - k, 10.0, heading_deg=180.0)
    b.add(
        "ambiguous-and-no-signal-group",
        "between lanes 1 and 2 (both within 1.5 widths): ambiguous-lane; southbound lane 5,"
        " whose connection has no signal group: no-signal-group",
        "evaluate",
        s.inputs(width_factor=1.5),
    )

    s = Stream()
    for k in range(3):
        s.fix(T0 + 0.1 * k, -60.0 + k, -1.83, 10.0)
    s.add_map("s1", T0 + 0.25)
    for k in range(3, 12):
        t = T0 + 0.1 * k
        s.add_spat(spat_message(t - 0.04, groups), t - 0.02)
        s.fix(t, -60.0 + k, -1.83, 10.0)
    s.fix(T0 + 3.5, -40.0, -1.83, 10.0, spats=[len(s.spats) - 1])
    b.add(
        "map-arrives-and-goes-stale",
        "no MAP held: no-map; a MAP arrives: acquiring, ok; not refreshed for max_map_age_s:"
        " map-stale",
        "evaluate",
        s.inputs(max_map_age_s=3.0, max_spat_age_s=5.0),
    )


def _spat_cases(b: Builder) -> None:
    s = Stream()
    s.add_map("s1", T0 - 0.5)
    groups = _red_until(T0 + 25.0)

    def at(k: int) -> float:
        return T0 + 0.1 * k

    def fix(k: int, spats: list[int]) -> None:
        s.fix(at(k), -80.0 + k, -1.83, 10.0, spats=spats)

    def sp(
        stamped: float, receive: float, *, intersection: int = 9101, timestamp_ms: int | None = None
    ) -> int:
        spat = spat_message(stamped, groups, intersection=intersection, timestamp_ms=timestamp_ms)
        return s.add_spat(spat, receive)

    fix(0, [])
    fix(1, [])
    fix(2, [])  # held, nothing received: spat-not-received-yet
    fix(3, [sp(at(3) - 0.04, at(3) - 0.02, intersection=9999)])  # another intersection
    fix(4, [sp(at(4) - 0.04, at(4) + 2.0)])  # received 2 s after the fix
    fix(5, [sp(at(5) - 0.04, at(5) - 0.02)])  # ok
    fix(6, [sp(at(6) - 0.04, at(6) - 0.02, timestamp_ms=61000)])  # reserved timeStamp
    fix(7, [sp(at(7) - 1.5, at(7) - 1.48)])  # 1.5 s old: stale
    fix(8, [sp(at(5) - 0.2, at(8) - 0.02)])  # older than the one used at fix 5
    fix(9, [sp(at(9) - 0.04, at(9) - 0.02)])  # ok
    fix(10, [sp(at(10) + 0.8, at(10) - 0.02)])  # 0.8 s "from the future": accepted
    fix(11, [sp(at(11) + 1.5, at(11) - 0.02)])  # 1.5 s: from the future
    fix(20, [sp(at(20) - 0.04, at(20) - 0.02)])  # ok again
    b.add(
        "spat-age-skew-order",
        "no SPaT, another intersection's, received after the fix, ok, reserved timeStamp,"
        " stale, out of order, ok, 0.8 s ahead (accepted), 1.5 s ahead (from the future), ok",
        "evaluate",
        s.inputs(),
    )


def _timing_cases(b: Builder) -> None:
    s = Stream()
    s.add_map("s1", T0 - 0.5)
    end = T0 + 25.0
    ok = _red_until(end)
    variants: list[tuple[Groups, int]] = [
        (ok, _FIXED),
        ({2: (Ev(RED, timed=False),)}, _FIXED),  # no-timing
        ({2: (Ev(RED, Mark(36001)),)}, _FIXED),  # end-time-unknown
        ({2: (Ev(RED, Mark(36000)),)}, _FIXED),  # end-time-indefinite (2016)
        ({2: (Ev(RED, T0 - 1.0),)}, _FIXED),  # end-time-passed
        ({2: (Ev(RED, end, end - 2.0),)}, _FIXED),  # max-end-before-min-end
        ({2: (Ev(RED, end, end + 2.0, likely=end + 5.0, confidence=10),)}, _FIXED),
        ({2: (Ev(YELLOW, T0 + 3.0, T0 + 4.0),)}, _FIXED),  # yellow-min-max-differ
        (ok, int(IntersectionStatus.FAILURE_FLASH)),  # signal-not-normal
        (ok, int(IntersectionStatus.MANUAL_CONTROL_IS_ENABLED)),  # timing-overridden
        (ok, int(IntersectionStatus.NO_VALID_MAP_IS_AVAILABLE_AT_THIS_TIME)),  # map-invalid
        (ok, int(IntersectionStatus.NO_VALID_SPAT_IS_AVAILABLE_AT_THIS_TIME)),  # spat-invalid
        ({2: (Ev(1, end),)}, _FIXED),  # dark: not-timed
        ({2: (Ev(RED, Mark(36005)),)}, _FIXED),  # 36002..36009 refused in 2016
        (ok, _FIXED),
        ({4: (Ev(GREEN, end),)}, _FIXED),  # signal-group-absent
        (ok, _FIXED),
    ]
    for k in range(3):
        t = T0 + 0.1 * k
        s.add_spat(spat_message(t - 0.04, ok), t - 0.02)
        s.fix(t, -80.0 + k, -1.83, 10.0)
    for j, (groups, status) in enumerate(variants):
        t = T0 + 0.3 + 0.1 * j
        s.add_spat(spat_message(t - 0.04, groups, status=status), t - 0.02)
        s.fix(t, -77.0 + j, -1.83, 10.0)
    b.add(
        "timing-checks",
        "one fix per check of the movement's own timing and the intersection status, ok"
        " between: no-timing .. invalid-time-mark, signal-group-absent",
        "evaluate",
        s.inputs(),
    )


Plans = Sequence[tuple[float, Groups]]


def _trust_case(b: Builder, name: str, description: str, phases: Plans, n: int) -> None:
    """Fixes at 5 Hz; each fix's SPaT is the last phase plan whose start is reached."""
    s = Stream()
    s.add_map("s1", T0 - 0.5)
    for k in range(n):
        t = T0 + 0.2 * k
        plan = [g for start, g in phases if start <= t][-1]
        s.add_spat(spat_message(t - 0.04, plan), t - 0.02)
        s.fix(t, -100.0 + 0.5 * k, -1.83, 2.5)
    b.add(name, description, "evaluate", s.inputs(max_spat_age_s=1.0))


def _trust_cases(b: Builder) -> None:
    red3 = {2: (Ev(RED, T0 + 3.0), Ev(GREEN, T0 + 20.0, start=T0 + 3.0))}
    _trust_case(
        b,
        "min-end-moved-earlier",
        "red promised until T0+3 s, then until T0+2 s: min-end-moved-earlier, untrusted until"
        " every promise expired, then the green is trusted",
        [
            (T0, red3),
            (T0 + 1.0, {2: (Ev(RED, T0 + 2.0), Ev(GREEN, T0 + 20.0, start=T0 + 2.0))}),
            (T0 + 2.0, {2: (Ev(GREEN, T0 + 20.0),)}),
        ],
        30,
    )
    _trust_case(
        b,
        "max-end-moved-later",
        "red with maxEnd T0+4 s, then maxEnd T0+6 s: max-end-moved-later, untrusted until it"
        " expires",
        [
            (T0, {2: (Ev(RED, T0 + 2.0, T0 + 4.0),)}),
            (T0 + 1.0, {2: (Ev(RED, T0 + 2.0, T0 + 6.0),)}),
            (T0 + 2.2, {2: (Ev(RED, T0 + 5.0, T0 + 6.0),)}),
            (T0 + 6.0, {2: (Ev(GREEN, T0 + 25.0),)}),
        ],
        40,
    )
    _trust_case(
        b,
        "phase-changed-before-min-end",
        "red until T0+3 s, green at T0+1 s: phase-changed-before-min-end, then"
        " untrusted-after-contradiction until the green's promises too have expired",
        [
            (T0, red3),
            (T0 + 1.0, {2: (Ev(GREEN, T0 + 4.0), Ev(YELLOW, T0 + 7.0, start=T0 + 4.0))}),
            (T0 + 4.0, {2: (Ev(YELLOW, T0 + 7.0),)}),
            (T0 + 7.0, {2: (Ev(RED, T0 + 20.0),)}),
        ],
        45,
    )
    # Two held states of one intersection: same message time, other content; then a late
    # older state whose promise the newest broke.
    s = Stream()
    s.add_map("s1", T0 - 0.5)
    red = _red_until(T0 + 25.0)
    for k in range(6):
        t = T0 + 0.1 * k
        first = s.add_spat(spat_message(t - 0.04, red), t - 0.02)
        spats = [first]
        if k == 4:
            spats.append(s.add_spat(spat_message(t - 0.04, _red_until(T0 + 23.0)), t - 0.01))
        s.fix(t, -80.0 + k, -1.83, 10.0, spats=spats)
    s2 = Stream()
    s2.add_map("s1", T0 - 0.5)
    for k in range(6):
        t = T0 + 0.1 * k
        spats = [s2.add_spat(spat_message(t - 0.04, red), t - 0.02)]
        if k == 5:
            spats = [s2.add_spat(spat_message(t - 0.3, _red_until(T0 + 28.0)), t - 0.01)]
        s2.fix(t, -80.0 + k, -1.83, 10.0, spats=spats)
    b.add(
        "spat-conflict-same-time",
        "two SPaTs with one message time and other end times held together: spat-conflict",
        "evaluate",
        s.inputs(),
    )
    b.add(
        "spat-conflict-late-older",
        "a late, older SPaT whose minEnd the trusted newer one broke: spat-conflict",
        "evaluate",
        s2.inputs(),
    )


def _yellow_and_band_cases(b: Builder) -> None:
    # Yellow learning: yellow_s null; a 3.5 s yellow is seen, then red, then green.
    s = Stream()
    s.add_map("s1", T0 - 0.5)
    plans = [
        (T0, {2: (Ev(YELLOW, T0 + 3.5), Ev(RED, T0 + 8.0, start=T0 + 3.5))}),
        (T0 + 3.5, {2: (Ev(RED, T0 + 8.0), Ev(GREEN, T0 + 12.0, start=T0 + 8.0))}),
        (T0 + 8.0, {2: (Ev(GREEN, T0 + 12.0), Ev(YELLOW, T0 + 15.5, start=T0 + 12.0))}),
    ]
    for k in range(26):
        t = T0 + 0.5 * k
        plan = [g for start, g in plans if start <= t][-1]
        s.add_spat(spat_message(t - 0.04, plan), t - 0.02)
        s.fix(t, -150.0 + 10.0 * 0.5 * k, -1.83, 10.0)
    b.add(
        "yellow-learning",
        "yellow_s null: learned from the first yellow seen; in the green 2 s short of the"
        " line's reach it decides the warning (none with the learned yellow, one with 0 s)",
        "evaluate",
        s.inputs(yellow_s=None, max_spat_age_s=1.0),
    )
    # Band hysteresis: a red ending at T0+8 s, the vehicle slowing and speeding up.
    s = Stream()
    s.add_map("s1", T0 - 0.5)
    groups = {2: (Ev(RED, T0 + 12.0), Ev(GREEN, T0 + 30.0, start=T0 + 12.0))}
    x, v = -120.0, 13.0
    for k in range(40):
        t = T0 + 0.2 * k
        s.add_spat(spat_message(t - 0.04, groups), t - 0.02)
        s.fix(t, x, -1.83, v)
        a = -3.0 if k < 20 else 2.0
        v = min(13.0, max(2.0, v + a * 0.2))
        x += v * 0.2
    b.add(
        "band-hysteresis",
        "GLOSA on red while braking to 2 m/s and speeding up: the maximum widens by at most"
        " band_widen_rate_mps_per_s per s, narrows at once",
        "evaluate",
        s.inputs(band_widen_rate_mps_per_s=0.5),
    )


def _map_cases(b: Builder) -> None:
    s = Stream()
    s.add_map("s1", T0 - 0.5)
    s.add_map("s2", T0 - 0.4)
    groups = _red_until(T0 + 6.0)
    groups2 = {2: (Ev(GREEN, T0 + 30.0),)}
    for k in range(40):
        t = T0 + 0.5 * k
        if k == 4:
            s.add_map("s1-renumbered", t - 0.2, revision=1)
        s.add_spat(spat_message(t - 0.04, groups), t - 0.02)
        s.add_spat(spat_message(t - 0.04, groups2, intersection=9102), t - 0.02)
        s.fix(t, -80.0 + 5.0 * k, -1.83, 10.0)
    b.add(
        "two-maps-and-a-new-revision",
        "MAPs 9101 and 9102 held; 9101 revision 1 renumbers its lanes (re-acquired as lane"
        " 11); past 9101's stop line the vehicle reaches 9102's lane 1",
        "evaluate",
        s.inputs(lane_drop_fixes=2),
    )


def _edition_cases(b: Builder) -> None:
    for edition in (J2735Edition.J2735_2016, J2735Edition.J2735_2023):
        s = Stream()
        s.add_map("s1", T0 - 0.5)
        groups = {2: (Ev(RED, T0 + 14.0), Ev(GREEN, T0 + 40.0, start=T0 + 14.0))}
        for k in range(30):
            t = T0 + 0.5 * k
            s.add_spat(spat_message(t - 0.04, groups, edition=edition), t - 0.02)
            s.fix(t, -150.0 + 4.0 * k, -1.83, 8.0)
        b.add(
            f"edition-{edition.value}-top-of-hour",
            f"{edition.value} TimeMarks across the top of the hour (red ends 4 s after it)",
            "evaluate",
            s.inputs(edition=edition.value),
        )


def _paper_cases(b: Builder) -> None:
    """The demo's five scenarios, every 5th step (2 Hz), on the example MAP."""
    from glosa_core.sim.example import example_intersection
    from glosa_core.sim.scenarios import (
        MAP_PERIOD_S,
        SCENARIOS,
        SPAT_LATENCY_S,
        SPAT_STAMP_BEFORE_FIX_S,
        YELLOW_S,
        run_scenario,
    )

    compiled = example_intersection()
    b.maps["example"] = geometry_to_json(compiled.geometry)
    for sc in SCENARIOS:
        run = run_scenario(sc)
        controller = sc.controller(run.start_unix_s)
        s = Stream(frame=compiled.frame)
        map_index: dict[float, int] = {}
        for step in run.steps[::5]:
            now = step.fix.time_unix_s
            t = now - run.start_unix_s
            rx = run.start_unix_s + math.floor(t / MAP_PERIOD_S + 1e-9) * MAP_PERIOD_S
            if rx not in map_index:
                map_index[rx] = len(s.maps)
                s.maps.append(
                    {
                        "map": "example",
                        "region": None,
                        "revision": 0,
                        "vehicle_max_speed_002mps": None,
                        "receive_unix_s": rx,
                    }
                )
            stamped = now - SPAT_STAMP_BEFORE_FIX_S
            k = s.add_spat(controller.spat_at(stamped), stamped + SPAT_LATENCY_S)
            s.fixes.append(
                {
                    "time_unix_s": now,
                    "lat_deg": step.fix.lat_deg,
                    "lon_deg": step.fix.lon_deg,
                    "speed_mps": step.fix.speed_mps,
                    "heading_deg": step.fix.heading_deg,
                    "elevation_m": step.fix.elevation_m,
                    "maps": [map_index[rx]],
                    "spats": [k],
                }
            )
        b.add(
            f"paper-{sc.name}",
            f"the paper's {sc.title} scenario (docs/demo.md), every 5th step of the 10 Hz run",
            "evaluate",
            s.inputs(yellow_s=YELLOW_S, max_map_age_s=30.0),
        )


def build(b: Builder) -> None:
    """Add every scenario case (the captures' case is :func:`build_captures`)."""
    for name, geometry in _maps().items():
        b.maps[name] = geometry_to_json(geometry)
    _lane_cases(b)
    _spat_cases(b)
    _timing_cases(b)
    _trust_cases(b)
    _yellow_and_band_cases(b)
    _map_cases(b)
    _edition_cases(b)
    _paper_cases(b)


def build_captures(b: Builder, map_12110: MapData, spat_12111: Spat, receive: float) -> None:
    """The case from the shipped captures (exported only where they are passed in): the
    12110 MAP and the 12111 SPaT, embedded as values. A vehicle drives along the first
    ingress lane of 12110 whose signal group the SPaT carries: first with the SPaT as
    captured (it names intersection 12111: no-spat-for-intersection), then with its id set
    to 12110 (the lane's timing)."""
    geometry = map_12110.intersections[0]
    b.maps["capture-12110"] = geometry_to_json(geometry)
    compiled = compile_intersection(geometry)
    groups = {m.signal_group for m in spat_12111.intersections[0].states}
    lane_i = next(
        i
        for i, g in enumerate(compiled.lane_signal_groups)
        if compiled.lane_is_ingress[i] and len(g) == 1 and g[0] in groups
    )
    placement = compiled.placements[lane_i]
    assert placement.xy_m is not None
    (x0, y0), (x1, y1) = placement.xy_m[0], placement.xy_m[1]
    heading = math.degrees(math.atan2(x0 - x1, y0 - y1)) % 360.0
    ist = spat_12111.intersections[0]
    aliased = Spat(
        intersections=(
            IntersectionState(
                id=IntersectionReferenceId(id=geometry.id.id, region=ist.id.region),
                revision=ist.revision,
                status=ist.status,
                states=ist.states,
                moy=ist.moy,
                timestamp_ms=ist.timestamp_ms,
            ),
        ),
        moy=spat_12111.moy,
    )
    s = Stream(frame=compiled.frame)
    s.maps.append(
        {
            "map": "capture-12110",
            "region": geometry.id.region,
            "revision": geometry.revision,
            "vehicle_max_speed_002mps": None,
            "receive_unix_s": receive - 1.0,
        }
    )
    real = s.add_spat(spat_12111, receive)
    renamed = s.add_spat(aliased, receive)
    for k in range(8):
        f = 0.8 - 0.05 * k
        s.fix(
            receive + 0.05 + 0.05 * k,
            x0 + f * (x1 - x0),
            y0 + f * (y1 - y0),
            8.0,
            heading_deg=heading,
            maps=[0],
            spats=[real] if k < 4 else [renamed],
        )
    b.add(
        "capture-12110-12111",
        "the shipped 12110 MAP and 12111 SPaT: no-spat-for-intersection (the ids differ),"
        " then the SPaT renamed 12110: the lane's timing",
        "evaluate",
        s.inputs(max_spat_age_s=10.0, max_map_age_s=60.0, lane_acquire_fixes=2),
    )
