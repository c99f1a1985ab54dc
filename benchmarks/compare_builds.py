"""The pure and the compiled build of glosa_core side by side, in one run.

Usage::

    python benchmarks/compare_builds.py --compiled .venv-compiled/bin/python
    python benchmarks/run.py --compare-compiled .venv-compiled/bin/python   # the same
    python benchmarks/compare_builds.py --compiled PY [--pure PY] [--quick] [--passes N]

``--pure`` defaults to the interpreter running this script (an environment with the
editable, pure install); ``--compiled`` is an environment with the wheel built with
``GLOSA_CORE_COMPILE=1`` and the dev extra (``scripts/test.sh`` leaves one in
``.venv-compiled``). Each pass starts one worker process per build, alternately (pure,
compiled, pure, ...), so both see the same load; each worker times the per-stage calls and
the full update of ``benchmarks/run.py`` (``evaluate`` along the 12110 and example
approaches, with the naive baseline interleaved in the same process) and reports its
medians. The table gives, per figure, the median over passes of each build and the ratio
pure / compiled; the naive baseline is also reported as a ratio to each build's
``evaluate``. Each worker checks which build it imported (``glosa_core.COMPILED``).
Nothing is asserted: these are figures.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
from collections.abc import Sequence
from pathlib import Path

HERE = Path(__file__).resolve().parent


def _worker(quick: bool) -> int:
    """Time this interpreter's glosa_core; print one JSON object on stdout."""
    sys.path.insert(0, str(HERE))
    import _scenes as scenes
    import glosa_core
    import run

    n_fixes = 300 if quick else 3000
    rounds = 1 if quick else 3
    a12110 = scenes.approach("12110 (28 lanes)", scenes.map_12110(), 2, n_fixes, scenes.SEED)
    aex = scenes.approach("example (6 lanes)", scenes.map_example(), 1, n_fixes, scenes.SEED)
    figures = {name: median for name, median, _p90 in run._stages(a12110, 1000, rounds)}
    for a in (a12110, aex):
        ours, naive, _ratio, _reasons = run._full_update(a, rounds)
        figures[ours[0]] = ours[1]
        figures[naive[0]] = naive[1]
    result = {
        "compiled": glosa_core.COMPILED,
        "file": str(Path(glosa_core.app.__file__ or "").name),
        "figures": figures,
    }
    print(json.dumps(result))
    return 0


def _run_worker(python: str, quick: bool) -> dict[str, object]:
    command = [python, str(Path(__file__).resolve()), "--worker"]
    if quick:
        command.append("--quick")
    done = subprocess.run(command, check=True, capture_output=True, text=True, cwd=HERE)
    result: dict[str, object] = json.loads(done.stdout.strip().splitlines()[-1])
    return result


def compare(pure: str, compiled: str, *, quick: bool, passes: int) -> int:
    """Run ``passes`` alternating pairs of workers and print the side-by-side table."""
    runs: dict[str, list[dict[str, float]]] = {"pure": [], "compiled": []}
    for _ in range(passes):
        for build, python in (("pure", pure), ("compiled", compiled)):
            result = _run_worker(python, quick)
            if result["compiled"] is not (build == "compiled"):
                print(f"error: {python} runs glosa_core with COMPILED={result['compiled']}")
                return 1
            figures = result["figures"]
            assert isinstance(figures, dict)
            runs[build].append({str(k): float(v) for k, v in figures.items()})
    names = list(runs["pure"][0])

    def med(build: str, name: str) -> float:
        return statistics.median(r[name] for r in runs[build])

    sys.path.insert(0, str(HERE))
    import run

    print(f"## Pure and compiled build side by side ({passes} alternating passes, medians)")
    print(f"- CPU: {run._cpu_model()}, {os.cpu_count()} logical cores")
    print(f"- {platform.python_implementation()} {platform.python_version()}, mode: ", end="")
    print("quick" if quick else "full")
    print(f"- pure: {pure}\n- compiled: {compiled}")
    print(f"\n| {'figure (one call)':<48} | {'pure us':>8} | {'compiled us':>11} | {'ratio':>6} |")
    print(f"|{'-' * 50}|{'-' * 10}|{'-' * 13}|{'-' * 8}|")
    for name in names:
        p, c = med("pure", name), med("compiled", name)
        print(f"| {name:<48} | {p:>8.2f} | {c:>11.2f} | {p / c:>5.2f}x |")
    print()
    for scene in ("12110 (28 lanes)", "example (6 lanes)"):
        ev, naive = f"evaluate, {scene}", f"naive update, {scene}"
        print(
            f"- {scene}: pure / compiled evaluate = {med('pure', ev) / med('compiled', ev):.2f}x;"
            f" naive (pure) / evaluate: pure {med('pure', naive) / med('pure', ev):.1f}x,"
            f" compiled {med('pure', naive) / med('compiled', ev):.1f}x"
        )
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--pure", default=sys.executable, help="the pure build's python")
    parser.add_argument("--compiled", help="the compiled build's python")
    parser.add_argument("--quick", action="store_true", help="a fast run (seconds)")
    parser.add_argument("--passes", type=int, default=3, help="alternating pairs (default 3)")
    parser.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.worker:
        return _worker(bool(args.quick))
    if not args.compiled:
        parser.error("--compiled PYTHON is required")
    return compare(args.pure, args.compiled, quick=bool(args.quick), passes=max(1, args.passes))


if __name__ == "__main__":
    raise SystemExit(main())
