"""Untrusted XML is refused before it can expand, fetch or exhaust anything."""

from __future__ import annotations

import pytest

from glosa_core.errors import DecodeError
from glosa_core.readers import MessageForm, read_message, read_spat
from tests._readers_util import XER_SPAT_12111, sample_text

BILLION_LAUGHS = """<?xml version="1.0"?>
<!DOCTYPE lolz [
 <!ENTITY lol "lol">
 <!ENTITY lol1 "&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;">
 <!ENTITY lol2 "&lol1;&lol1;&lol1;&lol1;&lol1;&lol1;&lol1;&lol1;&lol1;&lol1;">
 <!ENTITY lol3 "&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;">
]>
<MapData><msgIssueRevision>&lol3;</msgIssueRevision></MapData>"""

EXTERNAL_ENTITY = """<?xml version="1.0"?>
<!DOCTYPE MapData [<!ENTITY xxe SYSTEM "file:///etc/passwd">]>
<MapData><msgIssueRevision>&xxe;</msgIssueRevision></MapData>"""

EXTERNAL_DTD = """<?xml version="1.0"?>
<!DOCTYPE MapData SYSTEM "http://example.invalid/j2735.dtd">
<MapData><msgIssueRevision>0</msgIssueRevision></MapData>"""

PARAMETER_ENTITY = """<?xml version="1.0"?>
<!DOCTYPE MapData [<!ENTITY % p SYSTEM "http://example.invalid/x.dtd"> %p;]>
<MapData><msgIssueRevision>0</msgIssueRevision></MapData>"""

UNDECLARED_ENTITY = "<MapData><msgIssueRevision>&lol;</msgIssueRevision></MapData>"


@pytest.mark.parametrize(
    "xml",
    [BILLION_LAUGHS, EXTERNAL_ENTITY, EXTERNAL_DTD, PARAMETER_ENTITY, UNDECLARED_ENTITY],
    ids=["billion-laughs", "external-entity", "external-dtd", "parameter-entity", "undeclared"],
)
def test_entity_and_dtd_tricks_are_refused(xml: str) -> None:
    for data in (xml, xml.encode("utf-8")):
        with pytest.raises(DecodeError) as info:
            read_message(data)
        assert info.value.path == "(document)"


def test_over_deep_xml_is_refused_while_parsing() -> None:
    depth = 100
    xml = "<a>" * depth + "</a>" * depth
    with pytest.raises(DecodeError) as info:
        read_message(xml, max_depth=50)
    assert "nested at most 50" in str(info.value)


def test_sample_fits_the_default_limits_but_not_tight_ones() -> None:
    text = sample_text(XER_SPAT_12111)
    assert read_spat(text).intersections[0].id.id == 12111
    with pytest.raises(DecodeError):
        read_message(text, max_depth=8)
    with pytest.raises(DecodeError) as info:
        read_message(text, max_bytes=len(text) - 1)
    assert info.value.value == len(text)


def test_over_size_input_is_refused_before_parsing() -> None:
    huge = "<MapData>" + " " * 5_000_000 + "</MapData>"
    with pytest.raises(DecodeError) as info:
        read_message(huge)
    assert info.value.path == "(document)"
    with pytest.raises(DecodeError):
        read_message("{" + " " * 5_000_000 + "}")


def test_malformed_and_wrong_root_xml_are_decode_errors() -> None:
    with pytest.raises(DecodeError):
        read_message("<MapData><msgIssueRevision>0</MapData>")
    with pytest.raises(DecodeError) as info:
        read_message("<Foo><bar>1</bar></Foo>", form=MessageForm.ASN1C_XER)
    assert info.value.path == "Foo"


@pytest.mark.parametrize(
    "text",
    ["[" * 200_000 + "]" * 200_000, '{"a":' * 100_000 + "1" + "}" * 100_000, "null", "[1]"],
    ids=["deep-array", "deep-object", "null", "array"],
)
def test_deep_or_non_object_json_is_a_decode_error(text: str) -> None:
    with pytest.raises(DecodeError) as info:
        read_message(text)
    assert info.value.path == "(document)"


def test_invalid_utf8_is_a_decode_error() -> None:
    with pytest.raises(DecodeError) as info:
        read_message(b'{"messageId": "\xff"}')
    assert info.value.path == "(document)"
