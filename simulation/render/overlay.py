"""What the videos draw on top of the MuJoCo world: scene markers, the floor picture, captions.

Three kinds of drawing, each where it looks right and costs least:

* in the 3-D scene (MuJoCo user geoms appended to an ``MjvScene`` after ``mjv_updateScene``):
  the planned path, motes, the query tree, the sensor ring - correctly occluded and lit;
* on the floor (an RGBA picture in world coordinates that ``SceneRenderer`` projects into each
  view): the fire's temperature field with the contour of a given safety threshold, and the
  faint roadmap;
* on the image (OpenCV text): captions and the legend.

Units: m, degC; colours are RGBA floats in [0, 1] for geoms and uint8 RGB(A) for pictures.
"""
from __future__ import annotations

import math

import cv2
import numpy as np

from simulation.render.gl import mujoco

#: Temperature (degC) -> colour anchors of the fire colour map (dark red, orange, yellow, white).
FIRE_ANCHORS_C = (20.0, 45.0, 70.0, 150.0, 300.0, 600.0)
FIRE_ANCHORS_RGB = ((90, 0, 0), (170, 20, 0), (235, 80, 0), (255, 150, 0), (255, 225, 50), (255, 255, 220))
#: Below this temperature (degC) the floor shows through; the fire is FIRE_ALPHA opaque from the threshold on.
FIRE_VISIBLE_C = 30.0
FIRE_ALPHA = 0.8
CONTOUR_RGB = (0, 255, 255)

#: Mote colours (RGBA) by state name, and the legend's label of each state in the order shown.
#: The names are the network's (``EpisodeLike.mote_state_names``, the name of each value the
#: network's ``mote_states(t)`` returns); the overlay only knows their colours.
MOTE_RGBA = {
    "outside": (0.75, 0.75, 0.80, 1.0),  # outside the query: pale grey
    "answering": (0.10, 0.85, 0.20, 1.0),  # answering (spatiotemporal): green
    "border": (1.00, 0.85, 0.00, 1.0),  # border (flag on, forwarded): yellow
    "quiet": (0.20, 0.45, 1.00, 1.0),  # quiet (flag off, not forwarded): blue
    "dead": (0.05, 0.05, 0.05, 1.0),  # dead: black
}
MOTE_LEGEND = (("answering", "answering"), ("border", "border"), ("quiet", "silent"), ("dead", "dead"),
               ("outside", "outside"))
ONBOARD_MOTE_RGBA = (0.75, 0.75, 0.80, 1.0)  # motes of a run without a network
TREE_RGBA = (0.35, 0.9, 1.0, 0.9)
PATH_RGBA = (0.1, 1.0, 0.3, 1.0)
ROADMAP_RGBA = (255, 255, 255, 70)  # uint8, on the floor picture


def mote_rgba(states: np.ndarray, names) -> np.ndarray:
    """(M, 4) float RGBA of mote states: values indexing ``names``, state names of ``MOTE_RGBA``."""
    missing = [n for n in names if n not in MOTE_RGBA]
    if missing:
        raise ValueError(f"mote state {missing[0]!r} has no colour (coloured: {', '.join(MOTE_RGBA)})")
    table = np.array([MOTE_RGBA[n] for n in names], dtype=float).reshape(-1, 4)
    return table[np.asarray(states, dtype=np.int64)]


def legend_items(seen_states, names) -> list[tuple[tuple[int, int, int], str]]:
    """Legend rows [(uint8 RGB, label)] of the mote states among ``seen_states`` (values indexing
    ``names``), in ``MOTE_LEGEND`` order."""
    seen = {names[int(s)] for s in seen_states}
    return [(tuple(int(255 * c) for c in MOTE_RGBA[name][:3]), label) for name, label in MOTE_LEGEND
            if name in seen]


def marker_scale(bounds) -> float:
    """A length (m) for markers that stay visible in the overview of an arena of ``bounds``."""
    return max(bounds[2] - bounds[0], bounds[3] - bounds[1])


_LUT = None


def fire_lut() -> np.ndarray:
    """(1024, 3) uint8 RGB colour for temperature index ``(T - 20) / 0.6`` (20..634 degC)."""
    global _LUT
    if _LUT is None:
        t = 20.0 + 0.6 * np.arange(1024)
        _LUT = np.stack([np.interp(t, FIRE_ANCHORS_C, [c[k] for c in FIRE_ANCHORS_RGB]) for k in range(3)],
                        axis=1).astype(np.uint8)
    return _LUT


def fire_lut256() -> np.ndarray:
    """(256, 1, 3) uint8 RGB for cv2.LUT: index k is (20 + 2.4 k) degC."""
    return np.ascontiguousarray(fire_lut()[::4][:256]).reshape(256, 1, 3)


def fire_colours(temps: np.ndarray) -> np.ndarray:
    """uint8 RGB of the fire colour map for an array of temperatures (degC); shape (..., 3)."""
    idx = np.clip((np.asarray(temps, dtype=np.float32) - 20.0) / 0.6, 0, 1023).astype(np.int32)
    return fire_lut()[idx]


# ------------------------------------------------------------------------- the floor picture
class FloorPicture:
    """An RGBA picture lying on the floor over ``extent`` = (x0, y0, x1, y1) m.

    Pixel (i, j) (row i along +y, column j along +x) covers world x0 + (j .. j+1) * res,
    y0 + (i .. i+1) * res. ``base`` is a static layer (the roadmap) composited under the fire.
    """

    def __init__(self, extent, max_pixels: int = 800):
        x0, y0, x1, y1 = (float(v) for v in extent)
        self.extent = (x0, y0, x1, y1)
        self.res = max(x1 - x0, y1 - y0) / max_pixels  # m per pixel
        self.shape = (max(1, int(math.ceil((y1 - y0) / self.res))), max(1, int(math.ceil((x1 - x0) / self.res))))
        self.base = np.zeros((*self.shape, 4), np.uint8)
        self._pm_src = self._pm_cache = None

    def to_pixels(self, xy) -> np.ndarray:
        """World (N, 2) m -> picture (N, 2) pixel coordinates (column, row), float."""
        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        return (xy - self.extent[:2]) / self.res

    def draw_roadmap(self, nodes, edges, rgba=ROADMAP_RGBA) -> None:
        """Draw roadmap edges (E, 2) between nodes (N, 2) m as thin lines into the base layer."""
        nodes = np.asarray(nodes, dtype=float).reshape(-1, 2)
        edges = np.asarray(edges, dtype=np.int64).reshape(-1, 2)
        if not len(edges):
            return
        p = np.round(self.to_pixels(nodes) * 16).astype(np.int32)  # 4 fractional bits
        lines = np.stack([p[edges[:, 0]], p[edges[:, 1]]], axis=1)
        self.base = self.base.copy()  # a new layer object: the premultiplied cache follows it
        cv2.polylines(self.base, list(lines), False, tuple(int(c) for c in rgba), 1, cv2.LINE_AA, shift=4)
        r = max(1, int(round(0.004 * max(self.shape))))
        for c in p:
            cv2.circle(self.base, tuple(int(v) for v in c), r * 16, tuple(int(v) for v in rgba[:3]) + (140,), -1,
                       cv2.LINE_AA, shift=4)

    def with_fire(self, fire, t: float, threshold_c: float) -> np.ndarray:
        """The picture at fire time t (s), premultiplied RGBA uint8: fire colours (clear below
        ``FIRE_VISIBLE_C``, ``FIRE_ALPHA`` opaque from ``threshold_c`` degC on) over the base
        layer, and the ``threshold_c`` contour in ``CONTOUR_RGB``."""
        if not threshold_c > FIRE_VISIBLE_C:
            raise ValueError(f"contour threshold {threshold_c} degC must be above {FIRE_VISIBLE_C} degC")
        temps = fire.frame(t).astype(np.float32)
        fx0, fy0 = fire.origin
        s = fire.cell / self.res  # fire grid -> picture: cell centres at origin + (k + 0.5) cell
        M = np.array([[s, 0, (fx0 - self.extent[0]) / self.res + 0.5 * s - 0.5],
                      [0, s, (fy0 - self.extent[1]) / self.res + 0.5 * s - 0.5]])
        T = cv2.warpAffine(temps, M, (self.shape[1], self.shape[0]), flags=cv2.INTER_LINEAR,
                           borderMode=cv2.BORDER_REPLICATE)
        idx = cv2.convertScaleAbs(cv2.max(T, 20.0), alpha=1.0 / 2.4, beta=-20.0 / 2.4)
        rgb = cv2.LUT(cv2.merge([idx, idx, idx]), fire_lut256())
        k = FIRE_ALPHA * 255.0 / (threshold_c - FIRE_VISIBLE_C)
        a = cv2.min(cv2.convertScaleAbs(cv2.max(T, FIRE_VISIBLE_C), alpha=k, beta=-FIRE_VISIBLE_C * k),
                    int(FIRE_ALPHA * 255))
        a3 = cv2.merge([a, a, a])
        pm = cv2.add(cv2.multiply(rgb, a3, scale=1.0 / 255), cv2.multiply(self._base_pm, 255 - a3, scale=1.0 / 255))
        alpha = cv2.add(a, cv2.multiply(self.base[..., 3], 255 - a, scale=1.0 / 255))
        hot = (T >= threshold_c).astype(np.uint8)
        edge = cv2.morphologyEx(hot, cv2.MORPH_GRADIENT, np.ones((3, 3), np.uint8)) > 0
        out = cv2.merge([pm, alpha])
        out[edge] = (*CONTOUR_RGB, 255)
        return out

    @property
    def _base_pm(self) -> np.ndarray:
        """The base layer's colour premultiplied by its alpha (uint8 RGB), cached."""
        if self._pm_src is not self.base:
            a = self.base[..., 3]
            self._pm_cache = cv2.multiply(self.base[..., :3], cv2.merge([a, a, a]), scale=1.0 / 255)
            self._pm_src = self.base
        return self._pm_cache


# ------------------------------------------------------------------------- scene geoms
def _next_geom(scene):
    if scene.ngeom >= scene.maxgeom:
        return None
    g = scene.geoms[scene.ngeom]
    scene.ngeom += 1
    return g


def add_sphere(scene, pos, radius: float, rgba) -> None:
    """A sphere of ``radius`` (m) at world ``pos`` (3,) m."""
    g = _next_geom(scene)
    if g is None:
        return
    mujoco.mjv_initGeom(g, mujoco.mjtGeom.mjGEOM_SPHERE, np.array([radius, 0, 0], float),
                        np.asarray(pos, float), np.eye(3).ravel(), np.asarray(rgba, np.float32))


def add_disc(scene, pos, radius: float, height: float, rgba) -> None:
    """A flat cylinder (radius, half-height m) standing on world ``pos``."""
    g = _next_geom(scene)
    if g is None:
        return
    mujoco.mjv_initGeom(g, mujoco.mjtGeom.mjGEOM_CYLINDER, np.array([radius, radius, height], float),
                        np.asarray(pos, float), np.eye(3).ravel(), np.asarray(rgba, np.float32))


def add_segments(scene, p0, p1, rgba, width: float) -> None:
    """Lines p0[k] -> p1[k] ((N, 3) m), ``width`` pixels wide."""
    geom = mujoco.mjtGeom.mjGEOM_LINE
    p0 = np.asarray(p0, float).reshape(-1, 3)
    p1 = np.asarray(p1, float).reshape(-1, 3)
    rgba = np.asarray(rgba, np.float32)
    z3, eye = np.zeros(3), np.eye(3).ravel()
    for a, b in zip(p0, p1):
        g = _next_geom(scene)
        if g is None:
            return
        mujoco.mjv_initGeom(g, geom, z3, z3, eye, rgba)
        mujoco.mjv_connector(g, geom, width, a, b)


def add_polyline(scene, xy, z: float, rgba, width: float) -> None:
    """A polyline over (K, 2) floor points (m) at height z (m), ``width`` pixels wide."""
    xy = np.asarray(xy, float).reshape(-1, 2)
    if len(xy) < 2:
        return
    p = np.column_stack([xy, np.full(len(xy), z)])
    add_segments(scene, p[:-1], p[1:], rgba, width)


# ------------------------------------------------------------------------- captions
def put_caption(img: np.ndarray, lines, origin=(8, 8), scale: float | None = None) -> None:
    """Write text lines (top-left, white on a dark band) into an RGB uint8 image in place."""
    h = img.shape[0]
    scale = scale if scale is not None else max(0.35, h / 900.0)
    th = max(1, int(round(scale * 1.6)))
    font = cv2.FONT_HERSHEY_SIMPLEX
    x, y = origin
    sizes = [cv2.getTextSize(s, font, scale, th)[0] for s in lines]
    if not sizes:
        return
    lh = max(s[1] for s in sizes) + int(8 * scale) + 2
    w = max(s[0] for s in sizes) + 8
    y1 = min(h, y + lh * len(lines) + 4)
    x1 = min(img.shape[1], x + w)
    band = img[y:y1, x:x1]
    band[:] = (band * 0.45).astype(np.uint8)
    for k, s in enumerate(lines):
        cv2.putText(img, s, (x + 4, y + lh * (k + 1) - 2), font, scale, (255, 255, 255), th, cv2.LINE_AA)


def put_legend(img: np.ndarray, items, origin) -> None:
    """Colour swatches with labels: items = [(rgb uint8 tuple, label)], drawn from ``origin`` down."""
    h = img.shape[0]
    scale = max(0.3, h / 1100.0)
    th = max(1, int(round(scale * 1.5)))
    font = cv2.FONT_HERSHEY_SIMPLEX
    x, y = origin
    step = int(22 * scale / 0.45)
    for k, (rgb, label) in enumerate(items):
        yy = y + k * step
        cv2.rectangle(img, (x, yy), (x + step // 2, yy + step // 2), tuple(int(c) for c in rgb), -1)
        cv2.putText(img, label, (x + step // 2 + 4, yy + step // 2), font, scale, (255, 255, 255), th, cv2.LINE_AA)
