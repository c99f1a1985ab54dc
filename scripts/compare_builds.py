"""Check that two builds of glosa_core give byte-identical demo output.

Usage: ``python scripts/compare_builds.py PURE_GLOSA_CORE COMPILED_GLOSA_CORE`` with the
two ``glosa-core`` executables (``scripts/test.sh`` passes the pure and the compiled
environment's). Runs ``demo --format json`` in each, once with a perfect receiver and once
with GPS noise (exit status and standard output), from a neutral working directory, and
exits 1 on the first difference.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile

RUNS = (
    ("demo", "--format", "json"),
    ("demo", "--format", "json", "--gps-noise-m", "1.0", "--seed", "7"),
)


def _output(executable: str, args: tuple[str, ...], cwd: str) -> bytes:
    """The command's exit status and standard output (the demo exits 1 when a scenario
    misses its expected outcome, which noise can cause: both builds must agree on it)."""
    done = subprocess.run([executable, *args], cwd=cwd, check=False, capture_output=True)
    return f"exit {done.returncode}\n".encode() + done.stdout


def main(argv: list[str]) -> int:
    if len(argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    # Absolute: the runs happen in a neutral working directory.
    pure, compiled = (os.path.abspath(a) for a in argv)
    with tempfile.TemporaryDirectory() as cwd:
        for args in RUNS:
            a = _output(pure, args, cwd)
            b = _output(compiled, args, cwd)
            command = "glosa-core " + " ".join(args)
            if a != b:
                at = next(i for i, (x, y) in enumerate(zip(a, b, strict=False)) if x != y)
                print(f"{command}: outputs differ (bytes {len(a)} / {len(b)}, first at {at})")
                return 1
            print(f"{command}: identical in both builds ({len(a)} bytes)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
