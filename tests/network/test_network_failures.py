"""Failures: heat-destroyed, broken and lying motes; what the robot learns and how fast."""
import numpy as np
import pytest

from network.config import NetworkConfig
from network.failures import BROKEN, DESTROYED
from network.robot_view import KNOWN, MISSING, UNKNOWN, RobotView
from network.simulator import DEAD, SensorNetwork
from simulation.environment import grid_motes

GRID = np.array(grid_motes())
K = 60  # the mote at (50, 50)


def burning(t_fire):
    def f(t):
        temps = np.full(len(GRID), 20.0)
        if t >= t_fire:
            temps[K] = 500.0
        return temps
    return f


def run(net, view, t_end, t0=0.0, xy=(10.0, 10.0), step=0.1, track=None):
    """Advance; ``track`` collects (t, status of mote K) every second."""
    out, t = [], t0
    while t < t_end - 1e-9:
        t = round(t + step, 6)
        got = net.advance(t, np.asarray(xy if not callable(xy) else xy(t)))
        view.update(got, t, queries=net.queries)
        out += got
        if track is not None and abs(t - round(t)) < 1e-9:
            track.append((t, view.arrays(t)[1].copy()))
    return out


@pytest.mark.parametrize("strategy", ["spatiotemporal", "border"])
@pytest.mark.parametrize("loss", [0.0, 0.2])
def test_destroyed_mote_is_reported_missing_within_the_bound(strategy, loss):
    cfg = NetworkConfig(strategy=strategy, loss=loss)
    net = SensorNetwork(GRID, burning(100.0), cfg, np.random.default_rng(11))
    view = RobotView(GRID, cfg)
    track = []
    got = run(net, view, 100.0 + cfg.quiet_missing_after * cfg.query_period + 20.0, track=track)
    assert net.failures.cause[K] == DESTROYED and net.mote_states(101.0)[K] == DEAD
    assert not [d for d in got if d.mote_id == K and d.reading_time >= 100.0]  # it never spoke again
    before = [s[K] for t, s in track if 60.0 <= t < 100.0]
    assert all(s == KNOWN for s in before)
    t_missing = next(t for t, s in track if t >= 100.0 and s[K] == MISSING)
    bound = cfg.missing_after if strategy == "spatiotemporal" else cfg.quiet_missing_after
    assert t_missing <= 100.0 + bound * cfg.query_period + 1.0
    assert all(s[K] == MISSING for t, s in track if t >= t_missing)  # and it stays missing
    if loss == 0.0:
        # without loss the parent's report makes it quick, and nobody else is missing
        assert t_missing <= 100.0 + (cfg.silence_ticks + 2) * cfg.t_p + cfg.query_period
        final = track[-1][1]
        assert (np.delete(final, K) == KNOWN).all()


def test_next_query_routes_around_a_dead_parent():
    cfg = NetworkConfig(loss=0.0)
    net = SensorNetwork(GRID, lambda t: np.full(len(GRID), 20.0), cfg, np.random.default_rng(12))
    view = RobotView(GRID, cfg)
    run(net, view, 5.0)
    parent = net.parents()
    children = np.flatnonzero(parent == K)
    assert len(children)
    net.kill([K], 5.0)
    got = run(net, view, 20.0, t0=5.0)
    late_q0 = {d.mote_id for d in got if d.query == 0 and d.reading_time > 5.0}
    assert not late_q0 & set(children.tolist())  # cut off for the rest of this query
    assert net.depths(1)[K] == -1 and (net.parents(1) != K).all()
    assert set(children.tolist()) <= {d.mote_id for d in got if d.query == 1}  # new routes


def test_random_breakage_at_the_configured_rate_and_time():
    cfg = NetworkConfig(loss=0.0, failure_rate=0.1, failure_time=50.0)
    net = SensorNetwork(GRID, lambda t: np.full(len(GRID), 20.0), cfg, np.random.default_rng(13))
    view = RobotView(GRID, cfg)
    run(net, view, 50.0 + cfg.missing_after * cfg.query_period + 5.0)
    broken = np.flatnonzero(net.failures.cause == BROKEN)
    assert len(broken) == round(0.1 * len(GRID))
    assert (net.mote_states(49.0)[broken] != DEAD).all() and (net.mote_states(51.0)[broken] == DEAD).all()
    _, status = view.arrays(50.0 + cfg.missing_after * cfg.query_period + 5.0)
    assert (status[broken] == MISSING).all()
    assert (np.delete(status, broken) == KNOWN).all()


def test_lying_motes_are_reported_as_they_lie():
    cfg = NetworkConfig(loss=0.0)
    field = lambda t: 20.0 + 0.1 * GRID[:, 0]
    net = SensorNetwork(GRID, field, cfg, np.random.default_rng(14))
    net.set_lying([5], "stuck", 400.0)
    net.set_lying([7], "offset", 35.0)
    view = RobotView(GRID, cfg)
    got = run(net, view, 25.0)
    by = {m: {d.temperature for d in got if d.mote_id == m} for m in (5, 7, 8)}
    assert by[5] == {400.0}
    assert by[7] == {field(0)[7] + 35.0}
    assert by[8] == {field(0)[8]}
    temps, status = view.arrays(25.0)
    assert temps[5] == 400.0 and status[5] == KNOWN


def test_configured_liars_and_their_count():
    cfg = NetworkConfig(loss=0.0, lying_fraction=0.05, lie_mode="offset", lie_value=-15.0)
    net = SensorNetwork(GRID, lambda t: np.full(len(GRID), 90.0), cfg, np.random.default_rng(15))
    view = RobotView(GRID, cfg)
    run(net, view, 15.0)
    temps, _ = view.arrays(15.0)
    liars = np.flatnonzero(net.failures.lie_mode)
    assert len(liars) == round(0.05 * len(GRID))
    assert np.allclose(temps[liars], 75.0) and np.allclose(np.delete(temps, liars), 90.0)


def test_motes_left_outside_a_local_query_are_not_declared_missing():
    cfg = NetworkConfig(query_range=20.0)
    net = SensorNetwork(GRID, lambda t: np.full(len(GRID), 20.0), cfg, np.random.default_rng(16))
    view = RobotView(GRID, cfg)
    drive = lambda t: np.array([10.0, 10.0]) + min(t, 340.0) / 340.0 * np.array([80.0, 80.0])  # 0.33 m/s
    run(net, view, 400.0, xy=drive)
    _, status = view.arrays(400.0)
    start_area = np.hypot(GRID[:, 0] - 10.0, GRID[:, 1] - 10.0) <= 15.0
    assert (status[start_area] == KNOWN).sum() >= 7  # heard, then left behind, silent for 300 s
    assert not (status == MISSING).any()
    assert (status == UNKNOWN).any()  # far corners were never inside any disc
