"""Per-mote energy from the radio's activity, and the network's lifetime at that rate.

A mote's energy over ``[t0, t_end]`` (``t_end`` its death, or now): its transmissions times
``tx_energy_mj``, its receptions times ``rx_energy_mj``, the rest of its awake time (awake minus
``packet_airtime`` per packet) at ``listen_mw`` (the radio on, idle) and its asleep time at
``sleep_mw`` (``network.config``: MICA2 figures). The lifetime is the time until the first
mote's battery (``battery_j``) would be empty at the rate it spent energy in this run.
"""
from __future__ import annotations

import math

import numpy as np


def mote_energy_j(config, tx: np.ndarray, rx: np.ndarray, awake_s: np.ndarray, life_s: np.ndarray) -> np.ndarray:
    """(n,) J per mote: ``tx``/``rx`` packet counts, ``awake_s`` and ``life_s`` seconds (awake
    <= life); idle listening is the awake time not spent on air, never negative."""
    tx, rx = np.asarray(tx, float), np.asarray(rx, float)
    awake_s, life_s = np.asarray(awake_s, float), np.asarray(life_s, float)
    idle = np.maximum(awake_s - config.packet_airtime * (tx + rx), 0.0)
    asleep = np.maximum(life_s - awake_s, 0.0)
    mj = tx * config.tx_energy_mj + rx * config.rx_energy_mj + idle * config.listen_mw + asleep * config.sleep_mw
    return mj / 1000.0


def energy_report(config, energy_j: np.ndarray, life_s: np.ndarray) -> dict:
    """Total, per-mote mean and max (J), and the lifetime (s, h): the least ``battery_j / rate``
    over motes that lived a positive time (rate = energy / life)."""
    e, life = np.asarray(energy_j, float), np.asarray(life_s, float)
    ok = life > 0
    rate = np.where(ok, e / np.where(ok, life, 1.0), 0.0)  # W
    top = float(rate.max()) if len(rate) else 0.0
    lifetime = config.battery_j / top if top > 0 else math.inf
    return {"total_j": round(float(e.sum()), 6), "mean_mote_j": round(float(e.mean()), 6) if len(e) else 0.0,
            "max_mote_j": round(float(e.max()), 6) if len(e) else 0.0,
            "max_mote_w": round(top, 9), "battery_j": float(config.battery_j),
            "lifetime_s": round(lifetime, 3) if math.isfinite(lifetime) else lifetime,
            "lifetime_h": round(lifetime / 3600.0, 3) if math.isfinite(lifetime) else lifetime}
