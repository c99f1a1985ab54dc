"""The lane matchers' shared values (private: import them from :mod:`glosa_core.lanematch`,
which re-exports the public one): the match status, the array aliases and the position
checks of the scalar and array matchers, and the paper's straight distance to the stop
line."""

from __future__ import annotations

import enum
import math
from typing import Final

import numpy as np
import numpy.typing as npt

from glosa_core.errors import InvalidInputError
from glosa_core.geometry import CompiledIntersection

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]


@enum.unique
class MatchStatus(enum.Enum):
    """Outcome of a match; the value is the code used in the array twins."""

    MATCHED = 0
    AMBIGUOUS = 1  # best lane reported, the runner-up within the ambiguity margin
    HEADING_MISMATCH = 2  # some lane passed the width gate, none the heading gate
    OUTSIDE_LANE_WIDTH = 3  # some lane within the search radius, none within its width
    NO_LANE_NEARBY = 4  # no lane of the filter within the search radius (or none at all)


_STATUS_BY_CODE: Final = tuple(MatchStatus)


def _check_position(east_m: float, north_m: float) -> None:
    if not (math.isfinite(east_m) and math.isfinite(north_m)):
        raise InvalidInputError("east_m/north_m", "finite numbers", (east_m, north_m))


def _positions(east_m: npt.ArrayLike, north_m: npt.ArrayLike) -> tuple[FloatArray, FloatArray]:
    e = np.asarray(east_m, dtype=np.float64)
    n = np.asarray(north_m, dtype=np.float64)
    if e.ndim != 1 or e.shape != n.shape:
        raise InvalidInputError("east_m/north_m", "1-D arrays of one shape", (e.shape, n.shape))
    if not (np.all(np.isfinite(e)) and np.all(np.isfinite(n))):
        raise InvalidInputError("east_m/north_m", "finite values", "non-finite")
    return e, n


def _straight_to_stop(compiled: CompiledIntersection, lane_i: int, e: float, n: float) -> float:
    """The paper's distance: the straight line to node 0 of lane ``lane_i``."""
    ex = e - compiled.lane_node0_x_m[lane_i]
    ey = n - compiled.lane_node0_y_m[lane_i]
    return math.sqrt(ex * ex + ey * ey)
