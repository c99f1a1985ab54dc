"""The application layer's later and predicted greens (GLOSA rows G15b, G15c): the greens
of later MovementEvents, and the cycle learned in ``AppState.cycle`` where the SPaT
carries only the current phase."""

from __future__ import annotations

import pytest

from glosa_core.app import AppState, Evaluation, Fix, Reason, ReceivedSpat, evaluate, prepare_map
from glosa_core.glosa import AdviceReason
from glosa_core.signal import MovementPhaseState
from tests.test_app import CONFIG, T0, example_map, fix_on_lane1, run, spat

S = MovementPhaseState
GREEN_S, YELLOW_S, RED_S = 30.0, 4.0, 16.0
CYCLE_S = GREEN_S + YELLOW_S + RED_S


def _current_only(t: float) -> tuple[MovementPhaseState, float, float]:
    # A fixed-time plan starting green at T0; only the current phase, ends relative to t.
    into = (t - T0) % CYCLE_S
    if into < GREEN_S:
        return (S.PROTECTED_MOVEMENT_ALLOWED, GREEN_S - into, GREEN_S - into)
    if into < GREEN_S + YELLOW_S:
        end = GREEN_S + YELLOW_S - into
        return (S.PROTECTED_CLEARANCE, end, end)
    return (S.STOP_AND_REMAIN, CYCLE_S - into, CYCLE_S - into)


def _fresh(f: Fix, t: float, state: AppState) -> tuple[Evaluation, AppState]:
    # The MAP received a second ago, this second's SPaT: a long run stays fresh.
    maps = prepare_map(example_map(), receive_unix_s=t - 1.0)
    received = [ReceivedSpat(spat=spat(t, _current_only(t)), receive_unix_s=t + 0.05)]
    return evaluate(f, maps, received, state, CONFIG)


def test_on_red_the_band_aims_at_a_later_announced_green_when_the_next_is_missed() -> None:
    # 150 m, red for 1 s more, a green of 5 s: not even at the limit; the green at
    # 20..50 s can be made: BAND_FOR_LATER_GREEN.
    f = fix_on_lane1(150.0, T0 + 0.1, speed=11.0)
    message = spat(
        T0,
        (S.STOP_AND_REMAIN, 1.0, 1.0),
        (S.PROTECTED_MOVEMENT_ALLOWED, 6.0, 6.0),
        (S.PROTECTED_CLEARANCE, 10.0, 10.0),
        (S.STOP_AND_REMAIN, 20.0, 20.0),
        (S.PROTECTED_MOVEMENT_ALLOWED, 50.0, 50.0),
    )
    ev, _ = run(f, [message])
    assert ev.reason is Reason.OK
    assert ev.advice is not None
    assert ev.advice.reason is AdviceReason.BAND_FOR_LATER_GREEN
    assert ev.advice.window_start_s == pytest.approx(19.9, abs=0.06)
    assert ev.advised_speed_mps == ev.max_speed_mps


def test_the_layer_learns_the_cycle_and_predicts_the_green_after_a_missed_one() -> None:
    # Waiting 80 m before the line at rest through two green onsets (fixes at 1 Hz), the
    # layer learns the 50 s cycle and the 30 s green. Then 150 m out with 2 s of green
    # left and only the current phase in the SPaT, it advises the predicted next green.
    state = AppState()
    ev: Evaluation | None = None
    for k in range(1, 110):
        t = T0 + k
        ev, state = _fresh(fix_on_lane1(80.0, t + 0.1, speed=0.0), t, state)
        assert ev.reason is Reason.OK, (k, ev.reason)
    assert state.cycle.cycle_s == pytest.approx(CYCLE_S, abs=0.01)
    assert state.cycle.green_s == pytest.approx(GREEN_S, abs=0.01)
    t = T0 + 2 * CYCLE_S + GREEN_S - 2.0  # 2 s of the third green left
    ev, state = _fresh(fix_on_lane1(150.0, t + 0.1, speed=11.0), t, state)
    assert ev.reason is Reason.OK
    assert ev.advice is not None
    assert ev.advice.reason is AdviceReason.BAND_FOR_PREDICTED_GREEN
    assert ev.advice.is_prediction
    assert ev.advice.window_start_s == pytest.approx(CYCLE_S - GREEN_S + 2.0 - 0.1, abs=1.1)
    # a fresh state knows no cycle: nothing to advise on this green
    alone, _ = _fresh(fix_on_lane1(150.0, t + 0.1, speed=11.0), t, AppState())
    assert alone.advice is not None
    assert alone.advice.reason is AdviceReason.NO_FEASIBLE_BAND
