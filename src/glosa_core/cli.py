"""The ``glosa-core`` command line (outside the pure core: it prints).

Every subcommand runs inside one handler (:func:`glosa_core._command.run_command`): a
problem of the input or of a flag is one line on stderr that names the file or the flag,
and exit code 2; ^C is ``glosa-core: interrupted`` and exit code 130.
"""

from __future__ import annotations

import argparse
import importlib.metadata
import sys
from collections.abc import Sequence
from typing import Final

from glosa_core._command import CliError, run_command
from glosa_core.analysis.cli import add_analyze_parser
from glosa_core.demo import add_demo_arguments
from glosa_core.replay import add_replay_arguments
from glosa_core.vectors.cli import add_vectors_parser

__all__ = ["CliError", "main", "version"]

_DISTRIBUTION: Final = "glosa-core"


def version() -> str:
    """The installed distribution's version, or ``glosa_core.__version__`` when glosa_core
    runs from a source tree that is not installed.

    >>> import glosa_core
    >>> version() in (importlib.metadata.version("glosa-core"), glosa_core.__version__)
    True
    """
    try:
        return importlib.metadata.version(_DISTRIBUTION)
    except importlib.metadata.PackageNotFoundError:
        from glosa_core import __version__

        return __version__


def _demo(args: argparse.Namespace) -> int:
    from glosa_core.demo import run_demo

    return run_demo(args, out=sys.stdout)


def _replay(args: argparse.Namespace) -> int:
    from glosa_core.replay import run_replay

    return run_replay(args, out=sys.stdout)


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="glosa-core",
        description="Reference RLVW and GLOSA from SAE J2735 MAP and SPaT.",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {version()}")
    sub = parser.add_subparsers(dest="command", required=True)
    demo = sub.add_parser("demo", help="run the demonstration on the built-in example data")
    demo.set_defaults(func=_demo)
    add_vectors_parser(sub)
    add_demo_arguments(demo)
    replay = sub.add_parser(
        "replay", help="run a recorded drive (CSV) against a MAP and SPaT file, step by step"
    )
    add_replay_arguments(replay)
    replay.set_defaults(func=_replay)
    add_analyze_parser(sub)  # analyze, analyze-corpus (glosa_core.analysis, the analyze extra)
    # Listed here for --help; its own parser (glosa_core.sumo.cli) reads its arguments.
    sub.add_parser(
        "sumo-eval",
        help="software in the loop with Eclipse SUMO: no advice vs SUMO's GLOSA vs glosa_core"
        " (the sumo extra; see glosa-core sumo-eval --help)",
        add_help=False,
    )
    sub.add_parser(
        "sumo-bound",
        help="one car across the signal cycle in SUMO against the perfect-information fuel"
        " bound (the sumo extra; see glosa-core sumo-bound --help)",
        add_help=False,
    )
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``glosa-core`` and ``python -m glosa_core``; returns the exit code.

    0 on success; 2 for an unusable file or flag (one line on stderr naming it); 130 on
    ^C; a subcommand's own codes otherwise (``demo``: 1 when a story check fails;
    ``vectors check``: 1 on a failed case; ``sumo-eval``, ``sumo-bound``: 3 without
    SUMO). ``--help``, ``--version`` and argparse's usage errors exit through
    ``SystemExit`` as usual.
    """
    arguments = list(sys.argv[1:] if argv is None else argv)
    if arguments[:1] == ["sumo-eval"]:
        from glosa_core.sumo.cli import sumo_eval_main  # handles its own errors alike

        return sumo_eval_main(arguments[1:])
    if arguments[:1] == ["sumo-bound"]:
        from glosa_core.sumo.sweep import sumo_bound_main  # handles its own errors alike

        return sumo_bound_main(arguments[1:])
    command = arguments[0] if arguments and not arguments[0].startswith("-") else ""
    prog = f"glosa-core {command}".rstrip()

    def body() -> int:
        args = _parser().parse_args(arguments)
        code: int = args.func(args)
        return code

    return run_command(prog, body)
