"""Scenario vectors: replay a stream of MAPs, SPaTs and fixes through a per-fix function
(pure).

A scenario case (function ``evaluate``, file ``scenarios.v1.json``) holds:

* ``maps``: the MAP intersections received, each ``{"map", "region", "revision",
  "vehicle_max_speed_002mps", "receive_unix_s"}``: ``map`` names an intersection of the
  file's ``maps`` (J2735 values, as in the other families), the other keys are what the
  scenario adds to it (IntersectionReferenceID region, MsgCount revision, the
  vehicleMaxSpeed limit in 0.02 m/s, the OBU's receive time);
* ``spats``: the SPaTs received, in receive order, each with its receive time and its
  J2735 values (:func:`spat_to_json`);
* ``fixes``: the fixes, in time order, each naming the MAPs and SPaTs held at that fix
  (indices into ``maps`` and ``spats``);
* ``config``: the :class:`~glosa_core.app.AppConfig` fields the case sets; every other
  field has its documented default (``docs/porting.md``, "Scenario vectors").

The outputs are columns, one entry per fix (:data:`PER_FIX_FIELDS`). A port replays a
case with nothing but its own per-fix function: start from the initial state, and for
each fix call it with the fix, the held MAPs and SPaTs, the previous state and the config.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping, Sequence
from typing import Final

from glosa_core.app import (
    AppConfig,
    AppState,
    Evaluation,
    Fix,
    PreparedMap,
    ReceivedSpat,
    evaluate,
)
from glosa_core.edition import J2735Edition
from glosa_core.errors import InvalidInputError
from glosa_core.geometry import compile_intersection
from glosa_core.glosa import GlosaOptions, TimingPolicy
from glosa_core.mapdata import (
    AllowedManeuvers,
    IntersectionReferenceId,
    RegulatorySpeedLimit,
    SpeedLimitType,
)
from glosa_core.signal import MovementPhaseState
from glosa_core.spat import (
    IntersectionState,
    IntersectionStatus,
    MovementEvent,
    MovementState,
    Spat,
    TimeChangeDetails,
)
from glosa_core.vectors.model import JsonObject, JsonValue, check_keys, decode_float, encode_float
from glosa_core.vectors.reference import CompiledMaps, geometry_from_json

__all__ = [
    "CONFIG_KEYS",
    "FIX_KEYS",
    "MAP_ENTRY_KEYS",
    "PER_FIX_FIELDS",
    "SPAT_KEYS",
    "Step",
    "check_scenario_inputs",
    "config_from_json",
    "replay_scenario",
    "spat_from_json",
    "spat_to_json",
]

Step = Callable[
    [Fix, Sequence[PreparedMap], Sequence[ReceivedSpat], AppState, AppConfig],
    tuple[Evaluation, AppState],
]
"""A per-fix function with :func:`~glosa_core.app.evaluate`'s signature."""

PER_FIX_FIELDS: Final = (
    "reason",
    "intersection_id",
    "lane_id",
    "signal_group",
    "color",
    "remaining_s",
    "distance_m",
    "warning",
    "coasting",
    "approach_state",
    "min_speed_mps",
    "max_speed_mps",
    "time_to_green_s",
)
"""The output columns of a scenario case, each a list with one entry per fix."""

MAP_ENTRY_KEYS: Final = frozenset(
    {"map", "region", "revision", "vehicle_max_speed_002mps", "receive_unix_s"}
)
FIX_KEYS: Final = frozenset(
    {
        "time_unix_s",
        "lat_deg",
        "lon_deg",
        "speed_mps",
        "heading_deg",
        "elevation_m",
        "maps",
        "spats",
    }
)
SPAT_KEYS: Final[dict[str, frozenset[str]]] = {
    "spat": frozenset({"receive_unix_s", "moy", "intersections"}),
    "intersection": frozenset(
        {"intersection_id", "region", "revision", "status", "moy", "timestamp_ms", "states"}
    ),
    "state": frozenset({"signal_group", "events"}),
    "event": frozenset({"phase_state", "timing"}),
    "timing": frozenset(
        {"start_ds", "min_end_ds", "max_end_ds", "likely_ds", "confidence", "next_ds"}
    ),
}
_GLOSA_KEYS: Final = frozenset(f.name for f in dataclasses.fields(GlosaOptions))
_DEFAULT_CONFIG: Final = AppConfig()
CONFIG_KEYS: Final = frozenset(f.name for f in dataclasses.fields(AppConfig))
"""The AppConfig fields a case may set (``glosa`` is an object of GlosaOptions fields)."""

_SCENARIO_RADIUS_KEY: Final = -1.0  # cache key: scenario MAPs compiled with the defaults


# ---------------------------------------------------------------------------------------
# JSON values
# ---------------------------------------------------------------------------------------


def _obj(path: str, value: JsonValue) -> JsonObject:
    if not isinstance(value, dict):
        raise InvalidInputError(path, "an object", value)
    return value


def _list(path: str, value: JsonValue) -> list[JsonValue]:
    if not isinstance(value, list):
        raise InvalidInputError(path, "a list", value)
    return value


def _int(path: str, value: JsonValue) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise InvalidInputError(path, "an integer", value)
    return value


def _opt_int(path: str, value: JsonValue) -> int | None:
    return None if value is None else _int(path, value)


def _opt_num(path: str, value: JsonValue) -> float | None:
    return None if value is None else decode_float(path, value)


def spat_to_json(spat: Spat, receive_unix_s: float) -> JsonObject:
    """A SPaT as the scenario vectors write it (only what the application layer reads):
    per IntersectionState its id, region, revision, status (the IntersectionStatusObject
    bit string as an integer, bit n = ``1 << n``), moy, timeStamp and per movement its
    signal group and events (MovementPhaseState code and TimeChangeDetails marks, raw
    0.1 s TimeMarks; ``null`` where absent)."""
    return {
        "receive_unix_s": encode_float(receive_unix_s),
        "moy": spat.moy,
        "intersections": [
            {
                "intersection_id": ist.id.id,
                "region": ist.id.region,
                "revision": ist.revision,
                "status": int(ist.status),
                "moy": ist.moy,
                "timestamp_ms": ist.timestamp_ms,
                "states": [
                    {
                        "signal_group": ms.signal_group,
                        "events": [
                            {
                                "phase_state": int(ev.state),
                                "timing": None
                                if ev.timing is None
                                else {
                                    "start_ds": ev.timing.start_ds,
                                    "min_end_ds": ev.timing.min_end_ds,
                                    "max_end_ds": ev.timing.max_end_ds,
                                    "likely_ds": ev.timing.likely_ds,
                                    "confidence": ev.timing.confidence,
                                    "next_ds": ev.timing.next_ds,
                                },
                            }
                            for ev in ms.events
                        ],
                    }
                    for ms in ist.states
                ],
            }
            for ist in spat.intersections
        ],
    }


def _event_from_json(path: str, raw: JsonValue) -> MovementEvent:
    ev = _obj(path, raw)
    check_keys(path, ev, SPAT_KEYS["event"])
    code = _int(f"{path}.phase_state", ev["phase_state"])
    if not 0 <= code < len(MovementPhaseState):
        raise InvalidInputError(f"{path}.phase_state", "0..9", code)
    timing = None
    if ev["timing"] is not None:
        tp = f"{path}.timing"
        t = _obj(tp, ev["timing"])
        check_keys(tp, t, SPAT_KEYS["timing"])
        timing = TimeChangeDetails(
            min_end_ds=_int(f"{tp}.min_end_ds", t["min_end_ds"]),
            start_ds=_opt_int(f"{tp}.start_ds", t["start_ds"]),
            max_end_ds=_opt_int(f"{tp}.max_end_ds", t["max_end_ds"]),
            likely_ds=_opt_int(f"{tp}.likely_ds", t["likely_ds"]),
            confidence=_opt_int(f"{tp}.confidence", t["confidence"]),
            next_ds=_opt_int(f"{tp}.next_ds", t["next_ds"]),
        )
    return MovementEvent(state=MovementPhaseState(code), timing=timing)


def spat_from_json(path: str, raw: JsonValue) -> ReceivedSpat:
    """The inverse of :func:`spat_to_json`, strictly (exactly the keys it writes).

    >>> from glosa_core.sim.controller import FixedTimeController
    >>> c = FixedTimeController(green_s=20.0, yellow_s=3.0, red_s=17.0, offset_s=0.0,
    ...                         intersection_id=1001, signal_group=2)
    >>> s = c.spat_at(1_000_000_021.0)
    >>> spat_from_json("spats[0]", spat_to_json(s, 1_000_000_021.02)).spat == s
    True
    """
    doc = _obj(path, raw)
    check_keys(path, doc, SPAT_KEYS["spat"])
    intersections = []
    for k, raw_ist in enumerate(_list(f"{path}.intersections", doc["intersections"])):
        ip = f"{path}.intersections[{k}]"
        ist = _obj(ip, raw_ist)
        check_keys(ip, ist, SPAT_KEYS["intersection"])
        states = []
        for j, raw_state in enumerate(_list(f"{ip}.states", ist["states"])):
            sp = f"{ip}.states[{j}]"
            st = _obj(sp, raw_state)
            check_keys(sp, st, SPAT_KEYS["state"])
            events = tuple(
                _event_from_json(f"{sp}.events[{e}]", ev)
                for e, ev in enumerate(_list(f"{sp}.events", st["events"]))
            )
            states.append(
                MovementState(
                    signal_group=_int(f"{sp}.signal_group", st["signal_group"]), events=events
                )
            )
        intersections.append(
            IntersectionState(
                id=IntersectionReferenceId(
                    id=_int(f"{ip}.intersection_id", ist["intersection_id"]),
                    region=_opt_int(f"{ip}.region", ist["region"]),
                ),
                revision=_int(f"{ip}.revision", ist["revision"]),
                status=IntersectionStatus(_int(f"{ip}.status", ist["status"])),
                states=tuple(states),
                moy=_opt_int(f"{ip}.moy", ist["moy"]),
                timestamp_ms=_opt_int(f"{ip}.timestamp_ms", ist["timestamp_ms"]),
            )
        )
    spat = Spat(intersections=tuple(intersections), moy=_opt_int(f"{path}.moy", doc["moy"]))
    return ReceivedSpat(
        spat=spat, receive_unix_s=decode_float(f"{path}.receive_unix_s", doc["receive_unix_s"])
    )


def config_from_json(raw: JsonValue) -> AppConfig:
    """The AppConfig of a case: the fields it names, the defaults for the others. Each
    value is read as its field's default is typed (integer counts, booleans, numbers or
    ``null``; ``edition``, ``maneuver`` and ``glosa`` as in ``docs/porting.md``).

    >>> config_from_json({"lane_acquire_fixes": 1, "glosa": {"timing": "min-end-time"}}
    ...                  ).glosa.timing.value
    'min-end-time'
    """
    c = _obj("config", raw)
    unknown = sorted(set(c) - CONFIG_KEYS)
    if unknown:
        raise InvalidInputError("config", f"AppConfig fields {sorted(CONFIG_KEYS)}", unknown)
    kwargs: dict[str, object] = {}
    for name, value in c.items():
        path = f"config.{name}"
        if name == "edition":
            try:
                kwargs[name] = J2735Edition(value)
            except ValueError:
                raise InvalidInputError(path, '"2016" or "2023"', value) from None
        elif name == "maneuver":
            m = _opt_int(path, value)
            kwargs[name] = None if m is None else AllowedManeuvers(m)
        elif name == "glosa":
            g = _obj(path, value)
            extra = sorted(set(g) - _GLOSA_KEYS)
            if extra:
                raise InvalidInputError(path, f"GlosaOptions fields {sorted(_GLOSA_KEYS)}", extra)
            options: dict[str, object] = {}
            for key, v in g.items():
                if key == "timing":
                    try:
                        options[key] = TimingPolicy(v)
                    except ValueError:
                        raise InvalidInputError(f"{path}.timing", "a TimingPolicy", v) from None
                elif key == "use_acceleration":
                    if not isinstance(v, bool):
                        raise InvalidInputError(f"{path}.{key}", "true or false", v)
                    options[key] = v
                else:
                    options[key] = decode_float(f"{path}.{key}", v)
            kwargs[name] = GlosaOptions(**options)  # type: ignore[arg-type]
        elif isinstance(getattr(_DEFAULT_CONFIG, name), bool):
            if not isinstance(value, bool):
                raise InvalidInputError(path, "true or false", value)
            kwargs[name] = value
        elif isinstance(getattr(_DEFAULT_CONFIG, name), int):
            kwargs[name] = _int(path, value)
        else:
            kwargs[name] = _opt_num(path, value)
    return AppConfig(**kwargs)  # type: ignore[arg-type]


def _prepared(
    k: int, raw: JsonValue, maps: Mapping[str, JsonValue], cache: CompiledMaps
) -> PreparedMap:
    path = f"maps[{k}]"
    entry = _obj(path, raw)
    check_keys(path, entry, MAP_ENTRY_KEYS)
    name = entry["map"]
    if not isinstance(name, str) or not isinstance(maps.get(name), dict):
        raise InvalidInputError(f"{path}.map", f"one of {sorted(maps)}", name)
    region = _opt_int(f"{path}.region", entry["region"])
    revision = _int(f"{path}.revision", entry["revision"])
    speed = _opt_int(f"{path}.vehicle_max_speed_002mps", entry["vehicle_max_speed_002mps"])
    key = (f"evaluate:{name}|{region}|{revision}|{speed}", _SCENARIO_RADIUS_KEY)
    if key not in cache:
        base = geometry_from_json(_obj(f"maps.{name}", maps[name]))
        limits = (
            ()
            if speed is None
            else (RegulatorySpeedLimit(kind=SpeedLimitType.VEHICLE_MAX_SPEED, speed_002mps=speed),)
        )
        geometry = dataclasses.replace(
            base,
            id=IntersectionReferenceId(id=base.id.id, region=region),
            revision=revision,
            speed_limits=limits,
        )
        cache[key] = compile_intersection(geometry)
    compiled = cache[key]
    return PreparedMap(
        geometry=compiled.geometry,
        compiled=compiled,
        receive_unix_s=decode_float(f"{path}.receive_unix_s", entry["receive_unix_s"]),
    )


def check_scenario_inputs(path: str, inputs: JsonObject) -> None:
    """Strict reading of a scenario case's inputs: every object has exactly the keys of
    the format (``config`` a subset of the AppConfig fields), naming the path of the first
    that does not."""
    for k, raw in enumerate(_list(f"{path}.maps", inputs["maps"])):
        check_keys(f"{path}.maps[{k}]", _obj(f"{path}.maps[{k}]", raw), MAP_ENTRY_KEYS)
    for k, raw in enumerate(_list(f"{path}.spats", inputs["spats"])):
        spat_from_json(f"{path}.spats[{k}]", raw)
    for k, raw in enumerate(_list(f"{path}.fixes", inputs["fixes"])):
        check_keys(f"{path}.fixes[{k}]", _obj(f"{path}.fixes[{k}]", raw), FIX_KEYS)
    config_from_json(inputs["config"])


def _indices(path: str, raw: JsonValue, n: int) -> list[int]:
    out = []
    for j, v in enumerate(_list(path, raw)):
        i = _int(f"{path}[{j}]", v)
        if not 0 <= i < n:
            raise InvalidInputError(f"{path}[{j}]", f"an index in 0..{n - 1}", i)
        out.append(i)
    return out


def _encode(ev: Evaluation) -> list[JsonValue]:
    def na(x: float | None) -> JsonValue:
        return -1 if x is None else encode_float(x)

    return [
        ev.reason.value,
        -1 if ev.intersection is None else ev.intersection.id,
        -1 if ev.lane_id is None else ev.lane_id,
        -1 if ev.signal_group is None else ev.signal_group,
        -1 if ev.color is None else ev.color.value,
        None if ev.remaining_s is None else encode_float(ev.remaining_s),
        na(ev.distance_m),
        ev.warning,
        ev.coasting,
        int(ev.approach_state),
        na(ev.min_speed_mps),
        na(ev.max_speed_mps),
        na(ev.time_to_green_s),
    ]


def replay_scenario(
    inputs: JsonObject,
    maps: Mapping[str, JsonValue],
    cache: CompiledMaps | None = None,
    *,
    step: Step = evaluate,
) -> JsonObject:
    """Replay one scenario case through ``step`` (default
    :func:`~glosa_core.app.evaluate`) and return its output columns.

    ``cache`` holds the compiled MAPs across the cases of a file (filled as needed; keyed
    by MAP name, region, revision and speed limit). A wrapper around ``step`` plants a
    behaviour change (the tests do).

    Raises
    ------
    InvalidInputError
        For inputs that are not a scenario case (naming the path).
    """
    compiled: CompiledMaps = {} if cache is None else cache
    check_keys("inputs", inputs, frozenset({"maps", "spats", "fixes", "config"}))
    config = config_from_json(inputs["config"])
    prepared = [
        _prepared(k, raw, maps, compiled) for k, raw in enumerate(_list("maps", inputs["maps"]))
    ]
    received = [
        spat_from_json(f"spats[{k}]", raw) for k, raw in enumerate(_list("spats", inputs["spats"]))
    ]
    columns: dict[str, list[JsonValue]] = {name: [] for name in PER_FIX_FIELDS}
    state = AppState()
    for k, raw in enumerate(_list("fixes", inputs["fixes"])):
        path = f"fixes[{k}]"
        f = _obj(path, raw)
        check_keys(path, f, FIX_KEYS)
        fix = Fix(
            time_unix_s=decode_float(f"{path}.time_unix_s", f["time_unix_s"]),
            lat_deg=decode_float(f"{path}.lat_deg", f["lat_deg"]),
            lon_deg=decode_float(f"{path}.lon_deg", f["lon_deg"]),
            speed_mps=decode_float(f"{path}.speed_mps", f["speed_mps"]),
            heading_deg=_opt_num(f"{path}.heading_deg", f["heading_deg"]),
            elevation_m=_opt_num(f"{path}.elevation_m", f["elevation_m"]),
        )
        held_maps = [prepared[i] for i in _indices(f"{path}.maps", f["maps"], len(prepared))]
        held_spats = [received[i] for i in _indices(f"{path}.spats", f["spats"], len(received))]
        ev, state = step(fix, held_maps, held_spats, state, config)
        for name, value in zip(PER_FIX_FIELDS, _encode(ev), strict=True):
            columns[name].append(value)
    return {name: list(values) for name, values in columns.items()}
