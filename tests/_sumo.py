"""Whether SUMO is here, for the tests that run it (the ``sumo`` extra: libsumo, and
``netconvert`` and ``emissionsDrivingCycle`` from eclipse-sumo). One check for every
test module; without it those tests skip with the reason (CI installs the extra, so
there they run)."""

from __future__ import annotations

import pytest


def _have_sumo(*tools: str) -> bool:
    try:
        import libsumo  # noqa: F401

        from glosa_core.sumo.scenario_files import netconvert_binary, sumo_binary

        netconvert_binary()
        for tool in tools:
            sumo_binary(tool)
    except (ImportError, RuntimeError, FileNotFoundError):
        return False
    return True


HAVE_SUMO = _have_sumo()
HAVE_EMISSIONS_TOOL = HAVE_SUMO and _have_sumo("emissionsDrivingCycle")

needs_sumo = pytest.mark.skipif(
    not HAVE_SUMO, reason="needs the 'sumo' extra (libsumo, netconvert)"
)
needs_sumo_emissions = pytest.mark.skipif(
    not HAVE_EMISSIONS_TOOL,
    reason="needs the 'sumo' extra (libsumo, netconvert, emissionsDrivingCycle)",
)
