"""Read time per message of the 12110 MAP in each form (median of N runs), as a table.

Usage: ``python benchmarks/bench_readers.py [runs]`` (default 300). The samples are looked
up as the tests do (``$GLOSA_SAMPLES``, ``../shared/samples/j2735``,
``/work/shared/samples/j2735``). The XER sample's one defective leaf is repaired first
(see ``docs/readers.md``). The JSON rows time text in (``json.loads`` included) and an
already-parsed tree in.
"""

from __future__ import annotations

import json
import os
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path

from glosa_core.readers import read_message

_DEFECT = "<vehicle>00002024-12-10T17:32:22.099782646Z 0000</vehicle>"


def _samples() -> Path:
    env = os.environ.get("GLOSA_SAMPLES")
    candidates = [Path(env)] if env else []
    candidates += [
        Path(__file__).resolve().parents[1].parent / "shared" / "samples" / "j2735",
        Path("/work/shared/samples/j2735"),
    ]
    for c in candidates:
        if c.is_dir():
            return c
    raise SystemExit("samples folder not found (set GLOSA_SAMPLES)")


def _median_ms(call: Callable[[], object], runs: int) -> float:
    call()
    times = []
    for _ in range(runs):
        t0 = time.perf_counter()
        call()
        times.append(time.perf_counter() - t0)
    return statistics.median(times) * 1e3


def main() -> None:
    runs = int(sys.argv[1]) if len(sys.argv) > 1 else 300
    d = _samples()
    xer = (
        (d / "jpo-ode__12110_MAP__uper-hex+asn1c-xer.xml")
        .read_text()
        .replace(_DEFECT, "<vehicle>00000000</vehicle>")
    )
    v8 = (d / "jpo-ode__12110_MAP__ode-json-v8.json").read_text()
    v6 = (d / "geojsonconverter__12110_MAP__ode-json-v6.json").read_text()
    jer = (d / "v2x-hub__156_MAP__pycrate-jer.json").read_text()
    tree_v8, tree_v6 = json.loads(v8), json.loads(v6)
    cases: list[tuple[str, int, Callable[[], object]]] = [
        ("12110 asn1c XER (text)", len(xer), lambda: read_message(xer)),
        ("12110 ODE v8 (text)", len(v8), lambda: read_message(v8)),
        ("12110 ODE v6 (text)", len(v6), lambda: read_message(v6)),
        ("12110 ODE v8 (parsed tree)", len(v8), lambda: read_message(tree_v8)),
        ("12110 ODE v6 (parsed tree)", len(v6), lambda: read_message(tree_v6)),
        ("156 pycrate JER (text)", len(jer), lambda: read_message(jer)),
    ]
    print(f"{'message and form':<30} {'bytes':>8} {'median ms':>10}   ({runs} runs)")
    for name, size, call in cases:
        print(f"{name:<30} {size:>8} {_median_ms(call, runs):>10.2f}")


if __name__ == "__main__":
    main()
