"""Pictures of a FireField like the paper's Figure 4: colour map, the danger contour, fuel beds,
obstacles (matplotlib, Agg). ``draw_fire`` is the one drawing every fire picture shares."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from simulation.files import atomic_path

DEFAULT_TIMES_S = (200.0, 400.0, 700.0, 1000.0, 1500.0, 2000.0)


def pyplot():
    """matplotlib's pyplot on the Agg (file-only) backend."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def draw_fire(ax, field, env, t: float, threshold_c: float, vmax_c: float = 600.0, lw: float = 0.8):
    """Draw the field at time t (s) with its ``threshold_c`` contour (cyan), the fuel beds and hot
    zones (dashed) and the obstacles (grey) on ``ax``; returns the image (for a colour bar)."""
    from matplotlib.patches import Rectangle

    T = field.frame(min(max(t, 0.0), field.t_end))
    x0, y0 = field.origin
    ext = (x0, x0 + field.nx * field.cell, y0, y0 + field.ny * field.cell)
    im = ax.imshow(T, origin="lower", extent=ext, cmap="inferno", vmin=field.ambient_c,
                   vmax=max(vmax_c, field.ambient_c + 1.0), interpolation="nearest")
    if T.max() > threshold_c > T.min():
        X, Y = field.cell_centres()
        ax.contour(X, Y, T, levels=[threshold_c], colors="cyan", linewidths=lw)
    for r in (*env.fuel_beds, *env.hot_zones):
        bx0, by0, bx1, by1 = r.bounds
        ax.add_patch(Rectangle((bx0, by0), bx1 - bx0, by1 - by0, fill=False, ec="lime", lw=0.7 * lw, ls="--"))
    for o in env.obstacles:
        bx0, by0, bx1, by1 = o.bounds
        ax.add_patch(Rectangle((bx0, by0), bx1 - bx0, by1 - by0, fc="0.6", ec="white", lw=lw))
    ax.set_xlim(env.bounds[0], env.bounds[2])
    ax.set_ylim(env.bounds[1], env.bounds[3])
    return im


def save(fig, path: str | Path, dpi: int) -> Path:
    """Write ``fig`` as a PNG atomically and close it."""
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=dpi, format="png")
    pyplot().close(fig)
    return Path(path)


def snapshot(field, env, t: float, path: str | Path, threshold_c: float, vmax_c: float = 600.0,
             dpi: int = 110) -> Path:
    """Write one PNG of the temperature at time t (s) to ``path``; returns the path."""
    fig, ax = pyplot().subplots(figsize=(5.6, 4.8))
    im = draw_fire(ax, field, env, t, threshold_c, vmax_c)
    ax.plot(*zip(env.start, env.goal), color="white", lw=0.5, ls=":")
    ax.plot(*env.start, "o", color="deepskyblue", ms=5)
    ax.plot(*env.goal, "*", color="deepskyblue", ms=8)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(f"{env.name}  t = {t:.0f} s  (cyan: {threshold_c:g} degC)")
    fig.colorbar(im, ax=ax, label="temperature at 0.3 m (degC)")
    fig.tight_layout()
    return save(fig, path, dpi)


def snapshots(field, env, out_dir: str | Path, threshold_c: float, times=DEFAULT_TIMES_S) -> list[Path]:
    """One PNG per time (clipped to the field's span) in ``out_dir``: ``<env>-t<sec>.png``."""
    out = Path(out_dir)
    return [snapshot(field, env, float(t), out / f"{env.name}-t{int(round(t)):04d}.png", threshold_c)
            for t in times if 0.0 <= t <= field.t_end]


def montage(field, env, path: str | Path, threshold_c: float, times=DEFAULT_TIMES_S, vmax_c: float = 600.0) -> Path:
    """All snapshot times side by side in one PNG (3 per row)."""
    times = [t for t in times if 0.0 <= t <= field.t_end]
    cols = 3
    rows = int(np.ceil(len(times) / cols))
    fig, axes = pyplot().subplots(rows, cols, figsize=(4 * cols, 4 * rows), squeeze=False)
    for ax, t in zip(axes.ravel(), times):
        draw_fire(ax, field, env, t, threshold_c, vmax_c, lw=0.6)
        ax.set_title(f"t = {t:.0f} s", fontsize=9)
        ax.set_xticks([])
        ax.set_yticks([])
    for ax in axes.ravel()[len(times):]:
        ax.axis("off")
    fig.suptitle(env.name)
    fig.tight_layout()
    return save(fig, path, 90)
