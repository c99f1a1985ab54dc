"""Helpers shared by the reader tests: sample loading, the known XER sample defect, and a
converter from pycrate JER to asn1tools values written from the J2735 type definitions."""

from __future__ import annotations

import json
from collections.abc import Mapping
from typing import Final

from tests._samples import require_sample

XER_MAP_12110: Final = "jpo-ode__12110_MAP__uper-hex+asn1c-xer.xml"
ODE_V8_MAP_12110: Final = "jpo-ode__12110_MAP__ode-json-v8.json"
ODE_V6_MAP_12110: Final = "geojsonconverter__12110_MAP__ode-json-v6.json"
XER_SPAT_12111: Final = "jpo-ode__12111_SPAT__uper-hex+asn1c-xer.xml"
ODE_V8_SPAT_12111: Final = "jpo-ode__12111_SPAT__ode-json-v8.json"
ODE_V6_SPAT_12111: Final = "geojsonconverter__12111_SPAT__ode-json-v6.json"
JER_MAP_156: Final = "v2x-hub__156_MAP__pycrate-jer.json"
CSV_MAPS: Final = "conflictmonitor__12108-12114_MAP__ode-json-v6__6rows.csv"
GEOJSON_ORACLE: Final = "conflictmonitor__12110_MAP__processed-geojson-latlon-oracle.json"

# The jpo-ode XER sample carries a log timestamp spliced into one leaf (line 993):
# lane index 15's LaneAttributes-Vehicle bit string. The reader refuses it; tests that
# compare forms repair it to the value the ODE v8 decode of the same UPER gives.
XER_12110_DEFECT: Final = "<vehicle>00002024-12-10T17:32:22.099782646Z 0000</vehicle>"
XER_12110_REPAIR: Final = "<vehicle>00000000</vehicle>"
XER_12110_DEFECT_PATH: Final = "intersections[0].laneSet[15].laneAttributes.laneType.vehicle"


def sample_text(name: str) -> str:
    """The text of a shared sample (skips where absent)."""
    return require_sample(name).read_text(encoding="utf-8")


def repaired_xer_map_12110() -> str:
    """The 12110 XER with its one defective leaf repaired (see XER_12110_DEFECT)."""
    text = sample_text(XER_MAP_12110)
    assert text.count(XER_12110_DEFECT) == 1
    return text.replace(XER_12110_DEFECT, XER_12110_REPAIR)


def sample_json(name: str) -> dict[str, object]:
    tree = json.loads(sample_text(name))
    assert isinstance(tree, dict)
    return tree


# J2735 BIT STRING sizes of the fields the JER sample uses (DE_LaneDirection SIZE(2),
# DE_LaneSharing SIZE(10), DE_AllowedManeuvers SIZE(12), LaneAttributes-Vehicle SIZE(8),
# the other LaneAttributes-* SIZE(16)).
_BIT_SIZES: Final = {
    "directionalUse": 2,
    "sharedWith": 10,
    "maneuvers": 12,
    "maneuver": 12,
    "vehicle": 8,
    "crosswalk": 16,
    "bikeLane": 16,
    "sidewalk": 16,
    "median": 16,
    "striping": 16,
    "trackedVehicle": 16,
    "parking": 16,
    "status": 16,
}
_CHOICES: Final = {"delta", "laneType", "nodeList", "offsetXaxis", "offsetYaxis"}  # CHOICE fields


def jer_to_asn1tools(value: object, key: str = "") -> object:
    """Convert a JER tree to asn1tools values: CHOICE -> ``(alternative, value)``,
    BIT STRING hex -> ``(bytes, nbits)``, MessageFrame value -> ``(type, body)``."""
    if isinstance(value, str) and key in _BIT_SIZES:
        return (bytes.fromhex(value), _BIT_SIZES[key])
    if isinstance(value, list):
        return [jer_to_asn1tools(v, key) for v in value]
    if isinstance(value, Mapping):
        if key in _CHOICES and len(value) == 1:
            ((alt, inner),) = value.items()
            return (alt, jer_to_asn1tools(inner, alt))
        out = {k: jer_to_asn1tools(v, k) for k, v in value.items()}
        if "messageId" in out and isinstance(out.get("value"), dict):
            out["value"] = ("MapData" if out["messageId"] == 18 else "SPAT", out["value"])
        return out
    return value
