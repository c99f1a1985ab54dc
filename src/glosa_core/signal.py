"""J2735 signal enumerations and the colour classification the algorithms use.

Codes are those of SAE J2735 (identical in the 2016 and 2023 editions and in ISO TS 19091).

The paper's equations (1)-(3) distinguish green, yellow and red only. Every
MovementPhaseState is mapped to one :class:`SignalColor`; only ``GREEN``, ``YELLOW`` and
``RED`` carry timing the equations can use. The mapping, with its reasons:

=====  ============================  ===================  =========================================
code   MovementPhaseState            SignalColor          why
=====  ============================  ===================  =========================================
0      unavailable                   UNKNOWN              no information
1      dark                          DARK                 signal off: no warning, no advice
2      stop-Then-Proceed             FLASHING_RED         a stop sign, not a timed phase
3      stop-And-Remain               RED                  steady red
4      pre-Movement                  RED                  red+amber: the line may not be crossed yet
5      permissive-Movement-Allowed   GREEN                permissive green
6      protected-Movement-Allowed    GREEN                protected green
7      permissive-clearance          YELLOW               permissive yellow
8      protected-clearance           YELLOW               protected yellow
9      caution-Conflicting-Traffic   FLASHING_YELLOW      proceed with caution, no timed phase
=====  ============================  ===================  =========================================
"""

from __future__ import annotations

import enum
from typing import Final

from glosa_core._check import check_int

__all__ = [
    "MovementPhaseState",
    "SignalColor",
    "signal_color",
    "time_interval_confidence_probability",
]


@enum.unique
class MovementPhaseState(enum.IntEnum):
    """J2735 MovementPhaseState (DE_MovementPhaseState), with its wire codes."""

    UNAVAILABLE = 0
    DARK = 1
    STOP_THEN_PROCEED = 2  # flashing red
    STOP_AND_REMAIN = 3  # red
    PRE_MOVEMENT = 4  # red + amber (EU)
    PERMISSIVE_MOVEMENT_ALLOWED = 5  # permissive green
    PROTECTED_MOVEMENT_ALLOWED = 6  # protected green
    PERMISSIVE_CLEARANCE = 7  # permissive yellow
    PROTECTED_CLEARANCE = 8  # protected yellow
    CAUTION_CONFLICTING_TRAFFIC = 9  # flashing yellow

    @property
    def asn1_name(self) -> str:
        """The ASN.1 identifier, as asn1c XER and asn1tools write it."""
        return _ASN1_NAMES[self]

    @classmethod
    def from_asn1_name(cls, name: str) -> MovementPhaseState:
        """The state for an ASN.1 identifier (``"stop-And-Remain"``) or an ODE JSON
        name (``"STOP_AND_REMAIN"``); :class:`KeyError` if neither.

        >>> MovementPhaseState.from_asn1_name("protected-Movement-Allowed")
        <MovementPhaseState.PROTECTED_MOVEMENT_ALLOWED: 6>
        >>> MovementPhaseState.from_asn1_name("STOP_AND_REMAIN")
        <MovementPhaseState.STOP_AND_REMAIN: 3>
        """
        return _BY_NAME[name]

    @property
    def is_protected(self) -> bool:
        """True for the protected green and protected yellow states."""
        return self in (
            MovementPhaseState.PROTECTED_MOVEMENT_ALLOWED,
            MovementPhaseState.PROTECTED_CLEARANCE,
        )


_ASN1_NAMES: Final[dict[MovementPhaseState, str]] = {
    MovementPhaseState.UNAVAILABLE: "unavailable",
    MovementPhaseState.DARK: "dark",
    MovementPhaseState.STOP_THEN_PROCEED: "stop-Then-Proceed",
    MovementPhaseState.STOP_AND_REMAIN: "stop-And-Remain",
    MovementPhaseState.PRE_MOVEMENT: "pre-Movement",
    MovementPhaseState.PERMISSIVE_MOVEMENT_ALLOWED: "permissive-Movement-Allowed",
    MovementPhaseState.PROTECTED_MOVEMENT_ALLOWED: "protected-Movement-Allowed",
    MovementPhaseState.PERMISSIVE_CLEARANCE: "permissive-clearance",
    MovementPhaseState.PROTECTED_CLEARANCE: "protected-clearance",
    MovementPhaseState.CAUTION_CONFLICTING_TRAFFIC: "caution-Conflicting-Traffic",
}
_BY_NAME: Final[dict[str, MovementPhaseState]] = {
    **{name: state for state, name in _ASN1_NAMES.items()},
    **{state.name: state for state in MovementPhaseState},
}


@enum.unique
class SignalColor(enum.Enum):
    """The signal colour a movement shows, as the algorithms classify it.

    Only ``GREEN``, ``YELLOW`` and ``RED`` are timed phases that equations (1)-(3) of the
    paper apply to; the others give no warning and no advice.
    """

    GREEN = "green"
    YELLOW = "yellow"
    RED = "red"
    FLASHING_RED = "flashing-red"
    FLASHING_YELLOW = "flashing-yellow"
    DARK = "dark"
    UNKNOWN = "unknown"

    @property
    def is_timed(self) -> bool:
        """True for the colours whose phase has an end time: green, yellow, red."""
        return self is SignalColor.GREEN or self is SignalColor.YELLOW or self is SignalColor.RED


_COLOR: Final[dict[MovementPhaseState, SignalColor]] = {
    MovementPhaseState.UNAVAILABLE: SignalColor.UNKNOWN,
    MovementPhaseState.DARK: SignalColor.DARK,
    MovementPhaseState.STOP_THEN_PROCEED: SignalColor.FLASHING_RED,
    MovementPhaseState.STOP_AND_REMAIN: SignalColor.RED,
    MovementPhaseState.PRE_MOVEMENT: SignalColor.RED,
    MovementPhaseState.PERMISSIVE_MOVEMENT_ALLOWED: SignalColor.GREEN,
    MovementPhaseState.PROTECTED_MOVEMENT_ALLOWED: SignalColor.GREEN,
    MovementPhaseState.PERMISSIVE_CLEARANCE: SignalColor.YELLOW,
    MovementPhaseState.PROTECTED_CLEARANCE: SignalColor.YELLOW,
    MovementPhaseState.CAUTION_CONFLICTING_TRAFFIC: SignalColor.FLASHING_YELLOW,
}


def signal_color(state: MovementPhaseState) -> SignalColor:
    """Classify a MovementPhaseState as the colour the algorithms use.

    Parameters
    ----------
    state : MovementPhaseState
        The current event state of a movement.

    Returns
    -------
    SignalColor
        See the table in this module's docstring.

    Examples
    --------
    >>> signal_color(MovementPhaseState.PRE_MOVEMENT)
    <SignalColor.RED: 'red'>
    >>> signal_color(MovementPhaseState.PERMISSIVE_CLEARANCE)
    <SignalColor.YELLOW: 'yellow'>
    """
    if type(state) is MovementPhaseState:  # the decoded messages' case: one dict lookup
        return _COLOR[state]
    return _COLOR[MovementPhaseState(state)]  # an int (or anything else) checked by value


# J2735 DE_TimeIntervalConfidence: the probability that likelyTime is right, by code.
TIME_INTERVAL_CONFIDENCE_PERCENT: Final[tuple[int, ...]] = (
    21, 36, 47, 56, 62, 68, 73, 77, 81, 85, 88, 91, 94, 96, 98, 100,
)  # fmt: skip


def time_interval_confidence_probability(code: int) -> float:
    """The probability (0..1) that a likelyTime is right, for TimeIntervalConfidence 0..15.

    Parameters
    ----------
    code : int
        DE_TimeIntervalConfidence, 0..15.

    Returns
    -------
    float
        0.21 for code 0 up to 1.00 for code 15.

    Raises
    ------
    InvalidInputError
        If ``code`` is not an integer in 0..15.

    Examples
    --------
    >>> time_interval_confidence_probability(0)
    0.21
    >>> time_interval_confidence_probability(15)
    1.0
    """
    c = check_int("confidence", code, 0, 15)
    return TIME_INTERVAL_CONFIDENCE_PERCENT[c] / 100.0
