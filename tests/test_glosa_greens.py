"""Rows G15b, G15c (later and predicted greens), G16 (arrival margins), G17 (queue) and
G18 (the speed to follow) of ``docs/algorithms.md``, and ``glosa_core.greens``."""

from __future__ import annotations

import math

import pytest

from glosa_core.edition import J2735Edition
from glosa_core.errors import InvalidInputError
from glosa_core.glosa import (
    AdviceReason,
    ApproachState,
    GlosaOptions,
    SpeedAdvice,
    glosa_advice,
)
from glosa_core.greens import (
    NO_CYCLE,
    CycleMemory,
    later_green_windows,
    learn_cycle,
    predict_green_windows,
)
from glosa_core.mapdata import IntersectionReferenceId
from glosa_core.signal import MovementPhaseState as S
from glosa_core.signal import SignalColor
from glosa_core.spat import (
    IntersectionState,
    IntersectionStatus,
    MovementEvent,
    MovementState,
    TimeChangeDetails,
)

G, Y, R = SignalColor.GREEN, SignalColor.YELLOW, SignalColor.RED
PAPER = GlosaOptions.paper()
HOUR_UNIX = 1767225600.0  # 2026-01-01T00:00:00Z, the top of an hour


def _advice(color: SignalColor, d: float, v: float, **kw: object) -> SpeedAdvice:
    args: dict[str, object] = {"speed_limit_mps": 14.0, "options": PAPER} | kw
    return glosa_advice(color, d, v, **args)  # type: ignore[arg-type]


# --- G15b: later greens announced by the SPaT -----------------------------------------------


@pytest.mark.parametrize(
    ("color", "kw"),
    [
        (R, {"min_end_s": 5.0, "green_s": 5.0}),
        (Y, {"min_end_s": 2.0, "next_green_s": 5.0, "green_s": 5.0}),
        (G, {"min_end_s": 5.0}),
    ],
)
def test_row_g15b_band_for_the_first_later_green_the_vehicle_can_make(
    color: SignalColor, kw: dict[str, object]
) -> None:
    # 300 m: the green up to 10 s from now cannot be made at 14 m/s; the later green
    # 40..70 s can: 300/70 -> clamped to 5 .. 300/40 = 7.5 m/s (constant speed).
    without = _advice(color, 300.0, 14.0, **kw)
    assert without.reason is AdviceReason.NO_FEASIBLE_BAND
    a = _advice(color, 300.0, 14.0, later_greens=((20.0, 21.0), (40.0, 70.0)), **kw)
    assert (a.state, a.reason) == (ApproachState.SPEED_ADVISORY, AdviceReason.BAND_FOR_LATER_GREEN)
    assert (a.window_start_s, a.window_end_s, a.time_to_green_s) == (40.0, 70.0, 40.0)
    assert a.min_speed_mps == 5.0
    assert a.max_speed_mps == pytest.approx(7.5)
    assert not a.is_prediction


def test_row_g15b_a_green_the_vehicle_can_make_wins_over_later_ones() -> None:
    a = _advice(R, 100.0, 14.0, min_end_s=10.0, green_s=20.0, later_greens=((60.0, 80.0),))
    assert a.reason is AdviceReason.BAND_FOR_MIN_END_TIME
    assert a.window_start_s == 10.0


# --- G15c: greens predicted from the cycle --------------------------------------------------


def test_row_g15c_predicted_green_has_its_own_reason_and_is_never_certain() -> None:
    a = _advice(R, 300.0, 14.0, min_end_s=5.0, green_s=5.0, predicted_greens=((40.0, 70.0),))
    assert (a.state, a.reason) == (
        ApproachState.SPEED_ADVISORY,
        AdviceReason.BAND_FOR_PREDICTED_GREEN,
    )
    assert a.is_prediction
    assert a.likely_confidence is None
    assert a.max_speed_mps == pytest.approx(7.5)


def test_row_g15c_an_announced_green_is_tried_before_a_predicted_one() -> None:
    a = _advice(
        R,
        300.0,
        14.0,
        min_end_s=5.0,
        green_s=5.0,
        later_greens=((50.0, 70.0),),
        predicted_greens=((40.0, 70.0),),
    )
    assert a.reason is AdviceReason.BAND_FOR_LATER_GREEN
    assert a.window_start_s == 50.0


@pytest.mark.parametrize(
    "greens",
    [((-1.0, 5.0),), ((10.0, 5.0),), ((20.0, 30.0), (10.0, 40.0)), ((1.0,),), (1.0,), "x"],
)
def test_out_of_order_or_malformed_greens_raise_invalid_input(greens: object) -> None:
    with pytest.raises(InvalidInputError, match="later_greens"):
        _advice(R, 300.0, 14.0, min_end_s=5.0, later_greens=greens)


# --- G16: arrival margins -------------------------------------------------------------------


def test_row_g16_margins_shrink_the_arrival_window_at_both_edges() -> None:
    opt = GlosaOptions(timing=PAPER.timing, use_acceleration=False, arrival_margin_end_s=2.0)
    # green: arrive by 10 - 2 = 8 s, so at least 100 / 8 = 12.5 m/s; no start margin on a
    # green that is showing
    a = _advice(G, 100.0, 10.0, min_end_s=10.0, options=opt)
    assert (a.min_speed_mps, a.max_speed_mps) == (12.5, 14.0)
    opt = GlosaOptions(
        timing=PAPER.timing,
        use_acceleration=False,
        arrival_margin_start_s=1.0,
        arrival_margin_end_s=2.0,
    )
    # red, green 10..40: arrive in [11, 38]
    b = _advice(R, 100.0, 10.0, min_end_s=10.0, green_s=30.0, options=opt)
    assert b.max_speed_mps == pytest.approx(100.0 / 11.0)
    assert b.min_speed_mps == pytest.approx(max(100.0 / 38.0, 5.0))
    assert (b.window_start_s, b.window_end_s) == (10.0, 40.0)  # the green window itself


def test_row_g16_a_window_shorter_than_its_margins_gives_no_band() -> None:
    opt = GlosaOptions(arrival_margin_start_s=3.0, arrival_margin_end_s=3.0)
    a = _advice(R, 100.0, 10.0, min_end_s=10.0, max_end_s=10.0, green_s=5.0, options=opt)
    assert a.reason is AdviceReason.NO_FEASIBLE_BAND


def test_road_options_have_margins_and_default_options_keep_the_exact_window() -> None:
    road = GlosaOptions.road()
    assert road.arrival_margin_start_s > 0.0
    assert road.arrival_margin_end_s > 0.0
    assert GlosaOptions().arrival_margin_start_s == GlosaOptions().arrival_margin_end_s == 0.0
    with pytest.raises(InvalidInputError, match="arrival_margin_end_s"):
        GlosaOptions(arrival_margin_end_s=-1.0)


# --- G17: queue discharge -------------------------------------------------------------------


def test_row_g17_arrival_starts_after_the_queue_has_discharged() -> None:
    # red ends at 10 s; 37 m of queue = 5 cars of 7.5 m: 2 s lost + 5 x 2 s -> from 22 s
    a = _advice(R, 200.0, 10.0, min_end_s=10.0, green_s=30.0, queue_length_m=37.0)
    assert a.max_speed_mps == pytest.approx(200.0 / 22.0)
    assert a.window_start_s == 10.0
    # a showing green: the queue is already moving, no lost time: 3 x 2 = 6 s
    b = _advice(G, 50.0, 10.0, min_end_s=20.0, queue_length_m=22.5)
    assert b.max_speed_mps == pytest.approx(50.0 / 6.0)


@pytest.mark.parametrize("queue", [None, 0.0])
def test_row_g17_without_a_queue_the_band_is_unchanged(queue: float | None) -> None:
    base = _advice(R, 100.0, 10.0, min_end_s=10.0, green_s=30.0)
    a = _advice(R, 100.0, 10.0, min_end_s=10.0, green_s=30.0, queue_length_m=queue)
    assert a == base


def test_row_g17_queue_length_is_checked() -> None:
    with pytest.raises(InvalidInputError, match="queue_length_m"):
        _advice(R, 100.0, 10.0, min_end_s=10.0, queue_length_m=-1.0)


# --- G18: the speed to follow ---------------------------------------------------------------


def test_row_g18_advised_speed_is_the_fastest_in_the_band_and_none_without_one() -> None:
    a = _advice(
        R, 100.0, 10.0, min_end_s=10.0, max_end_s=12.0, green_s=30.0, options=GlosaOptions.road()
    )
    assert a.advised_speed_mps is not None
    assert a.advised_speed_mps == a.max_speed_mps
    assert a.min_speed_mps is not None
    assert a.advised_speed_mps >= a.min_speed_mps
    b = _advice(R, 300.0, 14.0, min_end_s=5.0, green_s=5.0)
    assert b.advised_speed_mps is None
    assert b.min_speed_mps is None
    assert b.window_start_s is None


# --- glosa_core.greens ----------------------------------------------------------------------


def _ev(state: S, end_s: float) -> MovementEvent:
    return MovementEvent(state=state, timing=TimeChangeDetails(min_end_ds=round(end_s * 10)))


def _ist(*events: MovementEvent) -> IntersectionState:
    m = MovementState(signal_group=1, events=events)
    return IntersectionState(
        id=IntersectionReferenceId(id=1), revision=1, status=IntersectionStatus(0), states=(m,)
    )


def test_later_green_windows_skip_the_following_green_on_a_current_green() -> None:
    ist = _ist(
        _ev(S.PROTECTED_MOVEMENT_ALLOWED, 10.0),
        _ev(S.PROTECTED_CLEARANCE, 14.0),
        _ev(S.STOP_AND_REMAIN, 50.0),
        _ev(S.PROTECTED_MOVEMENT_ALLOWED, 80.0),  # the following green: not "later"
        _ev(S.PROTECTED_CLEARANCE, 84.0),
        _ev(S.STOP_AND_REMAIN, 120.0),
        _ev(S.PROTECTED_MOVEMENT_ALLOWED, 150.0),
    )
    got = later_green_windows(ist, 1, message_unix_s=HOUR_UNIX, edition=J2735Edition.J2735_2016)
    assert got == ((HOUR_UNIX + 120.0, HOUR_UNIX + 150.0),)
    assert (
        later_green_windows(ist, 2, message_unix_s=HOUR_UNIX, edition=J2735Edition.J2735_2016) == ()
    )


def test_learn_cycle_from_green_onsets_ignores_flicker_and_forgets_on_dark() -> None:
    m = NO_CYCLE
    for t, c in ((0.0, R), (10.0, G), (40.0, Y), (44.0, R), (80.0, G)):
        m = learn_cycle(m, c, t)
    assert (m.cycle_s, m.green_s, m.green_onset_unix_s) == (70.0, 30.0, 80.0)
    m2 = learn_cycle(learn_cycle(m, R, 82.0), G, 85.0)  # 5 s "cycle": flicker
    assert m2.cycle_s == 70.0
    assert learn_cycle(m, SignalColor.DARK, 90.0).cycle_s is None
    assert learn_cycle(m, G, 81.0) is m  # the same colour: nothing new


def test_predict_green_windows_from_the_onset_or_the_green_end() -> None:
    m = CycleMemory(color=G, green_onset_unix_s=100.0, cycle_s=70.0, green_s=30.0)
    assert predict_green_windows(m, G, 110.0, min_end_unix_s=130.0, count=2) == (
        (60.0, 90.0),
        (130.0, 160.0),
    )
    # onset not seen: the end of this green plus the non-green time (70 - 30 s)
    m = CycleMemory(color=G, cycle_s=70.0, green_s=30.0)
    assert predict_green_windows(m, G, 110.0, min_end_unix_s=130.0, count=1) == ((60.0, 90.0),)
    assert predict_green_windows(NO_CYCLE, G, 110.0, min_end_unix_s=130.0) == ()
    assert predict_green_windows(m, R, 110.0, min_end_unix_s=130.0) == ()  # no base on red


def test_predicted_windows_are_future_and_in_order() -> None:
    m = CycleMemory(color=R, cycle_s=60.0, green_s=20.0)
    got = predict_green_windows(
        m, R, 0.0, min_end_unix_s=10.0, last_known_green_start_unix_s=10.0, count=3
    )
    assert [w[0] for w in got] == sorted(w[0] for w in got)
    assert all(0.0 < a < b < math.inf for a, b in got)
    assert got[0] == (70.0, 90.0)
