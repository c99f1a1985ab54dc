"""Regression tests for the reader items of issue 13 (and issue 17 item 8), each named
after the behaviour it pins down. The hostile-input fuzz suite is
``tests/test_readers_fuzz_hostile.py``."""

from __future__ import annotations

import copy
import functools
import json
import os
import pathlib
import subprocess
import sys
from typing import Any, Final

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import glosa_core
from glosa_core.errors import DecodeError, InvalidInputError
from glosa_core.files import read_map_csv_file, read_message_file
from glosa_core.readers import (
    DEFAULT_MAX_ELEMENTS,
    DEFAULT_MAX_XML_DEPTH,
    MessageForm,
    read_map,
    read_map_csv,
    read_message,
    read_spat,
)
from glosa_core.readers._json import json_shape_refusal
from tests._readers_docs import (
    JER_MAP,
    JER_SPAT,
    ODE_MAP,
    ODE_SPAT,
    XER_MAP,
    XER_SPAT,
    asn1tools_map,
    csv_text,
)

_SRC: Final = str(pathlib.Path(glosa_core.__file__).resolve().parents[1])

# ---------------------------------------------------------------- item 3: XML encodings

UNUSABLE_ENCODINGS: Final = (
    *("utf-7", "x-foo", "utf-32", "big5", "shift_jis", "base64", "rot13", "hex", "zlib"),
    *("uu", "idna", "undefined", "punycode", "utf-16", "utf-16-le", "cp1252", "mbcs"),
    *("bz2", "quopri", "unicode_escape", "raw_unicode_escape", "utf-8-sig", "", " utf-8"),
)


@pytest.mark.parametrize("encoding", UNUSABLE_ENCODINGS)
def test_xml_bytes_declaring_an_unusable_encoding_is_a_decode_error_at_the_document(
    encoding: str,
) -> None:
    data = f'<?xml version="1.0" encoding="{encoding}"?><MapData/>'.encode("ascii")
    with pytest.raises(DecodeError) as info:
        read_message(data)
    assert info.value.path == "(document)"
    assert info.value.value == encoding


@pytest.mark.parametrize(
    ("encoding", "codec"),
    [("UTF-8", "utf-8"), ("utf8", "utf-8"), ("US-ASCII", "ascii"), ("ISO-8859-1", "latin-1")],
)
def test_xml_bytes_in_an_allowed_encoding_read_in_that_encoding(encoding: str, codec: str) -> None:
    name = "Caf\u00e9" if codec != "ascii" else "Cafe"
    xml = f"<?xml version='1.0' encoding='{encoding}'?>" + XER_SPAT.replace(
        "<SPAT>", f"<SPAT><name>{name}</name>"
    )
    assert read_spat(xml.encode(codec)).name == name


def test_latin1_bytes_declared_as_ascii_are_refused() -> None:
    xml = '<?xml version="1.0" encoding="US-ASCII"?><SPAT><name>Caf\u00e9</name></SPAT>'
    with pytest.raises(DecodeError) as info:
        read_message(xml.encode("latin-1"))
    assert info.value.path == "(document)"


@pytest.mark.parametrize("bom", [b"\xff\xfe", b"\xfe\xff", b"\x00\x00\xfe\xff"])
def test_xml_bytes_with_a_utf16_or_utf32_bom_are_refused(bom: bytes) -> None:
    with pytest.raises(DecodeError) as info:
        read_message(bom + XER_SPAT.encode("utf-16-le"), form=MessageForm.ASN1C_XER)
    assert info.value.path == "(document)"


def test_utf8_bom_with_a_declaration_of_another_encoding_is_refused() -> None:
    data = b'\xef\xbb\xbf<?xml version="1.0" encoding="ISO-8859-1"?>' + XER_SPAT.encode()
    with pytest.raises(DecodeError) as info:
        read_message(data)
    assert info.value.path == "(document)"
    assert read_spat(b"\xef\xbb\xbf" + XER_SPAT.encode()).intersections[0].id.id == 7


def test_str_xml_is_read_as_text_whatever_its_declaration_says() -> None:
    xml = '<?xml version="1.0" encoding="utf-16"?>' + XER_SPAT
    assert read_spat(xml).intersections[0].id.id == 7


# ---------------------------------------------------------------- item 6: lone surrogates


@pytest.mark.parametrize(
    "text",
    ["<SPAT><name>\ud800</name></SPAT>", '{"messageId": 19, "value": "\udfff"}'],
    ids=["xml", "json"],
)
def test_lone_surrogate_in_str_text_is_a_decode_error(text: str) -> None:
    with pytest.raises(DecodeError) as info:
        read_message(text)
    assert info.value.path == "(document)"
    assert "surrogate" in info.value.expected


def test_json_escape_of_a_lone_surrogate_in_a_name_is_refused_at_the_name() -> None:
    spat = copy.deepcopy(JER_SPAT)
    text = json.dumps(spat).replace('"through"', '"\\ud800"')
    with pytest.raises(DecodeError) as info:
        read_message(text)
    assert info.value.path == "intersections[0].states[0].movementName"


# ---------------------------------------------------------------- item 4: nesting, reprs


@functools.cache
def _deep_list(depth: int) -> list[object]:
    """A list nested ``depth`` deep (built once: readers never mutate their input)."""
    node: list[object] = []
    for _ in range(depth):
        node = [node]
    return node


@functools.cache
def _deep_dict(depth: int) -> dict[str, object]:
    node: dict[str, object] = {}
    for _ in range(depth):
        node = {"a": node}
    return node


def test_error_messages_of_deep_and_huge_values_are_bounded() -> None:
    for value in (_deep_list(100_000), _deep_dict(100_000), 10**5000, -(10**100), "x" * 10**6):
        for error in (DecodeError("p", "v", value), InvalidInputError("p", "v", value)):
            assert len(str(error)) < 200
            assert len(repr(error)) < 250
    assert "5001 digits" in str(DecodeError("p", "v", 10**5000))


def test_error_message_of_a_value_whose_repr_raises_is_its_type() -> None:
    class Hostile:
        def __repr__(self) -> str:
            raise RuntimeError("no repr")

    assert str(DecodeError("p", "v", Hostile())) == "p: expected v, got <Hostile object>"


def test_error_messages_of_ordinary_values_are_their_repr() -> None:
    for value in (None, True, -1.0, 18, "SPAT (19)", b"\x80", [1, "x"], ("a", 2), {"k": 1}):
        assert str(DecodeError("p", "v", value)) == f"p: expected v, got {value!r}"


@pytest.mark.parametrize("where", ["value", "intersections", "delta"])
@pytest.mark.parametrize("kind", ["list", "dict"])
@pytest.mark.parametrize("form", ["jer", "asn1tools", "ode"])
def test_already_parsed_tree_nested_100000_deep_is_a_decode_error(
    where: str, kind: str, form: str
) -> None:
    deep: object = _deep_list(100_000) if kind == "list" else _deep_dict(100_000)
    tree: Any  # a JSON-like tree navigated by hand
    if form == "ode":
        tree = copy.deepcopy(ODE_MAP)
        data = tree["payload"]["data"]
        geometry = data["intersections"]["intersectionGeometry"][0]
    else:
        tree = copy.deepcopy(JER_MAP) if form == "jer" else asn1tools_map()
        data = tree["value"]
        if isinstance(data, tuple):
            data = data[1]
        geometry = data["intersections"][0]
    if where == "value":
        tree["payload" if form == "ode" else "value"] = deep
    elif where == "intersections":
        data["intersections"] = deep
    else:
        lanes = geometry["laneSet"]
        lane = lanes["GenericLane"][0] if form == "ode" else lanes[0]
        nodes = lane["nodeList"]["nodes"] if form != "asn1tools" else lane["nodeList"][1]
        first = nodes["NodeXY"][0] if form == "ode" else nodes[0]
        first["delta"] = deep
    with pytest.raises(DecodeError) as info:
        read_message(tree)
    assert len(str(info.value)) < 300


def test_huge_integer_in_a_parsed_tree_is_a_decode_error() -> None:
    with pytest.raises(DecodeError) as info:
        read_message({"messageId": 10**5000})
    assert info.value.path == "messageId"
    tree = copy.deepcopy(ODE_MAP)
    point = tree["payload"]["data"]["intersections"]["intersectionGeometry"][0]["refPoint"]  # type: ignore[index]
    point["latitude"] = 10**5000
    with pytest.raises(DecodeError) as info:
        read_message(tree)
    assert info.value.path == "intersections[0].refPoint.lat"


@pytest.mark.parametrize("opener", ["[", '{"a":'])
def test_json_nested_deeper_than_max_depth_is_refused_before_parsing(opener: str) -> None:
    closer = "]" if opener == "[" else "}"
    text = '{"messageId": ' + opener * 100 + "1" + closer * 100 + "}"
    with pytest.raises(DecodeError) as info:
        read_message(text)
    assert info.value.path == "(document)"
    assert info.value.value == 101
    with pytest.raises(DecodeError) as info:
        read_message(text, max_depth=101)
    assert info.value.path == "messageId"  # parsed: refused by the reader, not the scan


def test_json_at_exactly_max_depth_reads_and_one_less_is_refused() -> None:
    text = json.dumps(JER_SPAT)
    depth = _depth(JER_SPAT)
    assert depth == 10  # {value{intersections[{states[{state-time-speed[{speeds[{
    assert read_message(text, max_depth=depth).message == read_spat(JER_SPAT)
    with pytest.raises(DecodeError) as info:
        read_message(text, max_depth=depth - 1)
    assert info.value.value == depth


def test_json_depth_scan_ignores_brackets_and_escaped_quotes_in_strings() -> None:
    text = json.dumps({"a": ['[[[{"', "\\", '\\"[[[', "]]]"], "b": "\\\\[["})
    assert json_shape_refusal(text, 2, 100) is None
    refusal = json_shape_refusal(text, 1, 100)
    assert refusal is not None
    assert refusal.value == 2


_JSON_VALUES: Final = st.recursive(
    st.none() | st.booleans() | st.integers() | st.text(alphabet='[]{}"\\,ab\u00e9', max_size=6),
    lambda inner: (
        st.lists(inner, max_size=4)
        | st.dictionaries(st.text(alphabet='[]{}"\\,', max_size=3), inner, max_size=4)
    ),
    max_leaves=30,
)


def _depth(value: object) -> int:
    if isinstance(value, list):
        return 1 + max((_depth(v) for v in value), default=0)
    if isinstance(value, dict):
        return 1 + max((_depth(v) for v in value.values()), default=0)
    return 0


def _values(value: object) -> int:
    if isinstance(value, list):
        return 1 + sum(_values(v) for v in value) + (not value)
    if isinstance(value, dict):
        return 1 + sum(_values(v) for v in value.values()) + (not value)
    return 1


@given(value=_JSON_VALUES, indent=st.sampled_from([None, 1]))
@settings(max_examples=150, deadline=None)
def test_json_scan_counts_depth_and_values_as_the_parsed_tree_has_them(
    value: object, indent: int | None
) -> None:
    """Property: the pre-parse scan of any JSON text finds the parsed tree's exact depth
    and value count (one extra per empty container), whatever the strings contain."""
    text = json.dumps(value, indent=indent, ensure_ascii=False)
    depth, count = _depth(value), _values(value)
    assert json_shape_refusal(text, depth, count) is None
    if depth > 0:
        too_deep = json_shape_refusal(text, depth - 1, 10**9)
        assert too_deep is not None
        assert too_deep.value == depth
    too_many = json_shape_refusal(text, 10**4, count - 1)
    assert too_many is not None
    assert too_many.value == count


def test_deep_json_cannot_overflow_the_c_stack_with_a_raised_recursion_limit() -> None:
    code = (
        "import sys\n"
        "sys.setrecursionlimit(10**6)\n"
        "from glosa_core.errors import DecodeError\n"
        "from glosa_core.readers import read_message\n"
        "for doc in ('[' * 200_000 + ']' * 200_000, '{\"a\":' * 80_000 + '1' + '}' * 80_000):\n"
        "    try:\n"
        "        read_message(doc)\n"
        "    except DecodeError as exc:\n"
        "        print(exc.path)\n"
    )
    env = {**os.environ, "PYTHONPATH": _SRC}
    done = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=60
    )
    assert done.returncode == 0, done.stderr[-500:]
    assert done.stdout.split() == ["(document)", "(document)"]


@pytest.mark.parametrize("form", ["xml", "json"])
def test_more_elements_than_max_elements_are_refused_before_parsing(form: str) -> None:
    if form == "xml":
        text = "<MapData>" + "<a/>" * DEFAULT_MAX_ELEMENTS + "</MapData>"
    else:
        text = '{"a": [' + ",".join(["0"] * DEFAULT_MAX_ELEMENTS) + "]}"
    with pytest.raises(DecodeError) as info:
        read_message(text)
    assert info.value.path == "(document)"
    assert isinstance(info.value.value, int)
    assert info.value.value > DEFAULT_MAX_ELEMENTS
    with pytest.raises(DecodeError) as info:
        read_message(text, max_elements=2 * DEFAULT_MAX_ELEMENTS)
    assert info.value.path != "(document)"  # parsed, then refused as a message


def test_xml_attribute_flood_is_refused_before_expat_builds_it() -> None:
    text = "<MapData " + " ".join(f'a{i}=""' for i in range(DEFAULT_MAX_ELEMENTS)) + "/>"
    with pytest.raises(DecodeError) as info:
        read_message(text)
    assert info.value.path == "(document)"


def test_xml_depth_limit_still_applies_with_few_elements() -> None:
    text = "<a>" * (DEFAULT_MAX_XML_DEPTH + 1) + "</a>" * (DEFAULT_MAX_XML_DEPTH + 1)
    with pytest.raises(DecodeError, match=f"nested at most {DEFAULT_MAX_XML_DEPTH}"):
        read_message(text)


# ---------------------------------------------------------------- item 5: integer text

DIGITS_5000: Final = "1" * 5000


@pytest.mark.parametrize(
    ("xml", "path"),
    [
        (f"<MessageFrame><messageId>{DIGITS_5000}</messageId></MessageFrame>", "messageId"),
        (XER_MAP.replace("<laneID>1</laneID>", f"<laneID>{DIGITS_5000}</laneID>"), "laneID"),
        (
            "<OdeAsn1Data><metadata><schemaVersion>"
            + DIGITS_5000
            + "</schemaVersion></metadata><payload/></OdeAsn1Data>",
            "metadata.schemaVersion",
        ),
    ],
    ids=["messageId", "laneID", "schemaVersion"],
)
def test_xer_integer_text_of_5000_digits_is_a_decode_error(xml: str, path: str) -> None:
    with pytest.raises(DecodeError) as info:
        read_message(xml)
    assert info.value.path.endswith(path)


def test_xer_integer_text_of_21_digits_is_refused_and_of_20_range_checked() -> None:
    frame = "<MessageFrame><messageId>{}</messageId></MessageFrame>"
    for digits in ("1" * 21, "1" * 20, "\u0661\u0668"):  # the last: Arabic-Indic "18"
        with pytest.raises(DecodeError) as info:
            read_message(frame.format(digits))
        assert info.value.path == "messageId"
    assert read_map(XER_MAP.replace("<messageId>18", "<messageId>+0018")).msg_issue_revision == 1


# ---------------------------------------------------------------- item 9: JSON duplicates


@pytest.mark.parametrize(
    ("doc", "key", "path"),
    [
        (JER_MAP, '"lat": 395952649', "value.intersections[0].refPoint.lat"),
        (ODE_MAP, '"latitude": 39.5952649', None),
        (JER_SPAT, '"messageId": 19', "messageId"),
        (ODE_SPAT, '"signalGroup": 2', None),
    ],
    ids=["jer-lat", "ode-latitude", "jer-messageId", "ode-signalGroup"],
)
def test_json_duplicate_key_is_refused_with_its_path(
    doc: dict[str, object], key: str, path: str | None
) -> None:
    text = json.dumps(doc)
    assert text.count(key) == 1
    name = key.split(":")[0].strip('"')
    duplicated = text.replace(key, f"{key.split(':')[0]}: 900000001, {key}")
    with pytest.raises(DecodeError) as info:
        read_message(duplicated)
    if path is None:  # ODE: the JSON path of the document, through its wrappers
        assert info.value.path.startswith("payload.data.")
        assert info.value.path.endswith("." + name)
    else:
        assert info.value.path == path
    assert info.value.value == name
    assert read_message(text).message == read_message(doc).message


def test_duplicate_key_in_the_multi_map_csv_names_the_line() -> None:
    lines = csv_text().splitlines()
    lines[1] = lines[1].replace('"revision":0', '"revision":0,"revision":1')
    with pytest.raises(DecodeError) as info:
        read_map_csv("\n".join(lines))
    assert info.value.path.startswith("line[2].payload.data.")
    assert info.value.path.endswith(".revision")


# ---------------------------------------------------------------- item 10: XER item names


def _lane_body(xml: str, n: int) -> str:
    return xml.split("<GenericLane>")[n].split("</GenericLane>")[0]


@pytest.mark.parametrize(
    ("lanes", "index", "tag"),
    [
        ("<Bogus>{0}</Bogus><Bogus>{1}</Bogus>", 0, "Bogus"),
        ("<GenericLane>{0}</GenericLane><Bogus>{1}</Bogus>", 1, "Bogus"),
        ("<Bogus>{0}</Bogus>", 0, "Bogus"),
        ("<Bogus/><Bogus/>", 0, "Bogus"),
    ],
    ids=["two-bogus", "one-of-two", "single", "empty"],
)
def test_xer_sequence_of_item_with_another_element_name_is_refused(
    lanes: str, index: int, tag: str
) -> None:
    body = lanes.format(_lane_body(XER_MAP, 1), _lane_body(XER_MAP, 2))
    start, end = XER_MAP.index("<laneSet>"), XER_MAP.index("</laneSet>")
    xml = XER_MAP[: start + len("<laneSet>")] + body + XER_MAP[end:]
    with pytest.raises(DecodeError) as info:
        read_message(xml)
    assert info.value.path == f"intersections[0].laneSet[{index}]"
    assert info.value.expected == "a GenericLane element"
    assert info.value.value == tag


def test_xer_repeated_field_of_a_sequence_names_the_repeated_elements() -> None:
    xml = XER_MAP.replace("<lat>395952649</lat>", "<lat>1</lat><lat>395952649</lat>")
    with pytest.raises(DecodeError) as info:
        read_message(xml)
    assert info.value.path == "intersections[0].refPoint"
    assert info.value.value == ("lat", "lat", "long")


# ---------------------------------------------------------------- item 11: form detection


@pytest.mark.parametrize(
    "prefix",
    ["\ufeff\n", "\ufeff \t\r\n", " " * 65, "\n" * 1000, "\ufeff" + " " * 200],
    ids=["bom-newline", "bom-blanks", "65-blanks", "1000-newlines", "bom-200-blanks"],
)
def test_text_whose_first_non_blank_after_a_bom_is_lt_is_read_as_xer(prefix: str) -> None:
    for data in (prefix + XER_SPAT, (prefix + XER_SPAT).encode("utf-8")):
        decoded = read_message(data)
        assert decoded.form is MessageForm.ASN1C_XER


def test_text_with_blanks_before_a_brace_is_read_as_json() -> None:
    text = "\ufeff" + " \n" * 100 + json.dumps(JER_SPAT)
    for data in (text, text.encode("utf-8")):
        assert read_message(data).form is MessageForm.PYCRATE_JER


def test_readers_doc_states_the_detection_rule_the_code_follows() -> None:
    doc = pathlib.Path(_SRC).parent / "docs" / "readers.md"
    if not doc.is_file():
        pytest.skip("docs/readers.md is not beside this source tree")
    rule = " ".join(doc.read_text(encoding="utf-8").split())
    assert "first character after an optional UTF-8 byte-order mark and any blanks" in rule
    assert "blanks (space, tab, CR, LF" in rule


# ---------------------------------------------------------------- item 12: argument types


@pytest.mark.parametrize("bad", [b"MAP,0,{}", None, 3, ["MAP,0,{}"]])
def test_read_map_csv_of_a_non_str_names_the_argument(bad: object) -> None:
    with pytest.raises(InvalidInputError) as info:
        read_map_csv(bad)  # type: ignore[arg-type]
    assert info.value.parameter == "text"
    with pytest.raises(InvalidInputError) as info:
        read_map_csv("", edition="2016")  # type: ignore[arg-type]
    assert info.value.parameter == "edition"


@pytest.mark.parametrize("bad", [0, 3, b"/etc/passwd", None, 1.5, True])
def test_file_helpers_refuse_a_path_of_the_wrong_type_without_opening_it(bad: object) -> None:
    for helper in (read_message_file, read_map_csv_file):
        with pytest.raises(InvalidInputError) as info:
            helper(bad)  # type: ignore[arg-type]
        assert info.value.parameter == "path"


@pytest.mark.parametrize(
    ("kwargs", "parameter"),
    [
        ({"form": "ode-json"}, "form"),
        ({"edition": 2016}, "edition"),
        ({"max_bytes": 0}, "max_bytes"),
        ({"max_depth": 1.5}, "max_depth"),
        ({"max_elements": -1}, "max_elements"),
    ],
)
def test_read_message_arguments_of_the_wrong_type_name_the_argument(
    kwargs: dict[str, object], parameter: str
) -> None:
    with pytest.raises(InvalidInputError) as info:
        read_message(XER_SPAT, **kwargs)  # type: ignore[arg-type]
    assert info.value.parameter == parameter


@pytest.mark.parametrize("bad", [None, 3, bytearray(b"{}"), ["<SPAT/>"], memoryview(b"{}")])
def test_read_message_data_of_the_wrong_type_names_the_argument(bad: object) -> None:
    for reader in (read_message, read_map, read_spat):
        with pytest.raises(InvalidInputError) as info:
            reader(bad)  # type: ignore[arg-type]
        assert info.value.parameter == "data"


# ---------------------------------------------------------------- issue 17 item 8


def test_ode_spat_status_as_one_name_string_is_refused_as_lossy() -> None:
    tree = copy.deepcopy(ODE_SPAT)
    state = tree["payload"]["data"]["intersectionStateList"]["intersectionStatelist"][0]  # type: ignore[index]
    state["status"] = "manualControlIsEnabled"
    with pytest.raises(DecodeError) as info:
        read_message(tree)
    assert info.value.path == "intersections[0].status"
    assert "loses bits" in info.value.expected
    assert info.value.value == "manualControlIsEnabled"
