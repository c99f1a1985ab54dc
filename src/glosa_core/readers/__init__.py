"""Readers of decoded J2735 MAP and SPaT messages, in the forms real tools produce.

One entry point, :func:`read_message`, takes the text (``str`` or ``bytes``) or the
already-parsed ``Mapping`` a tool hands over, detects its form (or takes the caller's
:class:`MessageForm`) and returns a :class:`DecodedMessage` holding the typed
:class:`~glosa_core.mapdata.MapData` or :class:`~glosa_core.spat.Spat`. :func:`read_map`
and :func:`read_spat` return the message itself and refuse the other type;
:func:`read_map_csv` reads the multi-MAP ``MAP,<ms offset>,<json>`` text.

Forms and detection (see ``docs/readers.md``):

* text whose first character after a UTF-8 BOM and blanks is ``<``: asn1c XER, parsed
  safely (no DTD, no entities, allowed encodings only, bounded size and depth), bare or
  inside the ODE ``OdeAsn1Data`` envelope;
* a mapping (or JSON text) with ``metadata`` and ``payload``: USDOT ODE JSON (schema 6 or
  8);
* a mapping containing a ``tuple`` or ``bytes`` value: asn1tools;
* any other mapping or JSON text: pycrate JER.

Every malformed message raises :class:`~glosa_core.errors.DecodeError` whose ``path``
names the J2735 field, from the message body (``intersections[0].laneSet[3]...``).
"""

from __future__ import annotations

import enum
import re
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Final, final

from glosa_core._check import check_finite, check_int
from glosa_core.bsm import BasicSafetyMessage
from glosa_core.edition import DEFAULT_EDITION, J2735Edition
from glosa_core.errors import DecodeError, InvalidInputError
from glosa_core.mapdata import MapData
from glosa_core.readers._asn1tools import read_asn1tools, uses_asn1tools_values
from glosa_core.readers._build import Dialect, Memo
from glosa_core.readers._envelope import (
    MESSAGE_ID_BSM,
    MESSAGE_ID_MAP,
    MESSAGE_ID_SPAT,
    read_body,
    read_frame,
    read_ode_metadata,
)
from glosa_core.readers._jer import read_frame_or_body
from glosa_core.readers._json import decode_text, parse_json
from glosa_core.readers._ode import read_ode
from glosa_core.readers._xer import (
    DEFAULT_MAX_ELEMENTS,
    DEFAULT_MAX_XML_BYTES,
    DEFAULT_MAX_XML_DEPTH,
    parse_xer,
)
from glosa_core.spat import MovementState, Spat

__all__ = [
    "DEFAULT_MAX_ELEMENTS",
    "DEFAULT_MAX_INPUT_BYTES",
    "DEFAULT_MAX_XML_DEPTH",
    "DecodedMessage",
    "MessageForm",
    "read_bsm",
    "read_map",
    "read_map_csv",
    "read_message",
    "read_spat",
]

DEFAULT_MAX_INPUT_BYTES: Final = DEFAULT_MAX_XML_BYTES
"""Largest text input read (XML or JSON): 4 MiB (characters for ``str``)."""


@enum.unique
class MessageForm(enum.Enum):
    """The form a decoded message came in.

    >>> MessageForm("ode-json")
    <MessageForm.ODE_JSON: 'ode-json'>
    """

    ASN1C_XER = "asn1c-xer"
    ODE_JSON = "ode-json"
    PYCRATE_JER = "pycrate-jer"
    ASN1TOOLS = "asn1tools"


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class DecodedMessage:
    """A message read from a decoded form.

    ``received_at_unix_s`` is the ODE envelope's ``odeReceivedAt`` (UNIX seconds, UTC),
    usable as the receive time; ``ode_schema_version`` its ``schemaVersion``; both ``None``
    for forms without the envelope. ``edition`` is the J2735 edition the message was read
    under (it bounds the TimeMarks).

    >>> ode = {"metadata": {"odeReceivedAt": "2024-12-10T17:34:40.359Z", "schemaVersion": 8},
    ...        "payload": {"dataType": "us.dot.its.jpo.ode.plugin.j2735.J2735SPAT", "data": {
    ...            "intersectionStateList": {"intersectionStatelist": [{
    ...                "id": {"id": 12111}, "revision": 0, "status": {"off": False},
    ...                "states": {"movementList": [{"signalGroup": 2, "state_time_speed": {
    ...                    "movementEventList": [{"eventState": "STOP_AND_REMAIN"}]}}]}}]}}}}
    >>> decoded = read_message(ode)
    >>> decoded.form, decoded.received_at_unix_s, decoded.ode_schema_version
    (<MessageForm.ODE_JSON: 'ode-json'>, 1733852080.359, 8)
    """

    message: MapData | Spat | BasicSafetyMessage
    form: MessageForm
    edition: J2735Edition
    received_at_unix_s: float | None = None
    ode_schema_version: int | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.message, MapData | Spat | BasicSafetyMessage):
            raise InvalidInputError(
                "message", "a MapData, Spat or BasicSafetyMessage", self.message
            )
        if not isinstance(self.form, MessageForm):
            raise InvalidInputError("form", "a MessageForm", self.form)
        if not isinstance(self.edition, J2735Edition):
            raise InvalidInputError("edition", "a J2735Edition", self.edition)
        if self.received_at_unix_s is not None:
            check_finite("received_at_unix_s", self.received_at_unix_s)
        if self.ode_schema_version is not None:
            check_int("ode_schema_version", self.ode_schema_version, 0, 1_000_000)


# Form detection: a UTF-8 BOM, then blanks (the whitespace of both JSON and XML), then
# "<" means XML. Matched in place, so no copy of the input is made.
_XML_START_BYTES: Final = re.compile(rb"(?:\xef\xbb\xbf)?[ \t\r\n]*<")
_XML_START_TEXT: Final = re.compile("\ufeff?[ \t\r\n]*<")


_CSV_TEXT: Final = "a str (decoded text; glosa_core.files.read_map_csv_file reads a file)"


def _parse_json(text: str) -> Mapping[str, object]:
    return parse_json(text, DEFAULT_MAX_XML_DEPTH, DEFAULT_MAX_ELEMENTS)


def _read_xer(
    data: str | bytes, edition: J2735Edition, max_bytes: int, max_depth: int, max_elements: int
) -> DecodedMessage:
    d = Dialect(xer=True, edition=edition)
    root, tree = parse_xer(
        data, max_bytes=max_bytes, max_depth=max_depth, max_elements=max_elements
    )
    received: float | None = None
    version: int | None = None
    if root == "OdeAsn1Data":
        if not isinstance(tree, Mapping):
            raise DecodeError("OdeAsn1Data", "metadata and payload elements", tree)
        received, version = read_ode_metadata(tree.get("metadata"), d)
        payload = tree.get("payload")
        data_node = payload.get("data") if isinstance(payload, Mapping) else None
        if not isinstance(data_node, Mapping) or "MessageFrame" not in data_node:
            raise DecodeError("payload.data", "a MessageFrame element", data_node)
        root, tree = "MessageFrame", data_node["MessageFrame"]
    if not isinstance(tree, Mapping):
        raise DecodeError(root, "a MessageFrame, MapData or SPAT element", tree)
    bodies = {"MapData": MESSAGE_ID_MAP, "SPAT": MESSAGE_ID_SPAT}
    bodies["BasicSafetyMessage"] = MESSAGE_ID_BSM
    if root == "MessageFrame":
        message = read_frame(tree, d)
    elif root in bodies:
        message = read_body(bodies[root], tree, d)
    else:
        raise DecodeError(root, "a MessageFrame, MapData, SPAT or OdeAsn1Data root", root)
    return DecodedMessage(
        message=message,
        form=MessageForm.ASN1C_XER,
        edition=edition,
        received_at_unix_s=received,
        ode_schema_version=version,
    )


def _read_tree(
    tree: Mapping[str, object],
    form: MessageForm | None,
    edition: J2735Edition,
    movements: Memo[MovementState] | None = None,
) -> DecodedMessage:
    # ``movements``: the memo of a reader of ODE JSON lines, used for that form only (a
    # memo holds the decodings of one dialect).
    if form is None:
        if "metadata" in tree and "payload" in tree:
            form = MessageForm.ODE_JSON
        elif uses_asn1tools_values(tree):
            form = MessageForm.ASN1TOOLS
        else:
            form = MessageForm.PYCRATE_JER
    if form is MessageForm.ODE_JSON:
        d = Dialect(ode=True, edition=edition, movements=movements)
        message, (received, version) = read_ode(tree, d)
        return DecodedMessage(
            message=message,
            form=form,
            edition=edition,
            received_at_unix_s=received,
            ode_schema_version=version,
        )
    if form is MessageForm.ASN1TOOLS:
        message = read_asn1tools(tree, Dialect(edition=edition))
    elif form is MessageForm.PYCRATE_JER:
        message = read_frame_or_body(tree, Dialect(edition=edition))
    else:
        raise InvalidInputError("form", "ASN1C_XER only for XML text", form)
    return DecodedMessage(message=message, form=form, edition=edition)


def read_message(
    data: str | bytes | Mapping[str, object],
    *,
    form: MessageForm | None = None,
    edition: J2735Edition = DEFAULT_EDITION,
    max_bytes: int = DEFAULT_MAX_INPUT_BYTES,
    max_depth: int = DEFAULT_MAX_XML_DEPTH,
    max_elements: int = DEFAULT_MAX_ELEMENTS,
) -> DecodedMessage:
    """Read a decoded MAP or SPaT message in any supported form.

    Parameters
    ----------
    data : str, bytes or Mapping
        XER or JSON text (UTF-8 for ``bytes``), or an already-parsed tree (a JSON object
        from ``json.load`` or the value asn1tools returns).
    form : MessageForm, optional
        The form; detected when ``None`` (see the module docstring).
    edition : J2735Edition
        The J2735 edition the sender follows; it bounds the TimeMarks read
        (0..36001 for 2016, 0..36111 for 2023). Default :data:`~glosa_core.DEFAULT_EDITION`.
    max_bytes : int
        Largest text input, bytes (characters for ``str``); larger input is refused.
    max_depth : int
        Deepest nesting of XML elements, or of JSON arrays and objects; deeper text is
        refused before (JSON) or while (XML) it is parsed.
    max_elements : int
        Most XML elements and attributes, or JSON values, in the text; more is refused
        before parsing. Neither bound applies to an already-parsed mapping.

    Returns
    -------
    DecodedMessage

    Raises
    ------
    DecodeError
        The message is malformed or refused; ``path`` names the field.
    InvalidInputError
        An argument is out of its domain (``form`` does not fit the input type).

    Examples
    --------
    >>> xer = (
    ...     "<MapData><msgIssueRevision>1</msgIssueRevision><intersections>"
    ...     "<IntersectionGeometry><id><id>7</id></id><revision>0</revision>"
    ...     "<refPoint><lat>395952649</lat><long>-1050914122</long></refPoint>"
    ...     "<laneSet><GenericLane><laneID>1</laneID><laneAttributes>"
    ...     "<directionalUse>10</directionalUse><sharedWith>0000000000</sharedWith>"
    ...     "<laneType><vehicle>00000000</vehicle></laneType></laneAttributes>"
    ...     "<nodeList><nodes>"
    ...     "<NodeXY><delta><node-XY1><x>10</x><y>0</y></node-XY1></delta></NodeXY>"
    ...     "<NodeXY><delta><node-XY1><x>500</x><y>0</y></node-XY1></delta></NodeXY>"
    ...     "</nodes></nodeList></GenericLane></laneSet>"
    ...     "</IntersectionGeometry></intersections></MapData>"
    ... )
    >>> decoded = read_message(xer)
    >>> decoded.form
    <MessageForm.ASN1C_XER: 'asn1c-xer'>
    >>> decoded.message.intersections[0].lanes[0].is_ingress
    True
    """
    if not isinstance(edition, J2735Edition):
        raise InvalidInputError("edition", "a J2735Edition", edition)
    if form is not None and not isinstance(form, MessageForm):
        raise InvalidInputError("form", "a MessageForm or None", form)
    check_int("max_bytes", max_bytes, 1, 1 << 40)
    check_int("max_depth", max_depth, 1, 10_000)
    check_int("max_elements", max_elements, 1, 100_000_000)
    if isinstance(data, Mapping):
        if form is MessageForm.ASN1C_XER:
            raise InvalidInputError("form", "XML text for ASN1C_XER", type(data).__name__)
        return _read_tree(data, form, edition)
    if not isinstance(data, str | bytes):
        raise InvalidInputError("data", "str, bytes or a Mapping", type(data).__name__)
    if form is MessageForm.ASN1TOOLS:
        raise InvalidInputError("form", "a Mapping for ASN1TOOLS (asn1tools values)", "text")
    if len(data) > max_bytes:
        raise DecodeError("(document)", f"at most {max_bytes} bytes", len(data))
    if isinstance(data, bytes):
        is_xml = _XML_START_BYTES.match(data) is not None
    else:
        is_xml = _XML_START_TEXT.match(data) is not None
    if form is MessageForm.ASN1C_XER or (form is None and is_xml):
        return _read_xer(data, edition, max_bytes, max_depth, max_elements)
    tree = parse_json(decode_text(data, max_bytes), max_depth, max_elements)
    return _read_tree(tree, form, edition)


def read_map(
    data: str | bytes | Mapping[str, object],
    *,
    form: MessageForm | None = None,
    edition: J2735Edition = DEFAULT_EDITION,
) -> MapData:
    """Read a MAP (see :func:`read_message`); DecodeError if the message is a SPaT.

    >>> spat = {"messageId": 19, "value": {"intersections": [{
    ...     "id": {"id": 12111}, "revision": 0, "status": "0000",
    ...     "states": [{"signalGroup": 2, "state-time-speed": [
    ...         {"eventState": "stop-And-Remain", "timing": {"minEndTime": 22181}}]}]}]}}
    >>> read_spat(spat).intersections[0].states[0].current.state
    <MovementPhaseState.STOP_AND_REMAIN: 3>
    >>> read_map(spat)
    Traceback (most recent call last):
    ...
    glosa_core.errors.DecodeError: messageId: expected a MAP (18), got 'SPAT (19)'
    """
    message = read_message(data, form=form, edition=edition).message
    if not isinstance(message, MapData):
        raise DecodeError("messageId", "a MAP (18)", _message_name(message))
    return message


def read_spat(
    data: str | bytes | Mapping[str, object],
    *,
    form: MessageForm | None = None,
    edition: J2735Edition = DEFAULT_EDITION,
) -> Spat:
    """Read a SPaT (see :func:`read_message`); DecodeError if the message is a MAP.

    >>> read_spat("<MapData><msgIssueRevision>0</msgIssueRevision></MapData>")
    Traceback (most recent call last):
    ...
    glosa_core.errors.DecodeError: messageId: expected a SPAT (19), got 'MAP (18)'
    """
    message = read_message(data, form=form, edition=edition).message
    if not isinstance(message, Spat):
        raise DecodeError("messageId", "a SPAT (19)", _message_name(message))
    return message


def read_bsm(
    data: str | bytes | Mapping[str, object],
    *,
    form: MessageForm | None = None,
    edition: J2735Edition = DEFAULT_EDITION,
) -> BasicSafetyMessage:
    """Read a BasicSafetyMessage (see :func:`read_message`); DecodeError for a MAP or SPaT.

    >>> bsm = read_bsm({"messageId": 20, "value": {"coreData": {
    ...     "msgCnt": 37, "id": "31325433", "secMark": 25399, "lat": 405659938,
    ...     "long": -1050317754, "elev": 14409, "speed": 8191, "heading": 25060,
    ...     "angle": 127, "transmission": "unavailable",
    ...     "accuracy": {"semiMajor": 186, "semiMinor": 241, "orientation": 65535},
    ...     "accelSet": {"long": 27, "lat": 0, "vert": 0, "yaw": 0},
    ...     "size": {"width": 190, "length": 570}}}})
    >>> bsm.vehicle_id, bsm.core_data.speed_mps, bsm.core_data.heading_deg
    ('31325433', None, 313.25)
    """
    message = read_message(data, form=form, edition=edition).message
    if not isinstance(message, BasicSafetyMessage):
        raise DecodeError("messageId", "a BSM (20)", _message_name(message))
    return message


def _message_name(message: MapData | Spat | BasicSafetyMessage) -> str:
    if isinstance(message, MapData):
        return "MAP (18)"
    return "SPAT (19)" if isinstance(message, Spat) else "BSM (20)"


def read_map_csv(text: str, *, edition: J2735Edition = DEFAULT_EDITION) -> list[MapData]:
    """The MAPs of a multi-MAP text: one ``MAP,<ms offset>,<ODE JSON>`` a line.

    Blank lines are skipped; any other line that is not of that shape is refused. Errors
    carry ``line[n]`` (1-based) before the field path. Only each line's ``payload`` is
    read: the envelope ``metadata`` of such replay files holds template placeholders
    (``"@ISO_DATE_TIME@"``), and the line's ms offset is its time.

    >>> read_map_csv("")
    []
    """
    if not isinstance(text, str):
        raise InvalidInputError("text", _CSV_TEXT, type(text).__name__)
    if not isinstance(edition, J2735Edition):
        raise InvalidInputError("edition", "a J2735Edition", edition)
    maps: list[MapData] = []
    for number, line in enumerate(text.splitlines(), start=1):
        if not line.strip():
            continue
        parts = line.split(",", 2)
        if len(parts) != 3 or parts[0] != "MAP" or not parts[1].strip().isdigit():
            raise DecodeError(f"line[{number}]", "MAP,<ms offset>,<json>", line[:40])
        try:
            tree = _parse_json(parts[2])
            payload_only = {"metadata": None, "payload": tree.get("payload")}
            maps.append(read_map(payload_only, form=MessageForm.ODE_JSON, edition=edition))
        except DecodeError as exc:
            raise DecodeError(f"line[{number}].{exc.path}", exc.expected, exc.value) from exc
    return maps
