"""Sensor noise on the readings, and per-mote energy and the network's lifetime."""
import numpy as np
import pytest

from experiments.config import RunConfig
from network.config import NetworkConfig
from network.energy import energy_report, mote_energy_j
from network.simulator import SensorNetwork
from simulation.environment import grid_motes

GRID = np.array(grid_motes())
FAR = np.array([[500.0, 500.0]])  # a mote nobody hears: it only listens (or sleeps)


def _run(motes, t_end=100.0, seed=0, **kw):
    cfg = NetworkConfig(strategy="spatiotemporal", destroy_temperature=1000.0, **kw)
    net = SensorNetwork(motes, lambda t: np.full(len(motes), 20.0), cfg, np.random.default_rng(seed))
    got = []
    for k in range(1, int(round(t_end / 0.1)) + 1):
        got += net.advance(k * 0.1, (10.0, 10.0))
    return net, got


def test_noise_has_the_configured_std_and_leaves_the_loss_draws_alone():
    quiet, got_q = _run(GRID)
    noisy, got_n = _run(GRID, noise_c=2.0)
    temps = np.array([d.temperature for d in got_n])
    assert len(temps) > 1500  # the std of the std: 2 / sqrt(2 n) = 0.035 degC, under 2 %
    assert temps.mean() == pytest.approx(20.0, abs=0.2)
    assert temps.std() == pytest.approx(2.0, rel=0.06)
    assert all(d.temperature == 20.0 for d in got_q)
    # noise comes from its own stream: the same packets get through as without noise
    assert [(d.mote_id, d.reading_time, d.arrival_time) for d in got_q] == \
           [(d.mote_id, d.reading_time, d.arrival_time) for d in got_n]
    assert quiet.counts.to_dict() == noisy.counts.to_dict()
    _, got_a = _run(GRID, noise_c=2.0)  # deterministic from the seed
    assert [d.temperature for d in got_a] == [d.temperature for d in got_n]


def test_a_mote_that_only_listens_uses_listen_power_times_time():
    net, _ = _run(FAR, t_end=50.0)
    tx, rx = net.node_counts()
    assert tx[0] == rx[0] == 0  # out of the robot's range: it never hears a query, never sends
    assert tx[1] > 0  # the robot's mote sent its queries
    assert net.mote_energy()[0] == pytest.approx(net.config.listen_mw * 50.0 / 1000.0)  # 24 mW * 50 s = 1.2 J


def test_a_sleeping_mote_pays_listen_power_awake_and_sleep_power_asleep():
    cfg = NetworkConfig(awake_fraction=0.25, duty_period=2.0)
    e = mote_energy_j(cfg, np.zeros(1), np.zeros(1), np.array([25.0]), np.array([100.0]))
    assert e[0] == pytest.approx((24.0 * 25.0 + 0.045 * 75.0) / 1000.0)
    net, _ = _run(FAR, t_end=50.0, awake_fraction=0.25, duty_period=2.0)
    assert net.mote_energy()[0] < 0.3 * 24.0 * 50.0 / 1000.0


def test_energy_adds_up_over_the_motes():
    net, _ = _run(GRID, t_end=60.0)
    tx, rx = net.node_counts()
    c = net.counts
    assert tx.sum() == c.transmissions and rx.sum() == c.receptions
    cfg = net.config
    m = len(GRID)
    per = net.mote_energy()
    want = (tx[:m] * cfg.tx_energy_mj + rx[:m] * cfg.rx_energy_mj
            + cfg.listen_mw * (60.0 - cfg.packet_airtime * (tx[:m] + rx[:m]))) / 1000.0
    assert per == pytest.approx(want)
    rep = net.energy()
    assert rep["total_j"] == pytest.approx(per.sum(), abs=1e-5)
    assert rep["max_mote_j"] == pytest.approx(per.max(), abs=1e-5)
    assert rep["lifetime_s"] == pytest.approx(cfg.battery_j / (per.max() / 60.0), rel=1e-6)


def test_lifetime_is_the_first_battery_to_run_out():
    cfg = NetworkConfig(battery_j=100.0)
    rep = energy_report(cfg, np.array([1.0, 4.0, 2.0]), np.array([10.0, 10.0, 1.0]))  # 0.1, 0.4, 2 W
    assert rep["lifetime_s"] == pytest.approx(50.0) and rep["total_j"] == pytest.approx(7.0)


@pytest.mark.parametrize("key,value", [("noise_c", "-1"), ("noise_c", "nan"), ("listen_mw", "-2"),
                                       ("sleep_mw", "inf"), ("packet_airtime", "-0.1"), ("battery_j", "0")])
def test_bad_noise_and_energy_settings_are_one_line_errors(key, value):
    with pytest.raises(ValueError) as e:
        RunConfig.default().with_overrides([f"network.{key}={value}"])
    assert key in str(e.value) and "\n" not in str(e.value)
