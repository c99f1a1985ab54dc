"""The vector format for labs (issue 15, item 6): the shipped JSON Schemas, strict reading,
``vectors check --format json`` and ``--only``, and counts in the docs that match the export.
"""

from __future__ import annotations

import hashlib
import json
import re
import subprocess
import sys
from functools import cache
from pathlib import Path
from typing import Final

import pytest

from glosa_core.errors import InvalidInputError
from glosa_core.vectors import (
    REFERENCE_FUNCTIONS,
    JsonObject,
    JsonValue,
    VectorFile,
    build_vector_files,
    check_results,
    run_reference,
    vector_file_from_json,
)
from glosa_core.vectors.check import check_record, select_cases
from glosa_core.vectors.io import (
    load_results,
    load_vector_files,
    read_example_map,
    results_document,
    write_json,
    write_vector_files,
)
from glosa_core.vectors.schema import (
    FUNCTION_INPUTS,
    RESULTS_SCHEMA_FILE,
    VECTOR_SCHEMA_FILE,
)

_REPO: Final = Path(__file__).resolve().parents[1]
_DATE: Final = "2026-12-12"


@cache
def _files() -> tuple[VectorFile, ...]:
    return build_vector_files(generated_on=_DATE, example_map=read_example_map())


@cache
def _exported() -> Path:
    import tempfile

    out = Path(tempfile.mkdtemp(prefix="glosa-vectors-"))
    write_vector_files(out, _files())
    write_json(out / "results.json", results_document("glosa_core", run_reference(_files())))
    return out


def _cli(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "glosa_core", "vectors", *args],
        capture_output=True,
        text=True,
        check=False,
        cwd=_REPO,
    )


# ---------------------------------------------------------------------------------------
# A small validator for the JSON Schema keywords the shipped schemas use
# ---------------------------------------------------------------------------------------


def _resolve(root: JsonObject, ref: str) -> JsonObject:
    assert ref.startswith("#/$defs/")
    defs = root["$defs"]
    assert isinstance(defs, dict)
    out = defs[ref.removeprefix("#/$defs/")]
    assert isinstance(out, dict)
    return out


def _type_ok(name: str, value: JsonValue) -> bool:
    checks = {
        "object": isinstance(value, dict),
        "array": isinstance(value, list),
        "string": isinstance(value, str),
        "boolean": isinstance(value, bool),
        "null": value is None,
        "integer": isinstance(value, int) and not isinstance(value, bool),
        "number": isinstance(value, int | float) and not isinstance(value, bool),
    }
    return checks[name]


def _errors(root: JsonObject, schema: JsonValue, value: JsonValue, path: str) -> list[str]:
    """Violations of ``schema`` by ``value`` (the keywords of glosa_core's schemas only)."""
    assert isinstance(schema, dict)
    out: list[str] = []
    known = {"$schema", "$id", "title", "description", "$defs", "type", "enum", "const",
             "properties", "required", "additionalProperties", "items", "anyOf", "allOf",
             "if", "then", "$ref", "minimum", "pattern"}  # fmt: skip
    assert set(schema) <= known, sorted(set(schema) - known)
    if "$ref" in schema:
        ref = schema["$ref"]
        assert isinstance(ref, str)
        out += _errors(root, _resolve(root, ref), value, path)
    if "type" in schema:
        types = schema["type"]
        names = types if isinstance(types, list) else [types]
        if not any(isinstance(t, str) and _type_ok(t, value) for t in names):
            out.append(f"{path}: not {types}")
            return out
    if "enum" in schema:
        enum = schema["enum"]
        assert isinstance(enum, list)
        if not any(type(value) is type(e) and value == e for e in enum):
            out.append(f"{path}: {value!r} not in {enum}")
    if "const" in schema and not (
        type(value) is type(schema["const"]) and value == schema["const"]
    ):
        out.append(f"{path}: {value!r} != {schema['const']!r}")
    if "minimum" in schema and isinstance(value, int | float):
        minimum = schema["minimum"]
        assert isinstance(minimum, int | float)
        if value < minimum:
            out.append(f"{path}: {value} < {minimum}")
    if "pattern" in schema and isinstance(value, str):
        pattern = schema["pattern"]
        assert isinstance(pattern, str)
        if re.search(pattern, value) is None:
            out.append(f"{path}: {value!r} does not match {pattern}")
    if "anyOf" in schema:
        alternatives = schema["anyOf"]
        assert isinstance(alternatives, list)
        if all(_errors(root, alt, value, path) for alt in alternatives):
            out.append(f"{path}: matches none of anyOf")
    rules = schema.get("allOf", [])
    assert isinstance(rules, list)
    for rule in rules:
        out += _errors(root, rule, value, path)
    if "if" in schema and not _errors(root, schema["if"], value, path):
        out += _errors(root, schema["then"], value, path)
    if isinstance(value, dict):
        props = schema.get("properties", {})
        assert isinstance(props, dict)
        required = schema.get("required", [])
        assert isinstance(required, list)
        out += [f"{path}: missing {r}" for r in required if r not in value]
        extra = schema.get("additionalProperties", True)
        for k, v in value.items():
            if k in props:
                out += _errors(root, props[k], v, f"{path}.{k}")
            elif extra is False:
                out.append(f"{path}: unknown key {k}")
            elif isinstance(extra, dict):
                out += _errors(root, extra, v, f"{path}.{k}")
    if isinstance(value, list) and "items" in schema:
        for j, item in enumerate(value):
            out += _errors(root, schema["items"], item, f"{path}[{j}]")
    return out


def _schema(name: str) -> JsonObject:
    doc = json.loads((_exported() / name).read_text(encoding="utf-8"))
    assert isinstance(doc, dict)
    return doc


def test_export_ships_both_schemas() -> None:
    names = {p.name for p in _exported().iterdir()}
    assert {VECTOR_SCHEMA_FILE, RESULTS_SCHEMA_FILE} <= names
    assert _schema(VECTOR_SCHEMA_FILE)["$schema"] == (
        "https://json-schema.org/draft/2020-12/schema"
    )


@pytest.mark.parametrize("area", ["timemark", "geometry", "lanematch", "rlvw", "glosa"])
def test_every_exported_vector_file_is_valid_against_the_shipped_schema(area: str) -> None:
    schema = _schema(VECTOR_SCHEMA_FILE)
    doc = json.loads((_exported() / f"{area}.v1.json").read_text(encoding="utf-8"))
    assert _errors(schema, schema, doc, area) == []


def test_the_reference_results_file_is_valid_against_the_shipped_schema() -> None:
    schema = _schema(RESULTS_SCHEMA_FILE)
    doc = json.loads((_exported() / "results.json").read_text(encoding="utf-8"))
    assert _errors(schema, schema, doc, "results") == []


def test_the_schema_validator_rejects_what_the_strict_reader_rejects() -> None:
    """The validator above can fail: an unknown key, a wrong type, a non-number string."""
    schema = _schema(VECTOR_SCHEMA_FILE)
    doc = json.loads((_exported() / "rlvw.v1.json").read_text(encoding="utf-8"))
    doc["cases"][0]["inputs"]["speed"] = 1.0
    doc["cases"][1]["inputs"]["distance_m"] = "far"
    doc["cases"][2]["tolerance"]["warning"] = -1.0
    errors = _errors(schema, schema, doc, "rlvw")
    assert any("unknown key speed" in e for e in errors)
    assert any("cases[1].inputs.distance_m" in e for e in errors)
    assert any("cases[2].tolerance.warning" in e for e in errors)


def test_schema_inputs_are_every_functions_inputs() -> None:
    assert set(FUNCTION_INPUTS) == set(REFERENCE_FUNCTIONS)
    for f in _files():
        for c in f.cases:
            assert set(c.inputs) == set(FUNCTION_INPUTS[c.function]), c.id


# ---------------------------------------------------------------------------------------
# Strict reading
# ---------------------------------------------------------------------------------------


def _doc(area: str) -> JsonObject:
    doc = json.loads((_exported() / f"{area}.v1.json").read_text(encoding="utf-8"))
    assert isinstance(doc, dict)
    return doc


@pytest.mark.parametrize(
    ("edit", "path"),
    [
        (lambda d: d.update(extra=1), "(document)"),
        (lambda d: d["provenance"].update(tool="x"), "provenance"),
        (lambda d: d["cases"][3].update(note="x"), "cases[3]"),
        (lambda d: d["cases"][3]["inputs"].update(speed=1.0), "cases[3].inputs"),
        (lambda d: d["cases"][3]["inputs"].pop("distance_m"), "cases[3].inputs"),
        (lambda d: d["fields"]["status"].update(unit2="m"), "fields.status"),
        (lambda d: d["maps"]["synthetic"]["lanes"][0].update(width=1), "maps.synthetic.lanes[0]"),
        (
            lambda d: d["maps"]["synthetic"]["lanes"][0]["nodes"][0].update(z_cm=1),
            "maps.synthetic.lanes[0].nodes[0]",
        ),
    ],
)
def test_strict_reader_refuses_unknown_and_missing_keys_naming_the_path(
    edit: object, path: str
) -> None:
    area = "geometry" if "fields.status" in path or "maps" in path else "rlvw"
    doc = _doc(area)
    assert callable(edit)
    edit(doc)
    with pytest.raises(InvalidInputError, match=re.escape(path)):
        vector_file_from_json(doc)


def test_non_standard_infinity_in_a_vector_file_is_refused_with_a_message(tmp_path: Path) -> None:
    text = (_exported() / "rlvw.v1.json").read_text(encoding="utf-8")
    bad = text.replace('"distance_m": 100.0', '"distance_m": Infinity', 1)
    assert bad != text
    (tmp_path / "rlvw.v1.json").write_text(bad, encoding="utf-8")
    with pytest.raises(InvalidInputError, match=r'standard JSON .*"inf".*Infinity'):
        load_vector_files(tmp_path)
    done = _cli("check", str(_exported() / "results.json"), "--vectors", str(tmp_path))
    assert done.returncode == 2
    assert "Infinity" in done.stderr


def test_nan_in_a_results_file_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "r.json"
    path.write_text(
        '{"format": "glosa-core-vector-results", "format_version": 1, "implementation": "x",'
        ' "results": {"a": {"warning": NaN}}}',
        encoding="utf-8",
    )
    with pytest.raises(InvalidInputError, match="NaN"):
        load_results(path)


def test_results_file_with_an_unknown_key_is_refused(tmp_path: Path) -> None:
    doc = json.loads((_exported() / "results.json").read_text(encoding="utf-8"))
    doc["comment"] = "x"
    path = tmp_path / "r.json"
    path.write_text(json.dumps(doc), encoding="utf-8")
    with pytest.raises(InvalidInputError, match="comment"):
        load_results(path)


def test_an_output_field_the_file_does_not_define_fails_the_case() -> None:
    results = dict(run_reference(_files()))
    results["rlvw.rlvw_warning.r3-red-warn"] = {"warning": True, "warnig": True}
    report = check_results(_files(), results)
    assert report.failed_ids == ("rlvw.rlvw_warning.r3-red-warn",)
    assert report.failures[0].field == "warnig"


# ---------------------------------------------------------------------------------------
# --format json and --only
# ---------------------------------------------------------------------------------------


def test_check_json_record_names_implementation_set_counts_and_each_failure(
    tmp_path: Path,
) -> None:
    doc = json.loads((_exported() / "results.json").read_text(encoding="utf-8"))
    doc["implementation"] = "my-obu 2.3 (C)"
    doc["results"]["rlvw.rlvw_warning.r3-red-warn"] = {"warning": False}
    doc["results"]["glosa.glosa_band.constant"]["min_speed_mps"] = 5.5
    res = tmp_path / "r.json"
    res.write_text(json.dumps(doc), encoding="utf-8")
    done = _cli("check", str(res), "--vectors", str(_exported()), "--format", "json")
    assert done.returncode == 1, done.stderr
    record = json.loads(done.stdout)
    assert record["format"] == "glosa-core-vector-check"
    assert record["implementation"] == "my-obu 2.3 (C)"
    total = sum(len(f.cases) for f in _files())
    assert (record["passed"], record["failed"], record["ok"]) == (total - 2, 2, False)
    digests = {e["file"]: e["sha256"] for e in record["vector_set"]["files"]}
    for f in _files():
        data = (_exported() / f.file_name).read_bytes()
        assert digests[f.file_name] == hashlib.sha256(data).hexdigest()
    whole = b"".join((_exported() / n).read_bytes() for n in sorted(digests))
    assert record["vector_set"]["sha256"] == hashlib.sha256(whole).hexdigest()
    assert record["vector_set"]["glosa_core_version"] == _files()[0].provenance.glosa_core_version
    assert record["counts"]["files"]["rlvw.v1.json"] == {"cases": 63, "passed": 62, "failed": 1}
    assert record["counts"]["functions"]["glosa_band"]["failed"] == 1
    assert sum(v["cases"] for v in record["counts"]["functions"].values()) == total
    failure = next(x for x in record["failures"] if x["function"] == "glosa_band")
    assert failure == {
        "case_id": "glosa.glosa_band.constant",
        "file": "glosa.v1.json",
        "function": "glosa_band",
        "field": "min_speed_mps",
        "expected": 5.0,
        "got": 5.5,
        "tolerance": 1e-9,
    }


def test_only_narrows_a_check_to_files_and_functions() -> None:
    res = str(_exported() / "results.json")
    done = _cli("check", res, "--vectors", str(_exported()), "--only", "glosa_band")
    assert (done.returncode, done.stdout.splitlines()) == (0, ["10 passed, 0 failed"])
    done = _cli("check", res, "--only", "rlvw.v1.json", "--only", "time_mark_seconds")
    assert (done.returncode, done.stdout.splitlines()) == (0, ["88 passed, 0 failed"])
    done = _cli("check", res, "--only", "no_such_function")
    assert done.returncode == 2
    assert "--only must be a file" in done.stderr


def test_select_cases_keeps_whole_files_and_function_cases() -> None:
    picked = select_cases(_files(), ["rlvw", "seconds_since"])
    assert [(f.area, len(f.cases)) for f in picked] == [("timemark", 13), ("rlvw", 63)]
    with pytest.raises(InvalidInputError, match="--only"):
        select_cases(_files(), ["rlvw.v2.json"])


def test_check_record_of_a_passing_run_has_no_failures() -> None:
    report = check_results(_files(), run_reference(_files()))
    record = check_record(_files(), report, implementation="glosa_core")
    assert (record["ok"], record["failures"], record["failed"]) == (True, [], 0)


# ---------------------------------------------------------------------------------------
# Counts in the docs match the export
# ---------------------------------------------------------------------------------------


def test_changelog_unreleased_counts_are_the_exported_counts() -> None:
    text = (_REPO / "CHANGELOG.md").read_text(encoding="utf-8")
    unreleased = text.split("## Unreleased", 1)[1].split("\n## ", 1)[0]
    m = re.search(r"Counts: ([^.]*)\.", unreleased.replace("\n  ", " "))
    assert m is not None
    written = {area: int(n) for area, n in re.findall(r"(\w+) (\d+)", m.group(1))}
    assert written == {f.area: len(f.cases) for f in _files()}
