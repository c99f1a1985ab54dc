"""Checks that a scenario run tells the paper's story (simulation).

Each scenario's story is a few items ("the warning comes on while accelerating on red,
about 2.5 s in"); :func:`check_story` measures each from the run's steps and says PASS or
FAIL. Times the paper gives ("about 2.5 s") are checked within
:data:`PAPER_TIME_TOLERANCE_S`: the paper's drivers were people, ours are scripts, and the
paper reads its times off plots.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Final, final

from glosa_core.glosa import ApproachState
from glosa_core.signal import SignalColor
from glosa_core.sim.scenarios import ScenarioRun, Step

__all__ = [
    "PAPER_TIME_TOLERANCE_S",
    "STOPPED_MPS",
    "StoryCheck",
    "check_story",
    "crossing",
]

PAPER_TIME_TOLERANCE_S: Final = 1.0  # "around 2.5 s" read off the paper's plots
STOPPED_MPS: Final = 0.1  # at or below this the vehicle has stopped
NOT_STOPPING_MPS: Final = 1.0  # "without stopping": never this slow once moving
HIGH_SPEED_MPS: Final = 10.0  # "high speed" on the example's 11.18 m/s street
NEAR_LINE_M: Final = 30.0  # "close to the intersection" (GlosaOptions.near_line_m)
_KMH: Final = 3.6


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class StoryCheck:
    """One story item: what the paper says, what the run shows, and whether they agree."""

    scenario: str
    item: str
    expected: str
    measured: str
    passed: bool


def crossing(steps: Sequence[Step]) -> Step | None:
    """The first step at or past the stop line (true position), or ``None``."""
    return next((s for s in steps if s.distance_m <= 0.0), None)


def _before(steps: Sequence[Step]) -> list[Step]:
    return [s for s in steps if s.distance_m > 0.0]


def _first(steps: Sequence[Step], pred: Callable[[Step], bool]) -> Step | None:
    return next((s for s in steps if pred(s)), None)


def _near(t: float | None, paper_s: float) -> bool:
    return t is not None and abs(t - paper_s) <= PAPER_TIME_TOLERANCE_S


def _t(s: Step | None) -> str:
    return "never" if s is None else f"{s.t_s:.1f} s"


def _crossed(name: str, steps: Sequence[Step], colors: tuple[SignalColor, ...]) -> StoryCheck:
    c = crossing(steps)
    wanted = " or ".join(x.value for x in colors)
    return StoryCheck(
        scenario=name,
        item=f"crosses the stop line on {wanted}",
        expected=wanted,
        measured="never crosses" if c is None else f"{c.light.value} at {c.t_s:.1f} s",
        passed=c is not None and c.light in colors,
    )


def _no_stop(name: str, steps: Sequence[Step]) -> StoryCheck:
    moving = False  # "once moving": from the first step at twice the threshold
    slowest = float("inf")
    for s in _before(steps):
        moving = moving or s.speed_mps >= 2.0 * NOT_STOPPING_MPS
        if moving:
            slowest = min(slowest, s.speed_mps)
    return StoryCheck(
        scenario=name,
        item="does not stop once moving",
        expected=f"speed >= {NOT_STOPPING_MPS} m/s until the line",
        measured=f"slowest {slowest:.2f} m/s" if moving else "never moves",
        passed=moving and slowest >= NOT_STOPPING_MPS,
    )


def _rlvw1(name: str, steps: Sequence[Step]) -> list[StoryCheck]:
    before = _before(steps)
    s0 = steps[0]
    on = _first(before, lambda s: s.evaluation.warning)
    offs = [
        b
        for a, b in itertools.pairwise(before)
        if a.evaluation.warning and not b.evaluation.warning
    ]
    off = offs[-1] if offs else None
    slowed = on is not None and any(s.t_s > on.t_s and s.accel_mps2 < 0.0 for s in before)
    after_off = [] if off is None else [s for s in before if s.t_s >= off.t_s]
    return [
        StoryCheck(
            scenario=name,
            item="starts from standstill on red",
            expected="speed 0, red",
            measured=f"{s0.speed_mps:.1f} m/s, {s0.light.value}",
            passed=s0.speed_mps == 0.0 and s0.light is SignalColor.RED,
        ),
        StoryCheck(
            scenario=name,
            item="warning comes on while accelerating on red (paper ~2.5 s)",
            expected="on at 2.5 ± 1.0 s, red, accelerating",
            measured="never"
            if on is None
            else f"on at {on.t_s:.1f} s, {on.light.value}, a={on.accel_mps2:+.1f} m/s²",
            passed=on is not None
            and _near(on.t_s, 2.5)
            and on.light is SignalColor.RED
            and on.accel_mps2 > 0.0,
        ),
        StoryCheck(
            scenario=name,
            item="driver slows down after the warning",
            expected="braking after the warning",
            measured="yes" if slowed else "no",
            passed=slowed,
        ),
        StoryCheck(
            scenario=name,
            item="warning goes off after slowing and stays off (paper ~6.5 s)",
            expected="off at 6.5 ± 1.0 s",
            measured=_t(off),
            passed=off is not None
            and _near(off.t_s, 6.5)
            and not any(s.evaluation.warning for s in after_off),
        ),
        _no_stop(name, steps),
        _crossed(name, steps, (SignalColor.GREEN,)),
    ]


def _rlvw2(name: str, steps: Sequence[Step]) -> list[StoryCheck]:
    before = _before(steps)
    s0 = steps[0]
    warned_green = _first(before, lambda s: s.evaluation.warning and s.light is SignalColor.GREEN)
    stop = _first(before, lambda s: s.speed_mps <= STOPPED_MPS)
    c = crossing(steps)
    return [
        StoryCheck(
            scenario=name,
            item="high speed towards green with little green left",
            expected=f">= {HIGH_SPEED_MPS} m/s, green, <= 5 s left",
            measured=f"{s0.speed_mps:.1f} m/s, {s0.light.value}, {s0.light_remaining_s:.1f} s left",
            passed=s0.speed_mps >= HIGH_SPEED_MPS
            and s0.light is SignalColor.GREEN
            and s0.light_remaining_s <= 5.0,
        ),
        StoryCheck(
            scenario=name,
            item="warning during green",
            expected="warning while green",
            measured=_t(warned_green),
            passed=warned_green is not None,
        ),
        StoryCheck(
            scenario=name,
            item="slows down and stops for the red before the line",
            expected="stopped on red, before the line",
            measured="never stops"
            if stop is None
            else f"stopped at {stop.t_s:.1f} s, {stop.distance_m:.1f} m before, {stop.light.value}",
            passed=stop is not None and stop.light is SignalColor.RED,
        ),
        StoryCheck(
            scenario=name,
            item="crosses during the next green",
            expected="green, after the stop",
            measured="never crosses" if c is None else f"{c.light.value} at {c.t_s:.1f} s",
            passed=c is not None
            and stop is not None
            and c.light is SignalColor.GREEN
            and c.t_s > stop.t_s,
        ),
    ]


def _rlvw3(name: str, steps: Sequence[Step]) -> list[StoryCheck]:
    before = _before(steps)
    s0 = steps[0]
    on = _first(before, lambda s: s.evaluation.warning)
    top_kmh = max(s.speed_mps for s in before) * _KMH
    last_warned = before[-1].evaluation.warning if before else True
    return [
        StoryCheck(
            scenario=name,
            item="starts from standstill on green",
            expected="speed 0, green",
            measured=f"{s0.speed_mps:.1f} m/s, {s0.light.value}",
            passed=s0.speed_mps == 0.0 and s0.light is SignalColor.GREEN,
        ),
        StoryCheck(
            scenario=name,
            item="moving off slowly on green gives the warning (paper ~1.25 s)",
            expected="on at 1.25 ± 1.0 s, green",
            measured="never"
            if on is None
            else f"on at {on.t_s:.1f} s, {on.light.value}, {on.speed_mps:.2f} m/s",
            passed=on is not None and _near(on.t_s, 1.25) and on.light is SignalColor.GREEN,
        ),
        StoryCheck(
            scenario=name,
            item="driver accelerates to 20-24 km/h",
            expected="top speed 20-24 km/h",
            measured=f"{top_kmh:.1f} km/h",
            passed=20.0 <= top_kmh <= 24.0,
        ),
        StoryCheck(
            scenario=name,
            item="warning goes off before the line",
            expected="off at the line",
            measured="on" if last_warned else "off",
            passed=not last_warned,
        ),
        _no_stop(name, steps),
        _crossed(name, steps, (SignalColor.GREEN, SignalColor.YELLOW)),
    ]


def _glosa1(name: str, steps: Sequence[Step]) -> list[StoryCheck]:
    before = _before(steps)
    # "at start": the first fix with a held lane (the layer acquires a lane over 5 fixes)
    s0 = _first(steps, lambda s: s.evaluation.lane_id is not None) or steps[0]
    waiting = _first(
        before, lambda s: s.evaluation.approach_state is ApproachState.WAITING_FOR_GREEN
    )
    idle_green = _first(
        before,
        lambda s: (
            s.light is SignalColor.GREEN
            and s.speed_mps <= STOPPED_MPS
            and s.evaluation.approach_state is ApproachState.NO_RECOMMENDATION
            and s.evaluation.reason.value == "ok"
        ),
    )
    return [
        StoryCheck(
            scenario=name,
            item="high speed on red gives approach state 2 (RLVW)",
            expected=f"state 2 at start, red, >= {HIGH_SPEED_MPS} m/s",
            measured=(
                f"state {int(s0.evaluation.approach_state)}, {s0.light.value},"
                f" {s0.speed_mps:.1f} m/s"
            ),
            passed=s0.evaluation.approach_state is ApproachState.RLVW
            and s0.light is SignalColor.RED
            and s0.speed_mps >= HIGH_SPEED_MPS,
        ),
        StoryCheck(
            scenario=name,
            item="stops near the line: state 1, Waiting for Green (paper ~6 s)",
            expected=f"state 1 at 6 ± 1.0 s, within {NEAR_LINE_M:.0f} m",
            measured="never"
            if waiting is None
            else f"state 1 at {waiting.t_s:.1f} s, {waiting.distance_m:.1f} m",
            passed=waiting is not None
            and _near(waiting.t_s, 6.0)
            and waiting.distance_m <= NEAR_LINE_M,
        ),
        StoryCheck(
            scenario=name,
            item="green while stationary near the line: state 4, No Recommendation",
            expected="state 4 on green at rest",
            measured=_t(idle_green),
            passed=idle_green is not None and waiting is not None and idle_green.t_s > waiting.t_s,
        ),
        _crossed(name, steps, (SignalColor.GREEN,)),
    ]


def _glosa2(name: str, steps: Sequence[Step]) -> list[StoryCheck]:
    before = _before(steps)

    def advised_above(s: Step) -> bool:
        e = s.evaluation
        return (
            e.approach_state is ApproachState.SPEED_ADVISORY
            and e.min_speed_mps is not None
            and e.min_speed_mps > s.speed_mps
        )

    first = _first(before, advised_above)
    above = (
        None
        if first is None
        else _first(
            before,
            lambda s: (
                s.t_s > first.t_s
                and s.evaluation.min_speed_mps is not None
                and s.speed_mps >= s.evaluation.min_speed_mps
            ),
        )
    )
    c = crossing(steps)
    return [
        StoryCheck(
            scenario=name,
            item="slow on green: state 3, Speed Advisory, minimum above the current speed",
            expected="state 3, min > speed",
            measured="never"
            if first is None or first.evaluation.min_speed_mps is None
            else (
                f"at {first.t_s:.1f} s: min {first.evaluation.min_speed_mps:.2f}"
                f" > {first.speed_mps:.2f} m/s"
            ),
            passed=first is not None and first.light is SignalColor.GREEN,
        ),
        StoryCheck(
            scenario=name,
            item="driver accelerates above the advised minimum",
            expected="speed >= min",
            measured=_t(above),
            passed=above is not None,
        ),
        StoryCheck(
            scenario=name,
            item="crosses on green (paper ~8 s)",
            expected="green at 8 ± 1.0 s",
            measured="never crosses" if c is None else f"{c.light.value} at {c.t_s:.1f} s",
            passed=c is not None and c.light is SignalColor.GREEN and _near(c.t_s, 8.0),
        ),
    ]


_CHECKS: Final[dict[str, Callable[[str, Sequence[Step]], list[StoryCheck]]]] = {
    "rlvw1": _rlvw1,
    "rlvw2": _rlvw2,
    "rlvw3": _rlvw3,
    "glosa1": _glosa1,
    "glosa2": _glosa2,
}


def check_story(run: ScenarioRun) -> tuple[StoryCheck, ...]:
    """The story items of a run's scenario, each measured and judged.

    >>> from glosa_core.sim.scenarios import run_scenario, scenario
    >>> checks = check_story(run_scenario(scenario("glosa2")))
    >>> [c.passed for c in checks]
    [True, True, True]
    """
    return tuple(_CHECKS[run.scenario.name](run.scenario.title, run.steps))
