"""Hypothesis profiles.

``ci`` (what ``scripts/test.sh`` selects, through ``HYPOTHESIS_PROFILE``): derandomized, so
CI's verdict on a tree is reproducible and a failure can be re-run exactly, with no
timing limits. Plain
``pytest`` uses Hypothesis's default profile, random examples each run: that is where new
counterexamples are found (add each one as an ``@example`` to its property test, as in
``tests/test_app_fuzz.py``)."""

from __future__ import annotations

import os

from hypothesis import HealthCheck, settings

# No deadline and no too-slow health check either: on a loaded 2-core machine a slow
# example is the machine's, not the code's (timings are the benchmarks' business).
settings.register_profile(
    "ci",
    derandomize=True,
    print_blob=True,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "default"))
