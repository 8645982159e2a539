"""Polyline maths: arc length, the point at an arc length, the nearest point on the polyline.

A polyline is a (K, 2) array of vertices (m), K >= 2, read as the segments between consecutive
vertices. Arc length ``s`` (m) runs from 0 at the first vertex to ``length`` at the last; a
zero-length segment is allowed (its direction is taken as zero).
"""
from __future__ import annotations

import bisect
import math

import numpy as np


class Polyline:
    """A (K, 2) polyline (m) with its segment lengths, unit directions and vertex arc lengths.

    ``seg_len`` (K-1,) m, ``seg_dir`` (K-1, 2) unit vectors, ``s`` (K,) arc length (m) at each
    vertex, ``length`` (m).
    """

    def __init__(self, vertices):
        p = np.asarray(vertices, dtype=float)
        if p.ndim != 2 or p.shape[1] != 2 or len(p) < 2:
            raise ValueError(f"a polyline needs a (K, 2) array with K >= 2, got shape {p.shape}")
        self.vertices = p
        seg = np.diff(p, axis=0)
        self.seg_len = np.linalg.norm(seg, axis=1)
        self.seg_dir = seg / np.maximum(self.seg_len, 1e-12)[:, None]
        self.s = np.concatenate([[0.0], np.cumsum(self.seg_len)])
        self._s_list = self.s.tolist()
        self._v_list = p.tolist()  # the same numbers as Python floats, for the one-point methods
        self._d_list = self.seg_dir.tolist()
        self._len_list = self.seg_len.tolist()
        self.length = float(self.s[-1])

    def __len__(self) -> int:
        """Number of segments."""
        return len(self.seg_len)

    def turning_angles(self) -> np.ndarray:
        """(K-2,) turning angle (rad, 0..pi) at each interior vertex."""
        headings = np.arctan2(self.seg_dir[:, 1], self.seg_dir[:, 0])
        return np.abs(np.angle(np.exp(1j * np.diff(headings))))

    def point_at(self, s: float) -> np.ndarray:
        """(2,) point (m) at arc length ``s`` (m), clipped to the polyline's ends."""
        x, y = self.xy_at(s)
        return np.array([x, y])

    def xy_at(self, s: float) -> tuple[float, float]:
        """``point_at`` as a tuple of floats (m), without array overhead (the same numbers)."""
        s = min(max(float(s), 0.0), self.length)
        i = min(max(bisect.bisect_right(self._s_list, s) - 1, 0), len(self._len_list) - 1)
        (vx, vy), (ux, uy), ds = self._v_list[i], self._d_list[i], s - self._s_list[i]
        return vx + ux * ds, vy + uy * ds

    def project(self, points, lo: int = 0, hi: int | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Nearest point on segments ``lo .. hi-1`` (default: all) to each of ``points`` (P, 2) m.

        Returns (segment index (P,), arc length s of the nearest point (P,) m, distance to it
        (P,) m: the cross-track distance); the first segment wins a tie.
        """
        hi = len(self.seg_len) if hi is None else hi
        p = np.asarray(points, dtype=float).reshape(-1, 1, 2)
        a = self.vertices[lo:hi]
        u = self.seg_dir[lo:hi]
        t = np.clip(np.einsum("pkj,kj->pk", p - a, u), 0.0, self.seg_len[lo:hi])
        q = a + u * t[..., None]
        dist = np.linalg.norm(q - p, axis=2)
        k = np.argmin(dist, axis=1)
        rows = np.arange(len(k))
        return lo + k, self.s[lo + k] + t[rows, k], dist[rows, k]

    def project_xy(self, x: float, y: float, lo: int = 0, hi: int | None = None) -> tuple[int, float, float]:
        """``project`` for one point (x, y) m, without array overhead (a tracker calls it at every
        control step): (segment index, arc length s m, distance m), the same numbers."""
        hi = len(self._len_list) if hi is None else hi
        best_k, best_t, best_d = -1, 0.0, math.inf
        for k in range(lo, hi):
            (ax, ay), (ux, uy), length = self._v_list[k], self._d_list[k], self._len_list[k]
            t = min(max((x - ax) * ux + (y - ay) * uy, 0.0), length)
            ex, ey = ax + ux * t - x, ay + uy * t - y
            d = math.sqrt(ex * ex + ey * ey)
            if d < best_d:  # the first segment wins a tie, as argmin
                best_k, best_t, best_d = k, t, d
        return best_k, self._s_list[best_k] + best_t, best_d

    def resample(self, spacing: float) -> tuple[np.ndarray, np.ndarray]:
        """Points every ``spacing`` m of arc length from the start, plus the end point.

        Returns (arc lengths (N,) m, points (N, 2) m)."""
        along = np.arange(0.0, self.length + spacing, spacing).clip(max=self.length)
        v = self.vertices
        return along, np.column_stack([np.interp(along, self.s, v[:, 0]), np.interp(along, self.s, v[:, 1])])
