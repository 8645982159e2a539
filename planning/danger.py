"""The danger estimate: temperature (degC) at any point from the readings the robot holds.

Sensors are discs: a mote reading covers ``mote_radius`` (10 m) around its mote, a remembered
on-board reading ``onboard_radius`` (1 m) around its site. The temperature at a point is the mean
of the values of the sensors covering it that have a value (SPEC sections 2 and 4):

- a mote with a reading (finite temperature) contributes it;
- a missing mote (the caller's ``missing`` mask: to be planned as dangerous) contributes
  ``missing_temperature`` (150 degC by default), whatever its last reading, so a point covered
  only by missing motes takes exactly that value and one covered by missing and live motes the
  mean of both (pessimistic, as the paper says);
- a mote never heard (temperature NaN) and not missing contributes nothing;
- a point no valued sensor covers is unknown and planned as ``ambient`` (20 degC).

On-board memory: the 16 ring sensors move with the robot, so their readings are remembered on a
fixed lattice of virtual sensor sites (spacing ``spacing``, 0.5 m by default: finer than the ring's
0.39 m sensor spacing would not add information, coarser would misplace readings by more than
0.35 m). Each ring reading is stored at its nearest site; a site holds its latest reading (the
mean when several readings of one instant land on it) and then acts like a sensor of radius 1 m
at the site. Sites are created only when first observed, so the sensor count grows with the
distance driven, not with the arena.
"""
from __future__ import annotations

import numpy as np


class OnboardMemory:
    """Latest ring reading per lattice site. Units: m, degC, s."""

    def __init__(self, origin=(0.0, 0.0), spacing: float = 0.5):
        if not spacing > 0:
            raise ValueError(f"onboard spacing must be positive, got {spacing}")
        self.origin = np.asarray(origin, float).reshape(2)
        self.spacing = float(spacing)
        self._index: dict[tuple[int, int], int] = {}
        self.sites = np.zeros((0, 2))
        self.temps = np.zeros(0)
        self.times = np.zeros(0)

    def __len__(self) -> int:
        return len(self.temps)

    def add(self, positions, temps, t: float) -> np.ndarray:
        """Store readings taken at time ``t`` (s) at ``positions`` ((K, 2) m); return the indices of
        sites created by this call. A site already holding a later reading keeps it."""
        pos = np.asarray(positions, float).reshape(-1, 2)
        val = np.asarray(temps, float).reshape(-1)
        if len(pos) != len(val):
            raise ValueError(f"{len(pos)} positions but {len(val)} temperatures")
        ok = np.isfinite(val) & np.isfinite(pos).all(axis=1)
        pos, val = pos[ok], val[ok]
        if len(pos) == 0:
            return np.zeros(0, np.int64)
        ij = np.rint((pos - self.origin) / self.spacing).astype(np.int64)
        # the readings per site, sites in (i, j) order (each site's readings summed in reading
        # order, as np.bincount sums them)
        sums: dict[tuple[int, int], list[float]] = {}
        for key, v in zip(map(tuple, ij.tolist()), val.tolist()):
            acc = sums.get(key)
            if acc is None:
                sums[key] = [0.0 + v, 1.0]
            else:
                acc[0] += v
                acc[1] += 1.0
        keys = sorted(sums)
        n0 = len(self.temps)
        idx, fresh = [], []
        for key in keys:
            i = self._index.get(key)
            if i is None:
                i = self._index[key] = n0 + len(fresh)
                fresh.append(key)
            idx.append(i)
        n_new = len(fresh)
        if n_new:
            self.sites = np.vstack([self.sites, self.origin + np.array(fresh, np.int64).reshape(-1, 2) * self.spacing])
            self.temps = np.concatenate([self.temps, np.full(n_new, np.nan)])
            self.times = np.concatenate([self.times, np.full(n_new, -np.inf)])
        times, temps = self.times, self.temps
        for key, i in zip(keys, idx):
            if times[i] <= t:
                total, count = sums[key]
                temps[i] = total / count
                times[i] = t
        return np.arange(n0, n0 + n_new)


def sensor_values(temps, missing, missing_temperature: float) -> tuple[np.ndarray, np.ndarray]:
    """(value, has) per mote from its latest reading ``temps`` (degC, NaN = never heard) and the
    boolean ``missing`` mask: ``missing_temperature`` where missing, else the reading; has =
    False for a mote never heard and not missing. ValueError on a non-boolean mask."""
    temps = np.asarray(temps, float).reshape(-1)
    missing = np.asarray(missing).reshape(-1)
    if len(temps) != len(missing):
        raise ValueError(f"{len(temps)} temperatures but {len(missing)} missing flags")
    if missing.dtype != bool:
        raise ValueError(f"the missing mask must be boolean, got dtype {missing.dtype}")
    known = ~missing & np.isfinite(temps)
    value = np.where(known, temps, np.where(missing, float(missing_temperature), 0.0))
    return value, known | missing


def point_temperatures(points, sensor_xy, sensor_r, value, has, ambient: float) -> np.ndarray:
    """Reference estimate at (P, 2) points (degC): mean of covering valued sensors, else ambient.

    A sensor covers a point when their squared distance is <= radius**2 (m). Chunked, dense.
    """
    pts = np.asarray(points, float).reshape(-1, 2)
    xy = np.asarray(sensor_xy, float).reshape(-1, 2)[has]
    r2 = (np.asarray(sensor_r, float).reshape(-1)[has]) ** 2
    v = np.asarray(value, float).reshape(-1)[has]
    out = np.full(len(pts), float(ambient))
    if len(xy) == 0:
        return out
    step = max(1, 2_000_000 // max(len(xy), 1))
    for s in range(0, len(pts), step):
        p = pts[s:s + step]
        d2 = (p[:, None, 0] - xy[None, :, 0]) ** 2 + (p[:, None, 1] - xy[None, :, 1]) ** 2
        cover = d2 <= r2[None, :]
        n = cover.sum(axis=1)
        tot = cover @ v
        out[s:s + step] = np.where(n > 0, tot / np.maximum(n, 1), ambient)
    return out
