"""Discrete-event, message-level simulation of the sensor network (paper section 4, SPEC section 3).

Events live on a clock of integer microseconds. All packets sent at one instant form one batch:
the channel resolves the receivers of the whole batch with numpy (one uniform draw per link
tried), and the mote logic reacts to the batch at once. A packet sent at ``t`` is received at
``t + radio_delay``; the receiver's reaction (forward, rebroadcast, first data message) is sent
``processing_delay`` later, so a data message from depth d reaches the robot's controller
``d * (radio_delay + processing_delay)`` s after its reading. A data origination at ``t_o`` is
handled at its reception instant ``t_o + radio_delay`` from the state the mote had then (with the
default delays no reception falls in between, so this is exact).

Node ``M`` (after the ``M`` motes) is the robot's mote, the root of every query tree. Queries are
issued automatically every ``query_period`` s from ``t0``, centred at the robot's position then.
Each data message travels the tree of the query it answers.

Several robots (``n_robots`` = R): nodes ``M .. M+R-1`` are their motes; each issues its own
query every ``query_period`` s (radius ``query_ranges[r]``), the root of its own trees, and
``advance(t, xy, robot=r)`` returns what robot r's mote received. A robot's mote that hears
another robot's query (from that robot or a mote of its tree) joins the tree as a leaf (least
depth heard, ties to the lowest id; it rebroadcasts nothing), so ``share`` can send it readings
along the tree: SHARE packets (``network.messages.share_capacity`` readings each) addressed to its
parent there and forwarded hop by hop to the root, with the channel's loss and delays, counted
in ``shared``. A robot's counts (``robot_counts``) are those of its own queries: its trees'
broadcasts, the data answering them and the share packets travelling its trees to it.

Counting (``counts``, ``query_counts``, see ``MessageCounts``): a transmission is counted by
kind (query broadcast or rebroadcast; data origination or forward, each by why it travels:
flagged, heartbeat, flag change, flag off) at the instant its packet lands, every reception by a
mote or the robot's mote as it happens, ``lost`` for each link the channel dropped,
``delivered`` when ``advance`` hands the message to the controller. A mote that died meanwhile
sends nothing. A data message is one packet whatever it carries (reading, missing ids, liveness
bitmap: ``network.messages.data_layout`` says how it fits in the payload), counted once; every
mote that hears a data message or a forward takes in its liveness bitmap (``network.mote``).

Storage: the links (``network.links``, found with a k-d tree) and what each mote keeps about
another (``network.mote``) are kept per radio neighbour, so memory grows with M x neighbours
(10,000 motes: ~0.15 GB for the whole process); a liveness bitmap travels as a window of at
most ``MoteLogic.bitmap_width`` ids from its first id; only border-response's liveness evidence
is (M, M) (int32: 0.4 GB at 10,000 motes). Which parts are stored how changes no message.

Optional parts, all off by default (the defaults run exactly the model above): pick-up points
(``network.pickup``: queries rooted at a mote on the robot's route that holds the answers),
sensor noise (``noise_c``: Gaussian, from a child of the network's seed stream, so the loss draws
stay those of a noiseless run), duty-cycled radios (``network.duty``: packets for a sleeping
mote wait for it; the robots' motes never sleep) and per-mote energy (``energy()``,
``network.energy``; ``node_counts`` covers the M motes and then the R robots' motes). Pick-up
points need one robot (the route, the beacon and the held answers are robot 0's): with
``n_robots`` > 1 they are refused; noise, duty cycle and energy work with any number of robots.
``answer_stats`` keeps the age of each answer per robot (readings shared by another robot are
not answers); ``answer_stats()`` pools all robots.
"""
from __future__ import annotations

import heapq
import math
from typing import Callable

import numpy as np

from network.channel import DiskChannel
from network.config import NetworkConfig
from network.failures import Failures
from network.duty import DutyCycle
from network.links import Links
from network.energy import energy_report, mote_energy_j
from network.messages import (BEACON, COL_BEACON, COL_DATA, COL_DELIVERED, COL_FORWARD, COL_LOST, COL_ROBOT_RX, COL_RX,
                              COL_SHARED, COL_WAKE, COLS, DATA, FLAGGED, FORWARD, QUERY, SHARE, Delivery, MessageCounts,
                              Query, share_capacity)
from network.messages import empty_tuples as _empty
from network.mote import MoteLogic
from network.pickup import HoldStore, nearest_mote, pickup_point
from network.small import any_rows as _any_rows
from network.small import every as _every
from network.small import full as _full
from network.small import nz as _nz

OUTSIDE, ANSWERING, BORDER, QUIET, DEAD = 0, 1, 2, 3, 4  # mote_states() values
#: The name of each mote_states() value, indexed by it (what a video colours and labels).
MOTE_STATE_NAMES = ("outside", "answering", "border", "quiet", "dead")
ROOT_PARENT, NO_PARENT = -2, -1  # parents() values

_US = 1_000_000  # clock ticks per second
# A batch of n packets is a tuple of four arrays, so that a gather or a join is four calls:
# (12, n) int64 rows: sender, kind, query, origin, border flag (0/1), forward bit (0/1), destination,
# hops so far, query depth field, why it travels (FLAGGED .. FLAG_OFF), the liveness bitmap's epoch
# (network.mote) and its start; (2, n) float rows: reading time, reading; the liveness bitmap (a
# window (n, W) bool of ids from its start); (n,) object: the missing tuples.
_S, _K, _Q, _O, _B, _F, _D, _H, _DP, _W, _AE, _LS = range(12)  # rows of b[0]
_NINT = 12
_RT, _T = 0, 1  # rows of b[1]


_new, _set = object.__new__, object.__setattr__


def _key(t: float) -> int:
    return int(round(t * _US))


class SensorNetwork:
    """The motes, the radio and the queries. See the module docstring for the event model.

    ``mote_positions`` (M, 2) m; ``read_temperature(t)`` -> (M,) true degC of every mote at ``t`` s;
    ``rng`` a ``np.random.Generator`` or an int seed. ``channel`` replaces the unit-disc radio.
    ``n_robots``: robots' motes (R); ``query_ranges``: their query radii (m, default all
    ``config.query_range``). ``config.pickup`` with ``n_robots`` > 1 is a ``ValueError``.
    """

    def __init__(self, mote_positions: np.ndarray, read_temperature: Callable[[float], np.ndarray],
                 config: NetworkConfig, rng, t0: float = 0.0, channel=None, n_robots: int = 1,
                 query_ranges=None):
        config.validate()
        self.config = config
        self.positions = np.asarray(mote_positions, dtype=float).reshape(-1, 2)
        self._xy = [tuple(p) for p in self.positions.tolist()]  # each mote's (x, y) m, as a delivery gives it
        m = self.n_motes = len(self.positions)
        if m == 0:
            raise ValueError("mote_positions: no motes")
        self.rng = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
        self.read_temperature = read_temperature
        self.channel = channel or DiskChannel(config.radio_range, config.loss, config.radio_delay)
        self.failures = Failures(m, config, self.rng)
        nr = self.n_robots = int(n_robots)
        if nr < 1:
            raise ValueError(f"n_robots: must be >= 1, got {n_robots}")
        # the links, per neighbour; a channel without ``neighbours`` gets them as a dense matrix
        self._sparse = hasattr(self.channel, "neighbours")
        if self._sparse:
            self._links = Links(m, nr, *self.channel.neighbours(self.positions))
        else:
            self._links = Links.from_dense(self.channel.links(self.positions), nr)
        self.logic = MoteLogic(m, config, config.strategy, neighbours=self._links.in_neighbours())
        self._bw = self.logic.bitmap_width
        ranges = [config.query_range] * nr if query_ranges is None else [float(x) for x in query_ranges]
        if len(ranges) != nr or not all(x > 0 for x in ranges):
            raise ValueError(f"query_ranges: expected {nr} radii > 0 m, got {list(query_ranges)}")
        self.query_ranges = tuple(ranges)
        if config.pickup and nr > 1:
            raise ValueError("network.pickup: one robot only (run.robots = 1)")
        self._robot_xy = None
        self._robots_xy = [None] * nr  # each robot mote's position (m)
        self._fail = np.append(self.failures.fail_time, [math.inf] * nr)  # view incl. the robots' motes
        self._alive_until = float(self._fail.min())  # s: before then every radio works
        self._all_hear = isinstance(self.channel, DiskChannel)  # it takes can_hear None (every radio works)
        hop = config.hop_delay
        self._rd_us = _key(config.radio_delay)
        self._proc = config.processing_delay
        self.duty = DutyCycle(m, config.awake_fraction, config.duty_period) if config.awake_fraction < 1.0 else None
        if self.duty is not None:
            hop += (1.0 - config.awake_fraction) * config.duty_period  # the longest wait for a wake-up
        paths = 2 if config.pickup else 1  # the directed flood to the pick-up mote, then its tree
        r = (int(math.ceil((config.dt + paths * (m + 2) * hop) / config.query_period)) + 2) * nr
        self._R = r
        self._ring_q = np.full(r, -1, dtype=np.int64)
        self._ring_tr = np.full(r, math.inf)
        self._ring_end = np.full(r, -math.inf)
        self._joined = np.zeros((r, m), dtype=bool)
        self._parent = np.full((r, m), NO_PARENT, dtype=np.int64)
        self._depth = np.full((r, m), -1, dtype=np.int64)
        self._disc = np.zeros((r, m), dtype=bool)
        self.queries: list[Query] = []
        self.robot_queries: list[list[Query]] = [self.queries] if nr == 1 else [[] for _ in range(nr)]
        self._retired = [False] * nr  # robots whose motes issue no more queries
        self._rparent = np.full((r, nr), NO_PARENT, dtype=np.int64)  # robots' motes in others' trees
        self._rdepth = np.full((r, nr), -1, dtype=np.int64)
        self._counts = np.zeros(len(COLS), dtype=np.int64)
        self._coltab = _count_columns(nr > 1, config.pickup)
        self._simple = nr == 1 and not config.pickup  # _handle's fast path  # counts column of each (kind, why)
        self._qcounts = np.zeros((16, len(COLS)), dtype=np.int64)
        self._slots: dict[int, list] = {}
        self._heap: list[int] = []
        self._pending: list[list[Delivery]] = [[] for _ in range(nr)]
        self._read_cache = (None, None)
        self._now = self.t0 = float(t0)
        self._noise = self.rng.spawn(1)[0] if config.noise_c > 0 else None
        self._tx = np.zeros(m + nr, dtype=np.int64)  # transmissions per node (the robots' motes last)
        self._rx = np.zeros(m + nr, dtype=np.int64)  # receptions per node
        self._pid = 0  # packets transmitted so far (identifies a packet waiting for wake-ups)
        # per robot: s from reading to its mote, per answer delivered (readings shared by others not)
        self._ages: list[list[float]] = [[] for _ in range(nr)]
        self._route, self._speed = None, 0.0
        self._pick = np.full(r, -1, dtype=np.int64)  # pick-up mote of each kept query
        self._pick_xy = np.zeros((r, 2))
        self._pick_t = np.full(r, math.inf)
        self._geo = np.zeros((r, m), dtype=bool)  # relayed the query toward its pick-up mote
        self.hold = HoldStore()
        self._seen = np.full(m, -np.inf)  # s: when each mote last heard the robot's beacon
        self._slot(_key(t0))[2] = True
        if config.pickup:
            self._slot(_key(t0))[3] = True

    # -- public ------------------------------------------------------------------------------
    def place(self, robot: int, robot_xy) -> None:
        """Robot ``robot``'s mote is at ``robot_xy`` (m) from now on (its links follow)."""
        x, y = float(robot_xy[0]), float(robot_xy[1])
        old = self._robots_xy[robot]
        if old is None or x != old[0] or y != old[1]:
            self._robots_xy[robot] = xy = np.array([x, y])
            if robot == 0:
                self._robot_xy = xy
            self._links.set_robot(robot, self.channel.links_from(xy, self.positions))
            if self.n_robots > 1:
                others = [j for j in range(self.n_robots) if j != robot and self._robots_xy[j] is not None]
                if others:
                    pts = np.array([self._robots_xy[j] for j in others])
                    self._links.set_robot_pair(robot, others, self.channel.links_from(xy, pts))

    def advance(self, t: float, robot_xy, robot: int = 0) -> list[Delivery]:
        """Run every event up to ``t`` s with robot ``robot``'s mote at ``robot_xy`` (m) meanwhile
        (the others where ``place`` last put them); return the data messages that robot's mote
        received, in arrival order."""
        if t < self._now - 1e-9:
            raise ValueError(f"t: time runs forward, got {t} after {self._now}")
        kt = _key(t)
        heap = self._heap
        if heap and heap[0] <= kt:  # the robots' links matter only to events (most calls have none)
            self.place(robot, robot_xy)
        while heap and heap[0] <= kt:
            k = heapq.heappop(heap)
            self._process(k, self._slots.pop(k))
        if t > self._now:
            self._now = t
        pending = self._pending[robot]
        if not pending or pending[0].arrival_time > t + 1e-9:
            return []
        n = 1
        while n < len(pending) and pending[n].arrival_time <= t + 1e-9:
            n += 1
        out, self._pending[robot] = pending[:n], pending[n:]
        qids = [d.query if d.query >= 0 else d.via for d in out]
        q0 = qids[0]
        if qids.count(q0) == n:  # the usual case: one query's answers
            self._qcounts[q0, COL_DELIVERED] += n
            self._counts[COL_DELIVERED] += n
        else:
            self._add(COL_DELIVERED, np.array(qids, dtype=np.int64))
        self._ages[robot].extend(d.arrival_time - d.reading_time for d in out if d.shared_by < 0)
        return out

    def share(self, t: float, robot: int, to: int, readings) -> int:
        """Robot ``robot``'s mote sends ``readings`` (tuples: mote id, degC, measurement time s,
        border flag) toward robot ``to`` at ``t`` s, along the newest live tree of ``to`` it has
        joined; returns the share packets sent (0 when it is in none of ``to``'s trees)."""
        readings = list(readings)
        if not readings or robot == to:
            return 0
        best = None
        for q in reversed(self.robot_queries[to]):
            s = q.id % self._R
            if self._ring_q[s] != q.id:
                break
            if t < q.t_end and self._rparent[s, robot] != NO_PARENT:
                best = q
                break
        if best is None:
            return 0
        s = best.id % self._R
        cap = share_capacity(self.config.payload_bytes)
        chunks = [tuple(readings[i: i + cap]) for i in range(0, len(readings), cap)]
        n = len(chunks)
        payload = np.empty(n, dtype=object)
        payload[:] = chunks
        node = self.n_motes + robot
        b = _batch(_full(n, node), SHARE, _full(n, best.id), _full(n, t), np.zeros(n), np.zeros(n, bool),
                   np.ones(n, bool), _full(n, self._rparent[s, robot]), payload, np.zeros(n, np.int64),
                   _full(n, self._rdepth[s, robot]), origin=_full(n, node), width=self._bw)
        self._slot(_key(t) + self._rd_us)[1].append(b)
        return n

    def retire(self, robot: int) -> None:
        """Robot ``robot``'s mote issues no more queries (it still hears and relays)."""
        self._retired[robot] = True

    def robot_counts(self, robot: int) -> MessageCounts:
        """The counts of robot ``robot``'s own queries (see the module docstring)."""
        if self.n_robots == 1:
            return self.counts
        ids = [q.id for q in self.robot_queries[robot]]
        row = self._qcounts[ids].sum(axis=0) if ids else np.zeros(len(COLS), np.int64)
        return MessageCounts.from_row(row, self.config.tx_energy_mj, self.config.rx_energy_mj)

    def set_route(self, route, speed: float) -> None:
        """The route (K, 2) m the robot means to drive at ``speed`` m/s (pick-up points only)."""
        self._route = None if route is None else np.asarray(route, dtype=float).reshape(-1, 2)
        self._speed = float(speed)

    def answer_stats(self, robot: int | None = None) -> dict:
        """Answers meant for robot ``robot`` (originations answering its queries sent to be
        forwarded: flagged, heartbeat and flag-change data) against those its mote handed to its
        controller, and their age at delivery (s from reading to the robot's mote); ``None``: all
        robots together (the same with one robot). Readings shared by another robot are not
        answers. With pick-up points, answers held, expired and left."""
        if robot is None or self.n_robots == 1:
            c = self._counts
            ages = [a for r in self._ages for a in r] if robot is None else self._ages[robot]
        else:
            ids = [q.id for q in self.robot_queries[robot]]
            c = self._qcounts[ids].sum(axis=0) if ids else np.zeros(len(COLS), np.int64)
            ages = self._ages[robot]
        gen = int(c[COL_DATA] + c[COL_DATA + 1] + c[COL_DATA + 2])
        got = len(ages)
        a = np.asarray(ages, dtype=float)
        out = {"generated": gen, "delivered": got, "delivered_fraction": round(got / gen, 6) if gen else None,
               "age_mean_s": round(float(a.mean()), 6) if len(a) else None,
               "age_median_s": round(float(np.median(a)), 6) if len(a) else None,
               "age_p90_s": round(float(np.quantile(a, 0.9)), 6) if len(a) else None}
        if self.config.pickup:
            out.update(held=self.hold.stored, expired=self.hold.expired, still_held=self.hold.left())
        return out

    def node_counts(self) -> tuple[np.ndarray, np.ndarray]:
        """(M + R,) transmissions and (M + R,) receptions per node so far (the robots' motes last)."""
        return self._tx.copy(), self._rx.copy()

    def mote_energy(self) -> np.ndarray:
        """(M,) J each mote spent from the start to now (or its death), ``network.energy``."""
        m = self.n_motes
        life = np.maximum(np.minimum(self.failures.fail_time, self._now) - self.t0, 0.0)
        awake = life if self.duty is None else np.minimum(self.duty.awake_time(self.t0, self.t0 + life), life)
        return mote_energy_j(self.config, self._tx[:m], self._rx[:m], awake, life)

    def energy(self) -> dict:
        """Total, mean and max per-mote energy (J) so far and the network's lifetime at that rate
        (``network.energy.energy_report``); the robots' motes are not counted."""
        life = np.maximum(np.minimum(self.failures.fail_time, self._now) - self.t0, 0.0)
        return energy_report(self.config, self.mote_energy(), life)

    @property
    def counts(self) -> MessageCounts:
        """Transmissions by kind and receptions over the whole run so far."""
        return MessageCounts.from_row(self._counts, self.config.tx_energy_mj, self.config.rx_energy_mj)

    @property
    def query_counts(self) -> list[MessageCounts]:
        """The same counts, per query (index = query id)."""
        c = self.config
        return [MessageCounts.from_row(row, c.tx_energy_mj, c.rx_energy_mj) for row in self._qcounts[: len(self.queries)]]

    def mote_states(self, t: float) -> np.ndarray:
        """(M,) int8: OUTSIDE, ANSWERING (spatiotemporal), BORDER / QUIET (border flag), DEAD."""
        active = np.zeros(self.n_motes, dtype=bool)
        live = (self._ring_tr <= t) & (t < self._ring_end)
        for s in live.nonzero()[0]:
            active |= self._joined[s]
        st = np.full(self.n_motes, OUTSIDE, dtype=np.int8)
        if self.config.strategy == "border":
            st[active] = np.where(self.logic.flag[active], BORDER, QUIET)
        else:
            st[active] = ANSWERING
        st[self.failures.fail_time <= t] = DEAD
        return st

    def parents(self, query: int | None = None) -> np.ndarray:
        """(M,) parent of each mote in the tree of ``query`` (default: the latest): a mote index,
        ROOT_PARENT (-2) for the robot's mote, NO_PARENT (-1) when not in the tree."""
        s = self._ring_slot(query)
        p = self._parent[s].copy()
        p[p >= self.n_motes] = ROOT_PARENT
        return p

    def depths(self, query: int | None = None) -> np.ndarray:
        """(M,) hop depth of each mote in the tree of ``query`` (-1 when not in it)."""
        return self._depth[self._ring_slot(query)].copy()

    def kill(self, ids, t: float) -> None:
        """Break motes ``ids`` at time ``t`` s (they neither send nor receive afterwards)."""
        self.failures.break_motes(ids, t)
        self._fail[:self.n_motes] = self.failures.fail_time
        self._alive_until = float(self._fail.min())

    def set_lying(self, ids, mode: str, value: float) -> None:
        """Make motes ``ids`` lie: ``stuck`` at ``value`` degC or ``offset`` by ``value`` degC."""
        self.failures.set_lying(ids, mode, value)

    # -- events ------------------------------------------------------------------------------
    def _ring_slot(self, query):
        if not self.queries:
            raise ValueError("no query issued yet")
        q = len(self.queries) - 1 if query is None else int(query)
        s = q % self._R
        if self._ring_q[s] != q:
            raise ValueError(f"query {q}: no longer kept (only the last {self._R})")
        return s

    def _slot(self, k: int) -> list:
        slot = self._slots.get(k)
        if slot is None:
            slot = self._slots[k] = [[], [], False, False, []]  # originations, packet batches, query issue,
            # beacon, receptions that waited for a wake-up
            heapq.heappush(self._heap, k)
        return slot

    def _process(self, k: int, slot: list) -> None:
        t = k / _US
        orig, batches, issue, beacon, woken = slot
        if issue:
            self._issue(t, k)
        if beacon:
            self._beacon(t, k)
        if orig:
            b = self._originate((k - self._rd_us) / _US, orig)
            if b is not None:
                batches.append(b)
        if batches:
            self._receive(t, batches[0] if len(batches) == 1 else _concat(batches))
        if woken:
            self._receive_woken(t, woken)

    def _issue(self, t: float, k: int) -> None:
        cfg = self.config
        m = self.n_motes
        for robot in range(self.n_robots):
            if self._retired[robot]:
                continue
            xy = self._robots_xy[robot]
            if xy is None:
                raise ValueError(f"robot {robot}: its mote was never placed")
            qid = len(self.queries)
            s = qid % self._R
            dest = -1
            pick = {}
            if cfg.pickup:  # one robot only (checked in __init__)
                pt, ahead = pickup_point(self._route, xy, self._speed, cfg.pickup_lead)
                dest = self._pick[s] = nearest_mote(self.positions, pt)
                self._pick_xy[s], self._pick_t[s] = pt, t + ahead
                self._geo[s] = False
                pick = {"pickup": (float(pt[0]), float(pt[1])), "pickup_time": t + ahead, "pickup_mote": dest}
            q = Query(qid, t, (float(xy[0]), float(xy[1])), self.query_ranges[robot], t + cfg.dt, cfg.t_p, robot,
                      **pick)
            if self.n_robots > 1:
                self.queries.append(q)
            self.robot_queries[robot].append(q)
            self._ring_q[s], self._ring_tr[s], self._ring_end[s] = qid, t, q.t_end
            self._joined[s] = False
            self._parent[s] = NO_PARENT
            self._depth[s] = -1
            self._rparent[s] = NO_PARENT
            self._rdepth[s] = -1
            self._disc[s] = q.contains(self.positions)
            if qid >= len(self._qcounts):
                self._qcounts = np.vstack([self._qcounts, np.zeros_like(self._qcounts)])
            batch = _batch(np.array([m + robot]), QUERY, np.array([qid]), np.array([t]), np.zeros(1),
                           np.zeros(1, bool), np.zeros(1, bool), np.array([dest]), _empty(1), np.zeros(1, np.int64),
                           np.zeros(1, np.int64), width=self._bw)
            self._slot(k + self._rd_us)[1].append(batch)
        self._slot(k + _key(cfg.query_period))[2] = True

    def _beacon(self, t: float, k: int) -> None:
        """The robot's mote announces itself (pick-up points): heard, a holder hands on its answers."""
        m = self.n_motes
        q = max(len(self.queries) - 1, 0)
        b = _batch(np.array([m]), BEACON, np.array([q]), np.array([t]), np.zeros(1), np.zeros(1, bool),
                   np.zeros(1, bool), np.array([-1]), _empty(1), np.zeros(1, np.int64), np.zeros(1, np.int64), width=self._bw)
        self._slot(k + self._rd_us)[1].append(b)
        self._slot(k + _key(self.config.beacon_period))[3] = True

    def _read(self, t: float) -> np.ndarray:
        if self._read_cache[0] == t:
            return self._read_cache[1]
        temps = np.asarray(self.read_temperature(t), dtype=float).reshape(-1)
        if temps.shape != (self.n_motes,):
            raise ValueError(f"read_temperature: expected {self.n_motes} readings, got {temps.shape}")
        if self.failures.observe(t, temps):
            self._fail[:self.n_motes] = self.failures.fail_time
            self._alive_until = float(self._fail.min())
        self._read_cache = (t, temps)
        return temps

    def _originate(self, t_o: float, items: list):
        q1 = items[0][0]  # the query of every item, or None
        if len(items) == 1:
            _, motes, qs = items[0]
        else:
            motes = np.concatenate([m for _, m, _ in items])
            qs = np.concatenate([q for _, _, q in items])
            if any(it[0] != q1 for it in items):
                q1 = None
        temps = self._read(t_o)
        if t_o >= self._alive_until:  # (before, every mote works)
            ok = self._fail[motes] > t_o
            if not _every(ok):
                motes, qs = motes[ok], qs[ok]
        if not len(motes):
            return None
        sensed = temps[motes]
        if self._noise is not None:
            sensed = sensed + self._noise.normal(0.0, self.config.noise_c, len(motes))
        readings = self.failures.reported(motes, sensed)
        lg = self.logic
        if q1 is None:
            s = qs % self._R
            depth, parent = self._depth[s, motes], self._parent[s, motes]
        else:  # one query: its rows
            s = q1 % self._R
            depth, parent = self._depth[s].take(motes), self._parent[s].take(motes)

        def in_disc():  # (n, K): whether each mote's neighbours lie in its query's disc
            return self._disc[(qs % self._R)[:, None], lg.nbr.take(motes, 0)] & lg.valid.take(motes, 0)

        flag, fwd, why, missing, alive, epoch = lg.originate(motes, qs, readings, t_o, in_disc, depth)
        b = _batch(motes, DATA, qs, t_o, readings, flag, fwd, parent, missing, 0, 0, origin=motes,
                   why=why, alive=alive, epoch=epoch, width=self._bw)
        if self.config.pickup:
            near = fwd & self._near_robot(t_o + self.config.radio_delay, motes)
            b[0][_D][near] = self.n_motes  # straight to the robot's mote
            own = fwd & ~near & (self._pick[qs % self._R] == motes)  # a pick-up mote's own answers: kept
            if _nz(own):
                i = own.nonzero()[0]
                rows = _rows(b, i)
                rows[0][_K] = FORWARD
                self._hold(motes[i], rows)
        return b

    def _near_robot(self, t: float, ids: np.ndarray) -> np.ndarray:
        """Whether motes ``ids`` heard the robot's beacon within a beacon period before ``t``."""
        return t - self._seen[ids] <= self.config.beacon_period + 1e-9

    def _hold(self, holders: np.ndarray, rows: tuple) -> None:
        """Pick-up motes ``holders`` keep answers ``rows`` (the forward packets they will send),
        until the query's pick-up time + ``pickup_hold``."""
        hq = holders * (len(self.queries) + 1) + rows[0][_Q]
        for g in np.unique(hq).tolist():  # one batch per holder and query
            i = (hq == g).nonzero()[0]
            h, q = int(holders[i[0]]), int(rows[0][_Q][i[0]])
            held = _rows(rows, i)
            held[0][_S] = h
            self.hold.put(h, float(self._pick_t[q % self._R]) + self.config.pickup_hold, held)

    def _hand_on(self, t: float, holders: np.ndarray) -> None:
        """Motes ``holders`` heard the robot's beacon at ``t``: each sends every answer it holds
        to the robot's mote once, ``processing_delay`` later (expired ones are dropped)."""
        self._seen[holders] = t
        out = []
        for h in np.unique(holders).tolist():
            if self.hold.holding(h):
                out += self.hold.take(h, t)
        if out:
            b = out[0] if len(out) == 1 else _concat(out)
            b[0][_D][:] = self.n_motes
            self._slot(_key(t + self._proc) + self._rd_us)[1].append(b)

    def _receive(self, t: float, b: tuple) -> None:
        m = self.n_motes
        sender = b[0][_S]
        t_sent = t - self.config.radio_delay
        if t_sent >= self._alive_until:  # (before, every mote works)
            ok = self._fail[sender] > t_sent  # a mote dead before sending drops it
            if not _every(ok):
                b = _rows(b, ok.nonzero()[0])
                sender = b[0][_S]
                if not len(sender):
                    return
        kind, q = b[0][_K], b[0][_Q]
        q0 = int(q[0])
        one = q0 if _every(q == q0) else None
        self._count(kind, b[0][_W], q, one)  # transmissions, by kind and why
        self._tx += np.bincount(sender, minlength=m + self.n_robots)
        links = self._links if self._sparse else self._links.dense()
        hear = None if self._all_hear and t < self._alive_until else self._fail > t
        ti, rj, tried = self.channel.receive(links, sender, hear, self.rng)
        if one is None:
            self._add(COL_LOST, q, weights=tried - np.bincount(ti, minlength=len(sender)))
        else:
            lost = int(tried.sum()) - len(ti)
            self._qcounts[one, COL_LOST] += lost
            self._counts[COL_LOST] += lost
        if self.duty is not None and len(rj):
            asleep = ~self.duty.awake(rj, t)
            if _nz(asleep):
                self._wait_for_wake(t, b, ti[asleep], rj[asleep])
                ti, rj = ti[~asleep], rj[~asleep]
        self._pid += len(sender)
        self._handle(t, b, ti, rj, one)

    def _wait_for_wake(self, t: float, b: tuple, ti: np.ndarray, rj: np.ndarray) -> None:
        """Receptions (packet ``ti`` of ``b`` by mote ``rj``) of sleeping motes: each sender sends
        the packet again at the receiver's next wake-up after ``t`` (``network.duty``), landing a
        radio delay later."""
        wake = self.duty.next_wake(rj, t)
        keys = np.array([_key(w) for w in wake.tolist()], dtype=np.int64) + self._rd_us
        for kk in np.unique(keys).tolist():
            i = (keys == kk).nonzero()[0]
            rows = _rows(b, ti[i])
            self._slot(kk)[4].append((rows, rj[i], self._pid + ti[i]))

    def _receive_woken(self, t: float, woken: list) -> None:
        """The resends for motes that were asleep: one transmission per packet and wake-up
        instant (its sender alive), received if the link still exists and the receiver is alive."""
        b = _concat([w[0] for w in woken]) if len(woken) > 1 else woken[0][0]
        rj = np.concatenate([w[1] for w in woken])
        pid = np.concatenate([w[2] for w in woken])
        sender = b[0][_S]
        live = self._fail[sender] > t - self.config.radio_delay
        _, first = np.unique(np.where(live, pid, -1), return_index=True)
        first = first[live[first]]
        self._add(COL_WAKE, b[0][_Q][first])
        self._tx += np.bincount(sender[first], minlength=self.n_motes + self.n_robots)
        ok = live & (self._fail[rj] > t) & self._links.has(sender, rj)
        if not _every(ok):
            b = _rows(b, ok.nonzero()[0])
            rj = rj[ok]
        if len(rj):
            self._handle(t, b, np.arange(len(rj)), rj)

    def _handle(self, t: float, b: tuple, ti: np.ndarray, rj: np.ndarray, one=None) -> None:
        """What the receivers ``rj`` do with packets ``ti`` of batch ``b`` landing at ``t``
        (``one``: the query of every packet, when they share one)."""
        if self._simple:
            return self._handle_simple(t, b, ti, rj, one)
        m = self.n_motes
        sender, kind, q = b[0][_S], b[0][_K], b[0][_Q]
        to_robot = rj >= m
        if one is None:
            qr = q[ti]
            self._add(COL_RX, qr)
            self._add(COL_ROBOT_RX, qr[to_robot])
        else:
            self._add(COL_RX, ti, one=one)
            self._add(COL_ROBOT_RX, ti[to_robot], one=one)
        self._rx += np.bincount(rj, minlength=m + self.n_robots)
        k = kind[ti]
        snd = sender[ti]
        mote_rx = ~to_robot
        is_data = k == DATA
        multi = self.n_robots > 1
        self.logic.heard(rj[mote_rx], np.minimum(snd[mote_rx], m) if multi else snd[mote_rx], t, is_data[mote_rx],
                         b[1][_T][ti][mote_rx])
        mq = (k == QUERY) & mote_rx
        if _nz(mq):
            geo = b[0][_D][ti] >= 0  # on its way to the pick-up mote
            if self.config.pickup and _nz(mq & geo):
                self._toward_pickup(t, b, ti[mq & geo], rj[mq & geo])
                mq &= ~geo
            if _nz(mq):
                self._join(t, b, ti[mq], rj[mq])
        if multi:
            rq = (k == QUERY) & to_robot
            if _nz(rq):
                self._join_robots(t, b, ti[rq], rj[rq] - m)
        carried = (k == DATA) | (k == FORWARD)
        if self.config.pickup:
            mb = (k == BEACON) & mote_rx
            if _nz(mb):
                self._hand_on(t, rj[mb])
        mdat = mote_rx & carried  # data and forwards heard by motes: liveness evidence
        if _nz(mdat) and self.logic.border_mode:
            di = ti[mdat]
            self.logic.overheard(rj[mdat], b[0][_O][di], (b[0][_LS][di], b[2][di]), b[0][_AE][di], b[1][_RT][di],
                                 (b[0][_B][di] == 0) & (b[1][_T][di] < self.config.border_threshold), k[mdat] == DATA)
        md = (carried | (k == SHARE)) & (rj == b[0][_D][ti])  # addressed: data, forwards and share packets
        if not _nz(md):
            return
        a, r = ti[md], rj[md]
        at_mote = r < m
        if _nz(at_mote):
            am, rm = a[at_mote], r[at_mote]
            own = kind[am] != SHARE  # a child's own data: the parent takes note (not a robot's share)
            self.logic.addressed(rm[own], sender[am][own], q[am][own])
            f = b[0][_F][am] != 0
            if _nz(f):
                rm = rm[f]
                nb = _rows(b, am[f])  # the forwards: a share packet stays one
                ints = nb[0]
                qa = ints[_Q]
                ints[_S] = rm
                ints[_K] = np.where(ints[_K] == SHARE, SHARE, FORWARD)
                ints[_D] = self._parent[qa % self._R, rm]
                ints[_H] += 1
                if self.config.pickup:
                    near = self._near_robot(t + self._proc, rm)
                    nb[0][_D][near] = m  # the robot is in range: straight to its mote
                    at_pick = ~near & (self._pick[qa % self._R] == rm)  # the answers' pick-up mote holds them
                    if _nz(at_pick):
                        self._hold(rm[at_pick], _rows(nb, at_pick.nonzero()[0]))
                        nb = _rows(nb, (~at_pick).nonzero()[0])
                if _size(nb):
                    self._slot(_key(t + self._proc) + self._rd_us)[1].append(nb)
        keep = ~at_mote
        ar, robots = a[keep], r[keep] - m
        fw = b[0][_F][ar] != 0  # the robot's mote hands on to its controller what a mote would forward
        ar, robots = ar[fw], robots[fw]
        if len(ar):
            self._to_controller(t, b, ar, robots)

    def _to_controller(self, t: float, b: tuple, ar: np.ndarray, robots: np.ndarray) -> None:
        """Packets ``ar`` of ``b``, addressed to robots' motes ``robots`` (array or list) at ``t``, to be
        forwarded: their controllers get them ``processing_delay`` later."""
        m = self.n_motes
        arrival = t + self._proc
        pos = self._xy
        epoch_s = self.config.liveness_epoch
        ms = b[3].take(ar)
        lv = b[2].take(ar, 0)
        listed = _any_rows(lv).tolist() if lv.shape[1] else [False] * len(ar)
        ints = b[0].take(ar, 1).tolist()
        floats = b[1].take(ar, 1).tolist()
        queries = self.queries
        pending = self._pending
        robots = robots if isinstance(robots, list) else robots.tolist()
        for j, (robot, o, qi, k, temp, rt, border, hops, ae, ls) in enumerate(zip(
                robots, ints[_O], ints[_Q], ints[_K], floats[_T], floats[_RT], ints[_B], ints[_H], ints[_AE],
                ints[_LS])):
            append = pending[robot].append
            if k == SHARE:
                pending[robot].extend(
                    Delivery(int(mid), pos[mid], float(temp), float(rt), arrival,
                             bool(border), hops=hops + 1, shared_by=o - m, via=qi)
                    for mid, temp, rt, border in ms[j])
                continue
            qq = queries[qi]
            alive = tuple((lv[j].nonzero()[0] + ls).tolist()) if listed[j] else ()
            since = ae * epoch_s if alive else -math.inf
            d = _new(Delivery)  # Delivery(...) without the frozen dataclass's per-field __init__ cost
            _set(d, "__dict__", {"mote_id": o, "position": pos[o], "temperature": temp, "reading_time": rt,
                                 "arrival_time": arrival, "border": border == 1, "missing": ms[j], "hops": hops + 1,
                                 "query": qi, "query_center": qq.center, "query_radius": qq.radius, "alive": alive,
                                 "alive_since": since, "shared_by": -1, "via": -1})
            append(d)

    def _handle_simple(self, t: float, b: tuple, ti: np.ndarray, rj: np.ndarray, one) -> None:
        """``_handle`` with one robot and no pick-up points (the usual run), in fewer numpy calls:
        the batch holds only queries, data and forwards, and only queries have no destination
        (-1), so whole-batch masks are skipped when a batch holds one kind or the robot's mote
        hears nothing."""
        m = self.n_motes
        sender, kind, q = b[0][_S], b[0][_K], b[0][_Q]
        rx = np.bincount(rj, minlength=m + 1)
        self._rx += rx
        n_rob = int(rx[m])
        if one is None:
            qr = q[ti]
            self._add(COL_RX, qr)
            if n_rob:
                self._add(COL_ROBOT_RX, qr[rj == m])
        else:
            n = len(ti)
            self._qcounts[one, COL_RX] += n
            self._counts[COL_RX] += n
            if n_rob:
                self._qcounts[one, COL_ROBOT_RX] += n_rob
                self._counts[COL_ROBOT_RX] += n_rob
        if not len(ti):
            return
        n_query, n_data, n_fwd = np.bincount(kind, minlength=3).tolist()
        mixed = (n_query > 0) + (n_data > 0) + (n_fwd > 0) > 1
        if n_rob:
            mote = (rj < m).nonzero()[0]  # indices, then take: cheaper than two boolean gathers
            tm, rm = ti.take(mote), rj.take(mote)
        else:
            tm, rm = ti, rj
        km = kind[tm] if mixed else None
        if n_data and self.logic.border_mode:  # originations: their sender's reading (for the border rule)
            own, temps = km == DATA if mixed else True, b[1][_T][tm]
        else:
            own = temps = None
        self.logic.heard(rm, sender[tm], t, own, temps, robots=n_query > 0)
        if n_query:
            if mixed:
                mq = km == QUERY
                if _nz(mq):
                    self._join(t, b, tm[mq], rm[mq], one)
            elif len(tm):
                self._join(t, b, tm, rm, one)
        if not (n_data or n_fwd):
            return
        if self.logic.border_mode:  # data and forwards heard by motes: liveness evidence
            if mixed:
                c = km != QUERY
                di, dr, own = tm[c], rm[c], km[c] == DATA
            else:
                di, dr, own = tm, rm, n_data > 0
            if len(di):
                self.logic.overheard(dr, b[0][_O][di], (b[0][_LS][di], b[2][di]), b[0][_AE][di], b[1][_RT][di],
                                     (b[0][_B][di] == 0) & (b[1][_T][di] < self.config.border_threshold), own)
        md = rj == b[0][_D][ti]  # addressed: data and forwards (queries go to -1)
        if not _nz(md):
            return
        md = md.nonzero()[0]
        a, r = ti.take(md), rj.take(md)
        if n_rob:
            at_mote = r < m
            i = at_mote.nonzero()[0]
            am, rm = a.take(i), r.take(i)
        else:
            am, rm = a, r
        if len(am):
            self.logic.addressed(rm, sender[am], q[am] if one is None else one)
            f = b[0][_F][am] != 0
            nf = _nz(f)
            if nf:
                if nf < len(f):  # (spatiotemporal: every one is forwarded)
                    am, rm = am[f], rm[f]
                nb = _rows(b, am)  # the forwards
                ints = nb[0]
                ints[_S] = rm
                ints[_K] = FORWARD
                ints[_D] = self._parent[ints[_Q] % self._R, rm] if one is None else self._parent[one % self._R].take(rm)
                ints[_H] += 1
                self._slot(_key(t + self._proc) + self._rd_us)[1].append(nb)
        if n_rob:
            ar = a[~at_mote]
            ar = ar[b[0][_F][ar] != 0]  # the robot's mote hands on to its controller what a mote would forward
            if len(ar):
                self._to_controller(t, b, ar, [0] * len(ar))

    def _join(self, t: float, b: tuple, qti: np.ndarray, r: np.ndarray, one=None) -> None:
        """Motes ``r`` heard query packets ``qti`` of ``b`` at ``t``: those not yet in the query's
        tree join it (least depth, ties at random); ``one``: the query of every packet, when they
        share one (the same draws and result in fewer calls)."""
        if one is not None:
            return self._join_one(t, b, qti, r, one)
        q = b[0][_Q].take(qti)
        q0 = int(q[0]) if len(q) else -1
        if _every(q == q0):  # the query packets of a batch that also carries older answers
            return self._join_one(t, b, qti, r, q0)
        s, d = b[0][_S][qti], b[0][_DP][qti]
        slot = q % self._R
        ok = (self._ring_q[slot] == q) & ~self._joined[slot, r] & self._disc[slot, r] & (t < self._ring_end[slot])
        if not _nz(ok):
            return
        q, s, d, r, slot = q[ok], s[ok], d[ok], r[ok], slot[ok]
        order = np.lexsort((self.rng.random(len(q)), d, r, q))  # least depth, ties at random
        key = (q * (self.n_motes + 1) + r)[order]
        head = np.empty(len(key), dtype=bool)  # the first of each (query, mote) run
        head[0] = True
        np.not_equal(key[1:], key[:-1], out=head[1:])
        first = order[head]
        q, s, d, r, slot = q[first], s[first], d[first], r[first], slot[first]
        self._joined[slot, r] = True
        self._parent[slot, r] = s
        self._depth[slot, r] = d + 1
        self._flood_and_answer(t, q, r, d + 1)

    def _join_one(self, t: float, b: tuple, qti: np.ndarray, r: np.ndarray, q: int) -> None:
        slot = q % self._R
        if self._ring_q[slot] != q or not t < self._ring_end[slot]:
            return
        ok = ~self._joined[slot].take(r) & self._disc[slot].take(r)
        if not _nz(ok):
            return
        ok = ok.nonzero()[0]
        i, r = qti.take(ok), r.take(ok)
        s, d = b[0][_S].take(i), b[0][_DP].take(i)
        order = np.lexsort((self.rng.random(len(r)), d, r))  # least depth, ties at random
        key = r.take(order)
        head = np.empty(len(key), dtype=bool)  # the first of each mote's run
        head[0] = True
        np.not_equal(key[1:], key[:-1], out=head[1:])
        first = order[head]
        s, d, r = s.take(first), d.take(first) + 1, r.take(first)
        self._joined[slot, r] = True
        self._parent[slot, r] = s
        self._depth[slot, r] = d
        self._flood_and_answer(t, q, r, d)

    def _flood_and_answer(self, t: float, q, r: np.ndarray, depth: np.ndarray) -> None:
        """Motes ``r`` joined queries ``q`` (array, or an int: one query) at ``t`` at hop ``depth``:
        they rebroadcast the query and answer it every ``t_p`` s until its end (those inside its disc)."""
        cfg = self.config
        n = len(r)
        t_send = t + self._proc
        k_send = _key(t_send)
        self._slot(k_send + self._rd_us)[1].append(
            _batch(r, QUERY, q, t_send, 0.0, False, False, -1, _empty(n), 0, depth, width=self._bw))
        if isinstance(q, (int, np.integer)):
            q = int(q)
            r = r[self._disc[q % self._R].take(r)]
            if not len(r):
                return
            groups = [(q, r)]
        else:
            inside = self._disc[q % self._R, r]
            q, r = q[inside], r[inside]
            if not len(q):
                return
            q0 = int(q[0])
            groups = [(q0, r)] if _every(q == q0) else [(qq, r[q == qq]) for qq in np.unique(q).tolist()]
        for qq, motes in groups:
            t_end = self._ring_end[qq % self._R]
            item = (qq, motes, _full(len(motes), qq, np.int64))  # query, motes, the query per mote
            i = 0
            while t_send + i * cfg.t_p < t_end - 1e-6:
                self._slot(k_send + _key(i * cfg.t_p) + self._rd_us)[0].append(item)
                i += 1

    def _join_robots(self, t: float, b: tuple, qti: np.ndarray, robots: np.ndarray) -> None:
        """Robots' motes that heard another robot's query join its tree as leaves (least depth)."""
        q, s, d = b[0][_Q][qti], b[0][_S][qti], b[0][_DP][qti]
        slot = q % self._R
        roots = np.fromiter((self.queries[i].robot for i in q.tolist()), dtype=np.int64, count=len(q))
        ok = ((roots != robots) & (self._ring_q[slot] == q) & (self._rparent[slot, robots] == NO_PARENT)
              & (t < self._ring_end[slot]))
        for qq, ss, dd, rr, sl in sorted(zip(q[ok].tolist(), s[ok].tolist(), d[ok].tolist(), robots[ok].tolist(),
                                             slot[ok].tolist()), key=lambda x: (x[2], x[1])):
            if self._rparent[sl, rr] == NO_PARENT:
                self._rparent[sl, rr] = ss
                self._rdepth[sl, rr] = dd + 1

    def _toward_pickup(self, t: float, b: tuple, qti: np.ndarray, r: np.ndarray) -> None:
        """Query packets ``qti`` on their way to their pick-up mote, heard by motes ``r``: the
        pick-up mote becomes the root of the query's tree and floods it; any other mote nearer the
        pick-up point than the sender passes the packet on once (``network.pickup``)."""
        q, target, snd = b[0][_Q][qti], b[0][_D][qti], b[0][_S][qti]
        slot = q % self._R
        ok = (self._ring_q[slot] == q) & (t < self._ring_end[slot])
        root = ok & (r == target) & ~self._joined[slot, r]
        if _nz(root):
            rq, rr = np.unique(np.stack([q[root], r[root]]), axis=1)
            rs = rq % self._R
            self._joined[rs, rr] = True
            self._parent[rs, rr] = rr
            self._depth[rs, rr] = 0
            self._flood_and_answer(t, rq, rr, np.zeros(len(rr), np.int64))
        pt = self._pick_xy[slot]
        pos = np.vstack([self.positions, self._robot_xy[None, :]])
        nearer = np.hypot(*(self.positions[r] - pt).T) < np.hypot(*(pos[snd] - pt).T)
        go = ok & (r != target) & nearer & ~self._geo[slot, r]
        if not _nz(go):
            return
        gq, gr = np.unique(np.stack([q[go], r[go]]), axis=1)
        self._geo[gq % self._R, gr] = True
        n = len(gr)
        t_send = t + self._proc
        self._slot(_key(t_send) + self._rd_us)[1].append(
            _batch(gr, QUERY, gq, _full(n, t_send, float), np.zeros(n), np.zeros(n, bool), np.zeros(n, bool),
                   self._pick[gq % self._R], _empty(n), np.zeros(n, np.int64), np.zeros(n, np.int64),
                   width=self._bw))

    # -- counting ----------------------------------------------------------------------------
    def _count(self, kind: np.ndarray, why: np.ndarray, q: np.ndarray, one=None) -> None:
        """Count transmissions by column; ``one``: the query of every packet, when they share one."""
        col = self._coltab[kind, why]
        if one is not None:  # the usual case: one query's packets
            q0 = one
            c = np.bincount(col, minlength=COL_RX)
            if len(c) > COL_RX:
                self._qcounts[q0] += np.pad(c, (0, len(COLS) - len(c)))
                self._counts += np.pad(c, (0, len(COLS) - len(c)))
                return
            self._qcounts[q0, :COL_RX] += c
            self._counts[:COL_RX] += c
            return
        qc = self._qcounts
        flat = qc.reshape(-1)  # a view: (query, column) pairs counted with one bincount
        flat += np.bincount(q * qc.shape[1] + col, minlength=len(flat))
        self._counts += np.bincount(col, minlength=len(COLS))

    def _add(self, col: int, q: np.ndarray, weights: np.ndarray | None = None, one=None) -> None:
        """Add to column ``col`` one per entry of ``q`` (query ids) or ``weights``; ``one``: the
        query of every entry, when they share one."""
        if one is not None:
            v = len(q) if weights is None else int(weights.sum())
            self._qcounts[one, col] += v
            self._counts[col] += v
            return
        if not len(q):
            return
        c = np.bincount(q, weights, minlength=len(self._qcounts))
        self._qcounts[:, col] += c if weights is None else c.astype(np.int64)  # whole numbers: exact
        self._counts[col] += len(q) if weights is None else int(weights.sum())


def _batch(sender, kind, q, rtime, temp, border, fwd, dest, missing, hops, depth, origin=None, why=None,
           alive=None, epoch=None, width=0):
    """One batch of packets (see ``_S``); every argument but ``sender``, ``missing`` and ``alive``
    ((start, window)) may be a scalar, the same for every packet."""
    n = len(sender)
    ints = np.empty((_NINT, n), np.int64)
    ints[_S] = sender
    ints[_K] = kind
    ints[_Q] = q
    ints[_O] = sender if origin is None else origin
    ints[_B] = border
    ints[_F] = fwd
    ints[_D] = dest
    ints[_H] = hops
    ints[_DP] = depth
    ints[_W] = FLAGGED if why is None else why
    ints[_AE] = -1 if epoch is None else epoch
    if alive is None:
        ints[_LS] = 0
        window = np.zeros((n, width), bool)
    else:
        ints[_LS], window = alive
    floats = np.empty((2, n))
    floats[_RT] = rtime
    floats[_T] = temp
    return ints, floats, window, missing


def _rows(b: tuple, i: np.ndarray) -> tuple:
    """Packets ``i`` (int indices) of batch ``b``."""
    return b[0].take(i, 1), b[1].take(i, 1), b[2].take(i, 0), b[3].take(i)


def _size(b: tuple) -> int:
    return len(b[3])


def _concat(batches: list) -> tuple:
    ints, floats, windows, missing = zip(*batches)
    return (np.concatenate(ints, axis=1), np.concatenate(floats, axis=1), np.concatenate(windows),
            np.concatenate(missing))


def _count_columns(several_robots: bool, pickup: bool) -> np.ndarray:
    """(5, 4) int: the counts column (``network.messages.COLS``) of a transmission of each kind
    (QUERY .. BEACON) and why (FLAGGED .. FLAG_OFF)."""
    tab = np.empty((5, 4), dtype=np.int64)
    for kind in range(5):
        for why in range(4):
            c = 0 if kind == QUERY else (COL_DATA if kind == DATA else COL_FORWARD) + why
            if several_robots and kind == SHARE:
                c = COL_SHARED
            if pickup and kind == BEACON:
                c = COL_BEACON
            tab[kind, why] = c
    return tab
