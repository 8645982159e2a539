"""Duty-cycled mote radios: each mote's radio is on ``awake_fraction`` of every ``duty_period`` s.

Mote i is awake during ``[phase_i + k P, phase_i + k P + f P)`` for every integer k, with
``phase_i = P * frac(i * 0.618...)`` (the golden-ratio sequence: deterministic, no random draw,
and spread evenly over the period whatever the number of motes). The robot's mote never sleeps.

What happens to a packet for a sleeping mote (``network.simulator``): it waits. The sender
knows its neighbours' schedules (as S-MAC's motes do) and sends the packet again when the
sleeping neighbour wakes, one extra transmission per distinct wake-up instant (counted as
``wake_resends``), and the neighbour receives it then, provided the link still exists and
the neighbour is alive; the channel's loss draw of the first transmission stands for the resend.
Why wait rather than lose: the network has no retransmission of its own, so a packet lost to
sleep would be a second, correlated loss on every hop (at 25 % awake three quarters of all
receptions), which no duty-cycled MAC accepts; waiting costs latency (up to ``(1 - f) P`` per
hop) and transmissions instead, the trade-off real low-power MACs make.
"""
from __future__ import annotations

import math

import numpy as np

_GOLDEN = (math.sqrt(5.0) - 1.0) / 2.0


class DutyCycle:
    """Sleep schedules of ``n_motes`` motes (ids 0..n-1); ids >= n (the robots' motes) never sleep."""

    def __init__(self, n_motes: int, awake_fraction: float, period: float):
        self.n = int(n_motes)
        self.f = float(awake_fraction)
        self.period = float(period)
        self.phase = self.period * np.modf(np.arange(self.n) * _GOLDEN)[0]  # s

    @property
    def always_on(self) -> bool:
        return self.f >= 1.0

    def awake(self, ids, t: float) -> np.ndarray:
        """(n,) bool: whether motes ``ids`` are awake at ``t`` s."""
        ids = np.asarray(ids, dtype=np.int64)
        if self.always_on:
            return np.ones(len(ids), dtype=bool)
        out = np.ones(len(ids), dtype=bool)
        m = ids < self.n
        x = np.mod(t - self.phase[ids[m]], self.period)
        out[m] = x < self.f * self.period - 1e-9
        return out

    def next_wake(self, ids, t: float) -> np.ndarray:
        """(n,) s: the first instant at or after ``t`` at which motes ``ids`` are awake."""
        ids = np.asarray(ids, dtype=np.int64)
        out = np.full(len(ids), float(t))
        if self.always_on:
            return out
        m = ids < self.n
        ph = self.phase[ids[m]]
        x = np.mod(t - ph, self.period)
        asleep = x >= self.f * self.period - 1e-9
        out[np.flatnonzero(m)[asleep]] = t + (self.period - x[asleep])
        return out

    def awake_time(self, a: float, b) -> np.ndarray:
        """(n,) s each mote was awake in ``[a, b]`` (``b`` scalar or per mote, s)."""
        b = np.broadcast_to(np.asarray(b, dtype=float), (self.n,))
        if self.always_on:
            return np.maximum(b - a, 0.0)
        return np.maximum(self._on_before(b) - self._on_before(np.full(self.n, float(a))), 0.0)

    def _on_before(self, t: np.ndarray) -> np.ndarray:
        """Awake seconds of each mote in ``[phase - P, t]`` (a reference well before any t >= 0)."""
        p, on = self.period, self.f * self.period
        x = t - (self.phase - p)
        k = np.floor(x / p)
        return k * on + np.minimum(x - k * p, on)
