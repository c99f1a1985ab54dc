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
"""

from __future__ import annotations

from typing import Final, final

__all__ = ["DecodeError", "GlosaError", "InvalidInputError"]

_MAX_REPR: Final = 80


def _short_repr(value: object) -> str:
    text = repr(value)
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
        super().__init__(f"{parameter} must be {allowed}, got {_short_repr(value)}")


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
        super().__init__(f"{path}: expected {expected}, got {_short_repr(value)}")
