"""The demonstration (outside the pure core: it prints).

Until the scenario demonstration lands, it decodes the real SPaT sample of intersection
12111 (values embedded below, from the USDOT ODE test resources) through the library.
"""

from __future__ import annotations

import argparse
import datetime as dt
from typing import Final, TextIO

from glosa_core.edition import J2735Edition
from glosa_core.timemark import message_time_unix, seconds_of_hour, seconds_until

__all__ = ["run_demo"]

# Intersection 12111, received 2024-12-10T17:34:40.359Z; timeStamp 35176 ms; no moy.
_RECEIVED_UNIX_S: Final = 1733852080.359
_TIMESTAMP_MS: Final = 35176
_MOVEMENTS: Final = ((2, "protected-Movement-Allowed", 22120), (4, "stop-And-Remain", 22181))


def run_demo(args: argparse.Namespace, *, out: TextIO) -> int:
    """Decode the sample's message time and its minEndTimes; print them."""
    del args
    t = message_time_unix(moy=None, timestamp_ms=_TIMESTAMP_MS, receive_unix_s=_RECEIVED_UNIX_S)
    assert t is not None
    now = seconds_of_hour(t)
    stamp = dt.datetime.fromtimestamp(t, dt.UTC).isoformat(timespec="milliseconds")
    out.write(f"SPaT 12111 message time {stamp} ({now:.3f} s into the hour)\n")
    for group, state, mark in _MOVEMENTS:
        rem = seconds_until(mark, now, edition=J2735Edition.J2735_2016)
        out.write(f"  signal group {group}: {state}, minEndTime {mark} -> {rem:.1f} s remaining\n")
    return 0
