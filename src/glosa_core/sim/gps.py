"""GPS fixes along one MAP lane, through the local frame (simulation).

A :class:`LanePath` walks a placed ingress lane's nodes from node 0 (the stop line)
outwards, so a signed distance to the stop line becomes a point in the intersection's
local ENU frame (past the line the path continues straight in the direction of travel);
:meth:`LanePath.fix` turns it into a :class:`~glosa_core.app.Fix` with
:meth:`~glosa_core.frame.LocalFrame.from_enu`, with the lane's direction of travel as the
heading and optional seeded Gaussian noise.
"""

from __future__ import annotations

import math
import random
from dataclasses import dataclass
from typing import final

from glosa_core._check import check_finite, check_nonnegative
from glosa_core.app import Fix
from glosa_core.errors import InvalidInputError
from glosa_core.geometry import CompiledIntersection

__all__ = ["GpsNoise", "LanePath"]


def _wrap_360(deg: float) -> float:
    """Degrees into ``[0, 360)`` (``-1e-17 % 360.0`` is 360.0 in floating point).

    >>> _wrap_360(-1e-17), _wrap_360(450.0)
    (0.0, 90.0)
    """
    w = deg % 360.0
    return 0.0 if w >= 360.0 else w


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class GpsNoise:
    """One-sigma noise of a simulated GNSS receiver, and the seed of its generator.

    ``position_m`` applies to east and north independently; ``speed_mps`` to the speed
    (clipped at 0); ``heading_deg`` to the heading. All zero (the default) is a perfect
    receiver.
    """

    position_m: float = 0.0
    speed_mps: float = 0.0
    heading_deg: float = 0.0
    seed: int = 0

    def __post_init__(self) -> None:
        check_nonnegative("position_m", self.position_m)
        check_nonnegative("speed_mps", self.speed_mps)
        check_nonnegative("heading_deg", self.heading_deg)

    @property
    def is_perfect(self) -> bool:
        """True when every sigma is zero."""
        return self.position_m == 0.0 and self.speed_mps == 0.0 and self.heading_deg == 0.0


@final
class LanePath:
    """The centre line of one placed lane, parametrised by signed distance to node 0.

    Examples
    --------
    >>> from glosa_core.sim.example import example_intersection
    >>> path = LanePath(example_intersection(), lane_id=1)
    >>> e, n, heading = path.point(20.0)  # 20 m before the stop line, eastbound
    >>> round(e, 2), round(n, 2), round(heading, 1)
    (-32.0, -1.83, 90.0)
    """

    __slots__ = ("_cum_m", "_frame", "_xs", "_ys", "lane_id")

    def __init__(self, compiled: CompiledIntersection, *, lane_id: int) -> None:
        index = compiled.lane_index(lane_id)
        if index is None:
            raise InvalidInputError("lane_id", "a placed lane of the intersection", lane_id)
        xy = compiled.placements[index].xy_m
        if xy is None or len(xy) < 2:
            raise InvalidInputError("lane_id", "a lane with at least two nodes", lane_id)
        self.lane_id = lane_id
        self._frame = compiled.frame
        self._xs = [float(x) for x in xy[:, 0]]
        self._ys = [float(y) for y in xy[:, 1]]
        cum = [0.0]
        for i in range(1, len(self._xs)):
            step = math.hypot(self._xs[i] - self._xs[i - 1], self._ys[i] - self._ys[i - 1])
            cum.append(cum[-1] + step)
        self._cum_m = cum

    @property
    def length_m(self) -> float:
        """Length of the lane's node list, m."""
        return self._cum_m[-1]

    def point(self, distance_to_stop_m: float) -> tuple[float, float, float]:
        """(east m, north m, heading deg) of the point ``distance_to_stop_m`` before node 0
        along the lane (negative: past the line, straight on). The heading is the
        direction of travel, towards node 0, clockwise from north in ``[0, 360)``."""
        d = check_finite("distance_to_stop_m", distance_to_stop_m)
        i = 1
        while i < len(self._cum_m) - 1 and self._cum_m[i] < d:
            i += 1
        seg = self._cum_m[i] - self._cum_m[i - 1]
        # unit vector of travel: from node i towards node i - 1
        ux = (self._xs[i - 1] - self._xs[i]) / seg
        uy = (self._ys[i - 1] - self._ys[i]) / seg
        back = d - self._cum_m[i - 1]  # distance behind node i - 1, against travel
        east = self._xs[i - 1] - ux * back
        north = self._ys[i - 1] - uy * back
        return east, north, _wrap_360(math.degrees(math.atan2(ux, uy)))

    def fix(
        self,
        *,
        time_unix_s: float,
        distance_to_stop_m: float,
        speed_mps: float,
        noise: GpsNoise | None = None,
        rng: random.Random | None = None,
    ) -> Fix:
        """The GPS fix of a vehicle on this lane (``rng`` draws the noise, if any)."""
        east, north, heading = self.point(distance_to_stop_m)
        speed = speed_mps
        if noise is not None and not noise.is_perfect:
            if rng is None:
                raise InvalidInputError("rng", "a random.Random when noise is set", rng)
            east += rng.gauss(0.0, noise.position_m)
            north += rng.gauss(0.0, noise.position_m)
            speed = max(0.0, speed + rng.gauss(0.0, noise.speed_mps))
            heading = heading + rng.gauss(0.0, noise.heading_deg)
        geo = self._frame.from_enu(east, north)
        return Fix(
            time_unix_s=time_unix_s,
            lat_deg=geo.lat_deg,
            lon_deg=geo.lon_deg,
            speed_mps=speed,
            heading_deg=_wrap_360(heading),
        )
