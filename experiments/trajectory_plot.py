"""Pictures of a finished episode: the trajectory over the fire (PNG, matplotlib Agg)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from simulation.files import atomic_path


def plot_trajectory(env, fire, trajectory: np.ndarray, path_png: str | Path, title: str = "",
                    threshold: float = 70.0) -> None:
    """Trajectory (columns t, x, y, ...) over the fire at the run's last time, with the
    70 degC contour, obstacles, fuel beds, start and goal."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Rectangle

    t_end = float(trajectory[-1, 0])
    grid = fire.frame(min(t_end, fire.t_end))
    x0, y0, x1, y1 = env.bounds
    fig, ax = plt.subplots(figsize=(6.4, 6.4 * env.depth / env.width + 0.4), dpi=120)
    ny, nx = grid.shape
    extent = (fire.origin[0], fire.origin[0] + nx * fire.cell, fire.origin[1], fire.origin[1] + ny * fire.cell)
    im = ax.imshow(grid, origin="lower", extent=extent, cmap="inferno", vmin=20, vmax=max(300.0, float(grid.max())))
    if grid.max() > threshold > grid.min():
        xs = fire.origin[0] + (np.arange(nx) + 0.5) * fire.cell
        ys = fire.origin[1] + (np.arange(ny) + 0.5) * fire.cell
        ax.contour(xs, ys, grid, levels=[threshold], colors="cyan", linewidths=0.8)
    for b in env.fuel_beds:
        bx0, by0, _, _ = b.bounds
        ax.add_patch(Rectangle((bx0, by0), b.sx, b.sy, fill=False, ec="orange", lw=0.5, ls="--"))
    for o in env.obstacles:
        bx0, by0, _, _ = o.bounds
        ax.add_patch(Rectangle((bx0, by0), o.sx, o.sy, fc="0.6", ec="white", lw=0.5))
    temps = trajectory[:, 4]
    ax.plot(trajectory[:, 1], trajectory[:, 2], color="lime", lw=1.5, label="robot")
    hot = temps >= threshold
    if hot.any():
        ax.plot(trajectory[hot, 1], trajectory[hot, 2], ".", color="red", ms=2, label=f">= {threshold:g} degC")
    ax.plot(*env.start, "o", color="white", ms=6)
    ax.plot(*env.goal, "*", color="white", ms=10)
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(title or f"{env.name}, fire at t = {t_end:.0f} s")
    fig.colorbar(im, ax=ax, label="gas temperature (degC)", shrink=0.8)
    ax.legend(loc="lower right", fontsize=7)
    fig.tight_layout()
    with atomic_path(path_png) as tmp:
        fig.savefig(tmp, format="png")
    plt.close(fig)
