"""RLVW: equations (1)-(3), the cases the paper leaves open, the extended assessment and
the array twin. Row names (R1..R12) are those of docs/algorithms.md."""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from glosa_core import (
    InvalidInputError,
    MovementPhaseState,
    RlvwZone,
    SignalColor,
    rlvw_assessment,
    rlvw_warning,
    rlvw_warning_array,
    signal_color,
)
from glosa_core.rlvw import ITE_DECEL_MPS2, ITE_REACTION_TIME_S
from tests._build import ARGUMENT_ERRORS, bool_converted_when_compiled, wrong_type_when_compiled

G, Y, R = SignalColor.GREEN, SignalColor.YELLOW, SignalColor.RED
NOT_TIMED = [c for c in SignalColor if not c.is_timed]
SETTINGS = settings(max_examples=300, deadline=None)


# --- R1..R3: the paper's equations ----------------------------------------------------


@pytest.mark.parametrize(
    ("d", "v", "t_rem", "t_y", "expected"),
    [
        (100.0, 10.0, 5.0, 3.0, True),  # 10 s > 8 s
        (100.0, 10.0, 8.0, 3.0, False),  # 10 s < 11 s
        (100.0, 10.0, 7.0, 3.0, False),  # 10 s == 10 s: the inequality is strict
        (100.0, 10.0, 9.5, 0.0, True),  # yellow unknown: 0, as the paper allows
    ],
)
def test_row_r1_green_equation_1(
    d: float, v: float, t_rem: float, t_y: float, expected: bool
) -> None:
    assert rlvw_warning(G, d, v, t_rem, t_y) is expected


@pytest.mark.parametrize(
    ("d", "v", "t_rem", "expected"),
    [(100.0, 10.0, 3.0, True), (100.0, 10.0, 12.0, False), (100.0, 10.0, 10.0, False)],
)
def test_row_r2_yellow_equation_2_ignores_yellow_s(
    d: float, v: float, t_rem: float, expected: bool
) -> None:
    assert rlvw_warning(Y, d, v, t_rem) is expected
    assert rlvw_warning(Y, d, v, t_rem, 100.0) is expected


@pytest.mark.parametrize(
    ("d", "v", "t_rem", "expected"),
    [(100.0, 10.0, 12.0, True), (100.0, 10.0, 8.0, False), (100.0, 10.0, 10.0, False)],
)
def test_row_r3_red_equation_3(d: float, v: float, t_rem: float, expected: bool) -> None:
    assert rlvw_warning(R, d, v, t_rem) is expected
    assert rlvw_warning(R, d, v, t_rem, 100.0) is expected  # yellow_s plays no part on red


# --- R4..R9: where the paper is silent -------------------------------------------------


@pytest.mark.parametrize("color", [G, Y, R])
def test_row_r4_stationary_vehicle_is_never_warned(color: SignalColor) -> None:
    assert rlvw_warning(color, 100.0, 0.0, 5.0, 3.0) is False
    assert rlvw_warning(color, 1.0, 0.0, math.inf) is False


def test_row_r4_creeping_vehicle_follows_the_equations() -> None:
    assert rlvw_warning(G, 100.0, 1e-3, 10.0) is True  # it will not make the green
    assert rlvw_warning(R, 100.0, 1e-3, 10.0) is False  # it arrives long after the red


@pytest.mark.parametrize("color", [G, Y, R])
@pytest.mark.parametrize("d", [0.0, -0.0, -5.0])
def test_row_r5_at_or_past_the_line_no_warning(color: SignalColor, d: float) -> None:
    assert rlvw_warning(color, d, 10.0, 5.0) is False


@pytest.mark.parametrize("color", [G, Y, R])
def test_row_r6_unknown_remaining_no_warning(color: SignalColor) -> None:
    assert rlvw_warning(color, 50.0, 10.0, None) is False


@pytest.mark.parametrize("color", [G, Y, R])
def test_row_r7_stale_remaining_no_warning(color: SignalColor) -> None:
    assert rlvw_warning(color, 50.0, 10.0, -0.1) is False
    assert rlvw_warning(color, 500.0, 1.0, -30.0, 3.0) is False


def test_row_r8_indefinite_remaining() -> None:
    assert rlvw_warning(G, 500.0, 1.0, math.inf) is False
    assert rlvw_warning(Y, 500.0, 1.0, math.inf) is False
    assert rlvw_warning(R, 500.0, 1.0, math.inf) is True  # a red that does not end
    assert rlvw_warning(R, 500.0, 0.0, math.inf) is False  # ... but the vehicle is at rest


@pytest.mark.parametrize("color", NOT_TIMED)
def test_row_r9_untimed_colours_no_warning(color: SignalColor) -> None:
    assert rlvw_warning(color, 50.0, 10.0, 1.0) is False
    assert rlvw_warning(color, 50.0, 10.0, 100.0) is False


# --- R10: invalid input ----------------------------------------------------------------


@pytest.mark.parametrize(
    ("args", "parameter"),
    [
        ((G, math.nan, 10.0, 5.0), "distance_m"),
        ((G, math.inf, 10.0, 5.0), "distance_m"),
        ((G, -math.inf, 10.0, 5.0), "distance_m"),
        ((G, 50.0, math.nan, 5.0), "speed_mps"),
        ((G, 50.0, math.inf, 5.0), "speed_mps"),
        ((G, 50.0, -0.1, 5.0), "speed_mps"),
        pytest.param((G, 50.0, True, 5.0), "speed_mps", marks=bool_converted_when_compiled),
        ((G, 50.0, 10.0, math.nan), "remaining_s"),
        ((G, 50.0, 10.0, -math.inf), "remaining_s"),
        pytest.param((G, 50.0, 10.0, "5"), "remaining_s", marks=wrong_type_when_compiled),
        ((G, 50.0, 10.0, 5.0, -1.0), "yellow_s"),
        ((G, 50.0, 10.0, 5.0, math.inf), "yellow_s"),
        pytest.param(("green", 50.0, 10.0, 5.0), "color", marks=wrong_type_when_compiled),
        pytest.param(
            (MovementPhaseState.PROTECTED_MOVEMENT_ALLOWED, 50.0, 10.0, 5.0),
            "color",
            marks=wrong_type_when_compiled,
        ),
    ],
)
def test_row_r10_invalid_input_raises(args: tuple[object, ...], parameter: str) -> None:
    with pytest.raises(InvalidInputError) as info:
        rlvw_warning(*args)  # type: ignore[arg-type]
    assert info.value.parameter == parameter


# --- properties ------------------------------------------------------------------------

finite_d = st.floats(-50.0, 2000.0)
speeds = st.floats(0.0, 60.0)
remaining = st.one_of(st.none(), st.just(math.inf), st.floats(-100.0, 300.0))
yellows = st.floats(0.0, 10.0)


@SETTINGS
@given(
    color=st.sampled_from([G, Y, R]),
    d=st.floats(0.01, 2000.0),
    v=st.floats(0.01, 60.0),
    t=st.floats(0.0, 300.0),
    y=yellows,
)
def test_property_agrees_with_the_papers_division_form_in_exact_arithmetic(
    color: SignalColor, d: float, v: float, t: float, y: float
) -> None:
    """For v > 0, d >= 0 and t >= 0 away from exact ties, the warning is the paper's
    d / v > t (+ t_yellow) or d / v < t, evaluated in exact rational arithmetic."""
    fd, fv, ft, fy = Fraction(d), Fraction(v), Fraction(t), Fraction(y)
    ratio = fd / fv
    threshold = ft + fy if color is G else ft
    assume(abs(ratio - threshold) > Fraction(1, 10**9) * (1 + threshold))
    expected = ratio < threshold if color is R else ratio > threshold
    assert rlvw_warning(color, d, v, t, y) is expected


@SETTINGS
@given(
    codes=st.lists(st.integers(0, 9), min_size=1, max_size=20),
    data=st.data(),
)
def test_property_array_twin_equals_scalar_element_wise(
    codes: list[int], data: st.DataObject
) -> None:
    """rlvw_warning_array(codes, ...)[i] == rlvw_warning(signal_color(codes[i]), ...)."""
    n = len(codes)
    ds = data.draw(st.lists(finite_d, min_size=n, max_size=n))
    vs = data.draw(st.lists(speeds, min_size=n, max_size=n))
    ts = data.draw(st.lists(remaining, min_size=n, max_size=n))
    ys = data.draw(st.lists(yellows, min_size=n, max_size=n))
    got = rlvw_warning_array(
        np.array(codes), ds, vs, [math.nan if t is None else t for t in ts], ys
    )
    assert got.dtype == np.bool_
    assert got.shape == (n,)
    for i in range(n):
        color = signal_color(MovementPhaseState(codes[i]))
        assert bool(got[i]) is rlvw_warning(color, ds[i], vs[i], ts[i], ys[i])


def test_array_twin_broadcasts_and_rejects_bad_entries() -> None:
    out = rlvw_warning_array([[3], [6]], 100.0, [5.0, 20.0], 12.0)
    # red: 100 < 5 x 12 no, 100 < 20 x 12 yes; green: 100 > 5 x 12 yes, 100 > 20 x 12 no
    assert out.tolist() == [[False, True], [True, False]]
    with pytest.raises(InvalidInputError, match=r"phase_states\[1\]"):
        rlvw_warning_array([3, 10], 100.0, 5.0, 12.0)
    with pytest.raises(InvalidInputError, match="integer array"):
        rlvw_warning_array([3.0], 100.0, 5.0, 12.0)
    with pytest.raises(InvalidInputError, match=r"speed_mps\[0\]"):
        rlvw_warning_array([3], 100.0, -1.0, 12.0)
    with pytest.raises(InvalidInputError, match=r"remaining_s\[0\]"):
        rlvw_warning_array([3], 100.0, 1.0, -np.inf)
    with pytest.raises(InvalidInputError, match=r"distance_m\[0\]"):
        rlvw_warning_array([3], np.nan, 1.0, 1.0)


anything = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-(10**6), 10**6),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=3),
    st.sampled_from(list(SignalColor)),
)


@SETTINGS
@given(color=anything, d=anything, v=anything, t=anything, y=anything)
def test_property_only_invalid_input_error_escapes(
    color: object, d: object, v: object, t: object, y: object
) -> None:
    """For arbitrary arguments the functions return a bool / assessment or raise
    InvalidInputError (or, compiled, mypyc's TypeError for another type), nothing else."""
    for func in (rlvw_warning, rlvw_assessment):
        try:
            result = func(color, d, v, t, y)  # type: ignore[arg-type]
        except ARGUMENT_ERRORS:
            continue
        assert result is not None


# --- R11, R12: the extended assessment (beyond the paper) -------------------------------


def test_row_r11_stopping_distance_formula() -> None:
    a = rlvw_assessment(Y, 100.0, 20.0, 2.0, reaction_time_s=1.5, decel_mps2=4.0)
    assert a.stopping_distance_m == pytest.approx(20.0 * 1.5 + 400.0 / 8.0)
    assert a.can_stop is True  # 80 m <= 100 m
    assert a.time_to_line_s == pytest.approx(5.0)
    default = rlvw_assessment(Y, 100.0, 20.0, 2.0)
    expected = 20.0 * ITE_REACTION_TIME_S + 400.0 / (2.0 * ITE_DECEL_MPS2)
    assert default.stopping_distance_m == pytest.approx(expected)


@pytest.mark.parametrize(
    ("color", "d", "v", "t_rem", "zone"),
    [
        (Y, 100.0, 10.0, 12.0, RlvwZone.OPTION),  # clears in 10 s, stops in 26.4 m
        (Y, 30.0, 15.0, 3.0, RlvwZone.MUST_GO),  # clears in 2 s, needs 51.9 m to stop
        (Y, 100.0, 10.0, 3.0, RlvwZone.MUST_STOP),  # reaches in 10 s on red, can stop
        (Y, 30.0, 15.0, 1.0, RlvwZone.DILEMMA),  # neither
        (R, 30.0, 15.0, 10.0, RlvwZone.DILEMMA),  # a red it cannot stop for
        (R, 200.0, 10.0, 30.0, RlvwZone.MUST_STOP),
        (R, 200.0, 10.0, 10.0, RlvwZone.OPTION),  # arrives after the red
        (G, 300.0, 10.0, 5.0, RlvwZone.MUST_STOP),
    ],
)
def test_row_r12_dilemma_zone_classification(
    color: SignalColor, d: float, v: float, t_rem: float, zone: RlvwZone
) -> None:
    a = rlvw_assessment(color, d, v, t_rem)
    assert a.zone is zone
    assert a.in_dilemma_zone is (zone is RlvwZone.DILEMMA)
    assert a.warning is (zone in (RlvwZone.MUST_STOP, RlvwZone.DILEMMA))
    assert a.clears is not a.warning


@pytest.mark.parametrize(
    ("color", "d", "v", "t_rem"),
    [
        (SignalColor.DARK, 50.0, 10.0, 5.0),
        (G, 50.0, 10.0, None),
        (G, 50.0, 10.0, -1.0),
        (R, 50.0, 0.0, 5.0),
        (R, -1.0, 10.0, 5.0),
    ],
)
def test_row_r12_not_applicable(
    color: SignalColor, d: float, v: float, t_rem: float | None
) -> None:
    a = rlvw_assessment(color, d, v, t_rem)
    assert a.zone is RlvwZone.NOT_APPLICABLE
    assert a.warning is False
    assert a.clears is False


@SETTINGS
@given(
    color=st.sampled_from(list(SignalColor)),
    d=finite_d,
    v=speeds,
    t=remaining,
    y=yellows,
    t_r=st.floats(0.0, 3.0),
    a=st.floats(0.5, 10.0),
)
def test_property_assessment_never_changes_the_papers_warning(
    color: SignalColor, d: float, v: float, t: float | None, y: float, t_r: float, a: float
) -> None:
    """rlvw_assessment(...).warning == rlvw_warning(...) whatever the extra parameters,
    and can_stop is exactly stopping distance <= distance."""
    r = rlvw_assessment(color, d, v, t, y, reaction_time_s=t_r, decel_mps2=a)
    assert r.warning is rlvw_warning(color, d, v, t, y)
    assert r.can_stop is (d > 0.0 and v * t_r + v * v / (2.0 * a) <= d)
