"""Time and peak memory of the readers on documents at their limits, as a table.

Usage: ``python benchmarks/bench_reader_limits.py [runs]`` (default 3), from the repository
root with ``src`` on ``PYTHONPATH``. Each document (``tests/_readers_docs.py``,
``worst_case_documents``) is about 4 MiB (``DEFAULT_MAX_INPUT_BYTES``) and built to be the
costliest text a check lets through or must refuse. Time is the median of the untraced
runs; peak memory is that of one run under ``tracemalloc`` (Python allocations, numpy's
included). A second table gives the cost of the JSON checks on the real samples (when
present): ``parse_json`` (scan, duplicate keys) against bare ``json.loads``, best of 15
repeats of 20. The figures quoted in ``docs/robustness.md`` and ``docs/readers.md`` come
from this script.
"""

from __future__ import annotations

import json
import statistics
import sys
import time
import timeit
import tracemalloc
from collections.abc import Callable
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from tests._readers_docs import worst_case_documents
from tests._samples import samples_dir

from glosa_core.errors import GlosaError
from glosa_core.readers import (
    DEFAULT_MAX_ELEMENTS,
    DEFAULT_MAX_INPUT_BYTES,
    read_message,
)
from glosa_core.readers._json import parse_json

_JSON_SAMPLES = (
    "v2x-hub__156_MAP__pycrate-jer.json",
    "jpo-ode__12110_MAP__ode-json-v8.json",
    "geojsonconverter__12110_MAP__ode-json-v6.json",
)


def _best_ms(call: Callable[[], object]) -> float:
    return min(timeit.repeat(call, number=20, repeat=15)) / 20 * 1000


def json_overhead() -> None:
    """The JSON checks against bare json.loads, on the real samples."""
    folder = samples_dir()
    if folder is None:
        print("(samples not found: no JSON overhead table)")
        return
    print("| sample | bytes | json.loads ms | parse_json ms |")
    print("|---|---:|---:|---:|")
    for name in _JSON_SAMPLES:
        text = (folder / name).read_text(encoding="utf-8")
        bare = _best_ms(lambda: json.loads(text))  # noqa: B023 (timed at once)
        checked = _best_ms(lambda: parse_json(text, 64, DEFAULT_MAX_ELEMENTS))  # noqa: B023
        print(f"| {name} | {len(text)} | {bare:.2f} | {checked:.2f} |")


def _outcome(doc: str) -> str:
    try:
        read_message(doc)
    except GlosaError as exc:
        return str(exc)[:58]
    return "read"


def main(runs: int) -> None:
    docs = worst_case_documents(DEFAULT_MAX_INPUT_BYTES, DEFAULT_MAX_ELEMENTS)
    print(f"| document | MiB | median s ({runs} runs) | peak MiB | outcome |")
    print("|---|---:|---:|---:|---|")
    for name, doc in docs.items():
        times = []
        for _ in range(runs):
            start = time.perf_counter()
            outcome = _outcome(doc)
            times.append(time.perf_counter() - start)
        tracemalloc.start()
        _outcome(doc)
        peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
        mib = len(doc.encode("utf-8")) / 2**20
        median = statistics.median(times)
        print(f"| {name} | {mib:.1f} | {median:.3f} | {peak / 2**20:.1f} | {outcome} |")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 3)
    print()
    json_overhead()
