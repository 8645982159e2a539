"""Duty-cycled radios: staggered schedules, and packets for a sleeping mote wait for its wake-up."""
import numpy as np
import pytest

from experiments.config import RunConfig
from network.config import NetworkConfig
from network.duty import DutyCycle
from network.simulator import SensorNetwork

LINE = np.array([[10.0, 0.0], [20.0, 0.0], [30.0, 0.0]])  # depths 1, 2, 3 from a robot at the origin
ROBOT = np.zeros(2)


def _run(**kw):
    cfg = NetworkConfig(strategy="spatiotemporal", loss=0.0, destroy_temperature=1000.0, **kw)
    net = SensorNetwork(LINE, lambda t: np.full(3, 20.0), cfg, np.random.default_rng(0))
    got = []
    for k in range(1, 1001):
        got += net.advance(k * 0.1, ROBOT)
    return net, got


def test_schedules_are_staggered_and_awake_the_stated_fraction():
    d = DutyCycle(50, 0.25, 2.0)
    assert len(np.unique(np.round(d.phase, 9))) == 50 and (d.phase >= 0).all() and (d.phase < 2.0).all()
    assert d.awake_time(0.0, 200.0) == pytest.approx(np.full(50, 50.0))  # a whole number of periods
    ts = np.arange(0.0, 200.0, 0.01)
    on = np.array([d.awake(np.arange(50), t) for t in ts])
    assert on.mean(axis=0) == pytest.approx(np.full(50, 0.25), abs=0.01)
    assert d.awake([50], 0.3).all()  # the robot's mote (id >= n) never sleeps
    w = d.next_wake(np.arange(50), 0.7)
    assert d.awake(np.arange(50), 0.7).sum() == (w == 0.7).sum()
    assert all(d.awake([i], float(w[i]) + 1e-6)[0] and w[i] - 0.7 <= 1.5 + 1e-9 for i in range(50))


def test_a_message_to_a_sleeping_mote_waits_for_it():
    full, _ = _run()
    duty, got_duty = _run(awake_fraction=0.25, duty_period=3.0)  # 0.75 s awake in 3 s
    a_full, a_duty = full.answer_stats(), duty.answer_stats()
    # no loss: every answer of queries 0..8 (all landed by 100 s) gets through, none lost to sleep
    for net in (full, duty):
        rows = net.query_counts[:9]
        assert sum(r.data_flagged for r in rows) == sum(r.delivered for r in rows) > 0
    assert a_duty["age_mean_s"] > a_full["age_mean_s"] + 0.3  # only later
    assert duty.counts.wake_resends > 0 and full.counts.wake_resends == 0
    # mote 0 (depth 1) was awake when each packet it forwarded to the robot's mote landed there
    # (it sends a processing delay after, the robot's mote hands on a processing delay after landing)
    d = DutyCycle(3, 0.25, 3.0)
    cfg = duty.config
    for m in got_duty:
        if m.mote_id != 0:
            t_in = m.arrival_time - cfg.processing_delay - cfg.radio_delay - cfg.processing_delay
            assert d.awake([0], t_in)[0], (m.mote_id, m.arrival_time)


def test_full_awake_ignores_the_period():
    a, got_a = _run()
    b, got_b = _run(duty_period=7.0)
    assert a.counts.to_dict() == b.counts.to_dict() and got_a == got_b


@pytest.mark.parametrize("key,value", [("awake_fraction", "0"), ("awake_fraction", "1.5"), ("duty_period", "0"),
                                       ("duty_period", "inf")])
def test_bad_duty_settings_are_one_line_errors(key, value):
    with pytest.raises(ValueError) as e:
        RunConfig.default().with_overrides([f"network.{key}={value}"])
    assert key in str(e.value) and "\n" not in str(e.value)
