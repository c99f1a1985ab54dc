"""Per-step output rows and the paper's terminal displays (simulation and replay).

A row is a flat mapping of plain values (``None`` where not applicable) for CSV and JSON;
the terminal displays of the paper's Figure 3 (RLVW) and Figure 5 (GLOSA) print ``-1``
where a field is not applicable, as the paper's do.
"""

from __future__ import annotations

import csv
import datetime as dt
from collections.abc import Iterable, Mapping, Sequence
from typing import Final, TextIO

from glosa_core.app import Evaluation
from glosa_core.sim.scenarios import Step

__all__ = [
    "FIGURE3_HEADER",
    "FIGURE5_HEADER",
    "Row",
    "Value",
    "evaluation_row",
    "figure3_line",
    "figure5_line",
    "step_row",
    "table",
    "utc_iso",
    "write_csv",
]

Value = str | int | float | bool | None
Row = dict[str, Value]

_NA: Final = "-1"  # the paper's "not applicable"


def _r(x: float | None, ndigits: int = 3) -> float | None:
    return None if x is None else round(x, ndigits)


def utc_iso(unix_s: float) -> str:
    """UNIX seconds as ISO 8601 UTC with milliseconds.

    >>> utc_iso(1748789985.0)
    '2025-06-01T14:59:45.000Z'
    """
    # isoformat truncates the microseconds to milliseconds, as "%f"[:-3] does, and is
    # faster than strftime; the year has 4 digits in 1970..2999 (the library's times).
    return dt.datetime.fromtimestamp(unix_s, dt.UTC).isoformat("T", "milliseconds")[:23] + "Z"


def evaluation_row(e: Evaluation) -> Row:
    """The display fields of an Evaluation (``None`` where not applicable)."""
    return {
        "reason": e.reason.value,
        "intersection_id": None if e.intersection is None else e.intersection.id,
        "lane_id": e.lane_id,
        "signal_group": e.signal_group,
        "phase_state": None if e.phase_state is None else e.phase_state.asn1_name,
        "color": None if e.color is None else e.color.value,
        "remaining_s": _r(e.remaining_s),
        "distance_m": _r(e.distance_m),
        "speed_mps": _r(e.speed_mps),
        "warning": e.warning,
        "coasting": e.coasting,
        "approach_state": int(e.approach_state),
        "approach_state_name": e.approach_state.name,
        "min_speed_mps": _r(e.min_speed_mps),
        "max_speed_mps": _r(e.max_speed_mps),
        "time_to_green_s": _r(e.time_to_green_s),
        "spat_age_s": _r(e.spat_age_s),
    }


def step_row(scenario: str, step: Step) -> Row:
    """One simulated step: the truth (prefixed ``true_``) and the OBU's Evaluation."""
    row: Row = {
        "scenario": scenario,
        "t_s": round(step.t_s, 3),
        "time_utc": utc_iso(step.fix.time_unix_s),
        "true_distance_m": _r(step.distance_m),
        "true_speed_mps": _r(step.speed_mps),
        "accel_mps2": _r(step.accel_mps2),
        "light": step.light.value,
        "light_remaining_s": _r(step.light_remaining_s),
        "driver_mode": step.driver_mode.value,
        "lat_deg": round(step.fix.lat_deg, 8),
        "lon_deg": round(step.fix.lon_deg, 8),
        "heading_deg": _r(step.fix.heading_deg),
    }
    row.update(evaluation_row(step.evaluation))
    return row


def write_csv(rows: Iterable[Mapping[str, Value]], out: TextIO) -> None:
    """Rows as CSV with a header from the first row (``None`` -> empty, bools as 0/1).

    >>> import io
    >>> buf = io.StringIO()
    >>> write_csv([{"lane_id": 1, "warning": True, "min_speed_mps": None}], buf)
    >>> print(buf.getvalue(), end="")
    lane_id,warning,min_speed_mps
    1,1,
    """
    writer: csv.DictWriter[str] | None = None
    for row in rows:
        if writer is None:
            writer = csv.DictWriter(out, fieldnames=list(row), lineterminator="\n")
            writer.writeheader()
        writer.writerow(
            {k: "" if v is None else int(v) if isinstance(v, bool) else v for k, v in row.items()}
        )


def _num(x: float | None, width: int, ndigits: int = 1) -> str:
    return (_NA if x is None else f"{x:.{ndigits}f}").rjust(width)


def _int(x: int | None, width: int) -> str:
    return (_NA if x is None else str(x)).rjust(width)


FIGURE3_HEADER: Final = (
    "   t(s)  lane  group  phase state                         remaining(s)  distance(m)"
    "  speed(m/s)  warning"
)
FIGURE5_HEADER: Final = (
    "   t(s)  distance(m)  approach state            light    min(m/s)  max(m/s)  to green(s)"
)

_STATE_NAMES: Final = {
    1: "1 Waiting for Green",
    2: "2 RLVW",
    3: "3 Speed Advisory",
    4: "4 No Recommendation",
}


def _flags(e: Evaluation) -> str:
    """The reason in brackets where it is not ``ok``, and ``[coasting]`` on a coasted fix."""
    reason = "" if e.reason.value == "ok" else f"  [{e.reason.value}]"
    return reason + ("  [coasting]" if e.coasting else "")


def figure3_line(t_s: float, e: Evaluation) -> str:
    """One line of the RLVW display (the paper's Figure 3 fields), ``-1`` = n/a."""
    state = _NA if e.phase_state is None else e.phase_state.asn1_name
    if e.color is not None:
        state = f"{state} ({e.color.value})"
    return (
        f"{t_s:7.1f}  {_int(e.lane_id, 4)}  {_int(e.signal_group, 5)}  {state:<34}"
        f"  {_num(e.remaining_s, 12)}  {_num(e.distance_m, 11)}  {_num(e.speed_mps, 10, 2)}"
        f"  {'ON' if e.warning else 'off':>7}" + _flags(e)
    )


def figure5_line(t_s: float, e: Evaluation) -> str:
    """One line of the GLOSA display (the paper's Figure 5 fields), ``-1`` = n/a.

    >>> from glosa_core.app import Evaluation, Reason
    >>> line = figure5_line(0.5, Evaluation(time_unix_s=0.0, reason=Reason.NO_LANE, speed_mps=3))
    >>> line.split()
    ['0.5', '-1', '4', 'No', 'Recommendation', '-1', '-1', '-1', '-1', '[no-lane]']
    """
    light = _NA if e.color is None else e.color.value
    return (
        f"{t_s:7.1f}  {_num(e.distance_m, 11)}  {_STATE_NAMES[int(e.approach_state)]:<24}"
        f"  {light:<7}  {_num(e.min_speed_mps, 8, 2)}  {_num(e.max_speed_mps, 8, 2)}"
        f"  {_num(e.time_to_green_s, 11)}" + _flags(e)
    )


def table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> list[str]:
    """Left-aligned plain-text table lines.

    >>> table(["a", "bb"], [["x", "y"]])
    ['a  bb', '-  --', 'x  y']
    """
    widths = [max(len(h), *(len(r[i]) for r in rows)) for i, h in enumerate(header)]
    lines = ["  ".join(h.ljust(w) for h, w in zip(header, widths, strict=True)).rstrip()]
    lines.append("  ".join("-" * w for w in widths))
    lines += ["  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)).rstrip() for r in rows]
    return lines
