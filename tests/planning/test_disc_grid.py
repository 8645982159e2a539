"""The grid lookups behind the start bounds hold every (point, sensor) pair within reach, each once."""
import numpy as np
import pytest

from planning.danger import OnboardMemory
from planning.disc_grid import LatticeIndex, PointGrid


def _within(points, centres, reach):
    d2 = ((points[:, None] - centres[None]) ** 2).sum(-1)
    return set(zip(*np.nonzero(d2 <= reach * reach)))


def _found(i, k):
    got = set(zip(i.tolist(), k.tolist()))
    assert len(got) == len(i)  # no pair twice
    return got


@pytest.mark.parametrize("radius", [10.0, 0.7])
def test_point_grid_holds_every_pair_within_reach(radius):
    rng = np.random.default_rng(2)
    motes = rng.uniform(0, 50, (40, 2))
    motes[:4] = np.round(motes[:4] / 5) * 5
    reach = radius * (1 + 1e-9) + 1e-9
    ang = rng.uniform(0, 2 * np.pi, 100)
    pts = np.concatenate([rng.uniform(-30, 80, (200, 2)),  # some far off the grid
                          motes[rng.integers(0, 40, 100)] + radius * np.column_stack([np.cos(ang), np.sin(ang)])])
    assert _within(pts, motes, reach) <= _found(*PointGrid(motes, reach).pairs(pts))
    assert len(PointGrid(np.zeros((0, 2)), reach).pairs(pts)[0]) == 0


def test_lattice_index_holds_every_site_within_reach_as_sites_arrive():
    rng = np.random.default_rng(3)
    mem = OnboardMemory((-3.0, 2.0), 0.5)
    reach = 1.0 * (1 + 1e-9) + 1e-9
    index = LatticeIndex(mem.origin, mem.spacing, reach)
    assert len(index.pairs(rng.uniform(0, 5, (10, 2)))[0]) == 0
    for step in range(8):  # the index grows as the robot goes far
        mem.add(rng.uniform(-2, 2, (16, 2)) + step * np.array([15.0, -9.0]), rng.normal(40, 5, 16), float(step))
        index.add(mem.sites[index.n:])
        ang = rng.uniform(0, 2 * np.pi, 100)
        pts = np.concatenate([rng.uniform(-80, 140, (100, 2)),
                              mem.sites[rng.integers(0, len(mem), 100)] + np.column_stack([np.cos(ang), np.sin(ang)])])
        assert _within(pts, mem.sites, reach) <= _found(*index.pairs(pts))


def test_lattice_index_spread_too_wide_tests_every_site():
    rng = np.random.default_rng(4)
    mem = OnboardMemory((0.0, 0.0), 0.5)
    reach = 1.0 * (1 + 1e-9) + 1e-9
    index = LatticeIndex(mem.origin, mem.spacing, reach)
    for step, at in enumerate(([3.0, 4.0], [5000.0, -4000.0], [10.0, 2.0])):
        mem.add(rng.uniform(-2, 2, (16, 2)) + at, rng.normal(40, 5, 16), float(step))
        index.add(mem.sites[index.n:])
        pts = mem.sites[rng.integers(0, len(mem), 100)] + rng.normal(0, 0.8, (100, 2))
        assert _within(pts, mem.sites, reach) <= _found(*index.pairs(pts))
    np.testing.assert_array_equal(index._sites, mem.sites)  # the sites kept, as the memory holds them
