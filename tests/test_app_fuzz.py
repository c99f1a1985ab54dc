"""Fuzzing :func:`glosa_core.app.evaluate` (issue 13, "What it must show").

Two properties:

* over the full range of every model field (SPaT, IntersectionState, MovementState,
  MovementEvent, TimeChangeDetails, Fix, ReceivedSpat; DSecond 0..65535 and moy
  0..527040 included) and several fixes with the state carried, ``evaluate`` returns a
  documented result and no exception escapes; a warning or a band comes only with reason
  ``ok``;
* SPaT sequences that contradict themselves (a change of phase before a promised
  minEndTime, or a second source showing another state) never give a warning or a band
  from a message sent before the broken promise's end.
"""

from __future__ import annotations

import math
from typing import Final

from hypothesis import example, given, settings
from hypothesis import strategies as st

from glosa_core import J2735Edition, MovementPhaseState
from glosa_core._check import UNIX_TIME_MAX_S
from glosa_core.app import AppConfig, AppState, Evaluation, Fix, Reason, ReceivedSpat, evaluate
from glosa_core.glosa import ApproachState
from glosa_core.mapdata import IntersectionReferenceId
from glosa_core.spat import (
    AdvisorySpeed,
    AdvisorySpeedType,
    IntersectionState,
    IntersectionStatus,
    MovementEvent,
    MovementState,
    Spat,
    TimeChangeDetails,
)
from tests.test_app import CONFIG, EXAMPLE_ID, T0, example_prepared, fix_on_lane1, spat

S = MovementPhaseState
SLACK_S: Final = CONFIG.monotonic_slack_s
MARK_HALF_TENTH_S: Final = 0.05  # a TimeMark rounds a time to the nearest 0.1 s
MARGIN_S: Final = 0.5  # a contradiction this far beyond the slack is asserted on
STATUS_BITS: Final = 14  # IntersectionStatusObject
REASONS: Final = frozenset(Reason)

# marks: anywhere in 0..36111, and mostly near T0 so that the trusted path runs too
_NEAR_MARK = round(T0 % 3600 * 10)
marks = st.one_of(st.integers(0, 36111), st.integers(_NEAR_MARK - 20, _NEAR_MARK + 600))
optional_marks = st.one_of(st.none(), marks)

timing_details = st.builds(
    TimeChangeDetails,
    min_end_ds=marks,
    start_ds=optional_marks,
    max_end_ds=optional_marks,
    likely_ds=optional_marks,
    confidence=st.one_of(st.none(), st.integers(0, 15)),
    next_ds=optional_marks,
)
advisory_speeds = st.builds(
    AdvisorySpeed,
    type=st.sampled_from(list(AdvisorySpeedType)),
    speed_01mps=st.one_of(st.none(), st.integers(0, 500)),
    confidence=st.one_of(st.none(), st.integers(0, 7)),
    distance_m=st.one_of(st.none(), st.integers(0, 10000)),
    user_class=st.one_of(st.none(), st.integers(0, 255)),
)
events = st.builds(
    MovementEvent,
    state=st.sampled_from(list(MovementPhaseState)),
    timing=st.one_of(st.none(), timing_details),
    speeds=st.lists(advisory_speeds, max_size=2).map(tuple),
)
# the lane's group (2) often, any group 1..255 otherwise
groups = st.one_of(st.just(2), st.integers(1, 255))


@st.composite
def intersection_states(draw: st.DrawFn) -> IntersectionState:
    gs = draw(st.lists(groups, min_size=1, max_size=3, unique=True))
    return IntersectionState(
        id=IntersectionReferenceId(
            id=draw(st.one_of(st.just(EXAMPLE_ID), st.integers(0, 65535))),
            region=draw(st.one_of(st.none(), st.integers(0, 65535))),
        ),
        revision=draw(st.integers(0, 127)),
        status=IntersectionStatus(
            draw(st.one_of(st.just(0), st.integers(0, (1 << STATUS_BITS) - 1)))
        ),
        moy=draw(st.one_of(st.none(), st.integers(0, 527040))),
        timestamp_ms=draw(
            st.one_of(st.none(), st.just(round(T0 % 60 * 1000)), st.integers(0, 65535))
        ),
        states=tuple(
            MovementState(
                signal_group=g, events=tuple(draw(st.lists(events, min_size=1, max_size=4)))
            )
            for g in gs
        ),
    )


spats = st.builds(
    Spat,
    intersections=st.lists(intersection_states(), min_size=1, max_size=2).map(tuple),
    moy=st.one_of(st.none(), st.integers(0, 527040)),
)
receive_times = st.one_of(
    st.floats(T0 - 5.0, T0 + 5.0), st.floats(0.0, UNIX_TIME_MAX_S, exclude_max=True)
)
received_spats = st.builds(ReceivedSpat, spat=spats, receive_unix_s=receive_times)


@st.composite
def fixes(draw: st.DrawFn, t: float) -> Fix:
    """Mostly on lane 1 of the example, sometimes anywhere on Earth, any speed."""
    speed = draw(st.one_of(st.floats(0.0, 40.0), st.floats(0.0, 1e6)))
    if draw(st.booleans()):
        return fix_on_lane1(draw(st.floats(-5.0, 190.0)), t, speed=speed)
    return Fix(
        time_unix_s=t,
        lat_deg=draw(st.floats(-90.0, 90.0)),
        lon_deg=draw(st.floats(-180.0, 180.0)),
        speed_mps=speed,
        heading_deg=draw(st.one_of(st.none(), st.floats(0.0, 360.0, exclude_max=True))),
        elevation_m=draw(st.one_of(st.none(), st.floats(-1e4, 1e4))),
    )


def _documented(ev: Evaluation, state: AppState) -> None:
    assert isinstance(state, AppState)
    assert ev.reason in REASONS
    if ev.warning or ev.min_speed_mps is not None or ev.max_speed_mps is not None:
        assert ev.reason is Reason.OK
        assert ev.color is not None
        assert ev.color.is_timed
    if ev.reason is not Reason.OK:
        assert not ev.warning
        assert ev.approach_state is ApproachState.NO_RECOMMENDATION


@settings(max_examples=300, deadline=None)
@given(
    data=st.data(),
    held=st.lists(received_spats, max_size=3),
    edition=st.sampled_from(list(J2735Edition)),
    steps=st.integers(1, 4),
)
def test_property_evaluate_over_every_model_field_gives_only_documented_results(
    data: st.DataObject, held: list[ReceivedSpat], edition: J2735Edition, steps: int
) -> None:
    """Any SPaTs the model accepts (every field over its full range), any receive time in
    1970..2999, any fix on or off the lane, several fixes in a row: evaluate returns a
    documented Reason, never raises, and warns or advises only with reason OK."""
    config = AppConfig(edition=edition, lane_acquire_fixes=1)
    state = AppState()
    for k in range(steps):
        f = data.draw(fixes(T0 + 0.1 * (k + 1)))
        ev, state = evaluate(f, example_prepared(), held, state, config)
        _documented(ev, state)


# ---------------------------------------------------------------------------------------
# contradicting sequences
# ---------------------------------------------------------------------------------------


def _contradicts(older: tuple[float, S, float], newer: tuple[float, S, float]) -> float | None:
    """The broken promise's end, where ``newer`` (time, state, minEndTime) breaks what
    ``older`` promised by more than the slack plus a margin: a change of phase before
    the older minEndTime, or the same phase ending earlier. ``None`` otherwise."""
    t0, s0, m0 = older
    t1, s1, m1 = newer
    if t1 < t0:
        return None
    if s1 is not s0 and t1 < m0 - SLACK_S - MARGIN_S:
        return m0
    if s1 is s0 and t1 <= m0 and m1 < m0 - SLACK_S - MARGIN_S:
        return m0
    return None


@settings(max_examples=150, deadline=None)
# Found by this test: the MAP went stale for one fix (the fixes' times step back and forth),
# the lane was dropped, and re-acquiring it cleared the distrust, so an older message of
# the broken promise was shown. The trust memory now belongs to the intersection.
@example(
    phase_s=[6.0, 20.0],
    step_s=0.4375,
    start_red=False,
    flips=[],
    second_source_from=0,
    second_lag_s=0.5,
    hold_two=False,
)
@given(
    phase_s=st.lists(st.floats(3.0, 20.0), min_size=2, max_size=4),
    step_s=st.floats(0.1, 1.0),
    start_red=st.booleans(),
    flips=st.lists(st.tuples(st.integers(0, 60), st.floats(0.5, 25.0)), max_size=4),
    second_source_from=st.one_of(st.none(), st.integers(0, 40)),
    second_lag_s=st.floats(0.0, 0.5),
    hold_two=st.booleans(),
)
def test_property_self_contradicting_spats_never_give_a_warning_or_band_from_a_broken_promise(
    phase_s: list[float],
    step_s: float,
    start_red: bool,
    flips: list[tuple[int, float]],
    second_source_from: int | None,
    second_lag_s: float,
    hold_two: bool,
) -> None:
    """A signal that keeps its promises (red and green alternating, each message sending
    its phase's end as minEndTime and maxEndTime), with contradictions injected: flipped
    messages (the other state, ending ``d`` s later) and a second source that from some
    message on shows the opposite state, ``lag`` s after the first. Each fix holds the
    newest message (or the newest two). Whatever the sequence, no fix gets a warning or a
    band from a message sent before the end of a promise that any message has broken."""
    ends = []
    t = T0
    for d in phase_s:
        t += d
        ends.append(t)
    first, other = (S.STOP_AND_REMAIN, S.PROTECTED_MOVEMENT_ALLOWED)
    if not start_red:
        first, other = other, first

    def plan(at: float) -> tuple[S, float] | None:
        for i, end in enumerate(ends):
            if at < end:
                return (first if i % 2 == 0 else other, end)
        return None

    flip_at = dict(flips)
    sent: list[tuple[float, S, float]] = []  # (message time, state, minEndTime)
    window: list[tuple[float, Spat]] = []
    state = AppState()
    broken = -math.inf  # the latest end of a promise broken so far
    n_messages = int((ends[-1] - T0) / step_s)
    for k in range(min(n_messages, 80)):
        t_msg = T0 + k * step_s
        p = plan(t_msg)
        if p is None:
            break
        phase, end = p
        batch: list[tuple[float, S, float]] = [(t_msg, phase, end)]
        if k in flip_at:
            wrong = other if phase is first else first
            batch = [(t_msg, wrong, t_msg + flip_at[k])]
        if second_source_from is not None and k >= second_source_from:
            opposite = other if phase is first else first
            batch.append((t_msg + second_lag_s, opposite, end))
        for tm, st_, mn in batch:  # one fix after each message: each one is seen
            for prev in sent:
                promise = _contradicts(prev, (tm, st_, mn))
                if promise is not None:
                    broken = max(broken, promise)
            if any(prev[0] == tm and prev[1] is not st_ for prev in sent):
                broken = max(broken, mn, *(p_[2] for p_ in sent if p_[0] == tm))
            sent.append((tm, st_, mn))
            window.append((tm, spat(tm, (st_, mn - tm, mn - tm))))
            window = window[-2:] if hold_two else window[-1:]
            now = max(tm_ for tm_, _ in window) + 0.05
            received = [ReceivedSpat(spat=m, receive_unix_s=tm_ + 0.01) for tm_, m in window]
            f = fix_on_lane1(max(0.5, 150.0 - 10.0 * k * step_s), now, speed=10.0)
            ev, state = evaluate(f, example_prepared(), received, state, CONFIG)
            if ev.warning or ev.min_speed_mps is not None:
                assert ev.reason is Reason.OK
                assert ev.spat_age_s is not None
                used_t = now - ev.spat_age_s
                # The marks carry the promise rounded to 0.1 s: half a tenth of leeway.
                assert used_t >= broken - SLACK_S - MARK_HALF_TENTH_S - 0.01, (used_t, broken)
