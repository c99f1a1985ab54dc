"""SPaT time decoding: TimeMark (tenths of a second in the hour) and message time.

A J2735 TimeMark (DE_TimeMark) counts tenths of a second from the top of the current or the
next UTC hour. What its values mean depends on the edition, so the edition is always an
explicit keyword argument:

========================  ===========================  =========================
mark_ds                   J2735-2016, ISO 19091, ETSI  J2735-2023 / 2024
========================  ===========================  =========================
0 .. 35999                0.0 .. 3599.9 s              0.0 .. 3599.9 s
36000                     ``math.inf`` (over an hour)  3600.0 s (leap second)
36001                     ``None`` (unknown)           3600.1 s (leap second)
36002 .. 36009            invalid                      3600.2 .. 3600.9 s (leap)
36010 .. 36110            invalid                      invalid (reserved)
36111                     invalid                      ``None`` (unknown)
========================  ===========================  =========================

"Invalid" raises :class:`~glosa_core.errors.InvalidInputError`. In the 2016 edition the
marks 35991..35999, which its text says are "used when a leap second occurs", are read as
ordinary values.

Hour rule. An end-type mark (minEndTime, maxEndTime, likelyTime, nextTime) lies in the
current hour if it is at or after "now", otherwise in the next hour (J2735-2023 text). Two
cases the text does not cover are decided here:

* A mark up to ``past_tolerance_s`` before now (clock skew, a phase that has just ended)
  is a small negative time, never +3599.x s: :func:`seconds_until` returns values in
  ``[-past_tolerance_s, 3600 - past_tolerance_s)``.
* startTime lies in the past by nature: :func:`seconds_since` resolves it backwards and
  returns values in ``[-future_tolerance_s, 3600 - future_tolerance_s)``.
* While now is inside a positive leap second (``now_s`` in ``[3600, 3601)``) the current
  hour is 3601 s long, and both ranges end at ``3601 - tolerance`` instead: a mark of the
  next hour a moment ahead is a small negative :func:`seconds_since`, as at any other time.

Integer nanoseconds. Every difference is rounded to the nanosecond first
(``round(x * 1e9)``, to nearest, ties to even: ``llrint`` in C), and the hour rule's
comparisons and the result are computed on those integers. A boundary therefore holds for
the decimal values the caller means: mark 44 at now 64.4 s is exactly 60 s past (in double
arithmetic 4.4 - 64.4 is -60.00000000000001). :func:`encode_time_mark` likewise rounds
now + offset to the nanosecond before rounding half up to the tenth.

:data:`DEFAULT_PAST_TOLERANCE_S` is 60 s, chosen for safety: a tolerance that is too small
turns a green that ended a moment ago into a green lasting another hour, which would
suppress a red-light warning; a large one only costs the ability to name end times 59 to 60
minutes ahead, which no signal controller schedules (cycles are at most a few minutes, and
the 2016 edition has its own code for "over an hour").

Message time. The UNIX time of a SPaT comes from IntersectionState ``moy`` (minute of the
UTC year) and ``timeStamp`` (DSecond, milliseconds in the minute), anchored to the receive
time; see :func:`message_time_unix`.
"""

from __future__ import annotations

import math
from typing import Final

import numpy as np
import numpy.typing as npt

from glosa_core._check import check_finite, check_int, check_range
from glosa_core.edition import J2735Edition
from glosa_core.errors import InvalidInputError

__all__ = [
    "DEFAULT_CLOCK_SKEW_S",
    "DEFAULT_PAST_TOLERANCE_S",
    "DSECOND_UNAVAILABLE",
    "HOUR_S",
    "MOY_INVALID",
    "FloatArray",
    "encode_time_mark",
    "message_time_unix",
    "seconds_of_hour",
    "seconds_since",
    "seconds_since_array",
    "seconds_until",
    "seconds_until_array",
    "time_mark_max",
    "time_mark_seconds",
    "time_mark_seconds_array",
    "time_mark_unknown",
]

FloatArray = npt.NDArray[np.float64]

HOUR_S: Final = 3600.0  # seconds in a UTC hour without a leap second
_LEAP_HOUR_S: Final = 3601.0  # an hour that ends with a positive leap second
DEFAULT_PAST_TOLERANCE_S: Final = 60.0  # see the module docstring for the reasoning
DEFAULT_CLOCK_SKEW_S: Final = 1.0  # a timeStamp this far after receive time is still "now"

_MARK_HOUR_END: Final = 35999  # last mark of an ordinary hour
_MARK_2016_INDEFINITE: Final = 36000
_MARK_2016_UNKNOWN: Final = 36001
_MARK_2023_LEAP_LAST: Final = 36009
_MARK_2023_UNKNOWN: Final = 36111

_RECEIVE_MAX_UNIX_S: Final = 32503680000.0  # 3000-01-01T00:00:00Z: receive times 1970..2999
MOY_MAX: Final = 527040  # DE_MinuteOfTheYear upper bound (366 days x 1440 min)
MOY_INVALID: Final = 527040  # "the value 527040 shall be used for invalid"
DSECOND_LEAP_FIRST: Final = 60000  # 60000..60999: a leap second
DSECOND_LEAP_LAST: Final = 60999
DSECOND_UNAVAILABLE: Final = 65535
_NS_PER_S: Final = 1_000_000_000
_NS_PER_DS: Final = 100_000_000
_HOUR_NS: Final = 3600 * _NS_PER_S
_LEAP_HOUR_NS: Final = 3601 * _NS_PER_S


def _ns(x_s: float) -> int:
    # Seconds to integer nanoseconds: to nearest, ties to even (C: llrint(x_s * 1e9)).
    return round(x_s * 1e9)


def _s(x_ns: int) -> float:
    # Integer nanoseconds back to seconds (the double nearest to the decimal value).
    return x_ns / 1e9


def time_mark_max(edition: J2735Edition) -> int:
    """The largest valid TimeMark of an edition: 36001 (2016) or 36111 (2023).

    >>> time_mark_max(J2735Edition.J2735_2023)
    36111
    """
    if edition is J2735Edition.J2735_2016:
        return _MARK_2016_UNKNOWN
    return _MARK_2023_UNKNOWN


def time_mark_unknown(edition: J2735Edition) -> int:
    """The TimeMark that means "unknown": 36001 (2016) or 36111 (2023).

    >>> time_mark_unknown(J2735Edition.J2735_2016)
    36001
    """
    return time_mark_max(edition)


def _check_edition(edition: object) -> J2735Edition:
    if not isinstance(edition, J2735Edition):
        raise InvalidInputError("edition", "a J2735Edition", edition)
    return edition


def time_mark_seconds(mark_ds: int, *, edition: J2735Edition) -> float | None:
    """Seconds after the top of the UTC hour that a TimeMark names.

    Parameters
    ----------
    mark_ds : int
        DE_TimeMark in tenths of a second, 0..36001 (2016) or 0..36111 (2023).
    edition : J2735Edition
        Which edition's value semantics apply (see the module docstring).

    Returns
    -------
    float or None
        Seconds in ``[0, 3600)``; 3600.0..3600.9 for a 2023 leap-second mark;
        ``math.inf`` for the 2016 "more than an hour ahead" mark 36000; ``None`` for
        unknown.

    Raises
    ------
    InvalidInputError
        If ``mark_ds`` is not an ``int`` (a ``bool`` is not), is out of range, or is a
        2023 reserved value (36010..36110).

    Examples
    --------
    >>> time_mark_seconds(22120, edition=J2735Edition.J2735_2016)
    2212.0
    >>> time_mark_seconds(36000, edition=J2735Edition.J2735_2016)
    inf
    >>> time_mark_seconds(36000, edition=J2735Edition.J2735_2023)
    3600.0
    >>> time_mark_seconds(36111, edition=J2735Edition.J2735_2023) is None
    True
    """
    ed = _check_edition(edition)
    mark = check_int("mark_ds", mark_ds, 0, time_mark_max(ed))
    if mark <= _MARK_HOUR_END:
        return mark / 10.0
    if ed is J2735Edition.J2735_2016:
        return math.inf if mark == _MARK_2016_INDEFINITE else None
    if mark <= _MARK_2023_LEAP_LAST:
        return mark / 10.0
    if mark == _MARK_2023_UNKNOWN:
        return None
    raise InvalidInputError("mark_ds", "not a reserved value (36010..36110, J2735-2023)", mark)


def _check_now(now_s: float) -> float:
    # now may fall inside a positive leap second: [3600, 3601).
    return check_range("now_s", now_s, 0.0, _LEAP_HOUR_S, hi_open=True)


def _wrap(delta_ns: int, tolerance_ns: int, hour_ns: int) -> int:
    """Fold ``delta_ns`` (one hour wide at most) into ``[-tolerance_ns, hour_ns - tolerance_ns)``,
    all in integer nanoseconds."""
    if delta_ns < -tolerance_ns:
        return delta_ns + hour_ns
    if delta_ns >= hour_ns - tolerance_ns:
        return delta_ns - hour_ns
    return delta_ns


def seconds_until(
    mark_ds: int,
    now_s: float,
    *,
    edition: J2735Edition,
    past_tolerance_s: float = DEFAULT_PAST_TOLERANCE_S,
) -> float | None:
    """Seconds from now until an end-type TimeMark (minEndTime, maxEndTime, likelyTime,
    nextTime), with the current-or-next-hour rule.

    Parameters
    ----------
    mark_ds : int
        DE_TimeMark, tenths of a second (see :func:`time_mark_seconds`).
    now_s : float
        Now, in seconds since the top of the current UTC hour, ``[0, 3601)`` (3600..3601
        inside a positive leap second). :func:`seconds_of_hour` gives it from UNIX time.
    edition : J2735Edition
        Which edition's value semantics apply.
    past_tolerance_s : float, optional
        A mark up to this many seconds before now is "already passed" and gives a
        negative result; default :data:`DEFAULT_PAST_TOLERANCE_S`. In ``[0, 1800]``.

    Returns
    -------
    float or None
        Seconds in ``[-past_tolerance_s, 3600 - past_tolerance_s)`` (an hour that ends in
        a leap second is 3601 s long when now is inside it), to the nanosecond, the fold
        decided on the difference rounded to the nanosecond; ``math.inf`` for the 2016
        indefinite mark; ``None`` for unknown. A 2023 leap-second mark is always in the
        current hour.

    Raises
    ------
    InvalidInputError
        For an invalid mark, ``now_s`` outside ``[0, 3601)``, or a tolerance outside
        ``[0, 1800]``.

    Examples
    --------
    >>> ed = J2735Edition.J2735_2016
    >>> seconds_until(22120, 2075.176, edition=ed)  # the 12111 sample: 136.8 s ahead
    136.824
    >>> seconds_until(100, 3590.0, edition=ed)  # rolls over into the next hour
    20.0
    >>> seconds_until(35999, 0.2, edition=ed)  # 0.3 s ago, not 3599.7 s ahead
    -0.3
    >>> seconds_until(44, 64.4, edition=ed)  # exactly 60 s past: within the tolerance
    -60.0
    """
    time_mark_seconds(mark_ds, edition=edition)  # the mark's checks first, as always
    now = _check_now(now_s)
    tol = check_range("past_tolerance_s", past_tolerance_s, 0.0, 1800.0)
    return _seconds_until_checked_now(mark_ds, now, edition, _ns(tol), _hour_ns(now))


def _hour_ns(now_s: float) -> int:
    # The length of the hour now lies in, ns: 3601 s inside a positive leap second.
    return _LEAP_HOUR_NS if now_s >= HOUR_S else _HOUR_NS


def _seconds_until_checked_now(
    mark_ds: int, now_s: float, edition: J2735Edition, tol_ns: int, hour_ns: int
) -> float | None:
    """:func:`seconds_until`'s one implementation, for a caller that has checked ``now_s``
    (in ``[0, 3601)``) and the tolerance (in ``[0, 1800]`` s), once for many marks on the
    application's path, and passes them as ``tol_ns = _ns(tolerance)`` and ``hour_ns =
    _hour_ns(now_s)`` (private; :func:`seconds_until` and :mod:`glosa_core.timing`). The
    mark and the edition are still checked: an ordinary mark 0..35999 of a valid edition
    directly, anything else through :func:`time_mark_seconds`, so an invalid one raises
    the same error. One call per mark: the conversions to and from integer nanoseconds
    (:func:`_ns`, :func:`_s`) are written out."""
    if (
        type(mark_ds) is int
        and 0 <= mark_ds <= _MARK_HOUR_END
        and isinstance(edition, J2735Edition)
    ):
        t = mark_ds / 10.0
    else:
        decoded = time_mark_seconds(mark_ds, edition=edition)
        if decoded is None or decoded == math.inf:
            return decoded
        t = decoded
    delta = round((t - now_s) * 1e9)  # _ns(t - now_s)
    if t >= HOUR_S:  # 2023 leap-second mark: the end of the current hour
        return delta / 1e9  # _s(delta)
    return _wrap(delta, tol_ns, hour_ns) / 1e9


def seconds_since(
    mark_ds: int,
    now_s: float,
    *,
    edition: J2735Edition,
    future_tolerance_s: float = DEFAULT_PAST_TOLERANCE_S,
) -> float | None:
    """Seconds from a startTime TimeMark until now; startTime lies in the past by nature.

    Parameters
    ----------
    mark_ds : int
        DE_TimeMark, tenths of a second.
    now_s : float
        Now, seconds since the top of the current UTC hour, ``[0, 3601)``.
    edition : J2735Edition
        Which edition's value semantics apply.
    future_tolerance_s : float, optional
        A mark up to this many seconds after now (clock skew) gives a small negative
        result instead of "almost an hour ago". In ``[0, 1800]``; default 60 s.

    Returns
    -------
    float or None
        Seconds in ``[-future_tolerance_s, 3600 - future_tolerance_s)`` (an hour ago at
        most; ``3601 - future_tolerance_s`` while now is inside a leap second), decided
        in integer nanoseconds as :func:`seconds_until`; ``-math.inf`` for the 2016 mark
        36000 (a start more than an hour ahead);
        ``None`` for unknown.

    Raises
    ------
    InvalidInputError
        As for :func:`seconds_until`.

    Examples
    --------
    >>> ed = J2735Edition.J2735_2016
    >>> seconds_since(35950, 10.0, edition=ed)  # started in the previous hour
    15.0
    >>> seconds_since(1000, 150.0, edition=ed)
    50.0
    >>> seconds_since(0, 3600.5, edition=ed)  # in a leap second: next hour's 0, 0.5 s ahead
    -0.5
    """
    t = time_mark_seconds(mark_ds, edition=edition)
    now = _check_now(now_s)
    tol = check_range("future_tolerance_s", future_tolerance_s, 0.0, 1800.0)
    if t is None:
        return None
    if t == math.inf:
        return -math.inf
    delta = _ns(now - t)
    tol_ns = _ns(tol)
    if t >= HOUR_S:  # a 2023 leap second: this hour's, or else the previous hour's
        return _s(delta if delta >= -tol_ns else delta + _LEAP_HOUR_NS)
    # Inside this hour's leap second the hour is 3601 s long (the same rule as seconds_until).
    return _s(_wrap(delta, tol_ns, _hour_ns(now)))


def encode_time_mark(seconds_from_now: float, now_s: float, *, edition: J2735Edition) -> int:
    """The TimeMark a roadside unit sends for an event ``seconds_from_now`` after now.

    The producer's side of :func:`seconds_until`: the absolute time (now + offset, rounded
    to the nanosecond first, so 2.3 + 0.05 is 2.35 s) is rounded to the nearest tenth (half
    up) and folded into the hour, so decoding recovers the offset
    within 0.05 s. ``seconds_from_now`` may be negative (a startTime).

    Parameters
    ----------
    seconds_from_now : float
        Offset of the event from now, seconds; finite and ``>= -3600`` (a mark names the
        past hour at most). At least an hour ahead gives the 2016 indefinite mark 36000;
        the 2023 edition has no such mark and refuses it.
    now_s : float
        Now, seconds since the top of the UTC hour, ``[0, 3600)``.
    edition : J2735Edition
        Which edition's value semantics apply.

    Returns
    -------
    int
        A TimeMark in ``0..35999``, or 36000 (2016, an hour or more ahead).

    Raises
    ------
    InvalidInputError
        For a non-finite offset, one more than an hour in the past, one of an hour or more
        ahead in the 2023 edition, or ``now_s`` outside ``[0, 3600)``.

    Examples
    --------
    >>> encode_time_mark(136.824, 2075.176, edition=J2735Edition.J2735_2016)
    22120
    >>> encode_time_mark(20.0, 3590.0, edition=J2735Edition.J2735_2016)
    100
    """
    ed = _check_edition(edition)
    offset = check_finite("seconds_from_now", seconds_from_now)
    now = check_range("now_s", now_s, 0.0, HOUR_S, hi_open=True)
    if offset < -HOUR_S:
        raise InvalidInputError(
            "seconds_from_now", ">= -3600 s (a mark names the past hour at most)", offset
        )
    if offset >= HOUR_S:
        if ed is J2735Edition.J2735_2016:
            return _MARK_2016_INDEFINITE
        raise InvalidInputError(
            "seconds_from_now", "< 3600 s (J2735-2023 has no 'over an hour' mark)", offset
        )
    tenths = (_ns(now + offset) + _NS_PER_DS // 2) // _NS_PER_DS  # half up, integer (floor)
    return tenths % 36000


def seconds_of_hour(unix_s: float) -> float:
    """Seconds since the top of the UTC hour for a UNIX time (UNIX time has no leap
    seconds, so hours start at multiples of 3600 s).

    >>> seconds_of_hour(1733852080.359)  # 2024-12-10T17:34:40.359Z
    2080.359
    """
    # The common case (a finite float, as on the application's path) without the call.
    t = (
        unix_s
        if type(unix_s) is float and math.isfinite(unix_s)
        else check_finite("unix_s", unix_s)
    )
    # A UNIX time in float64 resolves about 0.2 us today: round to the microsecond.
    return round(t - math.floor(t / HOUR_S) * HOUR_S, 6)


_DAY_S: Final = 86400.0
_LEAPS_BEFORE_1970: Final = 1969 // 4 - 1969 // 100 + 1969 // 400  # Gregorian leap years
_MEAN_YEAR_S: Final = 31556952.0  # 365.2425 days, the mean Gregorian year


def _year_start_unix(year: int) -> float:
    # UNIX time of 1 January 00:00 UTC (proleptic Gregorian): 365 days a year plus one per
    # leap year before it. Plain integer arithmetic (ports to C); tested against calendar.
    y = year - 1
    leaps = y // 4 - y // 100 + y // 400 - _LEAPS_BEFORE_1970
    return (365 * (year - 1970) + leaps) * _DAY_S


def _year_of(unix_s: float) -> int:
    # The UTC calendar year of a UNIX time >= 0.
    return _year_and_starts(unix_s)[0]


def _year_and_starts(unix_s: float) -> tuple[int, float, float]:
    # (year, its first instant, the next year's first instant) of a UNIX time >= 0:
    # estimate the year from the mean year, then correct. The two starts are returned
    # because message_time_unix needs them (each is computed once).
    year = 1970 + int(unix_s // _MEAN_YEAR_S)
    start = _year_start_unix(year)
    while start > unix_s:
        year -= 1
        start = _year_start_unix(year)
    after = _year_start_unix(year + 1)
    while after <= unix_s:
        year += 1
        start, after = after, _year_start_unix(year + 1)
    return (year, start, after)


def message_time_unix(
    *,
    moy: int | None,
    timestamp_ms: int | None,
    receive_unix_s: float,
    clock_skew_s: float = DEFAULT_CLOCK_SKEW_S,
) -> float | None:
    """The UNIX time (UTC, s) a SPaT IntersectionState was produced, from its own fields.

    Parameters
    ----------
    moy : int or None
        DE_MinuteOfTheYear, 0..527040; 527040 (invalid) and ``None`` (absent) mean the
        minute is not sent.
    timestamp_ms : int or None
        DE_DSecond, milliseconds in the minute: 0..59999; 60000..60999 is a leap second;
        65535 (unavailable) and ``None`` (absent) mean it is not sent. 61000..65534 are
        reserved and invalid.
    receive_unix_s : float
        When the message was received, UNIX seconds (UTC), from the caller's clock;
        ``[0, 32503680000)`` (the years 1970 to 2999).
    clock_skew_s : float, optional
        Without ``moy``, a timeStamp up to this far after the receive time is taken as
        this minute's, not the previous one's; ``[0, 30]``, default 1 s.

    Returns
    -------
    float or None
        UNIX seconds; ``None`` when ``timestamp_ms`` is not sent (the caller then uses the
        receive time). With ``moy``, the year is the one that puts the result nearest to
        the receive time. Without it, the minute is the one that puts the result in
        ``(receive - 60 + clock_skew_s, receive + clock_skew_s]``. UNIX time cannot name a
        leap second: 60000..60999 ms gives the first instant of the next minute.

    Raises
    ------
    InvalidInputError
        For values outside the ranges above.

    Examples
    --------
    The 12111 sample: timeStamp 35176 ms, no moy, received 2024-12-10T17:34:40.359Z.

    >>> t = message_time_unix(moy=None, timestamp_ms=35176, receive_unix_s=1733852080.359)
    >>> import datetime as dt
    >>> dt.datetime.fromtimestamp(t, dt.UTC).isoformat(timespec="milliseconds")
    '2024-12-10T17:34:35.176+00:00'
    """
    # Each check's common case inline (once per fix on the application's path), the
    # check functions otherwise (they raise, or convert exactly as for the common case).
    mo = moy
    if mo is not None and not (type(mo) is int and 0 <= mo <= MOY_MAX):
        mo = check_int("moy", moy, 0, MOY_MAX)
    ms = timestamp_ms
    if ms is not None and not (type(ms) is int and 0 <= ms <= DSECOND_UNAVAILABLE):
        ms = check_int("timestamp_ms", timestamp_ms, 0, DSECOND_UNAVAILABLE)
    receive = receive_unix_s
    if not (type(receive) is float and 0.0 <= receive < _RECEIVE_MAX_UNIX_S):
        receive = check_range(
            "receive_unix_s", receive_unix_s, 0.0, _RECEIVE_MAX_UNIX_S, hi_open=True
        )
    skew = clock_skew_s
    if not (type(skew) is float and 0.0 <= skew <= 30.0):
        skew = check_range("clock_skew_s", clock_skew_s, 0.0, 30.0)
    if ms is None or ms == DSECOND_UNAVAILABLE:
        return None
    if ms > DSECOND_LEAP_LAST:
        raise InvalidInputError("timestamp_ms", "0..60999 or 65535 (61000..65534 reserved)", ms)
    second_in_minute = 60.0 if ms >= DSECOND_LEAP_FIRST else ms / 1000.0
    if mo is not None and mo != MOY_INVALID:
        # The year before, of, and after the receive time: the nearest candidate wins
        # (the earliest on a tie).
        year, start, after = _year_and_starts(receive)
        best = _year_start_unix(year - 1) + mo * 60.0 + second_in_minute
        for year_start in (start, after):
            cand = year_start + mo * 60.0 + second_in_minute
            if abs(cand - receive) < abs(best - receive):
                best = cand
        return best
    minute_start = math.floor(receive / 60.0) * 60.0
    cand = minute_start + second_in_minute
    if cand > receive + skew:
        cand -= 60.0
    elif cand <= receive + skew - 60.0:
        cand += 60.0
    return cand


# ---------------------------------------------------------------------------------------
# numpy twins
# ---------------------------------------------------------------------------------------


def _marks_array(marks_ds: npt.ArrayLike, edition: J2735Edition) -> npt.NDArray[np.int64]:
    arr = np.asarray(marks_ds)
    if arr.dtype == np.bool_ or not np.issubdtype(arr.dtype, np.integer):
        raise InvalidInputError("marks_ds", "an integer array", f"array of dtype {arr.dtype}")
    marks = arr.astype(np.int64)
    bad = (marks < 0) | (marks > time_mark_max(edition))
    if edition is J2735Edition.J2735_2023:
        bad |= (marks > _MARK_2023_LEAP_LAST) & (marks < _MARK_2023_UNKNOWN)
    if bad.any():
        first = int(np.flatnonzero(bad)[0])
        raise InvalidInputError(
            f"marks_ds[{first}] (flat index)",
            f"a valid TimeMark for J2735-{edition.value}",
            int(marks.flat[first]),
        )
    return marks


def time_mark_seconds_array(marks_ds: npt.ArrayLike, *, edition: J2735Edition) -> FloatArray:
    """Array twin of :func:`time_mark_seconds`: NaN for unknown, ``inf`` for indefinite.

    Any invalid entry (out of range, reserved, non-integer dtype) raises
    :class:`~glosa_core.errors.InvalidInputError` naming the first bad index: a batch never
    yields a silently wrong element.

    >>> time_mark_seconds_array([0, 35999, 36000, 36001], edition=J2735Edition.J2735_2016)
    array([   0. , 3599.9,    inf,    nan])
    """
    ed = _check_edition(edition)
    marks = _marks_array(marks_ds, ed)
    out = marks / 10.0
    if ed is J2735Edition.J2735_2016:
        out[marks == _MARK_2016_INDEFINITE] = np.inf
        out[marks == _MARK_2016_UNKNOWN] = np.nan
    else:
        out[marks == _MARK_2023_UNKNOWN] = np.nan
    return out


def seconds_until_array(
    marks_ds: npt.ArrayLike,
    now_s: npt.ArrayLike,
    *,
    edition: J2735Edition,
    past_tolerance_s: float = DEFAULT_PAST_TOLERANCE_S,
) -> FloatArray:
    """Array twin of :func:`seconds_until` (``marks_ds`` and ``now_s`` broadcast).

    NaN for unknown, ``inf`` for indefinite; invalid marks or a ``now_s`` outside
    ``[0, 3601)`` raise :class:`~glosa_core.errors.InvalidInputError`.

    >>> seconds_until_array([22120, 100, 36001], [2075.176, 3590.0, 0.0],
    ...                     edition=J2735Edition.J2735_2016)
    array([136.824,  20.   ,     nan])
    """
    t = time_mark_seconds_array(marks_ds, edition=edition)
    now = _now_array(now_s)
    tol = check_range("past_tolerance_s", past_tolerance_s, 0.0, 1800.0)
    t, now = np.broadcast_arrays(t, now)
    # In nanoseconds, as the scalar: integer-valued doubles (exact below 2**53 ns).
    hour = np.where(now >= HOUR_S, float(_LEAP_HOUR_NS), float(_HOUR_NS))
    delta = np.rint((t - now) * 1e9)
    tol_ns = float(_ns(tol))
    wrapped = np.where(
        delta < -tol_ns, delta + hour, np.where(delta >= hour - tol_ns, delta - hour, delta)
    )
    out = np.where(t >= HOUR_S, delta, wrapped)  # leap marks; inf stays inf, NaN stays NaN
    return np.asarray(out / 1e9, dtype=np.float64)


def seconds_since_array(
    marks_ds: npt.ArrayLike,
    now_s: npt.ArrayLike,
    *,
    edition: J2735Edition,
    future_tolerance_s: float = DEFAULT_PAST_TOLERANCE_S,
) -> FloatArray:
    """Array twin of :func:`seconds_since`: NaN for unknown, ``-inf`` for indefinite.

    >>> seconds_since_array([35950, 1000], [10.0, 150.0], edition=J2735Edition.J2735_2016)
    array([15., 50.])
    """
    t = time_mark_seconds_array(marks_ds, edition=edition)
    now = _now_array(now_s)
    tol = check_range("future_tolerance_s", future_tolerance_s, 0.0, 1800.0)
    t, now = np.broadcast_arrays(t, now)
    hour = np.where(now >= HOUR_S, float(_LEAP_HOUR_NS), float(_HOUR_NS))
    delta = np.rint((now - t) * 1e9)
    tol_ns = float(_ns(tol))
    ordinary = np.where(
        delta < -tol_ns, delta + hour, np.where(delta >= hour - tol_ns, delta - hour, delta)
    )
    leap = np.where(delta >= -tol_ns, delta, delta + float(_LEAP_HOUR_NS))
    out = np.where(np.isinf(t), -np.inf, np.where(t >= HOUR_S, leap, ordinary) / 1e9)
    return np.asarray(out, dtype=np.float64)


def _now_array(now_s: npt.ArrayLike) -> FloatArray:
    now = np.asarray(now_s, dtype=np.float64)
    bad = ~((now >= 0.0) & (now < _LEAP_HOUR_S))
    if bad.any():
        raise InvalidInputError("now_s", "in [0, 3601) everywhere", float(now[bad].flat[0]))
    return now
