"""The partitions of an analysis and the tasks that run them (I/O: spill files, Parquet).

Three steps, the same whether the tasks run in this process or on Dask workers:

1. :func:`split_file`, one task per log file: the file read by
   :class:`~glosa_core.logs.LogReader` and put in receive-time order exactly as the serial
   replay does (:func:`~glosa_core.replay_log.in_time_order` of that one file); each
   record gets the key ``(receive_unix_s, file_index, position)``. MAP records go to the
   file's MAP spill, SPaT records to the spill of their intersections' group
   (``intersection id mod SPAT_GROUPS``, after ``--intersection-alias``), BSMs, already
   made into fixes (key, vehicle, line and the :class:`~glosa_core.app.Fix`'s field
   values), to the file's BSM spill. On the way it notes what the planning needs (each
   vehicle's bounding box of fix positions and fix count; the reach box of every MAP revision that
   compiles; which intersections share a SPaT message; the file's first SPaT) and what
   the summary says of the SPaT stream (ids and ages, :func:`~glosa_core.replay_log.note_spat`).
2. :func:`plan_buckets`, in the caller: vehicles go to buckets by the intersections they
   come near (sorted by them, cut into buckets of about equal fixes), and each bucket
   gets the SPaTs of the intersections its vehicles can use (:class:`BucketPlan`).
3. :func:`replay_bucket`, one task per bucket: every MAP spill, the SPaT spills of its
   intersections and its vehicles' fixes merged by key and run through
   :func:`~glosa_core.replay_log.replay_records`, the one implementation of the log
   replay. Its rows go to ``fixes/part-NNNNN.parquet`` and into the per-approach
   counters (the green onsets the time-to-green error needs are collected from the same
   stream as it passes).

Why a bucket's rows equal the serial replay's rows of its vehicles: vehicles are
independent (each has its own ``AppState``; the held MAPs and SPaTs do not depend on
BSMs), every bucket replays every MAP (so the MAPs held, their freshness, ``no-map`` and
``map-stale`` are the serial replay's), and a fix only ever reads the SPaTs of the
intersection it matched (``_find_spat`` and ``_held_conflict`` look them up by its id),
which is one whose reach box holds the fix (``_locate``): the bucket's vehicles' boxes
overlap it. Two more things a row can depend on are kept: whether any SPaT is held at
all (``spat-not-received-yet`` against ``no-spat-for-intersection``: every bucket replays
the stream's first SPaT), and the held SPaT messages that carry several intersections (a
message replaced under one intersection stops being held for the others: intersections
that share a message are taken together, :func:`plan_buckets`).

The key order is the serial replay's order (``heapq.merge`` by receive time, earlier
files first for equal times) whenever each file's records are in order after its
reorder window (:data:`~glosa_core.replay_log.REORDER_WINDOW`); :class:`FileSplit` counts
the records that are not (``late_after_window``). Memory per task: the reorder window,
one batch of each spill, the bucket's vehicle states and the held messages; never a
whole file.
"""

from __future__ import annotations

import array
import copyreg
import dataclasses
import heapq
import math
import os
import pickle
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from operator import attrgetter, itemgetter
from pathlib import Path
from types import MemberDescriptorType
from typing import Any, BinaryIO, Final, TypeVar, final

from glosa_core.analysis.summary import SummaryAccumulator
from glosa_core.app import AppConfig, Fix, PreparedMap
from glosa_core.bsm import BasicSafetyMessage, fix_from_bsm
from glosa_core.errors import GlosaError, InvalidInputError
from glosa_core.geometry import compile_intersection
from glosa_core.logs import MAX_PROBLEMS_KEPT, LogCounts, LogReader, LogRecord
from glosa_core.mapdata import IntersectionGeometry, MapData
from glosa_core.replay_log import (
    FixRecord,
    LogReplaySummary,
    ReplayRecord,
    VehicleDone,
    in_time_order,
    note_spat,
    replay_records,
    write_parquet,
)
from glosa_core.spat import MovementState, Spat

__all__ = [
    "MAX_BUCKET_VEHICLES",
    "SHARED_MAPS_KEPT",
    "SPAT_GROUPS",
    "SPILL_BATCH_RECORDS",
    "BucketPlan",
    "BucketResult",
    "FileSpills",
    "FileSplit",
    "ReplayOptions",
    "merge_counts",
    "plan_buckets",
    "replay_bucket",
    "split_file",
]

SPILL_BATCH_RECORDS: Final = 500  # records pickled together (a merge holds one per spill)
SPAT_GROUPS: Final = 64  # SPaT spills per file: intersection id mod SPAT_GROUPS
MAX_BUCKET_VEHICLES: Final = 20_000  # vehicles per bucket at most (plan_buckets)
SHARED_MAPS_KEPT: Final = 8  # distinct recent MAP messages a split reuses (_shared_maps)

_T = TypeVar("_T")
_Key = tuple[float, int, int]
_SortKey = tuple[float, ...]  # a _Key, or a _Key and 1 (VehicleDone right after it)
Box = tuple[float, float, float, float]  # lat_lo, lat_hi, lon_lo, lon_hi (degrees)
# A vehicle's extent: lat_lo, lat_hi, lon_lo, lon_hi of its fixes (None: no fix), fixes.
Extent = tuple[Box | None, int]


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class ReplayOptions:
    """What every task needs to know: the work folder, the buckets and the replay's
    parameters (as ``replay --log``)."""

    work_dir: str
    fixes_dir: str
    buckets: int
    config: AppConfig
    aliases: Mapping[int, int] = field(default_factory=dict)
    script_start_unix_s: float = 0.0


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class FileSpills:
    """Where :func:`split_file` spilled one file: what a bucket task reads."""

    index: int
    source: str
    map_path: str
    spat_paths: Mapping[int, str]  # SPaT group -> spill (groups with a SPaT only)
    bsm_path: str


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class FileSplit:
    """What :func:`split_file` read from one file, where it spilled it, and what the
    planning and the summary need of it."""

    index: int
    source: str
    counts: LogCounts
    spills: FileSpills
    bsm_records: int
    late_after_window: int
    vehicles: Mapping[str, Extent]  # every vehicle with a BSM in the file
    last_keys: Mapping[str, _Key]  # each vehicle's last BSM record in the file
    reach_boxes: Mapping[int, frozenset[Box]]  # MAP intersection id -> its revisions' boxes
    shared_spats: frozenset[tuple[int, ...]]  # intersection ids that share a SPaT message
    first_spat: tuple[_Key, LogRecord] | None  # the file's first SPaT with an intersection
    spat_ids: frozenset[int]  # as received (before aliases), as LogReplaySummary.spat_ids
    # The SPaT ages (LogReplaySummary.spat_ages_s) in the file's order, and the receive
    # time of the SPaT each came in (to merge the files' ages in the serial order).
    spat_ages_s: array.array[float]
    spat_age_receive_s: array.array[float]


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class BucketPlan:
    """One bucket: its vehicles, the (aliased) intersection ids whose SPaTs it replays,
    and the stream's first SPaT (replayed by every bucket)."""

    bucket: int
    vehicles: frozenset[str]
    spat_intersections: frozenset[int]
    first_spat: tuple[_Key, LogRecord] | None
    fixes: int  # the fixes of its vehicles (the balance of the cut)
    # Each vehicle's last BSM record in the log: its state is dropped after it.
    last_keys: Mapping[str, _Key] = field(default_factory=dict)


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class BucketResult:
    """One bucket's replay: its summary (BSM side), counters and Parquet file."""

    bucket: int
    summary: LogReplaySummary
    accumulator: SummaryAccumulator
    parquet_path: str | None
    rows: int
    spat_records: int  # SPaT records it replayed (of all the files' SPaTs)


_FIELDS: dict[type, tuple[str, ...]] = {}


def _field_names(cls: type) -> tuple[str, ...]:
    names = _FIELDS.get(cls)
    if names is None:
        names = _FIELDS[cls] = tuple(f.name for f in dataclasses.fields(cls))
    return names


# Per slotted dataclass: the ``__set__`` of each field's slot, in field order (what
# ``object.__setattr__`` finds for the name on every call; looked up once here).
_SETTERS: dict[type, tuple[Callable[[object, object], None], ...]] = {}


def _rebuild(cls: type, values: tuple[object, ...]) -> object:
    """A slotted dataclass instance from its field values, its slots set (the values were
    checked once already, when the instance they come from was made)."""
    setters = _SETTERS.get(cls)
    if setters is None:
        setters = _SETTERS[cls] = tuple(getattr(cls, name).__set__ for name in _field_names(cls))
    obj: object = object.__new__(cls)
    for setter, value in zip(setters, values, strict=True):
        setter(obj, value)
    return obj


def _same(obj: object) -> object:
    """The object itself (unpickles an interned value as a reference to its first copy)."""
    return obj


# A Fix's field values in field order (the BSM spill's entry; _restore makes it back).
_FIX_VALUES: Final[Callable[[Fix], tuple[object, ...]]] = attrgetter(*_field_names(Fix))

INTERNED_MAX: Final = 4096  # distinct interned values kept per spill writer

# Per class: the getter of its field values where the spill pickles it as ``_rebuild``
# (a slotted dataclass of the pure build), ``None`` where pickle's own way is used
# (other classes, and the compiled classes, which have their own reducer:
# glosa_core._pickle). Decided once per class, not per object.
_VALUES: dict[type, Callable[[object], tuple[object, ...]] | None] = {}


def _make_values_getter(cls: type) -> Callable[[object], tuple[object, ...]] | None:
    """The getter of a slotted dataclass's field values (a tuple), ``None`` for any
    other class and for the compiled ones."""
    if not dataclasses.is_dataclass(cls) or cls in copyreg.dispatch_table:
        return None
    names = _field_names(cls)
    if not all(isinstance(cls.__dict__.get(n), MemberDescriptorType) for n in names):
        return None  # not slotted: pickle's own way (_rebuild sets slots)
    if len(names) == 1:
        name = names[0]
        return lambda obj: (getattr(obj, name),)
    getter: Callable[[object], tuple[object, ...]] = attrgetter(*names)  # a tuple for 2+
    return getter


def _values_getter(cls: type) -> Callable[[object], tuple[object, ...]] | None:
    """:func:`_make_values_getter` of the class, made once per class (``_VALUES``)."""
    try:
        return _VALUES[cls]
    except KeyError:
        getter = _VALUES[cls] = _make_values_getter(cls)
        return getter


def _restore(cls: type[_T], values: tuple[object, ...]) -> _T:
    """An instance of a value class from the field values of one that was checked once
    (in the split): its slots set without checking them again (``_rebuild``), or, for a
    compiled class, its constructor (which checks them)."""
    if _values_getter(cls) is not None:
        obj: _T = _rebuild(cls, values)  # type: ignore[assignment]
        return obj
    return cls(**dict(zip(_field_names(cls), values, strict=True)))


class _Pickler(pickle.Pickler):
    """Pickles slotted dataclasses as ``(_rebuild, (cls, values))``: the standard
    ``__setstate__`` of a slotted dataclass looks its fields up for every instance,
    which made unpickling the spills a quarter of the run time.

    A SPaT's :class:`~glosa_core.spat.MovementState` repeats from message to message
    (10 Hz, the same timing until the phase changes): an equal one already pickled in the
    batch is written as a reference to it (``_same``), so a bucket rebuilds about 4
    objects per SPaT record instead of 14. Equal frozen values are interchangeable, so
    the replay reads the same values."""

    def __init__(self, file: BinaryIO, protocol: int) -> None:
        super().__init__(file, protocol=protocol)
        self._interned: dict[MovementState, MovementState] = {}

    def reducer_override(self, obj: object) -> Any:
        cls = type(obj)
        if cls is MovementState:
            assert isinstance(obj, MovementState)
            first = self._interned.get(obj)
            if first is None:
                if len(self._interned) >= INTERNED_MAX:
                    self._interned.clear()
                self._interned[obj] = obj
            elif first is not obj:
                return _same, (first,)
        values = _values_getter(cls)
        if values is None:
            return NotImplemented
        return _rebuild, (cls, values(obj))


class _Spill:
    """A pickle stream of batches of tuples (append only)."""

    __slots__ = ("_batch", "_handle", "_pickler", "count", "path")

    def __init__(self, path: str) -> None:
        self.path = path
        self._handle: BinaryIO = open(path, "wb")  # noqa: SIM115
        self._pickler = _Pickler(self._handle, protocol=pickle.HIGHEST_PROTOCOL)
        self._batch: list[tuple[Any, ...]] = []
        self.count = 0

    def add(self, entry: tuple[Any, ...]) -> None:
        self._batch.append(entry)
        self.count += 1
        if len(self._batch) >= SPILL_BATCH_RECORDS:
            self._flush()

    def _flush(self) -> None:
        if self._batch:
            self._pickler.dump(self._batch)
            self._pickler.clear_memo()
            self._batch = []

    def close(self) -> None:
        self._flush()
        self._handle.close()


def _read_spill(path: str) -> Iterator[Any]:
    with open(path, "rb") as handle:
        while True:
            try:
                batch: list[Any] = pickle.load(handle)  # our own spill files only
            except EOFError:
                return
            yield from batch


def _spat_ids(message: Spat, aliases: Mapping[int, int]) -> tuple[int, ...]:
    """The intersection ids a SPaT is held under (aliases applied), sorted, distinct."""
    states = message.intersections
    if len(states) == 1:  # the common case: one intersection per message
        i = states[0].id.id
        return (aliases.get(i, i),)
    return tuple(sorted({aliases.get(s.id.id, s.id.id) for s in states}))


def _reach_box(geometry: IntersectionGeometry) -> Box | None:
    """The box ``_locate`` tests a fix against for this MAP revision (``PreparedMap``'s
    own, so the rule is the one ``evaluate`` uses); ``None`` if it does not compile
    (the replay never holds it)."""
    try:
        compiled = compile_intersection(geometry)
    except GlosaError:
        return None
    return PreparedMap(geometry=geometry, compiled=compiled, receive_unix_s=0.0)._box


class _Extent:
    """The bounding box of a vehicle's fix positions, its fixes and its last BSM record
    (while splitting)."""

    __slots__ = ("fixes", "last_key", "lat_hi", "lat_lo", "lon_hi", "lon_lo", "vehicle")

    def __init__(self, vehicle: str, key: _Key) -> None:
        self.vehicle = vehicle
        self.last_key = key  # its last BSM record so far (the records come in key order)
        self.fixes = 0
        self.lat_lo = self.lon_lo = math.inf
        self.lat_hi = self.lon_hi = -math.inf

    def add(self, lat: float, lon: float) -> None:
        self.fixes += 1
        self.lat_lo = min(self.lat_lo, lat)
        self.lat_hi = max(self.lat_hi, lat)
        self.lon_lo = min(self.lon_lo, lon)
        self.lon_hi = max(self.lon_hi, lon)

    def frozen(self) -> Extent:
        box = (self.lat_lo, self.lat_hi, self.lon_lo, self.lon_hi) if self.fixes else None
        return (box, self.fixes)


class _Splitter:
    """The state of one :func:`split_file` task (see the module docstring)."""

    def __init__(self, index: int, options: ReplayOptions) -> None:
        self.index = index
        self.options = options
        stem = os.path.join(options.work_dir, f"{index:05d}")
        self.stem = stem
        self.maps = _Spill(f"{stem}.map.pkl")
        self.bsms = _Spill(f"{stem}.bsm.pkl")
        self.spats: dict[int, _Spill] = {}
        self.last_map: MapData | None = None
        self.boxes: dict[int, set[Box]] = {}
        self.seen_geometry: set[IntersectionGeometry] = set()
        self.vehicles: dict[str, _Extent] = {}
        self.shared: set[tuple[int, ...]] = set()
        self.first_spat: tuple[_Key, LogRecord] | None = None
        self.stats = LogReplaySummary()
        self.ages = array.array("d")  # 8 bytes an age, not a float object and a slot
        self.age_receive = array.array("d")

    def add(self, key: _Key, record: LogRecord) -> None:
        message = record.message
        if isinstance(message, BasicSafetyMessage):
            self._bsm(key, record, message)
        elif isinstance(message, MapData):
            self._map(key, record, message)
        else:
            self._spat(key, record, message)

    def _bsm(self, key: _Key, record: LogRecord, bsm: BasicSafetyMessage) -> None:
        fix = fix_from_bsm(bsm, record.receive_unix_s)
        vehicle = bsm.vehicle_id
        extent = self.vehicles.get(vehicle)
        if extent is None:
            extent = self.vehicles[vehicle] = _Extent(vehicle, key)
        extent.last_key = key
        vehicle = extent.vehicle  # one string object per vehicle: pickled once per batch
        if fix is None:
            self.bsms.add((*key, vehicle, record.line, None))
            return
        extent.add(fix.lat_deg, fix.lon_deg)
        # The fix's field values, a plain tuple: every bucket reads every BSM spill and
        # skips the other buckets' vehicles before making anything of them (_fixes).
        self.bsms.add((*key, vehicle, record.line, _FIX_VALUES(fix)))

    def _map(self, key: _Key, record: LogRecord, message: MapData) -> None:
        # A repeated MAP is one object already (_shared_maps): it pickles as a reference
        # within a batch, and its geometry is looked at once.
        if message is not self.last_map:
            self.last_map = message
            for g in message.intersections:
                if g not in self.seen_geometry:
                    self.seen_geometry.add(g)
                    box = _reach_box(g)
                    if box is not None:
                        self.boxes.setdefault(g.id.id, set()).add(box)
        self.maps.add((key, record))

    def _spat(self, key: _Key, record: LogRecord, message: Spat) -> None:
        noted = self.stats.spat_ages_s  # this SPaT's ages, moved to the arrays at once
        note_spat(self.stats, message, record.receive_unix_s)
        if noted:
            self.ages.extend(noted)
            self.age_receive.extend([record.receive_unix_s] * len(noted))
            noted.clear()
        ids = _spat_ids(message, self.options.aliases)
        if not ids:
            return  # held under no intersection: no row reads it
        if self.first_spat is None:
            self.first_spat = (key, record)
        if len(ids) > 1:
            self.shared.add(ids)
        entry = (key, ids, record)
        groups = (
            (ids[0] % SPAT_GROUPS,) if len(ids) == 1 else sorted({i % SPAT_GROUPS for i in ids})
        )
        for group in groups:
            spill = self.spats.get(group)
            if spill is None:
                spill = self.spats[group] = _Spill(f"{self.stem}.spat{group:02d}.pkl")
            spill.add(entry)

    def close(self) -> None:
        self.maps.close()
        self.bsms.close()
        for s in self.spats.values():
            s.close()


def _shared_maps(records: Iterable[LogRecord]) -> Iterator[LogRecord]:
    """The records, each MAP whose intersections equal those of one of the last
    :data:`SHARED_MAPS_KEPT` distinct MAPs carrying that MAP's object instead.

    A roadside unit repeats its MAP at 1 Hz; done before the reorder window, this keeps
    one decoded copy of it in the window instead of one per record (a tenth of an RSU
    file's records, and most of its decoded size). Equal frozen values are
    interchangeable, so the replay reads the same values; the message's own
    ``msg_issue_revision`` and ``moy`` are those of the first copy (the replay reads
    neither).
    """
    recent: list[MapData] = []
    for record in records:
        message = record.message
        if isinstance(message, MapData):
            same = next((m for m in recent if m.intersections == message.intersections), None)
            if same is None:
                recent.insert(0, message)
                del recent[SHARED_MAPS_KEPT:]
            elif same is not message:
                record = dataclasses.replace(record, message=same)
        yield record


def split_file(index: int, source: str, options: ReplayOptions) -> FileSplit:
    """Task 1: read one log file and spill its records (see the module docstring)."""
    reader = LogReader(script_start_unix_s=options.script_start_unix_s)
    splitter = _Splitter(index, options)
    late = 0
    latest = float("-inf")
    try:
        records = _shared_maps(reader.read(source))
        for seq, record in enumerate(in_time_order([records])):
            t = record.receive_unix_s
            if t < latest:
                late += 1
            latest = max(latest, t)
            splitter.add((t, index, seq), record)
    finally:
        splitter.close()
    vehicles = {v: e.frozen() for v, e in splitter.vehicles.items()}
    return FileSplit(
        index=index,
        source=source,
        counts=reader.counts,
        spills=FileSpills(
            index=index,
            source=source,
            map_path=splitter.maps.path,
            spat_paths={g: s.path for g, s in sorted(splitter.spats.items())},
            bsm_path=splitter.bsms.path,
        ),
        bsm_records=splitter.bsms.count,
        late_after_window=late,
        vehicles=vehicles,
        last_keys={v: e.last_key for v, e in splitter.vehicles.items()},
        reach_boxes={i: frozenset(b) for i, b in sorted(splitter.boxes.items())},
        shared_spats=frozenset(splitter.shared),
        first_spat=splitter.first_spat,
        spat_ids=frozenset(splitter.stats.spat_ids),
        spat_ages_s=splitter.ages,
        spat_age_receive_s=splitter.age_receive,
    )


def _overlaps(a: Box, b: Box) -> bool:
    return a[0] <= b[1] and b[0] <= a[1] and a[2] <= b[3] and b[2] <= a[3]


def _union(a: Box | None, b: Box | None) -> Box | None:
    if a is None or b is None:
        return b if a is None else a
    return (min(a[0], b[0]), max(a[1], b[1]), min(a[2], b[2]), max(a[3], b[3]))


def _near(extent: Box | None, boxes: Mapping[int, frozenset[Box]]) -> tuple[int, ...]:
    """The MAP intersections a vehicle with this extent can match: a reach box of one of
    their revisions overlaps it (a superset of those it does match)."""
    if extent is None:
        return ()
    return tuple(i for i, bs in boxes.items() if any(_overlaps(extent, b) for b in bs))


def _linked(shared: Iterable[tuple[int, ...]]) -> dict[int, frozenset[int]]:
    """Each intersection id that shares a SPaT message with another -> all the ids
    linked to it that way (transitively)."""
    parent: dict[int, int] = {}

    def root(i: int) -> int:
        while parent.setdefault(i, i) != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for ids in shared:
        for other in ids[1:]:
            a, b = root(ids[0]), root(other)
            if a != b:
                parent[max(a, b)] = min(a, b)
    members: dict[int, set[int]] = {}
    for i in list(parent):
        members.setdefault(root(i), set()).add(i)
    return {i: frozenset(members[root(i)]) for i in parent}


def plan_buckets(
    splits: Sequence[FileSplit], buckets: int, *, max_vehicles: int = MAX_BUCKET_VEHICLES
) -> list[BucketPlan]:
    """The buckets of an analysis (see the module docstring).

    Vehicles are sorted by the intersections whose reach boxes their fixes' extent
    overlaps (then by id) and cut into ``buckets`` runs of about equal fixes, so a
    bucket's vehicles share intersections; each bucket then replays the SPaTs of those
    intersections (and of any intersection that shares a SPaT message with them).

    No bucket has more than ``max_vehicles`` vehicles: where ``buckets`` runs would hold
    more on average, there are the smallest multiple of ``buckets`` runs that does not
    (so that the workers the number was chosen for stay evenly loaded), and a run still
    above it is cut into consecutive runs of at most ``max_vehicles``. A bucket's plan and its
    counters hold a few hundred bytes per vehicle of the bucket, so this bounds a
    task's memory whatever the number of vehicles in the logs. So there can be more
    buckets than asked for, never fewer. Deterministic: the same splits give the same
    plan.
    """
    if buckets < 1:
        raise InvalidInputError("buckets", ">= 1", buckets)
    if max_vehicles < 1:
        raise InvalidInputError("max_vehicles", ">= 1", max_vehicles)
    ordered = sorted(splits, key=lambda s: s.index)
    boxes: dict[int, set[Box]] = {}
    for s in ordered:
        for i, bs in s.reach_boxes.items():
            boxes.setdefault(i, set()).update(bs)
    frozen = {i: frozenset(bs) for i, bs in sorted(boxes.items())}
    extents: dict[str, Extent] = {}
    last_keys: dict[str, _Key] = {}
    for s in ordered:
        for v, (box, n) in s.vehicles.items():
            old_box, old_n = extents.get(v, (None, 0))
            extents[v] = (_union(old_box, box), old_n + n)
        for v, key in s.last_keys.items():
            old = last_keys.get(v)
            last_keys[v] = key if old is None else max(old, key)
    near = {v: _near(box, frozen) for v, (box, _n) in extents.items()}
    order = sorted(extents, key=lambda v: (near[v], v))
    total = sum(n for _box, n in extents.values())
    # Too many vehicles for the buckets asked for: a multiple of that number (the workers
    # it was chosen for stay evenly loaded), enough for the cap on average.
    buckets *= -(-len(order) // (buckets * max_vehicles)) or 1
    chosen: list[list[str]] = [[] for _ in range(buckets)]
    seen = 0
    for i, v in enumerate(order):
        n = extents[v][1]
        if total:
            b = min(buckets - 1, int((seen + n / 2) * buckets / total))
        else:
            b = i * buckets // len(order)
        seen += n
        chosen[b].append(v)
    # A run above the cap (vehicles with few fixes among many with more) is cut further.
    chosen = [
        run[i : i + max_vehicles]
        for run in chosen
        for i in range(0, max(len(run), 1), max_vehicles)  # an empty run stays a bucket
    ]
    linked = _linked(t for s in ordered for t in s.shared_spats)
    firsts = [s.first_spat for s in ordered if s.first_spat is not None]
    first = min(firsts, key=itemgetter(0)) if firsts else None
    plans = []
    for b, vehicles in enumerate(chosen):
        ids: set[int] = set()
        for v in vehicles:
            ids.update(near[v])
        for i in list(ids):
            ids |= linked.get(i, frozenset())
        plans.append(
            BucketPlan(
                bucket=b,
                vehicles=frozenset(vehicles),
                spat_intersections=frozenset(ids),
                first_spat=first,
                fixes=sum(extents[v][1] for v in vehicles),
                last_keys={v: last_keys[v] for v in vehicles},
            )
        )
    return plans


def _control(path: str) -> Iterator[tuple[_SortKey, ReplayRecord]]:
    return _read_spill(path)  # (key, MAP record) entries


def _spats(path: str, wanted: frozenset[int]) -> Iterator[tuple[_SortKey, ReplayRecord]]:
    for key, ids, record in _read_spill(path):
        if not wanted.isdisjoint(ids):
            yield key, record


def _fixes(
    spills: FileSpills, vehicles: frozenset[str], last_keys: Mapping[str, _Key]
) -> Iterator[tuple[_SortKey, ReplayRecord]]:
    # The bucket's vehicles' fixes, and after each vehicle's last one in the log a
    # VehicleDone keyed just after it ((t, index, seq, 1) sorts after (t, index, seq) and
    # before every later key).
    source = spills.source
    for t, index, seq, vehicle, line, values in _read_spill(spills.bsm_path):
        if vehicle not in vehicles:
            continue
        key = (t, index, seq)
        fix = None if values is None else _restore(Fix, values)
        yield key, FixRecord(source, line, vehicle, fix)
        if last_keys.get(vehicle) == key:
            yield (*key, 1), VehicleDone(vehicle)


def _merged(
    streams: Sequence[Iterator[tuple[_SortKey, ReplayRecord]]], counter: list[int]
) -> Iterator[ReplayRecord]:
    """The streams merged by key; a record in several streams (a SPaT of intersections in
    several groups, the first SPaT) passes once. ``counter[0]`` counts the SPaTs."""
    last: _SortKey | None = None
    for key, item in heapq.merge(*streams, key=itemgetter(0)):
        if key == last:
            continue
        last = key
        if isinstance(item, LogRecord) and isinstance(item.message, Spat):
            counter[0] += 1
        yield item


def replay_bucket(
    plan: BucketPlan, spills: Sequence[FileSpills], options: ReplayOptions
) -> BucketResult:
    """Task 3: the replay of one bucket's vehicles, to Parquet and counters (the green
    onsets for the time-to-green error are collected from the same merged stream)."""
    ordered = sorted(spills, key=lambda s: s.index)
    wanted = plan.spat_intersections
    groups = {i % SPAT_GROUPS for i in wanted}
    streams: list[Iterator[tuple[_SortKey, ReplayRecord]]] = [_control(s.map_path) for s in ordered]
    for s in ordered:
        streams.extend(_spats(p, wanted) for g, p in s.spat_paths.items() if g in groups)
    if plan.first_spat is not None:
        streams.append(iter([plan.first_spat]))
    streams.extend(_fixes(s, plan.vehicles, plan.last_keys) for s in ordered)
    summary = LogReplaySummary()
    accumulator = SummaryAccumulator()
    spat_records = [0]
    records = accumulator.watch(_merged(streams, spat_records), options.aliases)
    rows = replay_records(
        records,
        config=options.config,
        aliases=options.aliases,
        summary=summary,
        note_spats=False,  # noted by the splits (a bucket replays only some SPaTs)
    )
    path = os.path.join(options.fixes_dir, f"part-{plan.bucket:05d}.parquet")
    n = write_parquet(accumulator.tap(rows), path)
    accumulator.finish()
    accumulator.changes = {}  # not needed by the caller
    return BucketResult(
        bucket=plan.bucket,
        summary=summary,
        accumulator=accumulator,
        parquet_path=path if n else None,
        rows=n,
        spat_records=spat_records[0],
    )


def remove_spills(spills: Iterable[FileSpills]) -> None:
    """Delete the spill files (each bucket reads them; removed when all are done)."""
    for s in spills:
        for p in (s.map_path, s.bsm_path, *s.spat_paths.values()):
            Path(p).unlink(missing_ok=True)


def merge_counts(counts: Sequence[LogCounts]) -> LogCounts:
    """The sum of several readers' counts (problems kept up to MAX_PROBLEMS_KEPT)."""
    total = LogCounts()
    for c in counts:
        for mine, theirs in (
            (total.read_by_kind, c.read_by_kind),
            (total.skipped_by_kind, c.skipped_by_kind),
            (total.skipped_by_reason, c.skipped_by_reason),
        ):
            for k, n in theirs.items():
                mine[k] = mine.get(k, 0) + n
        total.blank_lines += c.blank_lines
        room = MAX_PROBLEMS_KEPT - len(total.problems)
        total.problems.extend(c.problems[: max(room, 0)])
    return total


def merged_spat_ages(splits: Sequence[FileSplit]) -> list[float]:
    """The files' SPaT ages in the serial replay's order (merged by receive time, earlier
    files first at equal times)."""
    ordered = sorted(splits, key=lambda s: s.index)
    streams = [zip(s.spat_age_receive_s, s.spat_ages_s, strict=True) for s in ordered]
    return [age for _t, age in heapq.merge(*streams, key=itemgetter(0))]
