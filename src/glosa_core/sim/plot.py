"""Figures like the paper's Figures 10-14 (needs the optional ``plot`` extra: matplotlib).

One PNG per scenario, three panels over time: distance to the intersection with the
signal state as red, yellow and green markers on the curve; speed (km/h, with the advised
band for GLOSA); and the algorithm state (the warning for RLVW, the approach state 1-4
for GLOSA) as coloured markers. Rendered with the Agg backend, so no display is needed.
"""

from __future__ import annotations

from pathlib import Path
from typing import Final

from glosa_core.glosa import ApproachState
from glosa_core.signal import SignalColor
from glosa_core.sim.scenarios import Application, ScenarioRun

__all__ = ["plot_run"]

_LIGHT_COLORS: Final = {
    SignalColor.GREEN: "#2ca02c",
    SignalColor.YELLOW: "#e6b800",
    SignalColor.RED: "#d62728",
}
_STATE_COLORS: Final = {
    ApproachState.WAITING_FOR_GREEN: "#1f77b4",
    ApproachState.RLVW: "#d62728",
    ApproachState.SPEED_ADVISORY: "#2ca02c",
    ApproachState.NO_RECOMMENDATION: "#7f7f7f",
}
_KMH: Final = 3.6


def plot_run(run: ScenarioRun, path: str | Path) -> Path:
    """Render one run to a PNG at ``path`` and return the path.

    Raises
    ------
    ModuleNotFoundError
        If matplotlib is not installed (``pip install 'glosa-core[plot]'``).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    sc = run.scenario
    steps = run.steps
    t = [s.t_s for s in steps]
    fig, (ax_d, ax_v, ax_s) = plt.subplots(
        3, 1, figsize=(9.0, 8.0), sharex=True, gridspec_kw={"height_ratios": [3, 2, 1.3]}
    )
    fig.suptitle(f"{sc.title}: {sc.application.value.upper()} on the example intersection")

    ax_d.plot(t, [s.distance_m for s in steps], color="0.6", linewidth=1.0, zorder=1)
    for color, hex_color in _LIGHT_COLORS.items():
        pts = [(s.t_s, s.distance_m) for s in steps if s.light is color]
        if pts:
            ax_d.scatter(
                [p[0] for p in pts],
                [p[1] for p in pts],
                s=14,
                color=hex_color,
                label=f"light {color.value}",
                zorder=2,
            )
    ax_d.axhline(0.0, color="k", linewidth=0.8, linestyle="--")
    ax_d.text(t[-1], 0.0, " stop line", va="bottom", ha="right", fontsize=8)
    ax_d.set_ylabel("distance to\nintersection (m)")
    ax_d.legend(loc="upper right", fontsize=8)
    ax_d.grid(True, alpha=0.3)

    ax_v.plot(t, [s.speed_mps * _KMH for s in steps], color="k", label="speed")
    if sc.application is Application.GLOSA:
        lo = [
            None if s.evaluation.min_speed_mps is None else s.evaluation.min_speed_mps * _KMH
            for s in steps
        ]
        hi = [
            None if s.evaluation.max_speed_mps is None else s.evaluation.max_speed_mps * _KMH
            for s in steps
        ]
        ax_v.plot(
            t,
            [float("nan") if x is None else x for x in lo],
            color="#1f77b4",
            linestyle="--",
            label="advised min",
        )
        ax_v.plot(
            t,
            [float("nan") if x is None else x for x in hi],
            color="#ff7f0e",
            linestyle="--",
            label="advised max",
        )
    ax_v.set_ylabel("speed (km/h)")
    ax_v.legend(loc="best", fontsize=8)
    ax_v.grid(True, alpha=0.3)

    if sc.application is Application.RLVW:
        on = [s for s in steps if s.evaluation.warning]
        off = [s for s in steps if not s.evaluation.warning]
        ax_s.scatter(
            [s.t_s for s in off], [0] * len(off), s=10, color="#2ca02c", label="no warning"
        )
        ax_s.scatter([s.t_s for s in on], [1] * len(on), s=10, color="#d62728", label="warning")
        ax_s.set_yticks([0, 1], ["off", "ON"])
        ax_s.set_ylim(-0.5, 2.0)  # room above for the legend
        ax_s.set_ylabel("RLVW")
    else:
        for state, hex_color in _STATE_COLORS.items():
            times = [s.t_s for s in steps if s.evaluation.approach_state is state]
            if times:
                ax_s.scatter(
                    times,
                    [int(state)] * len(times),
                    s=10,
                    color=hex_color,
                    label=state.name.replace("_", " ").lower(),
                )
        ax_s.set_yticks([1, 2, 3, 4])
        ax_s.set_ylim(0.5, 5.5)  # room above for the legend
        ax_s.set_ylabel("approach\nstate")
    ax_s.legend(loc="upper left", fontsize=7, ncol=4)
    ax_s.grid(True, alpha=0.3)
    ax_s.set_xlabel("time (s)")

    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    plt.close(fig)
    return out
