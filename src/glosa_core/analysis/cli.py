"""``glosa-core analyze``: deployment logs replayed on Dask, summarised per approach (I/O).

``glosa-core analyze --out DIR [--workers N | --scheduler ADDRESS] [--plot] LOG...``
runs the tasks of :mod:`glosa_core.analysis.partition` on a Dask cluster (a LocalCluster
of ``N`` worker processes, default one per core, or the scheduler at ``ADDRESS``;
``--workers 0`` runs them in this process without Dask) and writes:

* ``DIR/fixes/part-NNNNN.parquet``: one row per fix, ``vehicle_id``, ``time_unix_s``,
  then the columns of ``replay --log`` (one file per vehicle bucket; a table sorted by
  ``vehicle_id, time_unix_s`` is the serial replay's);
* ``DIR/summary.json`` and ``DIR/summary.csv``: per approach (:mod:`.summary`);
* with ``--plot``, ``DIR/plots/*.png`` (matplotlib, the ``plot`` extra).

The summary lines of ``replay --log`` go to stderr, and Dask's progress bar when stderr
is a terminal. Spill files live in ``DIR/_work`` while it runs (with ``--scheduler``,
``DIR`` and the logs must be on a file system every worker sees).
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import shutil
import sys
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Final, TextIO, final

from glosa_core.analysis.partition import (
    MAX_BUCKET_VEHICLES,
    BucketPlan,
    BucketResult,
    FileSplit,
    ReplayOptions,
    merge_counts,
    merged_spat_ages,
    plan_buckets,
    remove_spills,
    replay_bucket,
    split_file,
)
from glosa_core.analysis.summary import SummaryAccumulator, summary_rows, write_summary_csv
from glosa_core.app import AppConfig
from glosa_core.errors import GlosaError
from glosa_core.replay_log import LogReplayInputError, LogReplaySummary, parse_alias

if TYPE_CHECKING:
    from distributed import Client, LocalCluster

__all__ = [
    "BUCKETS_PER_WORKER",
    "AnalysisResult",
    "add_analyze_parser",
    "analyze",
    "analyze_main",
    "local_cluster",
]

BUCKETS_PER_WORKER: Final = 1  # vehicle buckets per worker (each replays every MAP)


@final
@dataclass(frozen=True, slots=True, kw_only=True)
class AnalysisResult:
    """What an analysis found: the combined summary, counters and the files written."""

    summary: LogReplaySummary
    accumulator: SummaryAccumulator
    parquet_paths: tuple[str, ...]
    late_after_window: int
    rows: int
    plans: tuple[BucketPlan, ...]
    spat_records_replayed: tuple[int, ...]  # the SPaT records each bucket replayed


def _combine(
    splits: Sequence[FileSplit], plans: Sequence[BucketPlan], buckets: Sequence[BucketResult]
) -> AnalysisResult:
    # What the MAP stream says is the same in every bucket (each replays every MAP); what
    # the SPaT stream says was noted by the splits (a bucket replays only some SPaTs).
    c = min(buckets, key=lambda b: b.bucket).summary
    ordered = sorted(splits, key=lambda s: s.index)
    summary = LogReplaySummary(
        counts=merge_counts([s.counts for s in ordered]),
        unusable_maps=c.unusable_maps,
        map_ids=set(c.map_ids),
        spat_ids=set().union(*(s.spat_ids for s in ordered)),
        aliases=dict(c.aliases),
        spat_ages_s=merged_spat_ages(ordered),
    )
    accumulator = SummaryAccumulator()
    for b in sorted(buckets, key=lambda b: b.bucket):
        s = b.summary
        for reason, n in s.fixes_by_reason.items():
            summary.fixes_by_reason[reason] = summary.fixes_by_reason.get(reason, 0) + n
        summary.vehicles |= s.vehicles
        summary.bsm_without_fix += s.bsm_without_fix
        summary.out_of_order_fixes += s.out_of_order_fixes
        accumulator.merge(b.accumulator)
    return AnalysisResult(
        summary=summary,
        accumulator=accumulator,
        parquet_paths=tuple(b.parquet_path for b in buckets if b.parquet_path is not None),
        late_after_window=sum(s.late_after_window for s in splits),
        rows=sum(b.rows for b in buckets),
        plans=tuple(plans),
        spat_records_replayed=tuple(
            b.spat_records for b in sorted(buckets, key=lambda b: b.bucket)
        ),
    )


def analyze(
    logs: Sequence[str],
    out_dir: str | os.PathLike[str],
    *,
    config: AppConfig | None = None,
    aliases: dict[int, int] | None = None,
    buckets: int = BUCKETS_PER_WORKER,
    max_bucket_vehicles: int = MAX_BUCKET_VEHICLES,
    script_start_unix_s: float = 0.0,
    client: Client | None = None,
    progress: TextIO | None = None,
) -> AnalysisResult:
    """Replay ``logs`` into ``out_dir/fixes`` and return the combined result.

    ``buckets``: the vehicle buckets, at least (more where one would hold more than
    ``max_bucket_vehicles`` vehicles, :func:`~glosa_core.analysis.partition.plan_buckets`).
    ``client``: a Dask client to run the tasks on (``None``: in this process, in
    order). ``progress``: where Dask's progress bar goes (``None``: nowhere).
    """
    out = Path(out_dir)
    fixes = out / "fixes"
    work = out / "_work"
    fixes.mkdir(parents=True, exist_ok=True)
    for old in fixes.glob("part-*.parquet"):
        old.unlink()  # an earlier run's buckets must not mix with this one's
    shutil.rmtree(work, ignore_errors=True)
    work.mkdir()
    options = ReplayOptions(
        work_dir=str(work.resolve()),
        fixes_dir=str(fixes.resolve()),
        buckets=buckets,
        config=config if config is not None else AppConfig(),
        aliases=dict(aliases or {}),
        script_start_unix_s=script_start_unix_s,
    )
    sources = [os.fspath(p) for p in logs]  # as given: the rows name them so
    try:
        if client is None:
            splits = [split_file(i, p, options) for i, p in enumerate(sources)]
            plans = plan_buckets(splits, buckets, max_vehicles=max_bucket_vehicles)
            spills = [s.spills for s in splits]
            results = [replay_bucket(plan, spills, options) for plan in plans]
        else:
            splits, plans, results = _on_dask(
                client, sources, options, max_bucket_vehicles, progress
            )
        remove_spills(s.spills for s in splits)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    return _combine(splits, plans, results)


def _on_dask(
    client: Client,
    sources: Sequence[str],
    options: ReplayOptions,
    max_bucket_vehicles: int,
    progress: TextIO | None,
) -> tuple[list[FileSplit], list[BucketPlan], list[BucketResult]]:
    from distributed import progress as dask_progress

    def wait(futures: Sequence[object]) -> None:
        if progress is not None:
            with contextlib.redirect_stdout(progress):
                dask_progress(futures)  # type: ignore[no-untyped-call]

    split_futures = [
        client.submit(split_file, i, p, options, pure=False, key=f"split-{i}")
        for i, p in enumerate(sources)
    ]
    wait(split_futures)
    splits: list[FileSplit] = client.gather(split_futures)  # type: ignore[no-untyped-call]
    # The workers need not keep the splits (every vehicle's extent, every SPaT age) while
    # they replay the buckets: released here, not when this function returns.
    client.cancel(split_futures)  # type: ignore[no-untyped-call]
    del split_futures
    plans = plan_buckets(splits, options.buckets, max_vehicles=max_bucket_vehicles)
    spills = [s.spills for s in splits]
    bucket_futures = [
        client.submit(replay_bucket, plan, spills, options, pure=False) for plan in plans
    ]
    wait(bucket_futures)
    results: list[BucketResult] = client.gather(bucket_futures)  # type: ignore[no-untyped-call]
    return splits, plans, results


def _document(logs: Sequence[str], result: AnalysisResult) -> dict[str, object]:
    s = result.summary
    c = s.counts
    return {
        "logs": list(logs),
        "records": {
            "read_by_kind": dict(sorted(c.read_by_kind.items())),
            "skipped_by_kind": dict(sorted(c.skipped_by_kind.items())),
            "skipped_by_reason": dict(sorted(c.skipped_by_reason.items())),
            "blank_lines": c.blank_lines,
            "late_after_window": result.late_after_window,
        },
        "fixes": s.fixes,
        "vehicles": len(s.vehicles),
        "bsm_without_fix": s.bsm_without_fix,
        "out_of_order_fixes": s.out_of_order_fixes,
        "fixes_by_reason": dict(sorted(s.fixes_by_reason.items())),
        "intersections": {
            "map": sorted(s.map_ids),
            "spat": sorted(s.spat_ids),
            "unusable_maps": s.unusable_maps,
        },
        "approaches": summary_rows(result.accumulator.approaches),
    }


def write_outputs(logs: Sequence[str], result: AnalysisResult, out_dir: Path) -> dict[str, object]:
    """``summary.json`` and ``summary.csv`` into ``out_dir``; the JSON document."""
    document = _document(logs, result)
    (out_dir / "summary.json").write_text(json.dumps(document, indent=1) + "\n", encoding="utf-8")
    rows = document["approaches"]
    assert isinstance(rows, list)
    with open(out_dir / "summary.csv", "w", encoding="utf-8", newline="") as handle:
        write_summary_csv(rows, handle)
    return document


def add_analyze_arguments(parser: argparse.ArgumentParser) -> None:
    """The ``analyze`` options."""
    parser.add_argument("logs", nargs="+", metavar="LOG", help="log file(s), as replay --log")
    parser.add_argument("--out", required=True, metavar="DIR", help="output folder")
    where = parser.add_mutually_exclusive_group()
    where.add_argument(
        "--workers",
        type=int,
        metavar="N",
        help="worker processes of a LocalCluster (default: the cores; 0: no Dask)",
    )
    where.add_argument(
        "--scheduler", metavar="ADDRESS", help="an existing Dask scheduler (tcp://host:8786)"
    )
    parser.add_argument(
        "--partitions",
        type=int,
        metavar="P",
        help=f"vehicle buckets (default {BUCKETS_PER_WORKER} per worker; more where one"
        f" would hold more than {MAX_BUCKET_VEHICLES} vehicles)",
    )
    parser.add_argument("--plot", action="store_true", help="plots in DIR/plots (plot extra)")
    parser.add_argument(
        "--intersection-alias",
        action="append",
        default=[],
        metavar="SPAT_ID=MAP_ID",
        help="read SPaTs of intersection SPAT_ID as of MAP_ID (repeatable)",
    )
    parser.add_argument(
        "--script-start-unix-s",
        type=float,
        default=0.0,
        metavar="T",
        help="UNIX time of offset 0 of KIND,<ms>,<json> script lines (default 0)",
    )
    parser.add_argument(
        "--max-spat-age-s", type=float, default=AppConfig().max_spat_age_s, metavar="S"
    )
    parser.add_argument(
        "--lane-acquire-fixes", type=int, default=AppConfig().lane_acquire_fixes, metavar="N"
    )
    parser.add_argument("--yellow-s", type=float, metavar="S")


def add_analyze_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """``analyze`` and ``analyze-corpus`` in the ``glosa-core`` subcommands."""
    from glosa_core.analysis.corpus import add_corpus_arguments, corpus_main_args

    analyze_parser = sub.add_parser(
        "analyze",
        help="deployment-scale log analysis on Dask: fixes to Parquet, summary per approach"
        " (the analyze extra)",
    )
    add_analyze_arguments(analyze_parser)
    analyze_parser.set_defaults(func=lambda a: run_analyze(a, err=sys.stderr))
    corpus = sub.add_parser(
        "analyze-corpus", help="write a large synthetic log corpus (ODE JSON or script lines)"
    )
    add_corpus_arguments(corpus)
    corpus.set_defaults(func=lambda a: corpus_main_args(a, err=sys.stderr))


def run_analyze(args: argparse.Namespace, *, err: TextIO) -> int:
    """``glosa-core analyze``: 0 on success, 2 for unusable input (message on stderr)."""
    try:
        for path in args.logs:
            with open(path, "rb"):
                pass  # fail early, naming the file
        if args.workers is not None and args.workers < 0:
            raise LogReplayInputError(f"--workers must be >= 0, got {args.workers}")
        if args.partitions is not None and args.partitions < 1:
            raise LogReplayInputError(f"--partitions must be >= 1, got {args.partitions}")
        aliases = dict(parse_alias(a) for a in args.intersection_alias)
        config = AppConfig(
            max_spat_age_s=args.max_spat_age_s,
            yellow_s=args.yellow_s,
            lane_acquire_fixes=args.lane_acquire_fixes,
        )
        out = Path(args.out)
        with contextlib.ExitStack() as stack:
            client, workers = _start(args, stack)
            buckets = args.partitions or BUCKETS_PER_WORKER * max(workers, 1)
            result = analyze(
                args.logs,
                out,
                config=config,
                aliases=aliases,
                buckets=buckets,
                script_start_unix_s=args.script_start_unix_s,
                client=client,
                progress=err if client is not None and err.isatty() else None,
            )
        write_outputs(args.logs, result, out)
        if args.plot:
            from glosa_core.analysis.plot import plot_summary

            for p in plot_summary(result, out / "plots"):
                err.write(f"glosa-core analyze: wrote {p}\n")
    except ImportError as exc:
        err.write(f"glosa-core analyze: needs the analyze extra (dask, pyarrow): {exc}\n")
        return 2
    except (GlosaError, OSError) as exc:
        err.write(f"glosa-core analyze: {exc}\n")
        return 2
    for line in result.summary.lines():
        err.write(f"summary: {line}\n")
    if result.late_after_window:
        err.write(
            f"summary: {result.late_after_window} record(s) still out of order after the"
            " reorder window (their order may differ from the serial replay's)\n"
        )
    err.write(f"summary: wrote {result.rows} fixes to {out / 'fixes'} and {out / 'summary.*'}\n")
    return 0


def _start(args: argparse.Namespace, stack: contextlib.ExitStack) -> tuple[Client | None, int]:
    """The Dask client the arguments ask for (closed by ``stack``) and its worker count."""
    if args.workers == 0:
        return None, 1
    from distributed import Client

    if args.scheduler:
        client = stack.enter_context(Client(args.scheduler))  # type: ignore[no-untyped-call]
        return client, max(len(client.nthreads()), 1)
    workers = args.workers if args.workers is not None else (os.cpu_count() or 1)
    cluster = stack.enter_context(local_cluster(workers))
    return stack.enter_context(Client(cluster)), workers  # type: ignore[no-untyped-call]


@contextlib.contextmanager
def local_cluster(workers: int, *, profiler: bool = False) -> Iterator[LocalCluster]:
    """A LocalCluster of ``workers`` single-threaded worker processes for the analysis,
    with Dask's worker profiler off (``distributed.worker.profile.enabled``; ``profiler``
    turns it on, for the benchmark that measures what it costs).

    The profiler samples the running task's stack every 10 ms and keeps one profile a
    second for the last ``distributed.admin.low-level-log-length`` seconds (1000): a
    worker's memory then grows with how long it has been running (285 against 190 MB
    per worker for a 6 000 s log on this machine), until that history is full
    (``docs/analysis-figures.md``, fifth round). The analysis never reads it; without it a
    worker's memory is its tasks'. A cluster of one's own (``--scheduler``) keeps its
    own setting.
    """
    import dask
    from distributed import LocalCluster

    with (
        dask.config.set({"distributed.worker.profile.enabled": profiler}),
        LocalCluster(  # type: ignore[no-untyped-call]
            n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=":0"
        ) as cluster,
    ):
        yield cluster


def analyze_main(argv: Sequence[str] | None = None) -> int:
    """``python -m glosa_core.analysis.cli``: the same as ``glosa-core analyze``."""
    parser = argparse.ArgumentParser(prog="glosa-core analyze")
    add_analyze_arguments(parser)
    return run_analyze(parser.parse_args(argv), err=sys.stderr)


if __name__ == "__main__":
    raise SystemExit(analyze_main())
