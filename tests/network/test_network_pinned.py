"""Pinned message counts and deliveries of small scenarios, as computed by the reference code.

The network's speed work must not change a single message: these runs (121 grid motes, a field
hot in the east half that cools, or heats until motes burn, the robot's mote walking
diagonally, 20 % loss, 120 s with ``advance`` every 0.1 s) give exactly these counts and
these deliveries (a digest over every delivery's fields, in arrival order).
"""
from __future__ import annotations

import hashlib
import math

import numpy as np
import pytest

from network.config import NetworkConfig
from network.simulator import SensorNetwork
from simulation.environment import grid_motes

GRID = np.array(grid_motes())
HOT = GRID[:, 0] >= 45.0


def cooling(t):
    return np.where(HOT, 300.0 - 0.2 * t, 20.0 + 0.1 * t)


def burning(t):
    return np.where(HOT, 20.0 + 3.0 * t, 20.0)  # the east half passes 250 degC at ~77 s


def run(field, seed=3, general=False, **cfg):
    net = SensorNetwork(GRID, field, NetworkConfig(**cfg), np.random.default_rng(seed))
    if general:
        net._simple = False  # the general receive handler instead of its one-robot fast path
    h = hashlib.sha256()
    xy = np.array([10.0, 10.0])
    for i in range(1, 1201):
        xy = xy + 0.02
        for d in net.advance(i * 0.1, xy):
            h.update(repr((d.mote_id, d.arrival_time, d.reading_time, d.temperature, d.query, d.hops, d.border,
                           d.missing, d.alive, d.alive_since)).encode())
    counts = {k: int(v) for k, v in net.counts.to_dict().items() if isinstance(v, (int, np.integer))}
    return counts, h.hexdigest()[:16], net


KEYS = ("query", "data_flagged", "data_heartbeat", "data_flag_change", "data_flag_off", "forward_flagged",
        "forward_heartbeat", "forward_flag_change", "receptions", "robot_receptions", "lost", "delivered")

CASES = {
    "spatiotemporal-global": (cooling, dict(strategy="spatiotemporal", destroy_temperature=1000.0),
                              (1463, 6390, 0, 0, 0, 13314, 0, 0, 129092, 2481, 32309, 2279), "3e59ee306ac42b82"),
    "border-global": (cooling, dict(strategy="border", destroy_temperature=1000.0),
                      (1463, 1311, 498, 1836, 2710, 2416, 764, 5268, 98215, 1502, 24636, 1170), "86c4349fc25a437c"),
    "border-40m": (cooling, dict(strategy="border", query_range=40.0, destroy_temperature=1000.0),
                   (477, 696, 187, 132, 1305, 875, 0, 203, 23688, 853, 5894, 558), "5d51bdef5028c91a"),
    "border-burning": (burning, dict(strategy="border", destroy_temperature=250.0),
                       (1200, 870, 226, 1377, 2645, 1761, 0, 3852, 70706, 1067, 17948, 763), "051b14564ad2b9c7"),
}


@pytest.mark.parametrize("name", list(CASES))
def test_counts_and_deliveries_are_pinned(name):
    field, cfg, want, digest = CASES[name]
    counts, got_digest, net = run(field, **cfg)
    assert tuple(counts[k] for k in KEYS) == want
    assert got_digest == digest
    if cfg["destroy_temperature"] < 1000.0:
        assert (net.failures.fail_time < math.inf).sum() == HOT.sum()  # the east half burnt


@pytest.mark.parametrize("name", ["spatiotemporal-global", "border-burning"])
def test_general_receive_handler_gives_the_fast_paths_messages(name):
    """One robot without pick-up points takes ``_handle``'s fast path (``_handle_simple``); the
    general handler, which teams and pick-up points use, must give the same pinned messages."""
    field, cfg, want, digest = CASES[name]
    counts, got_digest, _ = run(field, general=True, **cfg)
    assert tuple(counts[k] for k in KEYS) == want
    assert got_digest == digest
