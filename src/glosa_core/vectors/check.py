"""Compare another implementation's outputs with the vectors (pure).

:func:`check_results` takes the vector files and a results mapping (case id -> outputs,
encoded as the vectors encode them) and returns a :class:`CheckReport`: one
:class:`FieldFailure` per wrong, missing or unexpected output field, and the pass and fail
counts. A case passes when every expected field matches:

* numbers within the case's tolerance for the field (absolute); ``"inf"`` / ``"-inf"``
  only equal themselves; a number is never a boolean;
* booleans, strings, integers with tolerance 0, and lists of integers, exactly;
* lists of numbers (and lists of lists) element by element with the field's tolerance;
* "not applicable": ``-1`` (``null`` accepted too) or ``null``, as the field's
  :attr:`~glosa_core.vectors.model.FieldSpec.not_applicable` says;
* ``{"error": "invalid-input"}`` where the inputs must be refused; an ``error`` output
  where none is expected is a failure, and so is an output field the file does not
  define (a misspelt name: expected ``"(absent)"``). Other fields of the file's table that
  a case does not expect are ignored.

A case missing from the results fails (field ``(case)``).
"""

from __future__ import annotations

import hashlib
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Final, final

from glosa_core.errors import InvalidInputError
from glosa_core.vectors.model import (
    PER_FIX_FUNCTIONS,
    VECTOR_FORMAT_VERSION,
    JsonObject,
    JsonValue,
    VectorFile,
    json_text,
)

__all__ = [
    "CHECK_RECORD_FORMAT",
    "CheckReport",
    "FieldFailure",
    "check_record",
    "check_results",
    "format_report",
    "select_cases",
    "vector_set_digest",
]

_MISSING: Final = "(missing)"
_ABSENT: Final = "(absent)"


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class FieldFailure:
    """One output field that does not match. ``expected`` and ``got`` are JSON values, or
    ``"(missing)"`` / ``"(absent)"``."""

    case_id: str
    field: str
    expected: JsonValue
    got: JsonValue
    tolerance: float
    fix_index: int | None = None
    """For a scenario case (a per-fix function), the index of the fix; else ``None``."""


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class CheckReport:
    """Result of :func:`check_results`."""

    passed: int
    failed: int
    failures: tuple[FieldFailure, ...]
    unknown_ids: tuple[str, ...]

    @property
    def ok(self) -> bool:
        """True when no case failed."""
        return self.failed == 0

    @property
    def failed_ids(self) -> tuple[str, ...]:
        """The failing case ids, each once, in vector order."""
        return tuple(dict.fromkeys(f.case_id for f in self.failures))


def _as_number(value: JsonValue) -> float | None:
    if isinstance(value, bool):
        return None
    if isinstance(value, int | float):
        return float(value)
    if value in ("inf", "-inf"):
        return float(value)
    return None


def _matches(expected: JsonValue, got: JsonValue, tol: float) -> bool:
    if isinstance(expected, list):
        return (
            isinstance(got, list)
            and len(got) == len(expected)
            and all(_matches(e, g, tol) for e, g in zip(expected, got, strict=True))
        )
    if isinstance(expected, bool) or expected is None or isinstance(expected, dict):
        return type(got) is type(expected) and got == expected
    e = _as_number(expected)
    if e is None:  # a plain string (enum value, "nan" never appears in outputs)
        return isinstance(got, str) and got == expected
    g = _as_number(got)
    if g is None:
        return False
    if math.isinf(e) or math.isinf(g):
        return e == g
    return abs(g - e) <= tol


def _check_case(
    case_id: str,
    expected: JsonObject,
    tolerance: Mapping[str, float],
    got: JsonObject,
    minus_one_fields: frozenset[str],
    known_fields: frozenset[str],
) -> list[FieldFailure]:
    out = []
    names = list(expected)
    if "error" in got and "error" not in expected:
        names.append("error")
    names.extend(sorted(n for n in got if n not in known_fields and n not in expected))
    for name in names:
        tol = tolerance.get(name, 0.0)
        exp: JsonValue = expected.get(name, _ABSENT)
        value: JsonValue = got.get(name, _MISSING)
        if name in minus_one_fields and exp == -1 and value is None:
            continue  # "not applicable" may be written null as well as -1
        if name not in expected or not _matches(exp, value, tol):
            out.append(
                FieldFailure(case_id=case_id, field=name, expected=exp, got=value, tolerance=tol)
            )
    return out


def _check_per_fix(
    case_id: str,
    expected: JsonObject,
    tolerance: Mapping[str, float],
    got: JsonObject,
    minus_one_fields: frozenset[str],
    known_fields: frozenset[str],
) -> list[FieldFailure]:
    """A scenario case: every field a list, one entry per fix, compared fix by fix (the
    first failing fix of each field is reported, with its index)."""
    out = []
    names = list(expected)
    if "error" in got and "error" not in expected:
        names.append("error")
    names.extend(sorted(n for n in got if n not in known_fields and n not in expected))
    for name in names:
        tol = tolerance.get(name, 0.0)
        exp: JsonValue = expected.get(name, _ABSENT)
        value: JsonValue = got.get(name, _MISSING)
        if not isinstance(exp, list) or not isinstance(value, list):
            if not _matches(exp, value, tol) or name not in expected:
                out.append(FieldFailure(case_id=case_id, field=name, expected=exp, got=value,
                                        tolerance=tol))  # fmt: skip
            continue
        for k in range(max(len(exp), len(value))):
            e: JsonValue = exp[k] if k < len(exp) else _ABSENT
            g: JsonValue = value[k] if k < len(value) else _MISSING
            if name in minus_one_fields and e == -1 and g is None:
                continue
            if k >= len(exp) or k >= len(value) or not _matches(e, g, tol):
                out.append(FieldFailure(case_id=case_id, field=name, expected=e, got=g,
                                        tolerance=tol, fix_index=k))  # fmt: skip
                break
    return out


def check_results(files: tuple[VectorFile, ...], results: Mapping[str, JsonObject]) -> CheckReport:
    """Check ``results`` (case id -> outputs) against every case of ``files``.

    Examples
    --------
    >>> from glosa_core.vectors.model import FieldSpec, Provenance, VectorCase, VectorFile
    >>> prov = Provenance(format_version=1, glosa_core_version="0", numpy_version="0",
    ...     pyproj_version="0", proj_version="0", j2735_editions=("2016",),
    ...     generated_on="2026-12-12")
    >>> case = VectorCase(id="t.x.a", description="d", function="x", inputs={},
    ...     expected={"time_s": 2.0}, tolerance={"time_s": 1e-6})
    >>> f = VectorFile(area="t", provenance=prov, maps={}, cases=(case,),
    ...     fields={"time_s": FieldSpec(unit="s", description="d")})
    >>> check_results((f,), {"t.x.a": {"time_s": 2.0000004}}).ok
    True
    >>> check_results((f,), {"t.x.a": {"time_s": 2.1}}).failures[0].field
    'time_s'
    """
    failures: list[FieldFailure] = []
    passed = failed = 0
    known: set[str] = set()
    for f in files:
        minus_one = frozenset(n for n, s in f.fields.items() if s.not_applicable == -1)
        known_fields = frozenset(f.fields)
        for case in f.cases:
            known.add(case.id)
            got = results.get(case.id)
            if got is None:
                failures.append(
                    FieldFailure(
                        case_id=case.id,
                        field="(case)",
                        expected="present",
                        got=_MISSING,
                        tolerance=0.0,
                    )
                )
                failed += 1
                continue
            check = _check_per_fix if case.function in PER_FIX_FUNCTIONS else _check_case
            case_failures = check(
                case.id, case.expected, case.tolerance, got, minus_one, known_fields
            )
            failures.extend(case_failures)
            if case_failures:
                failed += 1
            else:
                passed += 1
    unknown = tuple(sorted(set(results) - known))
    return CheckReport(passed=passed, failed=failed, failures=tuple(failures), unknown_ids=unknown)


def _show(value: JsonValue) -> str:
    if isinstance(value, str):
        return value if value in (_MISSING, _ABSENT) else f'"{value}"'
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    return repr(value)


def format_report(report: CheckReport) -> list[str]:
    """The lines ``vectors check`` prints: one per failing field, then the summary
    ``N passed, M failed``.

    Each failure line reads ``FAIL <case id> <field>: expected <e>, got <g>, tolerance
    <t>``; for a scenario case ``FAIL <case id> fix <k> <field>: ...`` (the first fix at
    which that field differs).

    Examples
    --------
    >>> r = CheckReport(passed=4, failed=1, unknown_ids=(), failures=(FieldFailure(
    ...     case_id="rlvw.rlvw_warning.r3-red-warn", field="warning", expected=True,
    ...     got=False, tolerance=0.0),))
    >>> print("\\n".join(format_report(r)))
    FAIL rlvw.rlvw_warning.r3-red-warn warning: expected true, got false, tolerance 0.0
    4 passed, 1 failed
    """
    lines = [
        f"FAIL {f.case_id} {'' if f.fix_index is None else f'fix {f.fix_index} '}{f.field}:"
        f" expected {_show(f.expected)}, got {_show(f.got)}, tolerance {f.tolerance!r}"
        for f in report.failures
    ]
    if report.unknown_ids:
        lines.append(f"note: {len(report.unknown_ids)} result(s) for unknown case ids ignored")
    lines.append(f"{report.passed} passed, {report.failed} failed")
    return lines


def select_cases(files: tuple[VectorFile, ...], only: Sequence[str]) -> tuple[VectorFile, ...]:
    """Narrow ``files`` to what ``only`` names: a file (``rlvw.v1.json`` or its area
    ``rlvw``) keeps all its cases, a function (``glosa_band``) its cases in any file. An
    empty ``only`` keeps everything; files left without cases are dropped.

    Raises
    ------
    InvalidInputError
        For a name that is neither a file, an area nor a function of ``files``.

    Examples
    --------
    >>> from glosa_core.vectors.generate import build_vector_files
    >>> from glosa_core.vectors.io import read_example_map
    >>> files = build_vector_files(generated_on="2026-12-12", example_map=read_example_map())
    >>> [(f.area, len(f.cases)) for f in select_cases(files, ["glosa_band", "rlvw"])]
    [('rlvw', 63), ('glosa', 10)]
    """
    if not only:
        return files
    whole = {f.file_name for f in files} | {f.area for f in files}
    functions = {c.function for f in files for c in f.cases}
    unknown = sorted(set(only) - whole - functions)
    if unknown:
        allowed = f"a file {sorted(f.file_name for f in files)} or function {sorted(functions)}"
        raise InvalidInputError("--only", allowed, unknown)
    out = []
    for f in files:
        if f.file_name in only or f.area in only:
            out.append(f)
            continue
        cases = tuple(c for c in f.cases if c.function in only)
        if cases:
            out.append(replace(f, cases=cases))
    return tuple(out)


def vector_set_digest(files: tuple[VectorFile, ...]) -> tuple[str, dict[str, str]]:
    """SHA-256 (hex) of the vector set and of each file, over the text ``export`` writes
    (:func:`~glosa_core.vectors.model.json_text`): the set's digest is of the files' texts
    concatenated in file-name order."""
    texts = {f.file_name: json_text(f.to_json()).encode("utf-8") for f in files}
    per_file = {name: hashlib.sha256(text).hexdigest() for name, text in sorted(texts.items())}
    whole = hashlib.sha256(b"".join(texts[name] for name in sorted(texts))).hexdigest()
    return whole, per_file


CHECK_RECORD_FORMAT: Final = "glosa-core-vector-check"


def check_record(
    files: tuple[VectorFile, ...],
    report: CheckReport,
    *,
    implementation: str,
    only: Sequence[str] = (),
    vector_set: tuple[VectorFile, ...] | None = None,
) -> JsonObject:
    """The machine-readable record of a check (``vectors check --format json``).

    Keys: ``format``, ``format_version``, ``implementation`` (from the results file),
    ``vector_set`` (``glosa_core_version``, ``format_version``, ``generated_on``,
    ``sha256`` and per-file ``files``), ``only``, ``ok``, ``passed``, ``failed``,
    ``counts`` (``files`` and ``functions``: ``cases``, ``passed``, ``failed`` each),
    ``failures`` (``case_id``, ``file``, ``function``, ``field``, ``fix_index`` (only in
    the failures of scenario cases: the fix), ``expected``, ``got``, ``tolerance``) and
    ``unknown_ids``. ``files`` are the checked files (after :func:`select_cases`);
    ``vector_set`` the whole set they come from, whose digests the record gives (default
    ``files``).
    """
    where = {c.id: (f.file_name, c.function) for f in files for c in f.cases}
    failed = set(report.failed_ids)
    by_file: dict[str, dict[str, int]] = {}
    by_function: dict[str, dict[str, int]] = {}
    for f in files:
        for c in f.cases:
            for table, key in ((by_file, f.file_name), (by_function, c.function)):
                row = table.setdefault(key, {"cases": 0, "passed": 0, "failed": 0})
                row["cases"] += 1
                row["failed" if c.id in failed else "passed"] += 1
    whole = files if vector_set is None else vector_set
    digest, per_file = vector_set_digest(whole)
    first = whole[0].provenance if whole else None
    counts: JsonObject = {
        "files": {k: dict(v) for k, v in by_file.items()},
        "functions": {k: dict(v) for k, v in by_function.items()},
    }
    failures: list[JsonValue] = []
    for x in report.failures:
        entry: JsonObject = {
            "case_id": x.case_id,
            "file": where[x.case_id][0],
            "function": where[x.case_id][1],
            "field": x.field,
        }
        if x.fix_index is not None:
            entry["fix_index"] = x.fix_index
        entry.update({"expected": x.expected, "got": x.got, "tolerance": x.tolerance})
        failures.append(entry)
    return {
        "format": CHECK_RECORD_FORMAT,
        "format_version": VECTOR_FORMAT_VERSION,
        "implementation": implementation,
        "vector_set": {
            "glosa_core_version": None if first is None else first.glosa_core_version,
            "format_version": VECTOR_FORMAT_VERSION,
            "generated_on": None if first is None else first.generated_on,
            "sha256": digest,
            "files": [{"file": name, "sha256": h} for name, h in per_file.items()],
        },
        "only": list(only),
        "ok": report.ok,
        "passed": report.passed,
        "failed": report.failed,
        "counts": counts,
        "failures": failures,
        "unknown_ids": list(report.unknown_ids),
    }
