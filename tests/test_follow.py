"""Row G19 of ``docs/algorithms.md``: drivers who cannot or will not follow the band
(``glosa_core.follow``)."""

from __future__ import annotations

import pytest

from glosa_core.errors import InvalidInputError
from glosa_core.follow import NOT_OBSERVED, FollowMemory, follow_update, planning_limit_mps
from tests._build import raises_wrong_type


def _drive(speeds: list[float], band_min: float | None, dt: float = 0.5) -> FollowMemory:
    m = NOT_OBSERVED
    for i, v in enumerate(speeds):
        m = follow_update(m, i * dt, v, band_min)
    return m


def test_row_g19_a_driver_below_the_band_for_the_wait_is_planned_for_his_speed() -> None:
    m = _drive([6.0] * 7, 10.0)  # 3.0 s at 6 m/s against a band from 10 m/s
    assert m.cap_mps == 6.0
    assert planning_limit_mps(m, 13.9) == 6.0


def test_row_g19_a_short_dip_or_a_driver_speeding_up_is_still_following() -> None:
    assert _drive([6.0] * 6, 10.0).cap_mps is None  # 2.5 s: not yet
    rising = [6.0 + 0.5 * i for i in range(10)]  # accelerating towards the band
    assert _drive(rising, 10.0).cap_mps is None
    assert _drive([9.5] * 20, 10.0).cap_mps is None  # within the tolerance
    assert _drive([6.0] * 20, None).cap_mps is None  # no band shown


def test_row_g19_the_cap_follows_the_driver_up_and_never_exceeds_the_limit() -> None:
    m = _drive([6.0] * 7, 10.0)
    m = follow_update(m, 10.0, 9.0, 10.0)
    assert m.cap_mps == 9.0
    assert follow_update(m, 10.5, 8.0, 10.0).cap_mps == 9.0  # the highest speed driven
    assert planning_limit_mps(FollowMemory(cap_mps=30.0), 13.9) == 13.9
    assert planning_limit_mps(NOT_OBSERVED, 13.9) == 13.9


def test_follow_update_checks_its_arguments() -> None:
    with pytest.raises(InvalidInputError, match="speed_mps"):
        follow_update(NOT_OBSERVED, 0.0, -1.0, 10.0)
    with raises_wrong_type("memory"):
        follow_update(None, 0.0, 1.0, 10.0)  # type: ignore[arg-type]
