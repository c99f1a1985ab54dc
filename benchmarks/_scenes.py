"""Seeded benchmark scenes: an approach along one ingress lane, with a fixed-time signal.

Everything here is setup (outside the timed loops): it builds the fixes a vehicle would
report at 10 Hz driving towards the stop line of one ingress lane, and for each fix the
SPaT an RSU running a fixed-time plan would have sent just before it.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Final

import numpy as np

import glosa_core
from glosa_core.app import Fix, PreparedMap, ReceivedSpat, prepare_map
from glosa_core.geometry import CompiledIntersection
from glosa_core.mapdata import IntersectionReferenceId, MapData
from glosa_core.readers import read_map
from glosa_core.signal import MovementPhaseState
from glosa_core.spat import (
    IntersectionState,
    IntersectionStatus,
    MovementEvent,
    MovementState,
    Spat,
    TimeChangeDetails,
)

SEED: Final = 20261212
T0_UNIX_S: Final = 1733852080.0  # 2024-12-10T17:34:40Z, the 12111 sample's hour
_YEAR_2024_UNIX_S: Final = 1704067200.0
CYCLE_S: Final = 60.0  # fixed-time plan: green 27 s, yellow 3 s, red 30 s
GREEN_S: Final = 27.0
YELLOW_S: Final = 3.0
FIX_PERIOD_S: Final = 0.1  # 10 Hz GNSS
SPEED_MPS: Final = 10.0
LATERAL_SIGMA_M: Final = 0.5
HEADING_SIGMA_DEG: Final = 3.0
APPROACH_M: Final = 150.0  # the vehicle starts this far (along the lane) from the line
SAMPLE_12110: Final = "jpo-ode__12110_MAP__ode-json-v8.json"


def samples_dir() -> Path:
    """The real samples, located as the tests do."""
    env = os.environ.get("GLOSA_SAMPLES")
    candidates = [Path(env)] if env else []
    candidates += [
        Path(__file__).resolve().parents[1].parent / "shared" / "samples" / "j2735",
        Path("/work/shared/samples/j2735"),
    ]
    for c in candidates:
        if c.is_dir():
            return c
    raise SystemExit("samples folder not found (set GLOSA_SAMPLES)")


def map_12110() -> MapData:
    return read_map((samples_dir() / SAMPLE_12110).read_text())


def map_example() -> MapData:
    path = Path(glosa_core.__file__).parent / "data" / "example_map.jer.json"
    return read_map(path.read_text())


@dataclass(frozen=True, slots=True, kw_only=True)
class Approach:
    """One seeded approach: fixes and, per fix, the SPaT held at that fix."""

    name: str
    prepared: tuple[PreparedMap, ...]
    lane_id: int
    east_m: np.ndarray
    north_m: np.ndarray
    heading_deg: np.ndarray
    lat_deg: np.ndarray
    lon_deg: np.ndarray
    speed_mps: np.ndarray
    fixes: tuple[Fix, ...]
    maps: tuple[tuple[PreparedMap, ...], ...]
    spats: tuple[ReceivedSpat, ...]

    @property
    def compiled(self) -> CompiledIntersection:
        return self.prepared[0].compiled


def _mark_ds(unix_s: float) -> int:
    return round((unix_s % 3600.0) * 10.0) % 36000


def _phase_events(t: float, offset_s: float) -> tuple[MovementEvent, ...]:
    """The current event and the two after it of the fixed-time plan at time ``t``."""
    cycle_start = math.floor((t - offset_s) / CYCLE_S) * CYCLE_S + offset_s
    phases = (
        (MovementPhaseState.PROTECTED_MOVEMENT_ALLOWED, 0.0, GREEN_S),
        (MovementPhaseState.PROTECTED_CLEARANCE, GREEN_S, GREEN_S + YELLOW_S),
        (MovementPhaseState.STOP_AND_REMAIN, GREEN_S + YELLOW_S, CYCLE_S),
    )
    plan = []
    for k in range(2):
        base = cycle_start + k * CYCLE_S
        plan += [(state, base + a, base + b) for state, a, b in phases]
    i = next(i for i, (_, a, b) in enumerate(plan) if a <= t < b)
    events = []
    for state, _a, b in plan[i : i + 3]:
        end = _mark_ds(b)
        events.append(
            MovementEvent(state=state, timing=TimeChangeDetails(min_end_ds=end, max_end_ds=end))
        )
    return tuple(events)


def spat_at(ident: IntersectionReferenceId, groups: tuple[int, ...], message_unix_s: float) -> Spat:
    """The SPaT of the fixed-time plan at ``message_unix_s`` (moy and timeStamp set)."""
    since_year = message_unix_s - _YEAR_2024_UNIX_S
    moy = int(since_year // 60.0)
    ms = round((since_year - moy * 60.0) * 1000.0)
    if ms >= 60000:
        moy, ms = moy + 1, ms - 60000
    states = tuple(
        MovementState(signal_group=g, events=_phase_events(message_unix_s, 7.0 * i))
        for i, g in enumerate(groups)
    )
    ist = IntersectionState(
        id=ident,
        revision=1,
        status=IntersectionStatus(0),
        states=states,
        moy=moy,
        timestamp_ms=ms,
    )
    return Spat(intersections=(ist,))


def approach(name: str, message: MapData, lane_id: int, n_fixes: int, seed: int) -> Approach:
    """``n_fixes`` fixes at 10 Hz along lane ``lane_id``, repeated from ``APPROACH_M``."""
    rng = np.random.default_rng(seed)
    prepared = prepare_map(message, receive_unix_s=T0_UNIX_S - 0.5)
    c = prepared[0].compiled
    lane_i = c.lane_index(lane_id)
    assert lane_i is not None
    rows = c.lane_segments[lane_i]
    length = max(c.seg_s0_m[r[0]] + c.seg_len_m[r[0]] for r in rows)
    start = min(APPROACH_M, length - 1.0)
    arc = start - (np.arange(n_fixes) * SPEED_MPS * FIX_PERIOD_S) % start
    east = np.empty(n_fixes)
    north = np.empty(n_fixes)
    heading = np.empty(n_fixes)
    for k, s_m in enumerate(arc):
        s = next(r for r in rows if c.seg_s0_m[r[0]] <= s_m <= c.seg_s0_m[r[0]] + c.seg_len_m[r[0]])
        seg, ax, ay, dx, dy, _len2 = s
        t = (s_m - c.seg_s0_m[seg]) / c.seg_len_m[seg]
        length_m = c.seg_len_m[seg]
        lateral = rng.normal(0.0, LATERAL_SIGMA_M)
        east[k] = ax + t * dx - dy / length_m * lateral
        north[k] = ay + t * dy + dx / length_m * lateral
        heading[k] = (c.seg_heading_deg[seg] + rng.normal(0.0, HEADING_SIGMA_DEG)) % 360.0
    geo = c.frame.from_enu_array(east, north)
    speed = np.clip(rng.normal(SPEED_MPS, 0.3, n_fixes), 0.0, None)
    times = T0_UNIX_S + np.arange(n_fixes) * FIX_PERIOD_S
    fixes = tuple(
        Fix(
            time_unix_s=float(times[k]),
            lat_deg=float(geo.lat_deg[k]),
            lon_deg=float(geo.lon_deg[k]),
            speed_mps=float(speed[k]),
            heading_deg=float(heading[k]),
        )
        for k in range(n_fixes)
    )
    geometry = prepared[0].geometry
    # The MAP is re-sent at 1 Hz: the copy held at each fix arrived at the last whole second.
    maps = tuple(
        tuple(
            PreparedMap(p.geometry, p.compiled, float(math.floor(times[k] - 0.01)))
            for p in prepared
        )
        for k in range(n_fixes)
    )
    groups = tuple(sorted({g for gs in c.lane_signal_groups for g in gs}))
    spats = tuple(
        ReceivedSpat(
            spat=spat_at(geometry.id, groups, float(times[k]) - 0.05),
            receive_unix_s=float(times[k]) - 0.03,
        )
        for k in range(n_fixes)
    )
    return Approach(
        name=name,
        prepared=prepared,
        lane_id=lane_id,
        east_m=east,
        north_m=north,
        heading_deg=heading,
        lat_deg=geo.lat_deg,
        lon_deg=geo.lon_deg,
        speed_mps=speed,
        fixes=fixes,
        maps=maps,
        spats=spats,
    )
