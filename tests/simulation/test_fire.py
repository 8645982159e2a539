"""Tests of the fire model and its FireField storage (small arenas, short horizons)."""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from simulation.environment import Box, Environment, Rect, grid_motes, real_robot_arena
from simulation.fire import field as field_mod
from simulation.fire.field import FireField, cache_path, compute_field, fire_for
from simulation.fire.metrics import fire_metrics
from simulation.fire.model import FireParams

L = 30.0
P = FireParams(duration=400.0)
#: uniform ground fuel, so geometry (beds, obstacles, breaks) alone decides where the fire goes
UNIFORM = dataclasses.replace(P, ground_bare_fraction=0.0, ground_cv=0.0)


def small_env(**kw) -> Environment:
    base = dict(name="small", bounds=(0.0, 0.0, L, L), start=(3.0, 3.0), goal=(27.0, 27.0), ignition=(15.0, 15.0),
                motes=grid_motes((0.0, 0.0, L, L), 4))
    base.update(kw)
    return Environment(**base)


@pytest.fixture(scope="module")
def fire():
    """A small arena with a fuel bed and an obstacle, burnt for 400 s."""
    env = small_env(fuel_beds=(Rect(20.0, 15.0, 8.0, 8.0),), obstacles=(Box(15.0, 22.0, 4.0, 2.0),))
    return env, compute_field(env, UNIFORM, seed=0, progress=False)


def test_ignition_at_centre(fire):
    env, f = fire
    X, Y = f.cell_centres()
    d = np.hypot(X - env.ignition[0], Y - env.ignition[1])
    first = f.t_ignite == 0.0
    assert first.any() and d[first].max() <= P.ignition_radius + 1e-9
    assert np.all(d[np.isfinite(f.t_ignite)] >= 0)
    hot = f.frame(30.0)
    i = np.unravel_index(np.argmax(hot), hot.shape)
    assert d[i] < 3.0
    # the fire spreads from there: later ignitions lie farther out on average
    late = (f.t_ignite > 200) & np.isfinite(f.t_ignite)
    early = (f.t_ignite > 0) & (f.t_ignite < 60)
    assert d[late].mean() > d[early].mean()


def test_burnt_area_never_shrinks(fire):
    _, f = fire
    fr = [f.burnt_fraction(t) for t in f.times]
    assert np.all(np.diff(fr) >= 0) and fr[-1] > fr[1] > 0
    ign = np.isfinite(f.t_ignite)
    assert np.all(f.t_burnout[ign] > f.t_ignite[ign])


def test_temperature_bounds(fire):
    _, f = fire
    T = np.stack([f.stored(k) for k in range(len(f.times))])
    assert T.min() >= P.ambient_c - 1e-3
    assert T.max() <= P.ceiling_c + 1.0
    assert T.max() > 300.0  # flames reach several hundred degC
    assert np.all(T[0] == P.ambient_c)  # ignition at t = 0, nothing hot yet


def test_burnt_out_cells_cool():
    """Burnt-out cells with no live flame within 3 m read below 70 degC within 30 s of burning out."""
    from scipy import ndimage

    f = compute_field(small_env(), UNIFORM, seed=0, progress=False)
    checked = 0
    for t in (250.0, 325.0, 400.0):
        near = ndimage.binary_dilation(f.burning(t), np.ones((3, 3), bool), iterations=int(3.0 / f.cell))
        old = (f.t_burnout <= t - 30.0) & ~near
        checked += old.sum()
        assert np.all(f.frame(t)[old] < 70.0)
    assert checked > 50


def test_no_spread_into_obstacles(fire):
    env, f = fire
    X, Y = f.cell_centres()
    o = env.obstacles[0]
    inside = (np.abs(X - o.cx) < o.sx / 2) & (np.abs(Y - o.cy) < o.sy / 2)
    assert inside.any() and np.all(np.isinf(f.t_ignite[inside]))
    behind = (np.abs(X - o.cx) < 1.0) & (Y > o.cy + o.sy / 2) & (Y < o.cy + o.sy / 2 + 2)
    assert np.isfinite(f.t_ignite[behind]).any()  # the fire goes around


@pytest.mark.parametrize("gap,crosses", [(0.0, True), (4.0, False)])
def test_fuel_break(gap, crosses):
    """Beds only (no ground fuel): the fire crosses touching beds but not a 4 m bare break."""
    a = Rect(8.0, 15.0, 12.0, 10.0)
    b = Rect(14.0 + gap + 4.0, 15.0, 8.0, 10.0)
    env = small_env(ignition=(8.0, 15.0), fuel_beds=(a, b))
    p = FireParams(duration=500.0, ground_load=0.0)
    f = compute_field(env, p, seed=0, progress=False)
    X, Y = f.cell_centres()
    in_b = b.contains(X, Y) & ~a.contains(X, Y)
    assert np.isfinite(f.t_ignite[a.contains(X, Y)]).mean() > 0.9
    assert bool(np.isfinite(f.t_ignite[in_b]).any()) == crosses


def test_wind_skews_spread():
    env = small_env()
    calm = compute_field(env, dataclasses.replace(UNIFORM, duration=200.0), progress=False)
    windy = compute_field(env, dataclasses.replace(UNIFORM, duration=200.0, wind=(2.0, 0.0)), progress=False)
    X, _ = calm.cell_centres()

    def reach(f, sign):
        ign = np.isfinite(f.t_ignite)
        return (sign * (X[ign] - 15.0)).max()

    assert abs(reach(calm, 1) - reach(calm, -1)) <= 1.0
    assert reach(windy, 1) > reach(windy, -1) + 2.0


def test_deterministic():
    env = small_env()
    p = dataclasses.replace(P, duration=120.0)
    a = compute_field(env, p, seed=3, progress=False)
    b = compute_field(env, p, seed=3, progress=False)
    c = compute_field(env, p, seed=4, progress=False)
    assert np.array_equal(a.codes, b.codes) and np.array_equal(a.t_ignite, b.t_ignite)
    assert not np.array_equal(a.load, c.load)


def test_cache_hit_and_miss(tmp_path, monkeypatch):
    env = small_env()
    p = dataclasses.replace(P, duration=60.0)
    first = fire_for(env, p, cache_dir=tmp_path, progress=False)
    path = cache_path(env, p, 0, tmp_path)
    assert path.exists() and not list(tmp_path.glob("*.tmp"))

    def boom(*a, **k):
        raise AssertionError("recomputed on a cache hit")

    monkeypatch.setattr(field_mod, "compute_field", boom)
    again = fire_for(env, p, cache_dir=tmp_path, progress=False)
    assert np.array_equal(first.codes, again.codes) and np.array_equal(first.times, again.times)
    changed = dataclasses.replace(p, ground_load=0.35)
    assert cache_path(env, changed, 0, tmp_path) != path
    with pytest.raises(AssertionError, match="recomputed"):
        fire_for(env, changed, cache_dir=tmp_path, progress=False)
    assert cache_path(env, p, 1, tmp_path) != path


@pytest.mark.parametrize("damage", ["truncate", "corrupt", "garbage"])
def test_damaged_cache_recomputed(tmp_path, damage):
    env = small_env()
    p = dataclasses.replace(P, duration=60.0)
    good = fire_for(env, p, cache_dir=tmp_path, progress=False)
    path = cache_path(env, p, 0, tmp_path)
    raw = bytearray(path.read_bytes())
    if damage == "truncate":
        raw = raw[: len(raw) // 2]
    elif damage == "corrupt":
        mid = len(raw) // 2
        raw[mid : mid + 64] = bytes(255 - x for x in raw[mid : mid + 64])
    else:
        raw = b"not a zip file at all"
    path.write_bytes(bytes(raw))
    with pytest.raises(ValueError):
        FireField.load(path)
    again = fire_for(env, p, cache_dir=tmp_path, progress=False)
    assert np.array_equal(good.codes, again.codes)
    FireField.load(path)  # replaced by a valid file


def test_sampling_matches_grid_and_interpolates():
    rng = np.random.default_rng(1)
    times = np.array([0.0, 2.0, 4.0])
    temps = 20.0 + rng.uniform(0, 500, (3, 4, 5))
    f = FireField.from_grid(times, temps, origin=(10.0, 20.0), cell=0.5)
    X, Y = f.cell_centres()
    pts = np.stack([X.ravel(), Y.ravel()], 1)
    stored = np.stack([f.stored(k) for k in range(3)])
    assert np.allclose(f.sample(pts, 2.0), stored[1].ravel(), atol=1e-3)
    assert np.allclose(f.sample(pts, 3.0), 0.5 * (stored[1] + stored[2]).ravel(), atol=1e-3)
    mid = np.array([[X[1, 1] + 0.25, Y[1, 1]], [X[1, 1] + 0.25, Y[1, 1] + 0.25]])
    g = stored[2]
    assert np.allclose(f.sample(mid, 4.0), [0.5 * (g[1, 1] + g[1, 2]), 0.25 * (g[1, 1] + g[1, 2] + g[2, 1] + g[2, 2])],
                       atol=1e-3)
    s = f.sampler(pts)
    for t in (0.0, 0.7, 3.99, 4.0):
        assert np.allclose(s(t), f.sample(pts, t), atol=1e-4)
    assert np.allclose(f.frame(1.0).ravel(), f.sample(pts, 1.0), atol=1e-3)
    with pytest.raises(ValueError, match="time"):
        f.sample(pts, 4.5)
    with pytest.raises(ValueError, match="time"):
        s(-0.1)
    with pytest.raises(ValueError, match="outside the arena"):
        f.sample(np.array([[9.9, 21.0]]), 1.0)
    assert np.allclose(f.sample(np.array([[9.0, 21.0]]), 1.0, clamp=True), f.sample(np.array([[10.0, 21.0]]), 1.0))
    # the one-point fast path agrees with sample, and refuses the same bad input
    xs = rng.uniform(10.0, 12.5, 50)
    ys = rng.uniform(20.0, 22.0, 50)
    ts = rng.uniform(0.0, 4.0, 50)
    for x, y, t in zip(xs, ys, ts):
        assert f.point(x, y, t) == pytest.approx(f.sample(np.array([[x, y]]), t)[0], abs=1e-3)
    with pytest.raises(ValueError, match="outside the arena"):
        f.point(9.9, 21.0, 1.0)
    with pytest.raises(ValueError, match="time"):
        f.point(11.0, 21.0, 4.5)


def test_save_load_roundtrip(tmp_path):
    f = FireField.from_grid([0.0, 1.0], np.full((2, 3, 3), 55.0), (0.0, 0.0), 1.0, meta={"k": "v"})
    f.save(tmp_path / "x.npz")
    g = FireField.load(tmp_path / "x.npz")
    assert np.array_equal(f.codes, g.codes) and g.meta == {"k": "v"} and g.cell == 1.0


def test_hot_zone_arena_is_static(tmp_path):
    env = real_robot_arena()
    f = fire_for(env, cache_dir=tmp_path, progress=False)
    z = env.hot_zones[0]
    assert f.t_end == FireParams().duration
    inside = np.array([[z.cx, z.cy], [z.cx + 0.4, z.cy - 0.4]])
    for t in (0.0, 400.0, f.t_end):
        assert np.allclose(f.sample(inside, t), env.hot_zone_temperature_c, atol=0.5)
        assert np.allclose(f.sample(np.array([[-0.5, 0.5], [-0.7, 2.7]]), t), 20.0)
    corners = np.array([[z.cx - 0.5, z.cy - 0.5], [z.cx + 0.5, z.cy + 0.5]])
    assert np.all(f.sample(corners, 500.0) > 70.0)  # the corner motes report high temperature
    m = fire_metrics(f, env, 70.0)
    assert 0 < m["frac_above_70_at_400s"] < 0.3


def test_metrics_small_env(fire):
    env, f = fire
    m = fire_metrics(f, env, 70.0)
    assert 0.0 < m["frac_above_70_at_400s"] <= 1.0 or m["frac_above_70_at_400s"] == 0.0
    assert m["burnt_fraction_end"] == pytest.approx(f.burnt_fraction(f.t_end))
    assert isinstance(m["diagonal_blocked_400_1000"], bool)
    assert m["max_temp_c"] > 300


@pytest.mark.parametrize("bad", [dict(cell=0.0), dict(duration=-1.0), dict(frame_interval=3.0, dt=2.0),
                                 dict(duration=3001.0), dict(ground_bare_fraction=1.5), dict(wind=(1.0,))])
def test_params_validated(bad):
    with pytest.raises(ValueError, match="fire\\."):
        FireParams(**bad)


def test_load_decodes_rising_and_falling_frames(tmp_path, fire):
    """Frames stored as modular uint16 differences (falling ones wrap) load back exactly."""
    _, f = fire
    codes = f.codes.copy()
    codes[-1] = codes[0]  # a frame far below its predecessor: negative differences
    g = FireField(f.times, None, f.origin, f.cell, f.ambient_c, codes=codes)
    g.save(tmp_path / "x.npz")
    h = FireField.load(tmp_path / "x.npz")
    assert np.array_equal(h.codes, codes) and h.codes.dtype == np.uint16
    delta = np.diff(codes, axis=0, prepend=np.zeros((1,) + codes.shape[1:], np.uint16))
    assert np.array_equal(field_mod._decode_deltas(delta.copy()), np.cumsum(delta, axis=0, dtype=np.uint16))
