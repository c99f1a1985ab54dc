"""The ``rlvw`` family: rows R1-R12 of the RLVW table (``docs/algorithms.md``)."""

from __future__ import annotations

from typing import Final

from glosa_core.vectors.families._common import GREEN, RED, YELLOW, Builder, field_spec
from glosa_core.vectors.model import FieldSpec, JsonValue

__all__ = ["FIELDS", "build"]

FIELDS: Final[dict[str, FieldSpec]] = {
    "warning": field_spec("-", "the paper's warning, equations (1)-(3)"),
    "zone": field_spec("-", "RlvwZone value"),
    "stopping_distance_m": field_spec("m", "v t_r + v^2 / (2 a)"),
    "can_stop": field_spec("-", "stopping distance <= d"),
    "clears": field_spec("-", "reaches the line when it is not red"),
    "time_to_line_s": field_spec("s", "d / v (-1: at rest or past the line)"),
}
"""The output fields of ``rlvw.v1.json`` (unit, meaning, "not applicable")."""


def build(b: Builder) -> None:
    def w(
        name: str,
        what: str,
        phase: int,
        d: JsonValue,
        v: JsonValue,
        rem: JsonValue,
        y: JsonValue = 0.0,
        *,
        error: bool = False,
    ) -> None:
        b.add(
            name,
            what,
            "rlvw_warning",
            {
                "phase_state": phase,
                "distance_m": d,
                "speed_mps": v,
                "remaining_s": rem,
                "yellow_s": y,
            },
            error=error,
        )

    w("r1-green-warn", "R1 green: 100 > 10 (5 + 3): warn", GREEN, 100.0, 10.0, 5.0, 3.0)
    w("r1-green-clear", "R1 green: 50 > 10 (5 + 3) is false", GREEN, 50.0, 10.0, 5.0, 3.0)
    w(
        "r1-green-equal",
        "R1 green: d = v (t + t_y) exactly: no warning (strict)",
        GREEN,
        80.0,
        10.0,
        5.0,
        3.0,
    )
    w("r1-green-no-yellow", "R1 green without yellow: 60 > 50: warn", GREEN, 60.0, 10.0, 5.0)
    w("r1-permissive-green", "R1 permissive green (5) is green", 5, 100.0, 10.0, 5.0, 3.0)
    w(
        "r1-creeping",
        "R1 creeping 0.01 m/s far from the line on green: warn",
        GREEN,
        100.0,
        0.01,
        5.0,
        3.0,
    )
    w("r2-yellow-warn", "R2 yellow: 30 > 15 x 1: warn", YELLOW, 30.0, 15.0, 1.0)
    w("r2-yellow-clear", "R2 yellow: 10 > 15 is false", YELLOW, 10.0, 15.0, 1.0)
    w("r2-yellow-equal", "R2 yellow: d = v t exactly: no warning", YELLOW, 15.0, 15.0, 1.0)
    w("r2-yellow-ignores-t-y", "R2 yellow: t_y unused", YELLOW, 30.0, 15.0, 1.0, 5.0)
    w("r2-permissive-yellow", "R2 permissive clearance (7) is yellow", 7, 30.0, 15.0, 1.0)
    w("r3-red-warn", "R3 red: 100 < 10 x 12: warn", RED, 100.0, 10.0, 12.0)
    w("r3-red-clear", "R3 red: 100 < 80 is false", RED, 100.0, 10.0, 8.0)
    w("r3-red-equal", "R3 red: d = v t exactly: no warning (strict)", RED, 100.0, 10.0, 10.0)
    w("r3-red-ignores-t-y", "R3 red: t_y unused", RED, 100.0, 10.0, 8.0, 5.0)
    w("r3-pre-movement", "R3 pre-movement (4) is red", 4, 100.0, 10.0, 12.0)
    w(
        "r3-creeping",
        "R3 creeping 0.01 m/s far from the line on red: no warning",
        RED,
        100.0,
        0.01,
        12.0,
    )
    w("r4-at-rest-green", "R4 at rest on green: never warned", GREEN, 100.0, 0.0, 5.0, 3.0)
    w("r4-at-rest-red", "R4 at rest on red", RED, 100.0, 0.0, 12.0)
    w("r5-at-line-red", "R5 at the line (d = 0) on red", RED, 0.0, 10.0, 5.0)
    w("r5-past-line-red", "R5 past the line (d < 0) on red", RED, -5.0, 10.0, 5.0)
    w("r5-past-line-green", "R5 past the line on green", GREEN, -5.0, 10.0, 5.0)
    for phase, color in ((GREEN, "green"), (YELLOW, "yellow"), (RED, "red")):
        w(f"r6-unknown-{color}", f"R6 unknown remaining time on {color}", phase, 100.0, 10.0, None)
    w("r7-stale-green", "R7 stale (-1 s) on green: no warning", GREEN, 100.0, 10.0, -1.0, 3.0)
    w("r7-stale-red", "R7 stale (-0.5 s) on red", RED, 1.0, 10.0, -0.5)
    w("r7-zero-red", "remaining 0 on red (not stale): 1 < 0 is false", RED, 1.0, 10.0, 0.0)
    w("r7-zero-green", "remaining 0 on green (not stale): 1 > 0: warn", GREEN, 1.0, 10.0, 0.0)
    w("r8-indefinite-green", "R8 indefinite green: no warning", GREEN, 100.0, 10.0, "inf")
    w("r8-indefinite-yellow", "R8 indefinite yellow: no warning", YELLOW, 100.0, 10.0, "inf")
    w("r8-indefinite-red", "R8 indefinite red, moving: warn", RED, 100.0, 10.0, "inf")
    w(
        "r8-indefinite-red-at-rest",
        "R8 indefinite red, at rest: no warning",
        RED,
        100.0,
        0.0,
        "inf",
    )
    for phase, what in (
        (0, "unavailable"),
        (1, "dark"),
        (2, "flashing red"),
        (9, "flashing yellow"),
    ):
        w(f"r9-phase-{phase}", f"R9 {what} ({phase}): no timed phase", phase, 100.0, 10.0, 5.0)
    w("r10-negative-speed", "R10 negative speed is refused", RED, 100.0, -1.0, 5.0, error=True)
    w("r10-nan-distance", "R10 NaN distance is refused", RED, "nan", 10.0, 5.0, error=True)
    w("r10-inf-distance", "R10 infinite distance is refused", RED, "inf", 10.0, 5.0, error=True)
    w("r10-inf-speed", "R10 infinite speed is refused", RED, 100.0, "inf", 5.0, error=True)
    w("r10-nan-remaining", "R10 NaN remaining is refused", RED, 100.0, 10.0, "nan", error=True)
    w(
        "r10-minus-inf-remaining",
        "R10 -inf remaining is refused",
        RED,
        100.0,
        10.0,
        "-inf",
        error=True,
    )
    w(
        "r10-negative-yellow",
        "R10 negative yellow is refused",
        GREEN,
        100.0,
        10.0,
        5.0,
        -1.0,
        error=True,
    )
    w("r10-phase-10", "R10 MovementPhaseState 10 does not exist", 10, 100.0, 10.0, 5.0, error=True)

    def a(
        name: str,
        what: str,
        phase: int,
        d: float,
        v: float,
        rem: JsonValue,
        y: float = 0.0,
        t_r: float = 1.0,
        dec: float = 3.048,
        *,
        error: bool = False,
    ) -> None:
        b.add(
            name,
            what,
            "rlvw_assessment",
            {
                "phase_state": phase,
                "distance_m": d,
                "speed_mps": v,
                "remaining_s": rem,
                "yellow_s": y,
                "reaction_time_s": t_r,
                "decel_mps2": dec,
            },
            error=error,
        )

    a(
        "r12-dilemma",
        "R12 yellow, 15 m/s, 30 m, 1 s left: warned, 51.9 m to stop: dilemma",
        YELLOW,
        30.0,
        15.0,
        1.0,
    )
    a(
        "r12-must-stop",
        "R12 yellow, 15 m/s, 60 m, 1 s left: warned, can stop",
        YELLOW,
        60.0,
        15.0,
        1.0,
    )
    a(
        "r12-option",
        "R12 yellow, 10 m/s, 30 m, 4 s left: clears and can stop",
        YELLOW,
        30.0,
        10.0,
        4.0,
    )
    a(
        "r12-must-go",
        "R12 yellow, 15 m/s, 20 m, 2 s left: clears, cannot stop",
        YELLOW,
        20.0,
        15.0,
        2.0,
    )
    a(
        "r11-stop-exactly",
        "R11 stopping distance equal to d: can stop",
        RED,
        25.0,
        10.0,
        20.0,
        0.0,
        0.5,
        2.5,
    )
    a(
        "r12-red-must-stop",
        "R12 red, 10 m/s, 100 m, 12 s left: warned, can stop",
        RED,
        100.0,
        10.0,
        12.0,
    )
    a(
        "r12-green-option",
        "R12 green, 10 m/s, 40 m, 10 s left: option",
        GREEN,
        40.0,
        10.0,
        10.0,
        3.0,
    )
    a("r12-na-at-rest", "R12 at rest: not applicable", RED, 50.0, 0.0, 10.0)
    a("r12-na-past-line", "R12 past the line: not applicable", YELLOW, -1.0, 10.0, 1.0)
    a("r12-na-unknown", "R12 unknown timing: not applicable", GREEN, 50.0, 10.0, None)
    a("r12-na-stale", "R12 stale timing: not applicable", GREEN, 50.0, 10.0, -2.0)
    a("r12-na-dark", "R12 dark: not applicable", 1, 50.0, 10.0, 5.0)
    a(
        "r12-custom-reaction",
        "R11 reaction 2 s, decel 5 m/s2",
        YELLOW,
        60.0,
        15.0,
        1.0,
        0.0,
        2.0,
        5.0,
    )
    a("r12-indefinite-red", "R12 indefinite red, moving: must stop", RED, 100.0, 5.0, "inf")
    a("zero-decel", "deceleration 0 is refused", RED, 100.0, 10.0, 5.0, 0.0, 1.0, 0.0, error=True)
    a(
        "negative-reaction",
        "negative reaction time is refused",
        RED,
        100.0,
        10.0,
        5.0,
        0.0,
        -0.1,
        error=True,
    )
    # Precision (issue 15): 1e-6 m from the boundary, well above double rounding (1e-14 m)
    # and below float32's resolution at 80-100 m (7.6e-6 m): a float32 port fails.
    w(
        "r1-green-just-over",
        "R1 green: 80.000001 > 10 (5 + 3): warn (a float32 port rounds to 80)",
        GREEN,
        80.000001,
        10.0,
        5.0,
        3.0,
    )
    w(
        "r3-red-just-under",
        "R3 red: 99.999999 < 10 x 10: warn (a float32 port rounds to 100)",
        RED,
        99.999999,
        10.0,
        10.0,
    )
