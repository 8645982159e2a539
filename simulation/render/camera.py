"""The GL camera MuJoCo rendered one view with, and the floor plane as that camera sees it.

Camera frame: x right, y up, z forward (m); image coordinates are OpenCV pixels (column, row from
the top-left pixel's centre). The floor is the plane z = 0 of the world.
"""
from __future__ import annotations

import numpy as np


class GLCamera:
    """A snapshot of the pose and frustum of the camera that rendered ``scene`` (an ``MjvScene``)."""

    def __init__(self, scene):
        c0, c1 = scene.camera[0], scene.camera[1]
        self.pos = 0.5 * (np.array(c0.pos, float) + np.array(c1.pos, float))
        fwd = np.array(c0.forward, float)
        up = np.array(c0.up, float)
        self.forward = fwd / np.linalg.norm(fwd)
        self.up = up / np.linalg.norm(up)
        self.right = np.cross(self.forward, self.up)
        self.near, self.far = float(c0.frustum_near), float(c0.frustum_far)
        self.bottom, self.top = float(c0.frustum_bottom), float(c0.frustum_top)
        self.center, self.width = float(c0.frustum_center), float(c0.frustum_width)
        self.orthographic = bool(c0.orthographic)

    def key(self, w: int, h: int) -> tuple:
        """Everything the floor maps of a (w, h) px view depend on (a cache key)."""
        return (w, h, *self.pos, *self.forward, *self.up, self.near, self.top, self.bottom, self.center, self.width)

    def intrinsics(self, w: int, h: int):
        """(K 3x3, halfwidth, halfheight, mid): camera (x right, y up, z forward) -> OpenCV pixels."""
        hw = self.width if self.width else 0.5 * w / h * (self.top - self.bottom)
        hh = 0.5 * (self.top - self.bottom)
        mid = 0.5 * (self.top + self.bottom)
        K = np.array([[0.5 * w * self.near / hw, 0.0, 0.5 * w * (1.0 - self.center / hw) - 0.5],
                      [0.0, -0.5 * h * self.near / hh, 0.5 * h * (1.0 + mid / hh) - 0.5],
                      [0.0, 0.0, 1.0]])
        return K, hw, hh, mid

    def floor_homography(self, w: int, h: int) -> np.ndarray:
        """3x3 map from floor (X, Y, 1) m at z = 0 to OpenCV pixel coordinates of this view."""
        K = self.intrinsics(w, h)[0]
        R = np.stack([self.right, self.up, self.forward])
        M = np.column_stack([R[:, 0], R[:, 1], -R @ self.pos])
        return K @ M

    def floor_depth(self, w: int, h: int) -> np.ndarray:
        """(h, w) forward distance (m) to the floor plane z = 0 through each pixel; inf off the floor."""
        _, hw, hh, mid = self.intrinsics(w, h)
        xn = self.center + hw * ((2.0 * (np.arange(w) + 0.5) / w) - 1.0)
        yn = mid + hh * (1.0 - 2.0 * (np.arange(h) + 0.5) / h)
        dz = (self.right[2] * xn)[None, :] + (self.up[2] * yn)[:, None] + self.near * self.forward[2]
        with np.errstate(divide="ignore", invalid="ignore"):
            d = (-self.pos[2] * self.near) / dz
        d[~(dz < 0)] = np.inf
        return d.astype(np.float32)

    def depth_from_buffer(self, depth_raw: np.ndarray) -> np.ndarray:
        """Forward distance (m) of each pixel from MuJoCo's read-back depth buffer (reversed Z, as
        ``mujoco.Renderer`` undoes it); float32 like the buffer."""
        near, far = np.float32(self.near), np.float32(self.far)
        c = -(far + near) / (far - near)
        d = -(np.float32(2) * far * near) / (far - near)
        c, d = np.float32(-0.5) * c - np.float32(0.5), np.float32(-0.5) * d
        return d / (depth_raw + c)
