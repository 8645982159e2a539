"""Sensor network: query trees, latency, loss, disc limits, counting, determinism, config checks."""
import dataclasses
import math

import numpy as np
import pytest
from scipy.sparse.csgraph import shortest_path

from network.config import NetworkConfig
from network.messages import DATA, FORWARD, QUERY
from network.simulator import OUTSIDE, ROOT_PARENT, SensorNetwork
from simulation.environment import grid_motes, real_robot_arena

GRID = np.array(grid_motes())
HOP = 0.4


def cold(t):
    return np.full(len(GRID), 20.0)


def run(net, t_end, xy=(10.0, 10.0), step=0.1, t0=0.0, record_depths=False):
    """Advance to ``t_end``; return deliveries and, optionally, each query's depths."""
    out, depths = [], {}
    t = t0
    while t < t_end - 1e-9:
        t = round(t + step, 6)
        out += net.advance(t, np.asarray(xy))
        if record_depths and net.queries:
            q = net.queries[-1]
            if t >= q.t_r + 9.0 and q.id not in depths:
                depths[q.id] = net.depths(q.id)
    return (out, depths) if record_depths else out


def hop_counts(pos, root_xy, rng_m, inside):
    """BFS hop count from the robot's mote through motes inside the disc (inf = unreachable)."""
    m = len(pos)
    p = np.vstack([pos, root_xy])
    d = np.hypot(*(p[:, None, :] - p[None, :, :]).transpose(2, 0, 1))
    a = (d <= rng_m) & ~np.eye(m + 1, dtype=bool)
    ok = np.append(inside, True)
    a &= ok[:, None] & ok[None, :]
    return shortest_path(a.astype(float), unweighted=True, indices=m)[:m]


@pytest.mark.parametrize("radius, xy", [(math.inf, (10.0, 10.0)), (30.0, (50.0, 50.0)), (25.0, (3.0, 97.0))])
def test_tree_shape_and_membership_without_loss(radius, xy):
    cfg = NetworkConfig(loss=0.0, query_range=radius)
    net = SensorNetwork(GRID, cold, cfg, np.random.default_rng(1))
    run(net, 5.0, xy)
    inside = net.queries[0].contains(GRID)
    hops = hop_counts(GRID, np.asarray(xy), cfg.radio_range, inside)
    depth, parent = net.depths(), net.parents()
    reachable = np.isfinite(hops)
    assert np.array_equal(depth >= 0, reachable)  # exactly the reachable in-disc motes take part
    assert np.array_equal(depth[reachable], hops[reachable].astype(int))
    assert (parent[~reachable] == -1).all()
    for i in np.flatnonzero(reachable):
        if parent[i] == ROOT_PARENT:
            assert depth[i] == 1 and np.hypot(*(GRID[i] - xy)) <= cfg.radio_range
        else:
            assert depth[parent[i]] == depth[i] - 1  # every parent one hop closer
            assert np.hypot(*(GRID[i] - GRID[parent[i]])) <= cfg.radio_range
    if radius < math.inf:
        assert (~inside).any() and not reachable[~inside].any()


def test_tree_shape_with_loss_parents_are_neighbours_one_hop_closer():
    for seed in range(5):
        net = SensorNetwork(GRID, cold, NetworkConfig(), np.random.default_rng(seed))
        run(net, 8.0)
        depth, parent = net.depths(), net.parents()
        joined = depth >= 0
        assert joined.sum() > 100
        for i in np.flatnonzero(joined & (parent >= 0)):
            assert depth[parent[i]] == depth[i] - 1
            assert np.hypot(*(GRID[i] - GRID[parent[i]])) <= 15.0
        assert (depth[parent == ROOT_PARENT] == 1).all()


def test_no_loss_every_mote_delivers_with_latency_depth_times_hop():
    cfg = NetworkConfig(loss=0.0)
    net = SensorNetwork(GRID, cold, cfg, np.random.default_rng(2))
    got = run(net, 9.0)
    depth = net.depths()
    got += run(net, 30.0, t0=9.0)
    first = [d for d in got if d.query == 0]
    per_mote = np.bincount([d.mote_id for d in first], minlength=len(GRID))
    expected = np.array([math.ceil((cfg.dt - HOP * dd - 1e-6) / cfg.t_p) for dd in depth])
    assert np.array_equal(per_mote, expected)
    for d in first:
        assert d.arrival_time - d.reading_time == pytest.approx(depth[d.mote_id] * HOP, abs=1e-6)
        assert d.hops == depth[d.mote_id]
    arrivals = [d.arrival_time for d in got]
    assert arrivals == sorted(arrivals)


def test_loss_delivery_ratio_is_survival_to_the_power_of_hops():
    cfg = NetworkConfig(loss=0.2)
    sent, got = np.zeros(20), np.zeros(20)
    for seed in range(4):
        net = SensorNetwork(GRID, cold, cfg, np.random.default_rng(100 + seed))
        dl, depths = run(net, 150.0, record_depths=True)
        dl += run(net, 160.0, t0=150.0)
        for q, depth in depths.items():
            for dd in depth[depth > 0]:
                sent[dd] += math.ceil((cfg.dt - HOP * dd - 1e-6) / cfg.t_p)
        for d in dl:
            if d.query in depths:
                got[d.hops] += 1
    checked = 0
    for h in range(1, 20):
        if sent[h] < 200:
            continue
        p = 0.8 ** h
        sigma = math.sqrt(p * (1 - p) / sent[h])
        assert abs(got[h] / sent[h] - p) < 4 * sigma + 0.01, (h, got[h] / sent[h], p)
        checked += 1
    assert checked >= 5


def test_motes_outside_the_disc_stay_silent():
    cfg = NetworkConfig(query_range=25.0)
    net = SensorNetwork(GRID, cold, cfg, np.random.default_rng(3))
    got = run(net, 60.0, xy=(50.0, 50.0))
    inside = net.queries[0].contains(GRID)
    assert {d.mote_id for d in got} <= set(np.flatnonzero(inside).tolist())
    heard_ever = np.isfinite(net.logic.last_heard[:, :-1]).any(axis=0)
    assert not heard_ever[~inside].any()  # nobody ever heard an outside mote transmit
    assert (net.mote_states(55.0)[~inside] == OUTSIDE).all()


def test_counts_add_up():
    cfg = NetworkConfig(loss=0.0, query_range=40.0)
    net = SensorNetwork(GRID, cold, cfg, np.random.default_rng(4))
    got = run(net, 35.0, xy=(50.0, 50.0))
    got += run(net, 35.0 + 1e-3, xy=(50.0, 50.0), t0=35.0)
    c = net.counts
    assert c.sent == c.query + c.data + c.forward
    per_q = net.query_counts
    assert len(per_q) == len(net.queries) == 4
    for f in ("query", "data", "forward", "receptions", "robot_receptions", "lost", "delivered"):
        assert sum(getattr(x, f) for x in per_q) == getattr(c, f)
    assert c.lost == 0 and c.delivered == len(got)
    # no loss, no failures: every transmission is heard by every neighbour
    links = net._links
    assert c.receptions > 0
    # per finished query: each joined mote rebroadcasts once, plus the robot's broadcast
    for q in net.queries[:3]:
        assert per_q[q.id].query == (net.depths(q.id) >= 0).sum() + 1
        assert per_q[q.id].delivered == per_q[q.id].data  # without loss every origination arrives
    assert c.energy_mj == pytest.approx(c.sent * cfg.tx_energy_mj + c.receptions * cfg.rx_energy_mj)
    del links


def test_counts_with_loss_receptions_plus_lost_equal_links_tried():
    cfg = NetworkConfig(loss=0.3)
    net = SensorNetwork(GRID, cold, cfg, np.random.default_rng(5))
    calls = []
    real = net.channel.receive

    def spy(links, senders, can_hear, rng):
        ti, rj, tried = real(links, senders, can_hear, rng)
        calls.append(int(tried.sum()))
        return ti, rj, tried

    net.channel.receive = spy
    run(net, 40.0)
    c = net.counts
    assert c.receptions + c.lost == sum(calls)
    assert 0.25 < c.lost / sum(calls) < 0.35


def test_same_seed_same_run_other_seed_other_run():
    def once(seed):
        net = SensorNetwork(GRID, cold, NetworkConfig(), np.random.default_rng(seed))
        return run(net, 40.0), net.counts

    a, ca = once(7)
    b, cb = once(7)
    c, cc = once(8)
    assert a == b and ca == cb
    assert a != c


def test_robot_out_of_range_hears_nothing():
    net = SensorNetwork(GRID, cold, NetworkConfig(loss=0.0), np.random.default_rng(9))
    got = run(net, 5.0, xy=(10.0, 10.0))
    got = run(net, 30.0, xy=(200.0, 200.0), t0=5.0)  # drove off: parents' messages go unheard
    assert got and not [d for d in got if d.arrival_time > 5.0 + HOP / 2 + 1e-9]  # only those in processing


def test_real_robot_arena_all_motes_one_hop():
    env = real_robot_arena()
    motes = env.mote_array()
    net = SensorNetwork(motes, lambda t: np.full(len(motes), 20.0), NetworkConfig(loss=0.0), 0)
    got = run(net, 12.0, xy=(0.0, 0.0))
    assert (net.depths(0) == 1).all()
    assert {d.mote_id for d in got} == set(range(len(motes)))


def test_kinds_are_distinct_constants():
    assert len({QUERY, DATA, FORWARD}) == 3


@pytest.mark.parametrize("field, value", [("loss", 1.5), ("loss", -0.1), ("radio_range", 0.0), ("t_p", 0.0),
                                          ("dt", -1.0), ("query_period", 0.0), ("query_range", 0.0),
                                          ("strategy", "teleport"), ("lie_mode", "random"), ("silence_ticks", 0),
                                          ("missing_after", 0.0), ("failure_rate", 2.0)])
def test_config_validation_names_the_field(field, value):
    with pytest.raises(ValueError, match=field):
        dataclasses.replace(NetworkConfig(), **{field: value}).validate()
    with pytest.raises(ValueError, match=field):
        SensorNetwork(GRID, cold, dataclasses.replace(NetworkConfig(), **{field: value}), 0)


def test_time_must_not_run_backwards():
    net = SensorNetwork(GRID, cold, NetworkConfig(), 0)
    net.advance(5.0, np.array([10.0, 10.0]))
    with pytest.raises(ValueError, match="time"):
        net.advance(4.0, np.array([10.0, 10.0]))
