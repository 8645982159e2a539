"""Message counts by kind, the paper's *messages passed*, and heartbeats tied to the robot's timeout."""
from collections import deque

import numpy as np
import pytest

from network.config import NetworkConfig
from network.messages import COLS, MessageCounts
from network.mote import relay_period, report_periods
from network.robot_view import KNOWN, MISSING, UNKNOWN, RobotView
from network.simulator import QUIET, SensorNetwork
from simulation.environment import grid_motes

GRID = np.array(grid_motes())
HOT = GRID[:, 0] < 45.0  # a straight fire edge: hot west of x = 45 m, ambient east of it
CONTROLLER_S = 0.03  # s per delivered message: the episode's default run.message_processing_time


def edge(t):
    return np.where(HOT, 300.0, 20.0)


def border_motes(cfg: NetworkConfig) -> np.ndarray:
    """The network's border rule on the static field: own and radio neighbours' readings mixed."""
    high = edge(0.0) >= cfg.border_threshold
    d = np.hypot(*(GRID[:, None, :] - GRID[None, :, :]).transpose(2, 0, 1))
    near = (d <= cfg.radio_range) & ~np.eye(len(GRID), dtype=bool)
    return np.array([(high[i] or high[near[i]].any()) and (not high[i] or (~high[near[i]]).any())
                     for i in range(len(GRID))])


def drive(net, view, t_end, xy, check=None):
    """Run as the episode does: deliveries queue for the controller (``message_processing_time``
    each, FIFO), usable ones go to ``view.update`` with the new queries; ``check(t)`` every second."""
    cost = CONTROLLER_S
    queue, busy, n_q, k = deque(), 0.0, 0, 0
    while k < round(t_end / 0.1):
        k += 1
        t = k * 0.1
        for d in net.advance(t, np.asarray(xy)):
            busy = max(d.arrival_time, busy) + cost
            queue.append((busy, d))
        usable = []
        while queue and queue[0][0] <= t:
            usable.append(queue.popleft()[1])
        if usable or len(net.queries) != n_q:
            view.update(usable, t, queries=net.queries[n_q:])
            n_q = len(net.queries)
        if check is not None and k % 10 == 0:
            check(t)


def test_border_passes_the_border_fraction_of_spatiotemporal_messages():
    """Without loss, in the steady state (queries from 100 s on, after every mote has announced
    itself and gone quiet), border-response passes about the border motes' share of what
    spatiotemporal passes: the rest is the queries (the same in both) and the heartbeats."""
    passed, counts = {}, {}
    for strategy in ("spatiotemporal", "border"):
        cfg = NetworkConfig(strategy=strategy, loss=0.0, destroy_temperature=1000.0)
        net = SensorNetwork(GRID, edge, cfg, np.random.default_rng(0))
        for k in range(1, 4001):
            net.advance(k * 0.1, np.array([50.0, 50.0]))
        per_q = net.query_counts[10:39]  # queries issued at 100 .. 380 s, all answered by 400 s
        passed[strategy] = sum(c.passed for c in per_q)
        counts[strategy] = per_q
    border = border_motes(cfg)
    assert border.sum() == 22  # the two columns at x = 40 and 50 m
    ratio = passed["border"] / passed["spatiotemporal"]
    assert abs(ratio - border.mean()) <= 0.05, (ratio, border.mean())
    b = counts["border"]
    depth = net.depths(38)  # no loss, the robot stands still: the same tree every query
    periods = np.ceil((cfg.dt - depth * cfg.hop_delay - 1e-6) / cfg.t_p)  # data periods per query
    assert sum(c.data_flagged for c in b) == periods[border].sum() * len(b)  # the border motes, always
    assert sum(c.data_heartbeat for c in b) > 0 and sum(c.data_flag_off for c in b) > 0
    s = counts["spatiotemporal"]
    assert sum(c.data_flag_off + c.data_heartbeat + c.data_flag_change for c in s) == 0


@pytest.mark.parametrize("xy", [(55.0, 50.0), (10.0, 10.0)])
def test_no_live_quiet_mote_is_declared_missing_at_20_percent_loss(xy):
    """600 s at 20 % loss per hop; statuses checked every second: no live quiet mote is ever
    MISSING, from the middle (depth <= 7) nor from the corner (depths up to 11, where a quiet
    mote's own messages would reach the robot with chance 0.09 each): the quiet motes of the
    cold side are listed alive by the depth-1 relays (``network.mote``), those of the hot side
    forward their own heartbeats. Quiet-low motes whose few forwarded messages were all lost are
    known as alive without a reading (UNKNOWN), never MISSING."""
    cfg = NetworkConfig(strategy="border", loss=0.2, destroy_temperature=1000.0)
    net = SensorNetwork(GRID, edge, cfg, np.random.default_rng(3))
    view = RobotView(GRID, cfg)
    seen = {"quiet": 0, "known_quiet": 0}
    bad = []

    def check(t):
        _, status = view.arrays(t)
        quiet = net.mote_states(t) == QUIET
        known_quiet = quiet & np.isfinite(view.heard_time) & ~view.border
        seen["quiet"] += int(quiet.sum())
        seen["known_quiet"] += int(known_quiet.sum())
        bad.extend((t, int(i)) for i in np.flatnonzero(quiet & (status == MISSING)))

    drive(net, view, 600.0, xy, check)
    assert not bad, bad[:10]
    assert seen["known_quiet"] > 0.7 * 600 * (~border_motes(cfg)).sum()  # the check had something to see
    assert net.counts.data_heartbeat > 0 and net.counts.lost > 0
    temps, status = view.arrays(600.0)
    quiet = ~border_motes(cfg)
    assert (status[quiet] != MISSING).all() and np.isfinite(view.heard_time[quiet]).all()
    hot = quiet & HOT  # quiet-high motes keep their own heartbeats: the robot has their readings
    assert (status[hot] == KNOWN).all() and np.allclose(temps[hot], 300.0)
    cold = quiet & ~HOT  # quiet-low: KNOWN with the true reading, or UNKNOWN (listed, unread)
    assert np.isin(status[cold], (KNOWN, UNKNOWN)).all()
    assert np.allclose(temps[cold & (status == KNOWN)], 20.0)
    assert (status[cold] == KNOWN).mean() > (0.5 if xy == (55.0, 50.0) else 0.1)


def test_counts_add_up_by_kind():
    """passed + flag-off broadcasts = transmissions = the packets the channel carried; per-query
    rows sum to the totals; ``to_dict`` is flat with every kind."""
    cfg = NetworkConfig(strategy="border", loss=0.2, destroy_temperature=1000.0)
    net = SensorNetwork(GRID, edge, cfg, np.random.default_rng(4))
    carried = []
    real = net.channel.receive

    def spy(links, senders, can_hear, rng):
        carried.append(len(senders))
        return real(links, senders, can_hear, rng)

    net.channel.receive = spy
    view = RobotView(GRID, cfg)
    drive(net, view, 150.0, (10.0, 10.0))
    c = net.counts
    assert c.passed + c.data_flag_off == c.transmissions == c.sent == sum(carried)
    assert c.transmissions == c.query + c.data + c.forward
    assert c.data == c.data_flagged + c.data_heartbeat + c.data_flag_change + c.data_flag_off
    assert c.forward == c.forward_flagged + c.forward_heartbeat + c.forward_flag_change
    assert min(c.data_flagged, c.data_heartbeat, c.data_flag_change, c.data_flag_off) > 0
    assert min(c.forward_flagged, c.forward_heartbeat, c.forward_flag_change) > 0
    rows = net.query_counts
    for name in COLS:
        assert sum(getattr(r, name) for r in rows) == getattr(c, name)
    d = c.to_dict()
    stored = [f for f in MessageCounts.__dataclass_fields__ if f != "energy_mj"]
    for k in stored + ["data", "forward", "passed", "transmissions", "sent"]:
        assert isinstance(d[k], int) and d[k] == getattr(c, k)
    assert d["energy_mj"] == pytest.approx(c.transmissions * cfg.tx_energy_mj + c.receptions * cfg.rx_energy_mj)


# -- a line worked out by hand --------------------------------------------------------------
# robot's mote at (0, 0); motes A, B, C at x = 10, 20, 30 m (range 15 m: neighbours only), so
# depths 1, 2, 3. No loss; hop = 0.2 s radio + 0.2 s processing. Query 0 issued at 0 s: A joins
# at 0.2 s and answers at 0.4, 2.4, .., 8.4 s; B at 0.8 .. 8.8 s; C at 1.2 .. 9.2 s (until 10 s).
LINE = np.array([[10.0, 0.0], [20.0, 0.0], [30.0, 0.0]])
ROBOT = np.array([0.0, 0.0])
COLD_A_B_HOT_C = np.array([20.0, 20.0, 300.0])  # A quiet (it and B cold), B and C border


def _line(strategy):
    cfg = NetworkConfig(strategy=strategy, loss=0.0, destroy_temperature=1000.0)
    net = SensorNetwork(LINE, lambda t: COLD_A_B_HOT_C, cfg, np.random.default_rng(0))
    out = []
    for k in range(1, 2004):  # to 200.3 s: query 19's last forward lands at 200.2 s
        out += net.advance(k * 0.1, ROBOT)
    return net, out


def test_hand_checked_line_spatiotemporal():
    net, _ = _line("spatiotemporal")
    q0 = net.query_counts[0].to_dict()
    # queries: robot + A + B + C; data: 3 motes x 5; forwards: A's 0, B's 1, C's 2 per message;
    # receptions: queries 1+2+2+1, data 5*(2+2+1), forwards by A 10*2 and by B 5*2
    assert q0 == {**q0, "query": 4, "data_flagged": 15, "forward_flagged": 15, "data_flag_off": 0,
                  "data_heartbeat": 0, "data_flag_change": 0, "forward_heartbeat": 0, "forward_flag_change": 0,
                  "passed": 34, "transmissions": 34, "receptions": 61, "robot_receptions": 16, "lost": 0,
                  "delivered": 15}


def test_hand_checked_line_border():
    net, got = _line("border")
    q0 = net.query_counts[0].to_dict()
    # A: first message flagged (0.4 s), then its flag turns off (2.4 s, forwarded: it is A's
    # flag change) and stays off (4.4, 6.4, 8.4 s: only broadcast). B and C: border, all flagged.
    assert q0 == {**q0, "query": 4, "data_flagged": 11, "data_flag_change": 1, "data_flag_off": 3,
                  "data_heartbeat": 0, "forward_flagged": 15, "forward_flag_change": 0, "forward_heartbeat": 0,
                  "passed": 31, "transmissions": 34, "receptions": 61, "robot_receptions": 16, "lost": 0,
                  "delivered": 12}
    # A is a quiet-low mote at depth 1: a relay. Its forwarded flag-off messages: the flag-change
    # notice at once (2.4 s), then a fixed grid anchored at its last flagged message (0.4 s),
    # relay_period = (80 - 40 - 10 - 0.4) / 3 = 9.87 s apart (3 tries at loss 0); each goes at A's
    # first data period at or after it is due: due 10.27 -> 10.4, 20.13 -> 20.4, 30.0 -> 30.4,
    # ..., 148.4 -> 148.4, 158.27 -> 158.4, ..., 197.73 -> 198.4 s
    cfg = net.config
    assert relay_period(cfg) == pytest.approx(29.6 / 3)
    off = [d.reading_time for d in got if d.mote_id == 0 and not d.border]
    assert off == pytest.approx([2.4] + [10.0 * k + 0.4 for k in range(1, 15)] + [148.4, 158.4, 168.4, 178.4, 188.4, 198.4])
    rows = net.query_counts[:20]  # queries 0 .. 19 (0 .. 190 s), every message landed
    c = MessageCounts(*[sum(getattr(r, name) for r in rows) for name in COLS])
    assert (c.data_flag_change, c.data_heartbeat) == (1, 20)
    assert c.data_flagged == 1 + 2 * 5 * 20  # A's first; B and C every period of 20 queries
    assert c.forward_flagged == 5 * (1 + 2) * 20 and c.forward_flag_change == c.forward_heartbeat == 0
    # B hears A's flag-off messages: every message of B from 2.8 s on (A's first flag-off at 2.4 s;
    # in each 40 s epoch A's first one, at 40 k + 0.4 s, lands before B's first, at 40 k + 0.8 s)
    # lists A alive since the epoch's start. C, out of A's range, lists A from B's lists: from
    # 3.2 s on (B's list of 2.8 s lands at 3.0 s; each epoch B's first at 40 k + 0.8 s, C's 40 k + 1.2 s)
    for mote, since in ((1, 2.8), (2, 3.2)):
        sent = [d for d in got if d.mote_id == mote]
        assert all(d.alive == ((0,) if d.reading_time > since - 0.1 else ()) for d in sent), mote
        assert all(d.alive_since == 40.0 * (d.reading_time // 40.0) for d in sent if d.alive)
    assert c.data_flag_off == 5 * 20 - 1 - 1 - 20  # A's periods neither flagged nor forwarded


@pytest.mark.parametrize("field, value", [("heartbeat_miss", 0.0), ("heartbeat_miss", 1.0),
                                          ("heartbeat_min_tries", 0), ("heartbeat_min_tries", 2.5)])
def test_heartbeat_config_is_validated(field, value):
    import dataclasses

    with pytest.raises(ValueError, match=field):
        dataclasses.replace(NetworkConfig(), **{field: value}).validate()


def test_at_20_percent_loss_a_parent_reports_a_dead_child_and_only_then():
    """The parent waits ``report_periods`` data periods (9 at loss 0.2) before reporting a silent
    child, and the child stays its child long enough for that count to finish."""
    cfg = NetworkConfig(strategy="border", loss=0.2)
    assert report_periods(cfg) == 9
    net = SensorNetwork(GRID, lambda t: np.full(len(GRID), 20.0), cfg, np.random.default_rng(5))
    got, k = [], 0
    while k < 1200:
        k += 1
        if k == 600:
            net.kill([60], 60.0)  # (50, 50), quiet in a cold field
        got += net.advance(k * 0.1, np.array([10.0, 10.0]))
    assert not [d for d in got if d.missing and d.reading_time < 60.0]  # no false report in 60 s
    reports = [d for d in got if 60 in d.missing]
    assert reports and reports[0].border
    assert 60.0 + 9 * cfg.t_p <= reports[0].reading_time <= 60.0 + 10 * cfg.t_p + cfg.query_period
