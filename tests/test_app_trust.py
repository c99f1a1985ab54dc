"""Issue 13 (application layer) and issue 17 item 4: reserved DSeconds, receive times,
trust across phases, conflicting SPaTs, far fixes, argument types, numpy scalars, and the
split of ``no-spat``."""

from __future__ import annotations

import json
import math
from dataclasses import replace
from pathlib import Path
from typing import Final

import numpy as np
import pytest

from glosa_core import MovementPhaseState
from glosa_core._check import check_finite, check_int, check_range, check_unix_time
from glosa_core.app import (
    AppConfig,
    AppState,
    Evaluation,
    Fix,
    PreparedMap,
    Reason,
    ReceivedSpat,
    evaluate,
    prepare_map,
)
from glosa_core.batch import GroupSignal, approach_geodetic_array
from glosa_core.cli import main
from glosa_core.errors import InvalidInputError
from glosa_core.frame import MATCH_RANGE_M
from glosa_core.glosa import ApproachState
from glosa_core.lanematch import MatchStatus
from glosa_core.spat import Spat
from glosa_core.timemark import message_time_unix
from tests._build import raises_wrong_type, wrong_type_when_compiled
from tests._samples import require_sample
from tests.test_app import (
    CONFIG,
    EXAMPLE_ID,
    T0,
    _stamp,
    example_map,
    example_prepared,
    fix_on_lane1,
    run,
    spat,
)

S = MovementPhaseState
RED: Final = S.STOP_AND_REMAIN
GREEN: Final = S.PROTECTED_MOVEMENT_ALLOWED


def _refused(ev: Evaluation, reason: Reason) -> None:
    assert ev.reason is reason
    assert not ev.warning
    assert ev.approach_state is ApproachState.NO_RECOMMENDATION
    assert ev.min_speed_mps is None
    assert ev.max_speed_mps is None


def _with_timestamp(message: Spat, ms: int) -> Spat:
    ist = message.intersections[0]
    return Spat(intersections=(replace(ist, timestamp_ms=ms),))


# ---------------------------------------------------------------------------------------
# item 1: DSecond 61000..65534
# ---------------------------------------------------------------------------------------


@pytest.mark.parametrize("ms", [61000, 62000, 65534])
def test_reserved_dsecond_is_a_reason_not_an_exception(ms: int) -> None:
    bad = _with_timestamp(spat(T0, (RED, 10.0, 10.0)), ms)
    received = [ReceivedSpat(spat=bad, receive_unix_s=T0)]
    f = fix_on_lane1(40.0, T0 + 0.1, speed=11.0)
    ev, _ = evaluate(f, example_prepared(), received, AppState(), CONFIG)
    _refused(ev, Reason.SPAT_TIME_INVALID)
    assert ev.spat_age_s is None


def test_reserved_dsecond_is_refused_whatever_the_order_it_is_held_in() -> None:
    good = spat(T0, (RED, 10.0, 10.0))
    bad = _with_timestamp(good, 61000)
    f = fix_on_lane1(40.0, T0 + 0.1, speed=11.0)
    for held in ([good, bad], [bad, good]):
        received = [ReceivedSpat(spat=s, receive_unix_s=T0 + 0.05) for s in held]
        ev, _ = evaluate(f, example_prepared(), received, AppState(), CONFIG)
        _refused(ev, Reason.SPAT_TIME_INVALID)


def test_a_received_spat_holds_each_state_with_its_message_time_in_message_order() -> None:
    """ReceivedSpat computes each state's message time once (evaluate reads it on every
    fix): moy and timeStamp resolved against the receive time (the state's moy, else the
    SPaT's), the receive time without a timeStamp, infinity for a reserved one; states
    grouped by intersection id in message order."""
    base = spat(T0, (RED, 10.0, 10.0)).intersections[0]
    other = replace(base, id=replace(base.id, id=EXAMPLE_ID + 1))
    own_moy = replace(base, moy=1000, timestamp_ms=1234)
    no_stamp = replace(base, timestamp_ms=None)
    reserved = replace(other, timestamp_ms=61000)
    message = Spat(intersections=(base, reserved, own_moy, no_stamp), moy=2000)
    receive = T0 + 0.05
    held = ReceivedSpat(spat=message, receive_unix_s=receive)

    def resolved(moy: int, ms: int | None) -> float:
        t = message_time_unix(moy=moy, timestamp_ms=ms, receive_unix_s=receive)
        return receive if t is None else t

    assert held._by_id == {
        EXAMPLE_ID: (
            (base, resolved(2000, base.timestamp_ms)),
            (own_moy, resolved(1000, 1234)),
            (no_stamp, receive),
        ),
        EXAMPLE_ID + 1: ((reserved, math.inf),),
    }


# ---------------------------------------------------------------------------------------
# item 2: receive and fix times outside the years 1970..2999
# ---------------------------------------------------------------------------------------

BAD_TIMES: Final = (-1.0, -62135596800.0, 32503680000.0, 1e300)


@pytest.mark.parametrize("t", BAD_TIMES)
def test_receive_and_fix_times_outside_1970_to_2999_are_refused_at_construction(
    t: float,
) -> None:
    message = spat(T0, (RED, 10.0, 10.0))
    with pytest.raises(InvalidInputError, match=r"receive_unix_s.*1970\.\.2999"):
        ReceivedSpat(spat=message, receive_unix_s=t)
    with pytest.raises(InvalidInputError, match="receive_unix_s"):
        prepare_map(example_map(), receive_unix_s=t)
    p = example_prepared()[0]
    with pytest.raises(InvalidInputError, match="receive_unix_s"):
        PreparedMap(geometry=p.geometry, compiled=p.compiled, receive_unix_s=t)
    with pytest.raises(InvalidInputError, match="time_unix_s"):
        Fix(time_unix_s=t, lat_deg=40.0, lon_deg=-83.0, speed_mps=1.0)


def test_the_first_and_last_instants_of_the_range_are_accepted() -> None:
    assert check_unix_time("t", 0.0) == 0.0
    assert check_unix_time("t", 32503679999.999) == 32503679999.999
    assert Fix(time_unix_s=0, lat_deg=0.0, lon_deg=0.0, speed_mps=0.0).time_unix_s == 0.0


def test_replay_of_an_ode_spat_received_in_year_1_exits_2_with_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """An ODE odeReceivedAt of 0001-01-01 reaches ReceivedSpat through the replay: one
    line on stderr naming the receive time and its range, exit 2, no traceback."""
    sample = require_sample("jpo-ode__12111_SPAT__ode-json-v8.json")
    doc = json.loads(sample.read_text())
    doc["metadata"]["odeReceivedAt"] = "0001-01-01T00:00:00Z"
    spat_path = tmp_path / "spat.json"
    spat_path.write_text(json.dumps(doc))
    drive = tmp_path / "drive.csv"
    drive.write_text("time,lat,lon,speed,heading\n1733852080.0,40.0,-83.0,5.0,90\n")
    map_path = require_sample("jpo-ode__12110_MAP__ode-json-v8.json")
    code = main(["replay", "--map", str(map_path), "--spat", str(spat_path), "--drive", str(drive)])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1
    assert "receive_unix_s" in err
    assert "1970..2999" in err
    assert "Traceback" not in err


# ---------------------------------------------------------------------------------------
# item 7: trust across phases
# ---------------------------------------------------------------------------------------


def _feed(
    messages: list[tuple[float, Spat]], state: AppState | None = None, distance: float = 60.0
) -> tuple[list[Evaluation], AppState]:
    """One fix 0.05 s after each message, holding that message only."""
    out: list[Evaluation] = []
    st_ = state or AppState()
    for t, message in messages:
        f = fix_on_lane1(distance, t + 0.05, speed=11.0)
        received = [ReceivedSpat(spat=message, receive_unix_s=t + 0.02)]
        ev, st_ = evaluate(f, example_prepared(), received, st_, CONFIG)
        out.append(ev)
    return out, st_


def test_a_green_before_the_red_min_end_is_refused_and_so_is_the_red_after_it() -> None:
    """The issue's case: a red promising 20 s turns green 0.1 s later, then red again.
    The red is trusted; the green breaks its promise; the red after it is untrusted too
    (the source has contradicted itself) until the red's promise has expired."""
    end = T0 + 20.0
    seq = [
        (T0, spat(T0, (RED, 20.0, 20.0))),
        (T0 + 0.1, spat(T0 + 0.1, (GREEN, 15.0, 15.0))),
        (T0 + 0.2, spat(T0 + 0.2, (RED, end - T0 - 0.2, end - T0 - 0.2))),
        (T0 + 5.0, spat(T0 + 5.0, (RED, end - T0 - 5.0, end - T0 - 5.0))),
    ]
    evs, state = _feed(seq)
    assert evs[0].reason is Reason.OK
    assert evs[0].warning  # 60 m at 11 m/s against 20 s of red
    _refused(evs[1], Reason.PHASE_CHANGED_BEFORE_MIN_END)
    _refused(evs[2], Reason.UNTRUSTED_AFTER_CONTRADICTION)
    _refused(evs[3], Reason.UNTRUSTED_AFTER_CONTRADICTION)
    assert state.untrusted_until_unix_s is not None
    assert state.untrusted_until_unix_s >= T0 + 20.0 - 0.06
    # once every promise has expired (the green's 15 s and the red's 20 s), trust resumes
    later, _ = _feed([(T0 + 20.0, spat(T0 + 20.0, (GREEN, 25.0, 25.0)))], state)
    assert later[0].reason is Reason.OK


def test_a_change_of_phase_at_the_promised_min_end_is_trusted() -> None:
    seq = [
        (T0, spat(T0, (RED, 2.0, 2.0))),
        (T0 + 1.0, spat(T0 + 1.0, (RED, 1.0, 1.0))),
        (T0 + 2.0, spat(T0 + 2.0, (GREEN, 20.0, 20.0))),
    ]
    evs, state = _feed(seq)
    assert [e.reason for e in evs] == [Reason.OK] * 3
    assert state.untrusted_until_unix_s is None


def test_every_promise_made_while_untrusted_must_expire_before_trust_resumes() -> None:
    """After a contradiction, a later message promising a later end extends the
    distrust: a message before that end is still refused."""
    seq = [
        (T0, spat(T0, (RED, 5.0, 5.0))),
        (T0 + 0.1, spat(T0 + 0.1, (GREEN, 3.0, 3.0))),  # breaks the red's 5 s
        (T0 + 0.2, spat(T0 + 0.2, (RED, 12.0, 12.0))),  # promises T0 + 12.2
        (T0 + 6.0, spat(T0 + 6.0, (GREEN, 20.0, 20.0))),  # past 5 s, before 12.2 s
    ]
    evs, _ = _feed(seq)
    _refused(evs[1], Reason.PHASE_CHANGED_BEFORE_MIN_END)
    _refused(evs[2], Reason.UNTRUSTED_AFTER_CONTRADICTION)
    _refused(evs[3], Reason.UNTRUSTED_AFTER_CONTRADICTION)


def test_min_end_moving_earlier_also_leaves_the_movement_untrusted() -> None:
    seq = [
        (T0, spat(T0, (RED, 10.0, 10.0))),
        (T0 + 0.1, spat(T0 + 0.1, (RED, 5.0, 5.0))),  # 5 s earlier
        (T0 + 0.2, spat(T0 + 0.2, (RED, 9.8, 9.8))),  # back to the old promise
    ]
    evs, _ = _feed(seq)
    _refused(evs[1], Reason.MIN_END_MOVED_EARLIER)
    _refused(evs[2], Reason.UNTRUSTED_AFTER_CONTRADICTION)


def test_two_spats_of_one_time_with_opposite_states_conflict_whatever_the_order() -> None:
    red = spat(T0, (RED, 10.0, 10.0))
    green = spat(T0, (GREEN, 10.0, 10.0))
    f = fix_on_lane1(40.0, T0 + 0.1, speed=11.0)
    for held in ([red, green], [green, red]):
        received = [ReceivedSpat(spat=s, receive_unix_s=T0 + 0.05) for s in held]
        ev, state = evaluate(f, example_prepared(), received, AppState(), CONFIG)
        _refused(ev, Reason.SPAT_CONFLICT)
        assert state.untrusted_until_unix_s is not None


def test_the_same_spat_held_twice_is_not_a_conflict() -> None:
    red = spat(T0, (RED, 10.0, 10.0))
    f = fix_on_lane1(40.0, T0 + 0.1, speed=11.0)
    received = [
        ReceivedSpat(spat=red, receive_unix_s=T0 + 0.05),
        ReceivedSpat(spat=spat(T0, (RED, 10.0, 10.0)), receive_unix_s=T0 + 0.07),
    ]
    ev, _ = evaluate(f, example_prepared(), received, AppState(), CONFIG)
    assert ev.reason is Reason.OK
    assert ev.warning


def test_an_older_held_spat_whose_promise_the_newest_breaks_is_a_conflict() -> None:
    """Two sources held together: the older says red for 10 s, the newer (0.05 s later)
    says green. Whatever the order they are held in, neither is trusted."""
    older = spat(T0, (RED, 10.0, 10.0))
    newer = spat(T0 + 0.05, (GREEN, 10.0, 10.0))
    f = fix_on_lane1(40.0, T0 + 0.1, speed=11.0)
    for held in ([older, newer], [newer, older]):
        received = [ReceivedSpat(spat=s, receive_unix_s=_stamp(s) + 0.01) for s in held]
        ev, _ = evaluate(f, example_prepared(), received, AppState(), CONFIG)
        _refused(ev, Reason.SPAT_CONFLICT)


def test_an_out_of_order_spat_that_the_trusted_one_contradicts_is_a_conflict() -> None:
    """Source A (newer) is trusted first; source B's older message then arrives saying
    green until T0 + 10: A's red at T0 + 0.1 breaks B's promise. The layer refuses, and
    A's next message too."""
    _, state = _feed([(T0 + 0.1, spat(T0 + 0.1, (RED, 10.0, 10.0)))])
    b = spat(T0, (GREEN, 10.0, 10.0))
    f = fix_on_lane1(59.0, T0 + 0.2, speed=11.0)
    ev, state = evaluate(
        f, example_prepared(), [ReceivedSpat(spat=b, receive_unix_s=T0 + 0.15)], state, CONFIG
    )
    _refused(ev, Reason.SPAT_CONFLICT)
    evs, _ = _feed([(T0 + 0.3, spat(T0 + 0.3, (RED, 9.8, 9.8)))], state)
    _refused(evs[0], Reason.UNTRUSTED_AFTER_CONTRADICTION)


# ---------------------------------------------------------------------------------------
# item 8: fixes far from the intersection
# ---------------------------------------------------------------------------------------


def _antipode_of(f: Fix) -> Fix:
    """The point on the far side of the Earth whose tangent-plane east and north are the
    fix's (about 12 700 km through the Earth): found by Newton steps from the antipode."""
    frame = example_prepared()[0].compiled.frame
    target = frame._east_north_fast(f.lat_deg, f.lon_deg)
    lat = -f.lat_deg
    lon = f.lon_deg + 180.0 if f.lon_deg <= 0.0 else f.lon_deg - 180.0
    h = 1e-6
    for _ in range(8):
        e0, n0 = frame._east_north_fast(lat, lon)
        e1, n1 = frame._east_north_fast(lat + h, lon)
        e2, n2 = frame._east_north_fast(lat, lon + h)
        a, b, c, d = (e1 - e0) / h, (e2 - e0) / h, (n1 - n0) / h, (n2 - n0) / h
        re, rn = target[0] - e0, target[1] - n0
        det = a * d - b * c
        lat += (d * re - b * rn) / det
        lon += (a * rn - c * re) / det
    return replace(f, lat_deg=lat, lon_deg=lon)


def test_a_fix_at_the_antipode_of_the_intersection_matches_no_lane() -> None:
    f = fix_on_lane1(40.0, T0 + 0.1, speed=11.0)
    far = _antipode_of(f)
    frame = example_prepared()[0].compiled.frame
    east, north = frame._east_north_fast(far.lat_deg, far.lon_deg)
    assert math.hypot(east - (-12.0 - 40.0), north + 1.83) < 0.01  # lane 1's east and north
    ev, _ = run(far, [spat(T0, (RED, 10.0, 10.0))])
    _refused(ev, Reason.NO_LANE)
    assert ev.lane_id is None


def test_a_held_lane_is_not_kept_by_a_fix_beyond_the_match_range() -> None:
    ev, state = run(fix_on_lane1(40.0, T0 + 0.1, speed=11.0), [spat(T0, (RED, 10.0, 10.0))])
    assert ev.lane_id == 1
    far = _antipode_of(fix_on_lane1(39.0, T0 + 0.2, speed=11.0))
    ev, _ = run(far, [spat(T0 + 0.1, (RED, 9.9, 9.9))], state)
    _refused(ev, Reason.NO_LANE)


def test_match_range_is_10_km_and_the_batch_path_applies_it() -> None:
    assert MATCH_RANGE_M == 10_000.0
    c = example_prepared()[0].compiled
    near = fix_on_lane1(40.0, T0, speed=11.0)
    far = _antipode_of(near)
    green = GroupSignal(phase_state=GREEN, remaining_s=5.0, window_start_s=0.0, window_end_s=5.0)
    r = approach_geodetic_array(
        c,
        [near.lat_deg, far.lat_deg],
        [near.lon_deg, far.lon_deg],
        [90.0, 90.0],
        [11.0, 11.0],
        signals={2: green},
        speed_limit_mps=13.9,
    )
    assert r.match.lane_id.tolist() == [1, -1]
    assert r.match.status.tolist()[1] == MatchStatus.NO_LANE_NEARBY.value


# ---------------------------------------------------------------------------------------
# item 12: wrong argument types in evaluate
# ---------------------------------------------------------------------------------------


def test_evaluate_names_the_argument_and_the_index_of_a_wrong_item() -> None:
    f = fix_on_lane1(40.0, T0 + 0.1, speed=11.0)
    ok_spat = ReceivedSpat(spat=spat(T0, (RED, 10.0, 10.0)), receive_unix_s=T0)
    maps = example_prepared()
    cases: list[tuple[object, object, str]] = [
        ((*maps, example_map()), [ok_spat], r"maps\[1\]"),
        ((maps,), [ok_spat], r"maps\[0\]"),  # prepare_map's tuple inside maps
        (maps, [ok_spat, ok_spat.spat], r"spats\[1\]"),
        (maps, [None], r"spats\[0\]"),
        (None, [ok_spat], r"^maps must be a sequence"),
        (maps, None, r"^spats must be a sequence"),
        ("maps", [ok_spat], r"^maps must be a sequence"),
    ]
    for m, s_, pattern in cases:
        with pytest.raises(InvalidInputError, match=pattern):
            evaluate(f, m, s_, AppState(), CONFIG)  # type: ignore[arg-type]


def test_received_spat_and_prepared_map_refuse_wrong_types() -> None:
    with raises_wrong_type("spat"):
        ReceivedSpat(spat=example_map(), receive_unix_s=T0)  # type: ignore[arg-type]
    with raises_wrong_type("message"):
        prepare_map(spat(T0, (RED, 1.0, 1.0)), receive_unix_s=T0)  # type: ignore[arg-type]


# ---------------------------------------------------------------------------------------
# item 13: numpy scalars
# ---------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "kind",
    [
        np.float64,  # a subclass of float: accepted by both builds
        pytest.param(np.float32, marks=wrong_type_when_compiled),
        pytest.param(np.int64, marks=wrong_type_when_compiled),
        pytest.param(np.int32, marks=wrong_type_when_compiled),
    ],
)
def test_numpy_real_scalars_are_accepted_where_a_float_is_expected(kind: type) -> None:
    assert type(check_finite("x", kind(3))) is float
    assert check_range("x", kind(3), 0.0, 5.0) == 3.0
    f = fix_on_lane1(40.0, T0 + 0.1, speed=11.0)
    g = Fix(
        time_unix_s=np.float64(f.time_unix_s),
        lat_deg=np.float64(f.lat_deg),
        lon_deg=np.float64(f.lon_deg),
        speed_mps=kind(11),
        heading_deg=kind(90),
    )
    for name in ("time_unix_s", "lat_deg", "lon_deg", "speed_mps", "heading_deg"):
        assert type(getattr(g, name)) is float  # converted at the boundary
    ev_f, _ = run(f, [spat(T0, (RED, 10.0, 10.0))])
    ev_g, _ = run(g, [spat(T0, (RED, 10.0, 10.0))])
    assert ev_g == ev_f
    assert (
        type(ReceivedSpat(spat=spat(T0, (RED, 1.0, 1.0)), receive_unix_s=kind(T0)).receive_unix_s)
        is float
    )


def test_numpy_integers_where_an_int_is_expected_get_a_message_naming_the_type() -> None:
    with pytest.raises(InvalidInputError, match=r"a Python int \(convert numpy integers"):
        check_int("signal_group", np.int64(2), 1, 255)
    with pytest.raises(InvalidInputError, match="a finite number"):
        check_finite("x", np.bool_(True))


# ---------------------------------------------------------------------------------------
# issue 17 item 4: no-spat split
# ---------------------------------------------------------------------------------------


def test_nothing_held_yet_is_spat_not_received_yet() -> None:
    ev, _ = evaluate(fix_on_lane1(40.0, T0 + 0.1), example_prepared(), [], AppState(), CONFIG)
    _refused(ev, Reason.SPAT_NOT_RECEIVED_YET)


def test_a_spat_received_after_the_fix_is_not_received_yet() -> None:
    message = spat(T0, (RED, 10.0, 10.0))
    received = [ReceivedSpat(spat=message, receive_unix_s=T0 + 5.2)]
    ev, _ = evaluate(fix_on_lane1(40.0, T0 + 0.1), example_prepared(), received, AppState(), CONFIG)
    _refused(ev, Reason.SPAT_NOT_RECEIVED_YET)


def test_spats_only_for_other_intersections_are_no_spat_for_intersection() -> None:
    other = spat(T0, (RED, 10.0, 10.0), ident=EXAMPLE_ID + 1)
    received = [ReceivedSpat(spat=other, receive_unix_s=T0)]
    ev, _ = evaluate(fix_on_lane1(40.0, T0 + 0.1), example_prepared(), received, AppState(), CONFIG)
    _refused(ev, Reason.NO_SPAT_FOR_INTERSECTION)
    assert "no-spat" not in {r.value for r in Reason}


def test_config_default_is_used_by_the_tests() -> None:
    # the helpers above rely on lane acquisition after one fix
    assert AppConfig(lane_acquire_fixes=1) == CONFIG


def test_a_late_message_with_nothing_trusted_still_guards_against_the_next_one() -> None:
    """Regression (found by the contradiction property): with no trusted reference (the
    last message used had an end in the past), a red promising 6 s that arrives late
    (out of order) used to be dropped unseen, so a second source's green 0.5 s later was
    trusted and shown. The late red is never displayed, but it becomes the reference: the
    green then breaks its promise and is refused."""
    seq = [
        (T0 + 0.5, spat(T0 + 0.5, (GREEN, -0.25, -0.25))),  # end passed: nothing trusted
        (T0 + 0.25, spat(T0 + 0.25, (RED, 6.0, 6.0))),  # late, promises red until T0 + 6.25
        (T0 + 0.75, spat(T0 + 0.75, (GREEN, 5.5, 5.5))),  # green before the red's end
    ]
    evs, state = _feed(seq)
    _refused(evs[0], Reason.END_TIME_PASSED)
    assert evs[1].reason in {Reason.SPAT_OUT_OF_ORDER, Reason.SPAT_CONFLICT}
    _refused(evs[1], evs[1].reason)
    _refused(evs[2], evs[2].reason)
    assert evs[2].reason is not Reason.OK
    assert state.untrusted_until_unix_s is not None


def test_distrust_survives_the_lane_being_dropped_and_acquired_again() -> None:
    """The trust memory belongs to the intersection's SPaT stream, not to the lane: after
    a contradiction, losing the lane (fixes far away until it is dropped) and acquiring
    it again does not make a message sent before the broken promise's end trusted."""
    seq = [
        (T0, spat(T0, (RED, 20.0, 20.0))),
        (T0 + 0.1, spat(T0 + 0.1, (GREEN, 15.0, 15.0))),  # breaks the red's 20 s
    ]
    evs, state = _feed(seq)
    _refused(evs[1], Reason.PHASE_CHANGED_BEFORE_MIN_END)
    away = fix_on_lane1(60.0, T0 + 0.2, speed=11.0)
    for k in range(CONFIG.lane_drop_fixes + CONFIG.lane_coast_fixes + 2):
        far = _antipode_of(replace(away, time_unix_s=T0 + 0.2 + 0.1 * k))
        ev, state = evaluate(far, example_prepared(), [], state, CONFIG)
        assert ev.reason is Reason.NO_LANE
    assert state.lane_id is None  # the lane was dropped
    back = T0 + 3.0
    evs, state = _feed([(back + 0.1 * k, spat(back, (RED, 5.0, 5.0))) for k in range(3)], state)
    assert state.lane_id is not None  # acquired again
    for ev in evs:
        assert not ev.warning
        assert ev.min_speed_mps is None
    assert evs[-1].reason is Reason.UNTRUSTED_AFTER_CONTRADICTION


def test_distrust_holds_for_every_movement_of_the_intersection() -> None:
    """The distrust after a contradiction is the source's: a message about another signal
    group of the same intersection, sent before the broken promise's end, is refused."""
    seq = [
        (T0, spat(T0, (RED, 20.0, 20.0))),
        (T0 + 0.1, spat(T0 + 0.1, (GREEN, 15.0, 15.0))),  # breaks the red's 20 s
    ]
    _, state = _feed(seq)
    assert state.signal_group is not None
    other = state._replace(signal_group=state.signal_group + 1, timing_memory=None)
    evs, _ = _feed([(T0 + 1.0, spat(T0 + 1.0, (RED, 5.0, 5.0)))], other)
    _refused(evs[0], Reason.UNTRUSTED_AFTER_CONTRADICTION)
