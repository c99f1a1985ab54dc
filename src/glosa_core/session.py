"""A stateful on-board-unit session: a thin shell around :func:`glosa_core.app.evaluate`.

:class:`ObuSession` takes messages as they arrive and fixes as they come, and returns an
:class:`~glosa_core.app.Evaluation` per fix. It holds what an integrator would otherwise
hold by hand around the pure function: the prepared MAPs, the SPaTs, the
:class:`~glosa_core.app.AppState` and the :class:`~glosa_core.app.AppConfig`. It has no
clock and does no I/O: time comes in with the receive times and the fix; it is outside the
pure core only because it keeps state between calls.

What it keeps (see ``docs/integration.md``):

* **MAP**: one :class:`~glosa_core.app.PreparedMap` per intersection (region, id), the
  newest received. An intersection is compiled once per (intersection, revision): a MAP
  re-sent with the same revision and the same content (an RSU repeats its MAP about once a
  second) only refreshes the receive time and reuses the compiled intersection; a new
  revision (or, against J2735, new content under the old revision) is compiled and
  replaces the old one at once.
* **SPaT**: per intersection (region, id, after any alias), the IntersectionState of the
  last SPaT received, kept as a single-intersection :class:`~glosa_core.app.ReceivedSpat`
  (with the message's minute of the year and name). "Last received" and not "newest
  message time": a SPaT stamped by a wrong clock far in the future cannot lock out the
  ones after it; a late, older message gives ``spat-out-of-order`` on the fixes until the
  next one arrives.
* **Pruning**: at each fix, an entry received more than its age limit
  (``AppConfig.max_map_age_s``, ``AppConfig.max_spat_age_s``) plus ``retention_s`` before
  the fix is dropped. For ``retention_s`` past its age limit an entry is still passed to
  ``evaluate``, so its reason stays ``map-stale`` / ``spat-stale`` (with the age) before
  the intersection is forgotten. At most ``max_intersections`` MAP and as many SPaT entries
  are held; beyond that the entry received first is dropped. Memory is therefore bounded
  by the intersections heard within the age limit plus the retention, whatever the length
  of the stream.

Equivalence: for messages and fixes given in arrival order (receive times and fix times
not decreasing), each Evaluation equals ``evaluate(fix, maps, spats, state, config)``
called by hand with every MAP received so far prepared by
:func:`~glosa_core.app.prepare_map`, the last SPaT received per intersection and the
previous state, leaving out only the entries pruned as above (and the ones dropped beyond
``max_intersections``). ``tests/test_session.py`` checks it as a property.

Thread safety: every method, and every property that reads what they change, takes one
internal lock, so a session may be shared by a receiving thread (messages) and a
positioning thread (fixes); each call sees and leaves a consistent session, and a fix is
evaluated against the messages received before the call took the lock. One session follows
one vehicle (one ``AppState``): use one session per vehicle.

Examples
--------
>>> from importlib.resources import files
>>> from glosa_core.app import Fix, Reason
>>> from glosa_core.readers import read_message
>>> session = ObuSession()
>>> map_bytes = files("glosa_core.data").joinpath("example_map.jer.json").read_bytes()
>>> held = session.receive(read_message(map_bytes), receive_unix_s=1733852070.0)
>>> [p.geometry.id.id for p in held]
[1001]
>>> ev = session.evaluate(Fix(time_unix_s=1733852070.1, lat_deg=0.0, lon_deg=0.0,
...                           speed_mps=10.0))
>>> ev.reason is Reason.NO_LANE
True
"""

from __future__ import annotations

import dataclasses
import threading
from collections.abc import Callable, Mapping
from typing import Final, TypeVar, final, overload

from glosa_core._check import check_finite, check_int, check_range
from glosa_core.app import AppConfig, AppState, Evaluation, Fix, PreparedMap, ReceivedSpat, evaluate
from glosa_core.errors import InvalidInputError
from glosa_core.geometry import compile_intersection
from glosa_core.mapdata import IntersectionGeometry, IntersectionReferenceId, MapData
from glosa_core.readers import DecodedMessage
from glosa_core.spat import IntersectionState, Spat

__all__ = ["DEFAULT_MAX_INTERSECTIONS", "DEFAULT_RETENTION_S", "ObuSession"]

DEFAULT_RETENTION_S: Final = 60.0
"""How long past its age limit an entry is kept (its reason stays ``*-stale``), s."""

DEFAULT_MAX_INTERSECTIONS: Final = 256
"""Most MAP intersections held, and most SPaT intersections held."""

_Key = tuple[int | None, int]
_T = TypeVar("_T", PreparedMap, ReceivedSpat)


def _key(ident: IntersectionReferenceId) -> _Key:
    return (ident.region, ident.id)


@final
class ObuSession:
    """Messages in as they arrive, fixes in, :class:`~glosa_core.app.Evaluation` out.

    See the module docstring for what is kept, pruned and locked.

    Parameters
    ----------
    config : AppConfig or None
        Parameters of :func:`~glosa_core.app.evaluate`; default ``AppConfig()``.
    state : AppState or None
        The state to start from; default ``AppState()``.
    retention_s : float
        How long past its age limit a MAP or SPaT is still held, s, in [0, 86400]
        (default :data:`DEFAULT_RETENTION_S`, 60 s).
    max_intersections : int
        Most intersections held, each for MAPs and for SPaTs, in 1..65536 (default
        :data:`DEFAULT_MAX_INTERSECTIONS`, 256).
    intersection_aliases : Mapping[int, int] or None
        SPaT intersection id -> MAP intersection id (each 0..65535), for captures whose
        SPaT and MAP name the intersection differently; applied to every SPaT received
        (the region is kept).

    Raises
    ------
    InvalidInputError
        An argument outside its domain.
    """

    __slots__ = (
        "_aliases",
        "_config",
        "_lock",
        "_maps",
        "_max_intersections",
        "_retention_s",
        "_spats",
        "_state",
    )

    def __init__(
        self,
        config: AppConfig | None = None,
        *,
        state: AppState | None = None,
        retention_s: float = DEFAULT_RETENTION_S,
        max_intersections: int = DEFAULT_MAX_INTERSECTIONS,
        intersection_aliases: Mapping[int, int] | None = None,
    ) -> None:
        config = AppConfig() if config is None else config
        if not isinstance(config, AppConfig):
            raise InvalidInputError("config", "an AppConfig or None", config)
        state = AppState() if state is None else state
        if not isinstance(state, AppState):
            raise InvalidInputError("state", "an AppState or None", state)
        aliases: dict[int, int] = {}
        if intersection_aliases is not None:
            if not isinstance(intersection_aliases, Mapping):
                raise InvalidInputError(
                    "intersection_aliases", "a mapping of int to int or None", intersection_aliases
                )
            for spat_id, map_id in intersection_aliases.items():
                check_int("intersection_aliases key", spat_id, 0, 65535)
                check_int("intersection_aliases value", map_id, 0, 65535)
                aliases[spat_id] = map_id
        self._config: AppConfig = config
        self._state: AppState = state
        self._retention_s: float = check_range("retention_s", retention_s, 0.0, 86400.0)
        self._max_intersections: int = check_int("max_intersections", max_intersections, 1, 65536)
        self._aliases: dict[int, int] = aliases
        self._maps: dict[_Key, PreparedMap] = {}
        self._spats: dict[_Key, ReceivedSpat] = {}
        self._lock = threading.Lock()

    # ------------------------------------------------------------------ read-only views

    @property
    def config(self) -> AppConfig:
        """The :class:`~glosa_core.app.AppConfig` every fix is evaluated with."""
        return self._config

    @property
    def state(self) -> AppState:
        """The :class:`~glosa_core.app.AppState` after the last fix."""
        with self._lock:
            return self._state

    @property
    def maps(self) -> tuple[PreparedMap, ...]:
        """The MAP intersections held, one per intersection, in order of first arrival."""
        with self._lock:
            return tuple(self._maps.values())

    @property
    def spats(self) -> tuple[ReceivedSpat, ...]:
        """The SPaTs held: one single-intersection message per intersection."""
        with self._lock:
            return tuple(self._spats.values())

    # ------------------------------------------------------------------------ messages

    def receive_map(self, message: MapData, *, receive_unix_s: float) -> tuple[PreparedMap, ...]:
        """Take a MAP received at ``receive_unix_s`` (UNIX s, the OBU's clock).

        Parameters
        ----------
        message : MapData
            The MAP; each of its intersections is held separately.
        receive_unix_s : float
            When the OBU received it, UNIX seconds (finite).

        Returns
        -------
        tuple of PreparedMap
            The entry held for each of the message's intersections after the call (the
            held one where the message is not newer than it).

        Raises
        ------
        InvalidInputError
            ``message`` is not a MapData or the time is not finite.
        """
        if not isinstance(message, MapData):
            raise InvalidInputError("message", "a MapData", message)
        receive = check_finite("receive_unix_s", receive_unix_s)
        with self._lock:
            return self._receive_map(message, receive)

    def receive_spat(self, message: Spat, *, receive_unix_s: float) -> tuple[ReceivedSpat, ...]:
        """Take a SPaT received at ``receive_unix_s`` (UNIX s, the OBU's clock).

        Parameters
        ----------
        message : Spat
            The SPaT; each of its IntersectionStates is held separately (after the
            session's intersection aliases).
        receive_unix_s : float
            When the OBU received it, UNIX seconds (finite).

        Returns
        -------
        tuple of ReceivedSpat
            The entry held for each of the message's intersections after the call.

        Raises
        ------
        InvalidInputError
            ``message`` is not a Spat or the time is not finite.
        """
        if not isinstance(message, Spat):
            raise InvalidInputError("message", "a Spat", message)
        receive = check_finite("receive_unix_s", receive_unix_s)
        with self._lock:
            return self._receive_spat(message, receive)

    @overload
    def receive(
        self, message: MapData, *, receive_unix_s: float | None = None
    ) -> tuple[PreparedMap, ...]: ...

    @overload
    def receive(
        self, message: Spat, *, receive_unix_s: float | None = None
    ) -> tuple[ReceivedSpat, ...]: ...

    @overload
    def receive(
        self, message: DecodedMessage, *, receive_unix_s: float | None = None
    ) -> tuple[PreparedMap, ...] | tuple[ReceivedSpat, ...]: ...

    def receive(
        self,
        message: DecodedMessage | MapData | Spat,
        *,
        receive_unix_s: float | None = None,
    ) -> tuple[PreparedMap, ...] | tuple[ReceivedSpat, ...]:
        """Take a MAP or a SPaT, typed or as :func:`~glosa_core.readers.read_message` returns it.

        Parameters
        ----------
        message : DecodedMessage, MapData or Spat
            The message. A DecodedMessage must have been read under the session's
            ``AppConfig.edition`` (its TimeMarks were bounded by it).
        receive_unix_s : float or None
            When the OBU received it, UNIX seconds. ``None`` takes the DecodedMessage's
            ``received_at_unix_s`` (the ODE envelope's ``odeReceivedAt``); required for a
            typed message or a form without the envelope.

        Returns
        -------
        tuple of PreparedMap or tuple of ReceivedSpat
            As :meth:`receive_map` or :meth:`receive_spat`.

        Raises
        ------
        InvalidInputError
            No receive time, an edition other than the session's, a message that is not
            a MAP or a SPaT, or a time that is not finite.
        """
        if isinstance(message, DecodedMessage):
            if message.edition is not self._config.edition:
                raise InvalidInputError(
                    "message.edition", f"the session's {self._config.edition}", message.edition
                )
            if receive_unix_s is None:
                receive_unix_s = message.received_at_unix_s
            body: object = message.message
        else:
            body = message
        if receive_unix_s is None:
            raise InvalidInputError(
                "receive_unix_s", "a UNIX time where the message has no ODE envelope", None
            )
        if isinstance(body, MapData):
            return self.receive_map(body, receive_unix_s=receive_unix_s)
        if isinstance(body, Spat):
            return self.receive_spat(body, receive_unix_s=receive_unix_s)
        raise InvalidInputError("message", "a MAP or a SPaT", type(body).__name__)

    # ---------------------------------------------------------------------------- fixes

    def evaluate(self, fix: Fix) -> Evaluation:
        """Evaluate one fix against the messages held, and keep the new state.

        Prunes the entries too old at the fix's time first (see the module docstring),
        then calls :func:`glosa_core.app.evaluate`.

        Parameters
        ----------
        fix : Fix
            The vehicle's fix; its time is "now".

        Returns
        -------
        Evaluation

        Raises
        ------
        InvalidInputError
            ``fix`` is not a Fix.
        """
        if not isinstance(fix, Fix):
            raise InvalidInputError("fix", "a Fix", fix)
        with self._lock:
            self._prune(fix.time_unix_s)
            evaluation, self._state = evaluate(
                fix,
                tuple(self._maps.values()),
                tuple(self._spats.values()),
                self._state,
                self._config,
            )
            return evaluation

    # ------------------------------------------------------------------------- private

    def _receive_map(self, message: MapData, receive: float) -> tuple[PreparedMap, ...]:
        # Compile first, commit after: a failure leaves the session as it was.
        updates: dict[_Key, PreparedMap] = {}
        for geometry in message.intersections:
            key = _key(geometry.id)
            held = updates.get(key, self._maps.get(key))
            if held is not None and receive <= held.receive_unix_s:
                continue  # not newer than the one held (evaluate keeps the first of a tie)
            updates[key] = self._prepared(geometry, held, receive)
        for key, prepared in updates.items():
            self._maps[key] = prepared
        self._cap(self._maps, lambda p: p.receive_unix_s)
        return tuple(
            p for p in (self._maps.get(_key(g.id)) for g in message.intersections) if p is not None
        )

    @staticmethod
    def _prepared(
        geometry: IntersectionGeometry, held: PreparedMap | None, receive: float
    ) -> PreparedMap:
        if (
            held is not None
            and held.geometry.revision == geometry.revision
            and (held.geometry is geometry or held.geometry == geometry)
        ):
            return PreparedMap(
                geometry=held.geometry, compiled=held.compiled, receive_unix_s=receive
            )
        return PreparedMap(
            geometry=geometry, compiled=compile_intersection(geometry), receive_unix_s=receive
        )

    def _receive_spat(self, message: Spat, receive: float) -> tuple[ReceivedSpat, ...]:
        states = tuple(self._aliased(ist) for ist in message.intersections)
        for ist in states:
            key = _key(ist.id)
            held = self._spats.get(key)
            if held is not None and receive < held.receive_unix_s:
                continue  # received before the one held: arrival order is the caller's
            single = (
                message
                if len(states) == 1 and states[0] is message.intersections[0]
                else Spat(intersections=(ist,), moy=message.moy, name=message.name)
            )
            self._spats[key] = ReceivedSpat(spat=single, receive_unix_s=receive)
        self._cap(self._spats, lambda r: r.receive_unix_s)
        return tuple(r for r in (self._spats.get(_key(ist.id)) for ist in states) if r is not None)

    def _aliased(self, ist: IntersectionState) -> IntersectionState:
        target = self._aliases.get(ist.id.id)
        if target is None:
            return ist
        ident = IntersectionReferenceId(id=target, region=ist.id.region)
        return dataclasses.replace(ist, id=ident)

    def _cap(self, held: dict[_Key, _T], receive_of: Callable[[_T], float]) -> None:
        while len(held) > self._max_intersections:
            oldest = min(held, key=lambda k: receive_of(held[k]))
            del held[oldest]

    def _prune(self, now: float) -> None:
        map_limit = self._config.max_map_age_s + self._retention_s
        spat_limit = self._config.max_spat_age_s + self._retention_s
        for key in [k for k, p in self._maps.items() if now - p.receive_unix_s > map_limit]:
            del self._maps[key]
        for key in [k for k, r in self._spats.items() if now - r.receive_unix_s > spat_limit]:
            del self._spats[key]

    def __repr__(self) -> str:
        with self._lock:
            return (
                f"ObuSession(maps={len(self._maps)}, spats={len(self._spats)}, "
                f"intersection={self._state.intersection}, lane_id={self._state.lane_id})"
            )
