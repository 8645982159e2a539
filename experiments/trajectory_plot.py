"""Pictures of a finished episode: the trajectory over the fire (PNG, matplotlib Agg)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from simulation.fire.figures import draw_fire, pyplot, save


def plot_trajectory(env, fire, trajectory: np.ndarray, path_png: str | Path, threshold_c: float,
                    title: str = "") -> None:
    """Trajectory (columns t, x, y, yaw, temperature) over the fire at the run's last time, with
    the ``threshold_c`` contour, obstacles, fuel beds, start and goal; hot steps in red."""
    t_end = float(trajectory[-1, 0])
    fig, ax = pyplot().subplots(figsize=(6.4, 6.4 * env.depth / env.width + 0.4), dpi=120)
    im = draw_fire(ax, fire, env, t_end, threshold_c, vmax_c=max(300.0, float(fire.frame(min(t_end, fire.t_end)).max())))
    ax.plot(trajectory[:, 1], trajectory[:, 2], color="lime", lw=1.5, label="robot")
    hot = trajectory[:, 4] >= threshold_c
    if hot.any():
        ax.plot(trajectory[hot, 1], trajectory[hot, 2], ".", color="red", ms=2, label=f">= {threshold_c:g} degC")
    ax.plot(*env.start, "o", color="white", ms=6)
    ax.plot(*env.goal, "*", color="white", ms=10)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(title or f"{env.name}, fire at t = {t_end:.0f} s")
    fig.colorbar(im, ax=ax, label="gas temperature (degC)", shrink=0.8)
    ax.legend(loc="lower right", fontsize=7)
    fig.tight_layout()
    save(fig, path_png, 120)
