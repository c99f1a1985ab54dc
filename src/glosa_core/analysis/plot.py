"""Plots of an analysis summary (matplotlib, the ``plot`` extra; I/O)."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from glosa_core.analysis.summary import ApproachKey, ApproachStats

if TYPE_CHECKING:
    from glosa_core.analysis.cli import AnalysisResult

__all__ = ["plot_summary"]


def _label(key: ApproachKey) -> str:
    return "none" if key[0] is None else f"{key[0]}/{'-' if key[1] is None else key[1]}"


def plot_summary(result: AnalysisResult, folder: Path) -> list[Path]:
    """``reasons.png`` (share of fixes per reason, per approach), ``warnings.png``
    (warning and advice shares) and ``ttg_error.png`` (time-to-green error histogram)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    folder.mkdir(parents=True, exist_ok=True)
    approaches: dict[ApproachKey, ApproachStats] = result.accumulator.approaches
    keys = sorted(approaches, key=lambda k: (k[0] or -1, k[1] or -1))
    labels = [_label(k) for k in keys]
    reasons = sorted({r for s in approaches.values() for r in s.by_reason})
    written = []

    fig, ax = plt.subplots(figsize=(max(6.0, 0.5 * len(keys) + 2), 4.5))
    bottom = [0.0] * len(keys)
    for reason in reasons:
        shares = [approaches[k].by_reason.get(reason, 0) / approaches[k].fixes for k in keys]
        ax.bar(labels, shares, bottom=bottom, label=reason)
        bottom = [b + s for b, s in zip(bottom, shares, strict=True)]
    ax.set_ylabel("share of fixes")
    ax.set_xlabel("intersection/lane")
    ax.legend(fontsize="small", loc="upper left", bbox_to_anchor=(1.0, 1.0))
    ax.tick_params(axis="x", rotation=90)
    fig.tight_layout()
    written.append(folder / "reasons.png")
    fig.savefig(written[-1], dpi=100)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(max(6.0, 0.5 * len(keys) + 2), 4.0))
    x = range(len(keys))
    ax.bar(
        [i - 0.2 for i in x],
        [approaches[k].warning_fixes / approaches[k].fixes for k in keys],
        width=0.4,
        label="warning",
    )
    ax.bar(
        [i + 0.2 for i in x],
        [approaches[k].advice_fixes / approaches[k].fixes for k in keys],
        width=0.4,
        label="advice (state 1-3)",
    )
    ax.set_xticks(list(x), labels, rotation=90)
    ax.set_ylabel("share of fixes")
    ax.legend()
    fig.tight_layout()
    written.append(folder / "warnings.png")
    fig.savefig(written[-1], dpi=100)
    plt.close(fig)

    errors: dict[int, int] = {}
    for s in approaches.values():
        for e, n in s.ttg_error_ms.items():
            errors[e] = errors.get(e, 0) + n
    fig, ax = plt.subplots(figsize=(6.0, 4.0))
    if errors:
        values = sorted(errors)
        ax.hist([v / 1000.0 for v in values], bins=50, weights=[errors[v] for v in values])
    ax.set_xlabel("time-to-green error, predicted - actual (s)")
    ax.set_ylabel("fixes")
    fig.tight_layout()
    written.append(folder / "ttg_error.png")
    fig.savefig(written[-1], dpi=100)
    plt.close(fig)
    return written
