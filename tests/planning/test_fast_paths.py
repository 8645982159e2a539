"""The shortcuts taken for speed give what the general code gives, bit for bit: the batched edge
temperatures of the predictive policy, the few-segment collision check, the ring memory."""
import numpy as np

from planning import CollisionWorld
from planning.danger import OnboardMemory
from planning.weights import EdgeTemperatures
from simulation.environment import Box

MOTES = np.stack(np.meshgrid(np.arange(0, 61, 10.0), np.arange(0, 61, 10.0)), -1).reshape(-1, 2)


def test_series_gives_every_column_as_update_does():
    rng = np.random.default_rng(4)
    a = rng.uniform(0, 60, (150, 2))
    b = a + rng.normal(0, 6, (150, 2))
    b[:3] = a[:3]  # zero-length edges
    model = EdgeTemperatures(a, b, 30, MOTES, np.full(len(MOTES), 10.0))
    ref = EdgeTemperatures(a, b, 30, MOTES, np.full(len(MOTES), 10.0))
    for step in range(4):
        sites = rng.uniform(0, 60, (40, 2))
        for m in (model, ref):
            m.add_sensors(sites, np.full(len(sites), 1.0))
        n_b = 6
        value = rng.uniform(0, 300, (len(MOTES), n_b))
        has = rng.random((len(MOTES), n_b)) < 0.8
        value[:, 1], has[:, 1] = value[:, 0], has[:, 0]  # a repeated column
        site_v = rng.uniform(0, 300, (ref.n_added, n_b))
        site_h = rng.random((ref.n_added, n_b)) < 0.9
        got = model.series(value, has, site_v, site_h, 20.0)
        for col in range(n_b):
            ref.update(value[:, col], has[:, col], site_v[:, col], site_h[:, col], 20.0)
            assert got[col].tobytes() == ref.t_edge.tobytes()


def test_few_segments_are_checked_as_many_are():
    world = CollisionWorld([Box(30.0, 42.0, 6.0, 4.0), Box(15.0, 30.0, 3.0, 10.0), Box(45.0, 15.0, 8.0, 2.0)],
                           (0.0, 0.0, 60.0, 60.0), 0.3)
    rng = np.random.default_rng(1)
    a = rng.uniform(-2, 62, (400, 2))
    b = a + rng.normal(0, 1, (400, 1)) * rng.choice([0.0, 2.0, 20.0], (400, 1)) * rng.normal(0, 1, (400, 2))
    for radius in (None, 0.3):
        many = world.segments_free(a, b, radius)  # the numpy path
        few = np.concatenate([world.segments_free(a[i:i + 2], b[i:i + 2], radius) for i in range(0, len(a), 2)])
        np.testing.assert_array_equal(few, many)
        assert 0.1 < many.mean() < 0.9  # both outcomes are exercised


def test_ring_memory_groups_readings_per_site_in_reading_order():
    rng = np.random.default_rng(3)
    mem = OnboardMemory((1.0, -2.0), 0.5)
    ref: dict[tuple[int, int], tuple[float, float]] = {}  # site -> (temp, time)
    order: list[tuple[int, int]] = []
    for step in range(60):
        pos = rng.uniform(0, 4, (16, 2))
        val = rng.normal(40, 10, 16)
        t = float(step if step % 5 else step - 3)  # some readings arrive late
        created = mem.add(pos, val, t)
        ij = np.rint((pos - mem.origin) / mem.spacing).astype(np.int64)
        groups: dict[tuple[int, int], list[float]] = {}
        for key, v in zip(map(tuple, ij.tolist()), val.tolist()):
            groups.setdefault(key, []).append(v)
        fresh = sorted(k for k in groups if k not in ref)
        assert created.tolist() == list(range(len(order), len(order) + len(fresh)))
        order += fresh
        for key, vs in groups.items():
            if key not in ref or ref[key][1] <= t:
                total = 0.0
                for v in vs:
                    total += v
                ref[key] = (total / len(vs), t)
    np.testing.assert_array_equal(mem.sites, mem.origin + np.array(order) * mem.spacing)
    np.testing.assert_array_equal(mem.temps, [ref[k][0] for k in order])
    np.testing.assert_array_equal(mem.times, [ref[k][1] for k in order])


def test_distinct_rows_equal_numpys_unique_rows():
    """The covering sets' distinct rows by one lexsort: np.unique(axis=0)'s rows, order and inverse."""
    import scipy.sparse as sp

    from planning.weights import _distinct_rows

    rng = np.random.default_rng(5)
    for trial in range(300):
        n, k = int(rng.integers(0, 60)), int(rng.integers(1, 9))
        m = sp.csr_matrix((rng.random((n, k)) < rng.uniform(0.05, 0.6)).astype(float))
        ptr, cols, inverse = _distinct_rows(m)
        lens = np.diff(m.indptr)
        pad = np.full((n, max(int(lens.max()) if n else 0, 1)), -1, np.int64)
        for i in range(n):
            pad[i, :lens[i]] = np.sort(m.indices[m.indptr[i]:m.indptr[i + 1]])
        rows, inv = np.unique(pad, axis=0, return_inverse=True)
        assert np.array_equal(inverse, inv.reshape(-1)), trial
        assert np.array_equal(ptr, np.concatenate([[0], np.cumsum((rows >= 0).sum(axis=1))])), trial
        assert np.array_equal(cols, rows[rows >= 0]), trial
