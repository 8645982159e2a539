"""Per-environment fire figures (calibration criteria of the fire model), from a FireField.

Definitions (``threshold_c``, the danger threshold: 70 degC in SPEC section 4; the key names say 70):
- ``frac_above_70_at_400s``: share of the arena's cells above 70 degC at 400 s (robot start).
- ``max_hot_components`` / ``split_time_s``: connected parts (8-connected, at least
  ``min_part_m2``) of the region above 70 degC; the fire has split when there are two or more.
- ``branches_died``: parts of the burning region (cells flaming, merged within 1 m) that went
  out, with no flaming cell within ``reach_m`` of them one check later, while the fire still
  burned elsewhere: a branch that burnt out while others spread.
- ``diagonal_*``: the straight start-goal segment (201 points) above 70 degC anywhere, checked
  every stored frame between 400 s and 1000 s.
"""
from __future__ import annotations

import numpy as np
from scipy import ndimage

EIGHT = np.ones((3, 3), bool)


def _parts(mask: np.ndarray, min_cells: int) -> tuple[np.ndarray, int]:
    lab, n = ndimage.label(mask, structure=EIGHT)
    if n == 0:
        return lab, 0
    sizes = np.bincount(lab.ravel())[1:]
    keep = np.flatnonzero(sizes >= min_cells) + 1
    return lab, len(keep)


def _branches_died(field, min_cells: int, merge: int, grow: int, window_s: float) -> int:
    """Branches (parts of the cells flaming within one window) with nothing flaming near them in
    the next window, while something still flames elsewhere."""
    died = 0
    prev = None
    for t0 in np.arange(0.0, field.t_end, window_s):
        t1 = t0 + window_s
        active = (field.t_ignite < t1) & (field.t_burnout > t0)
        if prev is not None and prev.any() and active.any():
            lab, _ = ndimage.label(ndimage.binary_dilation(prev, EIGHT, iterations=merge), structure=EIGHT)
            ids, counts = np.unique(lab[prev], return_counts=True)
            big = set(ids[counts >= min_cells].tolist())
            near = ndimage.binary_dilation(active, EIGHT, iterations=grow)
            died += len(big - set(np.unique(lab[near & prev]).tolist()))
        prev = active
    return died


def fire_metrics(field, env, threshold_c: float, check_every_s: float = 10.0,
                 min_part_m2: float = 4.0, reach_m: float = 2.0, window_s: float = 30.0, t_start: float = 400.0,
                 t_block_end: float = 1000.0) -> dict:
    """The figures above as one flat dict (floats, ints, bools, None when not applicable)."""
    cell_area = field.cell**2
    min_cells = max(1, int(round(min_part_m2 / cell_area)))
    step = max(1, int(round(check_every_s / field.dt)))
    frames = range(0, len(field.times), step)

    out: dict = {"env": env.name, "t_end_s": field.t_end, "cell_m": field.cell}
    t0 = min(t_start, field.t_end)
    f400 = field.frame(t0)
    out["frac_above_70_at_400s"] = float((f400 > threshold_c).mean())
    out["max_temp_at_400s_c"] = float(f400.max())

    max_frac, t_max_frac, max_parts, split_time = 0.0, None, 0, None
    merge = int(np.ceil(1.0 / field.cell))
    grow = int(np.ceil(reach_m / field.cell))
    for k in frames:
        t = float(field.times[k])
        hot = field.stored(k) > threshold_c
        frac = float(hot.mean())
        if frac > max_frac:
            max_frac, t_max_frac = frac, t
        _, n = _parts(hot, min_cells)
        max_parts = max(max_parts, n)
        if n >= 2 and split_time is None:
            split_time = t
    died = _branches_died(field, min_cells, merge, grow, window_s)
    out["max_frac_above_70"] = max_frac
    out["time_of_max_frac_s"] = t_max_frac
    out["max_hot_components"] = int(max_parts)
    out["split_time_s"] = split_time
    out["branches_died"] = int(died)
    out["split"] = split_time is not None
    out["partly_burnt_out"] = died > 0
    out["split_or_partly_burnt_out"] = out["split"] or out["partly_burnt_out"]

    ignited = np.isfinite(field.t_ignite)
    out["burnt_fraction_end"] = field.burnt_fraction(field.t_end)
    still = field.burning(field.t_end).any()
    out["extinct_time_s"] = None if still or not ignited.any() else float(field.t_burnout[ignited].max())

    pts = np.linspace(env.start, env.goal, 201)
    s = field.sampler(pts, clamp=True)
    first, blocked_time = None, 0.0
    ts = field.times[(field.times >= t0) & (field.times <= min(t_block_end, field.t_end))]
    for t in ts:
        if s(float(t)).max() > threshold_c:
            blocked_time += field.dt
            if first is None:
                first = float(t)
    out["diagonal_blocked_400_1000"] = first is not None
    out["diagonal_first_blocked_s"] = first
    out["diagonal_blocked_time_s"] = blocked_time
    out["max_temp_c"] = field.max_temp()
    return out
