"""The application layer's private per-fix structs carry the public results' values.

``evaluate`` builds neither a :class:`~glosa_core.lanematch.LaneMatch` nor a
:class:`~glosa_core.timing.MovementTiming` per fix (issue 8, second pass): it reads the same
fields from private slotted structs built from the same cores. Each test states that the
struct and the public result agree field for field, exactly (same formulas, same order).
"""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from glosa_core.edition import J2735Edition
from glosa_core.geometry import LaneFilter
from glosa_core.lanematch import (
    DEFAULT_AMBIGUITY_MARGIN_M,
    LaneMatch,
    _FixMatch,
    _match_lane_core,
    _match_on_lane_core,
    match_lane,
    match_on_lane,
)
from glosa_core.mapdata import IntersectionReferenceId
from glosa_core.spat import IntersectionState, IntersectionStatus, MovementEvent, MovementState
from glosa_core.timemark import DEFAULT_PAST_TOLERANCE_S, message_time_unix
from glosa_core.timing import _movement_timing_core, movement_timing
from tests.test_fast_paths import _events
from tests.test_lanematch import _compiled_12110, near_lane

_FIX_MATCH_FIELDS = (
    "status",
    "lane_id",
    "distance_to_stop_m",
    "straight_to_stop_m",
    "lateral_offset_m",
    "half_width_m",
)


def _assert_same(fast: _FixMatch, ref: LaneMatch) -> None:
    for name in _FIX_MATCH_FIELDS:
        assert getattr(fast, name) == getattr(ref, name), name


@settings(max_examples=300, deadline=None)
@given(
    p=near_lane(),
    known_heading=st.booleans(),
    tolerance=st.floats(0.0, 180.0),
    width_factor=st.floats(0.01, 4.0),
)
def test_fix_match_from_the_core_equals_match_lane_field_for_field(
    p: tuple[float, float, float], known_heading: bool, tolerance: float, width_factor: float
) -> None:
    """_FixMatch(_match_lane_core(...)) has match_lane's status, lane, distances, lateral
    offset and half width, exactly, for every outcome (matched, ambiguous, each gate)."""
    c = _compiled_12110()
    e, n, h = p
    heading = h if known_heading else None
    ref = match_lane(c, e, n, heading, heading_tolerance_deg=tolerance, width_factor=width_factor)
    core = _match_lane_core(
        c, e, n, heading, LaneFilter.INGRESS, tolerance, width_factor, DEFAULT_AMBIGUITY_MARGIN_M
    )
    _assert_same(_FixMatch(c, core, e, n), ref)


@settings(max_examples=300, deadline=None)
@given(p=near_lane(), lane_index=st.integers(0, 40), width_factor=st.floats(0.01, 4.0))
def test_fix_match_from_the_held_lane_core_equals_match_on_lane(
    p: tuple[float, float, float], lane_index: int, width_factor: float
) -> None:
    """_FixMatch(_match_on_lane_core(...)) has match_on_lane's fields, exactly, for lanes
    that are placed and lane ids that are not."""
    c = _compiled_12110()
    e, n, h = p
    lane_id = c.lane_ids[lane_index] if lane_index < len(c.lane_ids) else 9999
    ref = match_on_lane(c, lane_id, e, n, h, width_factor=width_factor)
    core = _match_on_lane_core(c, lane_id, e, n, h, 45.0, width_factor)
    _assert_same(_FixMatch(c, core, e, n), ref)


@settings(max_examples=300, deadline=None)
@given(
    events=_events(),
    status=st.integers(0, (1 << 14) - 1),
    moy=st.one_of(st.none(), st.integers(0, 527040)),
    ts=st.one_of(st.none(), st.integers(0, 60999), st.just(65535)),
    receive=st.floats(1.6e9, 1.8e9),
    age=st.floats(-2.0, 5.0),
    edition=st.sampled_from(tuple(J2735Edition)),
)
def test_timing_struct_equals_movement_timing_including_derived_times(
    events: tuple[MovementEvent, ...],
    status: int,
    moy: int | None,
    ts: int | None,
    receive: float,
    age: float,
    edition: J2735Edition,
) -> None:
    """_Timing holds movement_timing's fields, and its remaining and time-to-green
    properties give the MovementTiming's values, exactly."""
    ist = IntersectionState(
        id=IntersectionReferenceId(id=1),
        revision=0,
        status=IntersectionStatus(status),
        states=(MovementState(signal_group=3, events=events),),
        moy=moy,
        timestamp_ms=ts,
    )
    at = receive + age
    ref = movement_timing(ist, 3, at_unix_s=at, receive_unix_s=receive, edition=edition)
    msg = message_time_unix(moy=moy, timestamp_ms=ts, receive_unix_s=receive)
    tol = DEFAULT_PAST_TOLERANCE_S
    fast = _movement_timing_core(ist, 3, at, receive, msg, edition, tol)
    assert ref is not None
    assert fast is not None
    derived = ("remaining_min_s", "remaining_max_s", "remaining_likely_s", "time_to_green_s")
    for name in (*ref.__dataclass_fields__, *derived):
        assert getattr(fast, name) == getattr(ref, name), name
    assert (
        _movement_timing_core(ist, 4, at, receive, msg, edition, DEFAULT_PAST_TOLERANCE_S) is None
    )
