"""JSON text parsed safely with the standard library (private).

JSON received from a roadside unit or read from a log is untrusted. Before
:func:`json.loads` runs, the text is:

* bounded in size (``max_bytes``, the same bound as XML);
* decoded as UTF-8 (``bytes``; a UTF-8 byte-order mark is dropped) or checked to be
  encodable (``str``: a lone surrogate is refused);
* scanned, in linear time and bounded memory, for the nesting depth of its arrays and
  objects and for its number of values, outside strings: deeper than ``max_depth`` or
  more than ``max_elements`` values is refused before parsing. The C scanner of
  :mod:`json` recurses once per level; with a raised interpreter recursion limit a deep
  document would overflow the C stack, so that limit is never relied on. The value count
  bounds the memory the parsed tree takes (about 100 bytes a value).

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

__all__ = ["decode_text", "json_shape_refusal", "parse_json"]

_SURROGATE: Final = re.compile("[\ud800-\udfff]")
_CHUNK_BYTES: Final = 1 << 18  # bytes scanned per step of the depth scan: 256 KiB
_QUOTE: Final = 0x22
_COMMA: Final = 0x2C
_OPEN: Final = 0x7B  # "{", and "[" once 0x20 is or-ed in
_CLOSE: Final = 0x7D  # "}", and "]" likewise
# UTF-8 encodes every non-ASCII character with bytes >= 0x80, so no byte of one can look
# like a quote, a bracket or a comma, even with 0x20 or-ed in.


def decode_text(data: str | bytes, max_bytes: int) -> str:
    """``data`` as text: at most ``max_bytes`` (characters for ``str``), UTF-8 for bytes."""
    if len(data) > max_bytes:
        raise DecodeError("(document)", f"at most {max_bytes} bytes", len(data))
    if isinstance(data, bytes):
        try:
            return data.decode("utf-8-sig")
        except UnicodeDecodeError as exc:
            raise DecodeError("(document)", "UTF-8 text", str(exc)) from None
    lone = None if data.isascii() else _SURROGATE.search(data)
    if lone is not None:
        raise DecodeError("(document)", "text without lone surrogates", lone.group())
    return data.removeprefix("\ufeff")


def _scan(raw: bytes) -> tuple[int, int]:
    """``(deepest nesting, values)`` of JSON text encoded as UTF-8, outside strings, where
    values is the number of opening brackets and commas plus one (at least the number of
    values). Only the quotes, brackets and commas of each chunk are looked at."""
    depth = 0
    deepest = 0
    quotes = 0
    separators = 0
    for start in range(0, len(raw), _CHUNK_BYTES):
        chunk: npt.NDArray[np.uint8] = np.frombuffer(
            raw, dtype=np.uint8, count=min(_CHUNK_BYTES, len(raw) - start), offset=start
        )
        # "[" | 0x20 is "{" and "]" | 0x20 is "}", and no other byte maps onto either.
        folded = chunk | np.uint8(0x20)
        marks = chunk[
            (chunk == _QUOTE) | (chunk == _COMMA) | (folded == _OPEN) | (folded == _CLOSE)
        ]
        if marks.size == 0:
            continue
        is_quote = marks == _QUOTE
        outside = ((np.cumsum(is_quote, dtype=np.int64) + quotes) & 1) == 0
        folded_marks = marks | np.uint8(0x20)
        opening = outside & (folded_marks == _OPEN)
        steps = opening.astype(np.int64) - (outside & (folded_marks == _CLOSE)).astype(np.int64)
        levels = np.cumsum(steps) + depth
        deepest = max(deepest, int(levels.max()))
        depth = int(levels[-1])
        quotes += int(np.count_nonzero(is_quote))
        separators += int(np.count_nonzero(opening | (outside & (marks == _COMMA))))
    return deepest, separators + 1


def json_shape_refusal(text: str, max_depth: int, max_elements: int) -> DecodeError | None:
    """Why ``text`` is refused before parsing (too deep, too many values), or ``None``.

    The nesting depth of arrays and objects is counted outside strings, and so are the
    values (bounded by one plus the number of opening brackets and commas). Linear time;
    memory bounded by one 256 KiB chunk beyond the text. Escapes are removed first
    (``\\\\`` then ``\\"``, left to right, as a JSON parser reads them), so every
    remaining ``"`` opens or closes a string. For valid JSON the depth is exact, and the
    value count is exact but for one extra per empty array or object; for invalid JSON
    they may be anything, and the parser refuses the text anyway.

    >>> print(json_shape_refusal('{"a": [[1, "]]]["], {}]}', 2, 100))
    (document): expected JSON nested at most 2 deep, got 3
    >>> print(json_shape_refusal('{"a": [[1, "]]]["], {}]}', 3, 100))
    None
    >>> print(json_shape_refusal('[1, 2, 3, 4]', 3, 4))
    (document): expected at most 4 JSON values, got 5
    """
    brackets = text.count("[") + text.count("{")
    if brackets <= max_depth and brackets + text.count(",") + 1 <= max_elements:
        return None  # the counts including strings are already small enough
    plain = text.replace("\\\\", "").replace('\\"', "")
    deepest, values = _scan(plain.encode("utf-8", "surrogatepass"))
    if deepest > max_depth:
        return DecodeError("(document)", f"JSON nested at most {max_depth} deep", deepest)
    if values > max_elements:
        return DecodeError("(document)", f"at most {max_elements} JSON values", values)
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


def _duplicated(pairs: list[tuple[str, object]]) -> _Duplicated:
    """The object of ``pairs``, which hold a key twice, marked with that key."""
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


def parse_json(text: str, max_depth: int, max_elements: int) -> Mapping[str, object]:
    """A JSON object from text; DecodeError if too deep, too large, malformed or not an
    object, or if an object has a duplicate key."""
    refusal = json_shape_refusal(text, max_depth, max_elements)
    if refusal is not None:
        raise refusal
    found: list[_Duplicated] = []

    def hook(pairs: list[tuple[str, object]]) -> dict[str, object]:
        obj = dict(pairs)
        if len(obj) == len(pairs):
            return obj
        marked = _duplicated(pairs)
        found.append(marked)
        return marked

    try:
        tree: object = json.loads(text, parse_constant=_reject_constant, object_pairs_hook=hook)
    except (ValueError, RecursionError) as exc:  # RecursionError: never at max_depth <= 10^4
        raise DecodeError("(document)", "a JSON object", str(exc)[:200]) from None
    if found:
        where = _duplicate_path(tree)
        assert where is not None
        path, key = where
        raise DecodeError(
            f"{path}.{key}" if path else key, "a JSON object without duplicate keys", key
        )
    if not isinstance(tree, dict):
        raise DecodeError("(document)", "a JSON object", type(tree).__name__)
    return tree
