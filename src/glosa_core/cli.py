"""The ``glosa-core`` command line (outside the pure core: it prints)."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from glosa_core.analysis.cli import add_analyze_parser
from glosa_core.demo import add_demo_arguments
from glosa_core.replay import add_replay_arguments
from glosa_core.vectors.cli import add_vectors_parser

__all__ = ["main"]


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
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``glosa-core`` and ``python -m glosa_core``."""
    arguments = list(sys.argv[1:] if argv is None else argv)
    if arguments[:1] == ["sumo-eval"]:
        from glosa_core.sumo.cli import sumo_eval_main

        return sumo_eval_main(arguments[1:])
    args = _parser().parse_args(arguments)
    code: int = args.func(args)
    return code
