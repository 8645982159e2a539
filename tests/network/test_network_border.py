"""Border-response: flags follow the threshold crossing, only border data travel, far fewer sends."""
import numpy as np
import pytest

from network.config import NetworkConfig
from network.mote import heartbeat_period, relay_period
from network.robot_view import KNOWN, MISSING, RobotView
from network.simulator import BORDER, QUIET, SensorNetwork
from simulation.environment import grid_motes

GRID = np.array(grid_motes())
HOT = GRID[:, 0] >= 45.0  # a fire front along x = 45 m with a large hot interior behind it


def field(t):
    return np.where(HOT, 300.0, 20.0)


def true_border(thr=70.0, rng_m=15.0):
    d = np.hypot(*(GRID[:, None, :] - GRID[None, :, :]).transpose(2, 0, 1))
    high = field(0.0) >= thr
    near = d <= rng_m
    return np.array([high[near[i]].any() and (~high[near[i]]).any() for i in range(len(GRID))])


def run(net, t_end, t0=0.0, xy=(10.0, 10.0), view=None):
    out, t = [], t0
    while t < t_end - 1e-9:
        t = round(t + 0.1, 6)
        got = net.advance(t, np.asarray(xy))
        if view is not None:
            view.update(got, t)
        out += got
    return out


def cfg(**kw):
    kw.setdefault("destroy_temperature", 1000.0)  # keep the hot interior alive for these tests
    return NetworkConfig(strategy="border", **kw)


def test_without_loss_exactly_the_border_motes_send_flagged_data():
    net = SensorNetwork(GRID, field, cfg(loss=0.0), np.random.default_rng(0))
    early = run(net, 30.0)
    late = run(net, 120.0, t0=30.0)
    border = true_border()
    assert 0 < border.sum() < len(GRID) // 2
    flagged = np.zeros(len(GRID), bool)
    flagged[[d.mote_id for d in late if d.border]] = True
    assert np.array_equal(flagged, border)
    st = net.mote_states(115.0)
    assert np.array_equal(st == BORDER, border) and np.array_equal(st == QUIET, ~border)
    # quiet motes deliver, flag off, the message saying their flag turned off; then quiet-high ones
    # (the hot interior) flag-change forwards (for the flagged timeout window) and heartbeats,
    # each a heartbeat period apart; quiet-low ones at depth 1 (relays) a relay period apart;
    # deeper quiet-low ones nothing more: the relays' liveness bitmaps list them
    c, depth = net.config, net.depths(5)
    w_change, w_quiet = c.missing_after * c.query_period, c.quiet_missing_after * c.query_period
    listed = set().union(*(d.alive for d in late if d.mote_id in np.flatnonzero(depth == 1)))
    for i in np.flatnonzero(~border):
        off = [d.reading_time for d in early + late if d.mote_id == i and not d.border]
        assert off[0] < 10.0, (i, off)
        if not HOT[i] and depth[i] > 1:
            assert len(off) == 1 and i in listed, (i, off)
            continue
        assert len(off) >= 4, (i, off)
        for a, b in zip(off, off[1:]):
            if HOT[i]:
                period = heartbeat_period(c, depth[i], w_change if a - off[0] < w_change else w_quiet)
            else:
                period = relay_period(c)
            assert period - c.t_p <= b - a < period + c.t_p, (i, off)
    quiet_low = set(np.flatnonzero(~border & ~HOT).tolist())
    assert {i for i in quiet_low if depth[i] > 1} <= listed <= quiet_low  # never a hot or border mote
    # quiet motes still broadcast: their neighbours heard them within the last data period
    lh = net.logic.last_heard[:, :-1]
    assert (lh[:, ~border].max(axis=0) > 115.0 - 2.0 - 1e-6).all()


def test_flag_starts_on_so_the_robot_first_hears_everyone():
    net = SensorNetwork(GRID, field, cfg(loss=0.0), np.random.default_rng(1))
    first = run(net, 10.0)
    flagged = {d.mote_id for d in first if d.border and d.reading_time == min(
        x.reading_time for x in first if x.mote_id == d.mote_id)}
    assert flagged == set(range(len(GRID)))


@pytest.mark.parametrize("loss", [0.0, 0.2])
def test_border_sends_far_fewer_messages_than_spatiotemporal_and_keeps_quiet_readings(loss):
    sent = {}
    for strategy in ("spatiotemporal", "border"):
        c = NetworkConfig(strategy=strategy, destroy_temperature=1000.0, loss=loss)
        net = SensorNetwork(GRID, field, c, np.random.default_rng(2))
        view = RobotView(GRID, c)
        run(net, 200.0, view=view)
        sent[strategy] = net.counts
        temps, status = view.arrays(200.0)
        known = status == KNOWN
        if strategy == "border":  # quiet-low motes known as alive only are UNKNOWN, never MISSING
            assert (status != MISSING).all() and known.mean() > (0.9 if loss == 0.0 else 0.75)
        else:
            assert known.mean() > 0.9
        assert np.allclose(temps[known], field(0.0)[known])  # quiet motes: the kept reading is right
    b, s = sent["border"], sent["spatiotemporal"]
    assert b.data == pytest.approx(s.data, rel=0.05)  # quiet motes still broadcast every t_p (SPEC section 3)
    if loss == 0.0:  # so the saving is in forwarding, and in the controller's load
        assert b.forward < 0.5 * s.forward, sent
        assert b.delivered < 0.5 * s.delivered, sent
        assert b.passed < 0.3 * s.passed, sent
    else:  # at 20 % loss the hot interior's quiet motes (never listed alive) still forward their own
        # heartbeats from up to 11 hops; the cold side's are listed by the depth-1 relays
        assert b.passed < 0.7 * s.passed and b.delivered < 0.6 * s.delivered, sent
    assert b.transmissions == b.passed + b.data_flag_off and s.transmissions == s.passed


def test_border_answers_to_local_queries_too():
    c = cfg(loss=0.0, query_range=30.0)
    net = SensorNetwork(GRID, field, c, np.random.default_rng(3))
    got = run(net, 60.0, xy=(20.0, 50.0))
    inside = net.queries[0].contains(GRID)
    assert {d.mote_id for d in got} == set(np.flatnonzero(inside).tolist())


def test_a_silent_child_makes_its_parent_border_and_reported_missing():
    c = cfg(loss=0.0)
    cold = lambda t: np.full(len(GRID), 20.0)
    net = SensorNetwork(GRID, cold, c, np.random.default_rng(4))
    view = RobotView(GRID, c)
    run(net, 45.0, view=view)
    k = 60  # (50, 50): quiet, in the safe zone
    parent = net.parents()[k]
    assert net.mote_states(45.0)[k] == QUIET and parent >= 0
    net.kill([k], 45.0)
    got = run(net, 70.0, t0=45.0, view=view)
    reports = [d for d in got if k in d.missing]
    assert reports and reports[0].mote_id == parent and reports[0].border
    assert reports[0].reading_time <= 45.0 + (c.silence_ticks + 1) * c.t_p + 1e-6
    assert view.arrays(70.0)[1][k] == MISSING
    others = np.delete(view.arrays(70.0)[1], k)
    assert (others == KNOWN).all()
