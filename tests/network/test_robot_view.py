"""The robot's view: a mote destroyed before it was ever heard becomes MISSING (not ambient)."""
import numpy as np

from network.config import NetworkConfig
from network.robot_view import KNOWN, MISSING, UNKNOWN, RobotView
from network.simulator import SensorNetwork


def test_never_heard_mote_in_the_disc_becomes_missing():
    motes = np.array([[0.0, 0.0], [10.0, 0.0], [0.0, 10.0], [10.0, 10.0]])
    hot = np.array([20.0, 20.0, 20.0, 400.0])  # mote 3 is destroyed before the first query
    cfg = NetworkConfig(loss=0.0, strategy="spatiotemporal")
    net = SensorNetwork(motes, lambda t: hot, cfg, np.random.default_rng(0))
    view = RobotView(motes, cfg)
    robot = np.array([1.0, 1.0])
    bound = cfg.missing_after * cfg.query_period
    seen = {}
    n = 0
    for k in range(1, int((bound + 3 * cfg.query_period) / 0.1)):
        t = k * 0.1
        d = net.advance(t, robot)
        view.update(d, t, queries=net.queries[n:])
        n = len(net.queries)
        seen[round(t, 1)] = view.arrays(t)[1].copy()
    early = seen[round(bound - 1.0, 1)]
    late = seen[max(seen)]
    assert list(early[:3]) == [KNOWN] * 3 and early[3] == UNKNOWN
    assert list(late[:3]) == [KNOWN] * 3 and late[3] == MISSING


def test_never_heard_outside_a_local_disc_stays_unknown():
    motes = np.array([[0.0, 0.0], [10.0, 0.0], [60.0, 0.0]])
    cfg = NetworkConfig(loss=0.0, strategy="spatiotemporal", query_range=20.0)
    net = SensorNetwork(motes, lambda t: np.full(3, 20.0), cfg, np.random.default_rng(0))
    view = RobotView(motes, cfg)
    n = 0
    for k in range(1, 1500):
        t = k * 0.1
        view.update(net.advance(t, np.array([1.0, 0.0])), t, queries=net.queries[n:])
        n = len(net.queries)
    assert list(view.arrays(t)[1]) == [KNOWN, KNOWN, UNKNOWN]
