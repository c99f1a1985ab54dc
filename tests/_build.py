"""Which build the tests run against, and the one place where the two builds differ.

The compiled build (a wheel built with ``GLOSA_CORE_COMPILE=1``, see docs/performance.md)
runs the same source through mypyc, which checks every argument against its annotation
when a compiled function is called or a compiled class is built. So, for arguments that
break the annotations (which ``mypy --strict`` refuses in the caller anyway):

- another type (``None``, a ``str``, a ``float`` for an ``int``) raises mypyc's
  ``TypeError`` at the call, before the library's own check could raise
  ``InvalidInputError``;
- a ``bool`` where an ``int`` or ``float`` is annotated is converted to ``0``/``1`` (``0.0``
  /``1.0``) at the call, so the library's refusal of ``bool`` never sees it.

Every value of the annotated type is checked identically in both builds.
"""

from __future__ import annotations

from contextlib import AbstractContextManager
from typing import Final

import pytest

import glosa_core
from glosa_core.errors import InvalidInputError

COMPILED: Final[bool] = glosa_core.COMPILED

#: What a public function may raise for an argument of any type.
ARGUMENT_ERRORS: Final[tuple[type[Exception], ...]] = (
    (InvalidInputError, TypeError) if COMPILED else (InvalidInputError,)
)

#: A case whose argument is a ``bool`` where a number is annotated: refused by the pure
#: build; the compiled build converts it at the call (xfail there, strictly).
bool_converted_when_compiled: Final = pytest.mark.xfail(
    COMPILED,
    strict=True,
    reason="compiled build: mypyc converts a bool argument to the annotated int/float",
)


def raises_wrong_type(match: str) -> AbstractContextManager[object]:
    """Expect the error for an argument of the wrong Python type.

    ``InvalidInputError`` whose message matches ``match`` (the parameter's name) in the pure
    build; mypyc's ``TypeError`` for a type other than the annotation's in the compiled one.
    """
    if COMPILED:
        return pytest.raises(TypeError, match="object expected")
    return pytest.raises(InvalidInputError, match=match)


#: A case whose argument has another type than the annotated one: ``InvalidInputError`` in
#: the pure build; the compiled build raises mypyc's ``TypeError`` (xfail there, strictly).
wrong_type_when_compiled: Final = pytest.mark.xfail(
    COMPILED,
    raises=TypeError,
    strict=True,
    reason="compiled build: mypyc raises TypeError for an argument of another type",
)
