"""Locating the message inside each form's envelope (private).

MessageFrame (messageId 18 = MapData, 19 = SPAT) is J2735 structure, so it is read here
once for every form; the ODE envelope (``metadata`` + ``payload``) is read here for the
JSON and the XML forms alike.
"""

from __future__ import annotations

from collections.abc import Mapping
from datetime import datetime
from typing import Final

from glosa_core.bsm import BasicSafetyMessage
from glosa_core.errors import DecodeError
from glosa_core.mapdata import MapData
from glosa_core.readers._bsm import build_bsm
from glosa_core.readers._build import Dialect, XerText, xer_int
from glosa_core.readers._build_map import build_map
from glosa_core.readers._build_spat import build_spat
from glosa_core.spat import Spat

__all__ = [
    "MESSAGE_ID_BSM",
    "MESSAGE_ID_MAP",
    "MESSAGE_ID_SPAT",
    "Message",
    "OdeMetadata",
    "bare_message_id",
    "read_body",
    "read_frame",
    "read_ode_metadata",
]

MESSAGE_ID_MAP: Final = 18  # DSRCmsgID mapData
MESSAGE_ID_SPAT: Final = 19  # DSRCmsgID signalPhaseAndTimingMessage
MESSAGE_ID_BSM: Final = 20  # DSRCmsgID basicSafetyMessage
_SCHEMA_VERSION_MAX: Final = 1_000_000  # bound of DecodedMessage.ode_schema_version
_BODY_NAMES: Final = {
    MESSAGE_ID_MAP: "MapData",
    MESSAGE_ID_SPAT: "SPAT",
    MESSAGE_ID_BSM: "BasicSafetyMessage",
}
_IDS: Final = "18 (MapData), 19 (SPAT) or 20 (BasicSafetyMessage)"

Message = MapData | Spat | BasicSafetyMessage
"""A message the readers return."""

OdeMetadata = tuple[float | None, int | None]
"""``(odeReceivedAt as UNIX seconds, schemaVersion)``, each ``None`` where absent."""


def _message_id(value: object, d: Dialect) -> int:
    if isinstance(value, XerText) and d.xer:
        number = xer_int(value)
        if number is not None:
            return number
    elif isinstance(value, int) and not isinstance(value, bool):
        return value
    raise DecodeError("messageId", _IDS, value)


def read_body(message_id: int, body: object, d: Dialect) -> Message:
    """The MapData, SPAT or BasicSafetyMessage body of a message of this id."""
    if message_id == MESSAGE_ID_MAP:
        return build_map(body, d)
    if message_id == MESSAGE_ID_SPAT:
        return build_spat(body, d)
    if message_id == MESSAGE_ID_BSM:
        return build_bsm(body, d)
    raise DecodeError("messageId", _IDS, message_id)


def read_frame(frame: Mapping[str, object], d: Dialect) -> Message:
    """A MessageFrame ``{messageId, value}``: ``value`` is the body itself (JER), a tuple
    ``(type name, body)`` (asn1tools) or a one-element mapping ``{MapData: body}`` (XER)."""
    message_id = _message_id(frame.get("messageId"), d)
    if message_id not in _BODY_NAMES:
        raise DecodeError("messageId", _IDS, message_id)
    value = frame.get("value")
    name = _BODY_NAMES[message_id]
    if isinstance(value, tuple) and len(value) == 2:
        if value[0] != name:
            raise DecodeError("value", f"a {name} for messageId {message_id}", value[0])
        value = value[1]
    elif d.xer:
        if not isinstance(value, Mapping) or set(value) != {name}:
            raise DecodeError("value", f"a {name} element for messageId {message_id}", value)
        value = value[name]
    if not isinstance(value, Mapping):
        raise DecodeError("value", f"a {name} (mapping)", value)
    return read_body(message_id, value, d)


def bare_message_id(tree: Mapping[str, object]) -> int | None:
    """The message a bare body (no MessageFrame) is, from its mandatory fields."""
    if "msgIssueRevision" in tree:
        return MESSAGE_ID_MAP
    if "intersections" in tree or "intersectionStateList" in tree:
        return MESSAGE_ID_SPAT
    if "coreData" in tree:
        return MESSAGE_ID_BSM
    return None


def _received_at(value: object) -> float | None:
    if value is None or value == "":
        return None
    if not isinstance(value, str):
        raise DecodeError("metadata.odeReceivedAt", "an ISO 8601 UTC time", value)
    try:
        stamp = datetime.fromisoformat(value.strip())
    except ValueError:
        raise DecodeError("metadata.odeReceivedAt", "an ISO 8601 UTC time", value) from None
    if stamp.tzinfo is None:
        raise DecodeError("metadata.odeReceivedAt", "an ISO 8601 time with a zone", value)
    return stamp.timestamp()


def read_ode_metadata(metadata: object, d: Dialect) -> OdeMetadata:
    """``odeReceivedAt`` (UNIX seconds) and ``schemaVersion`` of an ODE envelope."""
    if metadata is None:
        return None, None
    if not isinstance(metadata, Mapping):
        raise DecodeError("metadata", "a mapping", metadata)
    version_raw = metadata.get("schemaVersion")
    version: int | None
    if version_raw is None or version_raw == "":
        version = None
    elif isinstance(version_raw, XerText) and d.xer and xer_int(version_raw) is not None:
        version = xer_int(version_raw)
    elif isinstance(version_raw, int) and not isinstance(version_raw, bool):
        version = version_raw
    else:
        raise DecodeError("metadata.schemaVersion", "an integer", version_raw)
    if version is not None and not 0 <= version <= _SCHEMA_VERSION_MAX:
        raise DecodeError(
            "metadata.schemaVersion", f"an integer in 0..{_SCHEMA_VERSION_MAX}", version
        )
    return _received_at(metadata.get("odeReceivedAt")), version
