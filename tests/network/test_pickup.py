"""Pick-up points: a query's answers wait for the robot at a mote on its route."""
import numpy as np
import pytest

from experiments.config import RunConfig
from network.config import NetworkConfig
from network.pickup import HoldStore, nearest_mote, pickup_point
from network.simulator import SensorNetwork

# motes every 10 m on a 200 m line, radio 15 m: each hears its two neighbours only
LINE = np.column_stack([np.arange(0.0, 201.0, 10.0), np.zeros(21)])
ROUTE = np.array([[0.0, 0.0], [200.0, 0.0]])
SPEED = 5.0  # m/s: a fast robot, out of its depth-1 motes' range 5 s after a query


def _drive(cfg, speed=SPEED, route=ROUTE, t_end=36.0, direction=1.0):
    net = SensorNetwork(LINE, lambda t: np.full(len(LINE), 20.0), cfg, np.random.default_rng(0))
    got = []
    for k in range(1, int(round(t_end / 0.1)) + 1):
        t = k * 0.1
        net.set_route(route, speed)
        got += net.advance(t, (direction * speed * t, 0.0))
    return net, got


def _cfg(**kw):
    return NetworkConfig(strategy="spatiotemporal", loss=0.0, destroy_temperature=1000.0, **kw)


def test_pickup_point_walks_the_route():
    route = np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 10.0]])
    p, s = pickup_point(route, (1.0, 1.0), 1.0, 5.0)
    assert p == pytest.approx([6.0, 0.0]) and s == pytest.approx(5.0)
    p, s = pickup_point(route, (1.0, 1.0), 1.0, 14.0)  # round the corner
    assert p == pytest.approx([10.0, 5.0]) and s == pytest.approx(14.0)
    p, s = pickup_point(route, (1.0, 1.0), 1.0, 100.0)  # the route's end, reached sooner
    assert p == pytest.approx([10.0, 10.0]) and s == pytest.approx(19.0)
    p, s = pickup_point(None, (1.0, 1.0), 1.0, 5.0)  # no route: where the robot is
    assert p == pytest.approx([1.0, 1.0]) and s == 0.0
    assert nearest_mote(LINE, (44.0, 3.0)) == 4


def test_fast_robot_gets_via_the_pickup_mote_what_it_otherwise_misses():
    off, got_off = _drive(_cfg())
    on, got_on = _drive(_cfg(pickup=True))
    a_off, a_on = off.answer_stats(), on.answer_stats()
    # without pick-up points the robot has left its depth-1 motes before most answers climb to them
    assert a_off["delivered_fraction"] < 0.5
    assert a_on["delivered_fraction"] >= 2 * a_off["delivered_fraction"]
    assert a_on["held"] > 0 and a_on["expired"] == 0
    # every query named the mote nearest the point 10 s (50 m) ahead on the route
    for q in on.queries[:3]:
        assert q.pickup_mote == nearest_mote(LINE, q.pickup)
        assert q.pickup[0] == pytest.approx(min(q.center[0] + SPEED * 10.0, 200.0))  # from the robot at issue
        assert q.pickup_time == pytest.approx(q.t_r + 10.0)
    # answers of query 0 that only the pick-up mote's hand-on brought: read far behind the robot
    q0_off = {(d.mote_id, d.reading_time) for d in got_off if d.query == 0}
    q0_on = {(d.mote_id, d.reading_time) for d in got_on if d.query == 0}
    assert len(q0_on) > len(q0_off)
    c = on.counts
    assert c.beacon > 0 and c.transmissions == c.query + c.data + c.forward + c.beacon


def test_held_answers_expire_when_the_robot_never_comes():
    cfg = _cfg(pickup=True, pickup_hold=5.0)
    net, got = _drive(cfg, t_end=40.0, direction=-1.0)  # drives away from the route it announced
    a = net.answer_stats()
    assert a["held"] > 0
    assert net.hold.left(40.0) == 0  # every held answer is past its pick-up time + 5 s
    assert all(d.mote_id in (0, 1) for d in got)  # only what reached it before it left


def test_pickup_off_ignores_its_parameters():
    base, got_a = _drive(_cfg(), t_end=25.0)
    other, got_b = _drive(_cfg(pickup_lead=3.0, pickup_hold=1.0, beacon_period=7.0), t_end=25.0)
    assert base.counts.to_dict() == other.counts.to_dict()
    assert got_a == got_b and base.counts.beacon == 0


@pytest.mark.parametrize("key,value", [("pickup", '"yes"'), ("pickup_lead", "-1"), ("pickup_hold", "0"),
                                       ("beacon_period", "inf")])
def test_bad_pickup_settings_are_one_line_errors(key, value):
    with pytest.raises(ValueError) as e:
        RunConfig.default().with_overrides([f"network.{key}={value}"])
    assert f"network.{key}" in str(e.value) or f"network: {key}" in str(e.value)
    assert "\n" not in str(e.value)


def test_hold_store_counts():
    h = HoldStore()
    rows = (np.arange(3),)
    h.put(4, 10.0, rows)
    h.put(4, 20.0, (np.arange(2),))
    assert h.stored == 5 and h.left(15.0) == 2
    assert [len(r[0]) for r in h.take(4, 15.0)] == [2] and h.expired == 3 and not h.holding(4)
