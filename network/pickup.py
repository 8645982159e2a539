"""Pick-up points (MobiQuery's idea): answers wait for the robot on its way.

With ``network.pickup`` on, a query names a pick-up point: where the robot, driving the route it
gave the network (``SensorNetwork.set_route``) at its planned speed from where it is at the
query's issue, expects to be ``pickup_lead`` s later (the route's end when shorter), and that
time. The mote nearest the point is the query's *pick-up mote*. The robot's mote sends the query
there first: every mote that hears it and lies nearer the point than its sender rebroadcasts it
once (a directed flood, counted as query transmissions); the pick-up mote then floods the query
and is the root of its tree, so answers climb toward it. The robot's mote beacons every
``beacon_period`` s; a mote that heard a beacon within the last beacon period sends an answer it
originates or would forward straight to the robot's mote (one hop, as the robot's neighbours do
without pick-up points); the others pass it up the tree. The pick-up mote holds what reaches it
(its own answers too) and hands each held answer once to the robot's mote when it hears the
robot's beacon. A held answer not handed on by the query's pick-up time plus ``pickup_hold`` s
is dropped (counted as expired). Like every other packet, the hand-on is not retransmitted.
"""
from __future__ import annotations

import math

import numpy as np


def pickup_point(route, robot_xy, speed: float, lead: float) -> tuple[np.ndarray, float]:
    """The point ``speed * lead`` m along ``route`` (K, 2) m from its point nearest ``robot_xy``
    ((2,) m) and the seconds the robot takes to get there at ``speed`` m/s: the robot's position
    and 0 s when there is no route, the route's end when the route is shorter."""
    xy = np.asarray(robot_xy, dtype=float)
    r = np.asarray(route, dtype=float).reshape(-1, 2) if route is not None else np.zeros((0, 2))
    if len(r) == 0 or speed <= 0:
        return xy.copy(), 0.0
    if len(r) == 1:
        return r[0].copy(), min(lead, float(np.hypot(*(r[0] - xy))) / speed)
    a, b = r[:-1], r[1:]
    ab = b - a
    ll = np.einsum("ij,ij->i", ab, ab)
    u = np.clip(np.einsum("ij,ij->i", xy - a, ab) / np.where(ll > 0, ll, 1.0), 0.0, 1.0)
    proj = a + u[:, None] * ab
    i = int(np.argmin(np.hypot(*(proj - xy).T)))
    seg = np.sqrt(ll)
    want = left = speed * lead
    here, rest = proj[i], (1.0 - u[i]) * seg[i]
    j = i
    while True:
        if left <= rest or j == len(seg) - 1:
            go = min(left, rest)
            point = b[j].copy() if rest <= 0 else here + (go / rest) * (b[j] - here)
            return point, (want - left + go) / speed
        left -= rest
        j += 1
        here, rest = a[j], seg[j]


def nearest_mote(positions: np.ndarray, xy) -> int:
    """Index of the mote nearest ``xy`` (m); ties to the lowest index."""
    p = np.asarray(positions, dtype=float)
    return int(np.argmin(np.hypot(p[:, 0] - xy[0], p[:, 1] - xy[1])))


class HoldStore:
    """Answers held by pick-up motes: per mote a list of (expiry s, packet batch of n rows); a
    batch is a tuple of arrays whose last has one entry per packet (``network.simulator._batch``)."""

    def __init__(self):
        self.held: dict[int, list] = {}
        self.expired = 0  # answers dropped unhanded
        self.stored = 0  # answers ever held

    def put(self, mote: int, expiry: float, rows: tuple) -> None:
        self.held.setdefault(int(mote), []).append((float(expiry), rows))
        self.stored += len(rows[-1])

    def take(self, mote: int, t: float) -> list:
        """The batches mote ``mote`` still holds at ``t`` s (removed); expired ones are dropped."""
        items = self.held.pop(int(mote), [])
        live = [rows for e, rows in items if e >= t]
        self.expired += sum(len(rows[-1]) for e, rows in items if e < t)
        return live

    def holding(self, mote: int) -> bool:
        return bool(self.held.get(int(mote)))

    def left(self, t: float = -math.inf) -> int:
        """Answers still held and not expired by ``t`` s."""
        return sum(len(rows[-1]) for items in self.held.values() for e, rows in items if e >= t)
