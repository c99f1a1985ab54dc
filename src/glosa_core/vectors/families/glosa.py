"""The ``glosa`` family: rows G1-G15 of the GLOSA table (``docs/algorithms.md``), bands."""

from __future__ import annotations

from collections.abc import Callable
from typing import Final, Protocol

from glosa_core.vectors.families._common import GREEN, RED, YELLOW, Builder, field_spec
from glosa_core.vectors.model import FieldSpec, JsonObject, JsonValue

__all__ = ["FIELDS", "build"]

FIELDS: Final[dict[str, FieldSpec]] = {
    "state": field_spec("-", "ApproachState, the paper's 1..4"),
    "reason": field_spec("-", "AdviceReason value"),
    "min_speed_mps": field_spec("m/s", "lower bound of the band (-1: no band)"),
    "max_speed_mps": field_spec("m/s", "upper bound of the band (-1: no band)"),
    "time_to_green_s": field_spec("s", "seconds until green starts; 'inf' never"),
    "window_start_s": field_spec("s", "start of the targeted green window"),
    "window_end_s": field_spec("s", "end of the targeted green window; 'inf' open"),
    "likely_confidence": field_spec("-", "probability that likelyTime is right"),
    "rlvw_warning": field_spec("-", "the paper's warning at the current speed"),
}
"""The output fields of ``glosa.v1.json`` (unit, meaning, "not applicable")."""


_ROBUST: Final[JsonObject] = {
    "timing": "robust",
    "use_acceleration": True,
    "accel_mps2": 1.0,
    "decel_mps2": 1.5,
    "min_advisory_speed_mps": 5.0,
    "standstill_speed_mps": 0.5,
    "near_line_m": 30.0,
}
_PAPER: Final[JsonObject] = {**_ROBUST, "timing": "min-end-time", "use_acceleration": False}
_ROBUST_CONSTANT: Final[JsonObject] = {**_ROBUST, "use_acceleration": False}


class _Advice(Protocol):
    def __call__(
        self,
        name: str,
        what: str,
        phase: int,
        d: JsonValue,
        v: JsonValue,
        *,
        limit: JsonValue = ...,
        min_end: JsonValue = ...,
        max_end: JsonValue = ...,
        likely: JsonValue = ...,
        conf: JsonValue = ...,
        next_green: JsonValue = ...,
        yellow: JsonValue = ...,
        red: JsonValue = ...,
        green: JsonValue = ...,
        options: JsonObject = ...,
        error: bool = ...,
    ) -> None: ...


_Band = Callable[[str, str, float, float, JsonValue, JsonValue, float, JsonObject], None]


def build(b: Builder) -> None:
    def g(
        name: str,
        what: str,
        phase: int,
        d: JsonValue,
        v: JsonValue,
        *,
        limit: JsonValue = 13.9,
        min_end: JsonValue = None,
        max_end: JsonValue = None,
        likely: JsonValue = None,
        conf: JsonValue = None,
        next_green: JsonValue = None,
        yellow: JsonValue = None,
        red: JsonValue = None,
        green: JsonValue = None,
        options: JsonObject = _ROBUST,
        error: bool = False,
    ) -> None:
        b.add(
            name,
            what,
            "glosa_advice",
            {
                "phase_state": phase,
                "distance_m": d,
                "speed_mps": v,
                "speed_limit_mps": limit,
                "min_end_s": min_end,
                "max_end_s": max_end,
                "likely_end_s": likely,
                "likely_confidence": conf,
                "next_green_s": next_green,
                "yellow_s": yellow,
                "red_s": red,
                "green_s": green,
                "options": dict(options),
            },
            error=error,
        )

    for phase, what in (
        (0, "unavailable"),
        (1, "dark"),
        (2, "flashing red"),
        (9, "flashing yellow"),
    ):
        g(f"g1-phase-{phase}", f"G1 {what}: SIGNAL_NOT_TIMED", phase, 100.0, 10.0, min_end=10.0)
    g("g2-at-line", "G2 d = 0 on green: PAST_STOP_LINE", GREEN, 0.0, 10.0, min_end=10.0)
    g("g2-past-line-red", "G2 past the line on red", RED, -3.0, 10.0, min_end=10.0)
    g(
        "g3-red-warned-band",
        "G3 red, warned (100 < 150), robust band avoids the red",
        RED,
        100.0,
        15.0,
        min_end=10.0,
        max_end=12.0,
        green=30.0,
    )
    g(
        "g3-red-warned-band-paper",
        "G3 red, warned, paper band [5, 10]",
        RED,
        100.0,
        15.0,
        min_end=10.0,
        green=30.0,
        options=_PAPER,
    )
    g(
        "g4-red-warned-no-band",
        "G4 red, warned, green window too late for v_min",
        RED,
        100.0,
        15.0,
        min_end=100.0,
        max_end=100.0,
        green=1.0,
    )
    g(
        "g4-red-warned-stale-next-green",
        "G4 red, warned, next green in the past: TIMING_STALE",
        RED,
        100.0,
        15.0,
        min_end=10.0,
        next_green=-1.0,
    )
    g(
        "g4-red-creeping",
        "G4 before G5: 0.3 m/s, 2 m, 60 s of red is warned",
        RED,
        2.0,
        0.3,
        min_end=60.0,
        max_end=60.0,
    )
    g(
        "g4-red-indefinite",
        "G4 red indefinite, moving: warned, no band, green 'inf'",
        RED,
        100.0,
        10.0,
        min_end="inf",
    )
    g("g5-waiting", "G5 at rest 10 m before the line on red", RED, 10.0, 0.0, min_end=20.0)
    g(
        "g5-waiting-edges",
        "G5 at 0.5 m/s and 30 m (both edges included)",
        RED,
        30.0,
        0.5,
        min_end=20.0,
        max_end=25.0,
    )
    g("g5-waiting-unknown", "G5 at rest on red, timing unknown: time to green -1", RED, 10.0, 0.0)
    g(
        "g5-waiting-stale",
        "G5 at rest on red, minEnd 1 s in the past: still waiting, time to green -1",
        RED,
        10.0,
        0.0,
        min_end=-1.0,
    )
    g("g6-stationary-green", "G6 at rest near the line on green", GREEN, 20.0, 0.2, min_end=10.0)
    g("g7-unknown-green", "G7 green, minEndTime unknown", GREEN, 100.0, 10.0)
    g(
        "g7-yellow-no-red",
        "G7 yellow without next green or red duration",
        YELLOW,
        100.0,
        10.0,
        min_end=3.0,
    )
    g("g8-stale-green", "G8 green, minEndTime 1 s in the past", GREEN, 100.0, 10.0, min_end=-1.0)
    g(
        "g8-stale-next-green-yellow",
        "G8 yellow, next green 0.5 s in the past",
        YELLOW,
        100.0,
        10.0,
        min_end=3.0,
        next_green=-0.5,
    )
    g(
        "g8-stale-next-green-red",
        "G8 red, not warned, next green in the past",
        RED,
        200.0,
        5.0,
        min_end=10.0,
        next_green=-2.0,
    )
    g(
        "g9-green-paper",
        "G9 paper scenario 2: green, 120 m, 4 m/s, 12 s: [10, 13.9]",
        GREEN,
        120.0,
        4.0,
        min_end=12.0,
        options=_PAPER,
    )
    g(
        "g9-green-paper-vmin",
        "G9 paper, green, 50 m, 20 s: band from v_min",
        GREEN,
        50.0,
        10.0,
        min_end=20.0,
        options=_PAPER,
    )
    g(
        "g9-green-paper-indefinite",
        "G9 paper, indefinite green: [v_min, limit]",
        GREEN,
        100.0,
        10.0,
        min_end="inf",
        options=_PAPER,
    )
    g(
        "g10-red-paper",
        "G10 paper red, 200 m at 5 m/s, green [30, 50]",
        RED,
        200.0,
        5.0,
        min_end=30.0,
        green=20.0,
        options=_PAPER,
    )
    g(
        "g10-yellow-paper",
        "G10 paper yellow, green [23, 48] after a 20 s red",
        YELLOW,
        200.0,
        10.0,
        min_end=3.0,
        red=20.0,
        green=25.0,
        options=_PAPER,
    )
    g(
        "g10-red-paper-open",
        "G10 paper red, unknown green duration: open window",
        RED,
        200.0,
        5.0,
        min_end=30.0,
        options=_PAPER,
    )
    g(
        "g11-green-robust",
        "G11 green, every end time: [0, minEnd] with acceleration",
        GREEN,
        100.0,
        10.0,
        min_end=15.0,
        max_end=20.0,
        likely=18.0,
        conf=0.9,
    )
    g(
        "g11-red-robust",
        "G11 red, every end time: [maxEnd, minEnd + g]",
        RED,
        200.0,
        8.0,
        min_end=20.0,
        max_end=25.0,
        green=30.0,
    )
    g(
        "g11-yellow-robust",
        "G11 yellow: [maxEnd + r, minEnd + r + g]",
        YELLOW,
        250.0,
        12.0,
        min_end=3.0,
        max_end=4.0,
        red=15.0,
        green=20.0,
        yellow=4.0,
    )
    g(
        "g11-red-robust-constant",
        "G11 red, constant speed",
        RED,
        200.0,
        8.0,
        min_end=20.0,
        max_end=25.0,
        green=30.0,
        options=_ROBUST_CONSTANT,
    )
    g(
        "g12-red-likely",
        "G12 red, every-end-time window empty: likelyTime band",
        RED,
        200.0,
        8.0,
        min_end=20.0,
        max_end=60.0,
        likely=25.0,
        conf=0.85,
        green=10.0,
    )
    g(
        "g12-green-likely",
        "G12 green, minEnd too soon, likelyTime reachable",
        GREEN,
        150.0,
        10.0,
        min_end=5.0,
        max_end=20.0,
        likely=14.0,
        conf=0.7,
    )
    g(
        "g13-red-next-green",
        "G13 red with next green 12 s, green 20 s",
        RED,
        150.0,
        10.0,
        min_end=5.0,
        next_green=12.0,
        green=20.0,
    )
    g(
        "g13-yellow-next-green",
        "G13 yellow with next green 10 s, open green",
        YELLOW,
        150.0,
        12.0,
        min_end=2.0,
        next_green=10.0,
    )
    g("g14-green-unreachable", "G14 green, 300 m in 5 s: no band", GREEN, 300.0, 10.0, min_end=5.0)
    g(
        "g15-green-following-green",
        "G15 green, 300 m in 5 s, following green in 40 s for 20 s: its band",
        GREEN,
        300.0,
        10.0,
        min_end=5.0,
        next_green=40.0,
        green=20.0,
    )
    g(
        "g15-green-following-green-paper",
        "G15 paper, green, 300 m in 5 s, following green in 40 s for 20 s",
        GREEN,
        300.0,
        10.0,
        min_end=5.0,
        next_green=40.0,
        green=20.0,
        options=_PAPER,
    )
    g(
        "g14-limit-below-vmin",
        "G14 paper, red, speed limit 4 < v_min 5: no band",
        RED,
        200.0,
        5.0,
        limit=4.0,
        min_end=30.0,
        options=_PAPER,
    )
    g(
        "g14-red-robust-no-max-end",
        "G14 robust, red without maxEndTime or likelyTime: no window",
        RED,
        200.0,
        5.0,
        min_end=30.0,
    )
    g(
        "g14-green-paper",
        "G14 paper, green, 300 m in 5 s",
        GREEN,
        300.0,
        10.0,
        min_end=5.0,
        options=_PAPER,
    )
    g(
        "limit-clamps-band",
        "G9 paper: d / minEnd above the limit is clamped",
        GREEN,
        50.0,
        10.0,
        min_end=2.0,
        limit=30.0,
        options=_PAPER,
    )
    g(
        "invalid-max-before-min",
        "maxEndTime before minEndTime is refused",
        GREEN,
        100.0,
        10.0,
        min_end=10.0,
        max_end=5.0,
        error=True,
    )
    g(
        "invalid-likely-before-min",
        "likelyTime before minEndTime is refused",
        GREEN,
        100.0,
        10.0,
        min_end=10.0,
        likely=5.0,
        error=True,
    )
    g(
        "invalid-likely-after-max",
        "likelyTime after maxEndTime is refused",
        GREEN,
        100.0,
        10.0,
        min_end=10.0,
        max_end=12.0,
        likely=15.0,
        error=True,
    )
    g(
        "invalid-negative-speed",
        "negative speed is refused",
        GREEN,
        100.0,
        -1.0,
        min_end=10.0,
        error=True,
    )
    g(
        "invalid-zero-limit",
        "speed limit 0 is refused",
        GREEN,
        100.0,
        10.0,
        limit=0.0,
        min_end=10.0,
        error=True,
    )
    g(
        "invalid-confidence",
        "confidence 1.5 is refused",
        GREEN,
        100.0,
        10.0,
        min_end=10.0,
        likely=10.0,
        conf=1.5,
        error=True,
    )
    g(
        "invalid-zero-green",
        "green duration 0 is refused",
        RED,
        100.0,
        10.0,
        min_end=10.0,
        green=0.0,
        error=True,
    )
    g(
        "invalid-nan-distance",
        "NaN distance is refused",
        GREEN,
        "nan",
        10.0,
        min_end=10.0,
        error=True,
    )
    g(
        "invalid-timing-policy",
        'timing "likely" is not a policy ("min-end-time", "robust"): refused',
        GREEN,
        100.0,
        10.0,
        min_end=10.0,
        options={**_ROBUST, "timing": "likely"},
        error=True,
    )

    def band(
        name: str,
        what: str,
        d: float,
        v: float,
        t_a: JsonValue,
        t_b: JsonValue,
        limit: float,
        options: JsonObject,
    ) -> None:
        b.add(
            name,
            what,
            "glosa_band",
            {
                "distance_m": d,
                "speed_mps": v,
                "window_start_s": t_a,
                "window_end_s": t_b,
                "speed_limit_mps": limit,
                "options": dict(options),
            },
        )

    band(
        "constant",
        "200 m, green [10, 40], constant speed: [5, 20]",
        200.0,
        10.0,
        10.0,
        40.0,
        25.0,
        _PAPER,
    )
    band(
        "acceleration",
        "200 m, green [10, 40], with acceleration",
        200.0,
        10.0,
        10.0,
        40.0,
        25.0,
        _ROBUST,
    )
    band(
        "accelerate-to-limit",
        "window from 0: the limit, reached while accelerating",
        300.0,
        5.0,
        0.0,
        30.0,
        13.9,
        _ROBUST,
    )
    band(
        "slow-down",
        "slow down from 15 m/s for a late window",
        150.0,
        15.0,
        20.0,
        40.0,
        13.9,
        _ROBUST,
    )
    band(
        "line-during-braking",
        "arrives during braking, before the window: no band",
        20.0,
        15.0,
        2.0,
        10.0,
        13.9,
        _ROBUST,
    )
    band(
        "empty-window",
        "window end before start: no band (-1)",
        200.0,
        10.0,
        40.0,
        10.0,
        25.0,
        _PAPER,
    )
    band("window-end-zero", "window [0, 0]: no band", 200.0, 10.0, 0.0, 0.0, 25.0, _PAPER)
    band("open-window", "window [10, inf]", 200.0, 10.0, 10.0, "inf", 25.0, _PAPER)

    _issue_15_cases(b, g, band)


def _issue_15_cases(b: Builder, g: _Advice, band: _Band) -> None:
    # Cases that catch behaviour changes the first vectors let pass (issue 15, item 2).
    g(
        "g11-green-yellow-in-warning",
        "G11 green, 60 m at 10 m/s, 5 s + yellow 3 s: not warned (60 < 80)",
        GREEN,
        60.0,
        10.0,
        min_end=5.0,
        yellow=3.0,
    )
    g(
        "g14-red-at-rest-beyond-near-line",
        "G14 at rest 50 m before the line on red (near_line_m 30): not waiting",
        RED,
        50.0,
        0.0,
        min_end=20.0,
    )
    g(
        "g13-red-next-green-with-max-end",
        "G13 red, next green 12 s wins over maxEnd 20 s",
        RED,
        150.0,
        10.0,
        min_end=5.0,
        max_end=20.0,
        next_green=12.0,
        green=20.0,
    )
    g(
        "g15-green-following-green-before-min-end",
        "G15 green, following green 3 s is before minEnd 5 s: no band",
        GREEN,
        300.0,
        10.0,
        min_end=5.0,
        next_green=3.0,
        green=20.0,
    )
    g(
        "g15-green-following-green-stale",
        "G15 green, following green 1 s in the past (for 40 s): stale, no band",
        GREEN,
        300.0,
        10.0,
        min_end=5.0,
        next_green=-1.0,
        green=40.0,
    )
    band(
        "single-point",
        "window [10, 10], constant speed: the band is the point [20, 20]",
        200.0,
        10.0,
        10.0,
        10.0,
        25.0,
        _PAPER,
    )
    band(
        "large-t-small-d",
        "30 m in [1000, 2000] s from 2 m/s, v_min 0.01: roots without cancellation",
        30.0,
        2.0,
        1000.0,
        2000.0,
        13.9,
        {**_ROBUST, "min_advisory_speed_mps": 0.01},
    )
    for code in range(16):
        b.add(
            f"code-{code}",
            f"TimeIntervalConfidence {code}: its probability",
            "time_interval_confidence_probability",
            {"code": code},
        )
    for code in (-1, 16):
        b.add(
            f"code-{code}",
            f"TimeIntervalConfidence {code} is refused",
            "time_interval_confidence_probability",
            {"code": code},
            error=True,
        )
