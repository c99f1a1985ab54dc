"""Conformance vectors: what ports and certification labs check against.

* :func:`build_vector_files` (pure) generates one :class:`VectorFile` per area
  (timemark, geometry, lanematch, rlvw, glosa, scenarios) from glosa_core itself; the
  scenario cases are streams replayed through ``evaluate``
  (:mod:`glosa_core.vectors.replay`), checked fix by fix;
* :func:`run_reference` (pure) gives glosa_core's outputs for every case, as a results
  mapping;
* :func:`check_results` (pure) compares any results mapping with the vectors and returns
  a :class:`CheckReport`; :func:`format_report` gives the lines ``vectors check`` prints,
  :func:`check_record` its ``--format json`` record, :func:`select_cases` its ``--only``;
* :mod:`glosa_core.vectors.families` holds one generator module per area,
  :mod:`glosa_core.vectors.tolerances` the bound of every quantity and
  :mod:`glosa_core.vectors.schema` the JSON Schemas the export ships;
* :mod:`glosa_core.vectors.io` reads and writes the files (the only I/O here), and
  ``glosa-core vectors export | run-reference | check`` is the command line.

The formats, tolerances and sentinels are described in ``docs/porting.md``.
"""

from glosa_core.vectors.check import (
    CheckReport,
    FieldFailure,
    check_record,
    check_results,
    format_report,
    select_cases,
)
from glosa_core.vectors.generate import AREAS, build_vector_files
from glosa_core.vectors.model import (
    ERROR_INVALID_INPUT,
    RESULTS_FORMAT,
    VECTOR_FORMAT,
    VECTOR_FORMAT_VERSION,
    FieldSpec,
    JsonObject,
    JsonValue,
    Provenance,
    VectorCase,
    VectorFile,
    vector_file_from_json,
)
from glosa_core.vectors.reference import REFERENCE_FUNCTIONS, evaluate_case, run_reference

__all__ = [
    "AREAS",
    "ERROR_INVALID_INPUT",
    "REFERENCE_FUNCTIONS",
    "RESULTS_FORMAT",
    "VECTOR_FORMAT",
    "VECTOR_FORMAT_VERSION",
    "CheckReport",
    "FieldFailure",
    "FieldSpec",
    "JsonObject",
    "JsonValue",
    "Provenance",
    "VectorCase",
    "VectorFile",
    "build_vector_files",
    "check_record",
    "check_results",
    "evaluate_case",
    "format_report",
    "run_reference",
    "select_cases",
    "vector_file_from_json",
]
