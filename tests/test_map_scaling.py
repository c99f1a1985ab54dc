"""evaluate with many MAPs held (issue 14): the reach-box reject, the newest revision per
intersection, the SPaT lookup by intersection change no result."""

from __future__ import annotations

import dataclasses
import math
from functools import cache
from typing import Final

from glosa_core.app import (
    AppConfig,
    AppState,
    Fix,
    PreparedMap,
    ReceivedSpat,
    _find_spat,
    _newest_per_intersection,
    evaluate,
    prepare_map,
)
from glosa_core.geometry import compile_intersection
from glosa_core.mapdata import IntersectionGeometry, IntersectionReferenceId, MapData, Position3D
from glosa_core.signal import MovementPhaseState
from glosa_core.spat import (
    IntersectionState,
    IntersectionStatus,
    MovementEvent,
    MovementState,
    Spat,
    TimeChangeDetails,
)
from tests._map12110 import load_12110

T0: Final = 1_733_852_080.0


@cache
def _geometry() -> IntersectionGeometry:
    return load_12110()


def _prepared(g: IntersectionGeometry, receive: float) -> PreparedMap:
    return prepare_map(MapData(msg_issue_revision=0, intersections=(g,)), receive_unix_s=receive)[0]


def _moved(g: IntersectionGeometry, ident: int, dlat_e7: int, dlon_e7: int) -> IntersectionGeometry:
    ref = g.ref_point
    return dataclasses.replace(
        g,
        id=IntersectionReferenceId(id=ident),
        ref_point=Position3D(lat_e7=ref.lat_e7 + dlat_e7, lon_e7=ref.lon_e7 + dlon_e7),
    )


def _fixes_along_lane(lane_id: int, count: int) -> list[Fix]:
    """Fixes at 1 m steps along a 12110 ingress lane towards its stop line (and past it)."""
    c = compile_intersection(_geometry())
    lane_i = c.lane_index(lane_id)
    assert lane_i is not None
    out = []
    for k in range(count):
        rows = c.lane_segments[lane_i]
        s, ax, ay, dx, dy, _ = rows[min(k // 20, len(rows) - 1)]
        t = (k % 20) / 20.0
        geo = c.frame.from_enu(ax + t * dx + 0.3, ay + t * dy - 0.2)
        heading = c.seg_heading_deg[s]
        out.append(
            Fix(time_unix_s=T0 + 0.1 * k, lat_deg=geo.lat_deg, lon_deg=geo.lon_deg,
                speed_mps=8.0, heading_deg=heading)
        )  # fmt: skip
    return out


def _unboxed(p: PreparedMap) -> PreparedMap:
    """The same MAP with its reach box disabled (every fix goes to the matchers)."""
    q = PreparedMap(p.geometry, p.compiled, p.receive_unix_s)
    object.__setattr__(q, "_box", (-90.0, 90.0, -180.0, 180.0))
    return q


def test_the_reach_box_reject_changes_no_evaluation() -> None:
    """Along a 12110 approach, holding 12110 with 40 other MAPs (copies far away, copies
    150 m to 1.2 km off whose reach boxes end near the fixes, copies a few metres off that
    overlap 12110, and an older copy of 12110) gives the same Evaluation and state at every
    fix as the same MAPs with the reach box disabled: the reject skips only MAPs that no
    matcher could match."""
    g = _geometry()
    held = [_prepared(g, T0 - 5.0)]  # an older copy of 12110
    held += [_prepared(_moved(g, 30_000 + k, 150_000 * (k % 5), 150_000 * (k // 5)), T0 - 1.0)
             for k in range(1, 20)]  # fmt: skip
    held += [_prepared(_moved(g, 31_000 + k, 15_000 * k * (-1) ** k, 9_000 * k), T0 - 1.0)
             for k in range(1, 17)]  # fmt: skip
    held += [_prepared(_moved(g, 32_000 + k, 30 * k, -20 * k), T0 - 1.0) for k in range(1, 5)]
    held.insert(10, _prepared(g, T0 - 1.0))
    unboxed = [_unboxed(p) for p in held]
    config = AppConfig()
    s1, s2 = AppState(), AppState()
    for fix in _fixes_along_lane(2, 160):
        e1, s1 = evaluate(fix, held, (), s1, config)
        e2, s2 = evaluate(fix, unboxed, (), s2, config)
        assert e1 == e2
        assert s1 == s2


def test_newest_per_intersection_keeps_first_arrival_order_and_the_newest() -> None:
    """One MAP per intersection, the newest received (ties: the first), in the order of
    each intersection's first appearance; stale ones left out."""
    g = _geometry()
    a1 = _prepared(g, 100.0)
    b = _prepared(_moved(g, 9, 500_000, 0), 101.0)
    a2 = _prepared(g, 102.0)
    a3 = _prepared(g, 102.0)  # same time as a2: a2 stays
    old = _prepared(_moved(g, 8, 0, 500_000), 10.0)
    got = _newest_per_intersection([a1, b, old, a2, a3], 103.0, 60.0)
    assert got == [a2, b]
    assert _newest_per_intersection([a1, b], 103.0, 60.0) == [a1, b]
    assert _newest_per_intersection([old], 103.0, 60.0) == []


def test_find_spat_by_intersection_takes_the_newest_state_of_that_intersection() -> None:
    """The SPaT lookup by intersection id: states of other ids are never taken, the
    newest message time wins, a region mismatch is skipped."""

    def spat(ident: int, region: int | None, ts_ms: int) -> Spat:
        ist = IntersectionState(
            id=IntersectionReferenceId(id=ident, region=region),
            revision=1,
            status=IntersectionStatus(0),
            states=(
                MovementState(
                    signal_group=1,
                    events=(
                        MovementEvent(
                            state=MovementPhaseState.STOP_AND_REMAIN,
                            timing=TimeChangeDetails(min_end_ds=100, max_end_ds=100),
                        ),
                    ),
                ),
            ),
            moy=math.floor((T0 - 1_704_067_200.0) / 60.0),
            timestamp_ms=ts_ms,
        )
        return Spat(intersections=(ist,))

    r1 = ReceivedSpat(spat=spat(12110, None, 1000), receive_unix_s=T0)
    r2 = ReceivedSpat(spat=spat(12111, None, 5000), receive_unix_s=T0)
    r3 = ReceivedSpat(spat=spat(12110, None, 3000), receive_unix_s=T0)
    r4 = ReceivedSpat(spat=spat(12110, 7, 4000), receive_unix_s=T0)
    found = _find_spat((None, 12110), [r1, r2, r3])
    assert found is not None
    assert found[3] is r3
    found = _find_spat((5, 12110), [r1, r4])
    assert found is not None
    assert found[3] is r1  # region 7 is not region 5
    assert _find_spat((None, 999), [r1, r2]) is None
