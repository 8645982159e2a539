"""FireField: gas temperature at sensor height over time on a grid, stored and replayed like FDS output.

``fire_for(env)`` computes the field once per environment (``model.simulate``) or loads it from
a cache folder keyed by everything that determines it. Files are ``.npz`` (no pickles), written
atomically; a file that fails to load or check is recomputed, never used.
"""
from __future__ import annotations

import hashlib
import json
import math
import sys
import zipfile
from pathlib import Path
from typing import Callable

import numpy as np

from simulation.fire import model
from simulation.fire.model import FireParams
from simulation import cache
from simulation.files import atomic_path

#: Bumped by hand for changes of the file format (the model's numbers: ``model.FIRE_MODEL_VERSION``).
FORMAT_VERSION = 1
AMBIENT_C = 20.0
#: Cache files of computed fields: ``fire-<environment>-<key>.npz``.
CACHE_PATTERN = "fire-*.npz"


class FireField:
    """Gas temperature at sensor height (degC) over time on a regular grid, like FDS output.

    times: (T,) frame times (s), uniform from 0 to t_end. Cell (i, j) (row i along y, column j
    along x) is centred at origin + ((j + 0.5) cell, (i + 0.5) cell). Temperatures are held as
    ``codes``: uint16 excess over ``ambient_c`` in steps of ``scale`` = 1/16 K (values below
    ambient are stored as ambient). Give either ``excess`` (K, float) or ``codes``.
    bounds: the region where sampling is allowed (defaults to the grid's extent).
    t_ignite / t_burnout: optional per-cell ignition and burn-out times (s, inf if never).
    """

    def __init__(self, times, excess, origin, cell, ambient_c=AMBIENT_C, bounds=None, t_ignite=None,
                 t_burnout=None, load=None, meta=None, codes=None):
        times = np.asarray(times, dtype=float)
        if codes is None:
            codes = model.encode_excess(np.asarray(excess, dtype=np.float32))
        excess = codes = np.asarray(codes, dtype=np.uint16)
        if excess.ndim != 3 or times.ndim != 1 or len(times) != excess.shape[0] or len(times) < 2:
            raise ValueError("fire field: need times (T,) and temperatures (T, ny, nx) with T >= 2")
        if times[0] != 0.0 or np.any(np.diff(times) <= 0):
            raise ValueError("fire field: times must start at 0 and increase")
        dts = np.diff(times)
        if not np.allclose(dts, dts[0], rtol=1e-6, atol=1e-9):
            raise ValueError("fire field: times must be uniformly spaced")
        self.times = times
        self.t_end = float(times[-1])
        self.dt = float(dts[0])
        self.codes = codes
        self.scale = model.TEMP_CODE_K
        self.ny, self.nx = codes.shape[1:]
        self.origin = (float(origin[0]), float(origin[1]))
        self.cell = float(cell)
        self.ambient_c = float(ambient_c)
        ext = (self.origin[0], self.origin[1], self.origin[0] + self.nx * self.cell, self.origin[1] + self.ny * self.cell)
        self.bounds = tuple(float(b) for b in (bounds if bounds is not None else ext))
        shape = (self.ny, self.nx)
        self.t_ignite = np.full(shape, np.inf, np.float32) if t_ignite is None else np.asarray(t_ignite, np.float32)
        self.t_burnout = np.full(shape, np.inf, np.float32) if t_burnout is None else np.asarray(t_burnout, np.float32)
        self.load = np.zeros(shape, np.float32) if load is None else np.asarray(load, np.float32)
        self.meta = dict(meta or {})
        self._flat = self.codes.reshape(len(times), -1)

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_grid(cls, times, temps, origin, cell, ambient_c=AMBIENT_C, **kw) -> "FireField":
        """From temperatures (T, ny, nx) in degC, e.g. FDS slice output resampled to a grid."""
        return cls(times, np.asarray(temps, dtype=np.float32) - np.float32(ambient_c), origin, cell, ambient_c, **kw)

    # ------------------------------------------------------------------ sampling
    def _check_t(self, t: float) -> tuple[int, float]:
        if not (0.0 <= t <= self.t_end):
            raise ValueError(f"fire field: time {t} s is outside [0, {self.t_end}] s")
        k = min(int(t / self.dt), len(self.times) - 2)
        return k, (t - self.times[k]) / self.dt

    def _weights(self, points, clamp: bool = False):
        pts = np.asarray(points, dtype=float).reshape(-1, 2)
        x, y = pts[:, 0], pts[:, 1]
        x0, y0, x1, y1 = self.bounds
        if clamp:
            x, y = np.clip(x, x0, x1), np.clip(y, y0, y1)
        else:
            eps = 1e-9 * max(1.0, abs(x1) + abs(y1))
            bad = ~((x >= x0 - eps) & (x <= x1 + eps) & (y >= y0 - eps) & (y <= y1 + eps))
            if bad.any():
                i = int(np.argmax(bad))
                raise ValueError(f"fire field: point ({x[i]:.3f}, {y[i]:.3f}) m is outside the arena {self.bounds}")
        fx = (x - self.origin[0]) / self.cell - 0.5
        fy = (y - self.origin[1]) / self.cell - 0.5
        j0 = np.clip(np.floor(fx).astype(np.int64), 0, max(self.nx - 2, 0))
        i0 = np.clip(np.floor(fy).astype(np.int64), 0, max(self.ny - 2, 0))
        tx = np.clip(fx - j0, 0.0, 1.0) if self.nx > 1 else np.zeros_like(fx)
        ty = np.clip(fy - i0, 0.0, 1.0) if self.ny > 1 else np.zeros_like(fy)
        j1 = np.minimum(j0 + 1, self.nx - 1)
        i1 = np.minimum(i0 + 1, self.ny - 1)
        idx = np.stack([i0 * self.nx + j0, i0 * self.nx + j1, i1 * self.nx + j0, i1 * self.nx + j1], axis=1)
        w = np.stack([(1 - tx) * (1 - ty), tx * (1 - ty), (1 - tx) * ty, tx * ty], axis=1)
        return idx, (w * self.scale).astype(np.float32)  # weights in K per code

    def sample(self, points: np.ndarray, t: float, clamp: bool = False) -> np.ndarray:
        """Temperatures (degC) at (N, 2) points (m) and time t (s): bilinear in space, linear in time.

        Raises ValueError for a time outside [0, t_end] or a point outside the arena, unless
        ``clamp`` (points are then moved to the nearest arena edge, e.g. for sensors beyond a wall).
        """
        idx, w = self._weights(points, clamp)
        return self._eval(idx, w, t)

    def sample_along(self, points: np.ndarray, times: np.ndarray, clamp: bool = True) -> np.ndarray:
        """Temperatures (degC) at (N, 2) points (m), each at its own time (N,) s: what a robot
        passing the points at those times meets. Times past the fire's end read its last frame."""
        idx, w = self._weights(points, clamp)
        t = np.clip(np.asarray(times, dtype=float).reshape(-1), 0.0, self.t_end)
        k = np.minimum((t / self.dt).astype(np.int64), len(self.times) - 2)
        a = ((t - self.times[k]) / self.dt)[:, None]
        v0 = self._flat[k[:, None], idx]
        v1 = self._flat[k[:, None] + 1, idx]
        return self.ambient_c + ((v0 + a * (v1.astype(np.float64) - v0)) * w).sum(axis=1)

    def point(self, x: float, y: float, t: float) -> float:
        """Temperature (degC) at one point (m) and time (s): ``sample`` for a single point without
        array overhead (the episode reads the robot's base every control step)."""
        x0, y0, x1, y1 = self.bounds
        if not (x0 <= x <= x1 and y0 <= y <= y1):
            return float(self.sample(np.array([[x, y]]), t)[0])  # the error message, or the edge
        k, a = self._check_t(t)
        fx = (x - self.origin[0]) / self.cell - 0.5
        fy = (y - self.origin[1]) / self.cell - 0.5
        j0 = min(max(math.floor(fx), 0), max(self.nx - 2, 0))
        i0 = min(max(math.floor(fy), 0), max(self.ny - 2, 0))
        tx = min(max(fx - j0, 0.0), 1.0) if self.nx > 1 else 0.0
        ty = min(max(fy - i0, 0.0), 1.0) if self.ny > 1 else 0.0
        j1, i1 = min(j0 + 1, self.nx - 1), min(i0 + 1, self.ny - 1)
        f0, f1 = self.codes[k], self.codes[k + 1]

        def bilinear(f) -> float:
            return ((1 - ty) * ((1 - tx) * float(f[i0, j0]) + tx * float(f[i0, j1]))
                    + ty * ((1 - tx) * float(f[i1, j0]) + tx * float(f[i1, j1])))

        v0, v1 = bilinear(f0), bilinear(f1)
        return self.ambient_c + float(self.scale) * (v0 + a * (v1 - v0))

    def _eval(self, idx, w, t):
        k, a = self._check_t(t)
        v0 = (self._flat[k].take(idx) * w).sum(axis=1)
        v1 = (self._flat[k + 1].take(idx) * w).sum(axis=1)
        return self.ambient_c + v0 + a * (v1 - v0)

    def sampler(self, points: np.ndarray, clamp: bool = False) -> Callable[[float], np.ndarray]:
        """A function t -> temperatures (degC) at the fixed ``points`` (weights precomputed)."""
        idx, w = self._weights(points, clamp)
        flat, dt, n, amb, t_end, times = self._flat, self.dt, len(self.times), self.ambient_c, self.t_end, self.times

        def at(t: float) -> np.ndarray:
            if not (0.0 <= t <= t_end):
                raise ValueError(f"fire field: time {t} s is outside [0, {t_end}] s")
            k = min(int(t / dt), n - 2)
            a = (t - times[k]) / dt
            v0 = np.einsum("ij,ij->i", flat[k].take(idx), w)
            v1 = np.einsum("ij,ij->i", flat[k + 1].take(idx), w)
            return amb + v0 + a * (v1 - v0)

        return at

    def frame(self, t: float) -> np.ndarray:
        """(ny, nx) temperature grid (degC) at time t (linear between stored frames)."""
        k, a = self._check_t(t)
        f0 = self.codes[k] * np.float32(self.scale)
        f1 = self.codes[k + 1] * np.float32(self.scale)
        return self.ambient_c + f0 + np.float32(a) * (f1 - f0)

    def stored(self, k: int) -> np.ndarray:
        """(ny, nx) temperature grid (degC) of stored frame k (time ``times[k]``)."""
        return self.ambient_c + self.codes[k] * np.float32(self.scale)

    def stored_at(self, k, rows, cols) -> np.ndarray:
        """``stored(k)[rows, cols]`` for index arrays k, rows, cols (broadcast together), the
        same numbers without building whole frames."""
        return self.ambient_c + self.codes[k, rows, cols] * np.float32(self.scale)

    def max_temp(self) -> float:
        """Highest stored temperature (degC)."""
        return self.ambient_c + float(self.codes.max()) * self.scale

    # ------------------------------------------------------------------ fire state
    def burning(self, t: float) -> np.ndarray:
        """(ny, nx) bool: cells flaming at time t."""
        return (self.t_ignite <= t) & (t < self.t_burnout)

    def burnt(self, t: float) -> np.ndarray:
        """(ny, nx) bool: cells ignited at or before t (burning or burnt out); never shrinks."""
        return self.t_ignite <= t

    def burnt_fraction(self, t: float) -> float:
        """Fraction of the grid ignited at or before t."""
        return float(self.burnt(t).mean())

    def cell_centres(self) -> tuple[np.ndarray, np.ndarray]:
        """(X, Y) (ny, nx) arrays of cell-centre coordinates (m)."""
        xs = self.origin[0] + (np.arange(self.nx) + 0.5) * self.cell
        ys = self.origin[1] + (np.arange(self.ny) + 0.5) * self.cell
        return np.meshgrid(xs, ys)

    # ------------------------------------------------------------------ storage
    def save(self, path: str | Path) -> None:
        """Write a compressed .npz atomically (temporary file in the same folder, then rename)."""
        with atomic_path(path) as tmp:
            arrays = dict(times=self.times, delta=None, frame_max=self.codes.max(axis=(1, 2)),
                          scale=np.array(self.scale), t_ignite=self.t_ignite, t_burnout=self.t_burnout, load=self.load,
                          geometry=np.array([*self.origin, self.cell, self.ambient_c, *self.bounds]),
                          meta=np.array(json.dumps(self.meta, sort_keys=True)))
            # an .npz as np.savez_compressed writes it, but at deflate level 1: 3x faster, ~30 % larger
            with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED, compresslevel=1) as zf:
                for name, arr in arrays.items():
                    with zf.open(name + ".npy", "w", force_zip64=True) as member:
                        if arr is None:
                            _write_deltas(member, self.codes)
                        else:
                            np.lib.format.write_array(member, np.asanyarray(arr), allow_pickle=False)

    @classmethod
    def load(cls, path: str | Path) -> "FireField":
        """Read a file written by ``save``; ValueError if it is missing parts, corrupt or truncated."""
        path = Path(path)
        try:
            with np.load(path, allow_pickle=False) as z:
                d = {k: z[k] for k in ("times", "delta", "frame_max", "scale", "t_ignite", "t_burnout", "load",
                                       "geometry", "meta")}
        except (OSError, EOFError, KeyError, ValueError, zipfile.BadZipFile) as exc:
            raise ValueError(f"{path}: not a readable fire field ({type(exc).__name__}: {exc})") from None
        g = d["geometry"]
        if g.shape != (8,) or not np.all(np.isfinite(g)):
            raise ValueError(f"{path}: bad geometry record")
        delta = d["delta"]
        shape = delta.shape[1:]
        if delta.dtype != np.uint16 or delta.ndim != 3 or any(d[k].shape != shape for k in ("t_ignite", "t_burnout", "load")):
            raise ValueError(f"{path}: inconsistent arrays")
        if float(d["scale"]) != model.TEMP_CODE_K:
            raise ValueError(f"{path}: temperature code step {float(d['scale'])} K is not {model.TEMP_CODE_K} K")
        codes = _decode_deltas(delta)
        if d["frame_max"].shape != (len(codes),) or not np.array_equal(codes.max(axis=(1, 2)), d["frame_max"]):
            raise ValueError(f"{path}: frames do not decode to their recorded maxima")
        return cls(d["times"], None, (g[0], g[1]), g[2], g[3], bounds=tuple(g[4:8]), codes=codes,
                   t_ignite=d["t_ignite"], t_burnout=d["t_burnout"], load=d["load"], meta=json.loads(str(d["meta"])))


def _write_deltas(member, codes: np.ndarray, chunk: int = 256) -> None:
    """Write ``codes`` (T, ny, nx) uint16 as the .npy of its frames' modular uint16 differences
    from the previous frame (the first from zeros; mostly zeros, so they compress well): the
    array ``np.diff(codes, axis=0, prepend=0)``, made and written ``chunk`` frames at a time."""
    header = {"descr": np.lib.format.dtype_to_descr(np.dtype(np.uint16)), "fortran_order": False,
              "shape": codes.shape}
    np.lib.format.write_array_header_1_0(member, header)
    prev = np.zeros(codes.shape[1:], np.uint16)
    for k0 in range(0, len(codes), chunk):
        block = np.ascontiguousarray(codes[k0:k0 + chunk], np.uint16)
        d = np.empty_like(block)
        np.subtract(block[0], prev, out=d[0])
        np.subtract(block[1:], block[:-1], out=d[1:])
        member.write(d.data)
        prev = block[-1]


def _decode_deltas(delta: np.ndarray) -> np.ndarray:
    """Frames from their modular uint16 differences (what ``save`` stores): the running sum over
    axis 0, frame by frame, in ``delta`` itself when it is writable. The same numbers as
    ``np.cumsum(delta, axis=0, dtype=np.uint16)``, without its strided walk along T (~25x faster)."""
    codes = delta if delta.flags.writeable else delta.copy()
    for k in range(1, len(codes)):
        np.add(codes[k - 1], codes[k], out=codes[k])
    return codes


# ---------------------------------------------------------------------- computing and caching


def cache_key(env, params: FireParams, seed: int) -> str:
    """SHA-256 over what determines a computed field: the environment, the fire parameters, the
    seed, the model's version (``model.FIRE_MODEL_VERSION``) and the file format."""
    blob = json.dumps({"env": env.to_dict(), "params": params.to_dict(), "seed": int(seed),
                       "model": model.FIRE_MODEL_VERSION, "format": FORMAT_VERSION}, sort_keys=True)
    return hashlib.sha256(blob.encode()).hexdigest()


def default_cache_dir() -> Path:
    """The user cache folder (``simulation.cache.cache_root``): $FIRENAV_CACHE, else
    $XDG_CACHE_HOME/firenav, else ~/.cache/firenav."""
    return cache.cache_root()


def cache_path(env, params: FireParams = FireParams(), seed: int = 0, cache_dir=None) -> Path:
    """Where ``fire_for`` keeps this field."""
    safe = "".join(c if c.isalnum() or c in "-_" else "_" for c in env.name)
    return Path(cache_dir or default_cache_dir()) / f"fire-{safe}-{cache_key(env, params, seed)[:20]}.npz"


def static_field(env, params: FireParams = FireParams(), falloff: float = 0.1) -> FireField:
    """Fixed hot zones (real-robot arena): hot_zone_temperature_c inside, ambient outside.

    Cells are at most 0.025 m; the temperature falls linearly to ambient over ``falloff`` m
    outside each zone. Constant over [0, duration].
    """
    cell = min(params.cell, 0.025)
    X, Y = model.cell_centres(env.bounds, cell)
    hot = np.zeros(X.shape)
    for z in env.hot_zones:
        x0, y0, x1, y1 = z.bounds
        d = np.hypot(np.maximum(np.maximum(x0 - X, X - x1), 0), np.maximum(np.maximum(y0 - Y, Y - y1), 0))
        hot = np.maximum(hot, np.clip(1.0 - d / falloff, 0.0, 1.0))
    excess = (env.hot_zone_temperature_c - params.ambient_c) * hot
    times = np.array([0.0, params.duration])
    return FireField(times, np.stack([excess, excess]), (env.bounds[0], env.bounds[1]), cell, params.ambient_c,
                     bounds=env.bounds, meta={"env": env.name, "kind": "static"})


def compute_field(env, params: FireParams = FireParams(), seed: int = 0, progress: bool = True) -> FireField:
    """Run the fire model on ``env`` (or build the static field for hot-zone arenas)."""
    if env.hot_zones:
        return static_field(env, params)
    run = model.simulate(env, params, seed, progress=progress)
    return FireField(run.times, None, (env.bounds[0], env.bounds[1]), params.cell, params.ambient_c,
                     bounds=env.bounds, codes=run.codes, t_ignite=run.t_ignite, t_burnout=run.t_burnout, load=run.load,
                     meta={"env": env.name, "kind": "model", "seed": int(seed), "fuel_draw": int(run.draw)})


def fire_for(env, params: FireParams = FireParams(), seed: int | None = None, cache_dir: str | Path | None = None,
             progress: bool = True) -> FireField:
    """The fire of ``env``: loaded from the cache if a valid file is there, else computed and stored.

    ``seed``: the fire's seed (default ``params.seed``).

    Cache key: ``cache_key``. A file that is corrupt, truncated or belongs to another key is
    recomputed and replaced. A hit marks the file used; after storing a new field, all but the
    ``cache.keep_count()`` most recently used fields in the folder are deleted (said on stderr).
    With ``params.source = "fds:PATH"`` the field is FDS output imported from PATH instead
    (``simulation.fire.fds``), read afresh on every call and not cached.
    """
    if params.source:
        from simulation.fire.fds import fire_from_source

        return fire_from_source(env, params)
    keep = cache.keep_count()  # a bad setting fails before any work
    seed = params.seed if seed is None else seed
    path = cache_path(env, params, seed, cache_dir)
    key = cache_key(env, params, seed)
    if path.exists():
        try:
            field = FireField.load(path)
            if field.meta.get("key") == key:
                cache.touch(path)
                return field
            reason = "key mismatch"
        except ValueError as exc:
            reason = str(exc)
        if progress:
            print(f"fire: cache file {path.name} unusable ({reason}); recomputing", file=sys.stderr)
    field = compute_field(env, params, seed, progress)
    field.meta["key"] = key
    field.save(path)
    cache.prune(path.parent, CACHE_PATTERN, keep, what="fire fields")
    return field


from simulation.fire.metrics import fire_metrics  # noqa: E402  (re-exported: the documented API)
