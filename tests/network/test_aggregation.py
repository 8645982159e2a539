"""In-network processing of border-response: aggregated liveness, reports that end, timeouts."""
import dataclasses
import math

import numpy as np
import pytest

from network.config import NetworkConfig
from network.messages import Delivery, data_layout, liveness_bits, max_missing
from network.mote import MoteLogic, relay_period, report_tries
from network.robot_view import KNOWN, MISSING, UNKNOWN, RobotView, flagged_window
from network.simulator import SensorNetwork
from simulation.environment import grid_motes

GRID = np.array(grid_motes())
LINE = np.array([[10.0 * (i + 1), 0.0] for i in range(8)])  # depths 1..8 from a robot at (0, 0)
ROBOT = np.array([0.0, 0.0])


def cold(n):
    return lambda t: np.full(n, 20.0)


def run(net, view, t_end, xy, t0=0.0, every=1.0, check=None):
    """Advance in 0.1 s steps feeding the view; ``check(t, status)`` every ``every`` s."""
    out, k = [], 0
    n = int(round((t_end - t0) / 0.1))
    for k in range(1, n + 1):
        t = t0 + k * 0.1
        got = net.advance(t, np.asarray(xy))
        view.update(got, t, queries=net.queries)
        out += got
        if check is not None and k % int(round(every / 0.1)) == 0:
            check(t, view.arrays(t)[1])
    return out


# -- 1. aggregated liveness -----------------------------------------------------------------

def test_deep_quiet_motes_stay_known_through_the_relay_without_forwarding():
    """A cold line, no loss, 600 s: motes at depth 2..8 forward two messages ever (their first,
    flagged, and the notice that their flag turned off), yet the robot never declares them
    missing, though 600 s is twice its quiet timeout: the depth-1 relay's messages list them."""
    cfg = NetworkConfig(strategy="border", loss=0.0)
    net = SensorNetwork(LINE, cold(len(LINE)), cfg, np.random.default_rng(0))
    view = RobotView(LINE, cfg)
    bad = []

    def check(t, status):
        if t > 20.0:
            bad.extend((t, int(i)) for i in np.flatnonzero(status != KNOWN))

    got = run(net, view, 600.0, ROBOT, check=check)
    assert not bad, bad[:5]
    own = np.bincount([d.mote_id for d in got], minlength=len(LINE))
    assert (own[1:] == 2).all() and own[0] > 50  # the relay: every ~9.9 s
    c = net.counts
    assert c.forward_heartbeat == 0
    assert c.forward_flagged == c.forward_flag_change == sum(range(1, 8))  # each crosses depth - 1 hops
    relay = [d for d in got if d.mote_id == 0 and d.reading_time > 100.0]
    assert relay and all(set(d.alive) == set(range(1, 8)) for d in relay if d.reading_time % 40.0 > 20.0)
    assert view.heard_time[1:].min() >= 560.0  # listed in the last epoch (560 .. 600 s)
    assert c.data_flag_off > 0.95 * c.data  # every other message is a broadcast only neighbours hear


def test_a_listing_counts_as_heard_keeping_the_last_reading():
    """The robot's view: a listed mote is heard, quiet, at the listing's ``alive_since``, keeps
    its reading; a listing no newer than what the robot had changes nothing; a mote only ever
    listed is UNKNOWN (alive, no reading), then MISSING when its listings stop."""
    cfg = NetworkConfig(strategy="border")
    pos = np.array([[10.0, 0.0], [20.0, 0.0], [30.0, 0.0]])
    view = RobotView(pos, cfg)
    flagged = Delivery(1, (20.0, 0.0), 50.0, 45.0, 45.4, True, hops=2)
    relay = Delivery(0, (10.0, 0.0), 20.0, 60.0, 60.2, False, hops=1, alive=(1, 2), alive_since=40.0)
    view.update([flagged, relay], 61.0)
    temps, st = view.arrays(61.0)
    assert temps[1] == 50.0 and view.border[1] and view.heard_time[1] == 45.0  # 40 s: not newer than 45 s
    assert st[2] == UNKNOWN and math.isnan(temps[2]) and view.heard_time[2] == 40.0
    assert view.arrays(45.0 + 80.0 + 1.0)[1][1] == MISSING  # flagged, overdue
    later = dataclasses.replace(relay, reading_time=90.0, arrival_time=90.2, alive_since=80.0)
    view.update([later], 126.0)
    temps, st = view.arrays(126.0)
    assert st[1] == KNOWN and temps[1] == 50.0 and not view.border[1] and view.heard_time[1] == 80.0
    w = cfg.quiet_missing_after * cfg.query_period
    assert view.arrays(80.0 + w - 1.0)[1][1] == KNOWN and view.arrays(80.0 + w + 1.0)[1][1] == MISSING
    assert view.arrays(80.0 + w - 1.0)[1][2] == UNKNOWN and view.arrays(80.0 + w + 1.0)[1][2] == MISSING


def test_a_dead_mote_is_listed_only_with_times_before_its_death():
    """Grid, 20 % loss: a quiet mote killed at 130 s (epoch 120 .. 160 s) is listed afterwards
    only as alive since 120 s; after that epoch nobody lists it; the robot declares it MISSING
    and keeps it so."""
    cfg = NetworkConfig(strategy="border", loss=0.2)
    net = SensorNetwork(GRID, cold(len(GRID)), cfg, np.random.default_rng(7))
    view = RobotView(GRID, cfg)
    k = 60  # (50, 50)
    got = run(net, view, 130.0, (10.0, 10.0))
    net.kill([k], 130.0)
    track = []
    got += run(net, view, 400.0, (10.0, 10.0), t0=130.0, check=lambda t, st: track.append((t, st[k])))
    since = [d.alive_since for d in got if k in d.alive]
    assert since and max(since) == 120.0 and 120.0 in [d.alive_since for d in got if k in d.alive and d.reading_time > 130]
    assert not [d for d in got if k in d.alive and d.reading_time >= 160.0]
    t_missing = next(t for t, s in track if s == MISSING)
    assert t_missing < 130.0 + cfg.quiet_missing_after * cfg.query_period
    assert all(s == MISSING for t, s in track if t >= t_missing)


def test_quiet_high_motes_are_never_listed():
    """A listing tells the robot a mote is below the threshold: motes quiet inside the fire keep
    their own heartbeats and appear in no bitmap."""
    hot = GRID[:, 0] >= 45.0
    cfg = NetworkConfig(strategy="border", loss=0.0, destroy_temperature=1000.0)
    net = SensorNetwork(GRID, lambda t: np.where(hot, 300.0, 20.0), cfg, np.random.default_rng(1))
    view = RobotView(GRID, cfg)
    got = run(net, view, 200.0, (10.0, 10.0))
    listed = set().union(*(d.alive for d in got))
    assert listed and not listed & set(np.flatnonzero(hot).tolist())
    deep_hot_beats = [d for d in got if hot[d.mote_id] and not d.border and d.reading_time > 100.0]
    assert deep_hot_beats  # the hot interior's heartbeats
    assert net.counts.forward_heartbeat > 0


def test_packet_room_and_bitmap_rotation():
    """29 payload bytes: 10 header, 1 + 2 per missing id, 2 for the bitmap's first id, the rest
    bits: 128 ids, 112 with one missing id; a set that does not fit rotates over messages."""
    assert list(liveness_bits(29, [0, 1, 2])) == [128, 112, 96] and max_missing(29) == 9
    lay = data_layout(29, 1)
    assert lay["header"] + lay["missing"] + lay["bitmap_start"] + lay["bitmap_ids"] // 8 == 29
    cfg = NetworkConfig(strategy="border")
    m = 200
    logic = MoteLogic(m, cfg, "border")
    everyone = np.ones((1, m), dtype=bool)
    logic.overheard(np.array([0]), np.array([5]), everyone, np.array([0]), np.array([1.0]),
                    np.array([True]), np.array([False]))
    first = logic._bitmap(np.array([0]), 0, np.array([1]))[0]
    second = logic._bitmap(np.array([0]), 0, np.array([1]))[0]
    assert first.sum() == 112 and np.flatnonzero(first)[0] == 1  # never itself
    assert np.flatnonzero(second)[0] == 113 and (first | second).sum() == m - 1
    full = logic._bitmap(np.array([0]), 0, np.array([0]))[0]  # 199 ids from id 1 do not fit in 128 either
    assert full.sum() <= 128
    assert not logic._bitmap(np.array([0]), 1, np.array([0])).any()  # evidence of epoch 0 only


# -- 2. dead-child reports that end ---------------------------------------------------------

def test_report_tries_from_loss_and_depth():
    cfg = NetworkConfig()  # loss 0.2, report_miss 0.01
    assert list(report_tries(cfg, np.arange(1, 11))) == [3, 5, 7, 9, 12, 16, 20, 26, 32, 41]
    p = 0.8 ** 5
    assert (1 - p) ** 12 <= 0.01 < (1 - p) ** 11
    assert list(report_tries(NetworkConfig(loss=0.0), [1, 5])) == [3, 3]


def test_a_dead_childs_report_ends_and_the_robot_keeps_it_missing():
    """No loss: the parent lists the dead child in exactly ``report_tries`` (3) messages, its
    flag on for them, then its flag goes off again; the robot declares the child MISSING and keeps
    it MISSING to the end, 350 s later, past the quiet timeout and with no more reports."""
    cfg = NetworkConfig(strategy="border", loss=0.0)
    net = SensorNetwork(GRID, cold(len(GRID)), cfg, np.random.default_rng(4))
    view = RobotView(GRID, cfg)
    run(net, view, 45.0, (10.0, 10.0))
    k = 60
    parent = net.parents()[k]
    net.kill([k], 45.0)
    track = []
    got = run(net, view, 400.0, (10.0, 10.0), t0=45.0, check=lambda t, st: track.append((t, st[k])))
    reports = [d for d in got if k in d.missing]
    assert len(reports) == 3 and {d.mote_id for d in reports} == {parent} and all(d.border for d in reports)
    after = [d for d in got if d.mote_id == parent and d.reading_time > reports[-1].reading_time + 10.0]
    assert not [d for d in after if d.border]  # the parent is quiet again
    t_missing = next(t for t, s in track if s == MISSING)
    assert t_missing <= reports[0].arrival_time + 1.0  # statuses checked every second
    assert all(s == MISSING for t, s in track if t >= t_missing)
    assert (np.delete(view.arrays(400.0)[1], k) == KNOWN).all()


def test_a_report_is_withdrawn_only_by_news_of_the_mote_after_it():
    cfg = NetworkConfig(strategy="border")
    pos = np.array([[10.0, 0.0], [20.0, 0.0]])
    view = RobotView(pos, cfg)
    view.update([Delivery(1, (20.0, 0.0), 20.0, 50.0, 51.0, False, hops=2)], 51.0)
    view.update([Delivery(0, (10.0, 0.0), 20.0, 100.0, 100.2, True, missing=(1,), hops=1)], 100.2)
    assert view.arrays(101.0)[1][1] == MISSING
    view.update([Delivery(0, (10.0, 0.0), 20.0, 110.0, 110.2, False, hops=1, alive=(1,), alive_since=80.0)], 111.0)
    assert view.arrays(300.0)[1][1] == MISSING  # the parent stopped listing it; the listing predates the report
    view.update([Delivery(0, (10.0, 0.0), 20.0, 130.0, 130.2, False, hops=1, alive=(1,), alive_since=120.0)], 131.0)
    assert view.arrays(301.0)[1][1] == KNOWN


# -- 3. timeouts ----------------------------------------------------------------------------

def test_flagged_window_fixed_by_default_and_derived_on_request():
    cfg = NetworkConfig()
    assert (flagged_window(cfg, np.arange(1, 13)) == 80.0).all()
    derived = flagged_window(dataclasses.replace(cfg, flagged_miss=1e-6), [1, 4, 5, 7, 10, 12])
    assert derived == pytest.approx([80.0, 80.0, 102.0, 162.8, 424.0, 664.8])
    assert (flagged_window(dataclasses.replace(cfg, flagged_miss=1e-6, loss=0.0), [1, 12]) == 80.0).all()
    pos = np.array([[10.0, 0.0]])
    for fm, expected in ((0.0, MISSING), (1e-6, KNOWN)):
        view = RobotView(pos, dataclasses.replace(cfg, flagged_miss=fm))
        view.update([Delivery(0, (10.0, 0.0), 60.0, 100.0, 104.0, True, hops=10)], 104.0)
        assert view.arrays(300.0)[1][0] == expected


def test_relay_period_fits_the_flagged_window():
    """A mote that turns quiet is listed with a newer time from the next epoch on (<= 40 s),
    and 9 relay tries (all lost with chance 0.2**9 = 5e-7) fit in what is left of 80 s."""
    cfg = NetworkConfig()
    assert relay_period(cfg) == pytest.approx((80.0 - 40.0 - 10.0 - 0.4) / 9)
    assert relay_period(NetworkConfig(loss=0.0)) == pytest.approx(29.6 / 3)
    assert relay_period(NetworkConfig(liveness_epoch=75.0)) == 0.0  # no room: every message


def test_a_burnt_patch_with_no_parent_left_is_missing_within_the_quiet_timeout():
    """20 % loss: a mote and all its radio neighbours die at once (nobody is left to report the
    centre): the robot declares each of them MISSING within ``quiet_missing_after`` query periods
    of the death, never before it, and keeps them so."""
    cfg = NetworkConfig(strategy="border", loss=0.2)
    net = SensorNetwork(GRID, cold(len(GRID)), cfg, np.random.default_rng(9))
    view = RobotView(GRID, cfg)
    centre = 60
    patch = np.flatnonzero(np.hypot(*(GRID - GRID[centre]).T) <= cfg.radio_range)
    early = []
    run(net, view, 100.0, (10.0, 10.0), check=lambda t, st: early.append(st[patch]) if t > 20.0 else None)
    net.kill(patch, 100.0)
    track = []
    w = cfg.quiet_missing_after * cfg.query_period
    run(net, view, 100.0 + w + 30.0, (10.0, 10.0), t0=100.0, check=lambda t, st: track.append((t, st[patch].copy())))
    assert not (np.array(early) == MISSING).any()
    for j in range(len(patch)):
        t_missing = next(t for t, s in track if s[j] == MISSING)
        assert t_missing <= 100.0 + w + 1.0
        assert all(s[j] == MISSING for t, s in track if t >= t_missing)


@pytest.mark.parametrize("field, value", [("liveness_epoch", 0.0), ("liveness_epoch", math.inf),
                                          ("liveness_epoch", 290.0), ("report_miss", 0.0), ("report_miss", 1.0),
                                          ("flagged_miss", -0.1), ("flagged_miss", 1.0), ("payload_bytes", 15),
                                          ("payload_bytes", 29.5)])
def test_aggregation_config_is_validated(field, value):
    with pytest.raises(ValueError, match=field) as err:
        dataclasses.replace(NetworkConfig(), **{field: value}).validate()
    assert "\n" not in str(err.value)
