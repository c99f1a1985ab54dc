"""Run a benchmark against two source trees in turn and compare its figures (not a test).

Usage::

    python benchmarks/alternate.py --old OLD/src [--new src] [--rounds 4] [--cpu 0] \\
        -- benchmarks/bench_serial_replay.py CORPUS

The command (a Python script and its arguments) runs ``--rounds`` times with
``PYTHONPATH`` set to each tree, old then new, one process at a time, pinned to CPU
``--cpu`` (Linux). It prints ``FIGURE name value`` lines; the table gives, per figure,
the fastest (smallest) value of each tree, every value, and new / old. On a machine whose
speed drifts between runs (the project's 2-core VM: 15 to 25 % between runs minutes
apart), alternating and taking the fastest compares the trees under the same
conditions; a single run of each does not. (``ab_compare.py`` alternates call by call in
one process, for the per-call figures; this one alternates whole processes, for
benchmarks that run end to end.)
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys


def _run(tree: str, command: list[str], cpu: int | None) -> dict[str, float]:
    env = {**os.environ, "PYTHONPATH": os.path.abspath(tree)}
    pin = None if cpu is None else (lambda: os.sched_setaffinity(0, {cpu}))
    done = subprocess.run(
        [sys.executable, *command],
        env=env,
        capture_output=True,
        text=True,
        check=True,
        preexec_fn=pin,  # this process runs no threads
    )
    figures: dict[str, float] = {}
    for line in done.stdout.splitlines():
        if line.startswith("FIGURE "):
            _, name, value = line.split()
            figures[name] = float(value)
    return figures


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--old", required=True, help="the older source tree (its src)")
    parser.add_argument("--new", default="src", help="the newer source tree (default src)")
    parser.add_argument("--rounds", type=int, default=4)
    parser.add_argument("--cpu", type=int, default=0, help="CPU to pin to (-1: none)")
    parser.add_argument("command", nargs="+", help="the benchmark script and its arguments")
    args = parser.parse_args()
    cpu = None if args.cpu < 0 else args.cpu
    values: dict[str, dict[str, list[float]]] = {"old": {}, "new": {}}
    for _ in range(args.rounds):
        for side, tree in (("old", args.old), ("new", args.new)):
            for name, value in _run(tree, args.command, cpu).items():
                values[side].setdefault(name, []).append(value)
    print(f"old {args.old}, new {args.new}, {args.rounds} rounds, load {os.getloadavg()}")
    print("| figure | old, fastest | new, fastest | new / old | old, every run | new, every run |")
    print("|---|---:|---:|---:|---|---|")
    for name, old in values["old"].items():
        new = values["new"].get(name, [])
        if not new:
            continue
        every_old = ", ".join(_value(v) for v in old)
        every_new = ", ".join(_value(v) for v in new)
        print(
            f"| {name} | {_value(min(old))} | {_value(min(new))} | {min(new) / min(old):.3f} |"
            f" {every_old} | {every_new} |"
        )


def _value(v: float) -> str:
    """Two decimals, four below 1 (the short parts of bench_spill.py)."""
    return f"{v:.2f}" if abs(v) >= 1 else f"{v:.4f}"


if __name__ == "__main__":
    main()
