"""A worked example of an on-board unit loop: from message bytes to the driver's display.

What an OBU does, in the order it happens (``docs/integration.md`` walks through it):

1. bytes arrive from the radio stack's decoder (here: pycrate JER JSON, the form of the
   built-in example MAP; XER and ODE JSON go through the same ``read_message``);
2. ``read_message`` turns them into typed messages (``DecodedMessage``);
3. an ``ObuSession`` holds them: the MAP compiled once (it is re-sent at 1 Hz), the SPaT
   replaced at every message (10 Hz);
4. every GNSS fix (10 Hz) becomes a ``Fix`` and one ``ObuSession.evaluate`` call;
5. the ``Evaluation`` fills the display: the paper's RLVW (Figure 3) and GLOSA (Figure 5)
   fields.

The roadside unit and the vehicle are simulated here (a fixed-time signal, a driver who
aims at the middle of the advised band); everything between the bytes and the display is the
library's. Run from the repository root, after ``pip install -e .``::

    python examples/obu_loop.py

It prints one display line per second and a last line saying on which light the
vehicle crossed the stop line (exit status 0 on green); ``tests/test_examples.py`` runs it
and checks both.
"""

from __future__ import annotations

import datetime as dt
import json
import math
from importlib.resources import files

from glosa_core.app import AppConfig, Evaluation, Fix, Reason
from glosa_core.edition import J2735Edition
from glosa_core.readers import read_message
from glosa_core.session import ObuSession
from glosa_core.signal import SignalColor
from glosa_core.timemark import encode_time_mark, seconds_of_hour

EDITION = J2735Edition.J2735_2016  # what the roadside unit follows (AppConfig's default)
START_UNIX_S = 1733852075.0  # 2024-12-10T17:34:35Z, fixed so the output is reproducible
INTERSECTION_ID = 1001  # the built-in example intersection
LANE_ID = 1  # its eastbound ingress lane, controlled by signal group 2
SIGNAL_GROUP = 2
RED_LEFT_S = 14.0  # the signal is red for 14 s more when the run starts, then green 20 s
GREEN_S = 20.0
START_DISTANCE_M = 110.0  # the vehicle starts 110 m before the stop line ...
START_SPEED_MPS = 11.0  # ... at 11 m/s (40 km/h, the MAP's vehicleMaxSpeed)
FIX_PERIOD_S = 0.1  # GNSS and SPaT at 10 Hz, MAP at 1 Hz
DECEL_MPS2 = 1.5  # the simulated driver's comfortable change of speed


# ------------------------------------------------------------------ the roadside unit


def map_bytes() -> bytes:
    """The MAP as the radio stack hands it over: the built-in example, pycrate JER."""
    return files("glosa_core.data").joinpath("example_map.jer.json").read_bytes()


def spat_bytes(now_unix_s: float) -> bytes:
    """The SPaT the roadside unit sends at ``now_unix_s``, pycrate JER.

    moy is the minute of the UTC year, timeStamp the milliseconds in that minute; the
    TimeMarks (minEndTime ...) are tenths of a second in the hour, encoded with
    ``encode_time_mark`` as a producer does.
    """
    moment = dt.datetime.fromtimestamp(now_unix_s, dt.UTC)
    year_start = dt.datetime(moment.year, 1, 1, tzinfo=dt.UTC)
    moy = int((moment - year_start).total_seconds() // 60)
    stamp_ms = round((now_unix_s % 60.0) * 1000.0) % 60000
    now_s = seconds_of_hour(now_unix_s)
    green_start = START_UNIX_S + RED_LEFT_S
    if now_unix_s < green_start:
        state, end = "stop-And-Remain", green_start
    else:
        state, end = "protected-Movement-Allowed", green_start + GREEN_S

    def mark(at_unix_s: float) -> int:
        return encode_time_mark(at_unix_s - now_unix_s, now_s, edition=EDITION)

    body = {
        "messageId": 19,
        "value": {
            "timeStamp": moy,
            "intersections": [
                {
                    "id": {"id": INTERSECTION_ID},
                    "revision": 1,
                    "status": "0020",  # fixedTimeOperation
                    "moy": moy,
                    "timeStamp": stamp_ms,
                    "states": [
                        {
                            "signalGroup": SIGNAL_GROUP,
                            "state-time-speed": [
                                {
                                    "eventState": state,
                                    "timing": {"minEndTime": mark(end), "maxEndTime": mark(end)},
                                }
                            ],
                        }
                    ],
                }
            ],
        },
    }
    return json.dumps(body).encode()


# --------------------------------------------------------------------------- the display

STATE_NAMES = {1: "waiting for green", 2: "RLVW", 3: "speed advisory", 4: "no recommendation"}


def display(t_s: float, e: Evaluation) -> str:
    """One line of the driver's display from an Evaluation (-1 where not applicable)."""

    def num(x: float | None, fmt: str = ".1f") -> str:
        return "-1" if x is None else format(x, fmt)

    light = "-1" if e.color is None else e.color.value
    band = (
        "-1"
        if e.min_speed_mps is None or e.max_speed_mps is None
        else f"{e.min_speed_mps:.1f}..{e.max_speed_mps:.1f} m/s"
    )
    warning = "RED LIGHT WARNING" if e.warning else "warning off"
    line = (
        f"t={t_s:5.1f} s  lane {e.lane_id if e.lane_id is not None else -1}"
        f"  {light} {num(e.remaining_s)} s  {num(e.distance_m)} m  {e.speed_mps:.1f} m/s"
        f"  {warning}  {int(e.approach_state)} {STATE_NAMES[int(e.approach_state)]}  {band}"
    )
    return line if e.reason is Reason.OK else f"{line}  [{e.reason.value}]"


# ------------------------------------------------------------------------------ the loop


def main() -> int:
    session = ObuSession(AppConfig(edition=EDITION))
    map_message = map_bytes()
    session.receive(read_message(map_message), receive_unix_s=START_UNIX_S)
    # Where lane 1 lies, to simulate the GNSS: its first two nodes, in the MAP's own
    # frame (node 0 is the stop line; the lane runs west from it).
    (prepared,) = session.maps
    compiled = prepared.compiled
    lane_index = compiled.lane_index(LANE_ID)
    assert lane_index is not None
    xy = compiled.placements[lane_index].xy_m
    assert xy is not None
    (x0, y0), (x1, y1) = (float(v) for v in xy[0]), (float(v) for v in xy[1])
    length = math.hypot(x1 - x0, y1 - y0)
    ux, uy = (x1 - x0) / length, (y1 - y0) / length  # from the stop line, upstream
    heading_deg = math.degrees(math.atan2(-ux, -uy)) % 360.0  # the direction of travel

    distance, speed = START_DISTANCE_M, START_SPEED_MPS
    crossed: Evaluation | None = None
    last: Evaluation | None = None
    for k in range(1, 400):
        t = START_UNIX_S + k * FIX_PERIOD_S
        if k % 10 == 0:  # the MAP again, as RSUs repeat it: held, not recompiled
            session.receive(read_message(map_message), receive_unix_s=t - 0.01)
        session.receive(read_message(spat_bytes(t - 0.03)), receive_unix_s=t - 0.02)
        # The vehicle: the driver aims at the middle of the advised band when there is
        # one, else at the speed limit, changing speed by DECEL_MPS2 at most.
        target = START_SPEED_MPS
        if last is not None and last.min_speed_mps is not None and last.max_speed_mps is not None:
            target = 0.5 * (last.min_speed_mps + last.max_speed_mps)
        step = DECEL_MPS2 * FIX_PERIOD_S
        speed = min(speed + step, target) if target > speed else max(speed - step, target)
        distance -= speed * FIX_PERIOD_S
        if distance < 0.0:
            crossed = last
            break
        position = compiled.frame.from_enu(x0 + ux * distance, y0 + uy * distance, 0.0)
        fix = Fix(
            time_unix_s=t,
            lat_deg=position.lat_deg,
            lon_deg=position.lon_deg,
            speed_mps=speed,
            heading_deg=heading_deg,
        )
        last = session.evaluate(fix)
        if k % 10 == 0:
            print(display(k * FIX_PERIOD_S, last))
    if crossed is None or crossed.color is None:
        print("the vehicle did not reach the stop line with a light shown")
        return 1
    t_cross = crossed.time_unix_s - START_UNIX_S
    print(f"crossed the stop line at t={t_cross:.1f} s on {crossed.color.value}")
    return 0 if crossed.color is SignalColor.GREEN else 1


if __name__ == "__main__":
    raise SystemExit(main())
