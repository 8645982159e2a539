"""``SceneRenderer``: several cameras of one MuJoCo model side by side in one off-screen buffer.

One read-back per frame. A floor picture (``overlay.FloorPicture``) can be projected into every
view: the floor homography comes from MuJoCo's own GL camera (pose, frustum), and the depth buffer
keeps the picture under the robot, obstacles and markers. Shadows are off by default (on a
software renderer they halve the frame rate, and the sun is overhead).
Units: m; ``size`` = (width, height) pixels per view.
"""
from __future__ import annotations

import cv2
import numpy as np

from simulation.render.camera import GLCamera
from simulation.render.gl import mujoco, open_gl_context

#: The two cameras of a world (``simulation.world``) and the name that shows both side by side.
VIEWS = ("overview", "chase")
BOTH_VIEWS = "both"


def parse_views(views) -> tuple[str, ...]:
    """Camera names from ``views``: 'both' (overview and chase), one name, or a sequence."""
    if isinstance(views, str):
        return VIEWS if views == BOTH_VIEWS else (views,)
    return tuple(views)


class SceneRenderer:
    """Renders ``views`` (camera names of ``model`` or ``mujoco.MjvCamera``) side by side.

    size: (width, height) pixels of each view; a frame is (height, n_views * width, 3) uint8.
    ``render(data, decorate, floor, floor_rgba)``: ``decorate(scene, k)`` appends user geoms to
    view k after the model's own; ``floor`` (an ``overlay.FloorPicture``: ``extent``, ``res``)
    places ``floor_rgba``, a premultiplied-alpha RGBA picture, on the visible floor of every view.
    samples: off-screen multisampling (None keeps the model's; 0 is up to 4x faster in software).
    """

    def __init__(self, model, size=(640, 480), views=("overview",), max_geom: int = 20000, shadows: bool = False,
                 samples: int | None = None):
        self.width, self.height = int(size[0]), int(size[1])
        if self.width < 8 or self.height < 8:
            raise ValueError(f"render size must be at least 8 x 8 pixels, got {size}")
        views = list(views)
        if not views:
            raise ValueError("no views to render")
        total_w = len(views) * self.width
        self._ctx, _ = open_gl_context(total_w, self.height)  # first: it explains a missing mujoco
        self._con = None
        try:
            self.model = model
            self.cameras = [self._camera(v) for v in views]
            g = model.vis.global_
            g.offwidth, g.offheight = max(g.offwidth, total_w), max(g.offheight, self.height)  # visual-only
            if samples is not None:  # multisampling of the off-screen buffer (visual-only model setting)
                model.vis.quality.offsamples = int(samples)
            self.scene = mujoco.MjvScene(model, maxgeom=max_geom)
            self.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = bool(shadows)
            self._con = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_100)
        except BaseException:
            self.close()
            raise
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, self._con)
        self._con.readDepthMap = mujoco.mjtDepthMap.mjDEPTH_ZEROFAR
        self.option = mujoco.MjvOption()
        self._pert = mujoco.MjvPerturb()
        self._rgb = np.empty((self.height, total_w, 3), np.uint8)
        self._depth = np.empty((self.height, total_w), np.float32)
        self._full = mujoco.MjrRect(0, 0, total_w, self.height)
        self.gl_cameras: list[GLCamera] = []
        self._floor_cache: dict = {}

    def _camera(self, view):
        if isinstance(view, mujoco.MjvCamera):
            return view
        cid = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_CAMERA, str(view))
        if cid < 0:
            names = [mujoco.mj_id2name(self.model, mujoco.mjtObj.mjOBJ_CAMERA, i) for i in range(self.model.ncam)]
            raise ValueError(f"no camera named {view!r} in the model (cameras: {', '.join(map(str, names)) or 'none'})")
        cam = mujoco.MjvCamera()
        cam.type = mujoco.mjtCamera.mjCAMERA_FIXED
        cam.fixedcamid = cid
        return cam

    def render(self, data, decorate=None, floor=None, floor_rgba: np.ndarray | None = None) -> np.ndarray:
        """One frame (height, n * width, 3) uint8 RGB; ``floor_rgba`` the picture over ``floor``."""
        self._ctx.make_current()
        self.gl_cameras = []
        for k, cam in enumerate(self.cameras):
            mujoco.mjv_updateScene(self.model, data, self.option, self._pert, cam, mujoco.mjtCatBit.mjCAT_ALL,
                                   self.scene)
            if decorate is not None:
                decorate(self.scene, k)
            viewport = mujoco.MjrRect(k * self.width, 0, self.width, self.height)
            mujoco.mjr_render(viewport, self.scene, self._con)
            self.gl_cameras.append(GLCamera(self.scene))
        want_depth = floor is not None and floor_rgba is not None
        mujoco.mjr_readPixels(self._rgb, self._depth if want_depth else None, self._full, self._con)
        rgb = self._rgb[::-1].copy()
        if want_depth:
            depth = self._depth[::-1]
            for k, gl in enumerate(self.gl_cameras):
                sl = slice(k * self.width, (k + 1) * self.width)
                self._blend_floor(k, rgb[:, sl], depth[:, sl], gl, floor, floor_rgba)
        return rgb

    def _blend_floor(self, k: int, rgb, depth_raw, gl: GLCamera, floor, picture) -> None:
        """Blend ``picture`` (premultiplied RGBA over ``floor.extent``) onto the visible floor pixels."""
        if gl.orthographic:
            return  # not needed by our cameras
        w, h = self.width, self.height
        x0, y0 = floor.extent[:2]
        res = floor.res
        A = np.array([[res, 0.0, x0 + 0.5 * res], [0.0, res, y0 + 0.5 * res], [0.0, 0.0, 1.0]])
        H = gl.floor_homography(w, h) @ A
        warped = cv2.warpPerspective(picture, H, (w, h), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT,
                                     borderValue=(0, 0, 0, 0))
        alpha = warped[..., 3]
        if not alpha.any():
            return
        z = gl.depth_from_buffer(depth_raw)  # rendered depth vs the floor plane's
        key = gl.key(w, h)
        if self._floor_cache.get(k, (None,))[0] != key:
            zf = gl.floor_depth(w, h)
            self._floor_cache[k] = (key, zf, np.float32(0.02) + np.float32(5e-4) * zf)
        _, zf, tol = self._floor_cache[k]
        m = (np.abs(z - zf) < tol).view(np.uint8)
        a = cv2.multiply(alpha, m)
        pm = cv2.multiply(warped[..., :3], cv2.merge([m, m, m]))
        rgb[:] = cv2.add(cv2.multiply(rgb, cv2.merge([255 - a] * 3), scale=1.0 / 255), pm)

    def close(self) -> None:
        """Free the GL resources (idempotent)."""
        if self._con is not None:
            self._ctx.make_current()
            self._con.free()
            self._con = None
        if self._ctx is not None:
            self._ctx.free()
            self._ctx = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
