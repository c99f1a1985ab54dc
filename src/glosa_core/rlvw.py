"""Red Light Violation Warning (RLVW): equations (1)-(3) of the paper, and an extended
assessment beyond it.

Source: Kavas-Torris, Cantas, Gelbal, Guvenc, "Hardware-in-the-Loop and Road Testing of
RLVW and GLOSA Connected Vehicle Applications", section "Violation Warning". With
``d`` the distance to the stop line (m), ``v`` the speed (m/s), ``t_rem`` the time left in
the current phase (s) and ``t_yellow`` the yellow duration (s), the warning is

* green:  ``d / v > t_rem + t_yellow``   (1)
* yellow: ``d / v > t_rem``              (2)
* red:    ``d / v < t_rem``              (3)

:func:`rlvw_warning` is exactly these, written as ``d > v t`` and ``d < v t`` so that no
speed is divided by. Where the paper is silent, glosa_core decides (also in
``docs/conventions.md``):

==========================================  ===============================================
case                                        result
==========================================  ===============================================
``speed_mps == 0`` (stationary)             no warning: a vehicle at rest is never warned
``distance_m <= 0`` (at or past the line)   no warning
``remaining_s is None`` (unknown)           no warning
``remaining_s < 0`` (stale end time)        no warning; staleness is reported upstream
``remaining_s == inf`` (indefinite)         green, yellow: no warning; red: warning if moving
dark, flashing, unknown colour              no warning: no timed phase
NaN, inf or negative speed; NaN or inf      :class:`~glosa_core.errors.InvalidInputError`
distance; NaN or ``-inf`` remaining;
negative or non-finite yellow
==========================================  ===============================================

A small positive speed is not special: on green a creeping vehicle far from the line is
warned (it will not make the green), on red it is not (it arrives after the red); that is
what (1) and (3) say as ``v`` tends to 0.

:func:`rlvw_assessment` goes beyond the paper: with a driver reaction time ``t_r`` and a
comfortable deceleration ``a``, the stopping distance is ``v t_r + v^2 / (2 a)``; the
vehicle can stop if that is at most ``d``, and clears if the paper's warning is off. The
four combinations are the classic zones (option, must-go, must-stop, dilemma). It never
changes :func:`rlvw_warning`.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass
from typing import Final, final

import numpy as np
import numpy.typing as npt

from glosa_core._check import check_finite, check_nonnegative, check_positive
from glosa_core._kinematics import check_array, check_color, check_time_or_none
from glosa_core.errors import InvalidInputError
from glosa_core.signal import MovementPhaseState, SignalColor, signal_color

__all__ = [
    "ITE_DECEL_MPS2",
    "ITE_REACTION_TIME_S",
    "BoolArray",
    "RlvwAssessment",
    "RlvwZone",
    "rlvw_assessment",
    "rlvw_warning",
    "rlvw_warning_array",
]

BoolArray = npt.NDArray[np.bool_]

# Institute of Transportation Engineers, kinematic change-interval model (Guidelines for
# Determining Traffic Signal Change and Clearance Intervals, 2020): perception-reaction
# time 1.0 s and deceleration 10 ft/s^2.
ITE_REACTION_TIME_S: Final = 1.0
ITE_DECEL_MPS2: Final = 3.048  # 10 ft/s^2


def _check_speed_distance(distance_m: object, speed_mps: object) -> tuple[float, float]:
    return check_finite("distance_m", distance_m), check_nonnegative("speed_mps", speed_mps)


def _warning(color: SignalColor, d: float, v: float, t_rem: float | None, t_y: float) -> bool:
    # The scalar core of equations (1)-(3), on checked arguments.
    if not color.is_timed or t_rem is None or t_rem < 0.0 or d <= 0.0 or v == 0.0:
        return False
    if color is SignalColor.GREEN:
        return d > v * (t_rem + t_y)  # (1)  d / v > t_rem + t_yellow
    if color is SignalColor.YELLOW:
        return d > v * t_rem  # (2)  d / v > t_rem
    return d < v * t_rem  # (3)  d / v < t_rem   (red)


def rlvw_warning(
    color: SignalColor,
    distance_m: float,
    speed_mps: float,
    remaining_s: float | None,
    yellow_s: float = 0.0,
) -> bool:
    """The paper's red-light violation warning, equations (1)-(3).

    Parameters
    ----------
    color : SignalColor
        Colour of the movement the vehicle's lane is connected to.
    distance_m : float
        Distance along the lane to the stop line, m; finite. ``<= 0`` is at or past it.
    speed_mps : float
        Vehicle speed, m/s; finite, ``>= 0``.
    remaining_s : float or None
        Time until the current phase ends (minEndTime minus now), s. ``None`` unknown,
        ``math.inf`` indefinite, negative stale.
    yellow_s : float, optional
        Yellow duration (``t_yellow``), s, finite ``>= 0``; used on green only. Default 0,
        as the paper allows when it is not known.

    Returns
    -------
    bool
        True when the vehicle, at its current speed, reaches the line on red. See the
        module docstring for the cases the paper leaves open.

    Raises
    ------
    InvalidInputError
        For a colour that is not a :class:`SignalColor`, a NaN or infinite distance, a
        NaN, infinite or negative speed, a NaN or ``-inf`` remaining time, or a negative
        or non-finite yellow.

    Examples
    --------
    >>> rlvw_warning(SignalColor.GREEN, 100.0, 10.0, 5.0, 3.0)  # 10 s > 5 s + 3 s
    True
    >>> rlvw_warning(SignalColor.RED, 100.0, 10.0, 12.0)  # 10 s < 12 s: arrives on red
    True
    >>> rlvw_warning(SignalColor.RED, 100.0, 0.0, 12.0)  # at rest: never warned
    False
    """
    c = check_color("color", color)
    d, v = _check_speed_distance(distance_m, speed_mps)
    t_rem = check_time_or_none("remaining_s", remaining_s)
    t_y = check_nonnegative("yellow_s", yellow_s)
    return _warning(c, d, v, t_rem, t_y)


@enum.unique
class RlvwZone(enum.Enum):
    """Where the vehicle is, in the terms of the dilemma-zone model (beyond the paper)."""

    NOT_APPLICABLE = "not-applicable"
    """No timed phase, timing unknown or stale, at rest, or at or past the line."""
    OPTION = "option"
    """Clears the line before red at its current speed, and could also stop comfortably."""
    MUST_GO = "must-go"
    """Clears the line before red, but could not stop comfortably before it."""
    MUST_STOP = "must-stop"
    """Would reach the line on red, and can still stop comfortably: the warning is useful."""
    DILEMMA = "dilemma"
    """Would reach the line on red and cannot stop comfortably before it."""


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class RlvwAssessment:
    """Result of :func:`rlvw_assessment`.

    Attributes
    ----------
    warning : bool
        The paper's warning, :func:`rlvw_warning` on the same inputs.
    zone : RlvwZone
        The dilemma-zone classification.
    stopping_distance_m : float
        ``v t_r + v^2 / (2 a)``, m: reaction distance plus comfortable braking distance.
    can_stop : bool
        ``stopping_distance_m <= distance_m`` (and the vehicle is before the line).
    clears : bool
        At its current speed the vehicle reaches the line when it is not red: the
        negation of the paper's warning where the zone applies, otherwise False.
    time_to_line_s : float or None
        ``d / v``, s; ``None`` at rest or at or past the line.
    """

    warning: bool
    zone: RlvwZone
    stopping_distance_m: float
    can_stop: bool
    clears: bool
    time_to_line_s: float | None

    def __post_init__(self) -> None:
        if not (self.stopping_distance_m >= 0.0):
            raise InvalidInputError("stopping_distance_m", ">= 0", self.stopping_distance_m)
        if self.zone is RlvwZone.NOT_APPLICABLE and (self.warning or self.clears):
            raise InvalidInputError("zone", "applicable when warning or clears", self.zone)
        if self.zone is not RlvwZone.NOT_APPLICABLE and self.warning == self.clears:
            raise InvalidInputError("clears", "the negation of warning", self.clears)

    @property
    def in_dilemma_zone(self) -> bool:
        """True when the vehicle can neither clear nor stop comfortably."""
        return self.zone is RlvwZone.DILEMMA


def rlvw_assessment(
    color: SignalColor,
    distance_m: float,
    speed_mps: float,
    remaining_s: float | None,
    yellow_s: float = 0.0,
    *,
    reaction_time_s: float = ITE_REACTION_TIME_S,
    decel_mps2: float = ITE_DECEL_MPS2,
) -> RlvwAssessment:
    """Extended warning beyond the paper: can the vehicle still stop, does it clear, is
    it in the dilemma zone.

    Parameters
    ----------
    color, distance_m, speed_mps, remaining_s, yellow_s
        As for :func:`rlvw_warning`.
    reaction_time_s : float, optional
        Driver perception-reaction time ``t_r``, s, finite ``>= 0``; default
        :data:`ITE_REACTION_TIME_S` (1.0 s).
    decel_mps2 : float, optional
        Comfortable deceleration ``a``, m/s², finite ``> 0``; default
        :data:`ITE_DECEL_MPS2` (3.048 m/s², 10 ft/s²).

    Returns
    -------
    RlvwAssessment
        ``stopping_distance_m = v t_r + v^2 / (2 a)``; ``can_stop`` when it is at most
        ``d``. Zone: option (clears, can stop), must-go (clears, cannot stop), must-stop
        (warning, can stop), dilemma (warning, cannot stop); not applicable where
        :func:`rlvw_warning` gives no warning for a reason other than the vehicle's
        motion (no timed phase, unknown or stale timing, at rest, at or past the line).

    Raises
    ------
    InvalidInputError
        As :func:`rlvw_warning`, and for a negative or non-finite reaction time or a
        non-positive or non-finite deceleration.

    Examples
    --------
    15 m/s, 30 m before a yellow with 1 s left: it reaches the line in 2 s (on red)
    and needs 15 + 36.9 = 51.9 m to stop.

    >>> a = rlvw_assessment(SignalColor.YELLOW, 30.0, 15.0, 1.0)
    >>> a.warning, a.zone, round(a.stopping_distance_m, 1)
    (True, <RlvwZone.DILEMMA: 'dilemma'>, 51.9)
    """
    c = check_color("color", color)
    d, v = _check_speed_distance(distance_m, speed_mps)
    t_rem = check_time_or_none("remaining_s", remaining_s)
    t_y = check_nonnegative("yellow_s", yellow_s)
    t_r = check_nonnegative("reaction_time_s", reaction_time_s)
    a = check_positive("decel_mps2", decel_mps2)
    warning = _warning(c, d, v, t_rem, t_y)
    stopping_m = v * t_r + v * v / (2.0 * a)
    moving_before_line = d > 0.0 and v > 0.0
    can_stop = d > 0.0 and stopping_m <= d
    applicable = c.is_timed and t_rem is not None and t_rem >= 0.0 and moving_before_line
    if not applicable:
        zone = RlvwZone.NOT_APPLICABLE
    elif warning:
        zone = RlvwZone.MUST_STOP if can_stop else RlvwZone.DILEMMA
    else:
        zone = RlvwZone.OPTION if can_stop else RlvwZone.MUST_GO
    return RlvwAssessment(
        warning=warning,
        zone=zone,
        stopping_distance_m=stopping_m,
        can_stop=can_stop,
        clears=applicable and not warning,
        time_to_line_s=d / v if moving_before_line else None,
    )


# ---------------------------------------------------------------------------------------
# numpy twin
# ---------------------------------------------------------------------------------------

_N_PHASE_STATES: Final = len(MovementPhaseState)
# Colour class per MovementPhaseState code: 0 no timed phase, 1 green, 2 yellow, 3 red.
_COLOR_CLASS: Final = np.array(
    [
        {SignalColor.GREEN: 1, SignalColor.YELLOW: 2, SignalColor.RED: 3}.get(
            signal_color(MovementPhaseState(code)), 0
        )
        for code in range(_N_PHASE_STATES)
    ],
    dtype=np.int64,
)


def _phase_codes(name: str, codes: npt.ArrayLike) -> npt.NDArray[np.int64]:
    arr = np.asarray(codes)
    if arr.dtype == np.bool_ or not np.issubdtype(arr.dtype, np.integer):
        raise InvalidInputError(name, "an integer array", f"array of dtype {arr.dtype}")
    out = arr.astype(np.int64)
    bad = (out < 0) | (out >= _N_PHASE_STATES)
    if bad.any():
        first = int(np.flatnonzero(bad)[0])
        raise InvalidInputError(
            f"{name}[{first}] (flat index)", "a MovementPhaseState code 0..9", int(out.flat[first])
        )
    return out


def rlvw_warning_array(
    phase_states: npt.ArrayLike,
    distance_m: npt.ArrayLike,
    speed_mps: npt.ArrayLike,
    remaining_s: npt.ArrayLike,
    yellow_s: npt.ArrayLike = 0.0,
) -> BoolArray:
    """Array twin of :func:`rlvw_warning`; all arguments broadcast.

    Parameters
    ----------
    phase_states : array_like of int
        J2735 MovementPhaseState codes 0..9 (the wire codes, not :class:`SignalColor`),
        classified as :func:`~glosa_core.signal.signal_color` does.
    distance_m, speed_mps : array_like of float
        As for :func:`rlvw_warning` (finite; speed ``>= 0``).
    remaining_s : array_like of float
        As for :func:`rlvw_warning`, with NaN for unknown (``None``).
    yellow_s : array_like of float, optional
        Finite, ``>= 0``; default 0.

    Returns
    -------
    numpy.ndarray of bool
        The broadcast shape; element ``i`` equals
        ``rlvw_warning(signal_color(MovementPhaseState(phase_states[i])), ...)``.

    Raises
    ------
    InvalidInputError
        Naming the first bad flat index, for the same cases as :func:`rlvw_warning` and
        for a non-integer or out-of-range phase-state array.

    Examples
    --------
    >>> rlvw_warning_array([6, 8, 3, 3, 1], 100.0, [10.0, 10.0, 10.0, 0.0, 10.0],
    ...                    [5.0, 5.0, 12.0, 12.0, 5.0], 3.0)
    array([ True,  True,  True, False, False])
    """
    cls = _COLOR_CLASS[_phase_codes("phase_states", phase_states)]
    d = np.asarray(distance_m, dtype=np.float64)
    check_array("distance_m", d, np.isfinite(d), "a finite number")
    v = np.asarray(speed_mps, dtype=np.float64)
    check_array("speed_mps", v, np.isfinite(v) & (v >= 0.0), "a finite number >= 0")
    t = np.asarray(remaining_s, dtype=np.float64)
    check_array("remaining_s", t, t != -np.inf, "a number or +inf (NaN = unknown)")
    y = np.asarray(yellow_s, dtype=np.float64)
    check_array("yellow_s", y, np.isfinite(y) & (y >= 0.0), "a finite number >= 0")
    cls, d, v, t, y = np.broadcast_arrays(cls, d, v, t, y)
    with np.errstate(invalid="ignore"):  # inf * 0 never reaches a result: v > 0 is required
        usable = (t >= 0.0) & (d > 0.0) & (v > 0.0)  # NaN (unknown) compares False
        green = (cls == 1) & (d > v * (t + y))  # (1)
        yellow = (cls == 2) & (d > v * t)  # (2)
        red = (cls == 3) & (d < v * t)  # (3)
    return np.asarray(usable & (green | yellow | red), dtype=np.bool_)
