"""The Figure 5 panels as PNGs (matplotlib, Agg): per query range the spatiotemporal (dark) and
border-response (light) bars side by side, on-board only as its own bar, error bars = the spread
column of the table."""
from __future__ import annotations

from pathlib import Path

import numpy as np


from experiments.config import RANGELESS
from experiments.study.tables import LABEL, METRIC
from simulation.files import atomic_path

COLOR = {"onboard": "#7f7f7f", "spatiotemporal": "#1f3b73", "border": "#8fb3e8", "ideal": "#d9a441",
         "oracle": "#3a9e5f"}
FIGURES = {"travel_time": "fig5a_travel_time.png", "safe_travel_time": "fig5a_safe_travel_time.png",
           "success": "fig5b_success_rate.png", "messages": "fig5c_messages.png",
           "transmissions": "fig5c_transmissions.png"}
CAUSES_FIGURE = "fig5b_causes.png"
#: Colours of the causes in the stacked bar (success green, unavoidable grey, estimate red, policy orange).
CAUSE_COLOR = {"success": "#3a9e5f", "no_safe_route": "#9a9a9a", "believed_safe": "#c0392b",
               "knowingly_hot": "#e67e22", "stalled": "#6c5ce7", "no_path": "#2d3436"}
TITLES = {"travel_time": "(a) travel time (arrivals)", "safe_travel_time": "(a') travel time (safe arrivals)",
          "success": "(b) success rate", "messages": "(c) messages passed toward the robot",
          "transmissions": "(c') all radio transmissions"}


def plot(table: list[dict], metric: str, path: Path) -> None:
    """One Figure-5 panel as a PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cats = []
    for t in table:
        if t["range"] not in cats:
            cats.append(t["range"])
    fig, ax = plt.subplots(figsize=(8, 4.2), dpi=110)
    width = 0.38
    seen = set()
    for i, cat in enumerate(cats):
        for t in (x for x in table if x["range"] == cat):
            if t["strategy"] in RANGELESS:
                x = i
            else:
                x = i + (-width / 2 if t["strategy"] == "spatiotemporal" else width / 2)
            if t["mean"] is None:
                continue
            label = None if t["strategy"] in seen else LABEL[t["strategy"]]
            seen.add(t["strategy"])
            ax.bar(x, t["mean"], width, yerr=t["spread"], color=COLOR[t["strategy"]], label=label,
                   capsize=3, edgecolor="black", linewidth=0.5)
    ax.set_xticks(range(len(cats)), [{"onboard": "on-board", "ideal": "ideal", "oracle": "oracle"}.get(c, c) for c in cats])
    ax.set_xlabel("query range (m)")
    ax.set_ylabel(METRIC[metric][0])
    if metric == "success":
        ax.set_ylim(0, 1.05)
    if seen:
        ax.legend(frameon=False)
    ax.set_title(TITLES[metric])
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png")
    plt.close(fig)


def plot_causes(table: list[dict], path: Path) -> None:
    """Stacked bars, one per (strategy, range) category of ``tables.cause_table``: the share of runs
    that ended for each cause."""
    from experiments.episode import CAUSES
    from simulation.fire.figures import pyplot, save

    fig, ax = pyplot().subplots(figsize=(10, 4.2), dpi=110)
    short = {"onboard": "on-board", "spatiotemporal": "ST", "border": "BR", "ideal": "ideal", "oracle": "oracle"}
    labels = [f"{short[t['strategy']]}\n{t['range'] if t['range'] not in RANGELESS else ''}" for t in table]
    bottom = np.zeros(len(table))
    for c in CAUSES:
        share = np.array([t[c] / t["runs"] for t in table])
        ax.bar(range(len(table)), share, 0.8, bottom=bottom, color=CAUSE_COLOR[c], label=c.replace("_", " "),
               edgecolor="black", linewidth=0.3)
        bottom += share
    ax.set_xticks(range(len(table)), labels, fontsize=7)
    ax.set_ylim(0, 1.0)
    ax.set_ylabel("share of runs")
    ax.set_title("(b') why runs ended")
    ax.legend(fontsize=7, ncols=3, loc="upper center", bbox_to_anchor=(0.5, -0.18), frameon=False)
    fig.tight_layout()
    save(fig, path, 110)
