"""Fast paths equal their reference paths (the speed work of issue 8).

Each private hot-path core is checked against the public, validating function it was
split from, or against the standard library it replaced, on the same inputs.
"""

from __future__ import annotations

import calendar
import datetime as dt
import math
from collections.abc import Callable
from decimal import Decimal
from typing import Final

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from glosa_core._check import check_range
from glosa_core.edition import J2735Edition
from glosa_core.errors import DecodeError, InvalidInputError
from glosa_core.glosa import GlosaOptions, _advice, glosa_advice
from glosa_core.greens import later_green_windows
from glosa_core.mapdata import IntersectionReferenceId
from glosa_core.readers._build import _decimal_units, _degrees_to_units
from glosa_core.signal import MovementPhaseState, SignalColor, signal_color
from glosa_core.sim.output import utc_iso
from glosa_core.spat import (
    IntersectionState,
    IntersectionStatus,
    MovementEvent,
    MovementState,
    TimeChangeDetails,
)
from glosa_core.timemark import (
    _hour_ns,
    _ns,
    _seconds_until_checked_now,
    _year_of,
    _year_start_unix,
    message_time_unix,
    seconds_of_hour,
    seconds_until,
)
from glosa_core.timing import (
    _event_end,
    _later_min_end,
    _MarkBase,
    _movement_timing,
    movement_timing,
)

_MAX_MARK: Final = 36111
_EDITIONS: Final = tuple(J2735Edition)


@settings(max_examples=300, deadline=None)
@given(year=st.integers(1970, 3000))
def test_year_start_equals_calendar_timegm(year: int) -> None:
    """The integer-arithmetic year start equals calendar.timegm of 1 January."""
    assert _year_start_unix(year) == float(calendar.timegm((year, 1, 1, 0, 0, 0, 0, 0, 0)))


@settings(max_examples=500, deadline=None)
@given(t=st.one_of(st.floats(0.0, 32503679999.999), st.integers(0, 32503679999).map(float)))
def test_year_of_equals_datetime_year(t: float) -> None:
    """_year_of is the UTC year datetime gives, including at the first instant of a year."""
    assert _year_of(t) == dt.datetime.fromtimestamp(t, dt.UTC).year


@pytest.mark.parametrize("year", [1970, 1999, 2000, 2024, 2100, 2999])
def test_year_of_at_year_boundaries(year: int) -> None:
    start = _year_start_unix(year)
    assert _year_of(start) == year
    if year > 1970:
        assert _year_of(math.nextafter(start, 0.0)) == year - 1


@settings(max_examples=500, deadline=None)
@given(
    mark=st.integers(0, _MAX_MARK),
    now=st.floats(0.0, 3600.999999),
    tol=st.floats(0.0, 1800.0),
    edition=st.sampled_from(_EDITIONS),
)
def test_seconds_until_fast_path_equals_seconds_until(
    mark: int, now: float, tol: float, edition: J2735Edition
) -> None:
    """Same value, or the same error for a mark invalid in the edition."""
    assert _outcome(
        lambda: _seconds_until_checked_now(mark, now, edition, _ns(tol), _hour_ns(now))
    ) == _outcome(lambda: seconds_until(mark, now, edition=edition, past_tolerance_s=tol))


def _outcome(call: Callable[[], float | None]) -> tuple[str, float | None]:
    try:
        return ("value", call())
    except InvalidInputError as err:
        return (f"error: {err}", None)


@settings(max_examples=300, deadline=None)
@given(
    value=st.one_of(st.floats(allow_nan=True), st.integers(-(10**6), 10**6), st.booleans()),
    lo=st.floats(-100.0, 0.0),
    hi=st.floats(0.0, 100.0),
    hi_open=st.booleans(),
)
def test_check_range_fast_path_keeps_results_and_messages(
    value: float, lo: float, hi: float, hi_open: bool
) -> None:
    """check_range returns the float inside the range and raises outside it, with the
    message of the reference formulation."""
    inside = (lo <= value < hi if hi_open else lo <= value <= hi) and math.isfinite(value)
    if inside and not isinstance(value, bool):
        got = check_range("x", value, lo, hi, hi_open=hi_open)
        assert got == float(value)
        assert type(got) is float
    else:
        bracket = ")" if hi_open else "]"
        with pytest.raises(InvalidInputError, match=r"x") as err:
            check_range("x", value, lo, hi, hi_open=hi_open)
        assert f"a finite number in [{lo}, {hi}{bracket}" in str(err.value)


_mark = st.one_of(st.integers(0, 35999), st.integers(35990, _MAX_MARK))
_state = st.sampled_from(tuple(MovementPhaseState))


@st.composite
def _events(draw: st.DrawFn, max_events: int = 4) -> tuple[MovementEvent, ...]:
    n = draw(st.integers(1, max_events))
    out: list[MovementEvent] = []
    for _ in range(n):
        timing = None
        if draw(st.booleans()) or not out:
            timing = TimeChangeDetails(
                min_end_ds=draw(_mark),
                max_end_ds=draw(st.one_of(st.none(), _mark)),
                likely_ds=draw(st.one_of(st.none(), _mark)),
                confidence=draw(st.one_of(st.none(), st.integers(0, 15))),
                start_ds=draw(st.one_of(st.none(), _mark)),
                next_ds=draw(st.one_of(st.none(), _mark)),
            )
        out.append(MovementEvent(state=draw(_state), timing=timing))
    return tuple(out)


@settings(max_examples=300, deadline=None)
@given(
    events=_events(),
    status=st.integers(0, (1 << 14) - 1),
    moy=st.one_of(st.none(), st.integers(0, 527040)),
    ts=st.one_of(st.none(), st.integers(0, 60999), st.just(65535)),
    receive=st.floats(1.6e9, 1.8e9),
    age=st.floats(-2.0, 5.0),
    tol=st.floats(0.0, 1800.0),
    edition=st.sampled_from(_EDITIONS),
)
def test_internal_movement_timing_equals_movement_timing(
    events: tuple[MovementEvent, ...],
    status: int,
    moy: int | None,
    ts: int | None,
    receive: float,
    age: float,
    tol: float,
    edition: J2735Edition,
) -> None:
    """The application layer's entry (message time passed in) gives movement_timing's
    result, field for field."""
    ist = IntersectionState(
        id=IntersectionReferenceId(id=1),
        revision=0,
        status=IntersectionStatus(status),
        states=(MovementState(signal_group=3, events=events),),
        moy=moy,
        timestamp_ms=ts,
    )
    at = receive + age
    expected = movement_timing(
        ist, 3, at_unix_s=at, receive_unix_s=receive, edition=edition, past_tolerance_s=tol
    )
    msg = message_time_unix(moy=moy, timestamp_ms=ts, receive_unix_s=receive)
    assert _movement_timing(ist, 3, at, receive, msg, edition, tol) == expected
    assert _movement_timing(ist, 4, at, receive, msg, edition, tol) is None


_time = st.one_of(st.none(), st.floats(-5.0, 90.0), st.just(math.inf))


@settings(max_examples=500, deadline=None)
@given(
    color=st.sampled_from(tuple(SignalColor)),
    d=st.floats(-10.0, 400.0),
    v=st.floats(0.0, 30.0),
    limit=st.floats(0.5, 30.0),
    t_min=_time,
    extra_max=st.one_of(st.none(), st.floats(0.0, 30.0)),
    likely_frac=st.one_of(st.none(), st.floats(0.0, 1.0)),
    t_next=_time,
    conf=st.one_of(st.none(), st.floats(0.0, 1.0)),
    t_y=st.one_of(st.none(), st.floats(0.0, 6.0)),
    paper=st.booleans(),
)
def test_advice_core_equals_glosa_advice(
    color: SignalColor,
    d: float,
    v: float,
    limit: float,
    t_min: float | None,
    extra_max: float | None,
    likely_frac: float | None,
    t_next: float | None,
    conf: float | None,
    t_y: float | None,
    paper: bool,
) -> None:
    """On arguments glosa_advice accepts, its unchecked core gives the same advice."""
    t_max = None if t_min is None or extra_max is None else t_min + extra_max
    t_likely = None
    if t_min is not None and t_max is not None and likely_frac is not None:
        t_likely = min(t_max, t_min + likely_frac * (t_max - t_min))
    opt = GlosaOptions.paper() if paper else GlosaOptions()
    expected = glosa_advice(
        color, d, v, speed_limit_mps=limit, min_end_s=t_min, max_end_s=t_max,
        likely_end_s=t_likely, likely_confidence=conf, next_green_s=t_next, yellow_s=t_y,
        options=opt,
    )  # fmt: skip
    got = _advice(color, d, v, limit, t_min, t_max, t_likely, t_next, conf, t_y, None, None, opt)
    assert got == expected


@settings(max_examples=400, deadline=None)
@given(
    events=_events(),
    hour_s=st.floats(0.0, 3599.999),
    tol=st.floats(0.0, 1800.0),
    edition=st.sampled_from(_EDITIONS),
)
def test_later_event_min_end_equals_full_event_decode(
    events: tuple[MovementEvent, ...], hour_s: float, tol: float, edition: J2735Edition
) -> None:
    """For a later event, decoding minEndTime and only checking maxEndTime and likelyTime
    gives _event_end's minEndTime, or fails exactly when _event_end fails."""
    base = _MarkBase(1.7e9 + hour_s, edition, tol)
    for event in events:

        def full(event: MovementEvent = event) -> float | None:
            return _event_end(event, base)[0]

        def later(event: MovementEvent = event) -> float | None:
            return _later_min_end(event, base)

        assert _outcome_kind(later) == _outcome_kind(full)


def _outcome_kind(call: Callable[[], float | None]) -> tuple[bool, float | None]:
    try:
        return (True, call())
    except InvalidInputError:
        return (False, None)


def _later_greens_decoding_every_event(
    events: tuple[MovementEvent, ...], msg_unix: float, edition: J2735Edition, tol: float
) -> tuple[tuple[float, float], ...]:
    """later_green_windows as first written: every event's marks decoded in order (with
    the public seconds_until), a window from the second green onset on; () where a mark
    decoded is invalid in the edition."""
    now = seconds_of_hour(msg_unix)

    def at(mark: int | None) -> float | None:
        if mark is None:
            return None
        rem = seconds_until(mark, now, edition=edition, past_tolerance_s=tol)
        return None if rem is None else msg_unix + rem

    def min_end(event: MovementEvent) -> float | None:
        if event.timing is None:
            return None
        at(event.timing.max_end_ds)  # decoded for its check only
        at(event.timing.likely_ds)
        return at(event.timing.min_end_ds)

    out: list[tuple[float, float]] = []
    try:
        previous_green = signal_color(events[0].state) is SignalColor.GREEN
        previous_end = min_end(events[0])
        onsets = 0
        for event in events[1:]:
            mn = min_end(event)
            green = signal_color(event.state) is SignalColor.GREEN
            if green and not previous_green:
                start = previous_end
                if event.timing is not None and event.timing.start_ds is not None:
                    start = at(event.timing.start_ds)
                onsets += 1
                if start is None:
                    break
                if onsets > 1:
                    out.append((start, math.inf if mn is None else max(mn, start)))
            previous_green = green
            previous_end = mn
    except InvalidInputError:
        return ()
    return tuple(out)


@settings(max_examples=500, deadline=None)
@given(
    events=_events(max_events=7),
    hour_s=st.floats(0.0, 3599.999),
    tol=st.floats(0.0, 1800.0),
    edition=st.sampled_from(_EDITIONS),
)
def test_later_green_windows_equal_decoding_every_event(
    events: tuple[MovementEvent, ...], hour_s: float, tol: float, edition: J2735Edition
) -> None:
    """later_green_windows, which decodes no mark where the colours alone give fewer than
    two green onsets, returns what decoding every event in order gives: the same windows,
    and () for an invalid mark wherever the full decode reaches it."""
    ist = IntersectionState(
        id=IntersectionReferenceId(id=1),
        revision=0,
        status=IntersectionStatus(0),
        states=(MovementState(signal_group=3, events=events),),
    )
    msg_unix = 1767225600.0 + hour_s  # an hour's top plus hour_s
    got = later_green_windows(
        ist, 3, message_unix_s=msg_unix, edition=edition, past_tolerance_s=tol
    )
    assert got == _later_greens_decoding_every_event(events, msg_unix, edition, tol)


# The ODE unit scales of the readers (degrees, metres, m/s, ...), and others the fast path
# must refuse to take (not whole, or too large for the decimal product to stay exact).
_ODE_SCALES: Final = (
    Decimal(10_000_000),
    Decimal(10),
    Decimal(50),
    Decimal(80),
    Decimal(20),
    Decimal(100),
    Decimal(1),
    Decimal(10) ** 10,
    Decimal(10) ** 12,
    Decimal(98_765_432_109_870),
    Decimal(2) / Decimal(3),
    Decimal(65535) / Decimal(360),
    Decimal("0.5"),
)


def _units_or_error(
    convert: Callable[[object, str, Decimal], int], value: object, per: Decimal
) -> tuple[str, object]:
    try:
        return ("units", convert(value, "p.x", per))
    except DecodeError as exc:
        return ("error", str(exc))


_ODE_NUMBERS: Final = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(-1e15, 1e15),
    st.decimals(-1000, 1000, places=7, allow_nan=False, allow_infinity=False).map(float),
    st.decimals(-10, 10, places=3, allow_nan=False, allow_infinity=False).map(float),
    st.integers(-(10**16), 10**16),
    st.sampled_from([0.0, -0.0, 1e-5, 1.5e-7, 1e15, -1e15, 1e16, 123456789012345.6, True]),
)


@settings(max_examples=3000, deadline=None)
@given(value=_ODE_NUMBERS, per=st.sampled_from(_ODE_SCALES))
def test_ode_units_digit_path_equals_decimal_definition(value: object, per: Decimal) -> None:
    """ODE number -> J2735 units: the integer arithmetic on ``repr``'s digits gives the
    units, or the error, of the exact decimal product, for every number and scale."""
    assert _units_or_error(_degrees_to_units, value, per) == _units_or_error(
        _decimal_units, value, per
    )


@settings(max_examples=3000, deadline=None)
@given(
    unix_s=st.one_of(
        st.floats(0.0, 32503679999.999),
        st.integers(0, 32503679999).map(float),
        st.integers(0, 32503679999).map(lambda s: s + 0.9995),
        st.integers(0, 32503679999).map(lambda s: s + 0.0005),
    )
)
def test_utc_iso_equals_strftime_with_milliseconds(unix_s: float) -> None:
    """utc_iso (isoformat) writes what strftime's microseconds cut to milliseconds
    write, over the library's time range (1970..2999)."""
    stamp = dt.datetime.fromtimestamp(unix_s, dt.UTC)
    assert utc_iso(unix_s) == stamp.strftime("%Y-%m-%dT%H:%M:%S.%f")[:-3] + "Z"
