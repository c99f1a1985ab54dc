"""A large synthetic deployment log from the simulator, faults mixed in (I/O; seeded).

``glosa-core analyze-corpus --out DIR --vehicles N --intersections K [...]`` (or
``python -m glosa_core.analysis.corpus``) writes:

* ``DIR/rsu-KKK.*``, one file per intersection: its MAP at 1 Hz and its SPaT at 10 Hz;
* ``DIR/obu-FFF.*``, ``--files`` files: the BSMs (10 Hz) of the vehicles, vehicle ``v``
  in file ``v mod F``, each file in receive-time order;
* ``DIR/manifest.json``: the parameters and what was written (records, faults by kind).

Intersections: the shipped example MAP moved on a grid 0.01 degree apart (ids 1001 + k).
Each has one fixed-time controller (green 20 s, yellow 3 s, red 20 s, a seeded offset)
for signal group 2 (lane 1) and one half a cycle later for signal group 6 (lane 2).
Vehicles: drives taken from a pool of simulator runs (the five scenarios with seeded GPS
noise), each put at a seeded intersection, on lane 1 or mirrored onto lane 2, at a seeded
start time in ``[0, --duration-s)``. The drives are plausible, not closed loop: the
driver reacted to the scenario's own light, not to this corpus's.

Faults, each with probability ``--fault-rate`` per record (seeded): *corrupt* (a BSM line
cut short, or a BSM speed beyond DE_Speed; a garbage line among the SPaTs), *reordered*
(a line written after the next one), *stale* (a SPaT stamped 2 s before it is received,
and SPaT outages of 2 s), *contradictory* (a SPaT whose likelyTime lies outside
minEndTime..maxEndTime).

Forms: ``--form ode`` (ODE JSON lines, schema 8, ``odeReceivedAt``) or ``--form script``
(``KIND,<ms offset>,<json>`` lines with offsets from ``--start-unix-s``: analyse them with
``--script-start-unix-s`` set to it).
"""

from __future__ import annotations

import argparse
import dataclasses
import functools
import heapq
import json
import math
import random
import sys
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any, Final, TextIO, final

from glosa_core.readers._build import (
    _LANE_DIRECTION_BITS,
    _LANE_SHARING_BITS,
    _LANE_TYPE_BITS,
    _MANEUVER_BITS,
    _STATUS_BITS,
)
from glosa_core.sim.controller import FixedTimeController
from glosa_core.sim.gps import GpsNoise
from glosa_core.sim.output import utc_iso
from glosa_core.sim.scenarios import DEFAULT_START_UNIX_S, SCENARIOS, run_scenario
from glosa_core.spat import Spat

__all__ = [
    "FIRST_INTERSECTION_ID",
    "CorpusParams",
    "CorpusWritten",
    "add_corpus_arguments",
    "corpus_main",
    "corpus_main_args",
    "write_corpus",
]

FIRST_INTERSECTION_ID: Final = 1001
GRID_STEP_DEG: Final = 0.01  # intersections 0.01 degree apart (about 1.1 km north)
GRID_COLUMNS: Final = 10
GREEN_S: Final = 20.0
YELLOW_S: Final = 3.0
RED_S: Final = 20.0
SPAT_PERIOD_S: Final = 0.1
MAP_PERIOD_S: Final = 1.0
SPAT_LATENCY_S: Final = 0.02
BSM_LATENCY_S: Final = 0.03
STALE_STAMP_S: Final = 2.0  # a stale SPaT was stamped this long before it is received
OUTAGE_S: Final = 2.0  # a SPaT outage lasts this long
NOISE_SEEDS: Final = 4  # GPS noise seeds per scenario in the drive pool
TAIL_S: Final = 45.0  # the RSUs send this long after the last start (the longest drive)
_LANE_GROUPS: Final = (2, 6)  # lane 1 and its mirror, lane 2
_RX_FORMAT: Final = '{{"metadata": {{"odeReceivedAt": "{rx}", "schemaVersion": 8}}, "payload":'
_BSM_TYPE: Final = "us.dot.its.jpo.ode.plugin.j2735.J2735Bsm"


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class CorpusParams:
    """What to write (see the module docstring)."""

    vehicles: int
    intersections: int
    files: int = 4
    duration_s: float = 600.0
    fault_rate: float = 0.01
    seed: int = 0
    form: str = "ode"
    start_unix_s: float = DEFAULT_START_UNIX_S


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class CorpusWritten:
    """The files written and what they hold."""

    rsu_files: tuple[Path, ...]
    obu_files: tuple[Path, ...]
    maps: int
    spats: int
    bsms: int
    faults: dict[str, int]

    @property
    def files(self) -> tuple[Path, ...]:
        """Every log file (RSU files first)."""
        return self.rsu_files + self.obu_files


# ----------------------------------------------------------------------------- ODE spelling


def _named_bits(hex_text: str, names: tuple[str, ...]) -> dict[str, bool]:
    data = bytes.fromhex(hex_text)
    flags = [bool(data[i >> 3] >> (7 - (i & 7)) & 1) for i in range(len(data) * 8)]
    return {name: flags[i] for i, name in enumerate(names) if i < len(flags)}


def _ode_lane(lane: dict[str, object]) -> dict[str, object]:
    out = dict(lane)
    attributes = dict(lane["laneAttributes"])  # type: ignore[call-overload]
    attributes["directionalUse"] = _named_bits(attributes["directionalUse"], _LANE_DIRECTION_BITS)
    attributes["sharedWith"] = _named_bits(attributes["sharedWith"], _LANE_SHARING_BITS)
    ((alt, hex_bits),) = attributes["laneType"].items()
    type_names = next(n for t, (n, _size) in _LANE_TYPE_BITS.items() if t.value == alt)
    attributes["laneType"] = {alt: _named_bits(hex_bits, type_names)}
    out["laneAttributes"] = attributes
    if "maneuvers" in lane:
        out["maneuvers"] = _named_bits(lane["maneuvers"], _MANEUVER_BITS)  # type: ignore[arg-type]
    connections = []
    for c in lane.get("connectsTo", []):  # type: ignore[attr-defined]
        c = dict(c)
        connecting = dict(c["connectingLane"])
        if "maneuver" in connecting:
            connecting["maneuver"] = _named_bits(connecting["maneuver"], _MANEUVER_BITS)
        c["connectingLane"] = connecting
        connections.append(c)
    if connections:
        out["connectsTo"] = connections
    return out


def _example_jer() -> dict[str, object]:
    text = resources.files("glosa_core.data").joinpath("example_map.jer.json").read_text()
    body: dict[str, object] = dict(json.loads(text)["value"])
    return body


def _ref_of(k: int) -> tuple[float, float]:
    """The reference point (lat, lon degrees) of intersection ``k``."""
    g: dict[str, Any] = _example_jer()["intersections"][0]  # type: ignore[index]
    lat, lon = g["refPoint"]["lat"] / 1e7, g["refPoint"]["long"] / 1e7
    return (
        round(lat + (k // GRID_COLUMNS) * GRID_STEP_DEG, 7),
        round(lon + (k % GRID_COLUMNS) * GRID_STEP_DEG, 7),
    )


def ode_map_body(k: int) -> dict[str, object]:
    """The MAP of intersection ``k`` in ODE JSON spelling."""
    body = _example_jer()
    g: dict[str, Any] = dict(body["intersections"][0])  # type: ignore[index]
    lat, lon = _ref_of(k)
    g["id"] = {"id": FIRST_INTERSECTION_ID + k}
    elevation_m = g["refPoint"]["elevation"] / 10
    g["refPoint"] = {"latitude": lat, "longitude": lon, "elevation": elevation_m}
    g["laneSet"] = [_ode_lane(lane) for lane in g["laneSet"]]
    body["intersections"] = [g]
    return body


def ode_spat_body(spat: Spat, *, likely_outside: bool = False) -> dict[str, object]:
    """A SPaT model in ODE JSON spelling (``likely_outside``: the first movement's current
    likelyTime just past its maxEndTime, a contradiction)."""
    states = []
    for s in spat.intersections:
        movements = []
        for n, m in enumerate(s.states):
            events = []
            for j, e in enumerate(m.events):
                event: dict[str, object] = {"eventState": e.state.name}
                if e.timing is not None:
                    t = e.timing
                    timing = {
                        "startTime": t.start_ds,
                        "minEndTime": t.min_end_ds,
                        "maxEndTime": t.max_end_ds,
                        "likelyTime": t.likely_ds,
                    }
                    if likely_outside and n == 0 and j == 0 and t.max_end_ds is not None:
                        timing["likelyTime"] = (t.max_end_ds + 50) % 36000
                    event["timing"] = {k: v for k, v in timing.items() if v is not None}
                events.append(event)
            movements.append(
                {"signalGroup": m.signal_group, "state_time_speed": {"movementEventList": events}}
            )
        status = int(s.status)
        states.append(
            {
                "id": {"id": s.id.id},
                "revision": s.revision,
                "status": {n: bool(status >> i & 1) for i, n in enumerate(_STATUS_BITS)},
                "moy": s.moy,
                "timeStamp": s.timestamp_ms,
                "states": {"movementList": movements},
            }
        )
    return {"intersectionStateList": {"intersectionStatelist": states}}


def _data_type(kind: str) -> str:
    name = {"MAP": "J2735MAP", "SPAT": "J2735SPAT", "BSM": "J2735Bsm"}[kind]
    return f"us.dot.its.jpo.ode.plugin.j2735.{name}"


class _Form:
    """Writes a record as an ODE JSON line or a script line."""

    __slots__ = ("_script", "_start")

    def __init__(self, form: str, start_unix_s: float) -> None:
        self._script = form == "script"
        self._start = start_unix_s

    def line(self, kind: str, receive_unix_s: float, data_json: str) -> str:
        payload = f'{{"dataType": "{_data_type(kind)}", "data": {data_json}}}'
        if self._script:
            ms = max(round((receive_unix_s - self._start) * 1000.0), 0)
            meta = '{"odeReceivedAt": "@ISO_DATE_TIME@", "schemaVersion": 8}'
            return f'{kind},{ms},{{"metadata": {meta}, "payload": {payload}}}'
        return _RX_FORMAT.format(rx=utc_iso(receive_unix_s)) + f" {payload}}}"


# ----------------------------------------------------------------------------- drives


@final
@dataclass(frozen=True, slots=True)
class _Point:
    t_s: float  # from the drive's start
    dlat_deg: float  # from the example reference point
    dlon_deg: float
    speed_mps: float
    heading_deg: float | None


@functools.cache
def _drive_pool() -> tuple[tuple[_Point, ...], ...]:
    """The drives (simulated once per process: the same for every corpus)."""
    ref_lat, ref_lon = _ref_of(0)
    pool = []
    for sc in SCENARIOS:
        for seed in range(NOISE_SEEDS):
            noise = GpsNoise(position_m=0.5, speed_mps=0.1, heading_deg=2.0, seed=seed)
            run = run_scenario(sc, noise=noise)
            t0 = run.steps[0].fix.time_unix_s
            pool.append(
                tuple(
                    _Point(
                        round(s.fix.time_unix_s - t0, 3),
                        s.fix.lat_deg - ref_lat,
                        s.fix.lon_deg - ref_lon,
                        s.fix.speed_mps,
                        s.fix.heading_deg,
                    )
                    for s in run.steps
                )
            )
    return tuple(pool)


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class _Vehicle:
    hex_id: str
    drive: int
    intersection: int
    mirrored: bool
    start_unix_s: float


def _vehicle_hex(v: int, seed: int) -> str:
    return f"{(v * 2654435761 + seed * 40503) % (1 << 32):08X}"  # distinct for v < 2**32


def _bsm_events(
    vehicle: _Vehicle, drive: Sequence[_Point], out: _Form
) -> Iterator[tuple[float, str]]:
    ref_lat, ref_lon = _ref_of(vehicle.intersection)
    sign = -1.0 if vehicle.mirrored else 1.0
    for n, p in enumerate(drive):
        t = round(vehicle.start_unix_s + p.t_s, 3)
        heading = p.heading_deg
        if heading is not None and vehicle.mirrored:
            heading = (heading + 180.0) % 360.0
        speed_units = round(p.speed_mps * 50)
        heading_json = (
            "null" if heading is None else str(round(round(heading * 80) % 28800 / 80, 4))
        )
        data = (
            f'{{"coreData": {{"msgCnt": {n % 128}, "id": "{vehicle.hex_id}",'
            f' "secMark": {round(t * 1000) % 60000},'
            f' "position": {{"latitude": {round((ref_lat + sign * p.dlat_deg) * 1e7) / 1e7},'
            f' "longitude": {round((ref_lon + sign * p.dlon_deg) * 1e7) / 1e7}}},'
            f' "speed": {round(speed_units / 50, 2)}, "heading": {heading_json}}}}}'
        )
        rx = round(t + BSM_LATENCY_S, 3)
        yield rx, out.line("BSM", rx, data)


def _controllers(k: int, rng: random.Random) -> tuple[FixedTimeController, FixedTimeController]:
    cycle = GREEN_S + YELLOW_S + RED_S
    offset = round(rng.uniform(0.0, cycle), 1)
    iid = FIRST_INTERSECTION_ID + k
    a, b = (
        FixedTimeController(
            green_s=GREEN_S,
            yellow_s=YELLOW_S,
            red_s=RED_S,
            offset_s=offset + shift,
            intersection_id=iid,
            signal_group=group,
        )
        for group, shift in zip(_LANE_GROUPS, (0.0, GREEN_S + YELLOW_S), strict=True)
    )
    return a, b


def _spat_at(controllers: tuple[FixedTimeController, FixedTimeController], unix_s: float) -> Spat:
    first, second = (c.spat_at(unix_s) for c in controllers)
    (a,), (b,) = first.intersections, second.intersections
    return Spat(intersections=(dataclasses.replace(a, states=a.states + b.states),))


class _Faults:
    """Seeded fault decisions and their counts."""

    __slots__ = ("counts", "rate", "rng")

    def __init__(self, rate: float, rng: random.Random) -> None:
        self.rate = rate
        self.rng = rng
        self.counts: dict[str, int] = {
            "corrupt": 0,
            "reordered": 0,
            "stale": 0,
            "outage": 0,
            "contradictory": 0,
        }

    def hit(self, kind: str) -> bool:
        if self.rate > 0.0 and self.rng.random() < self.rate:
            self.counts[kind] += 1
            return True
        return False


def _write_lines(lines: Iterator[str], path: Path, faults: _Faults) -> int:
    """Write lines, swapping a line with the next one where a reorder fault hits."""
    n = 0
    held: str | None = None
    with open(path, "w", encoding="utf-8") as handle:
        for line in lines:
            n += 1
            if held is not None:
                handle.write(line + "\n" + held + "\n")
                held = None
            elif faults.hit("reordered"):
                held = line
            else:
                handle.write(line + "\n")
        if held is not None:
            handle.write(held + "\n")
    return n


def _rsu_lines(
    k: int, params: CorpusParams, rng: random.Random, faults: _Faults, out: _Form, tally: list[int]
) -> Iterator[str]:
    controllers = _controllers(k, rng)
    map_json = json.dumps(ode_map_body(k))
    start, end = params.start_unix_s, params.start_unix_s + params.duration_s + TAIL_S
    steps = math.ceil((end - start) / SPAT_PERIOD_S)
    per_map = round(MAP_PERIOD_S / SPAT_PERIOD_S)
    outage_until = -math.inf
    for i in range(steps):
        t = round(start + i * SPAT_PERIOD_S, 3)
        if i % per_map == 0:
            tally[0] += 1
            yield out.line("MAP", round(t - 0.05, 3), map_json)
            if faults.hit("outage"):
                outage_until = t + OUTAGE_S
        if t < outage_until:
            continue
        stamped = t - STALE_STAMP_S if faults.hit("stale") else t
        body = ode_spat_body(
            _spat_at(controllers, stamped), likely_outside=faults.hit("contradictory")
        )
        tally[1] += 1
        yield out.line("SPAT", round(t + SPAT_LATENCY_S, 3), json.dumps(body))
        if faults.hit("corrupt"):
            yield "SPAT,garbage,not a record"


def _obu_lines(
    vehicles: Sequence[_Vehicle],
    pool: Sequence[Sequence[_Point]],
    faults: _Faults,
    out: _Form,
    tally: list[int],
) -> Iterator[str]:
    streams = [_bsm_events(v, pool[v.drive], out) for v in vehicles]
    for _t, line in heapq.merge(*streams, key=lambda e: e[0]):
        tally[2] += 1
        if faults.hit("corrupt"):
            if faults.rng.random() < 0.5:
                yield line[: len(line) // 2]  # cut short: a JSON decode error
            else:
                yield line.replace('"speed": ', '"speed": 1000', 1)  # beyond DE_Speed
            continue
        yield line


def write_corpus(folder: Path, params: CorpusParams) -> CorpusWritten:
    """Write the corpus into ``folder`` (created) and return what was written."""
    if params.vehicles < 0 or params.intersections < 1 or params.files < 1:
        raise ValueError("need vehicles >= 0, intersections >= 1, files >= 1")
    if params.form not in ("ode", "script"):
        raise ValueError(f"form must be ode or script, got {params.form!r}")
    folder.mkdir(parents=True, exist_ok=True)
    rng = random.Random(params.seed)
    faults = _Faults(params.fault_rate, random.Random(params.seed + 1))
    out = _Form(params.form, params.start_unix_s)
    suffix = ".jsonl" if params.form == "ode" else ".csv"
    pool = _drive_pool()
    tally = [0, 0, 0]  # maps, spats, bsms
    rsu = []
    for k in range(params.intersections):
        path = folder / f"rsu-{k:03d}{suffix}"
        _write_lines(_rsu_lines(k, params, rng, faults, out, tally), path, faults)
        rsu.append(path)
    vehicles = [
        _Vehicle(
            hex_id=_vehicle_hex(v, params.seed),
            drive=rng.randrange(len(pool)),
            intersection=rng.randrange(params.intersections),
            mirrored=rng.random() < 0.5,
            start_unix_s=round(params.start_unix_s + rng.uniform(0.0, params.duration_s), 1),
        )
        for v in range(params.vehicles)
    ]
    obu = []
    for f in range(params.files):
        path = folder / f"obu-{f:03d}{suffix}"
        mine = vehicles[f :: params.files]
        _write_lines(_obu_lines(mine, pool, faults, out, tally), path, faults)
        obu.append(path)
    written = CorpusWritten(
        rsu_files=tuple(rsu),
        obu_files=tuple(obu),
        maps=tally[0],
        spats=tally[1],
        bsms=tally[2],
        faults=dict(faults.counts),
    )
    manifest = {
        "params": dataclasses.asdict(params),
        "files": [p.name for p in written.files],
        "maps": written.maps,
        "spats": written.spats,
        "bsms": written.bsms,
        "faults": written.faults,
    }
    (folder / "manifest.json").write_text(json.dumps(manifest, indent=1) + "\n", encoding="utf-8")
    return written


def add_corpus_arguments(parser: argparse.ArgumentParser) -> None:
    """The ``analyze-corpus`` options."""
    parser.add_argument("--out", required=True, metavar="DIR", help="output folder")
    parser.add_argument("--vehicles", type=int, required=True, metavar="N")
    parser.add_argument("--intersections", type=int, default=8, metavar="K")
    parser.add_argument("--files", type=int, default=4, metavar="F", help="OBU (BSM) files")
    parser.add_argument("--duration-s", type=float, default=600.0, metavar="S")
    parser.add_argument("--fault-rate", type=float, default=0.01, metavar="P")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--form", choices=("ode", "script"), default="ode")
    parser.add_argument("--start-unix-s", type=float, default=DEFAULT_START_UNIX_S, metavar="T")


def corpus_main_args(args: argparse.Namespace, *, err: TextIO) -> int:
    """Run ``analyze-corpus`` with parsed arguments; 0 on success, 2 for bad arguments."""
    params = CorpusParams(
        vehicles=args.vehicles,
        intersections=args.intersections,
        files=args.files,
        duration_s=args.duration_s,
        fault_rate=args.fault_rate,
        seed=args.seed,
        form=args.form,
        start_unix_s=args.start_unix_s,
    )
    try:
        written = write_corpus(Path(args.out), params)
    except (ValueError, OSError) as exc:
        err.write(f"glosa-core analyze-corpus: {exc}\n")
        return 2
    err.write(
        f"corpus: {len(written.files)} files in {args.out}: {written.maps} MAP,"
        f" {written.spats} SPaT, {written.bsms} BSM; faults {written.faults}\n"
    )
    return 0


def corpus_main(argv: Sequence[str] | None = None) -> int:
    """``python -m glosa_core.analysis.corpus``."""
    parser = argparse.ArgumentParser(prog="glosa-core analyze-corpus")
    add_corpus_arguments(parser)
    return corpus_main_args(parser.parse_args(argv), err=sys.stderr)


if __name__ == "__main__":
    raise SystemExit(corpus_main())
