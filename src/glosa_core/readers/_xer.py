"""asn1c XER (XML) parsed safely with the standard library's expat (private).

XML received over the air is untrusted. The parser:

* refuses any DOCTYPE (so no internal or external DTD, no entity declarations, no
  billion-laughs expansion), any entity or notation declaration and any external entity
  reference, and never reads parameter entities;
* refuses input longer than ``max_bytes`` or with more than ``max_elements`` elements
  and attributes before parsing (counted as ``<`` and ``=`` characters, an upper bound:
  every start tag begins with ``<``, every attribute has a ``=``, and no entity can add
  markup), and elements nested deeper than ``max_depth`` while parsing;
* reads ``bytes`` only in an allowed, ASCII-compatible encoding (UTF-8, US-ASCII or
  ISO-8859-1, all built into expat), chosen from the byte-order mark or the XML
  declaration and then imposed on expat, so no Python codec is ever looked up by a name
  the sender wrote (``utf-7``, ``rot13``, ``zlib`` ... are refused, not decoded); ``str``
  is already decoded, so its declaration is ignored, and a lone surrogate is refused;
* adds no run-time dependency (``xml.parsers.expat`` is part of CPython).

The tree it returns is the normalised tree of ``_build``: an element with child elements
becomes a mapping (distinct child names) or a :class:`~glosa_core.readers._build.XerList`
(a repeated child name: SEQUENCE OF), which keeps the children's element names; a leaf
becomes :class:`~glosa_core.readers._build.XerText`.
"""

from __future__ import annotations

import re
from typing import Final, final
from xml.parsers import expat

from glosa_core.errors import DecodeError
from glosa_core.readers._build import XerList, XerText

__all__ = [
    "DEFAULT_MAX_ELEMENTS",
    "DEFAULT_MAX_XML_BYTES",
    "DEFAULT_MAX_XML_DEPTH",
    "XML_ENCODINGS",
    "parse_xer",
]

DEFAULT_MAX_XML_BYTES: Final = 4 * 1024 * 1024
"""Largest XML document read, in bytes (characters for ``str``): 4 MiB, about 60 times the
28-lane 12110 MAP sample (69 kB with its ODE envelope)."""

DEFAULT_MAX_XML_DEPTH: Final = 64
"""Deepest element nesting read: the deepest J2735 MAP or SPaT path in XER, inside the ODE
envelope, is about 16 elements."""

DEFAULT_MAX_ELEMENTS: Final = 100_000
"""Most XML elements and attributes, or JSON values, read from one document. The 28-lane
12110 MAP sample counts 2232 in XER and 3844 in ODE JSON schema 6 (the most verbose form),
so this is 26 times the larger. It bounds the time and memory of parsing where the size
bound alone does not (4 MiB of ``<a/>`` is a million elements)."""

XML_ENCODINGS: Final = {
    "UTF-8": "UTF-8",
    "UTF8": "UTF-8",
    "US-ASCII": "US-ASCII",
    "ASCII": "US-ASCII",
    "ISO-8859-1": "ISO-8859-1",
    "ISO_8859-1": "ISO-8859-1",
    "ISO8859-1": "ISO-8859-1",
    "LATIN1": "ISO-8859-1",
    "LATIN-1": "ISO-8859-1",
    "L1": "ISO-8859-1",
}
"""Declared XML encoding (upper case) -> the expat encoding it is read in. Anything else
is refused: these are the encodings expat decodes itself, and all are ASCII-compatible."""

_UTF8_BOM: Final = b"\xef\xbb\xbf"
_OTHER_BOMS: Final = (b"\x00\x00\xfe\xff", b"\xff\xfe", b"\xfe\xff")  # UTF-32/16
# The XML declaration (it must open the document) and its encoding pseudo-attribute.
_DECLARATION: Final = re.compile(rb"<\?xml[ \t\r\n][^>]{0,200}?\?>")
_ENCODING: Final = re.compile(rb"[ \t\r\n]encoding[ \t\r\n]*=[ \t\r\n]*(?:\"([^\"]*)\"|'([^']*)')")
_SURROGATE: Final = re.compile("[\ud800-\udfff]")


@final
class _RefusedError(Exception):
    """Raised inside an expat handler to stop the parse."""

    def __init__(self, path: str, expected: str, value: object) -> None:
        super().__init__(path)
        self.path = path
        self.expected = expected
        self.value = value


def _refuse_doctype(name: str, *_args: object) -> None:
    raise _RefusedError("(document)", "XML without a DOCTYPE (DTDs are refused)", name)


def _refuse_entity(name: str, *_args: object) -> None:
    raise _RefusedError("(document)", "XML without entity declarations", name)


def _refuse_external(
    context: str | None, base: str | None, system_id: str | None, *_a: object
) -> int:
    raise _RefusedError("(document)", "XML without external entities", system_id)


def _refuse_notation(name: str, *_args: object) -> None:
    raise _RefusedError("(document)", "XML without notation declarations", name)


@final
class _TreeBuilder:
    """expat handlers that build the normalised tree with a bounded depth."""

    __slots__ = ("max_depth", "root", "stack")

    def __init__(self, max_depth: int) -> None:
        self.max_depth = max_depth
        # Each open element: [tag, children as (tag, value) pairs, text parts].
        self.stack: list[tuple[str, list[tuple[str, object]], list[str]]] = []
        self.root: tuple[str, object] | None = None

    def start(self, tag: str, _attributes: object) -> None:
        if len(self.stack) >= self.max_depth:
            raise _RefusedError(
                "/".join(t for t, _, _ in self.stack) + "/" + tag,
                f"elements nested at most {self.max_depth} deep",
                len(self.stack) + 1,
            )
        self.stack.append((tag, [], []))

    def end(self, _tag: str) -> None:
        tag, children, text = self.stack.pop()
        value: object
        if children:
            tags = [t for t, _ in children]
            distinct = len(set(tags)) == len(tags)
            # Distinct names: a SEQUENCE; a repeated name: the items of a SEQUENCE OF.
            values = [v for _, v in children]
            value = dict(children) if distinct else XerList(values, tuple(tags))
        else:
            value = XerText("".join(text).strip())
        if self.stack:
            self.stack[-1][1].append((tag, value))
        else:
            self.root = (tag, value)

    def text(self, data: str) -> None:
        if self.stack:
            self.stack[-1][2].append(data)


def _encoding(data: bytes) -> str:
    """The expat encoding of XML bytes: UTF-8 unless the declaration names another
    allowed one; DecodeError for any other BOM or declared name."""
    if data.startswith(_OTHER_BOMS):
        raise DecodeError("(document)", "XML in UTF-8 (a UTF-16 or UTF-32 BOM found)", data[:4])
    bom = data.startswith(_UTF8_BOM)
    declaration = _DECLARATION.match(data, 3 if bom else 0)
    if declaration is None:
        return "UTF-8"  # the XML default; a misplaced declaration is an expat error
    found = _ENCODING.search(declaration.group())
    if found is None:
        return "UTF-8"
    raw = found.group(1) if found.group(1) is not None else found.group(2)
    name = raw.decode("ascii", "replace").upper()
    encoding = XML_ENCODINGS.get(name)
    if encoding is None or (bom and encoding != "UTF-8"):
        expected = "UTF-8 (a UTF-8 BOM)" if bom else "UTF-8, US-ASCII or ISO-8859-1"
        raise DecodeError("(document)", f"an XML encoding of {expected}", raw.decode("latin-1"))
    return encoding


def parse_xer(
    data: str | bytes,
    *,
    max_bytes: int = DEFAULT_MAX_XML_BYTES,
    max_depth: int = DEFAULT_MAX_XML_DEPTH,
    max_elements: int = DEFAULT_MAX_ELEMENTS,
) -> tuple[str, object]:
    """Parse an XML document into ``(root tag, normalised tree)``; DecodeError if refused."""
    if len(data) > max_bytes:
        raise DecodeError("(document)", f"at most {max_bytes} bytes of XML", len(data))
    if isinstance(data, str):
        markup = data.count("<") + data.count("=")
    else:
        markup = data.count(b"<") + data.count(b"=")
    if markup > max_elements:
        expected = f"at most {max_elements} XML elements and attributes ('<' and '=')"
        raise DecodeError("(document)", expected, markup)
    if isinstance(data, str):
        lone = None if data.isascii() else _SURROGATE.search(data)
        if lone is not None:
            raise DecodeError("(document)", "text without lone surrogates", lone.group())
        # Already decoded: expat reads it as the UTF-8 it is passed in, whatever the
        # declaration says.
        raw, encoding = data.encode("utf-8"), "UTF-8"
    else:
        raw, encoding = data, _encoding(data)
    builder = _TreeBuilder(max_depth)
    parser = expat.ParserCreate(encoding=encoding)
    parser.SetParamEntityParsing(expat.XML_PARAM_ENTITY_PARSING_NEVER)
    parser.StartDoctypeDeclHandler = _refuse_doctype
    parser.EntityDeclHandler = _refuse_entity
    parser.UnparsedEntityDeclHandler = _refuse_entity
    parser.NotationDeclHandler = _refuse_notation
    parser.ExternalEntityRefHandler = _refuse_external
    parser.StartElementHandler = builder.start
    parser.EndElementHandler = builder.end
    parser.CharacterDataHandler = builder.text
    parser.buffer_text = True
    try:
        parser.Parse(raw, True)
    except _RefusedError as exc:
        raise DecodeError(exc.path, exc.expected, exc.value) from None
    except expat.ExpatError as exc:
        raise DecodeError("(document)", "well-formed XML", str(exc)) from None
    if builder.root is None:  # pragma: no cover - expat refuses a document without a root
        raise DecodeError("(document)", "an XML root element", None)
    return builder.root
