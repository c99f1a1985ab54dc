"""JSON text parsed safely with the standard library (private).

JSON received from a roadside unit or read from a log is untrusted. Before
:func:`json.loads` runs, the text is:

* bounded in size (``max_bytes``, the same bound as XML);
* decoded as UTF-8 (``bytes``; a UTF-8 byte-order mark is dropped) or checked to be
  encodable (``str``: a lone surrogate is refused);
* scanned, in linear time and bounded memory, for the nesting depth of its arrays and
  objects outside strings: deeper than ``max_depth`` is refused before parsing. The C
  scanner of :mod:`json` recurses once per level; with a raised interpreter recursion
  limit a deep document would overflow the C stack, so the limit is never relied on.

While parsing, ``NaN`` and ``Infinity`` are refused, and so is an object with a duplicate
key (RFC 8259 says names SHOULD be unique; a receiver that keeps the last one reads
``"lat": 900000001, "lat": 1`` as 1), with the JSON path of the object in the document.
"""

from __future__ import annotations

import json
import re
from collections.abc import Mapping
from typing import Final, final

import numpy as np
import numpy.typing as npt

from glosa_core.errors import DecodeError

__all__ = ["decode_text", "json_depth_exceeds", "parse_json"]

_SURROGATE: Final = re.compile("[\ud800-\udfff]")
_CHUNK_BYTES: Final = 1 << 18  # bytes scanned per step of the depth scan: 256 KiB
_QUOTE: Final = 0x22
# +1 for an opening bracket, -1 for a closing one, 0 for any other byte. UTF-8 encodes
# every non-ASCII character with bytes >= 0x80, so no other character can look like one.
_STEP: Final = np.zeros(256, dtype=np.int8)
_STEP[[ord("["), ord("{")]] = 1
_STEP[[ord("]"), ord("}")]] = -1


def decode_text(data: str | bytes, max_bytes: int) -> str:
    """``data`` as text: at most ``max_bytes`` (characters for ``str``), UTF-8 for bytes."""
    if len(data) > max_bytes:
        raise DecodeError("(document)", f"at most {max_bytes} bytes", len(data))
    if isinstance(data, bytes):
        try:
            return data.decode("utf-8-sig")
        except UnicodeDecodeError as exc:
            raise DecodeError("(document)", "UTF-8 text", str(exc)) from None
    lone = _SURROGATE.search(data)
    if lone is not None:
        raise DecodeError("(document)", "text without lone surrogates", lone.group())
    return data.removeprefix("\ufeff")


def json_depth_exceeds(text: str, max_depth: int) -> int | None:
    """The nesting depth of ``text``'s arrays and objects if it exceeds ``max_depth``,
    else ``None``. Linear time; memory bounded by one 256 KiB chunk beyond the text.

    Escapes are removed first (``\\\\`` then ``\\"``, left to right, as a JSON parser
    reads them), so every remaining ``"`` opens or closes a string; a bracket is counted
    only where an even number of quotes precedes it. For valid JSON the result is exact;
    for invalid JSON it may be anything, and the parser refuses the text anyway.

    >>> json_depth_exceeds('{"a": [[1, "]]]["], {}]}', 2)
    3
    >>> json_depth_exceeds('{"a": [[1, "]]]["], {}]}', 3) is None
    True
    """
    if text.count("[") + text.count("{") <= max_depth:
        return None  # cannot be deeper than the number of opening brackets
    plain = text.replace("\\\\", "").replace('\\"', "")
    raw = plain.encode("utf-8", "surrogatepass")
    depth = 0
    deepest = 0
    quotes = 0
    for start in range(0, len(raw), _CHUNK_BYTES):
        chunk: npt.NDArray[np.uint8] = np.frombuffer(
            raw, dtype=np.uint8, count=min(_CHUNK_BYTES, len(raw) - start), offset=start
        )
        inside = (np.cumsum(chunk == _QUOTE, dtype=np.int64) + quotes) & 1
        steps = np.where(inside == 0, _STEP[chunk], np.int8(0))
        levels = np.cumsum(steps, dtype=np.int64) + depth
        deepest = max(deepest, int(levels.max()))
        depth = int(levels[-1])
        quotes += int(np.count_nonzero(chunk == _QUOTE))
        if deepest > max_depth:
            return deepest
    return None


def _reject_constant(name: str) -> object:
    raise ValueError(f"{name} is not a JSON number")


@final
class _Duplicated(dict[str, object]):
    """An object whose key ``duplicate`` appeared more than once (found after parsing)."""

    __slots__ = ("duplicate",)

    def __init__(self, pairs: list[tuple[str, object]], duplicate: str) -> None:
        super().__init__(pairs)
        self.duplicate = duplicate


def _object(pairs: list[tuple[str, object]]) -> dict[str, object]:
    obj = dict(pairs)
    if len(obj) == len(pairs):
        return obj
    seen: set[str] = set()
    for key, _ in pairs:
        if key in seen:
            return _Duplicated(pairs, key)
        seen.add(key)
    raise AssertionError("unreachable: fewer keys than pairs means a duplicate")


def _duplicate_path(tree: object) -> tuple[str, str] | None:
    """``(JSON path, key)`` of the first object with a duplicate key, depth first."""
    stack: list[tuple[object, str]] = [(tree, "")]
    while stack:
        node, path = stack.pop()
        if isinstance(node, _Duplicated):
            return path, node.duplicate
        if isinstance(node, dict):
            stack.extend((v, f"{path}.{k}" if path else k) for k, v in reversed(list(node.items())))
        elif isinstance(node, list):
            stack.extend((v, f"{path}[{i}]") for i, v in reversed(list(enumerate(node))))
    return None


def parse_json(text: str, max_depth: int) -> Mapping[str, object]:
    """A JSON object from text; DecodeError if too deep, malformed or not an object."""
    found = json_depth_exceeds(text, max_depth)
    if found is not None:
        raise DecodeError("(document)", f"JSON nested at most {max_depth} deep", found)
    duplicates = False

    def hook(pairs: list[tuple[str, object]]) -> dict[str, object]:
        nonlocal duplicates
        obj = _object(pairs)
        duplicates = duplicates or isinstance(obj, _Duplicated)
        return obj

    try:
        tree: object = json.loads(text, parse_constant=_reject_constant, object_pairs_hook=hook)
    except (ValueError, RecursionError) as exc:  # RecursionError: never at max_depth <= 10^4
        raise DecodeError("(document)", "a JSON object", str(exc)[:200]) from None
    if duplicates:
        where = _duplicate_path(tree)
        assert where is not None
        path, key = where
        raise DecodeError(
            f"{path}.{key}" if path else key, "a JSON object without duplicate keys", key
        )
    if not isinstance(tree, dict):
        raise DecodeError("(document)", "a JSON object", type(tree).__name__)
    return tree
