"""The readers against the real samples in ../shared/samples/j2735 (see SOURCES.md)."""

from __future__ import annotations

import copy
import json

import pytest

from glosa_core.edition import J2735Edition
from glosa_core.errors import DecodeError, InvalidInputError
from glosa_core.mapdata import (
    AllowedManeuvers,
    LaneDirection,
    LaneType,
    MapData,
    NodeKind,
)
from glosa_core.readers import (
    DecodedMessage,
    MessageForm,
    read_map,
    read_map_csv,
    read_message,
    read_spat,
)
from glosa_core.signal import MovementPhaseState
from glosa_core.spat import AdvisorySpeedType, IntersectionStatus, Spat
from tests._readers_util import (
    CSV_MAPS,
    GEOJSON_ORACLE,
    JER_MAP_156,
    ODE_V6_MAP_12110,
    ODE_V6_SPAT_12111,
    ODE_V8_MAP_12110,
    ODE_V8_SPAT_12111,
    XER_12110_DEFECT_PATH,
    XER_MAP_12110,
    XER_SPAT_12111,
    jer_to_asn1tools,
    repaired_xer_map_12110,
    sample_json,
    sample_text,
)
from tests._samples import samples_dir
from tests.test_bsm import ODE_V8_BSM, XER_BSM

# Facts from SOURCES.md and the sample texts, not from the reader.
REF_LAT_E7_12110 = 395952649
REF_LON_E7_12110 = -1050914122
REF_ELEVATION_DM_12110 = 16770
LANES_12110 = 28
ODE_RECEIVED_12110_UNIX_S = 1733851942.024  # 2024-12-10T17:32:22.024Z


@pytest.mark.parametrize(
    ("name", "form", "kind"),
    [
        (ODE_V8_MAP_12110, MessageForm.ODE_JSON, MapData),
        (ODE_V6_MAP_12110, MessageForm.ODE_JSON, MapData),
        (XER_SPAT_12111, MessageForm.ASN1C_XER, Spat),
        (ODE_V8_SPAT_12111, MessageForm.ODE_JSON, Spat),
        (ODE_V6_SPAT_12111, MessageForm.ODE_JSON, Spat),
        (JER_MAP_156, MessageForm.PYCRATE_JER, MapData),
    ],
)
def test_every_message_sample_reads_with_detected_form(
    name: str, form: MessageForm, kind: type[MapData | Spat]
) -> None:
    text = sample_text(name)
    for data in (text, text.encode("utf-8")):
        decoded = read_message(data)
        assert decoded.form is form
        assert isinstance(decoded.message, kind)
        assert read_message(data, form=form) == decoded


def test_every_file_in_the_samples_folder_is_covered() -> None:
    folder = samples_dir()
    if folder is None:
        pytest.skip("samples folder absent")
    covered = {
        ODE_V8_MAP_12110,
        ODE_V6_MAP_12110,
        XER_MAP_12110,
        XER_SPAT_12111,
        ODE_V8_SPAT_12111,
        ODE_V6_SPAT_12111,
        JER_MAP_156,
        CSV_MAPS,
        GEOJSON_ORACLE,
        XER_BSM,  # tests/test_bsm.py
        ODE_V8_BSM,
        "SOURCES.md",
    }
    assert {p.name for p in folder.iterdir()} <= covered


def test_xer_12110_sample_defect_is_refused_with_its_path() -> None:
    with pytest.raises(DecodeError) as info:
        read_message(sample_text(XER_MAP_12110))
    assert info.value.path == XER_12110_DEFECT_PATH
    assert "2024-12-10T17:32:22" in str(info.value.value)


def test_repaired_xer_12110_reads_with_envelope_metadata() -> None:
    decoded = read_message(repaired_xer_map_12110())
    assert decoded.form is MessageForm.ASN1C_XER
    assert decoded.received_at_unix_s == pytest.approx(ODE_RECEIVED_12110_UNIX_S, abs=1e-6)
    assert decoded.ode_schema_version == 8
    m = decoded.message
    assert isinstance(m, MapData)
    g = m.intersections[0]
    assert (g.ref_point.lat_e7, g.ref_point.lon_e7) == (REF_LAT_E7_12110, REF_LON_E7_12110)
    assert g.ref_point.elevation_dm == REF_ELEVATION_DM_12110
    assert len(g.lanes) == LANES_12110
    assert all(n.kind is NodeKind.XY6 for lane in g.lanes for n in lane.nodes or ())
    # Lane 2, node 0 in the XER text: x 2225, y 808, dElevation -10; lane width 366 cm.
    lane2 = g.lane(2)
    assert lane2 is not None
    assert lane2.nodes is not None
    assert (lane2.nodes[0].x_cm, lane2.nodes[0].y_cm, lane2.nodes[0].d_elevation_dm) == (
        2225,
        808,
        -10,
    )
    assert g.lane_width_cm == 366
    assert lane2.is_ingress
    assert lane2.signal_groups() == (4,)
    assert lane2.connections[0].connecting_lane_id == 19
    assert lane2.connections[0].maneuver is AllowedManeuvers.STRAIGHT


def test_12110_xer_and_ode_v8_give_equal_models() -> None:
    xer = read_map(repaired_xer_map_12110())
    ode8 = read_map(sample_text(ODE_V8_MAP_12110))
    assert xer == ode8


def test_12110_ode_v6_has_the_same_geometry_as_xer_and_v8() -> None:
    """The v6 file is the geojsonconverter fixture: same refPoint, lanes and node deltas
    (SOURCES.md), but the fixture adds speed limits, a lane name, region 0 and egress
    connections. Geometry (every node of every lane, its kind and offsets) is equal."""
    xer = read_map(repaired_xer_map_12110())
    ode6 = read_map(sample_text(ODE_V6_MAP_12110))
    gx, g6 = xer.intersections[0], ode6.intersections[0]
    assert gx.ref_point == g6.ref_point
    assert gx.lane_width_cm == g6.lane_width_cm
    assert [(lane.lane_id, lane.direction) for lane in gx.lanes] == [
        (lane.lane_id, lane.direction) for lane in g6.lanes
    ]
    for lx, l6 in zip(gx.lanes, g6.lanes, strict=True):
        assert lx.nodes is not None
        assert l6.nodes is not None
        assert [(n.kind, n.x_cm, n.y_cm, n.d_elevation_dm) for n in lx.nodes] == [
            (n.kind, n.x_cm, n.y_cm, n.d_elevation_dm) for n in l6.nodes
        ]
    assert g6.vehicle_max_speed_mps() == pytest.approx(100 * 0.02)


def test_12111_spat_xer_and_ode_v8_give_equal_models() -> None:
    xer = read_message(sample_text(XER_SPAT_12111))
    ode = read_message(sample_text(ODE_V8_SPAT_12111))
    assert xer.message == ode.message
    assert xer.received_at_unix_s == ode.received_at_unix_s
    spat = xer.message
    assert isinstance(spat, Spat)
    state = spat.intersections[0]
    assert state.id.id == 12111
    assert state.timestamp_ms == 35176
    assert state.moy is None
    assert state.status is IntersectionStatus(0)
    group2 = state.movement(2)
    assert group2 is not None
    assert group2.current.state is MovementPhaseState.PROTECTED_MOVEMENT_ALLOWED
    assert group2.current.timing is not None
    assert (group2.current.timing.min_end_ds, group2.current.timing.max_end_ds) == (22120, 22121)


def test_12111_spat_ode_v6_reads_start_and_next_time_and_status_bit() -> None:
    spat = read_spat(sample_text(ODE_V6_SPAT_12111))
    state = spat.intersections[0]
    assert state.status is IntersectionStatus.MANUAL_CONTROL_IS_ENABLED
    timing = state.states[0].current.timing
    assert timing is not None
    assert (timing.start_ds, timing.next_ds, timing.likely_ds) == (22120, 22121, None)
    # Signal group 5 carries two advisory speeds in the sample text (GREENWAVE, ECODRIVE).
    group5 = state.movement(5)
    assert group5 is not None
    speeds = group5.current.speeds
    assert [s.type for s in speeds] == [AdvisorySpeedType.GREENWAVE, AdvisorySpeedType.ECO_DRIVE]
    assert all(
        (s.speed_01mps, s.confidence, s.distance_m, s.user_class) == (10, 4, 1000, 0)
        for s in speeds
    )


def test_the_six_maps_of_the_multi_map_csv_read() -> None:
    maps = read_map_csv(sample_text(CSV_MAPS))
    assert len(maps) == 6
    ids = [m.intersections[0].id.id for m in maps]
    assert all(12108 <= i <= 12114 for i in ids)
    assert all(m.intersections[0].lanes for m in maps)


def test_multi_map_csv_refuses_a_bad_line_with_its_number() -> None:
    text = sample_text(CSV_MAPS).splitlines()
    with pytest.raises(DecodeError) as info:
        read_map_csv("\n".join([text[0], "SPAT,1,{}"]))
    assert info.value.path == "line[2]"


def test_pycrate_jer_156_reads_with_lane_1_ingress() -> None:
    m = read_map(sample_text(JER_MAP_156))
    g = m.intersections[0]
    assert g.id.id == 156
    assert g.revision == 3
    assert m.msg_issue_revision == 3
    assert (g.ref_point.lat_e7, g.ref_point.lon_e7, g.ref_point.elevation_dm) == (
        389284111,
        -772410713,
        None,
    )
    lane1 = g.lane(1)
    assert lane1 is not None
    assert lane1.direction is LaneDirection.INGRESS_PATH  # "80": bit 0 of 2 set
    assert lane1.maneuvers is AllowedManeuvers.STRAIGHT | AllowedManeuvers.RIGHT  # "a000"
    assert lane1.lane_type is LaneType.VEHICLE


def test_asn1tools_values_read_equal_to_jer() -> None:
    jer = sample_json(JER_MAP_156)
    converted = jer_to_asn1tools(jer)
    decoded = read_message(converted)  # type: ignore[arg-type]
    assert decoded.form is MessageForm.ASN1TOOLS
    assert decoded.message == read_map(jer)


def test_asn1tools_bare_body_reads_equal_to_frame() -> None:
    converted = jer_to_asn1tools(sample_json(JER_MAP_156))
    assert isinstance(converted, dict)
    body = converted["value"][1]
    assert read_map(body, form=MessageForm.ASN1TOOLS) == read_map(converted)


def test_read_map_and_read_spat_refuse_the_other_type() -> None:
    with pytest.raises(DecodeError) as info:
        read_map(sample_text(ODE_V8_SPAT_12111))
    assert info.value.path == "messageId"
    with pytest.raises(DecodeError):
        read_spat(sample_text(JER_MAP_156))


def _jer_spat(**timing: int) -> dict[str, object]:
    return {
        "messageId": 19,
        "value": {
            "intersections": [
                {
                    "id": {"id": 1},
                    "revision": 0,
                    "status": "0000",
                    "states": [
                        {
                            "signalGroup": 2,
                            "state-time-speed": [
                                {
                                    "eventState": "protected-clearance",
                                    "timing": timing,
                                    "speeds": [
                                        {"type": "greenwave", "speed": 501, "confidence": "prec1ms"}
                                    ],
                                }
                            ],
                        }
                    ],
                }
            ]
        },
    }


def test_time_mark_range_depends_on_the_edition() -> None:
    leap = _jer_spat(minEndTime=36005)
    with pytest.raises(DecodeError) as info:
        read_spat(leap, edition=J2735Edition.J2735_2016)
    assert info.value.path == "intersections[0].states[0].state-time-speed[0].timing.minEndTime"
    spat = read_spat(leap, edition=J2735Edition.J2735_2023)
    timing = spat.intersections[0].states[0].current.timing
    assert timing is not None
    assert timing.min_end_ds == 36005
    assert read_message(leap, edition=J2735Edition.J2735_2023).edition is J2735Edition.J2735_2023


def test_advisory_speed_sentinel_and_confidence_enum() -> None:
    event = read_spat(_jer_spat(minEndTime=10)).intersections[0].states[0].current
    (speed,) = event.speeds
    assert speed.speed_01mps is None  # 501 = unavailable
    assert speed.confidence == 4  # prec1ms is the fifth SpeedConfidence identifier


def _jer_map() -> dict[str, object]:
    return copy.deepcopy(sample_json(JER_MAP_156))


def _lanes(tree: dict[str, object]) -> list[dict[str, object]]:
    value = tree["value"]
    assert isinstance(value, dict)
    lanes = value["intersections"][0]["laneSet"]
    assert isinstance(lanes, list)
    return lanes


def test_offset_sentinels_become_none() -> None:
    tree = _jer_map()
    lane0 = _lanes(tree)[0]
    lane0["nodeList"]["nodes"][1]["delta"] = {"node-XY6": {"x": -32768, "y": 12}}  # type: ignore[index]
    lane0["connectsTo"][0]["signalGroup"] = 0  # type: ignore[index]
    value = tree["value"]
    assert isinstance(value, dict)
    value["intersections"][0]["refPoint"]["elevation"] = -4096
    m = read_map(tree)
    lane = m.intersections[0].lanes[0]
    assert lane.nodes is not None
    assert (lane.nodes[1].x_cm, lane.nodes[1].y_cm, lane.nodes[1].is_known) == (None, 12, False)
    assert lane.connections[0].signal_group is None
    assert m.intersections[0].ref_point.elevation_dm is None


@pytest.mark.parametrize(
    ("bits", "path_end"),
    [("8000", "directionalUse"), ("81", "directionalUse"), ("8", "directionalUse")],
)
def test_jer_bit_string_length_and_padding_are_checked(bits: str, path_end: str) -> None:
    tree = _jer_map()
    _lanes(tree)[0]["laneAttributes"]["directionalUse"] = bits  # type: ignore[index]
    with pytest.raises(DecodeError) as info:
        read_map(tree)
    assert info.value.path == f"intersections[0].laneSet[0].laneAttributes.{path_end}"


def test_jer_bit_string_with_explicit_length() -> None:
    tree = _jer_map()
    _lanes(tree)[0]["laneAttributes"]["directionalUse"] = {"value": "40", "length": 2}  # type: ignore[index]
    assert read_map(tree).intersections[0].lanes[0].direction is LaneDirection.EGRESS_PATH


def test_model_validation_errors_are_decode_errors_with_path() -> None:
    tree = _jer_map()
    lanes = _lanes(tree)
    lanes[1]["laneID"] = lanes[0]["laneID"]
    with pytest.raises(DecodeError) as info:
        read_map(tree)
    assert info.value.path == "intersections[0].laneSet"
    assert isinstance(info.value.__cause__, InvalidInputError)


def test_one_node_lane_is_refused_by_the_model_at_the_node_list() -> None:
    tree = _jer_map()
    lane = _lanes(tree)[2]
    lane["nodeList"]["nodes"] = lane["nodeList"]["nodes"][:1]  # type: ignore[index]
    with pytest.raises(DecodeError) as info:
        read_map(tree)
    assert info.value.path == "intersections[0].laneSet[2].nodeList.nodes"


def test_ode_refpoint_converts_exactly_and_refuses_sub_unit_degrees() -> None:
    tree = sample_json(ODE_V8_MAP_12110)
    m = read_map(tree)
    assert m.intersections[0].ref_point.lat_e7 == REF_LAT_E7_12110
    ref = tree["payload"]["data"]["intersections"]["intersectionGeometry"][0]["refPoint"]  # type: ignore[index]
    ref["latitude"] = 39.59526495
    with pytest.raises(DecodeError) as info:
        read_map(tree)
    assert info.value.path == "intersections[0].refPoint.lat"


def test_named_form_must_fit_the_input() -> None:
    with pytest.raises(InvalidInputError):
        read_message(sample_text(JER_MAP_156), form=MessageForm.ASN1TOOLS)
    with pytest.raises(InvalidInputError):
        read_message(sample_json(JER_MAP_156), form=MessageForm.ASN1C_XER)
    with pytest.raises(DecodeError):
        read_message(sample_text(JER_MAP_156), form=MessageForm.ASN1C_XER)


def test_geojson_oracle_is_not_a_j2735_message() -> None:
    """The processed GeoJSON is a peer's output for the geometry tests, not a decoded form."""
    with pytest.raises(DecodeError):
        read_message(sample_text(GEOJSON_ORACLE))


def test_decoded_message_is_frozen_value() -> None:
    decoded = read_message(sample_text(ODE_V8_SPAT_12111))
    assert isinstance(decoded, DecodedMessage)
    assert decoded == read_message(json.loads(sample_text(ODE_V8_SPAT_12111)))
    with pytest.raises(AttributeError):
        decoded.form = MessageForm.PYCRATE_JER  # type: ignore[misc]


def test_12110_raw_deltas_agree_with_the_conflict_monitor_decode() -> None:
    """An independent decoder's processed 12110 (revision 2, 26 lanes) lists each node's raw
    delta, dElevation and dWidth. Revision 2 redrew the far ends of four lanes, so: every
    lane it has exists here, the three nodes nearest the stop line agree for every lane,
    and all nodes agree for all but those four lanes."""
    ours = read_map(repaired_xer_map_12110()).intersections[0]
    oracle = sample_json(GEOJSON_ORACLE)
    features = oracle["mapFeatureCollection"]["features"]  # type: ignore[index]
    assert len(features) == 26
    whole = 0
    for feature in features:
        props = feature["properties"]
        lane = ours.lane(props["laneId"])
        assert lane is not None
        assert lane.nodes is not None
        theirs = [
            (n["delta"][0], n["delta"][1], n["delevation"], n["dwidth"]) for n in props["nodes"]
        ]
        mine = [(n.x_cm, n.y_cm, n.d_elevation_dm, n.d_width_cm) for n in lane.nodes]
        assert theirs[:3] == mine[:3], props["laneId"]
        whole += theirs == mine
    assert whole == 26 - 4


def test_sequence_of_sizes_are_checked() -> None:
    tree = _jer_map()
    _lanes(tree)[0]["connectsTo"] = []
    with pytest.raises(DecodeError) as info:
        read_map(tree)
    assert info.value.path == "intersections[0].laneSet[0].connectsTo"
    assert info.value.value == 0


def test_computed_lane_and_lat_lon_node_in_jer_and_asn1tools() -> None:
    tree = _jer_map()
    lanes = _lanes(tree)
    lanes[1]["nodeList"] = {
        "computed": {
            "referenceLaneId": 1,
            "offsetXaxis": {"small": 300},
            "offsetYaxis": {"large": -4000},
            "rotateXY": 100,
            "scaleXaxis": -5,
        }
    }
    lanes[2]["nodeList"]["nodes"][0]["delta"] = {  # type: ignore[index]
        "node-LatLon": {"lon": -772410000, "lat": 389284000}
    }
    for data in (tree, jer_to_asn1tools(tree)):
        g = read_map(data).intersections[0]  # type: ignore[arg-type]
        computed = g.lanes[1].computed
        assert computed is not None
        assert (computed.reference_lane_id, computed.offset_x_cm, computed.offset_y_cm) == (
            1,
            300,
            -4000,
        )
        assert (computed.rotate_xy, computed.scale_x, computed.scale_y) == (100, -5, None)
        nodes = g.lanes[2].nodes
        assert nodes is not None
        assert nodes[0].kind is NodeKind.LAT_LON
        assert (nodes[0].lat_e7, nodes[0].lon_e7, nodes[0].x_cm) == (389284000, -772410000, None)


def test_small_driven_offset_out_of_its_range_is_refused() -> None:
    tree = _jer_map()
    _lanes(tree)[1]["nodeList"] = {
        "computed": {
            "referenceLaneId": 1,
            "offsetXaxis": {"small": 2048},
            "offsetYaxis": {"small": 0},
        }
    }
    with pytest.raises(DecodeError) as info:
        read_map(tree)
    assert info.value.path == "intersections[0].laneSet[1].nodeList.computed.offsetXaxis.small"


@pytest.mark.parametrize("version", [-1, 10**7, "8", True])
def test_bad_ode_schema_version_is_a_decode_error(version: object) -> None:
    tree = sample_json(ODE_V8_SPAT_12111)
    metadata = tree["metadata"]
    assert isinstance(metadata, dict)
    metadata["schemaVersion"] = version
    with pytest.raises(DecodeError) as info:
        read_message(tree)
    assert info.value.path == "metadata.schemaVersion"
