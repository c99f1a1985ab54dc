"""Where the shared J2735 samples are, for tests (they are never copied into the project).

Looked up as ``$GLOSA_SAMPLES``, else ``<repo>/../shared/samples/j2735``, else
``/work/shared/samples/j2735``; a test that needs one skips with a reason where absent.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

_REPO = Path(__file__).resolve().parents[1]


def samples_dir() -> Path | None:
    """The samples folder, or ``None`` if it is not on this machine."""
    candidates = []
    env = os.environ.get("GLOSA_SAMPLES")
    if env:
        candidates.append(Path(env))
    candidates += [
        _REPO.parent / "shared" / "samples" / "j2735",
        Path("/work/shared/samples/j2735"),
    ]
    for c in candidates:
        if c.is_dir():
            return c
    return None


def require_sample(name: str) -> Path:
    """The path of a sample file; skips the calling test where it is absent."""
    d = samples_dir()
    if d is None or not (d / name).is_file():
        pytest.skip(f"J2735 sample {name!r} not found (set GLOSA_SAMPLES or place ../shared)")
    return d / name
