"""SUMO's own fuel model, evaluated by SUMO: fuel rate as a function of speed and
acceleration, for the perfect-information bound (:mod:`glosa_core.sumo.bound`).

SUMO computes a vehicle's fuel in every step from its emission class, its speed at the
end of the step and the step's acceleration (``(v_new - v_old) / step``), on a flat road.
:func:`sumo_fuel_rates` asks SUMO itself for those rates: it writes the (speed,
acceleration) pairs as a driving cycle for SUMO's ``emissionsDrivingCycle`` (acceleration
read from the file, not computed), which evaluates the same emission model the simulation
uses (HBEFA 4.2 ``PC_petrol_Euro-4`` for the scenario's cars). SUMO prints six significant
digits, so a rate is exact to about 5e-6 of itself.

What the model looks like (SUMO 1.28/1.29, HBEFA 4.2 petrol Euro 4, mg/s): 493.1 idling;
at a constant 13.89 m/s (50 km/h) 667.5; at a speed ``v > 0`` linear in the acceleration
``a`` (``c(v) + k(v) * a``, about 644 + 972 a at 13 m/s) down to a coasting threshold
(-0.10 m/s² at 2 m/s, -0.18 at 6, -0.27 at 13) and 0 below it: the engine's fuel cut-off
while the car slows by more than it would coasting. At that threshold the rate drops from
about 380 mg/s to 0 (13 m/s), so the model is not convex in ``a``: alternating short hard
accelerations with glides just beyond the threshold ("pulse and glide") uses much less
fuel in it than holding a speed. :func:`no_cutoff_rates` is the same model without that
drop (``max(0, c(v) + k(v) * a)``, convex in ``a``), for the comparison in
``docs/sumo.md``.

:class:`FuelTable` tabulates the rates once on the bound's grid (speeds ``k * dv``,
accelerations ``j * dv / step``) and keeps the tables per grid for the run
(:func:`fuel_table`).
"""

from __future__ import annotations

import subprocess
import tempfile
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Final, final

import numpy as np
import numpy.typing as npt

from glosa_core._check import check_int, check_positive, check_range
from glosa_core.errors import InvalidInputError
from glosa_core.sumo.scenario import EMISSION_CLASS
from glosa_core.sumo.scenario_files import sumo_binary

__all__ = [
    "FUEL_MODELS",
    "FuelRates",
    "FuelTable",
    "SpeedGrid",
    "drive_fuel_g",
    "fuel_table",
    "model_rates",
    "no_cutoff_rates",
    "sumo_fuel_rates",
]

FloatArray = npt.NDArray[np.float64]
FuelRates = Callable[[FloatArray, FloatArray], FloatArray]
"""Fuel rate, mg/s, of (speed m/s, acceleration m/s²) arrays of one shape."""

_FUEL_COLUMN: Final = 9  # emissionsDrivingCycle: time;v;a;slope;CO;CO2;HC;PMx;NOx;fuel;...
_SCENARIO_ACCEL_MPS2: Final = 2.6  # the scenario's vType (glosa_core.sumo.scenario)
_SCENARIO_DECEL_MPS2: Final = 4.5


def sumo_fuel_rates(
    speeds_mps: npt.ArrayLike,
    accels_mps2: npt.ArrayLike,
    *,
    emission_class: str = EMISSION_CLASS,
) -> FloatArray:
    """SUMO's fuel rate (mg/s) at each (speed, acceleration) pair, flat road.

    Runs SUMO's ``emissionsDrivingCycle`` (found like ``netconvert``,
    :func:`~glosa_core.sumo.scenario_files.sumo_binary`) on the pairs as a driving cycle whose
    acceleration column is given, not computed.

    Parameters
    ----------
    speeds_mps, accels_mps2 : array_like
        Of one shape; speeds >= 0.
    emission_class : str
        SUMO emission class (default the scenario's ``HBEFA4/PC_petrol_Euro-4``).

    Returns
    -------
    numpy.ndarray
        Rates in mg/s, the shape of the input.

    Raises
    ------
    FileNotFoundError
        Without SUMO's binaries (the ``sumo`` extra).
    """
    v = np.asarray(speeds_mps, dtype=np.float64)
    a = np.asarray(accels_mps2, dtype=np.float64)
    if v.shape != a.shape:
        raise InvalidInputError("accels_mps2", f"the shape of speeds_mps {v.shape}", a.shape)
    if v.size == 0:
        return np.zeros(v.shape)
    if not (np.all(np.isfinite(v)) and np.all(np.isfinite(a)) and np.all(v >= 0.0)):
        raise InvalidInputError("speeds_mps/accels_mps2", "finite, speeds >= 0", (v, a))
    flat_v, flat_a = v.ravel(), a.ravel()
    with tempfile.TemporaryDirectory(prefix="glosa-fuel-") as tmp:
        cycle = Path(tmp) / "cycle.csv"
        out = Path(tmp) / "out.csv"
        cycle.write_text(
            "".join(
                f"{i};{float(x)!r};{float(y)!r}\n"
                for i, (x, y) in enumerate(zip(flat_v, flat_a, strict=True))
            ),
            encoding="utf-8",
        )
        subprocess.run(
            [
                sumo_binary("emissionsDrivingCycle"),
                "--timeline-file", str(cycle),
                "--timeline-file.separator", ";",
                "--emission-class", emission_class,
                "--output", str(out),
                "--precision", "10",
            ],
            check=True,
            capture_output=True,
            text=True,
        )  # fmt: skip
        rows = [line.split(";") for line in out.read_text(encoding="utf-8").splitlines() if line]
    if len(rows) != flat_v.size:
        raise RuntimeError(f"emissionsDrivingCycle gave {len(rows)} rows for {flat_v.size}")
    rates = np.array([float(r[_FUEL_COLUMN]) for r in rows], dtype=np.float64)
    return rates.reshape(v.shape)


def no_cutoff_rates(
    speeds_mps: npt.ArrayLike,
    accels_mps2: npt.ArrayLike,
    *,
    emission_class: str = EMISSION_CLASS,
) -> FloatArray:
    """SUMO's fuel rate (mg/s) without the drop at the coasting threshold:
    ``max(0, c(v) + k(v) * a)`` with ``c(v)`` SUMO's rate at ``(v, 0)`` and ``k(v)`` the
    slope of SUMO's rate from ``(v, 0)`` to ``(v, 0.5)`` (SUMO's model is linear in ``a``
    there). Equal to SUMO's rate for every ``a`` at or above the threshold; convex in
    ``a``. One call of :func:`sumo_fuel_rates`."""
    v = np.asarray(speeds_mps, dtype=np.float64)
    a = np.asarray(accels_mps2, dtype=np.float64)
    if v.shape != a.shape:
        raise InvalidInputError("accels_mps2", f"the shape of speeds_mps {v.shape}", a.shape)
    probe = 0.5
    both = sumo_fuel_rates(
        np.concatenate((v.ravel(), v.ravel())),
        np.concatenate((np.zeros(v.size), np.full(v.size, probe))),
        emission_class=emission_class,
    )
    c, above = both[: v.size], both[v.size :]
    k = (above - c) / probe
    return np.maximum(0.0, c + k * a.ravel()).reshape(v.shape)


FUEL_MODELS: Final[dict[str, Callable[..., FloatArray]]] = {
    "sumo": sumo_fuel_rates,
    "no-cutoff": no_cutoff_rates,
}
"""The fuel models by name: SUMO's own, and SUMO's without the coasting-threshold drop."""


def drive_fuel_g(
    drives: Sequence[tuple[Sequence[float], Sequence[float]]],
    *,
    step_s: float,
    model: str = "no-cutoff",
    emission_class: str = EMISSION_CLASS,
) -> list[float]:
    """The fuel of each drive in a model of :data:`FUEL_MODELS`, g: ``sum(rate(v, a)) *
    step_s`` over its steps (as SUMO tallies it), all drives in one call of the model.

    Parameters
    ----------
    drives : sequence of (speeds, accelerations)
        Per vehicle, its speed (m/s, ``>= 0``) and acceleration (m/s²) at every step, of
        one length (SUMO's ``vehicle.getSpeed`` and ``getAcceleration``).
    step_s : float
        The simulation step, s.
    model, emission_class : str
        As :func:`model_rates`.

    Raises
    ------
    FileNotFoundError
        Without SUMO's binaries (the ``sumo`` extra).
    """
    check_positive("step_s", step_s)
    rates = model_rates(model, emission_class=emission_class)
    for i, (v, a) in enumerate(drives):
        if len(v) != len(a):
            raise InvalidInputError(
                f"drives[{i}]", "speeds and accelerations of one length", (len(v), len(a))
            )
    v_all = np.array([x for v, _a in drives for x in v], dtype=np.float64)
    a_all = np.array([x for _v, a in drives for x in a], dtype=np.float64)
    mg = rates(v_all, a_all)  # no drive steps: no call of SUMO (sumo_fuel_rates)
    out: list[float] = []
    start = 0
    for v, _a in drives:
        end = start + len(v)
        out.append(float(np.sum(mg[start:end])) * step_s / 1000.0)
        start = end
    return out


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class SpeedGrid:
    """The bound's discretisation: speeds ``k * dv`` for ``k = 0..steps`` with ``dv =
    limit / steps``, time steps of ``step_s`` (SUMO's step), accelerations ``j * dv /
    step_s`` within ``[-decel, accel]``; positions are then multiples of ``dv * step_s``.

    >>> g = SpeedGrid(limit_mps=13.889, steps=50)
    >>> (g.j_min, g.j_max, round(g.dx_m, 4))
    (-8, 4, 0.1389)
    """

    limit_mps: float
    steps: int = 50
    step_s: float = 0.5
    accel_mps2: float = _SCENARIO_ACCEL_MPS2
    decel_mps2: float = _SCENARIO_DECEL_MPS2

    def __post_init__(self) -> None:
        check_range("limit_mps", self.limit_mps, 1.0, 40.0)
        check_int("steps", self.steps, 2, 1000)
        check_range("step_s", self.step_s, 0.05, 2.0)
        check_positive("accel_mps2", self.accel_mps2)
        check_positive("decel_mps2", self.decel_mps2)
        if self.j_max < 1 or self.j_min > -1:
            raise InvalidInputError(
                "steps", "fine enough for one speed step per time step", self.steps
            )

    @property
    def dv_mps(self) -> float:
        """Speed step, m/s."""
        return self.limit_mps / self.steps

    @property
    def da_mps2(self) -> float:
        """Acceleration step, m/s² (one speed step per time step)."""
        return self.dv_mps / self.step_s

    @property
    def dx_m(self) -> float:
        """Position lattice, m: ``x += v_new * step`` (SUMO's Euler update) stays on it."""
        return self.dv_mps * self.step_s

    @property
    def j_max(self) -> int:
        """Largest speed change per step, in speed steps (within ``accel_mps2``)."""
        return min(self.steps, int(np.floor(self.accel_mps2 / self.da_mps2 + 1e-9)))

    @property
    def j_min(self) -> int:
        """Most negative speed change per step, in speed steps (within ``decel_mps2``)."""
        return -min(self.steps, int(np.floor(self.decel_mps2 / self.da_mps2 + 1e-9)))

    def speeds_mps(self) -> FloatArray:
        """The grid's speeds, m/s, ``k = 0..steps``."""
        return np.arange(self.steps + 1, dtype=np.float64) * self.dv_mps


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class FuelTable:
    """Fuel per step (mg) on a grid: ``step_mg[k, j - j_min]`` is the fuel of one step that
    ends at speed ``k * dv`` after a speed change of ``j`` steps (acceleration ``j * dv /
    step_s``); ``inf`` where the step would start below 0 or above the limit."""

    grid: SpeedGrid
    step_mg: FloatArray
    rates: FuelRates

    @classmethod
    def build(cls, grid: SpeedGrid, rates: FuelRates) -> FuelTable:
        """Tabulate ``rates`` (mg/s) on the grid (one call of ``rates``)."""
        k = np.arange(grid.steps + 1)
        j = np.arange(grid.j_min, grid.j_max + 1)
        kk, jj = np.meshgrid(k, j, indexing="ij")
        start = kk - jj
        ok = (start >= 0) & (start <= grid.steps)
        v = kk[ok] * grid.dv_mps
        a = jj[ok] * grid.da_mps2
        step = np.full(kk.shape, np.inf)
        step[ok] = np.asarray(rates(v.astype(np.float64), a.astype(np.float64))) * grid.step_s
        if not np.all(np.isfinite(step[ok])) or np.any(step[ok] < 0.0):
            raise InvalidInputError("rates", "finite rates >= 0", step[ok])
        return cls(grid=grid, step_mg=step, rates=rates)

    def first_step_mg(self, v0_mps: float) -> FloatArray:
        """Fuel (mg) of the first step from an off-grid speed ``v0_mps`` to each grid speed
        (``inf`` outside the acceleration bounds): one call of ``rates``."""
        g = self.grid
        v = g.speeds_mps()
        a = (v - v0_mps) / g.step_s
        ok = (a <= g.accel_mps2 + 1e-9) & (a >= -g.decel_mps2 - 1e-9)
        out = np.full(v.shape, np.inf)
        if np.any(ok):
            out[ok] = np.asarray(self.rates(v[ok], a[ok])) * g.step_s
        return out


_TABLES: dict[tuple[SpeedGrid, str, str], FuelTable] = {}


def model_rates(model: str, *, emission_class: str = EMISSION_CLASS) -> FuelRates:
    """The rates function of a fuel model named in :data:`FUEL_MODELS`."""
    try:
        fn = FUEL_MODELS[model]
    except KeyError:
        raise InvalidInputError("model", " or ".join(FUEL_MODELS), model) from None

    def rates(v: FloatArray, a: FloatArray) -> FloatArray:
        return fn(v, a, emission_class=emission_class)

    return rates


def fuel_table(
    grid: SpeedGrid, *, model: str = "sumo", emission_class: str = EMISSION_CLASS
) -> FuelTable:
    """A fuel model (default SUMO's, :func:`sumo_fuel_rates`) on the grid, computed once
    per grid, model and emission class in a process."""
    key = (grid, model, emission_class)
    table = _TABLES.get(key)
    if table is None:
        rates = model_rates(model, emission_class=emission_class)

        table = FuelTable.build(grid, rates)
        _TABLES[key] = table
    return table
