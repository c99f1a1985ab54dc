"""The exceptions glosa_core raises.

One root, :class:`GlosaError`, and two kinds beneath it:

* :class:`InvalidInputError` (also a :class:`ValueError`): an argument of a public
  function is outside its documented domain. The message names the parameter, the
  allowed range and the value received.
* :class:`DecodeError` (also a :class:`ValueError`): a decoded J2735 message is malformed.
  The message and the :attr:`DecodeError.path` name the field, for example
  ``laneSet[3].nodeList.nodes[0].delta``, and :attr:`DecodeError.value` holds the value.

Expected outcomes, such as "no lane matched" or "timing unknown", are never exceptions:
they are results that carry a reason.

The value shown in a message is a bounded repr: at most
80 characters, containers shown 3 levels deep and 8 items wide, integers of more than
40 digits shown by their digit count. Building a message can therefore never raise nor
take time proportional to the value, whatever the value (a tree nested 10^5 deep, an
integer of 10^5 digits, an object whose ``__repr__`` raises).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from itertools import islice
from typing import Final, final

__all__ = ["DecodeError", "GlosaError", "InvalidInputError"]

_MAX_REPR: Final = 80  # characters of a value shown in a message
_MAX_REPR_DEPTH: Final = 3  # container levels shown; deeper ones are "[...]"
_MAX_REPR_ITEMS: Final = 8  # items shown per container; more are "..."
_MAX_INT_BITS: Final = 132  # about 40 decimal digits; larger ints show a digit count
_LOG10_2: Final = math.log10(2.0)


def _int_repr(value: int) -> str:
    if -(1 << _MAX_INT_BITS) < value < (1 << _MAX_INT_BITS):
        return int.__repr__(value)
    # Never converts the integer to text (Python refuses above 4300 digits, and the
    # conversion is quadratic): its size is known from its bit length.
    digits = int(value.bit_length() * _LOG10_2) + 1
    sign = "-" if value < 0 else ""
    return f"<{sign}int of ~{digits} digits>"


def _items_repr(items: list[str], more: bool, open_: str, close: str) -> str:
    if more:
        items.append("...")
    return open_ + ", ".join(items) + close


def _repr(value: object, depth: int) -> str:
    """A repr bounded in depth, width and length (never recursive past the depth)."""
    if value is None or isinstance(value, bool | float | complex):
        return repr(value)
    if isinstance(value, int):
        if type(value) is int:
            return _int_repr(value)
        if value.bit_length() > _MAX_INT_BITS:  # an int subclass: its repr may convert
            return f"<{type(value).__name__}: {_int_repr(int(value))}>"
        return repr(value)  # IntEnum, IntFlag: their own names
    if isinstance(value, str):
        head = str.__repr__(value[:_MAX_REPR])
        return head + "..." if len(value) > _MAX_REPR else head
    if isinstance(value, bytes | bytearray):
        head = repr(bytes(value[:_MAX_REPR]))
        return head + "..." if len(value) > _MAX_REPR else head
    if isinstance(value, list | tuple | set | frozenset | Mapping):
        if isinstance(value, Mapping):
            open_, close = "{", "}"
        elif isinstance(value, tuple):
            # A record (a NamedTuple such as AppState) shows its class: Name(...).
            open_, close = ("(" if type(value) is tuple else type(value).__name__ + "("), ")"
        elif isinstance(value, list):
            open_, close = "[", "]"
        elif isinstance(value, set):
            open_, close = "{", "}"
        else:
            open_, close = "frozenset({", "})"
        if depth >= _MAX_REPR_DEPTH:
            return f"{open_}...{close}" if len(value) else f"{open_}{close}"
        if isinstance(value, Mapping):
            pairs = islice(value.items(), _MAX_REPR_ITEMS)
            items = [f"{_repr(k, depth + 1)}: {_repr(v, depth + 1)}" for k, v in pairs]
        else:
            items = [_repr(v, depth + 1) for v in islice(value, _MAX_REPR_ITEMS)]
        if type(value) is tuple and len(value) == 1:
            return f"({items[0]},)"
        return _items_repr(items, len(value) > _MAX_REPR_ITEMS, open_, close)
    return repr(value)


def _bounded_repr(value: object) -> str:
    """The repr of ``value`` for an error message: at most 80 characters, never raising.

    >>> _bounded_repr(-1.0)
    '-1.0'
    >>> _bounded_repr(10**5000)
    '<int of ~5001 digits>'
    >>> deep: list[object] = []
    >>> for _ in range(100_000):
    ...     deep = [deep]
    >>> _bounded_repr(deep)
    '[[[[...]]]]'
    """
    try:
        text = _repr(value, 0)
    except Exception:  # a caller's object whose __repr__ or iteration fails
        text = f"<{type(value).__name__} object>"
    if len(text) > _MAX_REPR:
        return text[: _MAX_REPR - 3] + "..."
    return text


class GlosaError(Exception):
    """Root of every exception raised on purpose by glosa_core."""


@final
class InvalidInputError(GlosaError, ValueError):
    """An argument is outside its documented domain.

    Examples
    --------
    >>> raise InvalidInputError("speed_mps", ">= 0 and finite", -1.0)
    Traceback (most recent call last):
    ...
    glosa_core.errors.InvalidInputError: speed_mps must be >= 0 and finite, got -1.0
    """

    __slots__ = ("allowed", "parameter", "value")

    def __init__(self, parameter: str, allowed: str, value: object) -> None:
        self.parameter = parameter
        self.allowed = allowed
        self.value = value
        super().__init__(f"{parameter} must be {allowed}, got {_bounded_repr(value)}")


@final
class DecodeError(GlosaError, ValueError):
    """A decoded J2735 message is malformed; :attr:`path` names the field.

    Examples
    --------
    >>> err = DecodeError("laneSet[3].nodeList.nodes[0].delta", "a node-XY choice", "x")
    >>> err.path
    'laneSet[3].nodeList.nodes[0].delta'
    >>> str(err)
    "laneSet[3].nodeList.nodes[0].delta: expected a node-XY choice, got 'x'"
    """

    __slots__ = ("expected", "path", "value")

    def __init__(self, path: str, expected: str, value: object) -> None:
        self.path = path
        self.expected = expected
        self.value = value
        super().__init__(f"{path}: expected {expected}, got {_bounded_repr(value)}")
