"""The typed values of the conformance vectors and their JSON encoding (pure).

A vector file is one :class:`VectorFile` per area (``timemark``, ``geometry``,
``lanematch``, ``rlvw``, ``glosa``, ``scenarios``): a :class:`Provenance` header, a table of output
fields (:class:`FieldSpec`: unit and how "not applicable" is written), the MAPs its cases
refer to, and the :class:`VectorCase` list. ``docs/porting.md`` describes the format for
implementers; this module is its definition. The cases of a function in
:data:`PER_FIX_FUNCTIONS` (``evaluate``, the scenario vectors) are streams whose every
output field is a list with one entry per fix.

JSON encoding of numbers. JSON has no infinity or NaN: ``math.inf`` is written as the
string ``"inf"``, ``-math.inf`` as ``"-inf"`` and NaN (only ever an invalid input) as
``"nan"``. An input that is ``None`` in Python is ``null``. An output that does not apply
is ``-1`` (the paper's display convention) where the quantity is never negative (speeds,
distances, ids, indices, UNIX times, lists), and ``null`` where -1 is itself a possible
value (signed times, lateral offset, heading error); :attr:`FieldSpec.not_applicable`
says which, for every output field.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from typing import Final, Literal, TypeAlias, final

from glosa_core.errors import InvalidInputError

__all__ = [
    "ERROR_INVALID_INPUT",
    "PER_FIX_FUNCTIONS",
    "RESULTS_FORMAT",
    "VECTOR_FORMAT",
    "VECTOR_FORMAT_VERSION",
    "FieldSpec",
    "JsonObject",
    "JsonValue",
    "Provenance",
    "VectorCase",
    "VectorFile",
    "check_keys",
    "decode_float",
    "encode_float",
    "json_text",
    "vector_file_from_json",
]

JsonValue: TypeAlias = bool | int | float | str | list["JsonValue"] | dict[str, "JsonValue"] | None
JsonObject: TypeAlias = dict[str, JsonValue]

VECTOR_FORMAT: Final = "glosa-core-vectors"
RESULTS_FORMAT: Final = "glosa-core-vector-results"
VECTOR_FORMAT_VERSION: Final = 1
ERROR_INVALID_INPUT: Final = "invalid-input"
"""The ``error`` output of a case whose inputs the function must refuse."""
PER_FIX_FUNCTIONS: Final = frozenset({"evaluate"})
"""Functions whose cases are streams: every output field is a list, one entry per fix
(``docs/porting.md``, "Scenario vectors"); the checker compares them fix by fix."""

NotApplicable: TypeAlias = Literal[-1] | None


def json_text(doc: JsonValue) -> str:
    """``doc`` as the vector files write it: indented by 1, keys in insertion order, UTF-8
    characters kept, no NaN/Infinity, a final newline. SHA-256 digests are of this text.

    >>> json_text({"a": [1, "inf"]})
    '{\\n "a": [\\n  1,\\n  "inf"\\n ]\\n}\\n'
    """
    return json.dumps(doc, indent=1, ensure_ascii=False, allow_nan=False) + "\n"


def encode_float(x: float) -> float | str:
    """A float as JSON: itself, or ``"inf"``, ``"-inf"``, ``"nan"``.

    >>> encode_float(math.inf), encode_float(2.5)
    ('inf', 2.5)
    """
    if math.isnan(x):
        return "nan"
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    return x


def decode_float(name: str, value: JsonValue) -> float:
    """A JSON number, or ``"inf"``, ``"-inf"``, ``"nan"``, as a float.

    >>> decode_float("t", "inf"), decode_float("t", 3)
    (inf, 3.0)
    """
    if isinstance(value, str) and value in ("inf", "-inf", "nan"):
        return float(value)
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise InvalidInputError(name, 'a number, "inf", "-inf" or "nan"', value)
    return float(value)


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class FieldSpec:
    """One output field of a vector file: unit, meaning, and how "not applicable" is
    written (``-1`` or ``None`` = JSON ``null``)."""

    unit: str
    description: str
    not_applicable: NotApplicable = None

    def __post_init__(self) -> None:
        if self.not_applicable not in (-1, None):
            raise InvalidInputError("not_applicable", "-1 or None", self.not_applicable)

    def to_json(self) -> JsonObject:
        return {
            "unit": self.unit,
            "description": self.description,
            "not_applicable": self.not_applicable,
        }


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class Provenance:
    """Where a vector file comes from. ``generated_on`` is passed in (an ISO date), never
    read from a clock by the generator."""

    format_version: int
    glosa_core_version: str
    numpy_version: str
    pyproj_version: str
    proj_version: str
    j2735_editions: tuple[str, ...]
    generated_on: str

    def __post_init__(self) -> None:
        if self.format_version != VECTOR_FORMAT_VERSION:
            raise InvalidInputError(
                "format_version", str(VECTOR_FORMAT_VERSION), self.format_version
            )

    def to_json(self) -> JsonObject:
        return {
            "format": VECTOR_FORMAT,
            "format_version": self.format_version,
            "glosa_core_version": self.glosa_core_version,
            "numpy_version": self.numpy_version,
            "pyproj_version": self.pyproj_version,
            "proj_version": self.proj_version,
            "j2735_editions": list(self.j2735_editions),
            "generated_on": self.generated_on,
        }


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class VectorCase:
    """One conformance case: call ``function`` with ``inputs``, expect ``expected``
    within ``tolerance`` (absolute, per output field; 0 = exact)."""

    id: str
    description: str
    function: str
    inputs: JsonObject
    expected: JsonObject
    tolerance: dict[str, float] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not self.id or any(c.isspace() for c in self.id):
            raise InvalidInputError("id", "a non-empty id without spaces", self.id)
        if "\n" in self.description or not self.description:
            raise InvalidInputError("description", "one non-empty line", self.description)
        if set(self.tolerance) != set(self.expected):
            raise InvalidInputError(
                "tolerance", f"one entry per expected field {sorted(self.expected)}", self.id
            )
        for name, tol in self.tolerance.items():
            if not (math.isfinite(tol) and tol >= 0.0):
                raise InvalidInputError(f"tolerance[{name}]", "finite and >= 0", tol)

    def to_json(self) -> JsonObject:
        return {
            "id": self.id,
            "description": self.description,
            "function": self.function,
            "inputs": self.inputs,
            "expected": self.expected,
            "tolerance": dict(self.tolerance),
        }


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class VectorFile:
    """The vectors of one area."""

    area: str
    provenance: Provenance
    fields: dict[str, FieldSpec]
    maps: JsonObject
    cases: tuple[VectorCase, ...]

    def __post_init__(self) -> None:
        ids = [c.id for c in self.cases]
        if len(set(ids)) != len(ids):
            dup = next(i for i in ids if ids.count(i) > 1)
            raise InvalidInputError("cases", "unique ids", dup)
        for case in self.cases:
            unknown = set(case.expected) - set(self.fields)
            if unknown:
                raise InvalidInputError("expected", f"fields of {self.area}", sorted(unknown))

    @property
    def file_name(self) -> str:
        """``<area>.v<format version>.json``."""
        return f"{self.area}.v{self.provenance.format_version}.json"

    def to_json(self) -> JsonObject:
        return {
            "provenance": self.provenance.to_json(),
            "area": self.area,
            "fields": {name: spec.to_json() for name, spec in self.fields.items()},
            "maps": self.maps,
            "cases": [c.to_json() for c in self.cases],
        }


def _obj(path: str, value: JsonValue) -> JsonObject:
    if not isinstance(value, dict):
        raise InvalidInputError(path, "a JSON object", value)
    return value


def _str(path: str, value: JsonValue) -> str:
    if not isinstance(value, str):
        raise InvalidInputError(path, "a string", value)
    return value


def check_keys(path: str, obj: JsonObject, allowed: frozenset[str] | set[str]) -> None:
    """Refuse an object whose keys are not exactly ``allowed`` (strict reading: an unknown
    key is a typo or another format, a missing one an incomplete file).

    >>> try:
    ...     check_keys("cases[0]", {"id": "x", "idd": 1}, {"id"})
    ... except InvalidInputError as exc:
    ...     print(exc)
    cases[0] must be only the keys ['id'] (unknown: ['idd']), got ['id', 'idd']
    """
    keys = set(obj)
    if keys != set(allowed):
        unknown, missing = sorted(keys - set(allowed)), sorted(set(allowed) - keys)
        what = f"unknown: {unknown}" if unknown else f"missing: {missing}"
        raise InvalidInputError(path, f"only the keys {sorted(allowed)} ({what})", sorted(keys))


_TOP_KEYS: Final = frozenset({"provenance", "area", "fields", "maps", "cases"})
_PROVENANCE_KEYS: Final = frozenset(
    {
        "format",
        "format_version",
        "glosa_core_version",
        "numpy_version",
        "pyproj_version",
        "proj_version",
        "j2735_editions",
        "generated_on",
    }
)
_FIELD_KEYS: Final = frozenset({"unit", "description", "not_applicable"})
_CASE_KEYS: Final = frozenset({"id", "description", "function", "inputs", "expected", "tolerance"})
_OPTIONS_KEYS: Final = frozenset(
    {
        "timing",
        "use_acceleration",
        "accel_mps2",
        "decel_mps2",
        "min_advisory_speed_mps",
        "standstill_speed_mps",
        "near_line_m",
    }
)


def _check_inputs(path: str, function: str, inputs: JsonObject) -> None:
    from glosa_core.vectors.schema import FUNCTION_INPUTS

    names = FUNCTION_INPUTS.get(function)
    if names is None:
        raise InvalidInputError(f"{path}.function", f"one of {sorted(FUNCTION_INPUTS)}", function)
    check_keys(f"{path}.inputs", inputs, frozenset(names))
    if function in PER_FIX_FUNCTIONS:
        from glosa_core.vectors.replay import check_scenario_inputs

        check_scenario_inputs(f"{path}.inputs", inputs)
    if "options" in inputs:
        check_keys(f"{path}.inputs.options", _obj(f"{path}.inputs.options", inputs["options"]),
                   _OPTIONS_KEYS)  # fmt: skip


def _check_map(path: str, raw: JsonValue) -> None:
    from glosa_core.vectors.schema import MAP_KEYS

    m = _obj(path, raw)
    check_keys(path, m, MAP_KEYS["map"])
    check_keys(
        f"{path}.ref_point", _obj(f"{path}.ref_point", m["ref_point"]), MAP_KEYS["ref_point"]
    )
    lanes = m["lanes"]
    if not isinstance(lanes, list):
        raise InvalidInputError(f"{path}.lanes", "a list", lanes)
    for k, raw_lane in enumerate(lanes):
        lp = f"{path}.lanes[{k}]"
        lane = _obj(lp, raw_lane)
        check_keys(lp, lane, MAP_KEYS["lane"])
        nodes = lane["nodes"]
        for j, node in enumerate(nodes if isinstance(nodes, list) else []):
            check_keys(f"{lp}.nodes[{j}]", _obj(f"{lp}.nodes[{j}]", node), MAP_KEYS["node"])
        if lane["computed"] is not None:
            check_keys(f"{lp}.computed", _obj(f"{lp}.computed", lane["computed"]),
                       MAP_KEYS["computed"])  # fmt: skip
        conns = lane["connections"]
        for j, conn in enumerate(conns if isinstance(conns, list) else []):
            cp = f"{lp}.connections[{j}]"
            check_keys(cp, _obj(cp, conn), MAP_KEYS["connection"])


def _tolerances(path: str, value: JsonValue) -> dict[str, float]:
    return {k: decode_float(f"{path}.{k}", v) for k, v in _obj(path, value).items()}


def vector_file_from_json(doc: JsonValue) -> VectorFile:
    """Read back a vector file written by :meth:`VectorFile.to_json`.

    Reading is strict: every object must have exactly the keys of the format (the JSON
    Schema ``vectors.v1.schema.json``), case inputs exactly those of their function
    (:data:`~glosa_core.vectors.schema.FUNCTION_INPUTS`), MAPs exactly the MAP keys.

    Raises
    ------
    InvalidInputError
        For a document that is not a vector file of this format version, naming the path
        of the first wrong value or key.

    Examples
    --------
    >>> prov = Provenance(format_version=1, glosa_core_version="0.1.0", numpy_version="2",
    ...     pyproj_version="3", proj_version="9", j2735_editions=("2016",),
    ...     generated_on="2026-12-12")
    >>> f = VectorFile(area="t", provenance=prov, fields={}, maps={}, cases=())
    >>> vector_file_from_json(f.to_json()) == f
    True
    """
    top = _obj("(document)", doc)
    check_keys("(document)", top, _TOP_KEYS)
    prov = _obj("provenance", top.get("provenance"))
    check_keys("provenance", prov, _PROVENANCE_KEYS)
    if prov.get("format") != VECTOR_FORMAT:
        raise InvalidInputError("provenance.format", repr(VECTOR_FORMAT), prov.get("format"))
    version = prov.get("format_version")
    if version != VECTOR_FORMAT_VERSION:
        raise InvalidInputError("provenance.format_version", str(VECTOR_FORMAT_VERSION), version)
    editions = prov.get("j2735_editions")
    if not isinstance(editions, list):
        raise InvalidInputError("provenance.j2735_editions", "a list", editions)
    provenance = Provenance(
        format_version=VECTOR_FORMAT_VERSION,
        glosa_core_version=_str("provenance.glosa_core_version", prov.get("glosa_core_version")),
        numpy_version=_str("provenance.numpy_version", prov.get("numpy_version")),
        pyproj_version=_str("provenance.pyproj_version", prov.get("pyproj_version")),
        proj_version=_str("provenance.proj_version", prov.get("proj_version")),
        j2735_editions=tuple(_str("provenance.j2735_editions[]", e) for e in editions),
        generated_on=_str("provenance.generated_on", prov.get("generated_on")),
    )
    fields: dict[str, FieldSpec] = {}
    for name, raw in _obj("fields", top.get("fields")).items():
        spec = _obj(f"fields.{name}", raw)
        check_keys(f"fields.{name}", spec, _FIELD_KEYS)
        na = spec.get("not_applicable")
        if na != -1 and na is not None:
            raise InvalidInputError(f"fields.{name}.not_applicable", "-1 or null", na)
        fields[name] = FieldSpec(
            unit=_str(f"fields.{name}.unit", spec.get("unit")),
            description=_str(f"fields.{name}.description", spec.get("description")),
            not_applicable=-1 if na == -1 else None,
        )
    raw_cases = top.get("cases")
    if not isinstance(raw_cases, list):
        raise InvalidInputError("cases", "a list", raw_cases)
    cases = []
    for k, raw in enumerate(raw_cases):
        c = _obj(f"cases[{k}]", raw)
        check_keys(f"cases[{k}]", c, _CASE_KEYS)
        function = _str(f"cases[{k}].function", c.get("function"))
        inputs = _obj(f"cases[{k}].inputs", c.get("inputs"))
        _check_inputs(f"cases[{k}]", function, inputs)
        cases.append(
            VectorCase(
                id=_str(f"cases[{k}].id", c.get("id")),
                description=_str(f"cases[{k}].description", c.get("description")),
                function=function,
                inputs=inputs,
                expected=_obj(f"cases[{k}].expected", c.get("expected")),
                tolerance=_tolerances(f"cases[{k}].tolerance", c.get("tolerance")),
            )
        )
    maps = _obj("maps", top.get("maps"))
    for name, raw_map in maps.items():
        _check_map(f"maps.{name}", raw_map)
    return VectorFile(
        area=_str("area", top.get("area")),
        provenance=provenance,
        fields=fields,
        maps=maps,
        cases=tuple(cases),
    )
