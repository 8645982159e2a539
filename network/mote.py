"""Mote application logic, vectorised over motes, written against what the radio delivers.

Each mote keeps what it overheard: its neighbours' latest own readings and when it last heard
each node at all, which nodes addressed data to it (its children, per query), and which quiet
motes it has evidence are alive (below). The simulator calls :meth:`MoteLogic.heard`,
:meth:`MoteLogic.addressed` and :meth:`MoteLogic.overheard` for receptions and
:meth:`MoteLogic.originate` at each mote's data period.

Border-response rules (SPEC section 3, decisions documented here):

- flag: own reading and the neighbours' readings overheard in the last ``silence_ticks * t_p``
  s all below or all at/above the threshold -> off; mixed -> on; a mote's first data message
  ever, or nothing heard recently -> on (the flag starts on); a missing child still being
  reported (below) -> on. A quiet mote is *quiet-low* when its own reading is below the
  threshold (the safe zone), *quiet-high* otherwise (inside the fire, all neighbours hot too).
- aggregated liveness: time is cut into epochs of ``liveness_epoch`` s (E; epoch k is
  [k E, (k+1) E) on the motes' common clock). Every data message carries a liveness bitmap: the
  ids of the motes its sender has evidence were alive and quiet-low at some time in the current
  epoch, the message's epoch being that of its reading time. Evidence is a flag-off, below-
  threshold message heard from that mote in the epoch (originated or forwarded, addressed to
  the hearer or only overheard), or that mote's id in the bitmap of any message of the epoch
  heard (gossip: true whatever path it took, so cycles do no harm, and it flows to the robot
  along every path); a mote's own flagged or hot message cancels what its hearers knew of it.
  The robot's view takes a listed mote as heard, quiet, at the epoch's start (``alive_since``):
  the listed mote was alive and quiet-low at some moment since then. A dead mote stops making
  evidence, so it is listed at most until the end of the epoch in which it died, with a time
  before its death. Evidence starts afresh each epoch, so E must exceed the time the news takes
  to climb the tree: about a data period a hop, more for deep motes, which answer only the end
  of each query (on env 0's fire at 20 % loss, with the robot still at its start, every quiet-low
  mote, up to 14 hops deep, was listed to the robot in every 40 s epoch). The robot's staleness is at
  most E, and a mote whose flag turns off is listed with a time after its last flagged reading
  from the next epoch on, which is what bounds :func:`relay_period`.
- packet room (``network.messages.data_layout``): a data message has ``payload_bytes`` (29, the
  TinyOS MICA2 payload) for a 10-byte header, the missing ids (1 count byte + 2 bytes each, at
  most 9) and the bitmap (2 bytes giving its first id + 1 bit per id): 128 ids without missing
  ids, 112 with one, 96 with two. A bitmap that does not fit covers, message after message, the
  listed ids from a cursor onward (rotating); one message is one packet whatever it carries.
- forwarding: a message with its flag on is always forwarded, and so is the first flag-off
  message after a flagged one (the flag-change notice with the mote's new reading). A quiet-low
  mote forwards nothing more unless it is at depth 1, where it is a *relay*: its messages reach
  the robot's mote in one hop (one passed message each) with its bitmap, and one is forwarded
  every :func:`relay_period`, often enough that the robot hears the news of a mote that turned
  quiet within its flagged timeout (epoch start + climb + relay tries). A quiet-high mote is never
  listed (a listing tells the robot the mote stays on the safe side) and keeps its own
  messages: for one flagged timeout window (``missing_after`` query periods) after its flag
  turned off a *flag-change* forward, afterwards a *heartbeat*, both timed by
  :func:`heartbeat_period` from that window, the loss and its hop depth.
- a parent checks its children (nodes that addressed data to it in this or the previous query,
  or as many queries back as :func:`report_periods` data periods take) at each of its own data
  periods; a child not heard at all for :func:`report_periods` consecutive periods
  (``silence_ticks``, more on a lossy channel) and inside the parent's current query disc
  (children outside it are silent by design) is missing. The parent lists it in
  :func:`report_tries` of its messages toward the robot (enough that one gets through with
  chance ``1 - report_miss`` at its depth and the loss), with its flag on for them, then stops
  listing it and keeps the child as missing (no new report) until it hears it again. The robot
  keeps a reported mote MISSING until it hears of it again (``network.robot_view``), and a dead
  mote whose reports were all lost is still MISSING once its silence outlasts the timeouts.
"""
from __future__ import annotations

import math

import numpy as np

from network.messages import FLAG_CHANGE, FLAG_OFF, FLAGGED, HEARTBEAT, liveness_bits, max_missing
from network.messages import empty_tuples as _empty
from network.small import any_rows as _any_rows
from network.small import every as _every
from network.small import full as _full
from network.small import nz as _nz

_NEVER = -1  # evidence epoch meaning "no evidence"
_I32_MIN = np.int32(np.iinfo(np.int32).min)
_COLMAP_MAX = 2048  # up to this many motes a dense (M, M) map finds a pair's column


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


def _tries(config, depth, miss: float) -> np.ndarray:
    """Least k with ``(1 - (1 - loss)**depth)**k <= miss``, at least ``heartbeat_min_tries``."""
    p = (1.0 - config.loss) ** np.maximum(np.asarray(depth, dtype=float), 1.0)
    k = np.ones_like(p)  # p == 1 (no loss): one try
    k[p <= 0.0] = math.inf
    some = (p > 0.0) & (p < 1.0)
    k[some] = np.ceil(math.log(miss) / np.log1p(-p[some]) - 1e-9)
    return np.maximum(k, float(config.heartbeat_min_tries))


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
    return _tries(config, depth, config.heartbeat_miss)


def report_tries(config, depth) -> np.ndarray:
    """Messages toward the robot in which a parent at hop ``depth`` lists a missing child (int
    array): the least k with ``(1 - (1 - loss)**depth)**k <= report_miss``, at least
    ``heartbeat_min_tries``. At loss 0.2 and ``report_miss`` 0.01: 3, 5, 7, 9, 12, 16, 20, 26,
    32, 41 for depths 1..10, 65 at 12; at loss 0: 3. A report all of whose messages are lost
    still ends in MISSING, by the robot's silence timeouts.
    """
    k = _tries(config, depth, config.report_miss)
    return np.minimum(k, 2**30).astype(np.int64)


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


def relay_period(config) -> float:
    """Seconds between a depth-1 quiet-low mote's forwarded messages (its *relay* tries):
    ``(missing_after * query_period - liveness_epoch - query_period - hop_delay) / k``, k =
    ``heartbeat_tries`` at depth 1. A mote whose flag turns off is listed with a time after its
    last flagged reading from the next epoch on (at most E s later), its news climbs the tree
    within about a query period, and the k tries fill what is left of the robot's flagged timeout.
    Defaults: (80 - 40 - 10 - 0.4) / 9 = 3.3 s (about every other message); at loss 0 every
    9.9 s. Zero (every message) when the epoch leaves no room.
    """
    room = config.missing_after * config.query_period - config.liveness_epoch - config.query_period - config.hop_delay
    return max(room, 0.0) / float(heartbeat_tries(config, 1))


def _or_rows(rows: np.ndarray, starts: np.ndarray) -> np.ndarray:
    """``np.logical_or.reduceat(rows, starts, axis=0)`` for (n, W) bool rows, on their packed bits
    (64 ids a word when the row's bytes allow): the same result, several times faster."""
    p = np.packbits(rows, axis=1)
    if p.shape[1] % 8 == 0:
        p = p.view(np.uint64)
    return np.unpackbits(np.bitwise_or.reduceat(p, starts, axis=0).view(np.uint8), axis=1,
                         count=rows.shape[1]).view(bool)


def epoch_of(config, t):
    """Liveness epoch index of time ``t`` (s, scalar or array): ``floor(t / liveness_epoch)``."""
    return np.floor(np.asarray(t, dtype=float) / config.liveness_epoch + 1e-9).astype(np.int64)


class MoteLogic:
    """The motes' state and rules. What a mote keeps about another is kept only for the motes it
    hears (``neighbours``: (M, K) ids ascending, padding any id, and (M, K) bool valid; default
    every mote), so the per-pair state is (M, K) arrays whose column c of row i is mote
    ``nbr[i, c]``; what it knows of the liveness of any mote (border-response only) is (M, M)."""

    def __init__(self, n_motes: int, config, strategy: str, neighbours=None):
        m = n_motes
        self.cfg = config
        self.border_mode = strategy == "border"
        if neighbours is None:
            nbr, valid = np.tile(np.arange(m, dtype=np.int64), (m, 1)), np.ones((m, m), dtype=bool)
        else:
            nbr, valid = (np.asarray(a) for a in neighbours)
        self.nbr, self.valid = nbr.astype(np.int64), valid.astype(bool)
        k = self.nbr.shape[1]
        # the flat column of pair (hearer i, mote j): its rank in the sorted keys i * (M + 1) + j
        self._keys = (np.arange(m, dtype=np.int64)[:, None] * (m + 1) + np.where(self.valid, self.nbr, m)).reshape(-1)
        self._colmap = None  # small networks: the flat index of every pair, (M, M)
        if m <= _COLMAP_MAX:
            self._colmap = np.zeros((m, m), dtype=np.int64)
            r, c = np.nonzero(self.valid)
            self._colmap[r, self.nbr[r, c]] = r * k + c
        self.nb_temp = np.zeros((m, k))
        self.nb_time = np.full((m, k), -np.inf)
        self._heard = np.full((m, k), -np.inf)  # s: when each mote last heard each neighbour
        self._heard_robot = np.full(m, -np.inf)  # s: ... and a robot's mote
        self.child_q = np.full((m, k), -10, dtype=np.int64)
        self.miss = np.zeros((m, k), dtype=np.int32)
        self.missing = np.zeros((m, k), dtype=bool)
        self.report_left = np.zeros((m, k), dtype=np.int64)  # messages still to list each missing child in
        self.prev_tick = np.full(m, -np.inf)
        self.flag = np.ones(m, dtype=bool)
        self.started = np.zeros(m, dtype=bool)
        self.off_since = np.full(m, -np.inf)  # s: when the flag last turned off
        self.due = np.full(m, -np.inf)  # s: when the next flag-off message is to be forwarded
        # [hearer, mote]: latest epoch known quiet-low (border-response only: gossip reaches any mote)
        self.evidence = np.full((m, m), _NEVER, dtype=np.int32) if self.border_mode else None
        self.cursor = np.zeros(m, dtype=np.int64)  # first id of the next bitmap that does not fit
        #: ids a liveness bitmap spans at most (``network.messages.liveness_bits``), at most M; 0
        #: without border-response (no bitmaps)
        self.bitmap_width = min(int(liveness_bits(config.payload_bytes, 0)), m) if self.border_mode else 0
        self._bits0 = int(liveness_bits(config.payload_bytes, 0))  # ids a bitmap holds beside no missing id
        w = config.query_period
        self._windows = (config.missing_after * w, config.quiet_missing_after * w)  # flag change, quiet
        self._report_after = report_periods(config)
        self._relay = relay_period(config)
        self._max_missing = max_missing(config.payload_bytes)
        # queries a node stays a child after it last addressed data to the parent: long enough to
        # count the report's periods of silence (1 at the defaults without loss, 2 at loss 0.2)
        self._child_queries = max(1, math.ceil((self._report_after + 1) * config.t_p / config.query_period - 1e-9))

    @property
    def last_heard(self) -> np.ndarray:
        """(M, M + 1) s: when each mote last heard each node (column M: any robot's mote), -inf
        never (built on demand from the per-neighbour state)."""
        m = len(self.nbr)
        out = np.full((m, m + 1), -np.inf)
        r, c = np.nonzero(self.valid)
        out[r, self.nbr[r, c]] = self._heard[r, c]
        out[:, m] = self._heard_robot
        return out

    def _col(self, hearers: np.ndarray, motes: np.ndarray) -> np.ndarray:
        """Flat index into the (M, K) arrays of each pair (hearer, mote), mote a neighbour."""
        if self._colmap is not None:
            return self._colmap[hearers, motes]
        return np.searchsorted(self._keys, hearers * (len(self.nbr) + 1) + motes)

    def heard(self, receivers: np.ndarray, senders: np.ndarray, t: float,
              own_reading: np.ndarray | None = None, temps: np.ndarray | None = None, robots: bool = True) -> None:
        """Motes ``receivers`` heard ``senders`` at ``t`` (ids >= M: a robot's mote);
        ``own_reading`` marks originations (the sender's own reading ``temps``; True: all of them),
        which neighbours remember for the border rule (only under border-response, the one rule that
        reads them); ``robots`` False: no sender is a robot's mote."""
        m = len(self.nbr)
        robot = senders >= m if robots else None
        if robots and _nz(robot):
            self._heard_robot[receivers[robot]] = t
            idx = np.zeros(len(senders), dtype=np.int64)
            idx[~robot] = self._col(receivers[~robot], senders[~robot])
            self._heard.reshape(-1)[idx[~robot]] = t
        else:
            idx = self._col(receivers, senders)
            self._heard.reshape(-1)[idx] = t
        if not self.border_mode:
            return
        if own_reading is True:
            self.nb_temp.reshape(-1)[idx] = temps
            self.nb_time.reshape(-1)[idx] = t
        elif own_reading is not None and _nz(own_reading):
            i = idx[own_reading]  # originations come from motes
            self.nb_temp.reshape(-1)[i] = temps[own_reading]
            self.nb_time.reshape(-1)[i] = t

    def addressed(self, parents: np.ndarray, children: np.ndarray, queries: np.ndarray) -> None:
        """``parents`` received data addressed to them by ``children`` (motes) for ``queries`` (or one
        query id for all)."""
        i = self._col(parents, children)
        cq = self.child_q.reshape(-1)
        cq[i] = np.maximum(cq[i], queries)

    def overheard(self, receivers: np.ndarray, origins: np.ndarray, alive, epochs: np.ndarray,
                  reading_times: np.ndarray, quiet_low: np.ndarray, own: np.ndarray) -> None:
        """Motes ``receivers`` heard data messages (one row each): of mote ``origins``, with
        liveness bitmaps ``alive`` of epochs ``epochs`` ((n, M) bool, or (start (n,), window
        (n, W) bool): ids ``start + column``), read at ``reading_times`` s, ``quiet_low`` when the
        origin's flag was off and its reading below the threshold, ``own`` when sent by the origin
        itself (not a forward)."""
        if not self.border_mode or not len(receivers):
            return
        ev = self.evidence
        m = ev.shape[1]
        start, win = alive if isinstance(alive, tuple) else (np.zeros(len(receivers), np.int64), alive)
        if win.shape[1] == m:  # whole rows: or-reduce them per hearer and epoch
            self._rows_heard(receivers, win, epochs)
        else:  # windows: each listed id is known quiet-low in the message's epoch (the latest epoch wins)
            rows, cols = np.nonzero(win)
            if len(rows):
                r, ids, e = receivers[rows], start[rows] + cols, epochs[rows]
                e0 = e[0]
                if _every(e == e0):
                    ev[r, ids] = np.maximum(ev[r, ids], e0)
                else:
                    np.maximum.at(ev, (r, ids), e.astype(ev.dtype))
        if _nz(quiet_low):
            i = quiet_low.nonzero()[0]
            r, o = receivers.take(i), origins.take(i)
            e = epoch_of(self.cfg, reading_times.take(i)).astype(ev.dtype)
            e0 = e[0]
            if _every(e == e0):  # one epoch (the usual case): a pair heard twice gets the same maximum
                ev[r, o] = np.maximum(ev[r, o], e0)
            else:
                np.maximum.at(ev, (r, o), e)
        cancel = own & ~quiet_low
        if _nz(cancel):
            ev[receivers[cancel], origins[cancel]] = _NEVER

    def _rows_heard(self, receivers: np.ndarray, alive: np.ndarray, epochs: np.ndarray) -> None:
        """Evidence from whole (n, M) bitmaps ``alive`` heard by ``receivers`` in ``epochs``: the
        rows or-reduced per hearer and epoch (epochs ascending, so the latest wins)."""
        ev = self.evidence
        e0 = int(epochs[0])
        if _every(epochs == e0):
            groups = [(e0, receivers, alive)]
        else:
            groups = [(ek, receivers[epochs == ek], alive[epochs == ek]) for ek in np.unique(epochs).tolist()]
        for ek, rr, ll in groups:
            order = rr.argsort(kind="stable")
            rr = rr[order]
            head = np.empty(len(rr), dtype=bool)  # the first row of each hearer
            head[0] = True
            np.not_equal(rr[1:], rr[:-1], out=head[1:])
            starts = head.nonzero()[0]
            u = rr[starts]
            anyl = _or_rows(ll.take(order, 0), starts)
            evu = ev.take(u, 0)
            np.maximum(evu, np.where(anyl, np.int32(ek), _I32_MIN), out=evu)
            ev[u] = evu

    def originate(self, motes: np.ndarray, queries: np.ndarray, readings: np.ndarray, t: float,
                  in_disc: np.ndarray, depths: np.ndarray):
        """Data period of ``motes`` at ``t`` s for ``queries``; ``in_disc`` (n, K) bool is whether
        each mote's neighbours (``nbr[motes]``, padding False) lie in its current query disc (or a
        function giving it, called only when some child may be missing),
        ``depths`` (n,) its hop depth in that query's tree. Returns (border flag, forward, kind:
        FLAGGED / HEARTBEAT / FLAG_CHANGE / FLAG_OFF, missing tuples per mote, liveness bitmaps
        as (start (n,), window (n, ``bitmap_width``) bool): ids ``start + column``, their epoch (n,));
        without border-response the same for every mote: (True, True, FLAGGED, missing, None, epoch)."""
        cfg = self.cfg
        n = len(motes)
        child = self.child_q.take(motes, 0) >= (queries - self._child_queries)[:, None]
        unheard = self._heard.take(motes, 0) <= self.prev_tick.take(motes)[:, None]  # not heard since the last period
        miss = np.where(child & unheard, self.miss.take(motes, 0) + 1, 0)
        was = self.missing.take(motes, 0)
        any_was = _nz(was)
        if any_was or self._report_after < 1:
            mis = (was | (child & (miss >= self._report_after))) & unheard
        else:  # a count that reaches the report (>= 1) is that of an unheard child
            mis = miss >= self._report_after
        some = False
        any_mis = _nz(mis)
        if any_mis:  # a child may be missing: only then does the disc matter
            mis &= in_disc() if callable(in_disc) else in_disc
            any_mis = _nz(mis)
            left = self.report_left.take(motes, 0)
            new = mis > was  # newly missing
            if _nz(new):
                left = np.where(new, report_tries(cfg, depths)[:, None], left)
            listed = mis & (left > 0)
            some = bool(_nz(listed))
        if some:
            n_listed = listed.sum(axis=1)
            for i in (n_listed > self._max_missing).nonzero()[0]:  # the packet holds so many ids: the others wait
                keep = listed[i].nonzero()[0][: self._max_missing]
                listed[i] = False
                listed[i, keep] = True
            n_listed = listed.sum(axis=1)
            self.report_left[motes] = np.where(listed, left - 1, np.where(mis, left, 0))
        else:
            n_listed = np.zeros(n, dtype=np.int64)
            if any_mis:
                self.report_left[motes] = np.where(mis, left, 0)
            elif any_was:  # (report_left is nonzero only where missing: otherwise these rows are 0 already)
                self.report_left[motes] = 0
        self.miss[motes] = miss
        if any_was or any_mis:  # (otherwise these rows are False already)
            self.missing[motes] = mis
        self.prev_tick[motes] = t
        missing = _empty(n)
        if some:
            has_missing = n_listed > 0
            nbr = self.nbr[motes]
            for i in has_missing.nonzero()[0]:
                missing[i] = tuple(nbr[i, listed[i]].tolist())
        else:
            has_missing = False
        e = math.floor(t / cfg.liveness_epoch + 1e-9)  # epoch_of(cfg, t)
        if not self.border_mode:  # every message flagged and forwarded, no bitmaps
            return True, True, FLAGGED, missing, None, e
        epoch = _full(n, e, dtype=np.int64)
        thr = cfg.border_threshold
        fresh = self.nb_time.take(motes, 0) >= t - cfg.silence_ticks * cfg.t_p
        nb_high = self.nb_temp.take(motes, 0) >= thr
        own_high = readings >= thr
        any_high = own_high | _any_rows(fresh & nb_high)
        any_low = ~own_high | _any_rows(fresh & ~nb_high)
        flag = (any_high & any_low) | ~_any_rows(fresh) | has_missing | ~self.started[motes]
        self.started[motes] = True
        turned_off = ~flag & self.flag[motes]
        self.off_since[motes[turned_off]] = t
        self.flag[motes] = flag
        w_change, w_quiet = self._windows
        changing = t - self.off_since[motes] < w_change - 1e-6
        due = self.due[motes]
        low = ~own_high
        relay = low & (depths == 1)
        beat = ~flag & (t >= due - 1e-6) & (~low | relay | turned_off)
        kind = np.where(flag, FLAGGED, np.where(beat, np.where(changing & ~relay | turned_off, FLAG_CHANGE, HEARTBEAT),
                                                FLAG_OFF))
        if _nz(beat):
            b = beat.nonzero()[0]
            period = np.where(relay[b], self._relay,
                              heartbeat_period(cfg, depths[b], np.where(changing[b], w_change, w_quiet)))
            self.due[motes[b]] = np.maximum(due[b] + period, t + period - cfg.t_p)  # a fixed grid
        self.due[motes[flag]] = t  # the first flag-off message after a flagged one goes at once
        alive = self._window(self._bitmap(motes, e, n_listed))
        return flag, flag | beat, kind.astype(np.int8), missing, alive, epoch

    def _no_bitmaps(self, n: int) -> tuple[np.ndarray, np.ndarray]:
        return np.zeros(n, dtype=np.int64), np.zeros((n, self.bitmap_width), dtype=bool)

    def _window(self, alive: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(n, M) bitmaps as (start (n,), window (n, W) bool): each bitmap's ids span at most W
        (``_bitmap`` truncates wider sets), so its window starts at its least id (at most M - W)."""
        n, m = alive.shape
        w = self.bitmap_width
        if w == m:  # every bitmap fits whole: its window is its row
            return np.zeros(n, dtype=np.int64), alive
        if not n or not _nz(alive):
            return self._no_bitmaps(n)
        start = np.minimum(np.argmax(alive, axis=1), m - w).astype(np.int64)
        return start, np.take_along_axis(alive, start[:, None] + np.arange(w), axis=1)

    def _bitmap(self, motes: np.ndarray, epoch: int, n_missing: np.ndarray) -> np.ndarray:
        """(n, M) bool: the quiet-low motes each of ``motes`` knows alive in ``epoch``, as far as
        its packet has room (see the module docstring)."""
        alive = self.evidence.take(motes, 0) >= epoch
        alive[np.arange(len(motes)), motes] = False
        rows = _any_rows(alive)
        m = alive.shape[1]
        if not _nz(rows) or (self._bits0 >= m and not _nz(n_missing)):  # every bitmap fits whole
            return alive
        bits = liveness_bits(self.cfg.payload_bytes, n_missing)
        lo = np.argmax(alive, axis=1)
        hi = m - 1 - np.argmax(alive[:, ::-1], axis=1)
        for i in (rows & (hi - lo + 1 > bits)).nonzero()[0]:
            ids = alive[i].nonzero()[0]
            mote = motes[i]
            after = ids[ids >= self.cursor[mote]]
            start = int(after[0]) if len(after) else int(ids[0])
            alive[i] = False
            keep = ids[(ids >= start) & (ids < start + bits[i])]
            alive[i, keep] = True
            self.cursor[mote] = start + bits[i]
        return alive
