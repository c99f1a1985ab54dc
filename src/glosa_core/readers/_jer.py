"""pycrate JER JSON (private): a MessageFrame ``{messageId, value}`` or a bare MapData or
SPAT body; CHOICE as ``{"node-XY6": {...}}``, BIT STRING as hex (``"80"`` is a 2-bit
``directionalUse`` with ingressPath set: the bit length is the type's SIZE, padded to whole
bytes) or ``{"value": hex, "length": n}``."""

from __future__ import annotations

from collections.abc import Mapping

from glosa_core.errors import DecodeError
from glosa_core.readers._build import Dialect
from glosa_core.readers._envelope import Message, bare_message_id, read_body, read_frame

__all__ = ["read_frame_or_body"]


def read_frame_or_body(tree: Mapping[str, object], d: Dialect) -> Message:
    """A MessageFrame, or a bare MapData / SPAT recognised by its mandatory fields.
    Shared by the JER and asn1tools forms, which differ only in their leaves."""
    if "messageId" in tree:
        return read_frame(tree, d)
    message_id = bare_message_id(tree)
    if message_id is None:
        raise DecodeError(
            "messageId", "a MessageFrame, MapData, SPAT or BasicSafetyMessage", list(tree)[:5]
        )
    return read_body(message_id, tree, d)
