"""Per-neighbour links agree with the dense link matrix: same links, same receivers in the same order."""
import numpy as np
import pytest

import network.links as links_mod
from network.channel import DiskChannel
from network.links import Links


@pytest.fixture(params=[True, False], ids=["dense-copy", "csr-only"])
def per_neighbour(request, monkeypatch):
    if not request.param:
        monkeypatch.setattr(links_mod, "DENSE_MAX", 0)
    return request.param


def test_k_d_tree_neighbours_equal_the_all_pairs_links_at_the_range_edge():
    ch = DiskChannel(radio_range=10.0, loss=0.2, radio_delay=0.2)
    p = np.r_[np.array([[x, y] for x in range(0, 50, 10) for y in range(0, 50, 10)], float),  # on the edge
              np.random.default_rng(0).uniform(0, 50, (80, 2)), [[3.0, 3.0], [3.0, 3.0]]]  # and coincident
    indptr, indices = ch.neighbours(p)
    dense = Links(len(p), 0, indptr, indices).dense()
    np.testing.assert_array_equal(dense, ch.links(p))


def test_receivers_are_those_of_the_dense_matrix_in_row_major_order(per_neighbour):
    ch = DiskChannel(radio_range=15.0, loss=0.3, radio_delay=0.2)
    p = np.random.default_rng(1).uniform(0, 60, (70, 2))
    m, nr = len(p), 2
    lk = Links(m, nr, *ch.neighbours(p))
    lk.set_robot(0, ch.links_from(np.array([20.0, 20.0]), p))
    lk.set_robot(1, ch.links_from(np.array([30.0, 25.0]), p))
    lk.set_robot_pair(1, [0], np.array([True]))
    full = np.zeros((m + nr, m + nr), bool)
    full[:m, :m] = ch.links(p)
    for r, xy in ((0, (20.0, 20.0)), (1, (30.0, 25.0))):
        row = ch.links_from(np.array(xy), p)
        full[m + r, :m] = full[:m, m + r] = row
    full[m, m + 1] = full[m + 1, m] = True
    np.testing.assert_array_equal(lk.dense(), full)
    rng = np.random.default_rng(2)
    for _ in range(20):
        senders = rng.integers(0, m + nr, rng.integers(1, 30))
        can_hear = rng.random(m + nr) > 0.1
        tried = full[senders] & can_hear[None, :]
        ti, rj, per = lk.receivers(senders, can_hear)
        want_t, want_r = np.nonzero(tried)
        np.testing.assert_array_equal(ti, want_t)
        np.testing.assert_array_equal(rj, want_r)
        np.testing.assert_array_equal(per, tried.sum(axis=1))
        a, b = rng.integers(0, m + nr, 50), rng.integers(0, m + nr, 50)
        np.testing.assert_array_equal(lk.has(a, b), full[a, b])


def test_in_neighbours_are_sorted_and_complete():
    p = np.random.default_rng(3).uniform(0, 40, (40, 2))
    ch = DiskChannel(radio_range=12.0, loss=0.0, radio_delay=0.2)
    nbr, valid = Links(len(p), 1, *ch.neighbours(p)).in_neighbours()
    dense = ch.links(p)
    for i in range(len(p)):
        assert nbr[i, valid[i]].tolist() == np.flatnonzero(dense[:, i]).tolist()
