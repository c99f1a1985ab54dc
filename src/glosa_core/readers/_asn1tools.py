"""The Python values asn1tools returns (private): CHOICE as ``(alternative, value)``,
BIT STRING as ``(bytes, nbits)``, enumerations as identifier strings, and MessageFrame's
open-type ``value`` either decoded (``("MapData", {...})``) or as a bare body."""

from __future__ import annotations

from collections.abc import Mapping

from glosa_core.readers._build import Dialect
from glosa_core.readers._envelope import Message
from glosa_core.readers._jer import read_frame_or_body

__all__ = ["read_asn1tools", "uses_asn1tools_values"]

_SCAN_LIMIT = 200_000  # values inspected by form detection before giving up


def uses_asn1tools_values(tree: Mapping[str, object]) -> bool:
    """True if a tuple or bytes value appears: JSON cannot produce either."""
    stack: list[object] = [tree]
    seen = 0
    while stack and seen < _SCAN_LIMIT:
        value = stack.pop()
        seen += 1
        if isinstance(value, tuple | bytes):
            return True
        if isinstance(value, Mapping):
            stack.extend(value.values())
        elif isinstance(value, list):
            stack.extend(value)
    return False


def read_asn1tools(tree: Mapping[str, object], d: Dialect) -> Message:
    """A MessageFrame or bare body in asn1tools values."""
    return read_frame_or_body(tree, d)
