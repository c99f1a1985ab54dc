"""The perfect-information fuel bound for one free-flowing car: the least fuel, in SUMO's
own fuel model, over a stretch of road that crosses the stop line in green, by dynamic
programming over time, position and speed (``docs/sumo.md``, "Perfect-information
bound").

The car is SUMO's: time runs in SUMO's steps (``step_s``, 0.5 s); a step ends at speed
``v_new = v_old + a * step`` with ``a`` within the vehicle's bounds (2.6 m/s² up, 4.5 m/s²
down) and ``0 <= v_new <= limit``; the position moves by ``v_new * step`` (SUMO's default
Euler update); the step costs ``rate(v_new, a) * step``, SUMO's fuel rate
(:mod:`glosa_core.sumo.fuel`), as SUMO's own tally does. Speeds are on the grid ``k * dv``
(``dv = limit / steps``), so positions stay exactly on the lattice ``dv * step``: the state
after ``n`` steps is (lattice position, speed index), stepped in time, with no
interpolation. The start state (time, position, speed) is anything (a SUMO car's state
as it enters the range); its first step goes to a grid speed.

The signal: a step may carry the car's front over the stop line (from at or before the
line to beyond it) only if the approach shows green during the step; SUMO shows during
the step from ``t`` to ``t + step`` the state it switched to at ``t`` (:class:`FixedSignal`).
Waiting is standing at speed 0 (SUMO's idling rate).

The end: the first step whose end lies at or beyond ``end_m``, arriving there at the limit
(every profile is back at the limit a little after the line, and none gets credit for
kinetic energy it has not regained). Fuel is counted for every step that starts before
``end_m``, the same steps a SUMO run's per-step tally counts over the same stretch.

Discretisation error. Time and kinematics are SUMO's exactly; the approximation is the
speed grid: a profile of the DP is a feasible SUMO trajectory, so the DP's optimum is at
least the best continuous-speed profile and at most any grid profile; the acceleration
resolution is ``dv / step`` (0.56 m/s² at ``steps = 50``). How far the bound moves with
the grid is measured, not assumed: the sweep reports the bound at two grids
(``docs/sumo.md``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Final, final

import numpy as np
import numpy.typing as npt

from glosa_core._check import check_finite, check_nonnegative, check_positive
from glosa_core.errors import InvalidInputError
from glosa_core.sumo.fuel import FloatArray, FuelTable

__all__ = ["BoundProblem", "BoundResult", "FixedSignal", "fuel_bound", "profile_fuel_mg"]

_EPS: Final = 1e-9
_MG_PER_G: Final = 1000.0


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class FixedSignal:
    """A fixed-time plan as the approach sees it: green for ``green_s`` from ``offset_s``,
    every ``cycle_s`` (SUMO time, s). ``green_s = cycle_s`` is always green.

    >>> s = FixedSignal(green_s=30.0, cycle_s=70.0)
    >>> s.green_during(np.array([0.0, 29.5, 30.0, 69.5, 70.0])).tolist()
    [True, True, False, False, True]
    """

    green_s: float
    cycle_s: float
    offset_s: float = 0.0

    def __post_init__(self) -> None:
        check_positive("cycle_s", self.cycle_s)
        check_nonnegative("green_s", self.green_s)
        check_finite("offset_s", self.offset_s)
        if self.green_s > self.cycle_s:
            raise InvalidInputError("green_s", f"<= cycle_s ({self.cycle_s})", self.green_s)

    def green_during(self, start_s: npt.NDArray[np.float64]) -> npt.NDArray[np.bool_]:
        """Whether the step starting at each time shows green."""
        if self.green_s >= self.cycle_s:
            return np.ones(np.shape(start_s), dtype=np.bool_)
        phase = np.mod(np.asarray(start_s, dtype=np.float64) - self.offset_s, self.cycle_s)
        return np.asarray(phase < self.green_s - _EPS, dtype=np.bool_)


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class BoundProblem:
    """One car's stretch: its state at the start (SUMO time ``t0_s``, speed ``v0_mps``),
    the stop line ``line_m`` and the end ``end_m`` ahead of it, the signal, and a horizon
    (``max_time_s`` after ``t0_s``) beyond which no profile is sought."""

    t0_s: float
    v0_mps: float
    line_m: float
    end_m: float
    signal: FixedSignal
    max_time_s: float = 300.0

    def __post_init__(self) -> None:
        check_finite("t0_s", self.t0_s)
        check_nonnegative("v0_mps", self.v0_mps)
        check_nonnegative("line_m", self.line_m)
        check_positive("end_m", self.end_m)
        check_positive("max_time_s", self.max_time_s)
        if self.end_m <= self.line_m:
            raise InvalidInputError("end_m", f"> line_m ({self.line_m})", self.end_m)
        if not isinstance(self.signal, FixedSignal):
            raise InvalidInputError("signal", "a FixedSignal", self.signal)


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class BoundResult:
    """The least fuel and, when traced, the profile that attains it.

    ``speeds_mps`` holds the speed after each step (``v0`` not included); ``crossing_s``
    is the SUMO time at the end of the step that crosses the line."""

    fuel_g: float
    steps: int
    travel_time_s: float
    speeds_mps: tuple[float, ...] | None = None
    crossing_s: float | None = None


def profile_fuel_mg(table: FuelTable, v0_mps: float, speeds_mps: npt.ArrayLike) -> float:
    """Fuel (mg) of a speed profile, one value per step after ``v0_mps``, in the table's
    fuel model: ``sum(rate(v_i, (v_i - v_{i-1}) / step) * step)`` (the DP's cost, computed
    from the rates directly rather than from the grid table).

    >>> from glosa_core.sumo.fuel import SpeedGrid
    >>> t = FuelTable.build(SpeedGrid(limit_mps=10.0, steps=10),
    ...     lambda v, a: np.full(v.shape, 2.0))
    >>> profile_fuel_mg(t, 10.0, [10.0, 9.0, 9.0])
    3.0
    """
    v = np.asarray(speeds_mps, dtype=np.float64)
    before = np.concatenate(([float(v0_mps)], v[:-1]))
    a = (v - before) / table.grid.step_s
    return float(np.sum(table.rates(v, a)) * table.grid.step_s)


def fuel_bound(problem: BoundProblem, table: FuelTable, *, trace: bool = False) -> BoundResult:
    """The least fuel over the problem's stretch (see the module's description).

    A branch and bound over the DP: a state whose fuel so far plus the least fuel to the
    end on a road without a signal (:func:`_cost_to_go`, a lower bound) reaches the best
    complete profile found is dropped; the search ends when none is left.

    Parameters
    ----------
    problem : BoundProblem
    table : FuelTable
        The fuel model on the grid (:func:`glosa_core.sumo.fuel.fuel_table` for SUMO's).
    trace : bool
        Also return the optimal profile (keeps each step's choices: more memory).

    Returns
    -------
    BoundResult

    Raises
    ------
    InvalidInputError
        When no profile reaches the end within ``max_time_s``.
    """
    g = table.grid
    n_top = g.steps
    dt = g.step_s
    x_end = max(1, math.ceil(problem.end_m / g.dx_m - _EPS))  # terminal columns: x >= x_end
    x_line = math.floor(problem.line_m / g.dx_m + _EPS)  # columns x <= x_line: not yet over
    width = n_top + 1
    inf = np.inf
    # Layout [speed index, lattice position]: the moves below are contiguous slices.
    togo = _cost_to_go(table, x_end)[:, ::-1][:, :x_end].copy()  # [k, x]: from x to the end
    v = np.full((width, x_end), inf)
    first = table.first_step_mg(problem.v0_mps)
    best = inf
    best_step = -1
    best_col = -1
    choices: list[tuple[int, npt.NDArray[np.int16]]] = []
    max_steps = math.ceil(problem.max_time_s / dt)
    starts = problem.t0_s + dt * np.arange(max_steps)
    green = problem.signal.green_during(starts)
    for n in range(max_steps):
        if n == 0:
            c0, c1 = 0, 1
            m = first.reshape(width, 1).copy()
            arg = np.zeros((width, 1), dtype=np.int16)
        else:
            cols = np.flatnonzero(np.isfinite(v).any(axis=0))
            if cols.size == 0:
                break
            c0, c1 = int(cols[0]), int(cols[-1]) + 1
            m, arg = _relax(v[:, c0:c1], table, trace)
        if trace:
            choices.append((c0, arg))
        nxt = np.full((width, x_end + width), inf)
        for k in range(width):
            nxt[k, c0 + k : c1 + k] = m[k]
            if not green[n] and k > 0:
                nxt[k, x_line + 1 : x_line + k + 1] = inf  # would cross the line on red
        done = nxt[n_top, x_end:]
        i = int(np.argmin(done))
        if done[i] < best:
            best, best_step, best_col = float(done[i]), n + 1, x_end + i
        v = nxt[:, :x_end]
        v[v + togo >= best] = inf  # cannot beat the best complete profile
    if not math.isfinite(best):
        raise InvalidInputError(
            "problem", f"a stretch that can be driven within {problem.max_time_s} s", problem
        )
    result = BoundResult(fuel_g=best / _MG_PER_G, steps=best_step, travel_time_s=best_step * dt)
    if not trace:
        return result
    speeds_idx = _backtrack(choices, best_step, best_col, n_top)
    speeds = tuple(float(k) * g.dv_mps for k in speeds_idx)
    pos = np.cumsum(np.asarray(speeds_idx, dtype=np.int64))
    over = int(np.flatnonzero(pos > x_line)[0])
    return BoundResult(
        fuel_g=result.fuel_g,
        steps=best_step,
        travel_time_s=result.travel_time_s,
        speeds_mps=speeds,
        crossing_s=problem.t0_s + (over + 1) * dt,
    )


def _relax(
    v: FloatArray, table: FuelTable, trace: bool
) -> tuple[FloatArray, npt.NDArray[np.int16]]:
    # m[k', x] = min over j of v[k' - j, x] + step_mg[k', j]: the cheapest way to end the
    # next step at speed k' from position x (before the move); arg = the j that attains it.
    g = table.grid
    n_top = g.steps
    m = np.full(v.shape, np.inf)
    arg = np.zeros(v.shape if trace else (0, 0), dtype=np.int16)
    for col, j in enumerate(range(g.j_min, g.j_max + 1)):
        lo, hi = max(0, j), min(n_top, n_top + j)
        cand = v[lo - j : hi - j + 1] + table.step_mg[lo : hi + 1, col, np.newaxis]
        if trace:
            better = cand < m[lo : hi + 1]
            m[lo : hi + 1][better] = cand[better]
            arg[lo : hi + 1][better] = j
        else:
            np.minimum(m[lo : hi + 1], cand, out=m[lo : hi + 1])
    return m, arg


_TOGO: dict[tuple[object, bytes], FloatArray] = {}


def _cost_to_go(table: FuelTable, distance: int) -> FloatArray:
    # h[k, d]: the least fuel (mg) from speed k, d lattice units before the end, to the end
    # at the limit, with no signal and no clock: a lower bound of the DP's cost to go.
    # d = 0 is unused (inf). Backward over d: a move from (k, d) ends at speed k' and
    # distance d - k'; k' >= d finishes (only at the limit).
    key = (table.grid, table.step_mg.tobytes())  # the table's content, not its identity
    have = _TOGO.get(key)
    if have is not None and have.shape[1] > distance:
        return have[:, : distance + 1]
    g = table.grid
    n_top = g.steps
    width = n_top + 1
    h = np.full((width, distance + 1), np.inf)
    ks = np.arange(width)
    js = np.arange(g.j_min, g.j_max + 1)
    ends = ks[:, np.newaxis] + js[np.newaxis, :]  # [k, j]: the speed a move ends at
    valid = (ends >= 0) & (ends <= n_top)
    ends = np.clip(ends, 0, n_top)
    cost = np.where(valid, table.step_mg[ends, np.arange(js.size)[np.newaxis, :]], np.inf)
    for d in range(1, distance + 1):
        nxt = np.full(width, np.inf)  # cost to go after the move, by the speed k' it ends at
        ahead = ks[1 : min(d, width)]
        nxt[ahead] = h[ahead, d - ahead]
        if n_top >= d:
            nxt[n_top] = 0.0
        row = (cost + nxt[ends]).min(axis=1)  # standing still (k' = 0) not yet: nxt[0] inf
        nxt[0] = row[0]
        h[:, d] = np.minimum(row, (cost + nxt[ends]).min(axis=1))
    _TOGO.clear()
    _TOGO[key] = h
    return h


def _backtrack(
    choices: list[tuple[int, npt.NDArray[np.int16]]], steps: int, col: int, n_top: int
) -> list[int]:
    # Speed indices after each step, from the terminal state back to the first step.
    out = [n_top]
    x, k = col, n_top
    for n in range(steps - 1, 0, -1):
        c0, arg = choices[n]
        prev_x = x - k
        j = int(arg[k, prev_x - c0])
        x, k = prev_x, k - j
        out.append(k)
    out.reverse()
    return out
