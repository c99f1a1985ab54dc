"""USDOT ODE JSON, schemas 6 and 8: the ``{metadata, payload: {data, dataType}}`` envelope
(private). The J2735 body is read by ``_build`` in its ODE dialect."""

from __future__ import annotations

from collections.abc import Mapping

from glosa_core.errors import DecodeError
from glosa_core.readers._build import Dialect
from glosa_core.readers._envelope import (
    MESSAGE_ID_BSM,
    MESSAGE_ID_MAP,
    MESSAGE_ID_SPAT,
    Message,
    OdeMetadata,
    bare_message_id,
    read_body,
    read_ode_metadata,
)

__all__ = ["read_ode"]


def _message_id(payload: Mapping[str, object], data: Mapping[str, object]) -> int:
    data_type = payload.get("dataType")
    if isinstance(data_type, str):
        if data_type.endswith("MAP"):
            return MESSAGE_ID_MAP
        if data_type.endswith("SPAT"):
            return MESSAGE_ID_SPAT
        if data_type.lower().endswith("bsm"):  # ...j2735.J2735Bsm
            return MESSAGE_ID_BSM
    found = bare_message_id(data)
    if found is not None:
        return found
    raise DecodeError("payload.dataType", "a J2735MAP, J2735SPAT or J2735Bsm payload", data_type)


def read_ode(tree: Mapping[str, object], d: Dialect) -> tuple[Message, OdeMetadata]:
    """The message and the envelope metadata of an ODE JSON document."""
    metadata = read_ode_metadata(tree.get("metadata"), d)
    payload = tree.get("payload")
    if not isinstance(payload, Mapping):
        raise DecodeError("payload", "an ODE payload mapping", payload)
    data = payload.get("data")
    if not isinstance(data, Mapping):
        raise DecodeError("payload.data", "a J2735 MAP, SPaT or BSM mapping", data)
    return read_body(_message_id(payload, data), data, d), metadata
