"""The simulator builds deliveries without the dataclass's __init__ (for speed): each must still be
a whole ``Delivery``, every field set, equal to one built the usual way, so a field added to
``Delivery`` cannot go missing from that fast path unseen."""
import dataclasses

import numpy as np

from network.config import NetworkConfig
from network.messages import Delivery
from network.simulator import SensorNetwork
from simulation.environment import grid_motes


def test_fast_built_deliveries_are_whole_deliveries():
    grid = np.array(grid_motes())
    hot = grid[:, 0] >= 45.0
    names = {f.name for f in dataclasses.fields(Delivery)}
    got = []
    for strategy in ("spatiotemporal", "border"):
        net = SensorNetwork(grid, lambda t: np.where(hot, 300.0, 20.0), NetworkConfig(strategy=strategy,
                            destroy_temperature=1000.0), np.random.default_rng(0))
        for i in range(1, 301):
            got += net.advance(i * 0.1, np.array([10.0, 10.0]))
    assert len(got) > 100
    for d in got:
        assert type(d) is Delivery and set(vars(d)) == names
        assert d == Delivery(**vars(d))
