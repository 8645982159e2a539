"""Several robots with the optional mote features: sleeping motes, per-node energy counts, answers
per robot, and pick-up points refused for a team."""
import math

import pytest
from robot_line import LINE, advance, cold

from network.config import NetworkConfig
from network.simulator import SensorNetwork


def network(**kw):
    cfg = NetworkConfig(radio_range=12.0, loss=0.0, **kw)
    return SensorNetwork(LINE, cold, cfg, 1, n_robots=2, query_ranges=(math.inf, math.inf))


def test_pickup_points_are_refused_for_several_robots():
    with pytest.raises(ValueError, match=r"^network.pickup: one robot only \(run.robots = 1\)$"):
        network(pickup=True)
    SensorNetwork(LINE, cold, NetworkConfig(pickup=True), 1)  # one robot: fine


def test_sleeping_motes_with_two_robots_delay_but_lose_nothing_and_shares_get_through():
    net = network(awake_fraction=0.5, duty_period=1.0)
    got = advance(net, 45.0)  # mid-query: robot 0's mote is a leaf of robot 1's live tree
    for r in (0, 1):  # no loss: every mote answers both robots, through the sleeping line
        assert {d.mote_id for d in got[r]} == set(range(len(LINE)))
    assert net.counts.wake_resends > 0
    assert net.share(45.0, 0, 1, [(3, 95.0, 44.0, True)]) == 1
    later = advance(net, 65.0, t0=45.0)
    shared = [d for d in later[1] if d.shared_by == 0]
    assert [(d.mote_id, d.temperature) for d in shared] == [(3, 95.0)]


def test_node_counts_cover_every_mote_and_both_robots_motes():
    net = network(awake_fraction=0.5, duty_period=1.0)
    advance(net, 39.0)  # query 6 (issued at 30 s) has reached robot 1 through the sleeping line
    assert net.share(39.0, 1, 0, [(5, 90.0, 38.0, True)]) == 1
    advance(net, 50.0, t0=39.0)
    tx, rx = net.node_counts()
    m = len(LINE)
    assert tx.shape == rx.shape == (m + 2,)
    c = net.counts
    assert tx.sum() == c.transmissions and rx.sum() == c.receptions
    assert tx[m] > 0 and tx[m + 1] > tx[m]  # both issue queries; robot 1 also sent a share packet
    assert c.shared > 0 and c.transmissions == c.query + c.data + c.forward + c.shared + c.wake_resends
    e = net.energy()
    assert len(net.mote_energy()) == m and e["total_j"] == pytest.approx(net.mote_energy().sum(), abs=1e-5)


def test_answers_are_counted_per_robot_and_pooled():
    net = network()
    got = advance(net, 25.0)
    assert net.share(25.0, 0, 1, [(2, 80.0, 24.0, True)]) == 1
    got2 = advance(net, 35.0, t0=25.0)
    per = [net.answer_stats(r) for r in (0, 1)]
    pooled = net.answer_stats()
    for r in (0, 1):
        own = [d for d in got[r] + got2[r] if d.shared_by < 0]
        assert per[r]["delivered"] == len(own) > 0  # the shared reading is not an answer
        assert per[r]["generated"] == sum(net.robot_counts(r).to_dict()[k]
                                          for k in ("data_flagged", "data_heartbeat", "data_flag_change"))
    assert any(d.shared_by == 0 for d in got2[1])
    assert pooled["generated"] == per[0]["generated"] + per[1]["generated"]
    assert pooled["delivered"] == per[0]["delivered"] + per[1]["delivered"]
