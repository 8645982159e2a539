"""Edge temperatures and weights, precomputed as sparse coverage so new readings are cheap.

An edge a -> b is discretised into ``n_points`` equally spaced points p_i = a + (i / (n - 1))
(b - a), i = 0 .. n - 1 (the paper uses 100). Its temperature T_edge is the maximum of the
danger estimate (``planning.danger``) over those points; its weight is
w = w_dist * length + w_temp * T_edge (m, degC).

A disc sensor covers a contiguous run of an edge's points (a disc cuts a line in one interval),
found in closed form per (edge, sensor) pair and checked against the pointwise rule
(squared distance <= radius**2). Consecutive points with the same covering set have the same
temperature, so each edge is split at the interval ends into *runs*. ``EdgeCoverage`` holds
them as a sparse (runs x sensors) 0/1 matrix, for a fixed sensor set; ``EdgeTemperatures``
holds the roadmap's runs for sensors that grow over time and readings that change, and
re-evaluates only what a change touches.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from planning.segment_grid import SegmentGrid


def edge_points(a, b, n_points: int) -> np.ndarray:
    """(E, n, 2) equally spaced points on the segments a[e] -> b[e] (m), ends included."""
    a = np.asarray(a, float).reshape(-1, 1, 2)
    b = np.asarray(b, float).reshape(-1, 1, 2)
    t = (np.arange(n_points) / (n_points - 1)).reshape(1, -1, 1)
    return a + t * (b - a)


def coverage_intervals(a, b, sensor_xy, sensor_r, n_points: int, sensor_offset: int = 0):
    """Per (edge, sensor) pair covering at least one point: (edge, sensor, first, last) arrays.

    a, b: (E, 2) segment ends; sensor_xy (S, 2), sensor_r (S,) in m. ``sensor`` ids are offset
    by ``sensor_offset``. ``first``/``last`` are inclusive point indices. Pairs come sorted by
    edge, then sensor. Each pair's result depends on that pair alone (so a subset of edges or
    sensors gives the same intervals for the pairs it holds).
    """
    a = np.asarray(a, float).reshape(-1, 2)
    b = np.asarray(b, float).reshape(-1, 2)
    s = np.asarray(sensor_xy, float).reshape(-1, 2)
    r = np.asarray(sensor_r, float).reshape(-1)
    empty = (np.zeros(0, np.int64),) * 4
    if len(a) == 0 or len(s) == 0:
        return empty
    n = int(n_points)
    lo = np.minimum(a, b)
    hi = np.maximum(a, b)
    # candidate pairs: sensor disc's box overlaps the edge's box
    cand = (
        ((s[:, 0] + r)[None, :] >= lo[:, None, 0]) & ((s[:, 0] - r)[None, :] <= hi[:, None, 0])
        & ((s[:, 1] + r)[None, :] >= lo[:, None, 1]) & ((s[:, 1] - r)[None, :] <= hi[:, None, 1])
    )
    e, k = np.nonzero(cand)
    return _pair_intervals(a, b, s, r, n, e, k, sensor_offset)


def _pair_intervals(a, b, s, r, n: int, e, k, sensor_offset: int):
    """The intervals of ``coverage_intervals`` for candidate pairs (e, k), sorted by e then k."""
    empty = (np.zeros(0, np.int64),) * 4
    if len(e) == 0:
        return empty
    # coordinates as separate columns; x * x + y * y is what (v ** 2).sum(axis=1) computes
    ax, ay = a[:, 0].take(e), a[:, 1].take(e)
    dx, dy = b[:, 0].take(e) - ax, b[:, 1].take(e) - ay
    sx, sy, rk = s[:, 0].take(k), s[:, 1].take(k), r.take(k)
    rx, ry = ax - sx, ay - sy
    A = dx * dx + dy * dy
    proj = rx * dx + ry * dy
    # keep pairs whose disc reaches the segment (slack: the pointwise fix-up below decides)
    tc = np.minimum(np.maximum(-proj / np.maximum(A, 1e-300), 0.0), 1.0)
    cx, cy = rx + tc * dx, ry + tc * dy
    near = (cx * cx + cy * cy <= (rk + 1e-6) ** 2).nonzero()[0]
    e, k, ax, ay, dx, dy, sx, sy, rx, ry, rk, A, proj = (
        v.take(near) for v in (e, k, ax, ay, dx, dy, sx, sy, rx, ry, rk, A, proj))
    B = 2 * proj
    r2 = rk ** 2
    C = (rx * rx + ry * ry) - r2
    disc = B ** 2 - 4 * A * C
    sq = np.sqrt(np.maximum(disc, 0.0))
    two_a = 2 * A
    zero = A <= 1e-24
    live = ~zero
    t0 = np.zeros(len(A))  # A = 0 (a point): every point is covered or none, as the fix-up decides
    t1 = np.ones(len(A))
    np.divide(-B - sq, two_a, out=t0, where=live)
    np.divide(-B + sq, two_a, out=t1, where=live)
    miss = disc < 0  # no intersection: empty after the fix-up below
    t0[miss] = 2.0
    t1[miss] = -1.0
    first = np.minimum(np.maximum(np.ceil(t0 * (n - 1)), 0), n - 1).astype(np.int64)
    last = np.minimum(np.maximum(np.floor(t1 * (n - 1)), 0), n - 1).astype(np.int64)
    # the pointwise rule at first - 1 .. first + 1 and last - 1 .. last + 1 in one go, point i at
    # a + (i / (n - 1)) (b - a) as ``edge_points`` places it (rows outside 0 .. n - 1 go unused)
    t = (np.concatenate([first, last]).reshape(2, 1, len(first)) + _AROUND).reshape(6, len(first)) / (n - 1)
    cov = (ax + t * dx - sx) ** 2 + (ay + t * dy - sy) ** 2 <= r2
    # make the closed-form ends agree with the pointwise rule (rounding moves them by at most one)
    grow_first = (first > 0) & cov[0]
    grow_last = (last < n - 1) & cov[5]
    ok = (grow_first | cov[1] | cov[2]) & (grow_last | cov[4] | cov[3])  # the rule holds at both new ends
    first = first - grow_first + ~(grow_first | cov[1])  # -1 when growing, +1 when the end is not covered
    last = last + grow_last - ~(grow_last | cov[4])
    keep = (ok & (first <= last)).nonzero()[0]
    return e.take(keep), k.take(keep) + sensor_offset, first.take(keep), last.take(keep)


#: offsets of the points tested around each closed-form end (``_pair_intervals``)
_AROUND = np.array([-1, 0, 1]).reshape(1, 3, 1)


@dataclass
class EdgeCoverage:
    """Runs of equal covering sets: ``matrix`` (R runs x S sensors, CSR 0/1), ``starts`` (E,)
    first run of each edge (every edge has at least one run)."""

    matrix: sp.csr_matrix
    starts: np.ndarray
    run_keys: np.ndarray  # first point of each run as edge * (n_points + 1) + index, sorted

    @property
    def n_edges(self) -> int:
        return len(self.starts)

    @classmethod
    def from_intervals(cls, n_edges: int, n_sensors: int, n_points: int, intervals) -> "EdgeCoverage":
        rows, cols, starts, run_keys = _run_layout(n_edges, n_points, intervals)
        m = sp.csr_matrix((np.ones(len(rows)), (rows, cols)), shape=(len(run_keys), n_sensors))
        return cls(m, starts, run_keys)

    def run_sums(self, value, has) -> tuple[np.ndarray, np.ndarray]:
        """Per run: sum of the values and count of the valued covering sensors."""
        has = np.asarray(has, float)
        both = self.matrix @ np.column_stack([np.asarray(value, float) * has, has])
        return both[:, 0], both[:, 1]

    def temperatures(self, value, has, ambient: float) -> np.ndarray:
        """T_edge (E,) in degC: max over runs of the mean of valued covering sensors (else ambient)."""
        if self.n_edges == 0:
            return np.zeros(0)
        total, count = self.run_sums(value, has)
        return np.maximum.reduceat(_mean(total, count, ambient), self.starts)


def point_means(points, sensor_xy, sensor_r, value, has, ambient: float, pairs=None) -> np.ndarray:
    """Danger estimate (degC) at (P, 2) points by the pointwise rule, summed in sensor order:
    the value ``EdgeCoverage`` and ``segment_temperatures`` give the run holding such a point.
    pairs: optional candidate (point, sensor) index arrays holding every covering pair (the rule
    is applied to them); by default every pair is tested."""
    pts = np.asarray(points, float).reshape(-1, 2)
    s = np.asarray(sensor_xy, float).reshape(-1, 2)
    r2 = np.asarray(sensor_r, float).reshape(-1) ** 2
    if pairs is None:
        cover = (pts[:, 0, None] - s[None, :, 0]) ** 2 + (pts[:, 1, None] - s[None, :, 1]) ** 2 <= r2[None, :]
        i, k = np.nonzero(cover)
    else:
        key = _unique(np.asarray(pairs[0], np.int64) * len(s) + np.asarray(pairs[1], np.int64))
        i, k = key // len(s), key % len(s)  # by point, then sensor
        ok = (pts[i, 0] - s[k, 0]) ** 2 + (pts[i, 1] - s[k, 1]) ** 2 <= r2[k]
        i, k = i[ok], k[ok]
    h = np.asarray(has, float)
    total = np.bincount(i, weights=(np.asarray(value, float) * h)[k], minlength=len(pts))
    count = np.bincount(i, weights=h[k], minlength=len(pts))
    return _mean(total, count, ambient)


def _run_layout(n_edges: int, n_points: int, intervals):
    """Runs of equal covering sets from ``coverage_intervals`` output: (rows, cols) of the
    (run, sensor) pairs, each run's sensors in increasing order; first run of each edge (E,);
    run keys (first point as edge * (n_points + 1) + index, sorted)."""
    e, k, first, last = (np.asarray(x, np.int64) for x in intervals)
    n = int(n_points)
    base = np.arange(n_edges, dtype=np.int64) * (n + 1)
    keys = _unique(np.concatenate([base, base + n, e * (n + 1) + first, e * (n + 1) + last + 1]))
    is_run = keys % (n + 1) != n
    run_id = np.cumsum(is_run) - 1  # run id of each key that opens a run
    starts = run_id[np.searchsorted(keys, base)]
    r0 = run_id[np.searchsorted(keys, e * (n + 1) + first)]
    r1 = run_id[np.searchsorted(keys, e * (n + 1) + last + 1) - 1] + 1  # exclusive
    counts = r1 - r0
    rows = np.repeat(r0 - np.cumsum(counts) + counts, counts) + np.arange(counts.sum())
    return rows, np.repeat(k, counts), starts, keys[is_run]


def segment_temperatures(n_edges: int, n_points: int, intervals, value, has, ambient: float) -> np.ndarray:
    """T_edge (E,) degC straight from ``coverage_intervals`` output, with no sparse matrix: the
    same sums in the same order as ``EdgeCoverage.temperatures`` (for a few edges at a time)."""
    if n_edges == 0:
        return np.zeros(0)
    rows, cols, starts, run_keys = _run_layout(n_edges, n_points, intervals)
    h = np.asarray(has, float)
    vh = np.asarray(value, float) * h
    total = np.bincount(rows, weights=vh[cols], minlength=len(run_keys))
    count = np.bincount(rows, weights=h[cols], minlength=len(run_keys))
    return np.maximum.reduceat(_mean(total, count, ambient), starts)


def _unique(x: np.ndarray) -> np.ndarray:
    """Sorted unique integers (np.unique hashes, which is many times slower here)."""
    x = np.sort(x)
    return x[np.concatenate([[True], x[1:] != x[:-1]])] if len(x) else x


def _mean(total, count, ambient):
    out = np.full(len(total), float(ambient))
    np.divide(total, count, out=out, where=count > 0)
    return out


class _Growable:
    """An append-only 1-D array with amortised O(1) appends; ``view()`` is valid until the next append."""

    def __init__(self, data):
        data = np.asarray(data)
        self._data = data.copy()
        self.n = len(data)

    def view(self) -> np.ndarray:
        return self._data[: self.n]

    def extend(self, values) -> None:
        values = np.asarray(values, self._data.dtype)
        need = self.n + len(values)
        if need > len(self._data):
            grown = np.empty(max(need, 2 * len(self._data), 16), self._data.dtype)
            grown[: self.n] = self._data[: self.n]
            self._data = grown
        self._data[self.n: need] = values
        self.n = need


def _ranges(start, count) -> np.ndarray:
    """Concatenation of arange(start[i], start[i] + count[i]) over i."""
    count = np.asarray(count, np.int64)
    return np.repeat(np.asarray(start, np.int64) - np.cumsum(count) + count, count) + np.arange(count.sum())


def _distinct_rows(m: sp.csr_matrix) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Distinct rows of a 0/1 CSR matrix: (ptr, cols) of each distinct row (CSR, columns sorted)
    and the distinct row of every row."""
    m = m.tocsr()
    m.sort_indices()
    lens = np.diff(m.indptr)
    width = max(int(lens.max()) if len(lens) else 0, 1)
    pad = np.full((m.shape[0], width), -1, np.int64)
    pad[np.repeat(np.arange(m.shape[0]), lens), np.arange(m.nnz) - np.repeat(m.indptr[:-1], lens)] = m.indices
    # np.unique(pad, axis=0, return_inverse=True), the same rows in the same (lexicographic) order,
    # by one lexsort over the few columns: 7-8x cheaper on a paper roadmap's 78,000 runs
    order = np.lexsort(pad.T[::-1])
    srt = pad[order]
    head = np.ones(len(srt), bool)
    if len(srt) > 1:
        head[1:] = (srt[1:] != srt[:-1]).any(axis=1)
    rows = srt[head]
    inverse = np.empty(len(pad), np.int64)
    inverse[order] = np.cumsum(head) - 1
    keep = rows >= 0
    ptr = np.concatenate([[0], np.cumsum(keep.sum(axis=1))])
    return ptr, rows[keep], inverse


#: sensors added in one step of ``EdgeTemperatures.add_sensors`` (bits of a uint64 mask)
_CHUNK = 62
#: from this many runs per edge on, ``np.maximum.reduceat`` beats ``np.maximum.at`` (measured)
_REDUCEAT_RUNS = 10


class EdgeTemperatures:
    """T_edge for a fixed edge set with fixed sensors (motes) plus sensors added over time
    (remembered on-board sites), kept up to date by the work that changed.

    Each edge's points are split into *runs* of equal covering set, and runs anywhere on the
    roadmap with the same covering set share one *cell*: its fixed sensors plus its added ones.
    A cell's temperature is the mean of its valued sensors (else ambient), T_edge the max over the
    edge's runs. An added sensor splits the runs it covers and moves them to new cells (time
    proportional to the points it covers, found through a grid over the edges); a change of
    readings re-evaluates only the cells holding a changed sensor and the edges with runs in a
    cell whose temperature changed. Sums are always taken afresh in one order (fixed sensors by
    id, then added ones by id), so T_edge depends neither on the history of ``update`` calls nor
    on how the added sensors were grouped into ``add_sensors`` calls, and equals the pointwise
    mean exactly as ``EdgeCoverage`` computes it.
    """

    def __init__(self, a, b, n_points: int, sensor_xy, sensor_r):
        self.a = np.asarray(a, float).reshape(-1, 2)
        self.b = np.asarray(b, float).reshape(-1, 2)
        self.n = int(n_points)
        self._span = self.n + 1  # run key: edge * span + first point
        n_edges = len(self.a)
        self.n_fixed = len(np.asarray(sensor_r).reshape(-1))
        base = EdgeCoverage.from_intervals(
            n_edges, self.n_fixed, self.n, coverage_intervals(self.a, self.b, sensor_xy, sensor_r, self.n))
        set_ptr, set_sensor, run_set = _distinct_rows(base.matrix)
        n_sets = len(set_ptr) - 1
        self._set_entry = np.repeat(np.arange(n_sets), np.diff(set_ptr))  # set of each (set, sensor) entry
        self._set_sensor = set_sensor
        order = np.argsort(set_sensor, kind="stable")  # fixed sensor -> sets holding it
        self._sensor_sets = self._set_entry[order]
        self._sensor_ptr = np.zeros(self.n_fixed + 1, np.int64)
        np.cumsum(np.bincount(set_sensor, minlength=self.n_fixed), out=self._sensor_ptr[1:])
        self._set_total = np.zeros(n_sets)
        self._set_count = np.zeros(n_sets)
        # runs in two key-sorted arrays: the fixed sensors' runs (whose keys never change) and the
        # runs that cuts by added sensors started; cells 0 .. n_sets - 1 are the fixed sets alone
        self._base_key = base.run_keys
        self._base_cell = run_set.astype(np.int64)
        self._base_edge = self._base_key // self._span
        self._base_ptr = np.append(base.starts, len(self._base_key))  # runs of edge e: ptr[e] .. ptr[e + 1]
        self._cut_key = np.zeros(0, np.int64)
        self._cut_cell = np.zeros(0, np.int64)
        self._cut_edge = np.zeros(0, np.int64)
        self._cell_base = _Growable(np.arange(n_sets))
        self._cell_ptr = _Growable(np.zeros(n_sets + 1, np.int64))  # added sensors of each cell (CSR)
        self._entry_cell = _Growable(np.zeros(0, np.int64))
        self._entry_sensor = _Growable(np.zeros(0, np.int64))
        self._sensor_entry0 = _Growable(np.zeros(0, np.int64))  # no entry of added sensor s before this
        self._set_matrix: sp.csr_matrix | None = None  # (sets x fixed sensors), for ``series``
        self._cell_added_total = _Growable(np.zeros(n_sets))
        self._cell_added_count = _Growable(np.zeros(n_sets))
        self._cell_t = _Growable(np.zeros(n_sets))
        self._cell_new = _Growable(np.ones(n_sets, bool))  # not evaluated yet
        self._edge_dirty = np.ones(n_edges, bool)
        self.t_edge = np.zeros(n_edges)
        self._grid = SegmentGrid(self.a, self.b)
        self.n_added = 0
        self._last = None  # inputs of the previous update

    @property
    def n_cells(self) -> int:
        return self._cell_base.n

    # ------------------------------------------------------------- sensors
    def add_sensors(self, xy, r) -> None:
        """Add sensors (ids continue from the previous ones, starting at 0)."""
        xy = np.asarray(xy, float).reshape(-1, 2)
        r = np.asarray(r, float).reshape(-1)
        offset = self.n_added
        self.n_added += len(r)
        self._sensor_entry0.extend(np.full(len(r), self._entry_cell.n))  # later entries come after
        for s in range(0, len(r), _CHUNK):
            sl = slice(s, s + _CHUNK)
            cxy, cr = xy[sl], r[sl]
            centre = (cxy.min(axis=0) + cxy.max(axis=0)) / 2
            edges = self._grid.near(centre, float((np.hypot(*(cxy - centre).T) + cr).max()))
            if len(edges) == 0:
                continue
            e, k, first, last = coverage_intervals(self.a[edges], self.b[edges], cxy, cr, self.n)
            if len(e):
                self._split(edges[e], k, first, last, offset + s)

    def _split(self, e, k, first, last, k0: int) -> None:
        """Cover the runs of points first..last of edges e by added sensors k0 + k (k < _CHUNK)."""
        span = self._span
        lo_key = e * span + first
        hi_key = e * span + last + 1
        cut = _unique(np.concatenate([lo_key, hi_key[last + 1 < self.n]]))
        bk, ck = self._base_key, self._cut_key
        pb = np.searchsorted(bk, cut, side="right") - 1  # the base run at or before (every edge has one at 0)
        pc = np.searchsorted(ck, cut)
        prev = np.maximum(pc - 1, 0)
        if len(ck):
            fresh = (bk[pb] != cut) & ((pc == len(ck)) | (ck[np.minimum(pc, len(ck) - 1)] != cut))
            from_cut = (pc > 0) & (ck[prev] > bk[pb])  # the run holding the cut started at an earlier cut
            inherit = np.where(from_cut, self._cut_cell[prev], self._base_cell[pb])
        else:
            fresh = bk[pb] != cut
            inherit = self._base_cell[pb]
        if fresh.any():  # a cut inside a run starts a new run in the same cell (np.insert, for
            cut, pc, inherit = cut[fresh], pc[fresh], inherit[fresh]  # three arrays at once)
            at = pc + np.arange(len(pc))  # pc is sorted: where the new runs land
            keep = np.ones(len(ck) + len(pc), bool)
            keep[at] = False
            for name, values in (("_cut_key", cut), ("_cut_cell", inherit), ("_cut_edge", cut // span)):
                grown = np.empty(len(keep), np.int64)
                grown[at] = values
                grown[keep] = getattr(self, name)
                setattr(self, name, grown)
        nb = len(bk)
        n_pairs = len(lo_key)
        ends = np.concatenate([lo_key, hi_key])
        b = np.searchsorted(bk, ends)
        b0, b_count = b[:n_pairs], b[n_pairs:] - b[:n_pairs]
        c = np.searchsorted(self._cut_key, ends)
        c0, c_count = c[:n_pairs], c[n_pairs:] - c[:n_pairs]
        covered = np.concatenate([_ranges(b0, b_count), nb + _ranges(c0, c_count)])  # run ids: base, then cut
        runs = _unique(covered)
        bit = np.left_shift(np.uint64(1), k.astype(np.uint64))
        mask = np.zeros(len(runs), np.uint64)
        np.bitwise_or.at(mask, np.searchsorted(runs, covered), np.concatenate([np.repeat(bit, b_count), np.repeat(bit, c_count)]))
        in_base = runs < nb
        old = np.empty(len(runs), np.int64)
        old[in_base] = self._base_cell[runs[in_base]]
        old[~in_base] = self._cut_cell[runs[~in_base] - nb]
        order = np.lexsort((mask, old))
        so, sm = old[order], mask[order]
        head = np.concatenate([[True], (so[1:] != so[:-1]) | (sm[1:] != sm[:-1])])
        group = np.cumsum(head) - 1
        c0 = self.n_cells
        moved = np.empty(len(runs), np.int64)
        moved[order] = c0 + group
        self._base_cell[runs[in_base]] = moved[in_base]
        self._cut_cell[runs[~in_base] - nb] = moved[~in_base]
        # the new cells: an old cell's added sensors, then the mask's sensors, in id order
        uo, um = so[head], sm[head]
        n_new = len(uo)
        cell_ptr = self._cell_ptr.view()
        old_len = cell_ptr[uo + 1] - cell_ptr[uo]
        bits = (um[:, None] >> np.arange(int(k.max()) + 1, dtype=np.uint64)[None, :]) & np.uint64(1)
        bit_row, bit = np.nonzero(bits)
        cells = np.concatenate([np.repeat(np.arange(n_new), old_len), bit_row])
        sensors = np.concatenate([self._entry_sensor.view()[_ranges(cell_ptr[uo], old_len)], k0 + bit])
        order = np.argsort(cells, kind="stable")
        self._entry_cell.extend(c0 + cells[order])
        self._entry_sensor.extend(sensors[order])
        self._cell_ptr.extend(cell_ptr[-1] + np.cumsum(old_len + np.bincount(bit_row, minlength=n_new)))
        self._cell_base.extend(self._cell_base.view()[uo])
        for buf in (self._cell_added_total, self._cell_added_count, self._cell_t):
            buf.extend(np.zeros(n_new))
        self._cell_new.extend(np.ones(n_new, bool))
        self._edge_dirty[e] = True

    # ------------------------------------------------------------- readings
    def update(self, value, has, added_value, added_has, ambient: float) -> np.ndarray:
        """Bring ``t_edge`` up to date with fixed-sensor (value, has) and added-sensor (value,
        has) arrays; return the indices of the edges re-evaluated (their T may or may not differ)."""
        h = np.asarray(has, float).reshape(-1)
        vh = np.asarray(value, float).reshape(-1) * h
        ah = np.asarray(added_has, float).reshape(-1)
        avh = np.asarray(added_value, float).reshape(-1) * ah
        if len(vh) != self.n_fixed or len(avh) != self.n_added:
            raise ValueError(f"expected {self.n_fixed} fixed and {self.n_added} added sensor values, "
                             f"got {len(vh)} and {len(avh)}")
        ambient = float(ambient)
        last, self._last = self._last, (vh, h, avh, ah, ambient)
        n_cells = self.n_cells
        base = self._cell_base.view()
        # every set's sums afresh (few entries): the same sums, in the same order, as any subset's
        n_sets = len(self._set_total)
        set_total = np.bincount(self._set_entry, weights=vh[self._set_sensor], minlength=n_sets)
        set_count = np.bincount(self._set_entry, weights=h[self._set_sensor], minlength=n_sets)
        if last is None or last[4] != ambient:
            recount = np.ones(n_cells, bool)
            retemp = recount
        else:
            n_old = len(last[2])
            moved = np.flatnonzero((avh[:n_old] != last[2]) | (ah[:n_old] != last[3]))
            recount = self._cell_new.view().copy()
            if len(moved):  # the cells holding a moved sensor: entries from its first one on
                start = int(self._sensor_entry0.view()[moved].min())
                hit = np.zeros(self.n_added, bool)
                hit[moved] = True
                recount[self._entry_cell.view()[start:][hit[self._entry_sensor.view()[start:]]]] = True
            sets = (set_total != self._set_total) | (set_count != self._set_count)
            retemp = recount | sets[base]
        self._set_total, self._set_count = set_total, set_count
        if recount.any():
            cells, ptr = np.flatnonzero(recount), self._cell_ptr.view()
            entries = _ranges(ptr[cells], ptr[cells + 1] - ptr[cells])
            local = np.repeat(np.arange(len(cells)), ptr[cells + 1] - ptr[cells])
            sensor = self._entry_sensor.view()[entries]
            self._cell_added_total.view()[cells] = np.bincount(local, weights=avh[sensor], minlength=len(cells))
            self._cell_added_count.view()[cells] = np.bincount(local, weights=ah[sensor], minlength=len(cells))
        cells = np.flatnonzero(retemp)
        cell_t = self._cell_t.view()
        if len(cells) == n_cells:  # every cell: whole arrays, no gathers by cell
            t = _mean(self._set_total.take(base) + self._cell_added_total.view(),
                      self._set_count.take(base) + self._cell_added_count.view(), ambient)
            new = self._cell_new.view()
            differ = np.flatnonzero((t != cell_t) | new)
            cell_t[:] = t
            new[:] = False
        elif len(cells):
            b = base[cells]
            t = _mean(self._set_total[b] + self._cell_added_total.view()[cells],
                      self._set_count[b] + self._cell_added_count.view()[cells], ambient)
            new = self._cell_new.view()
            differ = cells[(t != cell_t[cells]) | new[cells]]
            cell_t[cells] = t
            new[:] = False
        else:
            differ = cells
        dirty = self._edge_dirty
        if 8 * len(differ) > n_cells:
            dirty[:] = True
        elif len(differ):
            hit = np.zeros(n_cells, bool)
            hit[differ] = True
            dirty[self._base_edge[hit[self._base_cell]]] = True
            dirty[self._cut_edge[hit[self._cut_cell]]] = True
        edges = np.flatnonzero(dirty)
        if 8 * len(edges) > len(dirty):
            base_t = cell_t.take(self._base_cell)
            if len(base_t) >= _REDUCEAT_RUNS * len(dirty):  # many runs per edge: one reduction per edge
                t_edge = np.maximum.reduceat(base_t, self._base_ptr[:-1])
            else:  # few: ufunc.at is cheaper than reduceat's cost per segment
                t_edge = np.full(len(dirty), -np.inf)
                np.maximum.at(t_edge, self._base_edge, base_t)
            np.maximum.at(t_edge, self._cut_edge, cell_t.take(self._cut_cell))
            self.t_edge = t_edge
        elif len(edges):
            runs = _ranges(self._base_ptr[edges], self._base_ptr[edges + 1] - self._base_ptr[edges])
            c0 = np.searchsorted(self._cut_key, edges * self._span)
            cuts = _ranges(c0, np.searchsorted(self._cut_key, (edges + 1) * self._span) - c0)
            self.t_edge[edges] = -np.inf
            np.maximum.at(self.t_edge, self._base_edge[runs], cell_t[self._base_cell[runs]])
            np.maximum.at(self.t_edge, self._cut_edge[cuts], cell_t[self._cut_cell[cuts]])
        dirty[:] = False
        return edges

    def temperatures(self, value, has, added_value, added_has, ambient: float) -> np.ndarray:
        """T_edge (E,) degC from fixed-sensor (value, has) and added-sensor (value, has) arrays."""
        self.update(value, has, added_value, added_has, ambient)
        return self.t_edge.copy()

    def series(self, value, has, added_value, added_has, ambient: float) -> np.ndarray:
        """(B, E) T_edge (degC) for B sets of readings at once: fixed-sensor value and has (F, B),
        added-sensor value and has (A, B). Row b is what ``update`` with column b would give, bit
        for bit (the same sums in the same order, as sparse products); the state ``update``
        keeps is left as it is."""
        h = np.asarray(has, float)
        vh = np.asarray(value, float) * h
        ah = np.asarray(added_has, float)
        avh = np.asarray(added_value, float) * ah
        if h.ndim != 2 or ah.ndim != 2 or len(h) != self.n_fixed or len(ah) != self.n_added or h.shape[1] != ah.shape[1]:
            raise ValueError(f"expected ({self.n_fixed}, B) fixed and ({self.n_added}, B) added sensor values, "
                             f"got {h.shape} and {ah.shape}")
        n_edges = len(self.a)
        if n_edges == 0:
            return np.zeros((h.shape[1], 0))
        if self._set_matrix is None:
            self._set_matrix = sp.csr_matrix((np.ones(len(self._set_sensor)), self._set_sensor,
                                              np.searchsorted(self._set_entry, np.arange(len(self._set_total) + 1))),
                                             shape=(len(self._set_total), self.n_fixed))
        ms = self._set_matrix
        cells = sp.csr_matrix((np.ones(self._entry_sensor.n), self._entry_sensor.view(), self._cell_ptr.view()),
                              shape=(self.n_cells, self.n_added))
        n_b = h.shape[1]
        # as update: the fixed set's sums plus the added sensors' (values and counts side by side)
        sums = (ms @ np.concatenate([vh, h], axis=1))[self._cell_base.view()] + cells @ np.concatenate([avh, ah], axis=1)
        total, count = sums[:, :n_b], sums[:, n_b:]
        cell_t = np.full(total.shape, float(ambient))
        np.divide(total, count, out=cell_t, where=count > 0)
        cell_t = np.ascontiguousarray(cell_t.T)  # (B, cells): runs reduce along rows
        t_edge = np.maximum.reduceat(cell_t[:, self._base_cell], self._base_ptr[:-1], axis=1)
        if len(self._cut_key):
            ce = self._cut_edge
            head = np.flatnonzero(np.concatenate([[True], ce[1:] != ce[:-1]]))
            t_edge[:, ce[head]] = np.maximum(t_edge[:, ce[head]], np.maximum.reduceat(cell_t[:, self._cut_cell], head, axis=1))
        return t_edge


def edge_weights(lengths, t_edge, w_dist: float, w_temp: float, floor: float = 1e-9) -> np.ndarray:
    """w = w_dist * length + w_temp * T_edge, floored at ``floor`` (Dijkstra needs w > 0)."""
    return np.maximum(w_dist * np.asarray(lengths, float) + w_temp * np.asarray(t_edge, float), floor)
