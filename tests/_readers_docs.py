"""Small hand-written MAP and SPaT documents in every form, for the reader hardening and
fuzz tests (they need no shared sample, so they never skip).

Each document is valid and reads; the tests then damage it. Values are J2735 units.
"""

from __future__ import annotations

import copy
import json
from typing import Final

from tests._readers_util import jer_to_asn1tools

# A MAP of one intersection with two lanes (one of them computed), a connection and a
# speed limit, in pycrate JER.
JER_MAP: Final[dict[str, object]] = {
    "messageId": 18,
    "value": {
        "msgIssueRevision": 1,
        "timeStamp": 1000,
        "intersections": [
            {
                "name": "Main St",
                "id": {"region": 0, "id": 7},
                "revision": 0,
                "refPoint": {"lat": 395952649, "long": -1050914122, "elevation": 16770},
                "laneWidth": 350,
                "speedLimits": [{"type": "vehicleMaxSpeed", "speed": 700}],
                "laneSet": [
                    {
                        "laneID": 1,
                        "ingressApproach": 1,
                        "laneAttributes": {
                            "directionalUse": "80",
                            "sharedWith": "0000",
                            "laneType": {"vehicle": "00"},
                        },
                        "maneuvers": "8000",
                        "nodeList": {
                            "nodes": [
                                {"delta": {"node-XY1": {"x": 10, "y": 0}}},
                                {
                                    "delta": {"node-XY2": {"x": 500, "y": -20}},
                                    "attributes": {"dWidth": 10, "dElevation": -5},
                                },
                            ]
                        },
                        "connectsTo": [
                            {
                                "connectingLane": {"lane": 2, "maneuver": "8000"},
                                "signalGroup": 2,
                                "connectionID": 1,
                            }
                        ],
                    },
                    {
                        "laneID": 2,
                        "egressApproach": 2,
                        "laneAttributes": {
                            "directionalUse": "40",
                            "sharedWith": "0000",
                            "laneType": {"vehicle": "00"},
                        },
                        "nodeList": {
                            "computed": {
                                "referenceLaneId": 1,
                                "offsetXaxis": {"small": 100},
                                "offsetYaxis": {"large": -400},
                                "rotateXY": 14400,
                            }
                        },
                    },
                ],
            }
        ],
    },
}

# A SPaT of one intersection with two movements, timing and an advisory speed, in JER.
JER_SPAT: Final[dict[str, object]] = {
    "messageId": 19,
    "value": {
        "timeStamp": 1000,
        "intersections": [
            {
                "id": {"id": 7},
                "revision": 0,
                "status": "0000",
                "moy": 1000,
                "timeStamp": 35176,
                "enabledLanes": [1, 2],
                "states": [
                    {
                        "movementName": "through",
                        "signalGroup": 2,
                        "state-time-speed": [
                            {
                                "eventState": "stop-And-Remain",
                                "timing": {
                                    "startTime": 22120,
                                    "minEndTime": 22181,
                                    "maxEndTime": 22200,
                                    "likelyTime": 22190,
                                    "confidence": 10,
                                    "nextTime": 22500,
                                },
                                "speeds": [
                                    {
                                        "type": "greenwave",
                                        "speed": 130,
                                        "confidence": "prec1ms",
                                        "distance": 300,
                                        "class": 1,
                                    }
                                ],
                            },
                            {
                                "eventState": "protected-Movement-Allowed",
                                "timing": {"minEndTime": 22400},
                            },
                        ],
                    },
                    {
                        "signalGroup": 4,
                        "state-time-speed": [{"eventState": "dark"}],
                    },
                ],
            }
        ],
    },
}

# The same SPaT in USDOT ODE JSON (schema 8 spellings).
ODE_SPAT: Final[dict[str, object]] = {
    "metadata": {"odeReceivedAt": "2024-12-10T17:34:40.359Z", "schemaVersion": 8},
    "payload": {
        "dataType": "us.dot.its.jpo.ode.plugin.j2735.J2735SPAT",
        "data": {
            "timeStamp": 1000,
            "intersectionStateList": {
                "intersectionStatelist": [
                    {
                        "id": {"id": 7},
                        "revision": 0,
                        "status": {"off": False, "failureFlash": False},
                        "timeStamp": 35176,
                        "states": {
                            "movementList": [
                                {
                                    "signalGroup": 2,
                                    "state_time_speed": {
                                        "movementEventList": [
                                            {
                                                "eventState": "STOP_AND_REMAIN",
                                                "timing": {"minEndTime": 22181},
                                            }
                                        ]
                                    },
                                }
                            ]
                        },
                    }
                ]
            },
        },
    },
}

# The MAP in ODE JSON: refPoint in degrees and metres, wrappers around lists.
ODE_MAP: Final[dict[str, object]] = {
    "metadata": {"odeReceivedAt": "2024-12-10T17:32:22.024Z", "schemaVersion": 8},
    "payload": {
        "dataType": "us.dot.its.jpo.ode.plugin.j2735.J2735MAP",
        "data": {
            "msgIssueRevision": 1,
            "intersections": {
                "intersectionGeometry": [
                    {
                        "id": {"id": 7},
                        "revision": 0,
                        "refPoint": {
                            "latitude": 39.5952649,
                            "longitude": -105.0914122,
                            "elevation": 1677.0,
                        },
                        "laneSet": {
                            "GenericLane": [
                                {
                                    "laneID": 1,
                                    "laneAttributes": {
                                        "directionalUse": {
                                            "ingressPath": True,
                                            "egressPath": False,
                                        },
                                        "shareWith": {"pedestriansTraffic": False},
                                        "laneType": {"vehicle": {}},
                                    },
                                    "nodeList": {
                                        "nodes": {
                                            "NodeXY": [
                                                {"delta": {"nodeXY1": {"x": 10, "y": 0}}},
                                                {"delta": {"nodeXY1": {"x": 500, "y": 0}}},
                                            ]
                                        }
                                    },
                                }
                            ]
                        },
                    }
                ]
            },
        },
    },
}

XER_MAP: Final = (
    '<?xml version="1.0" encoding="UTF-8"?>\n'
    "<MessageFrame><messageId>18</messageId><value><MapData>"
    "<msgIssueRevision>1</msgIssueRevision><intersections>"
    "<IntersectionGeometry><name>Main St</name><id><id>7</id></id><revision>0</revision>"
    "<refPoint><lat>395952649</lat><long>-1050914122</long></refPoint>"
    "<laneSet>"
    "<GenericLane><laneID>1</laneID><laneAttributes>"
    "<directionalUse>10</directionalUse><sharedWith>0000000000</sharedWith>"
    "<laneType><vehicle>00000000</vehicle></laneType></laneAttributes>"
    "<nodeList><nodes>"
    "<NodeXY><delta><node-XY1><x>10</x><y>0</y></node-XY1></delta></NodeXY>"
    "<NodeXY><delta><node-XY1><x>500</x><y>0</y></node-XY1></delta></NodeXY>"
    "</nodes></nodeList></GenericLane>"
    "<GenericLane><laneID>2</laneID><laneAttributes>"
    "<directionalUse>01</directionalUse><sharedWith>0000000000</sharedWith>"
    "<laneType><vehicle>00000000</vehicle></laneType></laneAttributes>"
    "<nodeList><nodes>"
    "<NodeXY><delta><node-XY1><x>-10</x><y>300</y></node-XY1></delta></NodeXY>"
    "<NodeXY><delta><node-XY1><x>-500</x><y>300</y></node-XY1></delta></NodeXY>"
    "</nodes></nodeList></GenericLane>"
    "</laneSet></IntersectionGeometry></intersections></MapData></value></MessageFrame>"
)

XER_SPAT: Final = (
    "<SPAT><intersections><IntersectionState><id><id>7</id></id><revision>0</revision>"
    "<status>0000000000000000</status><timeStamp>35176</timeStamp>"
    "<states><MovementState><signalGroup>2</signalGroup><state-time-speed>"
    "<MovementEvent><eventState><stop-And-Remain/></eventState>"
    "<timing><minEndTime>22181</minEndTime></timing></MovementEvent>"
    "</state-time-speed></MovementState>"
    "<MovementState><signalGroup>4</signalGroup><state-time-speed>"
    "<MovementEvent><eventState><dark/></eventState></MovementEvent>"
    "</state-time-speed></MovementState></states>"
    "</IntersectionState></intersections></SPAT>"
)


def asn1tools_map() -> object:
    """The JER MAP as asn1tools values."""
    return jer_to_asn1tools(copy.deepcopy(JER_MAP))


def asn1tools_spat() -> object:
    """The JER SPaT as asn1tools values (status as ``(bytes, 16)``)."""
    return jer_to_asn1tools(copy.deepcopy(JER_SPAT))


def csv_text() -> str:
    """A two-line multi-MAP text (``MAP,<ms offset>,<ODE JSON>``)."""
    line = json.dumps(ODE_MAP, separators=(",", ":"))
    return f"MAP,0,{line}\nMAP,100,{line}\n"


def worst_case_documents(max_bytes: int, max_elements: int) -> dict[str, str]:
    """Documents at the reader's limits, each of about ``max_bytes`` characters: the
    costliest text each check lets through, or the costliest it must refuse."""
    n = max_bytes
    fill = max_elements - 10  # just under the element bound
    lane = "<a>" + "1" * 10 + "</a>"
    return {
        "xml-1M-empty-elements": "<MapData>" + "<a/>" * ((n - 30) // 4) + "</MapData>",
        "xml-attribute-flood": "<MapData " + 'a=""' * ((n - 30) // 4) + "/>",
        "xml-elements-at-bound": "<MapData>" + lane * (fill // 2) + "</MapData>",
        "xml-one-4MiB-leaf": "<MapData><a>" + "x" * (n - 30) + "</a></MapData>",
        "xml-entities": "<MapData><a>" + "&amp;" * ((n - 30) // 5) + "</a></MapData>",
        "json-2M-values": "[" + ",".join(["0"] * ((n - 2) // 2)) + "]",
        "json-values-at-bound": '{"a": [' + ",".join(["{}"] * (fill // 2)) + "]}",
        "json-deep-4MiB": "[" * (n // 2) + "]" * (n // 2),
        "json-one-4MiB-string": '{"a": "' + "x" * (n - 10) + '"}',
        "json-escapes": '{"a": "' + '\\"' * ((n - 10) // 2) + '"}',
        "json-big-numbers": "[" + ",".join(["9" * 4000] * (n // 4001)) + "]",
    }
