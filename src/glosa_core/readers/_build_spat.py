"""The SPaT half of the tree -> model builder (private): ``build_spat`` and the
intersection-state, movement and event builders it calls. The tree conventions, the
:class:`Dialect` and the primitive readers are in :mod:`glosa_core.readers._build`."""

from __future__ import annotations

from collections.abc import Mapping

from glosa_core.errors import DecodeError
from glosa_core.readers._build import (
    _ADVISORY_BY_KEY,
    _CONFIDENCE_BY_KEY,
    _ODE_STATUS_EXPECTED,
    _PHASE_BY_KEY,
    _SPEED_ADVICE_UNAVAILABLE,
    _STATUS_BITS,
    Dialect,
    _enum,
    _flag,
    _get,
    _int,
    _join,
    _make,
    _mapping,
    _opt_int,
    _opt_name,
    _reference_id,
    _req_int,
    _required,
    _seq_of,
)
from glosa_core.spat import (
    AdvisorySpeed,
    ConnectionManeuverAssist,
    IntersectionState,
    IntersectionStatus,
    MovementEvent,
    MovementState,
    Spat,
    TimeChangeDetails,
)
from glosa_core.timemark import time_mark_max


def _timing(value: object, path: str, d: Dialect) -> TimeChangeDetails:
    node = _mapping(value, path)
    hi = time_mark_max(d.edition)  # the edition's TimeMark range (0..36001 or 0..36111)
    start = _opt_int(node, "startTime", path, 0, hi, d)
    min_end = _req_int(node, "minEndTime", path, 0, hi, d)
    max_end = _opt_int(node, "maxEndTime", path, 0, hi, d)
    likely = _opt_int(node, "likelyTime", path, 0, hi, d)
    confidence = _opt_int(node, "confidence", path, 0, 15, d)
    next_time = _opt_int(node, "nextTime", path, 0, hi, d)
    return _make(
        path,
        lambda: TimeChangeDetails(
            min_end_ds=min_end,
            start_ds=start,
            max_end_ds=max_end,
            likely_ds=likely,
            confidence=confidence,
            next_ds=next_time,
        ),
    )


def _advisory(value: object, path: str, d: Dialect) -> AdvisorySpeed:
    node = _mapping(value, path)
    kind = _enum(_required(node, "type", path, d), _join(path, "type"), _ADVISORY_BY_KEY)
    speed = _opt_int(node, "speed", path, 0, _SPEED_ADVICE_UNAVAILABLE, d)
    raw_conf = _get(node, "confidence", d)
    confidence = (
        None if raw_conf is None else _enum(raw_conf, _join(path, "confidence"), _CONFIDENCE_BY_KEY)
    )
    distance = _opt_int(node, "distance", path, 0, 10000, d)
    user_class = _opt_int(node, "class", path, 0, 255, d, "classId")
    return _make(
        path,
        lambda: AdvisorySpeed(
            type=kind,
            speed_01mps=None if speed == _SPEED_ADVICE_UNAVAILABLE else speed,
            confidence=confidence,
            distance_m=distance,
            user_class=user_class,
        ),
    )


def _event(value: object, path: str, d: Dialect) -> MovementEvent:
    node = _mapping(value, path)
    state = _enum(_required(node, "eventState", path, d), _join(path, "eventState"), _PHASE_BY_KEY)
    raw_timing = _get(node, "timing", d)
    timing = None if raw_timing is None else _timing(raw_timing, _join(path, "timing"), d)
    speeds: tuple[AdvisorySpeed, ...] = ()
    raw_speeds = _get(node, "speeds", d)
    if raw_speeds is not None:
        sp_path = _join(path, "speeds")
        items = _seq_of(raw_speeds, sp_path, "AdvisorySpeed", d)
        speeds = tuple(_advisory(x, f"{sp_path}[{i}]", d) for i, x in enumerate(items))
    return _make(path, lambda: MovementEvent(state=state, timing=timing, speeds=speeds))


def _opt_bool(node: Mapping[str, object], name: str, path: str, d: Dialect) -> bool | None:
    # BOOLEAN: a JSON/asn1tools bool, or XER's empty element <true/> / <false/>.
    value = _get(node, name, d)
    if value is None:
        return None
    if isinstance(value, bool):
        return value
    if d.xer and isinstance(value, Mapping) and len(value) == 1:
        ((key, empty),) = value.items()
        if key in ("true", "false") and empty in ("", None):
            return bool(key == "true")
    raise DecodeError(_join(path, name), "a BOOLEAN", value)


def _zone_length(node: Mapping[str, object], name: str, path: str, d: Dialect) -> int | None:
    # DE_ZoneLength 0..10000 m, 0 "unknown".
    value = _opt_int(node, name, path, 0, 10000, d)
    return None if value == 0 else value


def _maneuver_assist(value: object, path: str, d: Dialect) -> ConnectionManeuverAssist:
    node = _mapping(value, path)
    connection = _req_int(node, "connectionID", path, 0, 255, d)
    queue = _zone_length(node, "queueLength", path, d)
    storage = _zone_length(node, "availableStorageLength", path, d)
    wait = _opt_bool(node, "waitOnStop", path, d)
    ped = _opt_bool(node, "pedBicycleDetect", path, d)
    return _make(
        path,
        lambda: ConnectionManeuverAssist(
            connection_id=connection,
            queue_length_m=queue,
            available_storage_m=storage,
            wait_on_stop=wait,
            ped_bicycle_detect=ped,
        ),
    )


def _movement(value: object, path: str, d: Dialect) -> MovementState:
    node = _mapping(value, path)
    name = _opt_name(node, "movementName", path, d)
    group = _req_int(node, "signalGroup", path, 0, 255, d)
    e_path = _join(path, "state-time-speed")
    raw_events = _required(node, "state-time-speed", path, d, "state_time_speed")
    items = _seq_of(raw_events, e_path, "MovementEvent", d)
    events = tuple(_event(x, f"{e_path}[{i}]", d) for i, x in enumerate(items))
    assist: tuple[ConnectionManeuverAssist, ...] = ()
    raw_assist = _get(node, "maneuverAssistList", d)
    if raw_assist is not None:
        a_path = _join(path, "maneuverAssistList")
        a_items = _seq_of(raw_assist, a_path, "ConnectionManeuverAssist", d)
        assist = tuple(_maneuver_assist(x, f"{a_path}[{i}]", d) for i, x in enumerate(a_items))
    return _make(
        path,
        lambda: MovementState(signal_group=group, events=events, name=name, maneuver_assist=assist),
    )


def _movement_of(value: object, path: str, d: Dialect) -> MovementState:
    """:func:`_movement`, read from the dialect's memo where the same tree was decoded.

    A roadside unit repeats most movements of its SPaT from one message to the next (10
    Hz; the timing of a phase is the same until it changes). ``repr`` is one-to-one on
    what ``json.loads`` returns (strings quoted and escaped, ``1``, ``1.0`` and ``True``
    apart, no NaN), and a movement's decoding depends on its tree and the dialect only
    (its path appears in errors alone, and errors are not kept), so a movement read from
    the memo is the one decoding would give.
    """
    memo = d.movements
    if memo is None:
        return _movement(value, path, d)
    key = repr(value)
    held = memo.get(key)
    if held is None:
        held = _movement(value, path, d)  # an error is raised, and nothing kept
        memo.put(key, held)
    return held


def _intersection_state(value: object, path: str, d: Dialect) -> IntersectionState:
    node = _mapping(value, path)
    name = _opt_name(node, "name", path, d)
    ident = _reference_id(_required(node, "id", path, d), _join(path, "id"), d)
    revision = _req_int(node, "revision", path, 0, 127, d)
    raw_status = _required(node, "status", path, d)
    if d.ode and isinstance(raw_status, str):
        # Early ODE versions wrote one IntersectionStatusObject name here, taken from the
        # BIT STRING read as a number: at most one bit survives, and "all bits clear"
        # became "manualControlIsEnabled". Schemas 6 and 8 write named booleans.
        raise DecodeError(_join(path, "status"), _ODE_STATUS_EXPECTED, raw_status)
    status = _flag(IntersectionStatus, raw_status, _join(path, "status"), _STATUS_BITS, d)
    moy = _opt_int(node, "moy", path, 0, 527040, d)
    stamp = _opt_int(node, "timeStamp", path, 0, 65535, d)
    enabled: tuple[int, ...] = ()
    raw_enabled = _get(node, "enabledLanes", d)
    if raw_enabled is not None:
        en_path = _join(path, "enabledLanes")
        items = _seq_of(raw_enabled, en_path, "LaneID", d)
        enabled = tuple(_int(x, f"{en_path}[{i}]", 0, 255, d) for i, x in enumerate(items))
    st_path = _join(path, "states")
    raw_states = _seq_of(_required(node, "states", path, d), st_path, "MovementState", d)
    states = tuple(_movement_of(x, f"{st_path}[{i}]", d) for i, x in enumerate(raw_states))
    return _make(
        path,
        lambda: IntersectionState(
            id=ident,
            revision=revision,
            status=status,
            states=states,
            moy=moy,
            timestamp_ms=stamp,
            enabled_lanes=enabled,
            name=name,
        ),
    )


def build_spat(value: object, d: Dialect) -> Spat:
    """MSG_SPAT from a normalised tree (paths start at the SPAT fields)."""
    node = _mapping(value, "SPAT")
    moy = _opt_int(node, "timeStamp", "", 0, 527040, d)
    name = _opt_name(node, "name", "", d)
    raw = _required(node, "intersections", "", d, "intersectionStateList")
    items = _seq_of(raw, "intersections", "IntersectionState", d)
    states = tuple(_intersection_state(x, f"intersections[{i}]", d) for i, x in enumerate(items))
    return _make("", lambda: Spat(intersections=states, moy=moy, name=name))
