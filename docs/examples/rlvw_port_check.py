"""A worked example: check a port of RLVW against the conformance vectors.

The "port" below is written from docs/algorithms.md alone (it does not import glosa_core),
as a firmware engineer would write it in C. The script reads rlvw.v1.json, runs every case
through the port, writes a results file and runs ``glosa-core vectors check`` on it.

    python docs/examples/rlvw_port_check.py VECTOR_DIR RESULTS_JSON
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

GREEN, YELLOW, RED = "green", "yellow", "red"
# MovementPhaseState code -> colour (glosa_core.signal); None = no timed phase.
COLOR_BY_PHASE_STATE = {3: RED, 4: RED, 5: GREEN, 6: GREEN, 7: YELLOW, 8: YELLOW}


class RefusedError(Exception):
    """The port refuses its inputs (written as {"error": "invalid-input"})."""


def number(value: object) -> float:
    # JSON numbers, and "inf", "-inf", "nan" for the values JSON cannot write.
    if isinstance(value, str) and value in ("inf", "-inf", "nan"):
        return float(value)
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise RefusedError
    return float(value)


def warning(phase_state: int, d: float, v: float, t_rem: float | None, t_y: float) -> bool:
    if not 0 <= phase_state <= 9:
        raise RefusedError
    if not math.isfinite(d) or not (math.isfinite(v) and v >= 0.0):
        raise RefusedError
    if t_rem is not None and (math.isnan(t_rem) or t_rem == -math.inf):
        raise RefusedError
    if not (math.isfinite(t_y) and t_y >= 0.0):
        raise RefusedError
    color = COLOR_BY_PHASE_STATE.get(phase_state)
    if color is None or t_rem is None or t_rem < 0.0 or d <= 0.0 or v == 0.0:
        return False
    if color == GREEN:
        return d > v * (t_rem + t_y)  # (1)
    if color == YELLOW:
        return d > v * t_rem  # (2)
    return d < v * t_rem  # (3)


def run_case(function: str, inputs: dict[str, object]) -> dict[str, object]:
    phase = inputs["phase_state"]
    if not isinstance(phase, int):
        raise RefusedError
    d = number(inputs["distance_m"])
    v = number(inputs["speed_mps"])
    t_rem = None if inputs["remaining_s"] is None else number(inputs["remaining_s"])
    t_y = number(inputs["yellow_s"])
    w = warning(phase, d, v, t_rem, t_y)
    if function == "rlvw_warning":
        return {"warning": w}
    t_r = number(inputs["reaction_time_s"])
    a = number(inputs["decel_mps2"])
    if not (math.isfinite(t_r) and t_r >= 0.0 and math.isfinite(a) and a > 0.0):
        raise RefusedError
    stopping = v * t_r + v * v / (2.0 * a)
    moving = d > 0.0 and v > 0.0
    can_stop = d > 0.0 and stopping <= d
    timed = phase in COLOR_BY_PHASE_STATE and t_rem is not None and t_rem >= 0.0
    applicable = timed and moving
    if not applicable:
        zone = "not-applicable"
    elif w:
        zone = "must-stop" if can_stop else "dilemma"
    else:
        zone = "option" if can_stop else "must-go"
    return {
        "warning": w,
        "zone": zone,
        "stopping_distance_m": stopping,
        "can_stop": can_stop,
        "clears": applicable and not w,
        "time_to_line_s": d / v if moving else -1,  # -1: not applicable
    }


def main(vector_dir: str, results_path: str) -> int:
    vectors = json.loads(Path(vector_dir, "rlvw.v1.json").read_text(encoding="utf-8"))
    results: dict[str, object] = {}
    for case in vectors["cases"]:
        try:
            results[case["id"]] = run_case(case["function"], case["inputs"])
        except RefusedError:
            results[case["id"]] = {"error": "invalid-input"}
    document = {
        "format": "glosa-core-vector-results",
        "format_version": 1,
        "implementation": "rlvw_port_check.py example",
        "results": results,
    }
    Path(results_path).write_text(json.dumps(document, indent=1), encoding="utf-8")
    check = [sys.executable, "-m", "glosa_core", "vectors", "check", results_path]
    return subprocess.call([*check, "--vectors", vector_dir, "--area", "rlvw"])


if __name__ == "__main__":
    sys.exit(main(sys.argv[1], sys.argv[2]))
