"""GLOSA: every row of the decision table in docs/algorithms.md (G1..G14), the band
properties (arrives in green, tight where not clamped, within the clamps), RLVW
consistency on red, the array twin and the exceptions."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from glosa_core import (
    AdviceReason,
    ApproachState,
    GlosaOptions,
    InvalidInputError,
    SignalColor,
    SpeedAdvice,
    SpeedBand,
    TimingPolicy,
    glosa_advice,
    glosa_band,
    glosa_band_array,
    rlvw_warning,
)
from tests._build import ARGUMENT_ERRORS, raises_wrong_type

G, Y, R = SignalColor.GREEN, SignalColor.YELLOW, SignalColor.RED
PAPER = GlosaOptions.paper()
DEFAULT = GlosaOptions()
CONSTANT_ROBUST = GlosaOptions(use_acceleration=False)
SETTINGS = settings(max_examples=400, deadline=None)
# Properties about a band see only the inputs that have one.
BAND_SETTINGS = settings(
    max_examples=400, deadline=None, suppress_health_check=[HealthCheck.filter_too_much]
)

# Tolerances of the arrival-time checks: the band's bounds are computed in float64 and
# the test recomputes the arrival time by another route.
ARRIVAL_RTOL = 1e-9
ARRIVAL_ATOL_S = 1e-9
OUTSIDE_FACTOR = 1e-4  # "just outside" a bound: 0.01 % faster or slower


def _arrival_time_s(d: float, v0: float, u: float, opt: GlosaOptions) -> float:
    """Arrival time at the line for target speed u, computed independently of the
    library: constant u from now, or a speed change at the comfortable rate (distance
    covered = mean speed x duration) followed by a cruise at u."""
    if not opt.use_acceleration:
        return d / u
    rate = opt.accel_mps2 if u >= v0 else opt.decel_mps2
    change_s = abs(u - v0) / rate
    change_m = 0.5 * (v0 + u) * change_s
    if change_m >= d:  # the line comes during the speed change: solve d = v0 t +- rate t^2/2
        if u >= v0:
            return (-v0 + math.sqrt(v0 * v0 + 2.0 * rate * d)) / rate
        return (v0 - math.sqrt(max(v0 * v0 - 2.0 * rate * d, 0.0))) / rate
    return change_s + (d - change_m) / u


def _in_window(t: float, start: float, end: float) -> bool:
    tol_a = ARRIVAL_ATOL_S + ARRIVAL_RTOL * abs(start)
    tol_b = ARRIVAL_ATOL_S + ARRIVAL_RTOL * abs(end) if end != math.inf else 0.0
    return start - tol_a <= t <= end + tol_b


@dataclass(frozen=True, kw_only=True)
class Case:
    color: SignalColor
    d: float
    v: float
    limit: float
    t_min: float | None
    t_max: float | None
    t_likely: float | None
    confidence: float | None
    t_next: float | None
    yellow: float | None
    red: float | None
    green: float | None
    opt: GlosaOptions

    def advise(self) -> SpeedAdvice:
        return glosa_advice(
            self.color,
            self.d,
            self.v,
            speed_limit_mps=self.limit,
            min_end_s=self.t_min,
            max_end_s=self.t_max,
            likely_end_s=self.t_likely,
            likely_confidence=self.confidence,
            next_green_s=self.t_next,
            yellow_s=self.yellow,
            red_s=self.red,
            green_s=self.green,
            options=self.opt,
        )

    def green_windows(self, reason: AdviceReason) -> list[tuple[float, float]]:
        """The actual green windows for every switch time the band claims to cover: the
        band must arrive inside each of them."""
        g = math.inf if self.green is None else self.green
        if self.color is not G and reason is AdviceReason.BAND_FOR_NEXT_GREEN_TIME:
            assert self.t_next is not None
            return [(self.t_next, self.t_next + g)]
        if reason is AdviceReason.BAND_FOR_FOLLOWING_GREEN:
            assert self.color is G
            assert self.t_next is not None
            return [(self.t_next, self.t_next + g)]
        assert self.t_min is not None
        if reason is AdviceReason.BAND_FOR_ALL_SWITCH_TIMES:
            hi = math.inf if self.t_max is None else self.t_max
            ends = [self.t_min, (self.t_min + hi) / 2.0 if hi != math.inf else 1e6, hi]
            if self.color is not G:
                assert self.t_max is not None
                ends = [self.t_min, (self.t_min + self.t_max) / 2.0, self.t_max]
        elif reason is AdviceReason.BAND_FOR_LIKELY_TIME:
            assert self.t_likely is not None
            ends = [self.t_likely]
        else:
            assert reason is AdviceReason.BAND_FOR_MIN_END_TIME
            ends = [self.t_min]
        if self.color is G:
            return [(0.0, e) for e in ends]
        off = 0.0 if self.color is R else (self.red or 0.0)
        return [(e + off, e + off + g) for e in ends]


OPTIONS = st.one_of(
    st.sampled_from(
        [PAPER, DEFAULT, CONSTANT_ROBUST, GlosaOptions(timing=TimingPolicy.MIN_END_TIME)]
    ),
    st.builds(
        GlosaOptions,
        timing=st.sampled_from(list(TimingPolicy)),
        use_acceleration=st.booleans(),
        accel_mps2=st.floats(0.3, 4.0),
        decel_mps2=st.floats(0.3, 5.0),
        min_advisory_speed_mps=st.floats(0.5, 8.0),
        standstill_speed_mps=st.floats(0.0, 1.0),
        near_line_m=st.floats(0.0, 50.0),
    ),
)


@st.composite
def cases(draw: st.DrawFn, colors: tuple[SignalColor, ...] = (G, Y, R)) -> Case:
    color = draw(st.sampled_from(colors))
    t_min = draw(st.one_of(st.floats(0.0, 120.0), st.just(math.inf), st.floats(-5.0, 0.0)))
    spread = draw(st.one_of(st.none(), st.floats(0.0, 60.0)))
    t_max = None if spread is None else t_min + spread
    frac = draw(st.one_of(st.none(), st.floats(0.0, 1.0)))
    t_likely = None if frac is None else t_min + frac * (30.0 if spread is None else spread)
    if t_max is not None and t_likely is not None:
        t_likely = min(t_likely, t_max)
    return Case(
        color=color,
        d=draw(st.floats(0.5, 800.0)),
        v=draw(st.one_of(st.just(0.0), st.floats(0.0, 30.0))),
        limit=draw(st.floats(3.0, 35.0)),
        t_min=t_min,
        t_max=t_max,
        t_likely=t_likely,
        confidence=draw(st.one_of(st.none(), st.floats(0.0, 1.0))),
        t_next=draw(st.one_of(st.none(), st.floats(0.0, 150.0))),
        yellow=draw(st.one_of(st.none(), st.floats(0.0, 6.0))),
        red=draw(st.one_of(st.none(), st.floats(0.0, 90.0))),
        green=draw(st.one_of(st.none(), st.floats(1.0, 90.0))),
        opt=draw(OPTIONS),
    )


# --- the band properties ---------------------------------------------------------------


@BAND_SETTINGS
@given(case=cases(), frac=st.floats(0.0, 1.0))
def test_property_any_speed_in_the_band_arrives_in_green(case: Case, frac: float) -> None:
    """Driving any target speed inside the advised band from now (with the speed change
    at the comfortable rate when acceleration is on) reaches the stop line while the
    signal is green, for every switch time the reason code claims to cover."""
    advice = case.advise()
    assume(advice.min_speed_mps is not None and advice.max_speed_mps is not None)
    assert advice.min_speed_mps is not None
    assert advice.max_speed_mps is not None
    u = advice.min_speed_mps + frac * (advice.max_speed_mps - advice.min_speed_mps)
    u = min(max(u, advice.min_speed_mps), advice.max_speed_mps)
    t = _arrival_time_s(case.d, case.v, u, case.opt)
    for start, end in case.green_windows(advice.reason):
        assert _in_window(t, start, end), (u, t, start, end, advice)


@BAND_SETTINGS
@given(case=cases())
def test_property_just_outside_an_unclamped_bound_misses_green(case: Case) -> None:
    """A bound that is not the speed limit or the minimum advisory speed is tight: 0.01 %
    beyond it, the vehicle reaches the line before the window opens (above the maximum)
    or after it closes (below the minimum)."""
    advice = case.advise()
    assume(advice.min_speed_mps is not None and advice.max_speed_mps is not None)
    assert advice.window_start_s is not None
    assert advice.window_end_s is not None
    assert advice.min_speed_mps is not None
    assert advice.max_speed_mps is not None
    checked = False
    if advice.max_speed_mps < case.limit:
        u = advice.max_speed_mps * (1.0 + OUTSIDE_FACTOR)
        assert _arrival_time_s(case.d, case.v, u, case.opt) < advice.window_start_s
        checked = True
    if advice.min_speed_mps > case.opt.min_advisory_speed_mps:
        u = advice.min_speed_mps * (1.0 - OUTSIDE_FACTOR)
        assert _arrival_time_s(case.d, case.v, u, case.opt) > advice.window_end_s
        checked = True
    assume(checked)


@SETTINGS
@given(case=cases())
def test_property_band_lies_within_min_advisory_speed_and_limit(case: Case) -> None:
    """min advisory speed <= min_speed_mps <= max_speed_mps <= speed limit."""
    advice = case.advise()
    assume(advice.min_speed_mps is not None)
    assert advice.min_speed_mps is not None
    assert advice.max_speed_mps is not None
    assert case.opt.min_advisory_speed_mps <= advice.min_speed_mps
    assert advice.min_speed_mps <= advice.max_speed_mps <= case.limit


@SETTINGS
@given(case=cases(colors=(R,)))
def test_property_on_red_state_is_rlvw_exactly_when_rlvw_warning(case: Case) -> None:
    """On red, the state is RLVW if and only if rlvw_warning (equation 3, minEndTime as the
    remaining time) is true at the current speed."""
    advice = case.advise()
    warned = rlvw_warning(R, case.d, case.v, case.t_min, case.yellow or 0.0)
    assert (advice.state is ApproachState.RLVW) is warned
    assert advice.rlvw_warning is warned


@SETTINGS
@given(case=cases())
def test_property_state_and_fields_are_consistent(case: Case) -> None:
    """A band exactly in SPEED_ADVISORY (and possibly RLVW); RLVW only on red; confidence
    only for a likelyTime band; time to green on green only for a band that aims at the
    following green (and then it is that window's start). And SpeedAdvice's documented
    invariant (a result record, not validated at construction): band, window and advised
    speed all set or all None, ``0 < min <= advised <= max < inf``."""
    advice = case.advise()
    band = (advice.min_speed_mps, advice.max_speed_mps, advice.advised_speed_mps)
    window = (advice.window_start_s, advice.window_end_s)
    if advice.has_band:
        lo, hi, advised = band
        assert lo is not None
        assert hi is not None
        assert advised is not None
        assert 0.0 < lo <= advised <= hi < math.inf
        assert None not in window
    else:
        assert band == (None, None, None)
        assert window == (None, None)
    if advice.state is ApproachState.SPEED_ADVISORY:
        assert advice.has_band
    if advice.state in (ApproachState.WAITING_FOR_GREEN, ApproachState.NO_RECOMMENDATION):
        assert not advice.has_band
    if advice.state in (ApproachState.RLVW, ApproachState.WAITING_FOR_GREEN):
        assert case.color is R
    if advice.likely_confidence is not None:
        assert advice.reason is AdviceReason.BAND_FOR_LIKELY_TIME
    if case.color is G and advice.reason is AdviceReason.BAND_FOR_FOLLOWING_GREEN:
        assert advice.time_to_green_s == advice.window_start_s == case.t_next
    elif case.color is G:
        assert advice.time_to_green_s is None


@st.composite
def band_inputs(draw: st.DrawFn) -> tuple[float, float, float, float, float, GlosaOptions]:
    """A distance, speed, green window, limit and options whose window is set by two
    constant speeds, so that bands exist and are often not clamped."""
    d = draw(st.floats(5.0, 800.0))
    u1, u2 = sorted((draw(st.floats(0.5, 40.0)), draw(st.floats(0.5, 40.0))))
    t_a = 0.0 if draw(st.booleans()) and u2 > 30.0 else d / u2
    t_b = math.inf if u1 < 1.0 else d / u1
    return d, draw(st.floats(0.0, 30.0)), t_a, t_b, draw(st.floats(3.0, 35.0)), draw(OPTIONS)


@BAND_SETTINGS
@given(inputs=band_inputs(), frac=st.floats(0.0, 1.0))
def test_property_band_speeds_arrive_inside_the_window_and_just_outside_do_not(
    inputs: tuple[float, float, float, float, float, GlosaOptions], frac: float
) -> None:
    """glosa_band: every target speed in the band arrives inside [start, end]; 0.01 % above
    an unclamped maximum arrives before start, 0.01 % below an unclamped minimum after end;
    the band lies within [min advisory speed, limit]."""
    d, v0, t_a, t_b, limit, opt = inputs
    band = glosa_band(d, v0, t_a, t_b, speed_limit_mps=limit, options=opt)
    assume(band is not None)
    assert band is not None
    assert opt.min_advisory_speed_mps <= band.min_speed_mps <= band.max_speed_mps <= limit
    u = min(
        band.min_speed_mps + frac * (band.max_speed_mps - band.min_speed_mps), band.max_speed_mps
    )
    assert _in_window(_arrival_time_s(d, v0, u, opt), t_a, t_b)
    if band.max_speed_mps < limit:
        assert _arrival_time_s(d, v0, band.max_speed_mps * (1.0 + OUTSIDE_FACTOR), opt) < t_a
    if band.min_speed_mps > opt.min_advisory_speed_mps:
        assert _arrival_time_s(d, v0, band.min_speed_mps * (1.0 - OUTSIDE_FACTOR), opt) > t_b


# --- scalar equals array ---------------------------------------------------------------

times = st.one_of(st.floats(0.0, 200.0), st.just(math.inf), st.just(0.0))


@SETTINGS
@given(
    n=st.integers(1, 12),
    opt=OPTIONS,
    data=st.data(),
)
def test_property_band_array_twin_equals_scalar(
    n: int, opt: GlosaOptions, data: st.DataObject
) -> None:
    """glosa_band_array(...)[i] == glosa_band(...[i]) exactly, NaN where None."""
    ds = data.draw(st.lists(st.floats(0.5, 800.0), min_size=n, max_size=n))
    vs = data.draw(st.lists(st.floats(0.0, 30.0), min_size=n, max_size=n))
    tas = data.draw(st.lists(times, min_size=n, max_size=n))
    tbs = data.draw(st.lists(times, min_size=n, max_size=n))
    lims = data.draw(st.lists(st.floats(1.0, 35.0), min_size=n, max_size=n))
    arr = glosa_band_array(ds, vs, tas, tbs, speed_limit_mps=lims, options=opt)
    assert arr.min_speed_mps.shape == (n,)
    for i in range(n):
        band = glosa_band(ds[i], vs[i], tas[i], tbs[i], speed_limit_mps=lims[i], options=opt)
        if band is None:
            assert math.isnan(arr.min_speed_mps[i])
            assert math.isnan(arr.max_speed_mps[i])
        else:
            assert float(arr.min_speed_mps[i]) == band.min_speed_mps
            assert float(arr.max_speed_mps[i]) == band.max_speed_mps


def test_band_array_rejects_bad_entries_and_broadcasts() -> None:
    r = glosa_band_array([[100.0], [200.0]], 0.0, [0.0, 10.0], 20.0, speed_limit_mps=30.0)
    assert r.min_speed_mps.shape == (2, 2)
    with pytest.raises(InvalidInputError, match=r"distance_m\[1\]"):
        glosa_band_array([1.0, 0.0], 0.0, 0.0, 1.0, speed_limit_mps=10.0)
    with pytest.raises(InvalidInputError, match=r"window_start_s\[0\]"):
        glosa_band_array(1.0, 0.0, np.nan, 1.0, speed_limit_mps=10.0)
    # The array twin (glosa_core._glosa_array) is pure in both builds: its own check.
    with pytest.raises(InvalidInputError, match="options"):
        glosa_band_array(1.0, 0.0, 0.0, 1.0, speed_limit_mps=10.0, options=None)  # type: ignore[arg-type]


# --- exceptions ------------------------------------------------------------------------

anything = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-1000, 1000),
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(-10.0, 200.0),
    st.text(max_size=2),
)


@SETTINGS
@given(
    color=st.one_of(st.sampled_from(list(SignalColor)), anything),
    d=anything,
    v=anything,
    limit=anything,
    times=st.lists(anything, min_size=7, max_size=7),
    conf=anything,
)
def test_property_only_invalid_input_error_escapes(
    color: object, d: object, v: object, limit: object, times: list[object], conf: object
) -> None:
    """For arbitrary arguments glosa_advice returns a SpeedAdvice or raises
    InvalidInputError (or, compiled, mypyc's TypeError for another type), nothing else."""
    t_min, t_max, t_likely, t_next, t_y, t_r, t_g = times
    try:
        result = glosa_advice(
            color,  # type: ignore[arg-type]
            d,  # type: ignore[arg-type]
            v,  # type: ignore[arg-type]
            speed_limit_mps=limit,  # type: ignore[arg-type]
            min_end_s=t_min,  # type: ignore[arg-type]
            max_end_s=t_max,  # type: ignore[arg-type]
            likely_end_s=t_likely,  # type: ignore[arg-type]
            likely_confidence=conf,  # type: ignore[arg-type]
            next_green_s=t_next,  # type: ignore[arg-type]
            yellow_s=t_y,  # type: ignore[arg-type]
            red_s=t_r,  # type: ignore[arg-type]
            green_s=t_g,  # type: ignore[arg-type]
        )
    except ARGUMENT_ERRORS:
        return
    assert isinstance(result, SpeedAdvice)


@SETTINGS
@given(case=cases())
def test_property_valid_inputs_never_raise(case: Case) -> None:
    """Every consistent input gives an advice (expected outcomes are reasons, not errors)."""
    assert isinstance(case.advise(), SpeedAdvice)


@pytest.mark.parametrize(
    ("kwargs", "parameter"),
    [
        ({"min_end_s": 10.0, "max_end_s": 5.0}, "max_end_s"),
        ({"min_end_s": 10.0, "likely_end_s": 5.0}, "likely_end_s"),
        ({"min_end_s": 10.0, "max_end_s": 20.0, "likely_end_s": 25.0}, "likely_end_s"),
        ({"min_end_s": math.nan}, "min_end_s"),
        ({"min_end_s": 10.0, "likely_confidence": 1.5}, "likely_confidence"),
        ({"min_end_s": 10.0, "green_s": 0.0}, "green_s"),
        ({"min_end_s": 10.0, "red_s": -1.0}, "red_s"),
        ({"min_end_s": 10.0, "speed_limit_mps": 0.0}, "speed_limit_mps"),
    ],
)
def test_invalid_arguments_name_the_parameter(kwargs: dict[str, object], parameter: str) -> None:
    args: dict[str, object] = {"speed_limit_mps": 14.0} | kwargs
    with pytest.raises(InvalidInputError) as info:
        glosa_advice(R, 100.0, 10.0, **args)  # type: ignore[arg-type]
    assert info.value.parameter == parameter


def test_options_are_validated() -> None:
    with pytest.raises(InvalidInputError, match="accel_mps2"):
        GlosaOptions(accel_mps2=0.0)
    with pytest.raises(InvalidInputError, match="min_advisory_speed_mps"):
        GlosaOptions(min_advisory_speed_mps=0.0)
    with raises_wrong_type("timing"):
        GlosaOptions(timing="robust")  # type: ignore[arg-type]
    with pytest.raises(InvalidInputError, match="min_speed_mps"):
        SpeedBand(min_speed_mps=5.0, max_speed_mps=4.0)


# --- the decision table, one test per row ------------------------------------------------


def _advice(color: SignalColor, d: float, v: float, **kw: object) -> SpeedAdvice:
    args: dict[str, object] = {"speed_limit_mps": 14.0, "options": PAPER} | kw
    return glosa_advice(color, d, v, **args)  # type: ignore[arg-type]


@pytest.mark.parametrize(
    "color",
    [SignalColor.DARK, SignalColor.FLASHING_RED, SignalColor.FLASHING_YELLOW, SignalColor.UNKNOWN],
)
def test_row_g1_signal_not_timed(color: SignalColor) -> None:
    a = _advice(color, 100.0, 10.0, min_end_s=10.0)
    assert (a.state, a.reason) == (ApproachState.NO_RECOMMENDATION, AdviceReason.SIGNAL_NOT_TIMED)
    assert not a.has_band
    assert a.time_to_green_s is None


@pytest.mark.parametrize("color", [G, Y, R])
def test_row_g2_past_stop_line(color: SignalColor) -> None:
    a = _advice(color, -2.0, 10.0, min_end_s=10.0)
    assert (a.state, a.reason) == (ApproachState.NO_RECOMMENDATION, AdviceReason.PAST_STOP_LINE)


def test_row_g3_red_arrival_warning_with_band() -> None:
    # 100 m at 12 m/s: 8.3 s, red for 15 s: warned. Green 15..45 s: 2.2..6.7 m/s, clamped.
    a = _advice(R, 100.0, 12.0, min_end_s=15.0, green_s=30.0)
    assert a.state is ApproachState.RLVW
    assert a.rlvw_warning
    assert a.reason is AdviceReason.BAND_FOR_MIN_END_TIME
    assert a.min_speed_mps == 5.0
    assert a.max_speed_mps == pytest.approx(100.0 / 15.0)
    assert a.time_to_green_s == 15.0


def test_row_g4_red_arrival_warning_without_band() -> None:
    # 40 m to go, red for 60 s: no speed >= 5 m/s arrives after 60 s.
    a = _advice(R, 40.0, 10.0, min_end_s=60.0)
    assert (a.state, a.reason) == (ApproachState.RLVW, AdviceReason.NO_FEASIBLE_BAND)
    assert not a.has_band
    assert a.time_to_green_s == 60.0


def test_row_g4_red_arrival_warning_with_stale_next_green() -> None:
    # warned by minEndTime (100 m < 5 m/s x 30 s), but the given next green is stale
    a = _advice(R, 100.0, 5.0, min_end_s=30.0, next_green_s=-1.0)
    assert (a.state, a.reason) == (ApproachState.RLVW, AdviceReason.TIMING_STALE)
    assert not a.has_band


def test_row_g5_waiting_at_red() -> None:
    a = _advice(R, 4.0, 0.0, min_end_s=6.0)
    assert (a.state, a.reason) == (ApproachState.WAITING_FOR_GREEN, AdviceReason.WAITING_AT_RED)
    assert a.time_to_green_s == 6.0
    assert not a.has_band
    unknown = _advice(R, 4.0, 0.0, min_end_s=None)
    assert unknown.state is ApproachState.WAITING_FOR_GREEN
    assert unknown.time_to_green_s is None


def test_row_g5_creeping_into_the_line_on_red_is_rlvw_first() -> None:
    # 0.3 m/s is "at rest" but reaches the line 2 m ahead in 6.7 s, before the red ends.
    a = _advice(R, 2.0, 0.3, min_end_s=10.0)
    assert a.state is ApproachState.RLVW


def test_row_g6_stationary_near_line_on_green() -> None:
    a = _advice(G, 5.0, 0.0, min_end_s=20.0)
    assert a.state is ApproachState.NO_RECOMMENDATION
    assert a.reason is AdviceReason.STATIONARY_NEAR_LINE_ON_GREEN


@pytest.mark.parametrize("color", [G, Y, R])
def test_row_g7_timing_unknown(color: SignalColor) -> None:
    a = _advice(color, 100.0, 5.0, min_end_s=None, max_end_s=30.0, likely_end_s=20.0)
    assert (a.state, a.reason) == (ApproachState.NO_RECOMMENDATION, AdviceReason.TIMING_UNKNOWN)


def test_row_g7_yellow_without_red_duration_or_next_green_is_unknown() -> None:
    a = _advice(Y, 100.0, 10.0, min_end_s=2.0)
    assert a.reason is AdviceReason.TIMING_UNKNOWN
    assert a.time_to_green_s is None


@pytest.mark.parametrize("color", [G, Y, R])
def test_row_g8_timing_stale(color: SignalColor) -> None:
    a = _advice(color, 100.0, 5.0, min_end_s=-0.5, red_s=20.0)
    assert (a.state, a.reason) == (ApproachState.NO_RECOMMENDATION, AdviceReason.TIMING_STALE)
    b = _advice(R, 100.0, 1.0, min_end_s=30.0, next_green_s=-1.0)
    assert (b.state, b.reason) == (ApproachState.NO_RECOMMENDATION, AdviceReason.TIMING_STALE)


def test_row_g9_green_band_for_min_end_time_paper() -> None:
    a = _advice(G, 120.0, 4.0, min_end_s=12.0)
    assert (a.state, a.reason) == (ApproachState.SPEED_ADVISORY, AdviceReason.BAND_FOR_MIN_END_TIME)
    assert (a.min_speed_mps, a.max_speed_mps) == (10.0, 14.0)
    assert (a.window_start_s, a.window_end_s) == (0.0, 12.0)


def test_row_g10_red_band_for_min_end_time_paper() -> None:
    # 300 m, red 20 s, green 30 s: constant 6..15 m/s, clamped to the 14 m/s limit.
    a = _advice(R, 300.0, 8.0, min_end_s=20.0, green_s=30.0)
    assert (a.state, a.reason) == (ApproachState.SPEED_ADVISORY, AdviceReason.BAND_FOR_MIN_END_TIME)
    assert a.min_speed_mps == pytest.approx(6.0)
    assert a.max_speed_mps == 14.0
    assert a.time_to_green_s == 20.0


def test_row_g10_yellow_band_from_red_duration() -> None:
    # yellow ends in 2 s, then 18 s of red: green from 20 s, open-ended.
    a = _advice(Y, 200.0, 13.0, min_end_s=2.0, red_s=18.0)
    assert a.state is ApproachState.SPEED_ADVISORY
    assert (a.window_start_s, a.window_end_s) == (20.0, math.inf)
    assert (a.min_speed_mps, a.max_speed_mps) == (5.0, 10.0)


def test_row_g11_band_for_all_switch_times() -> None:
    # red ends between 10 s and 25 s; green lasts 30 s: every switch time is covered by
    # arrival in [25, 40] s.
    a = glosa_advice(
        R, 300.0, 10.0, speed_limit_mps=20.0, min_end_s=10.0, max_end_s=25.0,
        likely_end_s=15.0, likely_confidence=0.68, green_s=30.0, options=CONSTANT_ROBUST,
    )  # fmt: skip
    assert (a.state, a.reason) == (
        ApproachState.SPEED_ADVISORY,
        AdviceReason.BAND_FOR_ALL_SWITCH_TIMES,
    )
    assert (a.window_start_s, a.window_end_s) == (25.0, 40.0)
    assert a.min_speed_mps == pytest.approx(7.5)
    assert a.max_speed_mps == pytest.approx(12.0)
    assert a.likely_confidence is None
    assert a.time_to_green_s == 25.0


def test_row_g11_green_all_switch_times_uses_min_end() -> None:
    a = glosa_advice(
        G, 100.0, 10.0, speed_limit_mps=20.0, min_end_s=10.0, max_end_s=40.0,
        options=CONSTANT_ROBUST,
    )  # fmt: skip
    assert a.reason is AdviceReason.BAND_FOR_ALL_SWITCH_TIMES
    assert (a.min_speed_mps, a.max_speed_mps) == (10.0, 20.0)


def test_row_g12_band_for_likely_time_reports_confidence() -> None:
    # The red may end between 10 s and 60 s, green lasts 20 s: no window is green for
    # every switch time (60 > 10 + 20), so the band is for likelyTime = 15 s.
    a = glosa_advice(
        R, 300.0, 10.0, speed_limit_mps=25.0, min_end_s=10.0, max_end_s=60.0,
        likely_end_s=15.0, likely_confidence=0.68, green_s=20.0, options=CONSTANT_ROBUST,
    )  # fmt: skip
    assert (a.state, a.reason) == (ApproachState.SPEED_ADVISORY, AdviceReason.BAND_FOR_LIKELY_TIME)
    assert a.likely_confidence == 0.68
    assert (a.window_start_s, a.window_end_s) == (15.0, 35.0)
    assert a.max_speed_mps == pytest.approx(20.0)


def test_row_g12_robust_without_max_end_on_red_falls_back_to_likely() -> None:
    a = glosa_advice(
        R, 300.0, 10.0, speed_limit_mps=25.0, min_end_s=10.0, likely_end_s=15.0,
        options=CONSTANT_ROBUST,
    )  # fmt: skip
    assert a.reason is AdviceReason.BAND_FOR_LIKELY_TIME
    assert a.likely_confidence is None  # not given


def test_row_g13_band_for_next_green_time() -> None:
    a = _advice(R, 300.0, 10.0, min_end_s=5.0, next_green_s=20.0, green_s=10.0)
    assert (a.state, a.reason) == (
        ApproachState.SPEED_ADVISORY,
        AdviceReason.BAND_FOR_NEXT_GREEN_TIME,
    )
    assert (a.window_start_s, a.window_end_s) == (20.0, 30.0)
    assert a.min_speed_mps == pytest.approx(10.0)
    assert a.max_speed_mps == 14.0


@pytest.mark.parametrize(
    ("color", "v", "kw"),
    [
        (G, 1.0, {"min_end_s": 5.0}),  # 500 m in 5 s needs 100 m/s
        (R, 1.0, {"min_end_s": 10.0, "green_s": 5.0}),  # 300 m in 10..15 s needs 20 m/s
        (G, 1.0, {"min_end_s": 0.0}),  # green ends now
        (R, 0.0, {"min_end_s": math.inf}),  # a red that does not end (at rest: no RLVW)
    ],
)
def test_row_g14_no_feasible_band(color: SignalColor, v: float, kw: dict[str, object]) -> None:
    d = 500.0 if color is G else 300.0
    a = _advice(color, d, v, **kw)
    assert (a.state, a.reason) == (ApproachState.NO_RECOMMENDATION, AdviceReason.NO_FEASIBLE_BAND)


def test_row_g15_band_for_the_following_green_when_this_green_cannot_be_made() -> None:
    # 300 m in 5 s of green is impossible; the following green runs 40..60 s from now:
    # at constant speed (paper options) 300/60 = 5 .. 300/40 = 7.5 m/s.
    a = _advice(G, 300.0, 10.0, min_end_s=5.0, next_green_s=40.0, green_s=20.0, options=PAPER)
    assert (a.state, a.reason) == (
        ApproachState.SPEED_ADVISORY,
        AdviceReason.BAND_FOR_FOLLOWING_GREEN,
    )
    assert (a.window_start_s, a.window_end_s, a.time_to_green_s) == (40.0, 60.0, 40.0)
    assert a.min_speed_mps == pytest.approx(5.0)
    assert a.max_speed_mps == pytest.approx(7.5)
    # this green can be made: the following one is not advised
    b = _advice(G, 30.0, 10.0, min_end_s=5.0, next_green_s=40.0, green_s=20.0, options=PAPER)
    assert b.reason is AdviceReason.BAND_FOR_MIN_END_TIME
    # a "following" green that starts before this one ends is not used
    c = _advice(G, 300.0, 10.0, min_end_s=5.0, next_green_s=3.0, options=PAPER)
    assert c.reason is AdviceReason.NO_FEASIBLE_BAND


# --- beyond the paper: acceleration ---------------------------------------------------------


def test_acceleration_band_is_narrower_than_constant_for_a_standing_start() -> None:
    # At rest 100 m before a green that lasts 16 s: constant speed says >= 6.25 m/s, but a
    # vehicle accelerating at 1 m/s^2 needs a higher target: u/2 + 100/u = 16.
    const = glosa_band(100.0, 0.0, 0.0, 16.0, speed_limit_mps=20.0, options=CONSTANT_ROBUST)
    accel = glosa_band(100.0, 0.0, 0.0, 16.0, speed_limit_mps=20.0, options=DEFAULT)
    assert const is not None
    assert accel is not None
    assert const.min_speed_mps == pytest.approx(100.0 / 16.0)
    assert accel.min_speed_mps == pytest.approx(16.0 - math.sqrt(256.0 - 200.0))


def test_acceleration_makes_a_constant_speed_band_infeasible() -> None:
    # At rest 60 m before a green ending in 9 s: 6.7 m/s constant would do, but from rest
    # at 1 m/s^2 the line is 10.95 s away even at full acceleration.
    assert glosa_band(60.0, 0.0, 0.0, 9.0, speed_limit_mps=20.0, options=CONSTANT_ROBUST)
    assert glosa_band(60.0, 0.0, 0.0, 9.0, speed_limit_mps=20.0, options=DEFAULT) is None


def test_paper_options_are_the_paper() -> None:
    assert PAPER.timing is TimingPolicy.MIN_END_TIME
    assert PAPER.use_acceleration is False
    a = glosa_advice(
        R, 300.0, 10.0, speed_limit_mps=25.0, min_end_s=10.0, max_end_s=60.0,
        likely_end_s=15.0, green_s=20.0, options=PAPER,
    )  # fmt: skip
    assert a.reason is AdviceReason.BAND_FOR_MIN_END_TIME
    assert (a.window_start_s, a.window_end_s) == (10.0, 30.0)
