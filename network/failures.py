"""Mote failures: destruction by heat, random breakage, lying readings. All injectable."""
from __future__ import annotations

import math

import numpy as np
from network.small import nz as _nz

ALIVE, DESTROYED, BROKEN = 0, 1, 2


class Failures:
    """Per-mote failure state. ``fail_time[i]`` (s) is when mote i stopped working (inf = works).

    A mote is destroyed at the first reading above ``destroy_temperature`` degC (readings are taken
    whenever any mote answers a query); ``failure_rate`` of the motes, drawn from ``rng``, break
    at ``failure_time``; ``lying_fraction`` of them report ``stuck`` or ``offset`` readings.
    """

    def __init__(self, n_motes: int, config, rng: np.random.Generator):
        self.config = config
        self.fail_time = np.full(n_motes, math.inf)
        self.cause = np.zeros(n_motes, dtype=np.int8)
        self.lie_mode = np.zeros(n_motes, dtype=np.int8)  # 0 truthful, 1 stuck, 2 offset
        self.lie_value = np.zeros(n_motes)
        self._lying = False  # whether any mote was ever made to lie
        n_break = int(round(config.failure_rate * n_motes))
        if n_break:
            self.break_motes(rng.choice(n_motes, n_break, replace=False), config.failure_time)
        n_lie = int(round(config.lying_fraction * n_motes))
        if n_lie:
            self.set_lying(rng.choice(n_motes, n_lie, replace=False), config.lie_mode, config.lie_value)

    def break_motes(self, ids, t: float) -> None:
        """Mote ``ids`` stop working at time ``t`` (s) (mechanical failure)."""
        ids = np.asarray(ids, dtype=int)
        earlier = self.fail_time[ids] > t
        self.fail_time[ids[earlier]] = t
        self.cause[ids[earlier]] = BROKEN

    def set_lying(self, ids, mode: str, value: float) -> None:
        """Mote ``ids`` report ``value`` degC (``stuck``) or true reading + ``value`` (``offset``)."""
        if mode not in ("stuck", "offset"):
            raise ValueError(f"lie_mode: must be stuck or offset, got {mode!r}")
        ids = np.asarray(ids, dtype=int)
        self._lying = True
        self.lie_mode[ids] = 1 if mode == "stuck" else 2
        self.lie_value[ids] = value

    def observe(self, t: float, true_temps: np.ndarray) -> bool:
        """Destroy every working mote whose true temperature at ``t`` exceeds the limit; whether any was."""
        hot = (true_temps > self.config.destroy_temperature) & (self.fail_time > t)
        if _nz(hot):
            self.fail_time[hot] = t
            self.cause[hot] = DESTROYED
            return True
        return False

    def reported(self, ids: np.ndarray, true_temps: np.ndarray) -> np.ndarray:
        """Readings (degC) motes ``ids`` put in their messages, given their true temperatures."""
        out = np.array(true_temps, dtype=float)  # a copy
        if not self._lying:
            return out
        mode = self.lie_mode[ids]
        if _nz(mode):
            v = self.lie_value[ids]
            out = np.where(mode == 1, v, np.where(mode == 2, out + v, out))
        return out
