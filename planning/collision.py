"""Collision geometry with python-fcl: box obstacles against the robot's disc footprint.

The robot is a disc of radius ``robot_radius + margin`` in the plane (m): ``robot_radius`` is its
footprint about the point it turns on (the caller reads it from the robot's model; 0.32 m for the
Pioneer 3-DX), ``margin`` (0.20 m by default) absorbs the controller's tracking error.
A point is free when the disc centred there touches no obstacle and stays inside the arena
bounds (the perimeter walls stand just outside ``bounds``). A straight motion is checked
*exactly*: the area the disc sweeps along a segment is a capsule, so one FCL capsule-box test per
(segment, nearby obstacle) decides it, with no sampling resolution to choose.

FCL is 3D: obstacles become boxes 10 m tall centred on z = 0 and the capsule lies in the plane
z = 0. Because the boxes span the capsule's whole z extent, the 3D test equals the 2D
stadium-rectangle test. Candidate pairs are first culled with axis-aligned bounding boxes in
numpy (disjoint boxes cannot collide, so the cull is exact), which keeps the many segment checks
of a replan cheap.
"""
from __future__ import annotations

from typing import Sequence

import fcl
import numpy as np

#: z extent (m) of the FCL obstacle boxes; anything above twice the footprint radius is exact.
_BOX_HEIGHT = 10.0
#: up to this many segments are checked in plain Python (``CollisionWorld._few_free``)
_FEW = 4


def _rotation_z_to(d: np.ndarray) -> np.ndarray:
    """Rotation matrix taking the z axis onto the unit planar direction ``d`` = (dx, dy)."""
    dx, dy = d
    return np.array([[0.0, dy, dx], [0.0, -dx, dy], [1.0, 0.0, 0.0]])


class CollisionWorld:
    """Obstacles of an environment and the robot's footprint, checked with FCL.

    obstacles: boxes (``simulation.environment.Box``: cx, cy, sx, sy in m); bounds: arena
    (xmin, ymin, xmax, ymax) in m; robot_radius, margin: m (footprint radius = their sum).
    """

    def __init__(
        self,
        obstacles: Sequence,
        bounds: tuple[float, float, float, float],
        robot_radius: float,
        margin: float = 0.20,
    ):
        x0, y0, x1, y1 = (float(v) for v in bounds)
        if not (x1 > x0 and y1 > y0):
            raise ValueError(f"bounds must have xmax > xmin and ymax > ymin, got {bounds}")
        if not robot_radius > 0:
            raise ValueError(f"robot_radius must be positive, got {robot_radius}")
        if not margin >= 0:
            raise ValueError(f"margin must be non-negative, got {margin}")
        self.bounds = (x0, y0, x1, y1)
        self.robot_radius = float(robot_radius)
        self.margin = float(margin)
        self.radius = self.robot_radius + self.margin
        self.obstacles = tuple(obstacles)
        # (K, 4) xmin, ymin, xmax, ymax of every obstacle
        self.boxes = np.array([o.bounds for o in self.obstacles], dtype=float).reshape(-1, 4)
        self._box_list = [tuple(row) for row in self.boxes.tolist()]
        self._objects = [
            fcl.CollisionObject(fcl.Box(o.sx, o.sy, _BOX_HEIGHT), fcl.Transform(np.array([o.cx, o.cy, 0.0])))
            for o in self.obstacles
        ]

    # ------------------------------------------------------------------ points
    def _inside(self, xy: np.ndarray, r: float) -> np.ndarray:
        x0, y0, x1, y1 = self.bounds
        return (xy[:, 0] >= x0 + r) & (xy[:, 0] <= x1 - r) & (xy[:, 1] >= y0 + r) & (xy[:, 1] <= y1 - r)

    def point_free(self, xy, radius: float | None = None) -> bool:
        """True when the footprint (radius m, default the inflated one) at ``xy`` is free."""
        return bool(self.points_free(np.asarray(xy, float).reshape(1, 2), radius)[0])

    def points_free(self, xy, radius: float | None = None) -> np.ndarray:
        """Vectorised ``point_free`` over an (N, 2) array."""
        xy = np.asarray(xy, float).reshape(-1, 2)
        return self.segments_free(xy, xy, radius)

    # ---------------------------------------------------------------- segments
    def segment_free(self, a, b, radius: float | None = None) -> bool:
        """True when the disc swept from ``a`` to ``b`` (a capsule) touches nothing (exact)."""
        a = np.asarray(a, float).reshape(1, 2)
        b = np.asarray(b, float).reshape(1, 2)
        return bool(self.segments_free(a, b, radius)[0])

    def segments_free(self, a, b, radius: float | None = None) -> np.ndarray:
        """Exact sweep checks of segments a[i] -> b[i] ((N, 2) arrays, m); (N,) bool."""
        a = np.asarray(a, float).reshape(-1, 2)
        b = np.asarray(b, float).reshape(-1, 2)
        r = self.radius if radius is None else float(radius)
        if len(a) <= _FEW:
            return self._few_free(a, b, r)
        free = self._inside(a, r) & self._inside(b, r)  # the arena is convex: endpoints suffice
        if len(self.boxes) == 0 or not free.any():
            return free
        lo = np.minimum(a, b) - r
        hi = np.maximum(a, b) + r
        bx = self.boxes
        overlap = (
            (lo[:, None, 0] <= bx[None, :, 2]) & (hi[:, None, 0] >= bx[None, :, 0])
            & (lo[:, None, 1] <= bx[None, :, 3]) & (hi[:, None, 1] >= bx[None, :, 1])
        )
        overlap &= free[:, None]
        seg_idx, box_idx = np.nonzero(overlap)
        if len(seg_idx) == 0:
            return free
        request = fcl.CollisionRequest()
        sphere = fcl.Sphere(r)
        capsules: dict[int, fcl.CollisionObject] = {}
        for i, k in zip(seg_idx.tolist(), box_idx.tolist()):
            if not free[i]:
                continue
            obj = capsules.get(i)
            if obj is None:
                obj = self._swept_disc(a[i], b[i], r, sphere)
                capsules[i] = obj
            if fcl.collide(obj, self._objects[k], request, fcl.CollisionResult()) > 0:
                free[i] = False
        return free

    def _few_free(self, a: np.ndarray, b: np.ndarray, r: float) -> np.ndarray:
        """``segments_free`` for a few segments, the same tests in plain Python floats (the
        numpy set-up costs more than the checks)."""
        x0, y0, x1, y1 = self.bounds
        out = np.zeros(len(a), bool)
        request = sphere = None
        for i, ((ax, ay), (bx, by)) in enumerate(zip(a.tolist(), b.tolist())):
            if not (ax >= x0 + r and ax <= x1 - r and ay >= y0 + r and ay <= y1 - r
                    and bx >= x0 + r and bx <= x1 - r and by >= y0 + r and by <= y1 - r):
                continue  # the arena is convex: endpoints suffice
            lo_x, lo_y, hi_x, hi_y = min(ax, bx) - r, min(ay, by) - r, max(ax, bx) + r, max(ay, by) + r
            free, obj = True, None
            for k, (bx0, by0, bx1, by1) in enumerate(self._box_list):
                if lo_x <= bx1 and hi_x >= bx0 and lo_y <= by1 and hi_y >= by0:
                    if obj is None:
                        if request is None:
                            request, sphere = fcl.CollisionRequest(), fcl.Sphere(r)
                        obj = self._swept_disc(a[i], b[i], r, sphere)
                    if fcl.collide(obj, self._objects[k], request, fcl.CollisionResult()) > 0:
                        free = False
                        break
            out[i] = free
        return out

    @staticmethod
    def _swept_disc(a: np.ndarray, b: np.ndarray, r: float, sphere) -> fcl.CollisionObject:
        d = b - a
        length = float(np.hypot(*d))
        centre = np.array([(a[0] + b[0]) / 2, (a[1] + b[1]) / 2, 0.0])
        if length < 1e-12:
            return fcl.CollisionObject(sphere, fcl.Transform(centre))
        rot = _rotation_z_to(d / length)
        return fcl.CollisionObject(fcl.Capsule(r, length), fcl.Transform(rot, centre))
