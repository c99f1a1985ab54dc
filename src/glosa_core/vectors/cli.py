"""``glosa-core vectors export | run-reference | check`` (outside the pure core: files,
the date, printing).

A file or directory that cannot be used raises :class:`~glosa_core._command.CliError` (or
an OSError) naming it; ``glosa-core`` prints one line and exits with 2.
"""

from __future__ import annotations

import argparse
import datetime as dt
import os
import sys
from typing import TextIO

from glosa_core._command import CliError, check_output_path, describe
from glosa_core.errors import GlosaError, InvalidInputError
from glosa_core.vectors.model import JsonObject, VectorFile

__all__ = ["add_vectors_parser", "run_check", "run_export", "run_reference_command"]


def _today() -> str:
    return dt.datetime.now(dt.UTC).date().isoformat()


def run_export(
    directory: str, *, generated_on: str, out: TextIO, samples: str | None = None
) -> int:
    """Write the vector files into ``directory``; print one line per file. With
    ``samples`` (the J2735 samples folder), the scenario case built from the 12110 MAP and
    12111 SPaT captures is added (their values embedded)."""
    from glosa_core.vectors.generate import build_vector_files
    from glosa_core.vectors.io import read_captures, read_example_map, write_vector_files

    captures = None
    if samples is not None:
        try:
            captures = read_captures(samples)
        except (GlosaError, OSError) as exc:
            raise _in_file(f"--samples {samples}", exc) from None
    files = build_vector_files(
        generated_on=generated_on, example_map=read_example_map(), captures=captures
    )
    for f, path in zip(files, write_vector_files(directory, files), strict=True):
        out.write(f"{path}: {len(f.cases)} cases\n")
    return 0


def _in_file(path: str | os.PathLike[str], exc: GlosaError | OSError) -> CliError:
    """An error about a file's content, as a CliError whose message starts with the file."""
    text = describe(exc)
    where = os.fspath(path)
    return CliError(text if text.startswith(where) else f"{where}: {text}")


def _vectors(directory: str | None, generated_on: str) -> tuple[VectorFile, ...]:
    from glosa_core.vectors.generate import build_vector_files
    from glosa_core.vectors.io import load_vector_files, read_example_map

    if directory is None:
        return build_vector_files(generated_on=generated_on, example_map=read_example_map())
    try:
        return load_vector_files(directory)
    except (InvalidInputError, OSError) as exc:
        raise _in_file(f"--vectors {directory}", exc) from None


def _reference(files: tuple[VectorFile, ...], *, loaded_from: str | None) -> dict[str, JsonObject]:
    """The reference's results; for files read from ``loaded_from``, a value the reference
    cannot take (an unknown enumeration such as ``lane_filter``: ``ValueError``) is a
    CliError naming the file, not a traceback."""
    from glosa_core.vectors.reference import run_reference

    if loaded_from is None:
        return run_reference(files)
    results: dict[str, JsonObject] = {}
    for f in files:
        try:
            results.update(run_reference((f,)))
        except ValueError as exc:  # InvalidInputError included
            raise CliError(f"--vectors {loaded_from}: {f.file_name}: {exc}") from None
    return results


def run_reference_command(
    results_path: str, *, vectors_dir: str | None, generated_on: str, out: TextIO
) -> int:
    """Write glosa_core's own outputs for every case as a results file."""
    from glosa_core import __version__
    from glosa_core.vectors.io import results_document, write_json

    check_output_path(results_path, "results file")
    results = _reference(_vectors(vectors_dir, generated_on), loaded_from=vectors_dir)
    write_json(results_path, results_document(f"glosa_core {__version__}", results))
    out.write(f"{results_path}: {len(results)} results\n")
    return 0


def run_check(
    results_path: str,
    *,
    vectors_dir: str | None,
    generated_on: str,
    out: TextIO,
    areas: list[str] | None = None,
    only: list[str] | None = None,
    output_format: str = "text",
) -> int:
    """Check a results file; print failures and ``N passed, M failed``; 1 on any failure.

    ``areas`` restricts the check to those vector files (a port in progress); ``only`` to
    files or functions by name. ``output_format`` ``"json"`` prints the machine-readable
    record (:func:`~glosa_core.vectors.check.check_record`) instead of the lines.
    """
    from glosa_core.vectors.check import check_record, check_results, format_report, select_cases
    from glosa_core.vectors.io import load_results_document
    from glosa_core.vectors.model import json_text

    files = _vectors(vectors_dir, generated_on)
    if areas:
        unknown = sorted(set(areas) - {f.area for f in files})
        if unknown:
            raise InvalidInputError("--area", f"one of {[f.area for f in files]}", unknown)
        files = tuple(f for f in files if f.area in areas)
    whole = files
    files = select_cases(files, only or [])
    try:
        implementation, results = load_results_document(results_path)
    except (InvalidInputError, OSError) as exc:
        raise _in_file(results_path, exc) from None
    if only:  # results for cases left out are not "unknown ids"
        every = {c.id for f in whole for c in f.cases}
        chosen = {c.id for f in files for c in f.cases}
        results = {k: v for k, v in results.items() if k in chosen or k not in every}
    report = check_results(files, results)
    if output_format == "json":
        record = check_record(
            files, report, implementation=implementation, only=only or [], vector_set=whole
        )
        out.write(json_text(record))
    else:
        for line in format_report(report):
            out.write(line + "\n")
    return 0 if report.ok else 1


def _dispatch(args: argparse.Namespace) -> int:
    date: str = args.date or _today()
    if args.vectors_command == "export":
        return run_export(args.dir, generated_on=date, out=sys.stdout, samples=args.samples)
    if args.vectors_command == "run-reference":
        return run_reference_command(
            args.out, vectors_dir=args.vectors, generated_on=date, out=sys.stdout
        )
    return run_check(
        args.results,
        vectors_dir=args.vectors,
        generated_on=date,
        out=sys.stdout,
        areas=args.area,
        only=args.only,
        output_format=args.format,
    )


def add_vectors_parser(
    subparsers: argparse._SubParsersAction[argparse.ArgumentParser],
) -> None:
    """Register ``vectors`` and its subcommands on the ``glosa-core`` parser."""
    vec = subparsers.add_parser("vectors", help="conformance vectors: export, run, check")
    vsub = vec.add_subparsers(dest="vectors_command", required=True)
    date_help = "generation date for the provenance header (default: today, UTC)"
    exp = vsub.add_parser("export", help="write the vector files (one per area) into DIR")
    exp.add_argument("dir", metavar="DIR")
    exp.add_argument("--date", help=date_help)
    exp.add_argument(
        "--samples",
        metavar="DIR",
        help="J2735 samples folder: add the scenario case built from its 12110 MAP and 12111"
        " SPaT captures (values embedded in the vectors)",
    )
    ref = vsub.add_parser("run-reference", help="write glosa_core's own outputs as a results file")
    ref.add_argument("out", metavar="OUT")
    ref.add_argument("--vectors", metavar="DIR", help="vector files (default: generate them)")
    ref.add_argument("--date", help=date_help)
    chk = vsub.add_parser("check", help="compare a results file with the vectors")
    chk.add_argument("results", metavar="RESULTS")
    chk.add_argument("--vectors", metavar="DIR", help="vector files (default: generate them)")
    chk.add_argument(
        "--area",
        action="append",
        metavar="AREA",
        help="check only this area's cases (repeatable); default: every area",
    )
    chk.add_argument(
        "--only",
        action="append",
        metavar="FILE|FUNCTION",
        help="check only this file (rlvw.v1.json or rlvw) or function (repeatable)",
    )
    chk.add_argument(
        "--format",
        choices=("text", "json"),
        default="text",
        help="text: failure lines and a summary; json: a machine-readable record",
    )
    chk.add_argument("--date", help=argparse.SUPPRESS)
    vec.set_defaults(func=_dispatch)
