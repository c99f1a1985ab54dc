"""The paper's five test scenarios (RLVW 1-3, GLOSA 1-2), at the moments it describes.

The paper gives plots, not numbers: each scenario here is a trajectory (piecewise
constant acceleration from a start distance) and a signal timeline chosen to match its
narrative, sampled at the moments the paper names. The checks are the states the paper
reports; they hold under the paper's options and under glosa_core's defaults.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import pytest

from glosa_core import (
    ApproachState,
    GlosaOptions,
    SignalColor,
    SpeedAdvice,
    glosa_advice,
    rlvw_warning,
)

G, Y, R = SignalColor.GREEN, SignalColor.YELLOW, SignalColor.RED
OPTIONS = [GlosaOptions.paper(), GlosaOptions()]
LIMIT_MPS = 25.0 / 3.6 * 2.0  # 50 km/h, a campus street


@dataclass(frozen=True, kw_only=True)
class Segment:
    until_s: float
    accel_mps2: float


@dataclass(frozen=True, kw_only=True)
class Phase:
    color: SignalColor
    until_s: float


def _kinematics(start_m: float, segments: list[Segment], t: float) -> tuple[float, float]:
    """(distance to the line, speed) at time t; speed never drops below zero."""
    d, v, t0 = start_m, 0.0, 0.0
    for seg in segments:
        dt = min(t, seg.until_s) - t0
        if dt <= 0.0:
            break
        if seg.accel_mps2 < 0.0 and v + seg.accel_mps2 * dt < 0.0:
            dt_stop = -v / seg.accel_mps2
            d -= v * dt_stop / 2.0
            v = 0.0
        else:
            d -= v * dt + seg.accel_mps2 * dt * dt / 2.0
            v += seg.accel_mps2 * dt
        t0 = seg.until_s
    return d, v


def _signal(phases: list[Phase], t: float) -> tuple[SignalColor, float]:
    """(colour, seconds until it ends) at time t."""
    for p in phases:
        if t < p.until_s:
            return p.color, p.until_s - t
    raise AssertionError("timeline too short")


def _advice(phases: list[Phase], d: float, v: float, t: float, opt: GlosaOptions) -> SpeedAdvice:
    color, remaining = _signal(phases, t)
    green_s = next(
        (p.until_s - q.until_s for q, p in itertools.pairwise(phases) if p.color is G),
        None,
    )
    return glosa_advice(
        color, d, v, speed_limit_mps=LIMIT_MPS, min_end_s=remaining, max_end_s=remaining,
        yellow_s=3.0, red_s=None if color is not Y else 20.0, green_s=green_s, options=opt,
    )  # fmt: skip


# RLVW 1: from standstill on red, the driver speeds up (warning at about 2.5 s), then
# slows down (warning off at about 6.5 s), and passes at green without stopping.
RLVW1_START_M = 60.0
RLVW1_DRIVE = [
    Segment(until_s=3.0, accel_mps2=2.0),  # to 6 m/s
    Segment(until_s=5.0, accel_mps2=-1.25),  # back to 3.5 m/s
    Segment(until_s=30.0, accel_mps2=0.0),
]
RLVW1_SIGNAL = [Phase(color=R, until_s=15.0), Phase(color=G, until_s=45.0)]


def _rlvw(phases: list[Phase], start_m: float, drive: list[Segment], t: float) -> bool:
    d, v = _kinematics(start_m, drive, t)
    color, remaining = _signal(phases, t)
    return rlvw_warning(color, d, v, remaining, 3.0)


def test_rlvw_scenario_1_warning_on_while_speeding_up_on_red_off_after_slowing() -> None:
    assert _rlvw(RLVW1_SIGNAL, RLVW1_START_M, RLVW1_DRIVE, 0.5) is False
    assert _rlvw(RLVW1_SIGNAL, RLVW1_START_M, RLVW1_DRIVE, 2.5) is True
    assert _rlvw(RLVW1_SIGNAL, RLVW1_START_M, RLVW1_DRIVE, 6.5) is False
    # ... and the vehicle does reach the line at green without stopping
    d_at_green, v_at_green = _kinematics(RLVW1_START_M, RLVW1_DRIVE, 15.0)
    assert d_at_green > 0.0
    assert v_at_green > 0.0


# RLVW 2: high speed on green with little green left: warned; the driver stops for red.
RLVW2_SIGNAL = [Phase(color=G, until_s=2.0), Phase(color=Y, until_s=5.0)]


def test_rlvw_scenario_2_high_speed_little_green_left_warns() -> None:
    # 15 m/s, 120 m from the line: 8 s to the line, red comes in 2 + 3 = 5 s.
    color, remaining = _signal(RLVW2_SIGNAL, 0.0)
    assert rlvw_warning(color, 120.0, 15.0, remaining, 3.0) is True
    # the same speed with ample green gives no warning
    assert rlvw_warning(G, 120.0, 15.0, 10.0, 3.0) is False


# RLVW 3: from standstill, slowly on green: warned at about 1.25 s; the driver speeds up
# to 20-24 km/h and the warning goes off; passes on green.
RLVW3_START_M = 70.0
RLVW3_DRIVE = [
    Segment(until_s=2.0, accel_mps2=1.0),  # creeping: 2 m/s at 2 s
    Segment(until_s=4.5, accel_mps2=1.8),  # to 6.5 m/s (23 km/h)
    Segment(until_s=30.0, accel_mps2=0.0),
]
RLVW3_SIGNAL = [Phase(color=G, until_s=11.0), Phase(color=Y, until_s=14.0)]


def test_rlvw_scenario_3_slow_on_green_warns_then_off_after_speeding_up() -> None:
    assert _rlvw(RLVW3_SIGNAL, RLVW3_START_M, RLVW3_DRIVE, 1.25) is True
    assert _rlvw(RLVW3_SIGNAL, RLVW3_START_M, RLVW3_DRIVE, 5.0) is False
    d_end_green, _ = _kinematics(RLVW3_START_M, RLVW3_DRIVE, 14.0)
    assert d_end_green < 0.0  # crossed before the red


# GLOSA 1: fast on red (state 2), stops near the line (state 1 at about 6 s), green while
# stationary close to the line (state 4), then drives off.
GLOSA1_START_M = 60.0
GLOSA1_SIGNAL = [Phase(color=R, until_s=14.0), Phase(color=G, until_s=44.0)]


def _glosa1(t: float) -> tuple[float, float]:
    # 13 m/s until 1 s, then braking at 2.9 m/s^2 to rest (about 4.5 s later) near the line.
    v0, brake = 13.0, 2.9
    if t <= 1.0:
        return GLOSA1_START_M - v0 * t, v0
    tb = t - 1.0
    stop_s = v0 / brake
    if tb >= stop_s:
        return GLOSA1_START_M - v0 - v0 * stop_s / 2.0, 0.0
    return GLOSA1_START_M - v0 - v0 * tb + brake * tb * tb / 2.0, v0 - brake * tb


@pytest.mark.parametrize("opt", OPTIONS, ids=["paper", "default"])
def test_glosa_scenario_1_rlvw_then_waiting_then_no_recommendation(opt: GlosaOptions) -> None:
    d, v = _glosa1(0.5)
    assert _advice(GLOSA1_SIGNAL, d, v, 0.5, opt).state is ApproachState.RLVW  # state 2
    d, v = _glosa1(6.5)
    assert v == 0.0
    assert 0.0 < d < 30.0
    waiting = _advice(GLOSA1_SIGNAL, d, v, 6.5, opt)
    assert waiting.state is ApproachState.WAITING_FOR_GREEN  # state 1
    assert waiting.time_to_green_s == pytest.approx(14.0 - 6.5)
    green = _advice(GLOSA1_SIGNAL, d, v, 14.5, opt)
    assert green.state is ApproachState.NO_RECOMMENDATION  # state 4


# GLOSA 2: slowly on green, would not make it: a minimum speed is advised; above it, the
# vehicle crosses on green at about 8 s.
@pytest.mark.parametrize("opt", OPTIONS, ids=["paper", "default"])
def test_glosa_scenario_2_slow_on_green_gets_a_minimum_speed(opt: GlosaOptions) -> None:
    signal = [Phase(color=G, until_s=10.0), Phase(color=Y, until_s=13.0)]
    d, v = 60.0, 3.0  # 20 s to the line at 3 m/s; green ends in 10 s
    advice = _advice(signal, d, v, 0.0, opt)
    assert advice.state is ApproachState.SPEED_ADVISORY  # state 3
    assert advice.min_speed_mps is not None
    assert advice.min_speed_mps > v  # a minimum speed above the current one
    # the driver accelerates at 1.5 m/s^2 to the advised minimum (plus a margin) and holds
    target = advice.min_speed_mps + 0.5
    t_acc = (target - v) / 1.5
    d_acc = (v + target) / 2.0 * t_acc
    t_cross = t_acc + (d - d_acc) / target
    assert t_cross <= 10.0  # crosses on green
    assert 6.0 < t_cross < 10.0  # around 8 s, as in the paper
