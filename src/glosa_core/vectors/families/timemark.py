"""The ``timemark`` family: TimeMark decoding, the hour rule, the encoder, message time."""

from __future__ import annotations

from typing import Final

from glosa_core.vectors.families._common import Builder, field_spec
from glosa_core.vectors.model import FieldSpec

__all__ = ["FIELDS", "build"]

FIELDS: Final[dict[str, FieldSpec]] = {
    "time_s": field_spec("s", "seconds after the top of the hour; 'inf' = more than an hour"),
    "until_s": field_spec("s", "seconds from now to the mark; 'inf' indefinite", minus_one=False),
    "since_s": field_spec("s", "seconds from the mark to now; '-inf' indefinite", minus_one=False),
    "mark_ds": field_spec("0.1 s", "the TimeMark a producer sends"),
    "unix_s": field_spec("s", "UNIX time of the message (-1: timeStamp not sent)"),
}
"""The output fields of ``timemark.v1.json`` (unit, meaning, "not applicable")."""


def build(b: Builder) -> None:
    for ed in ("2016", "2023"):
        marks = [
            (0, "top of the hour"),
            (1, "first tenth"),
            (22120, "ordinary mark (sample 12111)"),
            (35991, "35991, leap-second note of 2016 read as ordinary"),
            (35999, "last ordinary mark"),
        ]
        for mark, what in marks:
            b.add(
                f"e{ed}-m{mark}",
                f"J2735-{ed}: {what}",
                "time_mark_seconds",
                {"mark_ds": mark, "edition": ed},
            )
        b.add(
            f"e{ed}-negative",
            f"J2735-{ed}: -1 is out of range",
            "time_mark_seconds",
            {"mark_ds": -1, "edition": ed},
            error=True,
        )
    t16: list[tuple[int, str, bool]] = [
        (36000, "36000 = more than an hour ahead (inf)", False),
        (36001, "36001 = unknown (-1)", False),
        (36002, "36002 is invalid in 2016", True),
        (36009, "36009 is invalid in 2016", True),
        (36010, "36010 is invalid in 2016", True),
        (36111, "36111 is invalid in 2016", True),
    ]
    for mark, what, err in t16:
        b.add(
            f"e2016-m{mark}",
            f"J2735-2016: {what}",
            "time_mark_seconds",
            {"mark_ds": mark, "edition": "2016"},
            error=err,
        )
    t23: list[tuple[int, str, bool]] = [
        (36000, "36000 = leap second 3600.0 s", False),
        (36001, "36001 = leap second 3600.1 s (not unknown)", False),
        (36009, "36009 = last leap-second mark", False),
        (36010, "36010 is reserved", True),
        (36110, "36110 is reserved", True),
        (36111, "36111 = unknown (-1)", False),
        (36112, "36112 is out of range", True),
    ]
    for mark, what, err in t23:
        b.add(
            f"e2023-m{mark}",
            f"J2735-2023: {what}",
            "time_mark_seconds",
            {"mark_ds": mark, "edition": "2023"},
            error=err,
        )

    def until(
        name: str,
        what: str,
        mark: int,
        now: float,
        ed: str = "2016",
        tol: float = 60.0,
        *,
        error: bool = False,
    ) -> None:
        b.add(
            name,
            what,
            "seconds_until",
            {"mark_ds": mark, "now_s": now, "edition": ed, "past_tolerance_s": tol},
            error=error,
        )

    until("sample-12111", "sample 12111: 136.824 s ahead", 22120, 2075.176)
    until("same-hour", "later in the same hour", 1000, 50.0)
    until("at-now", "the mark is now", 500, 50.0)
    until("rollover-next-hour", "before now: next hour (rollover)", 100, 3590.0)
    until("rollover-at-top", "mark 0 just before the top of the hour (rollover)", 0, 3599.9)
    until("past-within-tolerance", "0.3 s past: negative, not next hour", 9997, 1000.0)
    until("past-at-tolerance", "exactly 60 s past: -60", 9400, 1000.0)
    until("rollover-past-beyond-tolerance", "60.1 s past: next hour (rollover)", 9399, 1000.0)
    until("rollover-previous-hour", "35999 at 0.2 s: 0.3 s ago (rollover back)", 35999, 0.2)
    until("rollover-edge-3540", "3540 s ahead folds to -60 s (rollover back)", 35400, 0.0)
    until("ahead-3539-9", "3539.9 s ahead stays ahead", 35399, 0.0)
    until(
        "rollover-tolerance-zero",
        "tolerance 0: 0.1 s past is next hour (rollover)",
        9999,
        1000.0,
        tol=0.0,
    )
    until("e2016-indefinite", "2016 36000: inf", 36000, 100.0)
    until("e2016-unknown", "2016 36001: unknown (null)", 36001, 100.0)
    until("e2016-invalid", "2016 36005: invalid", 36005, 100.0, error=True)
    until("e2023-leap", "2023 36000 at 3599.5: 0.5 s, current hour", 36000, 3599.5, "2023")
    until(
        "e2023-leap-from-start", "2023 36005 early in the hour: current hour", 36005, 10.0, "2023"
    )
    until("e2023-unknown", "2023 36111: unknown (null)", 36111, 100.0, "2023")
    until("e2023-36000-not-indefinite", "2023 36000 is no 'inf'", 36000, 3000.0, "2023")
    until("e2023-reserved", "2023 36050: reserved", 36050, 100.0, "2023", error=True)
    until(
        "rollover-now-in-leap-second",
        "now 3600.5 (in a leap second), mark 10: 3601-s hour (rollover)",
        100,
        3600.5,
    )
    until("past-at-tolerance-decimal", "mark 44 at 64.4: exactly 60 s past: -60", 44, 64.4)
    until(
        "rollover-past-beyond-tolerance-decimal",
        "mark 43 at 64.4: 60.1 s past: next hour (rollover)",
        43,
        64.4,
    )
    until("now-negative", "now -0.1 is refused", 100, -0.1, error=True)
    until("now-3601", "now 3601 is refused", 100, 3601.0, error=True)
    until("tolerance-too-large", "tolerance 1800.1 is refused", 100, 0.0, tol=1800.1, error=True)

    def since(
        name: str,
        what: str,
        mark: int,
        now: float,
        ed: str = "2016",
        tol: float = 60.0,
        *,
        error: bool = False,
    ) -> None:
        b.add(
            name,
            what,
            "seconds_since",
            {"mark_ds": mark, "now_s": now, "edition": ed, "future_tolerance_s": tol},
            error=error,
        )

    since("same-hour", "started 50 s ago", 1000, 150.0)
    since("rollover-previous-hour", "started in the previous hour (rollover)", 35950, 10.0)
    since("future-within-tolerance", "0.5 s in the future: -0.5", 1005, 100.0)
    since(
        "rollover-future-beyond-tolerance", "61 s in the future: 59 min ago (rollover)", 1610, 100.0
    )
    since("e2016-indefinite", "2016 36000: -inf", 36000, 100.0)
    since("e2016-unknown", "2016 36001: unknown (null)", 36001, 100.0)
    since("e2023-leap-this-hour", "2023 36003 at 3600.8: 0.5 s ago", 36003, 3600.8, "2023")
    since(
        "rollover-e2023-leap-previous-hour",
        "2023 36000 at 100 s: the previous hour's leap second",
        36000,
        100.0,
        "2023",
    )
    since("now-in-leap-second", "now 3600.4, mark 35990: 1.4 s ago", 35990, 3600.4)
    since("e2023-unknown", "2023 36111: unknown (null)", 36111, 100.0, "2023")
    # Issue 15: boundaries decided on decimal values (integer nanoseconds), and the
    # 3601-s hour while now is inside a leap second.
    since("future-at-tolerance-decimal", "mark 1244 at 64.4: exactly 60 s ahead: -60", 1244, 64.4)
    since(
        "rollover-now-in-leap-second-next-hour",
        "now 3600.5 (in a leap second), mark 0: the next hour's, 0.5 s ahead (rollover)",
        0,
        3600.5,
    )
    since(
        "now-in-leap-second-early-mark",
        "now 3600.5 (in a leap second), mark 35000: 100.5 s ago",
        35000,
        3600.5,
    )

    def encode(
        name: str, what: str, offset: float, now: float, ed: str = "2016", *, error: bool = False
    ) -> None:
        b.add(
            name,
            what,
            "encode_time_mark",
            {"seconds_from_now": offset, "now_s": now, "edition": ed},
            error=error,
        )

    encode("sample-12111", "136.824 s after 2075.176 s: 22120", 136.824, 2075.176)
    encode("rollover", "20 s after 3590 s: 100 (rollover)", 20.0, 3590.0)
    encode("half-up", "rounds half up: 0.05 s after 0 s", 0.05, 0.0)
    encode("negative-offset", "a startTime 10 s ago", -10.0, 5.0)
    encode("e2016-hour-ahead", "2016: an hour ahead is 36000", 3600.0, 10.0)
    encode("e2023-hour-ahead", "2023: an hour ahead is refused", 3600.0, 10.0, "2023", error=True)
    encode("half-up-decimal", "rounds half up on the decimal sum: 0.05 s after 2.3 s", 0.05, 2.3)
    encode("half-up-decimal-late", "0.05 s after 3599.9 s: 36000 folds to 0", 0.05, 3599.9)
    encode("hour-ago", "exactly an hour ago: the mark of now", -3600.0, 10.0)
    encode("beyond-hour-ago", "more than an hour ago is refused", -3600.1, 10.0, error=True)
    encode("now-3600", "now 3600 is refused", 1.0, 3600.0, error=True)

    def mtime(
        name: str,
        what: str,
        moy: int | None,
        ts: int | None,
        receive: float,
        skew: float = 1.0,
        *,
        error: bool = False,
    ) -> None:
        b.add(
            name,
            what,
            "message_time_unix",
            {"moy": moy, "timestamp_ms": ts, "receive_unix_s": receive, "clock_skew_s": skew},
            error=error,
        )

    recv = 1733852080.359  # 2024-12-10T17:34:40.359Z
    mtime("sample-12111", "no moy: this minute's 35.176 s", None, 35176, recv)
    mtime("moy-invalid", "moy 527040 = not sent: like no moy", 527040, 35176, recv)
    mtime("previous-minute", "no moy, 50.0 s > receive + skew: previous minute", None, 50000, recv)
    mtime("within-skew", "no moy, 0.5 s after receive: this minute", None, 40859, recv)
    mtime(
        "minute-rollover",
        "no moy, 59.9 s received at :00.2: previous minute",
        None,
        59900,
        1733852160.2,
    )
    mtime(
        "with-moy",
        "moy 496413 (2024-12-10T17:33) wins over the receive minute",
        496413,
        35176,
        recv,
    )
    mtime(
        "year-rollover",
        "moy of 2024-12-31T23:59 received 2025-01-01T00:00:10Z",
        527039,
        58000,
        1735689610.0,
    )
    mtime("timestamp-unavailable", "timeStamp 65535: -1 (use the receive time)", None, 65535, recv)
    mtime("timestamp-absent", "no timeStamp: -1", 496413, None, recv)
    mtime(
        "leap-second",
        "timeStamp 60500: first instant of the next minute",
        None,
        60500,
        1733852090.0,
    )
    mtime(
        "moy-beyond-common-year",
        "moy 525600 received 2025-06-01: 2024-12-31T00:00 (2024 has the minute)",
        525600,
        0,
        1748736000.0,
    )
    mtime(
        "moy-runs-into-next-year",
        "moy 526000 received 2025-12-31T12:00Z: 2026-01-01T06:40 (2025 lacks the minute)",
        526000,
        0,
        1767182400.0,
    )
    mtime("timestamp-reserved", "timeStamp 61000 is reserved", None, 61000, recv, error=True)
    mtime("moy-out-of-range", "moy 527041 is refused", 527041, 1000, recv, error=True)
