"""The ``glosa-core`` command line (outside the pure core: it prints)."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from glosa_core.vectors.cli import add_vectors_parser

__all__ = ["main"]


def _demo(args: argparse.Namespace) -> int:
    from glosa_core.demo import run_demo

    return run_demo(args, out=sys.stdout)


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="glosa-core",
        description="Reference RLVW and GLOSA from SAE J2735 MAP and SPaT.",
    )
    sub = parser.add_subparsers(dest="command", required=True)
    demo = sub.add_parser("demo", help="run the demonstration on the built-in example data")
    demo.set_defaults(func=_demo)
    add_vectors_parser(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``glosa-core`` and ``python -m glosa_core``."""
    args = _parser().parse_args(argv)
    code: int = args.func(args)
    return code
