"""Which sensor discs may cover which points, by lookups in uniform grids: candidate (point,
sensor) pairs holding every pair within a reach (m), for sensors at fixed places (motes) and for
sensors on a lattice that fills in over time (the remembered ring sites). Candidates are a
superset: the caller applies the exact rule (``planning.weights.point_means`` does)."""
from __future__ import annotations

import numpy as np

#: cells and lattice offsets are widened by this fraction of the reach, far above the rounding
#: of the coordinates' arithmetic, so no pair within reach is missed
_SLACK = 1e-6
#: the site lattice's index grows by at least this many places on every side
_GROW = 64
#: at most this many grid cells (motes) or indexed lattice places (sites); beyond, coarser cells
#: (motes) or a direct test of every site (sites, for a lattice spread far wider than an arena)
_MAX_CELLS = 1 << 22


class PointGrid:
    """Fixed centres (N, 2) m in square cells of side just over ``reach`` (m): the centres within
    ``reach`` of a point are among those of the 3 x 3 cells around the point's cell."""

    def __init__(self, centres, reach: float):
        c = np.asarray(centres, float).reshape(-1, 2)
        if not reach > 0:
            raise ValueError(f"reach must be positive, got {reach}")
        lo, hi = (c.min(axis=0), c.max(axis=0)) if len(c) else (np.zeros(2), np.zeros(2))
        span = hi - lo + 2 * float(reach)
        self.cell = max(float(reach) * (1 + _SLACK), float(np.sqrt(span[0] * span[1] / _MAX_CELLS)))  # >= reach
        self.origin = lo - self.cell
        top = hi + self.cell
        nx, ny = (np.floor((top - self.origin) / self.cell).astype(np.int64) + 1).tolist()
        self.shape = (nx, ny)
        ix, iy = np.floor((c - self.origin) / self.cell).astype(np.int64).T
        # every centre in the 3 x 3 cells around its own: (cell, centre) entries by cell, then centre
        d = np.array([-1, 0, 1])
        cx = (ix[:, None, None] + d[None, :, None]) + 0 * d[None, None, :]
        cy = (iy[:, None, None] + 0 * d[None, :, None]) + d[None, None, :]
        ok = (cx >= 0) & (cx < nx) & (cy >= 0) & (cy < ny)
        centre = np.broadcast_to(np.arange(len(c))[:, None, None], ok.shape)[ok]
        cell = (cx * ny + cy)[ok]
        order = np.lexsort((centre, cell))
        cell, centre = cell[order], centre[order]
        count = np.bincount(cell, minlength=nx * ny)
        width = max(int(count.max()) if len(count) else 0, 1)
        self._table = np.full((nx * ny, width), -1, np.int64)
        self._table[cell, np.arange(len(cell)) - np.repeat(np.cumsum(count) - count, count)] = centre

    def pairs(self, points) -> tuple[np.ndarray, np.ndarray]:
        """(point, centre) index arrays holding every pair within reach (a point off the grid
        looks in the nearest cell: no centre is within its reach, a few more candidates)."""
        pts = np.asarray(points, float).reshape(-1, 2)
        nx, ny = self.shape
        q = np.floor((pts - self.origin) / self.cell)
        rows = np.minimum(np.maximum(q[:, 0], 0), nx - 1) * ny + np.minimum(np.maximum(q[:, 1], 0), ny - 1)
        cand = self._table.take(rows.astype(np.int64), axis=0)
        i, j = (cand >= 0).nonzero()
        return i, cand[i, j]


class LatticeIndex:
    """Sites at origin + (i, j) * spacing (m), ids in the order ``add`` receives them (as
    ``planning.danger.OnboardMemory`` creates them): the sites within ``reach`` (m) of a point are
    looked up among the lattice places around it."""

    def __init__(self, origin, spacing: float, reach: float):
        if not (spacing > 0 and reach > 0):
            raise ValueError(f"spacing and reach must be positive, got {spacing} and {reach}")
        self.origin = np.asarray(origin, float).reshape(2)
        self.spacing = float(spacing)
        rr = float(reach) / self.spacing * (1 + _SLACK)  # reach in lattice steps
        w = int(np.ceil(rr + 0.5))
        d = np.arange(-w, w + 1)
        di, dj = np.repeat(d, len(d)), np.tile(d, len(d))
        gap_i, gap_j = np.maximum(np.abs(di) - 0.5, 0.0), np.maximum(np.abs(dj) - 0.5, 0.0)
        keep = gap_i * gap_i + gap_j * gap_j <= rr * rr  # the nearest place is at most half a step off
        self._off_i, self._off_j = di[keep], dj[keep]
        self._w = w
        self._off = np.zeros(0, np.int64)  # flat offsets in the index
        self._reach = float(reach) * (1 + _SLACK)
        self._lo = np.zeros(2, np.int64)
        self._ids = np.full((0, 0), -1, np.int32)
        self._sites: np.ndarray | None = None  # every site, once the lattice is too wide to index
        self.n = 0

    def add(self, sites) -> None:
        """Index the next sites ((K, 2) m, on the lattice)."""
        s = np.asarray(sites, float).reshape(-1, 2)
        if len(s) == 0:
            return
        if self._sites is not None:
            self._sites = np.vstack([self._sites, s])
            self.n += len(s)
            return
        ij = np.rint((s - self.origin) / self.spacing).astype(np.int64)
        lo, hi = self._lo, self._lo + np.array(self._ids.shape)  # hi exclusive
        need_lo, need_hi = ij.min(axis=0) - 2 * self._w, ij.max(axis=0) + 1 + 2 * self._w
        if self._ids.size == 0 or (need_lo < lo).any() or (need_hi > hi).any():
            # sites stay 2 w places inside the border, so a lookup clamped to w places inside
            # misses none of the sites around a point off the index (there are none)
            new_lo = (np.minimum(need_lo, lo) if self._ids.size else need_lo) - _GROW
            new_hi = (np.maximum(need_hi, hi) if self._ids.size else need_hi) + _GROW
            if np.prod((new_hi - new_lo).astype(float)) > _MAX_CELLS:
                self._sites = np.vstack([self.sites_so_far(), s])
                self._ids = np.full((0, 0), -1, np.int32)
                self.n += len(s)
                return
            grown = np.full(tuple((new_hi - new_lo).tolist()), -1, np.int32)
            if self._ids.size:
                a = lo - new_lo
                grown[a[0]:a[0] + self._ids.shape[0], a[1]:a[1] + self._ids.shape[1]] = self._ids
            self._ids, self._lo = grown, new_lo
            self._off = self._off_i * grown.shape[1] + self._off_j
        self._ids[ij[:, 0] - self._lo[0], ij[:, 1] - self._lo[1]] = np.arange(self.n, self.n + len(ij))
        self.n += len(ij)

    def pairs(self, points) -> tuple[np.ndarray, np.ndarray]:
        """(point, site) index arrays holding every pair within reach."""
        pts = np.asarray(points, float).reshape(-1, 2)
        if self.n == 0 or len(pts) == 0:
            return np.zeros(0, np.int64), np.zeros(0, np.int64)
        if self._sites is not None:
            d2 = (pts[:, 0, None] - self._sites[None, :, 0]) ** 2 + (pts[:, 1, None] - self._sites[None, :, 1]) ** 2
            i, k = (d2 <= self._reach * self._reach).nonzero()
            return i, k
        near = np.rint((pts - self.origin) / self.spacing) - self._lo
        nx, ny = self._ids.shape
        w = self._w
        flat = (np.minimum(np.maximum(near[:, 0], w), nx - 1 - w) * ny
                + np.minimum(np.maximum(near[:, 1], w), ny - 1 - w)).astype(np.int64)
        ids = self._ids.ravel().take(flat[:, None] + self._off[None, :])
        i, j = (ids >= 0).nonzero()
        return i, ids[i, j].astype(np.int64)

    def sites_so_far(self) -> np.ndarray:
        """(n, 2) m: the indexed sites, by id (from the index)."""
        ids = self._ids.ravel()
        at = (ids >= 0).nonzero()[0]
        out = np.zeros((self.n, 2))
        if len(at):
            i, j = np.divmod(at, self._ids.shape[1])
            out[ids[at]] = self.origin + np.column_stack([i + self._lo[0], j + self._lo[1]]) * self.spacing
        return out
