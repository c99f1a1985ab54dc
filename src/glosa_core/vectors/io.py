"""Reading and writing vector and results files (outside the pure core: file I/O)."""

from __future__ import annotations

import json
import os
from importlib import resources
from pathlib import Path

from glosa_core.errors import InvalidInputError
from glosa_core.mapdata import MapData
from glosa_core.readers import read_map
from glosa_core.spat import Spat
from glosa_core.vectors.model import (
    RESULTS_FORMAT,
    VECTOR_FORMAT_VERSION,
    JsonObject,
    JsonValue,
    VectorFile,
    check_keys,
    json_text,
    vector_file_from_json,
)

__all__ = [
    "load_results",
    "load_results_document",
    "load_vector_files",
    "read_captures",
    "read_example_map",
    "results_document",
    "write_json",
    "write_vector_files",
]

_MAX_FILE_BYTES = 64 << 20  # vector and results files are a few hundred kB
_RESULTS_KEYS = frozenset({"format", "format_version", "implementation", "results"})


def read_example_map() -> MapData:
    """The built-in example MAP (``glosa_core/data/example_map.jer.json``)."""
    text = resources.files("glosa_core").joinpath("data", "example_map.jer.json").read_bytes()
    return read_map(text)


CAPTURE_MAP_FILE = "jpo-ode__12110_MAP__ode-json-v8.json"
CAPTURE_SPAT_FILE = "jpo-ode__12111_SPAT__ode-json-v8.json"


def read_captures(directory: str | os.PathLike[str]) -> tuple[MapData, Spat, float]:
    """The shipped 12110 MAP and 12111 SPaT captures (ODE JSON) from ``directory`` (the
    J2735 samples folder, ``vectors export --samples DIR``), with the SPaT's receive time
    (its ``odeReceivedAt``), for the scenario case built from them. They are read, never
    copied: the case embeds the values it uses."""
    from glosa_core.readers import read_message

    folder = Path(directory)
    decoded_map = read_message((folder / CAPTURE_MAP_FILE).read_bytes())
    decoded_spat = read_message((folder / CAPTURE_SPAT_FILE).read_bytes())
    if not isinstance(decoded_map.message, MapData):
        raise InvalidInputError(CAPTURE_MAP_FILE, "a MAP", decoded_map.form.value)
    if not isinstance(decoded_spat.message, Spat) or decoded_spat.received_at_unix_s is None:
        raise InvalidInputError(CAPTURE_SPAT_FILE, "a SPaT with odeReceivedAt", "other")
    return decoded_map.message, decoded_spat.message, decoded_spat.received_at_unix_s


def _read_json(path: str | os.PathLike[str]) -> JsonValue:
    with open(path, "rb") as handle:
        data = handle.read(_MAX_FILE_BYTES + 1)
    if len(data) > _MAX_FILE_BYTES:
        raise InvalidInputError(str(path), f"at most {_MAX_FILE_BYTES} bytes", "larger")
    try:
        doc: JsonValue = json.loads(data, parse_constant=_refuse_constant)
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise InvalidInputError(str(path), "a JSON document", str(exc)) from None
    except _NonStandardJsonError as exc:
        raise InvalidInputError(
            str(path), 'standard JSON (write "inf", "-inf", "nan" as strings)', exc.args[0]
        ) from None
    return doc


class _NonStandardJsonError(Exception):
    """NaN, Infinity or -Infinity in a JSON text (Python's json accepts them; JSON does not)."""


def _refuse_constant(name: str) -> JsonValue:
    raise _NonStandardJsonError(name)


def write_json(path: str | os.PathLike[str], doc: JsonValue) -> None:
    """Write ``doc`` as UTF-8 JSON (:func:`~glosa_core.vectors.model.json_text`)."""
    Path(path).write_text(json_text(doc), encoding="utf-8")


def write_vector_files(
    directory: str | os.PathLike[str], files: tuple[VectorFile, ...]
) -> list[Path]:
    """Write each file as ``<area>.v<version>.json`` into ``directory`` (created), and the
    JSON Schemas of the vector files and of the results file beside them
    (``vectors.v1.schema.json``, ``results.v1.schema.json``). Returns the vector files'
    paths."""
    from glosa_core.vectors.reference import REFERENCE_FUNCTIONS
    from glosa_core.vectors.schema import (
        RESULTS_SCHEMA_FILE,
        VECTOR_SCHEMA_FILE,
        results_schema,
        vector_file_schema,
    )

    out = Path(directory)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for f in files:
        path = out / f.file_name
        write_json(path, f.to_json())
        paths.append(path)
    areas = tuple(f.area for f in files)
    write_json(out / VECTOR_SCHEMA_FILE, vector_file_schema(tuple(REFERENCE_FUNCTIONS), areas))
    write_json(out / RESULTS_SCHEMA_FILE, results_schema())
    return paths


def load_vector_files(directory: str | os.PathLike[str]) -> tuple[VectorFile, ...]:
    """Every ``*.v<version>.json`` vector file in ``directory``, sorted by name."""
    paths = sorted(Path(directory).glob(f"*.v{VECTOR_FORMAT_VERSION}.json"))
    if not paths:
        raise InvalidInputError(
            "vectors", f"a directory with *.v{VECTOR_FORMAT_VERSION}.json files", str(directory)
        )
    return tuple(vector_file_from_json(_read_json(p)) for p in paths)


def results_document(implementation: str, results: dict[str, JsonObject]) -> JsonObject:
    """A results file: ``{"format", "format_version", "implementation", "results"}``."""
    return {
        "format": RESULTS_FORMAT,
        "format_version": VECTOR_FORMAT_VERSION,
        "implementation": implementation,
        "results": dict(results),
    }


def load_results(path: str | os.PathLike[str]) -> dict[str, JsonObject]:
    """The ``results`` mapping (case id -> outputs) of a results file."""
    return load_results_document(path)[1]


def load_results_document(path: str | os.PathLike[str]) -> tuple[str, dict[str, JsonObject]]:
    """``(implementation, results)`` of a results file, read strictly (exactly the keys
    ``format``, ``format_version``, ``implementation``, ``results``; standard JSON)."""
    doc = _read_json(path)
    if not isinstance(doc, dict) or doc.get("format") != RESULTS_FORMAT:
        raise InvalidInputError(
            "results file", f'an object with "format": "{RESULTS_FORMAT}"', str(path)
        )
    check_keys("results file", doc, _RESULTS_KEYS)
    if doc.get("format_version") != VECTOR_FORMAT_VERSION:
        raise InvalidInputError(
            "format_version", str(VECTOR_FORMAT_VERSION), doc.get("format_version")
        )
    raw = doc.get("results")
    if not isinstance(raw, dict):
        raise InvalidInputError("results", "an object: case id -> outputs", type(raw).__name__)
    out: dict[str, JsonObject] = {}
    for case_id, outputs in raw.items():
        if not isinstance(outputs, dict):
            raise InvalidInputError(f"results[{case_id}]", "an object of outputs", outputs)
        out[case_id] = outputs
    implementation = doc.get("implementation")
    if not isinstance(implementation, str):
        raise InvalidInputError("implementation", "a string", implementation)
    return implementation, out
