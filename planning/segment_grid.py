"""A uniform grid over segments' bounding boxes: which segments may meet a small box, in time
proportional to the answer rather than to the roadmap."""
from __future__ import annotations

import numpy as np

#: at most this many grid cells, whatever the segments' spread (m)
_MAX_CELLS = 1 << 20


class SegmentGrid:
    """Segments a[i] -> b[i] ((E, 2) m) bucketed by the grid cells their bounding boxes overlap.

    The cell side (m) is the 75th percentile of the boxes' larger sides (at least ``min_cell``), so
    most segments fall in at most four cells; a roadmap of long edges gets a coarse grid and a
    query then returns most edges, as a plain scan would.
    """

    def __init__(self, a, b, min_cell: float = 0.5):
        a = np.asarray(a, float).reshape(-1, 2)
        b = np.asarray(b, float).reshape(-1, 2)
        self.lo = np.minimum(a, b)
        self.hi = np.maximum(a, b)
        self._ax, self._ay = a[:, 0].copy(), a[:, 1].copy()
        self._dx, self._dy = b[:, 0] - a[:, 0], b[:, 1] - a[:, 1]
        self._dd = np.maximum(self._dx * self._dx + self._dy * self._dy, 1e-300)
        n = len(a)
        if n == 0:
            self.origin, self.cell, self.shape = np.zeros(2), 1.0, (1, 1)
            self._ptr, self._seg = np.zeros(2, np.int64), np.zeros(0, np.int64)
            return
        self.origin = self.lo.min(axis=0)
        extent = np.maximum(self.hi.max(axis=0) - self.origin, 1e-9)
        cell = max(float(np.percentile((self.hi - self.lo).max(axis=1), 75)), float(min_cell))
        cell = max(cell, float(np.sqrt(extent[0] * extent[1] / _MAX_CELLS)))
        self.cell = cell
        nx, ny = (np.floor(extent / cell).astype(np.int64) + 1).tolist()
        self.shape = (nx, ny)
        i0, j0 = self._index(self.lo).T
        i1, j1 = self._index(self.hi).T
        wx, wy = i1 - i0 + 1, j1 - j0 + 1
        counts = wx * wy
        seg = np.repeat(np.arange(n), counts)
        local = np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts)
        ci = np.repeat(i0, counts) + local // np.repeat(wy, counts)
        cj = np.repeat(j0, counts) + local % np.repeat(wy, counts)
        key = ci * ny + cj
        order = np.argsort(key, kind="stable")
        self._seg = seg[order]
        self._ptr = np.zeros(nx * ny + 1, np.int64)
        np.cumsum(np.bincount(key, minlength=nx * ny), out=self._ptr[1:])

    def _index(self, xy: np.ndarray) -> np.ndarray:
        ij = np.floor((xy - self.origin) / self.cell).astype(np.int64)
        return np.minimum(np.maximum(ij, 0), np.array(self.shape) - 1)

    def _candidates(self, lo: np.ndarray, hi: np.ndarray) -> np.ndarray | None:
        """Segments in the cells the box [lo, hi] meets (a superset), or None for all."""
        (i0, j0), (i1, j1) = self._index(lo), self._index(hi)
        ny = self.shape[1]
        rows = np.arange(i0, i1 + 1) * ny
        start, stop = self._ptr[rows + j0], self._ptr[rows + j1 + 1]
        counts = stop - start
        if 2 * counts.sum() > len(self.lo):  # a coarse grid: scanning all is cheaper
            return None
        idx = np.repeat(start - np.cumsum(counts) + counts, counts) + np.arange(counts.sum())
        mark = np.zeros(len(self.lo), bool)
        mark[self._seg[idx]] = True
        return np.flatnonzero(mark)

    def query(self, lo, hi) -> np.ndarray:
        """Sorted indices of the segments whose bounding boxes meet the box [lo, hi] ((2,) m)."""
        lo = np.asarray(lo, float).reshape(2)
        hi = np.asarray(hi, float).reshape(2)
        if len(self._seg) == 0 or (hi < self.origin).any():
            return np.zeros(0, np.int64)
        seg = self._candidates(lo, hi)
        s_lo, s_hi = (self.lo, self.hi) if seg is None else (self.lo[seg], self.hi[seg])
        meet = (s_lo[:, 0] <= hi[0]) & (s_hi[:, 0] >= lo[0]) & (s_lo[:, 1] <= hi[1]) & (s_hi[:, 1] >= lo[1])
        return np.flatnonzero(meet) if seg is None else seg[meet]

    def near(self, centre, radius: float) -> np.ndarray:
        """Sorted indices of the segments that pass within ``radius`` (m, with a relative slack
        of 1e-9) of ``centre``."""
        c = np.asarray(centre, float).reshape(2)
        if len(self._seg) == 0:
            return np.zeros(0, np.int64)
        seg = self._candidates(c - radius, c + radius)
        ax, ay, dx, dy, dd = (self._ax, self._ay, self._dx, self._dy, self._dd) if seg is None else (
            self._ax[seg], self._ay[seg], self._dx[seg], self._dy[seg], self._dd[seg])
        rx, ry = c[0] - ax, c[1] - ay
        t = np.minimum(np.maximum((rx * dx + ry * dy) / dd, 0.0), 1.0)
        ex, ey = rx - t * dx, ry - t * dy
        reach = radius * (1 + 1e-9) + 1e-9
        close = ex * ex + ey * ey <= reach * reach
        return np.flatnonzero(close) if seg is None else seg[close]
