"""What the display shows across fixes: the held warning and the smoothed band.

The shown warning (equations (1)-(3) of the fix, or held on from the previous fix:
``_shown_warning``, ``_warns_within``), the advised band (each bound widens at a bounded
rate, narrows at once: ``_smooth_band``; a coasted fix's band only narrows: ``_narrowed``)
and the approach state shown with it (``_shown_state``). ``docs/application.md``:
"Hysteresis" (Warning, Band, Coasting).
"""

from __future__ import annotations

from glosa_core._app_model import AppConfig, Fix, _Work
from glosa_core.glosa import ApproachState, GlosaOptions, SpeedAdvice
from glosa_core.signal import SignalColor
from glosa_core.timing import _Timing


def _shown_state(advice: SpeedAdvice | None, band: tuple[float, float] | None) -> ApproachState:
    """The approach state shown: the advice's, except that a Speed Advisory whose band a
    coasted fix dropped (:func:`_narrowed`) shows No Recommendation."""
    if advice is None:
        return ApproachState.NO_RECOMMENDATION
    if band is None and advice.state is ApproachState.SPEED_ADVISORY:
        return ApproachState.NO_RECOMMENDATION
    return advice.state


def _shown_warning(
    exact: bool,
    color: SignalColor,
    d: float,
    v: float,
    t_rem: float | None,
    t_y: float,
    now: float,
    cause: tuple[object, ...],
    w: _Work,
    opt: GlosaOptions,
) -> bool:
    """The warning the display shows: ``exact`` (equations (1)-(3) of this fix), or held
    on from the previous fix (docs/application.md, "Hysteresis"); updates the episode in
    ``w``. The hold only ever adds a warning: it never turns one off."""
    shown = exact
    on_since = w.warning_on_unix_s
    held = (
        on_since is not None
        and w.warning_cause == cause
        and w.warning_shown_unix_s is not None
        and w.warning_shown_unix_s == w.last_fix_unix_s  # the previous fix showed it
    )
    if not shown and held and on_since is not None and v > 0.0:
        # Never held for a vehicle at rest (speed 0: the equations never warn one).
        shown = now - on_since < opt.warning_min_on_s or _warns_within(
            color, d, v, t_rem, t_y, opt.warning_release_margin_m
        )
    if shown:
        w.warning_on_unix_s = on_since if held else now
        w.warning_shown_unix_s = now
        w.warning_cause = cause
    else:
        w.warning_on_unix_s = None
        w.warning_shown_unix_s = None
        w.warning_cause = None
    return shown


def _warns_within(
    c: SignalColor, d: float, v: float, t_rem: float | None, t_y: float, margin_m: float
) -> bool:
    """Whether equations (1)-(3) warn at some distance within ``margin_m`` of ``d`` on the
    side that warns (the release margin of the held warning). The cases the paper leaves
    open as in :func:`~glosa_core.rlvw.rlvw_warning` (at rest, timing unknown, stale or not
    timed: none), except at or past the line: a held warning on red stays on there while
    moving (a fix at the line may be noise, and a vehicle really there is running the red)."""
    if not c.is_timed or t_rem is None or t_rem < 0.0 or v == 0.0:
        return False
    if c is SignalColor.GREEN:
        return d + margin_m > v * (t_rem + t_y)  # (1) at d + margin
    if c is SignalColor.YELLOW:
        return d + margin_m > v * t_rem  # (2) at d + margin
    return d - margin_m < v * t_rem  # (3) at d - margin (red)


def _narrowed(
    band: tuple[float, float], previous: tuple[float, float] | None, w: _Work
) -> tuple[float, float] | None:
    """A coasted fix's band: inside the last band shown as well as this fix's (it never
    widens on a position it could not confirm); none where none was shown or the two do
    not meet."""
    if previous is not None:
        lo, hi = max(band[0], previous[0]), min(band[1], previous[1])
        if lo <= hi:
            w.band = (lo, hi)
            return (lo, hi)
    w.band = None
    w.band_cause = None
    return None


def _smooth_band(
    advice: SpeedAdvice,
    timing: _Timing,
    w: _Work,
    fix: Fix,
    config: AppConfig,
) -> tuple[float, float] | None:
    if advice.min_speed_mps is None or advice.max_speed_mps is None:
        w.band = None
        w.band_cause = None
        return None
    lo, hi = advice.min_speed_mps, advice.max_speed_mps
    cause = (
        w.intersection,
        w.lane_id,
        timing.signal_group,
        timing.state,
        advice.state,
        advice.reason,
        # minEnd and maxEnd to 0.1 s, as integer tenths (round-half-even; no decimal
        # rounding of a float).
        None if timing.min_end_unix_s is None else round(timing.min_end_unix_s * 10.0),
        None if timing.max_end_unix_s is None else round(timing.max_end_unix_s * 10.0),
    )
    if w.band is not None and w.band_cause == cause and w.last_fix_unix_s is not None:
        step = config.band_widen_rate_mps_per_s * max(0.0, fix.time_unix_s - w.last_fix_unix_s)
        prev_lo, prev_hi = w.band
        # Inside this fix's band always; outwards from the previous band by `step` at most.
        new_lo = max(lo, prev_lo - step)
        new_hi = min(hi, prev_hi + step)
        if new_lo <= new_hi:
            lo, hi = new_lo, new_hi
    w.band = (lo, hi)
    w.band_cause = cause
    return (lo, hi)
