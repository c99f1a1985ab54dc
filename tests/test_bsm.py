"""The BSM model and readers: the two real samples, every form, sentinels, strictness and
the fix time rule."""

from __future__ import annotations

import copy
import dataclasses
import json
from typing import Final

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from glosa_core.bsm import (
    BSM_TIME_WINDOW_S,
    BasicSafetyMessage,
    BsmCoreData,
    TransmissionState,
    fix_from_bsm,
)
from glosa_core.errors import DecodeError, InvalidInputError
from glosa_core.readers import MessageForm, read_bsm, read_map, read_message, read_spat
from glosa_core.timemark import message_time_unix
from tests._readers_util import sample_text

XER_BSM: Final = "jpo-ode__BSM__uper-hex+asn1c-xer.xml"
ODE_V8_BSM: Final = "jpo-ode__BSM__ode-json-v8.json"

# Facts from SOURCES.md and the sample texts, not from the reader.
BSM_ID_HEX: Final = "31325433"
BSM_SEC_MARK_MS: Final = 25399
BSM_LAT_E7: Final = 405659938
BSM_LON_E7: Final = -1050317754
BSM_SPEED_002MPS: Final = 14
BSM_HEADING_00125DEG: Final = 25060
BSM_ODE_SPEED_MPS: Final = 0.28
BSM_ODE_HEADING_DEG: Final = 313.25
BSM_ELEVATION_DM: Final = 14409
BSM_RECEIVED_UNIX_S: Final = 1733851848.095  # 2024-12-10T17:30:48.095Z


def _jer_bsm(**core: object) -> dict[str, object]:
    """A pycrate JER MessageFrame of the sample's coreData, fields overridden by ``core``."""
    base: dict[str, object] = {
        "msgCnt": 37,
        "id": BSM_ID_HEX,
        "secMark": BSM_SEC_MARK_MS,
        "lat": BSM_LAT_E7,
        "long": BSM_LON_E7,
        "elev": BSM_ELEVATION_DM,
        "accuracy": {"semiMajor": 186, "semiMinor": 241, "orientation": 65535},
        "transmission": "unavailable",
        "speed": BSM_SPEED_002MPS,
        "heading": BSM_HEADING_00125DEG,
        "angle": 127,
        "accelSet": {"long": 27, "lat": 0, "vert": 0, "yaw": 0},
        "brakes": {},
        "size": {"width": 190, "length": 570},
    }
    base.update(core)
    return {"messageId": 20, "value": {"coreData": base}}


@pytest.mark.parametrize("name", [XER_BSM, ODE_V8_BSM])
def test_bsm_samples_read_with_the_facts_of_sources(name: str) -> None:
    decoded = read_message(sample_text(name))
    bsm = decoded.message
    assert isinstance(bsm, BasicSafetyMessage)
    core = bsm.core_data
    assert bsm.vehicle_id == BSM_ID_HEX
    assert core.sec_mark_ms == BSM_SEC_MARK_MS
    assert (core.lat_e7, core.lon_e7) == (BSM_LAT_E7, BSM_LON_E7)
    assert core.speed_002mps == BSM_SPEED_002MPS
    assert core.heading_00125deg == BSM_HEADING_00125DEG
    assert core.speed_mps == pytest.approx(BSM_ODE_SPEED_MPS, abs=1e-12)
    assert core.heading_deg == pytest.approx(BSM_ODE_HEADING_DEG, abs=1e-12)
    assert core.elevation_dm == BSM_ELEVATION_DM
    assert decoded.received_at_unix_s == pytest.approx(BSM_RECEIVED_UNIX_S, abs=1e-6)
    assert decoded.ode_schema_version == 8


def test_bsm_xer_and_ode_v8_samples_are_the_same_message() -> None:
    xer = read_message(sample_text(XER_BSM))
    ode = read_message(sample_text(ODE_V8_BSM))
    assert xer.form is MessageForm.ASN1C_XER
    assert ode.form is MessageForm.ODE_JSON
    assert xer.message == ode.message


def test_bsm_sample_sentinels_become_none_and_enums_stay() -> None:
    core = read_bsm(sample_text(XER_BSM)).core_data
    assert core.angle_15deg is None  # 127 unavailable
    assert core.accuracy is not None
    assert core.accuracy.orientation_u is None  # 65535 unavailable
    assert core.accuracy.semi_major_m == pytest.approx(9.3)
    assert core.transmission is TransmissionState.UNAVAILABLE
    assert core.accel_set is not None
    assert core.accel_set.long_mps2 == pytest.approx(0.27)
    assert core.size is not None
    assert (core.size.width_cm, core.size.length_cm) == (190, 570)


def test_bsm_ode_v6_form_with_explicit_nulls_reads_like_v8() -> None:
    # Schema 6 writes absent fields as null: the v8 sample with nulls added must agree.
    tree = json.loads(sample_text(ODE_V8_BSM))
    v6 = copy.deepcopy(tree)
    v6["metadata"]["schemaVersion"] = 6
    core = v6["payload"]["data"]["coreData"]
    core["angle"] = None
    core["accuracy"]["orientation"] = None
    core["accelSet"]["accelYaw"] = 0.0
    decoded = read_message(v6)
    assert decoded.ode_schema_version == 6
    assert decoded.message == read_message(tree).message


def test_bsm_ode_unavailable_speed_and_heading_as_null_become_none() -> None:
    tree = json.loads(sample_text(ODE_V8_BSM))
    tree["payload"]["data"]["coreData"].update(speed=None, heading=None)
    core = read_bsm(tree).core_data
    assert (core.speed_002mps, core.heading_00125deg) == (None, None)


def test_bsm_jer_and_asn1tools_forms_read_the_same_message() -> None:
    jer = read_message(_jer_bsm())
    frame = _jer_bsm(id=bytes.fromhex(BSM_ID_HEX))
    tools = read_message({"messageId": 20, "value": ("BasicSafetyMessage", frame["value"])})
    assert jer.form is MessageForm.PYCRATE_JER
    assert tools.form is MessageForm.ASN1TOOLS
    assert jer.message == tools.message == read_bsm(sample_text(XER_BSM))


@pytest.mark.parametrize(
    ("field", "sentinel", "attribute"),
    [
        ("speed", 8191, "speed_002mps"),
        ("heading", 28800, "heading_00125deg"),
        ("elev", -4096, "elevation_dm"),
        ("lat", 900000001, "lat_e7"),
        ("long", 1800000001, "lon_e7"),
        ("secMark", 65535, "sec_mark_ms"),
    ],
)
def test_bsm_wire_sentinels_become_none(field: str, sentinel: int, attribute: str) -> None:
    core = read_bsm(_jer_bsm(**{field: sentinel})).core_data
    assert getattr(core, attribute) is None


@pytest.mark.parametrize(
    ("field", "value", "path"),
    [
        ("speed", 8192, "coreData.speed"),
        ("heading", 28801, "coreData.heading"),
        ("secMark", 61000, "coreData.secMark"),
        ("msgCnt", 128, "coreData.msgCnt"),
        ("id", "3132543", "coreData.id"),
        ("lat", True, "coreData.lat"),
        ("transmission", "sideways", "coreData.transmission"),
        ("accuracy", {"semiMajor": 256, "semiMinor": 0, "orientation": 0}, "coreData.accuracy"),
    ],
)
def test_bsm_out_of_range_fields_are_refused_with_their_path(
    field: str, value: object, path: str
) -> None:
    with pytest.raises(DecodeError) as info:
        read_message(_jer_bsm(**{field: value}))
    assert info.value.path.startswith(path)


def test_bsm_missing_mandatory_field_is_refused_with_its_path() -> None:
    frame = _jer_bsm()
    value = frame["value"]
    assert isinstance(value, dict)
    del value["coreData"]["heading"]
    with pytest.raises(DecodeError) as info:
        read_message(frame)
    assert info.value.path == "coreData.heading"


def test_bsm_ode_inexact_speed_is_refused() -> None:
    tree = json.loads(sample_text(ODE_V8_BSM))
    tree["payload"]["data"]["coreData"]["speed"] = 0.281  # not a multiple of 0.02 m/s
    with pytest.raises(DecodeError) as info:
        read_message(tree)
    assert info.value.path == "coreData.speed"


def test_read_map_and_read_spat_refuse_a_bsm_naming_it() -> None:
    for reader in (read_map, read_spat):
        with pytest.raises(DecodeError) as info:
            reader(_jer_bsm())
        assert info.value.value == "BSM (20)"
    with pytest.raises(DecodeError):
        read_bsm(sample_text("jpo-ode__12111_SPAT__ode-json-v8.json"))


def test_bsm_model_refuses_sentinels_and_bad_ids() -> None:
    good = read_bsm(_jer_bsm()).core_data
    with pytest.raises(InvalidInputError, match="speed_002mps"):
        dataclasses.replace(good, speed_002mps=8191)
    with pytest.raises(InvalidInputError, match="temporary_id"):
        dataclasses.replace(good, temporary_id=b"123")
    assert isinstance(good, BsmCoreData)


# ---------------------------------------------------------------- fix time


def test_fix_from_the_bsm_sample_is_at_its_sec_mark_in_the_receive_minute() -> None:
    bsm = read_bsm(sample_text(ODE_V8_BSM))
    fix = fix_from_bsm(bsm, BSM_RECEIVED_UNIX_S)
    assert fix is not None
    # 17:30:48.095 received, secMark 25.399 s: 17:30:25.399 (22.7 s before receipt).
    assert fix.time_unix_s == pytest.approx(BSM_RECEIVED_UNIX_S - 48.095 + 25.399, abs=1e-6)
    assert fix.lat_deg == pytest.approx(BSM_LAT_E7 / 1e7, abs=1e-12)
    assert fix.speed_mps == pytest.approx(BSM_ODE_SPEED_MPS)
    assert fix.heading_deg == pytest.approx(BSM_ODE_HEADING_DEG)
    assert fix.elevation_m == pytest.approx(1440.9)


@pytest.mark.parametrize(
    ("receive_second", "sec_mark_ms", "expected_offset_s"),
    [
        (59.9, 100, 0.2),  # secMark just after the minute turns: the next minute
        (0.1, 59900, -0.2),  # receipt just after the turn: the previous minute
        (10.0, 39_999, 29.999),  # inside +30 s
        (10.0, 40_000, 30.0),  # exactly +30 s: kept (the window is half-open below)
        (10.0, 40_001, -29.999),  # past +30 s: the previous minute
    ],
)
def test_fix_time_is_the_sec_mark_nearest_the_receive_time(
    receive_second: float, sec_mark_ms: int, expected_offset_s: float
) -> None:
    minute = 1733851800.0  # 2024-12-10T17:30:00Z
    receive = minute + receive_second
    bsm = read_bsm(_jer_bsm(secMark=sec_mark_ms))
    fix = fix_from_bsm(bsm, receive)
    assert fix is not None
    assert fix.time_unix_s - receive == pytest.approx(expected_offset_s, abs=1e-6)
    assert abs(fix.time_unix_s - receive) <= BSM_TIME_WINDOW_S
    # One rule: the SPaT DSecond disambiguation with its window centred on the receipt.
    same = message_time_unix(
        moy=None, timestamp_ms=sec_mark_ms, receive_unix_s=receive, clock_skew_s=30.0
    )
    assert fix.time_unix_s == same


def test_fix_time_without_sec_mark_is_the_receive_time() -> None:
    fix = fix_from_bsm(read_bsm(_jer_bsm(secMark=65535)), BSM_RECEIVED_UNIX_S)
    assert fix is not None
    assert fix.time_unix_s == BSM_RECEIVED_UNIX_S


@pytest.mark.parametrize(("field", "sentinel"), [("lat", 900000001), ("speed", 8191)])
def test_no_fix_from_a_bsm_without_position_or_speed(field: str, sentinel: int) -> None:
    assert fix_from_bsm(read_bsm(_jer_bsm(**{field: sentinel})), BSM_RECEIVED_UNIX_S) is None


def test_fix_heading_unavailable_is_none() -> None:
    fix = fix_from_bsm(read_bsm(_jer_bsm(heading=28800)), BSM_RECEIVED_UNIX_S)
    assert fix is not None
    assert fix.heading_deg is None


def test_fix_from_bsm_refuses_other_arguments() -> None:
    with pytest.raises(InvalidInputError, match="bsm"):
        fix_from_bsm("bsm", BSM_RECEIVED_UNIX_S)  # type: ignore[arg-type]
    with pytest.raises(InvalidInputError, match="receive_unix_s"):
        fix_from_bsm(read_bsm(_jer_bsm()), float("nan"))


# ---------------------------------------------------------------- robustness

_JSON_LEAF = (
    st.none()
    | st.booleans()
    | st.integers(min_value=-(2**70), max_value=2**70)
    | st.floats(allow_nan=True, allow_infinity=True)
    | st.text(max_size=12)
    | st.binary(max_size=6)
)
_JSON_VALUE = st.recursive(
    _JSON_LEAF,
    lambda inner: (
        st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=8), inner, max_size=3)
    ),
    max_leaves=8,
)
_CORE_FIELDS = sorted(_jer_bsm()["value"]["coreData"])  # type: ignore[index]


@settings(max_examples=300, deadline=None)
@given(field=st.sampled_from(_CORE_FIELDS), value=_JSON_VALUE)
def test_bsm_reader_raises_only_decode_error_on_any_field_value(field: str, value: object) -> None:
    """Property: whatever value one coreData field holds, in the JER and the ODE forms, the
    reader returns a BSM or raises DecodeError, nothing else."""
    for tree in (
        _jer_bsm(**{field: value}),
        {
            "metadata": {"odeReceivedAt": "2024-12-10T17:30:48.095Z"},
            "payload": {"dataType": "J2735Bsm", "data": _jer_bsm(**{field: value})["value"]},
        },
    ):
        try:
            message = read_message(tree).message
        except DecodeError:
            continue
        assert isinstance(message, BasicSafetyMessage)
