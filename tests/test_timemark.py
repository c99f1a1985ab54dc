"""TimeMark and message-time decoding (issue 2)."""

from __future__ import annotations

import calendar
import contextlib
import math
import re

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from glosa_core import (
    DEFAULT_PAST_TOLERANCE_S,
    InvalidInputError,
    J2735Edition,
    encode_time_mark,
    message_time_unix,
    seconds_of_hour,
    seconds_since,
    seconds_since_array,
    seconds_until,
    seconds_until_array,
    time_mark_seconds,
    time_mark_seconds_array,
)
from tests._build import ARGUMENT_ERRORS, bool_converted_when_compiled, wrong_type_when_compiled

E16 = J2735Edition.J2735_2016
E23 = J2735Edition.J2735_2023
EDITIONS = (E16, E23)
QUANTUM_S = 0.05  # half a tenth: the rounding bound of encode_time_mark
ATOL_S = 1e-9

# ---------------------------------------------------------------------------------------
# every boundary and sentinel, both editions
# ---------------------------------------------------------------------------------------

# mark -> expected seconds, or "error"; None = unknown; inf = indefinite
BOUNDARIES: dict[J2735Edition, dict[int, float | str | None]] = {
    E16: {
        -1: "error",
        0: 0.0,
        35999: 3599.9,
        36000: math.inf,
        36001: None,
        36009: "error",
        36010: "error",
        36110: "error",
        36111: "error",
        36112: "error",
    },
    E23: {
        -1: "error",
        0: 0.0,
        35999: 3599.9,
        36000: 3600.0,
        36001: 3600.1,
        36009: 3600.9,
        36010: "error",
        36110: "error",
        36111: None,
        36112: "error",
    },
}


@pytest.mark.parametrize(
    ("edition", "mark", "expected"),
    [(ed, m, exp) for ed, table in BOUNDARIES.items() for m, exp in table.items()],
)
def test_time_mark_boundaries_and_sentinels(
    edition: J2735Edition, mark: int, expected: float | str | None
) -> None:
    if expected == "error":
        with pytest.raises(InvalidInputError, match="mark_ds"):
            time_mark_seconds(mark, edition=edition)
        with pytest.raises(InvalidInputError, match="marks_ds"):
            time_mark_seconds_array([0, mark], edition=edition)
        return
    got = time_mark_seconds(mark, edition=edition)
    arr = time_mark_seconds_array([mark], edition=edition)[0]
    if expected is None:
        assert got is None
        assert math.isnan(arr)
    else:
        assert isinstance(expected, float)
        assert got == pytest.approx(expected, abs=ATOL_S)
        assert arr == pytest.approx(expected, abs=ATOL_S)


def test_2016_leap_second_marks_are_ordinary_values() -> None:
    assert time_mark_seconds(35991, edition=E16) == pytest.approx(3599.1)


@pytest.mark.parametrize(
    "bad",
    [
        pytest.param(True, marks=bool_converted_when_compiled),
        pytest.param(False, marks=bool_converted_when_compiled),
        *(pytest.param(bad, marks=wrong_type_when_compiled) for bad in (1.0, "100", None, 22120.5)),
    ],
)
def test_non_integer_marks_are_refused(bad: object) -> None:
    with pytest.raises(InvalidInputError):
        time_mark_seconds(bad, edition=E16)  # type: ignore[arg-type]


def test_edition_must_be_explicit_enum() -> None:
    with pytest.raises(InvalidInputError, match="edition"):
        time_mark_seconds(0, edition="2016")  # type: ignore[arg-type]


def test_array_refuses_float_and_bool_dtypes() -> None:
    with pytest.raises(InvalidInputError):
        time_mark_seconds_array(np.array([1.0, 2.0]), edition=E16)
    with pytest.raises(InvalidInputError):
        time_mark_seconds_array(np.array([True]), edition=E16)


def test_array_error_names_first_bad_index() -> None:
    with pytest.raises(InvalidInputError, match=r"marks_ds\[2\]") as info:
        time_mark_seconds_array([0, 1, 36050, 40000], edition=E23)
    assert info.value.value == 36050


# ---------------------------------------------------------------------------------------
# hour rule, rollover, tolerance
# ---------------------------------------------------------------------------------------


def test_rollover_into_next_hour() -> None:
    assert seconds_until(100, 3590.0, edition=E16) == pytest.approx(20.0)


def test_small_past_gives_small_negative_not_an_hour() -> None:
    # A peer bug: a mark 0.1 s stale became +3599.9 s.
    assert seconds_until(999, 100.0, edition=E16) == pytest.approx(-0.1)
    # Across the top of the hour too: 0.3 s ago in the previous hour.
    assert seconds_until(35999, 0.2, edition=E16) == pytest.approx(-0.3)


def test_past_beyond_tolerance_is_next_hour() -> None:
    now = 1000.0
    mark = round((now - DEFAULT_PAST_TOLERANCE_S - 0.1) * 10)
    assert seconds_until(mark, now, edition=E16) == pytest.approx(3600 - 60.1)


def test_no_rollover_when_minute_is_past_50() -> None:
    # A peer bug: an hour added only "if minute > 50 and mark < 6000". At minute 10 a mark
    # of 500 (0:50) is 50 min later... no: it is in the next hour, 3600 - 600 + 50 s ahead.
    assert seconds_until(500, 600.0, edition=E16) == pytest.approx(3050.0)


def test_indefinite_and_unknown() -> None:
    assert seconds_until(36000, 10.0, edition=E16) == math.inf
    assert seconds_until(36001, 10.0, edition=E16) is None
    assert seconds_until(36111, 10.0, edition=E23) is None
    assert seconds_since(36000, 10.0, edition=E16) == -math.inf


def test_2023_leap_second_mark_is_in_current_hour() -> None:
    assert seconds_until(36005, 3599.0, edition=E23) == pytest.approx(1.5)
    assert seconds_until(36005, 10.0, edition=E23) == pytest.approx(3590.5)


def test_now_inside_leap_second_next_hour_starts_at_3601() -> None:
    assert seconds_until(10, 3600.5, edition=E23) == pytest.approx(1.5)


def test_start_time_resolved_backwards() -> None:
    assert seconds_since(35950, 10.0, edition=E16) == pytest.approx(15.0)
    assert seconds_since(1000, 150.0, edition=E16) == pytest.approx(50.0)
    # 2 s in the future (skew) is a small negative, not 3598 s ago
    assert seconds_since(1020, 100.0, edition=E16) == pytest.approx(-2.0)


def test_previous_hours_leap_second_start() -> None:
    assert seconds_since(36000, 0.0, edition=E23) == pytest.approx(1.0)


@pytest.mark.parametrize("now", [-0.1, 3601.0, math.nan, math.inf])
def test_now_outside_hour_is_refused(now: float) -> None:
    with pytest.raises(InvalidInputError, match="now_s"):
        seconds_until(0, now, edition=E16)
    with pytest.raises(InvalidInputError, match="now_s"):
        seconds_until_array([0], [now], edition=E16)


now_st = st.floats(min_value=0.0, max_value=3599.999, allow_nan=False)


@settings(max_examples=400, deadline=None)
@given(
    now=now_st,
    offset=st.floats(
        -DEFAULT_PAST_TOLERANCE_S + QUANTUM_S, 3600 - DEFAULT_PAST_TOLERANCE_S - QUANTUM_S - 1e-6
    ),
)
def test_property_encode_then_decode_recovers_offset(now: float, offset: float) -> None:
    """For every now in the hour and offset in [-tol, 3600 - tol), less the 0.05 s the
    tenth's rounding can move an offset across either edge: decode(encode(offset)) equals
    the offset within 0.05 s, in both editions. (The window holds exactly 36000 tenths,
    so within 0.05 s of its edges two offsets an hour apart share one mark.)"""
    for ed in EDITIONS:
        mark = encode_time_mark(offset, now, edition=ed)
        got = seconds_until(mark, now, edition=ed)
        assert got is not None
        assert abs(got - offset) <= QUANTUM_S + 1e-6


@settings(max_examples=300, deadline=None)
@given(
    unix_hour=st.integers(0, 20_000_000),
    now=now_st,
    mark=st.integers(0, 35999),
)
def test_property_result_independent_of_which_hour(unix_hour: int, now: float, mark: int) -> None:
    """The decoded offset depends only on the time within the hour, not on the hour."""
    t = unix_hour * 3600.0 + now
    now_of_hour = seconds_of_hour(t)
    assert seconds_until(mark, now_of_hour, edition=E16) == pytest.approx(
        seconds_until(mark, now, edition=E16), abs=1e-5
    )


@settings(max_examples=200, deadline=None)
@given(
    marks=st.lists(st.integers(0, 36001), min_size=1, max_size=50),
    now=st.floats(0.0, 3600.999, allow_nan=False),
    tol=st.floats(0.0, 1800.0),
)
def test_property_scalar_equals_array_twin(marks: list[int], now: float, tol: float) -> None:
    """seconds_until_array and seconds_since_array equal their scalar twins element-wise."""
    until = seconds_until_array(marks, now, edition=E16, past_tolerance_s=tol)
    since = seconds_since_array(marks, now, edition=E16, future_tolerance_s=tol)
    for i, m in enumerate(marks):
        u = seconds_until(m, now, edition=E16, past_tolerance_s=tol)
        s = seconds_since(m, now, edition=E16, future_tolerance_s=tol)
        assert math.isnan(until[i]) if u is None else until[i] == pytest.approx(u, abs=1.5e-9)
        assert math.isnan(since[i]) if s is None else since[i] == pytest.approx(s, abs=1.5e-9)


@settings(max_examples=200, deadline=None)
@given(
    marks=st.lists(st.sampled_from([0, 1, 35999, 36000, 36001, 36005, 36009, 36111]), min_size=1),
    now=st.floats(0.0, 3600.999, allow_nan=False),
)
def test_property_scalar_equals_array_twin_2023(marks: list[int], now: float) -> None:
    """The 2023 twins agree with the scalar functions, leap-second marks included."""
    until = seconds_until_array(marks, now, edition=E23)
    since = seconds_since_array(marks, now, edition=E23)
    for i, m in enumerate(marks):
        u = seconds_until(m, now, edition=E23)
        s = seconds_since(m, now, edition=E23)
        assert math.isnan(until[i]) if u is None else until[i] == pytest.approx(u, abs=1.5e-9)
        assert math.isnan(since[i]) if s is None else since[i] == pytest.approx(s, abs=1.5e-9)


@settings(max_examples=200, deadline=None)
@given(now=now_st, mark=st.integers(0, 35999))
def test_property_until_lies_in_documented_window(now: float, mark: int) -> None:
    """seconds_until is in [-tol, 3600 - tol) and seconds_since in [-tol, 3600 - tol)."""
    u = seconds_until(mark, now, edition=E16)
    s = seconds_since(mark, now, edition=E16)
    assert u is not None
    assert s is not None
    tol = DEFAULT_PAST_TOLERANCE_S
    assert -tol <= u < 3600 - tol
    assert -tol <= s < 3600 - tol


anything = st.one_of(
    st.integers(),
    st.floats(),
    st.none(),
    st.text(max_size=5),
    st.booleans(),
)


@settings(max_examples=300, deadline=None)
@given(mark=anything, now=anything, tol=anything)
def test_property_only_documented_exceptions_escape(mark: object, now: object, tol: object) -> None:
    """For any int, float, None or string input only InvalidInputError escapes (and, in the
    compiled build, mypyc's TypeError for another type than the annotated one)."""
    for ed in EDITIONS:
        with contextlib.suppress(*ARGUMENT_ERRORS):
            time_mark_seconds(mark, edition=ed)  # type: ignore[arg-type]
        with contextlib.suppress(*ARGUMENT_ERRORS):
            seconds_until(mark, now, edition=ed, past_tolerance_s=tol)  # type: ignore[arg-type]
        with contextlib.suppress(*ARGUMENT_ERRORS):
            seconds_since(mark, now, edition=ed, future_tolerance_s=tol)  # type: ignore[arg-type]
        with contextlib.suppress(*ARGUMENT_ERRORS):
            encode_time_mark(mark, now, edition=ed)  # type: ignore[arg-type]
    with contextlib.suppress(*ARGUMENT_ERRORS):
        message_time_unix(moy=mark, timestamp_ms=now, receive_unix_s=tol)  # type: ignore[arg-type]


def test_encode_2023_refuses_over_an_hour_and_2016_gives_36000() -> None:
    assert encode_time_mark(3600.0, 0.0, edition=E16) == 36000
    with pytest.raises(InvalidInputError, match="seconds_from_now"):
        encode_time_mark(3600.0, 0.0, edition=E23)


# ---------------------------------------------------------------------------------------
# message time (moy + DSecond)
# ---------------------------------------------------------------------------------------


def _unix(text: str) -> float:
    m = re.fullmatch(r"(\d+)-(\d+)-(\d+)T(\d+):(\d+):(\d+)(?:\.(\d+))?Z", text)
    assert m is not None
    y, mo, d, h, mi, s = (int(g) for g in m.groups()[:6])
    frac = float("0." + m.group(7)) if m.group(7) else 0.0
    return calendar.timegm((y, mo, d, h, mi, s, 0, 0, 0)) + frac


def test_message_time_without_moy_takes_minute_at_or_before_receive() -> None:
    receive = _unix("2024-12-10T17:34:40.359Z")
    assert message_time_unix(moy=None, timestamp_ms=35176, receive_unix_s=receive) == (
        pytest.approx(_unix("2024-12-10T17:34:35.176Z"), abs=1e-6)
    )
    # 45 s in the minute is after the receive time: the previous minute's
    assert message_time_unix(moy=None, timestamp_ms=45000, receive_unix_s=receive) == (
        pytest.approx(_unix("2024-12-10T17:33:45Z"), abs=1e-6)
    )
    # within the 1 s clock skew allowance it is this minute's
    assert message_time_unix(moy=None, timestamp_ms=41000, receive_unix_s=receive) == (
        pytest.approx(_unix("2024-12-10T17:34:41Z"), abs=1e-6)
    )


def test_message_time_with_moy_picks_nearest_year() -> None:
    # moy of 31 Dec 23:59 received on 1 Jan 00:00:01 of the next year: last year's
    moy_dec31 = 365 * 1440 + 23 * 60 + 59  # 2024 is a leap year: day 366 starts at 365*1440
    receive = _unix("2025-01-01T00:00:01Z")
    got = message_time_unix(moy=moy_dec31, timestamp_ms=59500, receive_unix_s=receive)
    assert got == pytest.approx(_unix("2024-12-31T23:59:59.5Z"), abs=1e-6)
    # and the same minute of this year when received then
    moy = 344 * 1440 + 17 * 60 + 34  # 10 Dec 2024 (day 345)
    got2 = message_time_unix(
        moy=moy, timestamp_ms=35176, receive_unix_s=_unix("2024-12-10T17:34:40Z")
    )
    assert got2 == pytest.approx(_unix("2024-12-10T17:34:35.176Z"), abs=1e-6)


def test_message_time_sentinels() -> None:
    r = _unix("2024-12-10T17:34:40.359Z")
    assert message_time_unix(moy=None, timestamp_ms=65535, receive_unix_s=r) is None
    assert message_time_unix(moy=None, timestamp_ms=None, receive_unix_s=r) is None
    # moy 527040 = invalid: behaves as absent
    assert message_time_unix(moy=527040, timestamp_ms=35176, receive_unix_s=r) == pytest.approx(
        message_time_unix(moy=None, timestamp_ms=35176, receive_unix_s=r)
    )
    # leap second: the first instant of the next minute
    assert message_time_unix(moy=None, timestamp_ms=60500, receive_unix_s=r) == pytest.approx(
        _unix("2024-12-10T17:34:00Z"), abs=1e-6
    ) or message_time_unix(moy=None, timestamp_ms=60500, receive_unix_s=r) == pytest.approx(
        _unix("2024-12-10T17:35:00Z"), abs=1e-6
    )
    for bad in (61000, 65534, -1, 65536):
        with pytest.raises(InvalidInputError, match="timestamp_ms"):
            message_time_unix(moy=None, timestamp_ms=bad, receive_unix_s=r)
    with pytest.raises(InvalidInputError, match="moy"):
        message_time_unix(moy=527041, timestamp_ms=0, receive_unix_s=r)


# ---------------------------------------------------------------------------------------
# the real 12111 SPaT sample
# ---------------------------------------------------------------------------------------


def test_real_12111_spat_message_time_and_min_end_time() -> None:
    """timeStamp 35176 ms received 2024-12-10T17:34:40.359Z is 17:34:35.176Z, and its
    minEndTime 22120 lies 136.8 s after it (read from the sample file itself)."""
    from tests._samples import require_sample

    path = require_sample("jpo-ode__12111_SPAT__uper-hex+asn1c-xer.xml")
    text = path.read_text()
    received = re.search(r"<odeReceivedAt>([^<]+)</odeReceivedAt>", text)
    stamp = re.search(r"<timeStamp>(\d+)</timeStamp>", text)
    min_end = re.search(r"<minEndTime>(\d+)</minEndTime>", text)
    assert received is not None
    assert stamp is not None
    assert min_end is not None
    receive = _unix(received.group(1))
    t = message_time_unix(moy=None, timestamp_ms=int(stamp.group(1)), receive_unix_s=receive)
    assert t == pytest.approx(_unix("2024-12-10T17:34:35.176Z"), abs=1e-6)
    assert t is not None
    remaining = seconds_until(int(min_end.group(1)), seconds_of_hour(t), edition=E16)
    assert remaining == pytest.approx(136.824, abs=1e-6)


def test_regression_huge_negative_offset_is_refused_not_overflow() -> None:
    """Found by hypothesis: -1.8e307 s overflowed to -inf inside encode_time_mark and
    escaped as OverflowError."""
    with pytest.raises(InvalidInputError, match="seconds_from_now"):
        encode_time_mark(-1.797693134862316e307, 0.0, edition=E16)
    with pytest.raises(InvalidInputError, match="seconds_from_now"):
        encode_time_mark(-3600.1, 0.0, edition=E16)
    assert encode_time_mark(-3600.0, 0.0, edition=E16) == 0
