"""Mote application logic, vectorised over motes, written against what the radio delivers.

Each mote keeps what it overheard: its neighbours' latest own readings and when it last heard
each node at all, and which nodes addressed data to it (its children, per query). The simulator
calls :meth:`MoteLogic.heard` / :meth:`MoteLogic.addressed` for receptions and
:meth:`MoteLogic.originate` at each mote's data period.

Border-response rules (SPEC section 3, decisions documented here):
- flag: own reading and the neighbours' readings overheard in the last ``silence_ticks * t_p``
  s all below or all at/above the threshold -> off; mixed -> on; a mote's first data message
  ever, or nothing heard recently -> on (the flag starts on); any missing child -> on.
- forwarding: a message with its flag on is always forwarded. A flag-off message is forwarded
  only when the mote owes the robot a sign of life (the robot declares a mote missing after a
  bounded silence, see ``network.robot_view``): for one flagged timeout window
  (``missing_after`` query periods) after its flag turned off, a *flag-change* forward (the
  robot may still hold a flagged reading and its shorter timeout); afterwards a *heartbeat*.
  Both are timed by :func:`heartbeat_period` from that window, the loss and the mote's hop
  depth, so that a live quiet mote is not declared missing; the first flag-off message after a
  flagged one is always forwarded (the robot learns at once that the mote went quiet). Every
  other flag-off message is only broadcast: neighbours and the parent overhear it.
- a parent checks its children (nodes that addressed data to it in this or the previous query,
  or as many queries back as :func:`report_periods` data periods take) at each of its own data
  periods; a child not heard at all for :func:`report_periods` consecutive
  periods (``silence_ticks``, more on a lossy channel) is missing; the parent reports it in
  every message while the child stays silent and inside the parent's current query disc
  (children outside it are silent by design); when it hears the child again it keeps its flag
  on for ``silence_ticks`` more periods, so the robot learns that the report is withdrawn.
"""
from __future__ import annotations

import math

import numpy as np

from network.messages import FLAG_CHANGE, FLAG_OFF, FLAGGED, HEARTBEAT
from network.messages import empty_tuples as _empty


def report_periods(config) -> int:
    """Data periods a parent waits without hearing a child before reporting it missing: at least
    ``silence_ticks``, and enough that a live child (at least one broadcast per period, each lost
    with chance ``loss``) goes unheard that long with chance at most ``heartbeat_miss``:
    the least n with ``loss**n <= heartbeat_miss``. Defaults (loss 0.2, 1e-6): 9 periods, 18 s;
    at loss 0: ``silence_ticks``.
    """
    n = config.silence_ticks
    if 0.0 < config.loss < 1.0:
        n = max(n, math.ceil(math.log(config.heartbeat_miss) / math.log(config.loss) - 1e-9))
    return int(n)


def heartbeat_tries(config, depth) -> np.ndarray:
    """Forwarded tries per timeout window a mote at hop ``depth`` needs (float array, inf = no
    number is enough): the least k with ``(1 - (1 - loss)**depth)**k <= heartbeat_miss``, and at
    least ``heartbeat_min_tries`` (a try is also lost when a forwarder on its path dies, say in
    the fire, after the query built the tree, whatever the radio).

    One try reaches the robot's mote with chance ``p = (1 - loss)**depth`` (every hop's receiver
    loses it independently, no retransmission); k independent tries are all lost with chance
    ``(1 - p)**k``. At loss 0.2 and ``heartbeat_miss`` 1e-6: k = 9, 14, 20, 27, 35, 46, 59, 76,
    96, 122 for depths 1..10 (p = 0.80 .. 0.107). At loss 0 one try would be enough.
    """
    p = (1.0 - config.loss) ** np.maximum(np.asarray(depth, dtype=float), 1.0)
    k = np.ones_like(p)  # p == 1 (no loss): one try
    k[p <= 0.0] = math.inf
    some = (p > 0.0) & (p < 1.0)
    k[some] = np.ceil(math.log(config.heartbeat_miss) / np.log1p(-p[some]) - 1e-9)
    return np.maximum(k, float(config.heartbeat_min_tries))


def heartbeat_period(config, depth, window) -> np.ndarray:
    """Seconds between a quiet mote's forwarded messages so that ``heartbeat_tries`` of them fit
    in a robot timeout ``window`` (s, scalar or per mote):
    ``(window - query_period - depth * hop_delay) / k``.

    A try goes out at the mote's first data period at or after it is due (up to a query period
    late: ``t_p``, or the gap between two queries' answers) and reaches the robot
    ``depth * hop_delay`` s after its reading; tries are due on a fixed grid, so k of them span
    at most k periods plus that lateness. A period below ``t_p`` means every message is
    forwarded. Defaults (quiet window 30 x 10 s = 300 s, loss 0.2, miss 1e-6, hop 0.4 s):
    32, 21, 14, 11, 8.2, 6.3, 4.9, 3.8, 3.0, 2.3 s for depths 1..10, every message from
    depth 11 on (where even the 142 data periods of a window leave a miss chance of 3e-6);
    flag-change window 8 x 10 s = 80 s: 7.7 s at depth 1, every message from depth 5 on. At
    loss 0 the minimum of 3 tries per window: every ~96 s (quiet), ~23 s (flag change).
    """
    h = np.maximum(np.asarray(depth, dtype=float), 1.0)
    room = window - config.query_period - h * config.hop_delay
    return np.where(room > 0, room, 0.0) / heartbeat_tries(config, h)


class MoteLogic:
    def __init__(self, n_motes: int, config, strategy: str):
        m = n_motes
        self.cfg = config
        self.border_mode = strategy == "border"
        self.nb_temp = np.zeros((m, m))
        self.nb_time = np.full((m, m), -np.inf)
        self.last_heard = np.full((m, m + 1), -np.inf)  # column m: the robot's mote
        self.child_q = np.full((m, m), -10, dtype=np.int64)
        self.miss = np.zeros((m, m), dtype=np.int32)
        self.missing = np.zeros((m, m), dtype=bool)
        self.prev_tick = np.full(m, -np.inf)
        self.flag = np.ones(m, dtype=bool)
        self.started = np.zeros(m, dtype=bool)
        self.hold = np.zeros(m, dtype=np.int32)  # periods left announcing a withdrawn report
        self.off_since = np.full(m, -np.inf)  # s: when the flag last turned off
        self.due = np.full(m, -np.inf)  # s: when the next flag-off message is to be forwarded
        w = config.query_period
        self._windows = (config.missing_after * w, config.quiet_missing_after * w)  # flag change, quiet
        self._report_after = report_periods(config)
        # queries a node stays a child after it last addressed data to the parent: long enough to
        # count the report's periods of silence (1 at the defaults without loss, 2 at loss 0.2)
        self._child_queries = max(1, math.ceil((self._report_after + 1) * config.t_p / config.query_period - 1e-9))

    def heard(self, receivers: np.ndarray, senders: np.ndarray, t: float,
              own_reading: np.ndarray | None = None, temps: np.ndarray | None = None) -> None:
        """Motes ``receivers`` heard ``senders`` at ``t``; ``own_reading`` marks originations
        (the sender's own reading ``temps``), which neighbours remember for the border rule."""
        self.last_heard[receivers, senders] = t
        if own_reading is not None and own_reading.any():
            r, s = receivers[own_reading], senders[own_reading]
            self.nb_temp[r, s] = temps[own_reading]
            self.nb_time[r, s] = t

    def addressed(self, parents: np.ndarray, children: np.ndarray, queries: np.ndarray) -> None:
        """``parents`` received data addressed to them by ``children`` for ``queries``."""
        cur = self.child_q[parents, children]
        self.child_q[parents, children] = np.maximum(cur, queries)

    def originate(self, motes: np.ndarray, queries: np.ndarray, readings: np.ndarray, t: float,
                  in_disc: np.ndarray, depths: np.ndarray):
        """Data period of ``motes`` at ``t`` s for ``queries``; ``in_disc`` (n, M) bool is each
        mote's current query disc, ``depths`` (n,) its hop depth in that query's tree. Returns
        (border flag, forward, kind: FLAGGED / HEARTBEAT / FLAG_CHANGE / FLAG_OFF, missing
        tuples per mote)."""
        cfg = self.cfg
        n = len(motes)
        child = self.child_q[motes] >= (queries - self._child_queries)[:, None]
        heard = self.last_heard[motes, :-1] > self.prev_tick[motes][:, None]
        miss = np.where(child & ~heard, self.miss[motes] + 1, 0)
        was = self.missing[motes]
        mis = (was | (child & (miss >= self._report_after))) & ~heard & in_disc
        withdrawn = (was & ~mis).any(axis=1)
        hold = np.where(withdrawn, cfg.silence_ticks, np.maximum(self.hold[motes] - 1, 0))
        self.hold[motes] = hold
        self.miss[motes] = miss
        self.missing[motes] = mis
        self.prev_tick[motes] = t
        has_missing = mis.any(axis=1)
        missing = _empty(n)
        for i in np.flatnonzero(has_missing):
            missing[i] = tuple(int(c) for c in np.flatnonzero(mis[i]))
        if not self.border_mode:
            flag = np.ones(n, dtype=bool)
            return flag, flag, np.full(n, FLAGGED, dtype=np.int8), missing
        thr = cfg.border_threshold
        fresh = self.nb_time[motes] >= t - cfg.silence_ticks * cfg.t_p
        nb_high = self.nb_temp[motes] >= thr
        own_high = readings >= thr
        any_high = own_high | (fresh & nb_high).any(axis=1)
        any_low = ~own_high | (fresh & ~nb_high).any(axis=1)
        flag = (any_high & any_low) | ~fresh.any(axis=1) | has_missing | ~self.started[motes] | (hold > 0)
        self.started[motes] = True
        turned_off = ~flag & self.flag[motes]
        self.off_since[motes[turned_off]] = t
        self.flag[motes] = flag
        w_change, w_quiet = self._windows
        changing = t - self.off_since[motes] < w_change - 1e-6
        due = self.due[motes]
        beat = ~flag & (t >= due - 1e-6)
        kind = np.where(flag, FLAGGED, np.where(beat, np.where(changing, FLAG_CHANGE, HEARTBEAT), FLAG_OFF))
        if beat.any():
            b = np.flatnonzero(beat)
            period = heartbeat_period(cfg, depths[b], np.where(changing[b], w_change, w_quiet))
            self.due[motes[b]] = np.maximum(due[b] + period, t + period - cfg.t_p)  # a fixed grid
        self.due[motes[flag]] = t  # the first flag-off message after a flagged one goes at once
        return flag, flag | beat, kind.astype(np.int8), missing
