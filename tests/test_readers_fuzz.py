"""Property: whatever is done to a real sample (fields deleted, types swapped, values out of
range, nesting truncated), reading it either succeeds or raises DecodeError, and the
error's path names a field of the (mutated) input's J2735 structure."""

from __future__ import annotations

import os
import re
from collections.abc import Mapping
from typing import Final

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from glosa_core.errors import DecodeError
from glosa_core.readers import MessageForm, read_message
from glosa_core.readers._xer import parse_xer
from tests._readers_util import (
    JER_MAP_156,
    ODE_V6_SPAT_12111,
    ODE_V8_MAP_12110,
    ODE_V8_SPAT_12111,
    XER_SPAT_12111,
    jer_to_asn1tools,
    repaired_xer_map_12110,
    sample_json,
    sample_text,
)

Key = str | int
_COMPONENT: Final = re.compile(r"([^.\[\]]+)((?:\[\d+\])*)")
# GLOSA_FUZZ_EXAMPLES raises the example count for a longer local hunt.
_FUZZ: Final = settings(
    max_examples=int(os.environ.get("GLOSA_FUZZ_EXAMPLES", "120")),
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)


def _leaves_and_nodes(tree: object, prefix: tuple[Key, ...] = ()) -> list[tuple[Key, ...]]:
    """Every location in a tree (mapping keys, list and tuple indices)."""
    out: list[tuple[Key, ...]] = [prefix] if prefix else []
    if isinstance(tree, Mapping):
        for k, v in tree.items():
            out += _leaves_and_nodes(v, (*prefix, k))
    elif isinstance(tree, list | tuple):
        for i, v in enumerate(tree):
            out += _leaves_and_nodes(v, (*prefix, i))
    return out


_DELETE: Final = object()


def _replace(tree: object, at: tuple[Key, ...], new: object) -> object:
    """A copy of ``tree`` with the value at ``at`` replaced (or deleted), copying only
    the containers on the way."""
    if not at:
        return new
    head, rest = at[0], at[1:]
    if isinstance(tree, Mapping):
        out = dict(tree)
        if not rest and new is _DELETE:
            del out[str(head)]
        else:
            out[str(head)] = _replace(tree[str(head)], rest, new)
        return out
    assert isinstance(tree, list | tuple)
    assert isinstance(head, int)
    items = list(tree)
    if not rest and new is _DELETE:
        del items[head]
    else:
        items[head] = _replace(items[head], rest, new)
    return tuple(items) if isinstance(tree, tuple) else items


def _value_at(tree: object, at: tuple[Key, ...]) -> object:
    for k in at:
        tree = tree[k] if isinstance(tree, list | tuple) else tree[str(k)]  # type: ignore[index]
    return tree


_SWAPS: Final = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(min_value=-(2**40), max_value=2**40),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=8),
    st.just([]),
    st.just({}),
    st.just([1, "x"]),
    st.just({"x": 1}),
    st.just(("node-XY6", 3)),
    st.just((b"\x80", 2)),
)


@st.composite
def _mutations(draw: st.DrawFn, tree: object) -> object:
    """Up to three mutations: delete, swap type, push out of range, truncate nesting."""
    for _ in range(draw(st.integers(min_value=1, max_value=3))):
        locations = _leaves_and_nodes(tree)
        if not locations:
            break
        at = draw(st.sampled_from(locations))
        op = draw(st.sampled_from(["delete", "swap", "range", "truncate"]))
        old = _value_at(tree, at)
        if op == "delete":
            new: object = _DELETE
        elif op == "swap":
            new = draw(_SWAPS)
        elif op == "range":
            if isinstance(old, int) and not isinstance(old, bool):
                new = old + draw(st.sampled_from([-(2**31), -70000, -1, 1, 70000, 2**31]))
            elif isinstance(old, float):
                new = old * draw(st.sampled_from([-1.0, 3.0, 1e-9, 1e12]))
            else:
                new = draw(_SWAPS)
        else:
            new = {} if isinstance(old, Mapping) else [] if isinstance(old, list | tuple) else None
        tree = _replace(tree, at, new)
    return tree


def _components(path: str) -> list[Key]:
    out: list[Key] = []
    for name in path.split("."):
        m = _COMPONENT.fullmatch(name)
        assert m is not None, path
        out.append(m.group(1))
        out += [int(i) for i in re.findall(r"\[(\d+)\]", m.group(2))]
    return out


def _resolves(frame: object, path: str) -> bool:
    """The J2735 path exists in a JER / asn1tools tree: every component but the last must
    exist, and the last must exist or be a field missing from an existing SEQUENCE."""
    comps = _components(path)
    node: object = frame
    if comps[0] not in ("messageId", "value") and isinstance(frame, Mapping):
        node = frame.get("value")
        if isinstance(node, tuple):
            node = node[1]
    for i, c in enumerate(comps):
        last = i == len(comps) - 1
        if isinstance(node, tuple) and len(node) == 2 and node[0] == c:
            node = node[1]
        elif isinstance(c, int):
            if not isinstance(node, list) or c >= len(node):
                return False
            node = node[c]
        elif isinstance(node, Mapping) and c in node:
            node = node[c]
        else:
            # Absent: only a missing field of an existing SEQUENCE, as the last component.
            return isinstance(node, Mapping) and last
    return True


def _all_keys(tree: object) -> set[str]:
    if isinstance(tree, Mapping):
        keys = {str(k) for k in tree}
        for v in tree.values():
            keys |= _all_keys(v)
        return keys
    if isinstance(tree, list | tuple):
        return set().union(*(_all_keys(v) for v in tree)) if tree else set()
    return set()


# J2735 field and type names: those of the XER samples (asn1c spells every field the
# ASN.1 way), plus the fields a sample may lack.
_EXTRA_J2735: Final = {
    *("messageId", "value", "timing", "minEndTime", "region", "speeds", "moy", "name"),
    *("type", "speed", "confidence", "distance", "class", "startTime", "likelyTime"),
    *("nextTime", "enabledLanes", "movementName", "speedLimits", "remoteIntersection"),
    *("userClass", "dWidth", "computed", "lat", "long", "lon", "node-LatLon"),
}


def _j2735_vocabulary() -> set[str]:
    names = set(_EXTRA_J2735)
    for text in (repaired_xer_map_12110(), sample_text(XER_SPAT_12111)):
        names |= _all_keys(parse_xer(text)[1])
    return names


def _check(data: object, form: MessageForm, names: set[str] | None) -> None:
    error: DecodeError | None = None
    try:
        read_message(data, form=form)  # type: ignore[arg-type]
    except DecodeError as exc:
        error = exc
    if error is None:
        return
    assert error.path
    if names is None:
        assert _resolves(data, error.path), error.path
    else:
        for c in _components(error.path):
            assert isinstance(c, int) or c in names or c == "(document)", error.path


@pytest.fixture(scope="module")
def vocabulary() -> set[str]:
    return _j2735_vocabulary()


@given(data=st.data())
@_FUZZ
def test_mutated_jer_map_raises_only_decode_error_at_an_existing_path(data: st.DataObject) -> None:
    tree = sample_json(JER_MAP_156)
    _check(data.draw(_mutations(tree)), MessageForm.PYCRATE_JER, None)


@given(data=st.data())
@_FUZZ
def test_mutated_asn1tools_map_raises_only_decode_error_at_an_existing_path(
    data: st.DataObject,
) -> None:
    tree = jer_to_asn1tools(sample_json(JER_MAP_156))
    _check(data.draw(_mutations(tree)), MessageForm.ASN1TOOLS, None)


@pytest.mark.parametrize("name", [ODE_V8_MAP_12110, ODE_V8_SPAT_12111, ODE_V6_SPAT_12111])
@given(data=st.data())
@_FUZZ
def test_mutated_ode_raises_only_decode_error_naming_j2735_fields(
    name: str, data: st.DataObject, vocabulary: set[str]
) -> None:
    tree = sample_json(name)
    mutated = data.draw(_mutations(tree))
    _check(mutated, MessageForm.ODE_JSON, vocabulary | _all_keys(mutated) | {"lat", "long"})


_LEAF: Final = re.compile(r"<([A-Za-z][\w-]*)>([^<]*)</\1>")


@pytest.mark.parametrize("which", ["map", "spat"])
@given(data=st.data())
@_FUZZ
def test_mutated_xer_raises_only_decode_error_naming_j2735_fields(
    which: str, data: st.DataObject, vocabulary: set[str]
) -> None:
    text = repaired_xer_map_12110() if which == "map" else sample_text(XER_SPAT_12111)
    for _ in range(data.draw(st.integers(min_value=1, max_value=3))):
        leaves = list(_LEAF.finditer(text))
        if not leaves:
            break
        m = data.draw(st.sampled_from(leaves))
        op = data.draw(st.sampled_from(["delete", "text", "truncate"]))
        if op == "delete":
            text = text[: m.start()] + text[m.end() :]
        elif op == "text":
            new = data.draw(
                st.one_of(
                    st.integers(min_value=-(2**33), max_value=2**33).map(str),
                    st.text(alphabet="01-x9 ", max_size=20),
                )
            )
            text = text[: m.start(2)] + new + text[m.end(2) :]
        else:
            text = text[: data.draw(st.integers(min_value=0, max_value=len(text)))]
    _check(text, MessageForm.ASN1C_XER, vocabulary)
