"""Hypothesis profiles.

``ci`` (what ``scripts/test.sh`` selects, through ``HYPOTHESIS_PROFILE``): derandomized, so
CI's verdict on a tree is reproducible and a failure can be re-run exactly. Plain
``pytest`` uses Hypothesis's default profile, random examples each run: that is where new
counterexamples are found (add each one as an ``@example`` to its property test, as in
``tests/test_app_fuzz.py``)."""

from __future__ import annotations

import os

from hypothesis import settings

settings.register_profile("ci", derandomize=True, print_blob=True)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "default"))
