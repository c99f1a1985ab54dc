"""ConnectionManeuverAssist (a MovementState's maneuverAssistList) in every reader form:
values, DE_ZoneLength's 0 "unknown", BOOLEAN spellings, and errors with their paths."""

from __future__ import annotations

import copy

import pytest

from glosa_core.errors import DecodeError, InvalidInputError
from glosa_core.readers import read_spat
from glosa_core.readers._build import Dialect
from glosa_core.readers._build_spat import build_spat
from glosa_core.spat import ConnectionManeuverAssist, Spat
from tests._build import raises_wrong_type
from tests._readers_util import jer_to_asn1tools

_ASSIST: dict[str, object] = {
    "connectionID": 3,
    "queueLength": 37,
    "availableStorageLength": 0,
    "waitOnStop": True,
    "pedBicycleDetect": False,
}
_EXPECTED = ConnectionManeuverAssist(
    connection_id=3,
    queue_length_m=37,
    available_storage_m=None,  # ZoneLength 0: unknown
    wait_on_stop=True,
    ped_bicycle_detect=False,
)


def _jer(assist: object) -> dict[str, object]:
    state: dict[str, object] = {
        "signalGroup": 2,
        "state-time-speed": [{"eventState": "stop-And-Remain", "timing": {"minEndTime": 100}}],
        "maneuverAssistList": assist,
    }
    return {
        "messageId": 19,
        "value": {
            "intersections": [{"id": {"id": 1}, "revision": 0, "status": "0000", "states": [state]}]
        },
    }


def _assist(spat: Spat) -> tuple[ConnectionManeuverAssist, ...]:
    return spat.intersections[0].states[0].maneuver_assist


def test_jer_maneuver_assist_is_read_with_zone_length_zero_as_unknown() -> None:
    spat = read_spat(_jer([_ASSIST]))
    assert _assist(spat) == (_EXPECTED,)
    assert spat.intersections[0].states[0].assist_for(3) == _EXPECTED
    assert spat.intersections[0].states[0].assist_for(4) is None


def test_asn1tools_maneuver_assist_is_read() -> None:
    tree = jer_to_asn1tools(_jer([_ASSIST]))
    assert _assist(read_spat(tree)) == (_EXPECTED,)  # type: ignore[arg-type]


def _ode(assist: object) -> object:
    body = _jer(assist)["value"]
    assert isinstance(body, dict)
    body["intersections"][0]["status"] = {"manualControlIsEnabled": False}
    return body


def test_ode_maneuver_assist_is_read_from_its_wrapper_and_null_is_absent() -> None:
    body = _ode({"connectionManeuverAssist": [_ASSIST]})
    assert _assist(build_spat(body, Dialect(ode=True))) == (_EXPECTED,)
    assert _assist(build_spat(_ode(None), Dialect(ode=True))) == ()


def test_xer_maneuver_assist_is_read_with_empty_element_booleans() -> None:
    xer = """<SPAT><intersections><IntersectionState><id><id>1</id></id>
<revision>0</revision><status>0000000000000000</status><states><MovementState>
<signalGroup>2</signalGroup><state-time-speed><MovementEvent>
<eventState><stop-And-Remain/></eventState><timing><minEndTime>100</minEndTime></timing>
</MovementEvent></state-time-speed><maneuverAssistList><ConnectionManeuverAssist>
<connectionID>3</connectionID><queueLength>37</queueLength>
<availableStorageLength>0</availableStorageLength><waitOnStop><true/></waitOnStop>
<pedBicycleDetect><false/></pedBicycleDetect></ConnectionManeuverAssist>
</maneuverAssistList></MovementState></states></IntersectionState></intersections></SPAT>"""
    assert _assist(read_spat(xer)) == (_EXPECTED,)


_PATH = "intersections[0].states[0].maneuverAssistList"


@pytest.mark.parametrize(
    ("field", "value", "where"),
    [
        ("queueLength", 10001, f"{_PATH}[0].queueLength"),
        ("availableStorageLength", -1, f"{_PATH}[0].availableStorageLength"),
        ("connectionID", 256, f"{_PATH}[0].connectionID"),
        ("waitOnStop", 1, f"{_PATH}[0].waitOnStop"),
        ("pedBicycleDetect", "yes", f"{_PATH}[0].pedBicycleDetect"),
    ],
)
def test_out_of_range_maneuver_assist_fields_name_their_path(
    field: str, value: object, where: str
) -> None:
    bad = copy.deepcopy(_ASSIST)
    bad[field] = value
    with pytest.raises(DecodeError) as err:
        read_spat(_jer([bad]))
    assert err.value.path == where


def test_maneuver_assist_list_size_is_bounded() -> None:
    with pytest.raises(DecodeError) as err:
        read_spat(_jer([_ASSIST] * 17))
    assert err.value.path == _PATH
    with pytest.raises(DecodeError):
        read_spat(_jer([]))
    bad = {k: v for k, v in _ASSIST.items() if k != "connectionID"}
    with pytest.raises(DecodeError) as err:
        read_spat(_jer([bad]))
    assert err.value.path == f"{_PATH}[0].connectionID"


def test_model_refuses_zero_zone_length_and_non_bool_flags() -> None:
    with pytest.raises(InvalidInputError, match="queue_length_m"):
        ConnectionManeuverAssist(connection_id=1, queue_length_m=0)
    with raises_wrong_type("wait_on_stop"):
        ConnectionManeuverAssist(connection_id=1, wait_on_stop=1)  # type: ignore[arg-type]
