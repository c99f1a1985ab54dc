"""Pickling of the value classes in the compiled build (outside the algorithms).

mypyc compiles the frozen dataclasses of the core into native classes whose fields can
only be set by their constructor, so the standard dataclass pickling (``__setstate__``
setting each field) fails there. Where the compiled modules are in use, the package
registers, once at import, a reducer per value class that rebuilds an instance through
its constructor from its ``init`` fields: the class validates them again and its
``__post_init__`` recomputes the rest. The pure build keeps Python's own pickling.
"""

from __future__ import annotations

import copyreg
import dataclasses
import sys
from collections.abc import Callable, Iterable
from typing import Any

__all__ = ["register_compiled_reducers"]


def _rebuild(cls: type[Any], init: dict[str, object]) -> Any:
    """An instance of ``cls`` from its ``init`` fields (the unpickling side)."""
    return cls(**init)


def _reduce(obj: Any) -> tuple[Callable[..., Any], tuple[Any, ...]]:
    cls = type(obj)
    init = {f.name: getattr(obj, f.name) for f in dataclasses.fields(cls) if f.init}
    return (_rebuild, (cls, init))


def register_compiled_reducers(module_names: Iterable[str]) -> int:
    """Register :func:`copyreg.pickle` reducers for every dataclass defined in the named
    (imported) modules; returns how many classes were registered."""
    count = 0
    for name in module_names:
        module = sys.modules.get(name)
        if module is None:
            continue
        for value in vars(module).values():
            if isinstance(value, type) and dataclasses.is_dataclass(value):
                copyreg.pickle(value, _reduce)
                count += 1
    return count
