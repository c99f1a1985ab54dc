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
  where none is expected is a failure.

A case missing from the results fails (field ``(case)``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Final, final

from glosa_core.vectors.model import JsonObject, JsonValue, VectorFile

__all__ = ["CheckReport", "FieldFailure", "check_results", "format_report"]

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
) -> list[FieldFailure]:
    out = []
    names = list(expected)
    if "error" in got and "error" not in expected:
        names.append("error")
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
            case_failures = _check_case(case.id, case.expected, case.tolerance, got, minus_one)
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
    <t>``.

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
        f"FAIL {f.case_id} {f.field}: expected {_show(f.expected)}, got {_show(f.got)}, "
        f"tolerance {f.tolerance!r}"
        for f in report.failures
    ]
    if report.unknown_ids:
        lines.append(f"note: {len(report.unknown_ids)} result(s) for unknown case ids ignored")
    lines.append(f"{report.passed} passed, {report.failed} failed")
    return lines
