"""A synthetic deployment log for the log reader and ``replay --log`` tests, generated from
the shipped example MAP and the simulator: ODE JSON lines (schema 8) of MAPs at 1 Hz, SPaTs
at 10 Hz and BSMs of two vehicles, plus corrupt lines.

The MAP is the example MAP's JER converted to the ODE spelling (named-bit objects, the
reference point in degrees and metres); the SPaTs and BSMs are written from the simulator's
models in ODE spelling. The SPaTs carry intersection id :data:`SPAT_ID` while the MAP is
:data:`MAP_ID` (as in the shipped 12110 MAP / 12111 SPaT captures), so that the alias can
be tested.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Final

from glosa_core.analysis.corpus import _ode_lane
from glosa_core.readers._build import _STATUS_BITS
from glosa_core.sim.output import utc_iso
from glosa_core.sim.scenarios import Step, run_scenario, scenario
from glosa_core.spat import Spat

MAP_ID: Final = 1001
SPAT_ID: Final = 1002
VEHICLE_A: Final = "0A0B0C0D"
VEHICLE_B: Final = "00C0FFEE"
SPAT_LATENCY_S: Final = 0.02
BSM_LATENCY_S: Final = 0.03
VEHICLE_B_DELAY_S: Final = 0.05
CORRUPT_SPEED: Final = 9999  # beyond DE_Speed 0..8191: a decode error at coreData.speed


def ode_map_body() -> dict[str, object]:
    """The example MAP's body in ODE JSON spelling."""
    text = resources.files("glosa_core.data").joinpath("example_map.jer.json").read_text()
    body = dict(json.loads(text)["value"])
    intersections = []
    for g in body["intersections"]:
        g = dict(g)
        ref = g["refPoint"]
        g["refPoint"] = {
            "latitude": ref["lat"] / 1e7,
            "longitude": ref["long"] / 1e7,
            "elevation": ref["elevation"] / 10,
        }
        g["laneSet"] = [_ode_lane(lane) for lane in g["laneSet"]]
        intersections.append(g)
    body["intersections"] = intersections
    return body


def ode_spat_body(spat: Spat, intersection_id: int) -> dict[str, object]:
    """A SPaT model in ODE JSON spelling, its intersections renamed to ``intersection_id``."""
    states = []
    for s in spat.intersections:
        movements = []
        for m in s.states:
            events = []
            for e in m.events:
                event: dict[str, object] = {"eventState": e.state.name}
                if e.timing is not None:
                    t = e.timing
                    timing = {
                        "startTime": t.start_ds,
                        "minEndTime": t.min_end_ds,
                        "maxEndTime": t.max_end_ds,
                        "likelyTime": t.likely_ds,
                    }
                    event["timing"] = {k: v for k, v in timing.items() if v is not None}
                events.append(event)
            movements.append(
                {
                    "signalGroup": m.signal_group,
                    "state_time_speed": {"movementEventList": events},
                }
            )
        status = int(s.status)
        states.append(
            {
                "id": {"id": intersection_id},
                "revision": s.revision,
                "status": {n: bool(status >> i & 1) for i, n in enumerate(_STATUS_BITS)},
                "moy": s.moy,
                "timeStamp": s.timestamp_ms,
                "states": {"movementList": movements},
            }
        )
    return {"intersectionStateList": {"intersectionStatelist": states}}


def ode_bsm_body(step: Step, vehicle_hex: str, count: int, time_unix_s: float) -> dict[str, object]:
    """A BSM of the step's fix in ODE v8 spelling (secMark from ``time_unix_s``)."""
    fix = step.fix
    speed_units = round(fix.speed_mps * 50)
    heading_units = None if fix.heading_deg is None else round(fix.heading_deg * 80) % 28800
    sec_mark = round(time_unix_s * 1000) % 60000
    return {
        "coreData": {
            "msgCnt": count % 128,
            "id": vehicle_hex,
            "secMark": sec_mark,
            "position": {
                "latitude": round(fix.lat_deg * 1e7) / 1e7,
                "longitude": round(fix.lon_deg * 1e7) / 1e7,
            },
            "speed": round(speed_units / 50, 2),
            "heading": None if heading_units is None else round(heading_units / 80, 4),
        }
    }


def _envelope(kind: str, receive_unix_s: float, data: Mapping[str, object]) -> str:
    data_type = {"MAP": "J2735MAP", "SPAT": "J2735SPAT", "BSM": "J2735Bsm"}[kind]
    return json.dumps(
        {
            "metadata": {"odeReceivedAt": utc_iso(receive_unix_s), "schemaVersion": 8},
            "payload": {"dataType": f"us.dot.its.jpo.ode.plugin.j2735.{data_type}", "data": data},
        }
    )


@dataclass(frozen=True, slots=True, kw_only=True)
class SyntheticLog:
    """Where the two files are and what they hold (the facts the tests check)."""

    messages: Path  # MAP and SPaT lines, and one garbage line
    vehicles: Path  # BSM lines of two vehicles, and one corrupt BSM
    maps: int
    spats: int
    bsms_per_vehicle: int
    garbage_lines: int
    corrupt_bsms: int


def _ms(t: float) -> float:
    return round(t, 3)


def write_synthetic_log(folder: Path) -> SyntheticLog:
    """Write the two log files into ``folder`` and return their facts."""
    sc = scenario("glosa2")
    run = run_scenario(sc)
    controller = sc.controller(run.start_unix_s)
    steps = run.steps
    t0, t1 = steps[0].fix.time_unix_s, steps[-1].fix.time_unix_s
    message_lines: list[str] = []
    maps = spats = 0
    body = ode_map_body()
    t = t0 - 0.5
    while t <= t1:
        message_lines.append(_envelope("MAP", _ms(t), body))
        maps += 1
        t += 1.0
    for step in steps:
        sent = _ms(step.fix.time_unix_s - 0.04)
        spat = ode_spat_body(controller.spat_at(sent), SPAT_ID)
        message_lines.append(_envelope("SPAT", _ms(sent + SPAT_LATENCY_S), spat))
        spats += 1
    message_lines.insert(len(message_lines) // 2, "this line is not a record")
    vehicle_lines: list[str] = []
    for n, step in enumerate(steps):
        for vehicle, delay in ((VEHICLE_A, 0.0), (VEHICLE_B, VEHICLE_B_DELAY_S)):
            at = _ms(step.fix.time_unix_s + delay)
            bsm = ode_bsm_body(step, vehicle, n, at)
            vehicle_lines.append(_envelope("BSM", _ms(at + BSM_LATENCY_S), bsm))
    corrupt = ode_bsm_body(steps[0], VEHICLE_A, 0, steps[0].fix.time_unix_s)
    corrupt["coreData"]["speed"] = CORRUPT_SPEED / 50  # type: ignore[index]
    vehicle_lines.insert(3, _envelope("BSM", steps[0].fix.time_unix_s, corrupt))
    messages = folder / "rsu.jsonl"
    vehicles = folder / "obu.jsonl"
    messages.write_text("\n".join(message_lines) + "\n", encoding="utf-8")
    vehicles.write_text("\n".join(vehicle_lines) + "\n\n", encoding="utf-8")
    return SyntheticLog(
        messages=messages,
        vehicles=vehicles,
        maps=maps,
        spats=spats,
        bsms_per_vehicle=len(steps),
        garbage_lines=1,
        corrupt_bsms=1,
    )
