"""Several robots' motes in one sensor network: own queries and deliveries, joined trees, sharing."""
import math

import pytest
from robot_line import LINE, B, advance, cold

from network.config import NetworkConfig
from network.messages import share_capacity
from network.simulator import SensorNetwork


def network(loss=0.0, ranges=(math.inf, math.inf), seed=1):
    cfg = NetworkConfig(radio_range=12.0, loss=loss)
    return SensorNetwork(LINE, cold, cfg, seed, n_robots=2, query_ranges=ranges)


def test_each_robot_issues_its_own_queries_and_hears_only_their_answers():
    net = network()
    got = advance(net, 25.0)
    assert [q.robot for q in net.queries] == [0, 1, 0, 1, 0, 1]
    assert [q.center for q in net.robot_queries[1]] == [tuple(B)] * 3
    for r in (0, 1):
        assert got[r] and {net.queries[d.query].robot for d in got[r]} == {r}
        assert {d.mote_id for d in got[r]} == set(range(len(LINE)))  # global queries, no loss
    far = [d for d in got[0] if d.mote_id == 10]
    assert min(d.hops for d in far) == 10  # the far end is 10 hops from robot 0


def test_robot_counts_add_up_to_the_network_counts():
    net = network(loss=0.2)
    advance(net, 25.0)
    parts = [net.robot_counts(r).to_dict() for r in (0, 1)]
    total = net.counts.to_dict()
    for k, v in total.items():
        assert v == pytest.approx(parts[0][k] + parts[1][k]), k


def test_shared_readings_travel_the_receivers_tree_hop_by_hop_and_keep_their_time():
    net = network()
    before = advance(net, 5.0)  # both trees built (10 hops of 0.4 s): each robot's mote joined the other's as a leaf
    readings = [(i, 90.0 + i, 1.5, True) for i in range(6)]
    assert net.share(5.0, 0, 1, readings) == math.ceil(6 / share_capacity(net.config.payload_bytes))
    got = advance(net, 9.9, t0=5.0)
    shared = [d for d in got[1] if d.shared_by == 0]
    assert sorted((d.mote_id, d.temperature, d.reading_time) for d in shared) == [(i, 90.0 + i, 1.5) for i in range(6)]
    assert {d.hops for d in shared} == {10}  # robot 0's mote, then motes 1..9 (robot 1 reaches motes 9 and 10)
    hop = net.config.radio_delay + net.config.processing_delay
    assert shared[0].arrival_time == pytest.approx(5.0 + 10 * hop)  # like data from depth 10
    assert not [d for d in got[0] if d.shared_by >= 0]
    c = net.counts
    assert c.shared == 2 * 10 and c.transmissions == c.query + c.data + c.forward + c.shared
    assert net.robot_counts(1).shared == c.shared and net.robot_counts(1).delivered == len(before[1] + got[1])


def test_no_tree_of_the_receiver_no_share():
    net = network(ranges=(math.inf, 1.0))  # robot 1's disc holds no mote: robot 0 never hears its query
    advance(net, 5.0)
    assert net.share(5.0, 0, 1, [(0, 90.0, 1.0, True)]) == 0 and net.counts.shared == 0
    assert net.share(5.0, 1, 0, [(10, 90.0, 1.0, True)]) == 1  # robot 1 is in robot 0's (global) tree
    got = advance(net, 9.9, t0=5.0)
    assert [(d.mote_id, d.shared_by) for d in got[0] if d.shared_by >= 0] == [(10, 1)]


def test_a_retired_robot_issues_no_more_queries():
    net = network()
    advance(net, 5.0)
    net.retire(0)
    advance(net, 25.0, t0=5.0)
    assert [q.robot for q in net.queries] == [0, 1, 1, 1]


def test_bad_robot_settings():
    cfg = NetworkConfig()
    with pytest.raises(ValueError, match="n_robots"):
        SensorNetwork(LINE, cold, cfg, 0, n_robots=0)
    with pytest.raises(ValueError, match="query_ranges"):
        SensorNetwork(LINE, cold, cfg, 0, n_robots=2, query_ranges=[10.0])
