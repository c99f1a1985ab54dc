"""Hostile-input fuzzing of every reader and form (issue 13, "what it must show").

Property of every test here: whatever the input (bytes flipped, text truncated or
spliced, a value of the wrong type in any field, nesting of any depth anywhere, any
declared encoding, duplicate keys, arguments of the wrong type), a reader either returns
or raises a :class:`~glosa_core.errors.GlosaError`; nothing else escapes, each document
takes under 2 s (timed untraced) and its peak traced memory (a second, traced read) stays
under 64 MiB. Those two figures are
resource bounds (a stuck or exploding read fails), not benchmarks; the figures measured
at the limits are in ``docs/robustness.md``.

The documents are the small hand-written ones of ``tests/_readers_docs.py`` (so the suite
never skips) and, where the shared samples are present, the real ones.
GLOSA_FUZZ_EXAMPLES raises the example count for a longer local hunt.
"""

from __future__ import annotations

import copy
import encodings.aliases
import functools
import json
import os
import re
import time
import tracemalloc
from collections.abc import Callable, Mapping
from contextlib import suppress
from pathlib import Path
from typing import Final

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from glosa_core.errors import DecodeError, GlosaError, InvalidInputError
from glosa_core.files import read_map_csv_file, read_message_file
from glosa_core.readers import (
    DEFAULT_MAX_ELEMENTS,
    DEFAULT_MAX_INPUT_BYTES,
    MessageForm,
    read_map,
    read_map_csv,
    read_message,
    read_spat,
)
from glosa_core.readers._xer import XML_ENCODINGS
from tests._readers_docs import (
    JER_MAP,
    JER_SPAT,
    ODE_MAP,
    ODE_SPAT,
    XER_MAP,
    XER_SPAT,
    asn1tools_map,
    asn1tools_spat,
    csv_text,
    worst_case_documents,
)
from tests._readers_util import (
    JER_MAP_156,
    ODE_V8_SPAT_12111,
    XER_12110_DEFECT,
    XER_12110_REPAIR,
    XER_MAP_12110,
    XER_SPAT_12111,
)
from tests._samples import samples_dir

# Per document: a resource bound in CPU seconds of this process (time.process_time), not a
# benchmark and not wall time, which other work on a shared machine stretches.
TIME_BOUND_S: Final = 2.0
PEAK_BOUND_BYTES: Final = 64 * 1024 * 1024  # per document, traced by tracemalloc
_N: Final = int(os.environ.get("GLOSA_FUZZ_EXAMPLES", "25"))
_FUZZ: Final = settings(
    max_examples=_N,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)

Key = str | int


def _check(call: Callable[[], object]) -> None:
    """Read one document: a GlosaError is fine, anything else escapes. The call is made
    twice: timed (process_time: CPU seconds) untraced, then under tracemalloc for its peak
    memory, so that the tracing overhead (several times the read) is not counted as read
    time."""
    start = time.process_time()
    with suppress(GlosaError):
        call()
    elapsed = time.process_time() - start
    assert elapsed < TIME_BOUND_S, f"took {elapsed:.2f} s"
    tracemalloc.start()
    try:
        with suppress(GlosaError):
            call()
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < PEAK_BOUND_BYTES, f"peak {peak / 2**20:.1f} MiB"


def _read_all_ways(data: str | bytes | Mapping[str, object]) -> None:
    """The form detected, and each form named, on one document."""
    for form in (None, *MessageForm):
        _check(lambda: read_message(data, form=form))  # noqa: B023 (called at once)


# ---------------------------------------------------------------- the documents


def _sample_texts() -> dict[str, str]:
    """The real samples that are present (none is required)."""
    folder = samples_dir()
    out: dict[str, str] = {}
    if folder is None:
        return out
    for name in (XER_SPAT_12111, ODE_V8_SPAT_12111, JER_MAP_156, XER_MAP_12110):
        path = folder / name
        if path.is_file():
            text = path.read_text(encoding="utf-8")
            out[name] = text.replace(XER_12110_DEFECT, XER_12110_REPAIR)
    return out


TEXTS: Final[dict[str, str]] = {
    "xer-map": XER_MAP,
    "xer-spat": XER_SPAT,
    "jer-map": json.dumps(JER_MAP),
    "jer-spat": json.dumps(JER_SPAT),
    "ode-map": json.dumps(ODE_MAP),
    "ode-spat": json.dumps(ODE_SPAT),
    **_sample_texts(),
}
TREES: Final[dict[str, object]] = {
    "jer-map": JER_MAP,
    "jer-spat": JER_SPAT,
    "ode-map": ODE_MAP,
    "ode-spat": ODE_SPAT,
    "asn1tools-map": asn1tools_map(),
    "asn1tools-spat": asn1tools_spat(),
}


def _locations(tree: object, prefix: tuple[Key, ...] = ()) -> list[tuple[Key, ...]]:
    """Every location in a tree: mapping keys, list and tuple indices."""
    out: list[tuple[Key, ...]] = [prefix] if prefix else []
    if isinstance(tree, Mapping):
        for k, v in tree.items():
            out += _locations(v, (*prefix, k))
    elif isinstance(tree, list | tuple):
        for i, v in enumerate(tree):
            out += _locations(v, (*prefix, i))
    return out


def _replaced(tree: object, at: tuple[Key, ...], new: object) -> object:
    """A copy of ``tree`` with the value at ``at`` replaced (containers copied on the way)."""
    if not at:
        return new
    head, rest = at[0], at[1:]
    if isinstance(tree, Mapping):
        out = dict(tree)
        out[str(head)] = _replaced(tree[str(head)], rest, new)
        return out
    assert isinstance(tree, list | tuple)
    assert isinstance(head, int)
    items = list(tree)
    items[head] = _replaced(items[head], rest, new)
    return tuple(items) if isinstance(tree, tuple) else items


class _HostileRepr:
    def __repr__(self) -> str:
        raise RuntimeError("repr refused")


def _deep(depth: int, kind: str) -> object:
    node: object = {} if kind == "dict" else []
    for _ in range(depth):
        node = {"a": node} if kind == "dict" else [node]
    return node


# Values of every wrong type, and the edges of the right ones.
HOSTILE: tuple[object, ...] = (
    None,
    True,
    False,
    0,
    -1,
    2**31,
    -(2**63),
    10**5000,
    float("nan"),
    float("inf"),
    -0.0,
    1e308,
    "",
    "0",
    "\ud800",
    "x" * 10_000,
    "1" * 5000,
    b"\x80",
    bytearray(b"\x00"),
    (),
    ("node-XY6", 3),
    (b"\x80", 2),
    (b"", 10**9),
    [],
    [None],
    {},
    {"": None},
    {1: 2},
    {(): ()},
    {"value": "zz", "length": -1},
    frozenset({1}),
    _HostileRepr(),
)
SHALLOW_HOSTILE: Final = HOSTILE
HOSTILE += (_deep(10_000, "list"), _deep(10_000, "dict"))


# ---------------------------------------------------------------- bytes and text


@given(name=st.sampled_from(sorted(TEXTS)), data=st.data())
@_FUZZ
def test_byte_flips_in_any_text_raise_only_glosa_errors_within_bounds(
    name: str, data: st.DataObject
) -> None:
    raw = bytearray(TEXTS[name].encode("utf-8"))
    for _ in range(data.draw(st.integers(1, 8))):
        at = data.draw(st.integers(0, len(raw) - 1))
        raw[at] ^= data.draw(st.integers(1, 255))
    _read_all_ways(bytes(raw))
    text = bytes(raw).decode("utf-8", "surrogateescape")  # may hold lone surrogates
    _check(lambda: read_message(text))


@given(name=st.sampled_from(sorted(TEXTS)), data=st.data())
@_FUZZ
def test_truncated_or_spliced_text_raises_only_glosa_errors_within_bounds(
    name: str, data: st.DataObject
) -> None:
    text = TEXTS[name]
    a = data.draw(st.integers(0, len(text)))
    b = data.draw(st.integers(a, len(text)))
    op = data.draw(st.sampled_from(["truncate", "delete", "repeat", "insert"]))
    if op == "truncate":
        text = text[:a]
    elif op == "delete":
        text = text[:a] + text[b:]
    elif op == "repeat":
        text = text[:b] + text[a:b] * data.draw(st.integers(1, 50)) + text[b:]
    else:
        text = text[:a] + data.draw(st.text(max_size=40)) + text[a:]
    _read_all_ways(text)
    _read_all_ways(text.encode("utf-8", "surrogatepass"))


# ---------------------------------------------------------------- every field of a tree


@pytest.mark.parametrize("name", sorted(TREES))
def test_a_wrong_value_in_every_field_of_every_tree_form_is_only_a_glosa_error(
    name: str,
) -> None:
    """Exhaustive: each location of the document, replaced by each shallow hostile value
    (the deep ones have their own test), read with its form detected. Time is bounded per
    read; memory is bounded by the other tests (tracemalloc would triple this one)."""
    tree = TREES[name]
    for at in _locations(tree):
        for value in SHALLOW_HOSTILE:
            mutated = _replaced(tree, at, value)
            start = time.process_time()
            with suppress(GlosaError):
                read_message(mutated)  # type: ignore[arg-type]
            assert time.process_time() - start < TIME_BOUND_S, at


@given(name=st.sampled_from(sorted(TREES)), data=st.data())
@_FUZZ
def test_wrong_values_in_several_fields_at_once_are_only_glosa_errors(
    name: str, data: st.DataObject
) -> None:
    tree = TREES[name]
    locations = _locations(tree)
    done: list[tuple[Key, ...]] = []
    for _ in range(data.draw(st.integers(1, 4))):
        at = locations[data.draw(st.integers(0, len(locations) - 1))]
        if any(at[: len(d)] == d for d in done):
            continue  # inside a value already replaced
        tree = _replaced(tree, at, HOSTILE[data.draw(st.integers(0, len(HOSTILE) - 1))])
        done.append(at)
    assert isinstance(tree, Mapping)
    _read_all_ways(tree)


_LEAF_TEXTS: Final = (
    "",
    "-",
    "+",
    "1" * 5000,
    "1e5",
    "0x10",
    " 1 ",
    "\u0661",
    "01" * 40,
    "<a/>",
    "<a><b/></a>",
    "&amp;",
    "<![CDATA[1]]>",
    "<!-- c -->",
)


@pytest.mark.parametrize("name", ["xer-map", "xer-spat"])
def test_a_wrong_text_in_every_xer_leaf_is_only_a_glosa_error(name: str) -> None:
    """Exhaustive: each leaf of the document, its text replaced by each hostile text."""
    text = TEXTS[name]
    starts = [i for i in range(len(text)) if text.startswith("</", i)]
    for end in starts:
        begin = text.rfind(">", 0, end) + 1
        if text[begin - 2] == "/" or begin <= 0:
            continue
        for leaf in _LEAF_TEXTS:
            start = time.process_time()
            with suppress(GlosaError):
                read_message(text[:begin] + leaf + text[end:])
            assert time.process_time() - start < TIME_BOUND_S


# ---------------------------------------------------------------- nesting


@given(
    name=st.sampled_from(sorted(TREES)),
    depth=st.sampled_from([65, 1000, 20_000, 100_000]),
    kind=st.sampled_from(["list", "dict"]),
    data=st.data(),
)
@_FUZZ
def test_nesting_of_any_depth_anywhere_is_only_a_glosa_error(
    name: str, depth: int, kind: str, data: st.DataObject
) -> None:
    tree = TREES[name]
    at = data.draw(st.sampled_from(_locations(tree)))
    deep = _deep(depth, kind)
    _read_all_ways(_replaced(tree, at, deep))  # type: ignore[arg-type]
    if name.startswith("asn1tools"):
        return
    # The same as JSON text: the deep value spliced in where a placeholder was written.
    placeholder = "\x00deep\x00"
    text = json.dumps(_replaced(tree, at, placeholder))
    nested = (
        ("[" * depth + "]" * depth) if kind == "list" else ('{"a":' * depth + "{}" + "}" * depth)
    )
    _read_all_ways(text.replace(json.dumps(placeholder), nested))


@given(
    name=st.sampled_from(["xer-map", "xer-spat"]), depth=st.integers(60, 100_000), data=st.data()
)
@_FUZZ
def test_xml_nesting_of_any_depth_anywhere_is_only_a_glosa_error(
    name: str, depth: int, data: st.DataObject
) -> None:
    text = TEXTS[name]
    at = data.draw(st.sampled_from([i for i in range(len(text)) if text[i] == ">"])) + 1
    _read_all_ways(text[:at] + "<x>" * depth + "</x>" * depth + text[at:])


# ---------------------------------------------------------------- encodings

_CODEC_NAMES: Final = sorted(
    {*encodings.aliases.aliases, *encodings.aliases.aliases.values(), *XML_ENCODINGS}
    | {"utf-7", "x-foo", "rot13", "hex", "zlib", "base64", "uu", "idna", "undefined"}
    | {"punycode", "utf-8-sig", "unicode_escape", "mbcs", "oem"}
)


@given(
    name=st.sampled_from(["xer-map", "xer-spat"]),
    declared=st.sampled_from(_CODEC_NAMES) | st.text(max_size=12),
    codec=st.sampled_from(["utf-8", "latin-1", "utf-16", "utf-32", "cp500", "utf-7"]),
)
@_FUZZ
def test_any_declared_encoding_is_read_only_if_allowed(
    name: str, declared: str, codec: str
) -> None:
    """Property: a name outside the allow-list is refused at (document); bytes in any
    codec under any declaration give only GlosaError."""
    declaration = f'<?xml version="1.0" encoding="{declared}"?>'
    # The body's own declaration, if any, is replaced (two would be malformed XML).
    body = re.sub(r"\A<\?xml[^>]*\?>\s*", "", TEXTS[name])
    allowed = declared.upper() in XML_ENCODINGS
    try:
        raw = (declaration + body).encode(codec)
    except UnicodeEncodeError:
        return
    _check(lambda: read_message(raw))
    if codec == "utf-8" and declared.isascii() and '"' not in declared and "?>" not in declared:
        if allowed:
            read_message(raw)  # the body is ASCII, valid in every allowed encoding
        else:
            with pytest.raises(DecodeError) as info:
                read_message(raw)
            assert info.value.path == "(document)"


# ---------------------------------------------------------------- duplicate keys


def _dumps_with_duplicate(tree: object, at: tuple[Key, ...], key: str, extra: str) -> str:
    """JSON of ``tree`` in which the object at ``at`` has ``key`` twice (``extra`` first)."""
    if isinstance(tree, Mapping):
        parts = [f"{json.dumps(key)}: {extra}"] if not at else []
        for k, v in tree.items():
            on_path = bool(at) and at[0] == k
            inner = _dumps_with_duplicate(v, at[1:], key, extra) if on_path else json.dumps(v)
            parts.append(f"{json.dumps(k)}: {inner}")
        return "{" + ", ".join(parts) + "}"
    assert isinstance(tree, list)
    assert at
    items = [
        _dumps_with_duplicate(v, at[1:], key, extra) if i == at[0] else json.dumps(v)
        for i, v in enumerate(tree)
    ]
    return "[" + ", ".join(items) + "]"


@given(
    name=st.sampled_from(["jer-map", "jer-spat", "ode-map", "ode-spat"]),
    extra=st.sampled_from(["null", "1", '"x"', "[]", "{}", "900000001"]),
    data=st.data(),
)
@_FUZZ
def test_a_duplicate_key_anywhere_in_json_is_refused_with_its_path(
    name: str, extra: str, data: st.DataObject
) -> None:
    """Property: a JSON document with any key written twice is refused, and the path
    names that key in the document."""
    tree = TREES[name]
    objects = [
        at
        for at in [(), *_locations(tree)]
        if isinstance(_value_at(tree, at), Mapping) and _value_at(tree, at)
    ]
    at = data.draw(st.sampled_from(objects))
    node = _value_at(tree, at)
    assert isinstance(node, Mapping)
    key = data.draw(st.sampled_from(sorted(node)))
    text = _dumps_with_duplicate(tree, at, key, extra)
    for payload in (text, text.encode("utf-8")):
        with pytest.raises(DecodeError) as info:
            read_message(payload)
        assert info.value.path.split(".")[-1] == key
        assert info.value.value == key


def _value_at(tree: object, at: tuple[Key, ...]) -> object:
    for k in at:
        tree = tree[k] if isinstance(tree, list | tuple) else tree[str(k)]  # type: ignore[index]
    return tree


# ---------------------------------------------------------------- the multi-MAP CSV


@given(data=st.data())
@_FUZZ
def test_damaged_multi_map_csv_raises_only_glosa_errors_within_bounds(
    data: st.DataObject,
) -> None:
    text = csv_text()
    for _ in range(data.draw(st.integers(1, 4))):
        a = data.draw(st.integers(0, len(text)))
        b = data.draw(st.integers(a, min(len(text), a + 30)))
        text = (
            text[:a]
            + data.draw(st.sampled_from(["", "\n", ",", "MAP,", '"', "[[[", "\ud800"]))
            + text[b:]
        )
    _check(lambda: read_map_csv(text))


# ---------------------------------------------------------------- argument types


# Drawn by index, so that hypothesis never has to print a value such as 10**5000.
ARGUMENTS: Final = (*SHALLOW_HOSTILE, object(), MessageForm.ODE_JSON, "<SPAT/>", b"{}")
_ARGUMENT: Final = st.integers(0, len(ARGUMENTS) - 1)


@given(data=_ARGUMENT, form=_ARGUMENT, edition=_ARGUMENT, limit=_ARGUMENT)
@_FUZZ
def test_wrong_argument_types_for_every_reader_are_invalid_input_errors(
    data: int, form: int, edition: int, limit: int
) -> None:
    """Property: any argument of any type gives a result or a GlosaError, never a
    TypeError or AttributeError; a wrong type for the edition is an InvalidInputError."""
    a, f, e, n = ARGUMENTS[data], ARGUMENTS[form], ARGUMENTS[edition], ARGUMENTS[limit]
    calls: list[Callable[[], object]] = [
        lambda: read_message(a, form=f, edition=e),  # type: ignore[arg-type]
        lambda: read_message(XER_SPAT, max_bytes=n),  # type: ignore[arg-type]
        lambda: read_message(XER_SPAT, max_depth=n),  # type: ignore[arg-type]
        lambda: read_message(XER_SPAT, max_elements=n),  # type: ignore[arg-type]
        lambda: read_map(a, form=f),  # type: ignore[arg-type]
        lambda: read_spat(a, form=f, edition=e),  # type: ignore[arg-type]
        lambda: read_map_csv(a, edition=e),  # type: ignore[arg-type]
    ]
    for call in calls:
        _check(call)
    with pytest.raises(InvalidInputError):
        read_message(XER_SPAT, edition=e)  # type: ignore[arg-type]


@given(path=_ARGUMENT, limit=_ARGUMENT)
@_FUZZ
def test_wrong_argument_types_for_the_file_helpers_are_invalid_input_errors(
    path: int, limit: int
) -> None:
    p, n = ARGUMENTS[path], ARGUMENTS[limit]
    if isinstance(p, str | os.PathLike):
        return  # a file name: opening it is the helper's job (OSError if absent)
    for helper in (read_message_file, read_map_csv_file):
        with pytest.raises(InvalidInputError):
            helper(p)  # type: ignore[arg-type]
        with pytest.raises(InvalidInputError):
            helper(p, max_bytes=n)  # type: ignore[arg-type]


def test_file_helpers_read_hostile_files_with_only_glosa_errors(tmp_path: Path) -> None:
    for name, text in TEXTS.items():
        for damaged in (text[: len(text) // 2], text.replace("<", "\x00", 3), "\ufeff" + text):
            path = tmp_path / f"{name}.txt"
            path.write_bytes(damaged.encode("utf-8", "surrogatepass"))
            _check(functools.partial(read_message_file, path))
            _check(functools.partial(read_map_csv_file, path))


# ---------------------------------------------------------------- at the limits


@pytest.mark.parametrize(
    "name", sorted(worst_case_documents(DEFAULT_MAX_INPUT_BYTES, DEFAULT_MAX_ELEMENTS))
)
def test_worst_case_documents_at_the_limits_stay_within_bounds(name: str) -> None:
    """Each document at the size and element bounds (4 MiB, 100 000) is read or refused
    within the time and memory bounds; the refused ones say why at (document). Time is
    measured untraced and memory in a second, traced read (tracing slows these large
    reads several times over)."""
    doc = worst_case_documents(DEFAULT_MAX_INPUT_BYTES, DEFAULT_MAX_ELEMENTS)[name]
    start = time.process_time()
    with pytest.raises(DecodeError) as info:  # none of them is a MAP or a SPaT
        read_message(doc)
    assert time.process_time() - start < TIME_BOUND_S
    tracemalloc.start()
    try:
        with suppress(DecodeError):
            read_message(doc)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < PEAK_BOUND_BYTES
    if name in {"xml-1M-empty-elements", "xml-attribute-flood", "json-2M-values", "json-deep-4MiB"}:
        assert info.value.path == "(document)"


def test_the_hostile_pool_really_is_hostile() -> None:
    """The pool holds the values the issue names (guards the fuzz tests from a pool that
    was silently emptied)."""
    assert 10**5000 in HOSTILE
    assert any(isinstance(v, list) and v and isinstance(v[0], list) for v in HOSTILE)
    assert "\ud800" in HOSTILE
    assert copy.copy(HOSTILE) == HOSTILE
