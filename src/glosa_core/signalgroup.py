"""The signal group of a lane: which of its connections' signal groups the vehicle's
movement follows (``docs/algorithms.md``). Re-exported by :mod:`glosa_core.lanematch`."""

from __future__ import annotations

import enum
from dataclasses import dataclass
from typing import final

from glosa_core.errors import InvalidInputError
from glosa_core.mapdata import AllowedManeuvers, Lane

__all__ = ["SignalGroupSelection", "SignalGroupStatus", "signal_group_for"]


@enum.unique
class SignalGroupStatus(enum.Enum):
    """How :func:`signal_group_for` chose (or could not choose) a signal group."""

    UNIQUE = "unique"  # one signal group among the connections considered
    STRAIGHT_PREFERRED = "straight-preferred"  # several; the straight connections agree
    AMBIGUOUS = "ambiguous"  # several, no rule picks one
    MANEUVER_NOT_FOUND = "maneuver-not-found"  # no connection allows the maneuver asked
    NO_SIGNAL_GROUP = "no-signal-group"  # connections without a signal group
    NO_CONNECTION = "no-connection"  # the lane has no connections


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class SignalGroupSelection:
    """Result of :func:`signal_group_for`.

    ``signal_group`` is set for ``UNIQUE`` and ``STRAIGHT_PREFERRED``; ``signal_groups``
    lists every distinct group of the connections considered (all of the lane's for
    ``MANEUVER_NOT_FOUND``), in message order.
    """

    lane_id: int
    status: SignalGroupStatus
    signal_group: int | None = None
    signal_groups: tuple[int, ...] = ()

    def __post_init__(self) -> None:
        chosen = self.status in (SignalGroupStatus.UNIQUE, SignalGroupStatus.STRAIGHT_PREFERRED)
        if chosen != (self.signal_group is not None):
            raise InvalidInputError("signal_group", "set exactly when chosen", self.signal_group)


def _groups(lane: Lane, maneuver: AllowedManeuvers | None) -> tuple[int, ...]:
    seen: list[int] = []
    for c in lane.connections:
        if c.signal_group is None or c.signal_group in seen:
            continue
        if maneuver is None or (c.maneuver is not None and c.maneuver & maneuver):
            seen.append(c.signal_group)
    return tuple(seen)


def signal_group_for(lane: Lane, maneuver: AllowedManeuvers | None = None) -> SignalGroupSelection:
    """The signal group that controls a lane, from its connections.

    Parameters
    ----------
    lane : Lane
        The matched lane.
    maneuver : AllowedManeuvers or None
        The intended maneuver (any of its bits): only connections whose maneuver shares a
        bit count. ``None``: all connections; if they carry several groups, the group of
        the straight connections is preferred when they have exactly one.

    Returns
    -------
    SignalGroupSelection

    Examples
    --------
    >>> from glosa_core.mapdata import Connection, LaneDirection, Node
    >>> lane = Lane(lane_id=3, direction=LaneDirection.INGRESS_PATH,
    ...     nodes=(Node.xy(0, 0), Node.xy(100, 0)),
    ...     connections=(Connection(connecting_lane_id=10, signal_group=2,
    ...                             maneuver=AllowedManeuvers.STRAIGHT),
    ...                  Connection(connecting_lane_id=11, signal_group=5,
    ...                             maneuver=AllowedManeuvers.LEFT)))
    >>> r = signal_group_for(lane)
    >>> r.status, r.signal_group, r.signal_groups
    (<SignalGroupStatus.STRAIGHT_PREFERRED: 'straight-preferred'>, 2, (2, 5))
    >>> signal_group_for(lane, AllowedManeuvers.LEFT).signal_group
    5
    """
    lane_id = lane.lane_id
    if not lane.connections:
        return SignalGroupSelection(lane_id=lane_id, status=SignalGroupStatus.NO_CONNECTION)
    every = _groups(lane, None)
    if not every:
        return SignalGroupSelection(lane_id=lane_id, status=SignalGroupStatus.NO_SIGNAL_GROUP)
    groups = every if maneuver is None else _groups(lane, maneuver)
    if not groups:
        return SignalGroupSelection(
            lane_id=lane_id, status=SignalGroupStatus.MANEUVER_NOT_FOUND, signal_groups=every
        )
    if len(groups) == 1:
        return SignalGroupSelection(
            lane_id=lane_id,
            status=SignalGroupStatus.UNIQUE,
            signal_group=groups[0],
            signal_groups=groups,
        )
    if maneuver is None:
        straight = _groups(lane, AllowedManeuvers.STRAIGHT)
        if len(straight) == 1:
            return SignalGroupSelection(
                lane_id=lane_id,
                status=SignalGroupStatus.STRAIGHT_PREFERRED,
                signal_group=straight[0],
                signal_groups=groups,
            )
    return SignalGroupSelection(
        lane_id=lane_id, status=SignalGroupStatus.AMBIGUOUS, signal_groups=groups
    )
