"""A replay recipe for the shipped J2735 captures: the 12110 MAP with the 12111 SPaT.

The captures (``shared/samples/j2735``, see its SOURCES.md) hold one MAP of intersection
12110 and one SPaT of intersection 12111, each in an ODE envelope whose ``odeReceivedAt``
is the receive time. Replayed as captured, no fix gets advice, for three reasons that
this script takes away one at a time (``docs/integration.md``, "Replaying the shipped
samples"):

1. the MAP was received 138 s before the SPaT, past ``AppConfig.max_map_age_s`` (30 s):
   for a replay of single captured messages, widen it;
2. the SPaT names intersection 12111, the MAP 12110 (the captures have no SPaT of 12110):
   an intersection alias 12111 -> 12110 links them. This pairs the signal state of one
   intersection with the lanes of another: it shows the plumbing, not the real signal at
   12110;
3. the SPaT was received 5.18 s after its own timeStamp, and it is the only one: every
   fix is more than ``max_spat_age_s`` (1 s) after it. Widen it to cover the lag and the
   2 s drive (8 s).

The vehicle: 20 fixes at 10 Hz from 0.1 s after the SPaT's receive time, at 10 m/s on
ingress lane 23 of 12110 (signal group 2, green in the capture), from 60 m before its stop
line. Run from the repository root::

    python examples/replay_samples.py [SAMPLES_DIR]

SAMPLES_DIR defaults to ``$GLOSA_SAMPLES``, else ``../shared/samples/j2735`` beside the
repository. ``tests/test_examples.py`` runs it and checks the reasons of each step.
"""

from __future__ import annotations

import math
import os
import sys
from collections import Counter
from collections.abc import Mapping
from pathlib import Path

from glosa_core.app import AppConfig, Evaluation, Fix
from glosa_core.geometry import compile_intersection
from glosa_core.mapdata import MapData
from glosa_core.readers import DecodedMessage, read_message
from glosa_core.session import ObuSession
from glosa_core.spat import Spat

MAP_FILE = "jpo-ode__12110_MAP__ode-json-v8.json"
SPAT_FILE = "jpo-ode__12111_SPAT__ode-json-v8.json"
LANE_ID = 23  # an ingress lane of 12110 whose connection is on signal group 2
START_DISTANCE_M = 60.0
SPEED_MPS = 10.0
FIXES = 20
FIX_PERIOD_S = 0.1


def samples_dir(argv: list[str]) -> Path:
    if len(argv) > 1:
        return Path(argv[1])
    env = os.environ.get("GLOSA_SAMPLES")
    if env:
        return Path(env)
    return Path(__file__).resolve().parents[1].parent / "shared" / "samples" / "j2735"


def drive(map_message: MapData, start_unix_s: float) -> list[Fix]:
    """The fixes: along lane 23's first segment towards its stop line (node 0)."""
    compiled = compile_intersection(map_message.intersections[0])
    index = compiled.lane_index(LANE_ID)
    assert index is not None
    xy = compiled.placements[index].xy_m
    assert xy is not None
    (x0, y0), (x1, y1) = (float(v) for v in xy[0]), (float(v) for v in xy[1])
    length = math.hypot(x1 - x0, y1 - y0)
    ux, uy = (x1 - x0) / length, (y1 - y0) / length  # from the stop line, upstream
    heading_deg = math.degrees(math.atan2(-ux, -uy)) % 360.0  # the direction of travel
    fixes = []
    for k in range(FIXES):
        d = START_DISTANCE_M - SPEED_MPS * FIX_PERIOD_S * k
        p = compiled.frame.from_enu(x0 + ux * d, y0 + uy * d, 0.0)
        fixes.append(
            Fix(
                time_unix_s=start_unix_s + FIX_PERIOD_S * k,
                lat_deg=p.lat_deg,
                lon_deg=p.lon_deg,
                speed_mps=SPEED_MPS,
                heading_deg=heading_deg,
            )
        )
    return fixes


def replay(
    map_message: DecodedMessage,
    spat_message: DecodedMessage,
    fixes: list[Fix],
    config: AppConfig,
    aliases: Mapping[int, int],
) -> list[Evaluation]:
    """The messages at their envelopes' receive times, then the fixes, through a session."""
    session = ObuSession(config, intersection_aliases=aliases)
    session.receive(map_message)  # receive time: the envelope's odeReceivedAt
    session.receive(spat_message)
    return [session.evaluate(f) for f in fixes]


def summary(evaluations: list[Evaluation]) -> str:
    counts = Counter(e.reason.value for e in evaluations)
    return ", ".join(f"{reason} x{n}" for reason, n in sorted(counts.items()))


def main(argv: list[str]) -> int:
    folder = samples_dir(argv)
    if not (folder / MAP_FILE).is_file() or not (folder / SPAT_FILE).is_file():
        print(f"samples not found in {folder}", file=sys.stderr)
        return 2
    map_message = read_message((folder / MAP_FILE).read_bytes())
    spat_message = read_message((folder / SPAT_FILE).read_bytes())
    assert isinstance(map_message.message, MapData)
    assert isinstance(spat_message.message, Spat)
    assert map_message.received_at_unix_s is not None
    assert spat_message.received_at_unix_s is not None
    spat_state = spat_message.message.intersections[0]
    print(f"MAP  received {map_message.received_at_unix_s:.3f} (odeReceivedAt)")
    print(
        f"SPaT received {spat_message.received_at_unix_s:.3f}, timeStamp {spat_state.timestamp_ms}"
        " ms in the minute"
    )
    fixes = drive(map_message.message, spat_message.received_at_unix_s + FIX_PERIOD_S)

    alias = {12111: 12110}
    steps: list[tuple[str, AppConfig, Mapping[int, int]]] = [
        ("as captured", AppConfig(), {}),
        ("1. max_map_age_s=300", AppConfig(max_map_age_s=300.0), {}),
        ("2. + alias 12111->12110", AppConfig(max_map_age_s=300.0), alias),
        ("3. + max_spat_age_s=8", AppConfig(max_map_age_s=300.0, max_spat_age_s=8.0), alias),
    ]
    results: list[Evaluation] = []
    for name, config, aliases in steps:
        results = replay(map_message, spat_message, fixes, config, aliases)
        print(f"{name:<26} {summary(results)}")

    print("last step, fix by fix:")
    print("   t(s)  reason          lane  group  phase                        remaining(s)  age(s)")
    t0 = fixes[0].time_unix_s
    for e in results:
        phase = "-1" if e.phase_state is None else e.phase_state.asn1_name
        remaining = "-1" if e.remaining_s is None else f"{e.remaining_s:.1f}"
        age = "-1" if e.spat_age_s is None else f"{e.spat_age_s:.2f}"
        lane = -1 if e.lane_id is None else e.lane_id
        group = -1 if e.signal_group is None else e.signal_group
        print(
            f"{e.time_unix_s - t0:7.1f}  {e.reason.value:<14}  {lane:>4}  {group:>5}  {phase:<27}"
            f"  {remaining:>12}  {age:>6}"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv))
