"""What travels on the radio and what is counted: message kinds, deliveries, queries, counters."""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np

QUERY, DATA, FORWARD, SHARE = 0, 1, 2, 3  # transmission kinds: query (re)broadcast, data origination, forward,
# a robot's mote passing readings it heard to another robot (each hop)
BEACON = 4  # the robot's mote's presence beacon (pick-up points only, network.pickup)
KIND_NAMES = ("query", "data", "forward", "share", "beacon")
# why a data message travels (kept by its forwards): flag on (every spatiotemporal message), a
# quiet mote's heartbeat, a flag-change notice after the flag turned off, or flag off and only
# overheard (never forwarded)
FLAGGED, HEARTBEAT, FLAG_CHANGE, FLAG_OFF = 0, 1, 2, 3
REASON_NAMES = ("flagged", "heartbeat", "flag_change", "flag_off")


@dataclass(frozen=True)
class Delivery:
    """A data message handed by the robot's mote to its controller.

    ``position`` in m, ``temperature`` in degC (as the mote reported it, so a lying mote lies),
    ``reading_time`` and ``arrival_time`` in s. ``border`` is the message's border flag (always
    True under the spatiotemporal strategy, where every message is forwarded). ``missing``: ids the
    originating mote, as a parent, reports it stopped hearing. ``hops``: transmissions it took.
    ``query``, ``query_center`` (m), ``query_radius`` (m): the query it answers, as the robot's
    mote (which issued it) knows it. ``alive``: ids the originating mote vouches were alive and
    quiet below the threshold at some time since ``alive_since`` s (its liveness bitmap and the
    start of its epoch, ``network.mote``). A reading another robot's mote passed on
    (``SensorNetwork.share``) has ``shared_by`` >= 0, ``query`` -1 and its original
    ``reading_time``; ``hops`` are then those of the share packet.
    """

    mote_id: int
    position: tuple[float, float]
    temperature: float
    reading_time: float
    arrival_time: float
    border: bool
    missing: tuple[int, ...] = ()
    hops: int = 0
    query: int = -1
    query_center: tuple[float, float] = (math.nan, math.nan)
    query_radius: float = math.inf
    alive: tuple[int, ...] = ()
    alive_since: float = -math.inf
    shared_by: int = -1  # the robot whose mote passed this reading on (-1: heard first-hand)
    via: int = -1  # a shared reading: the query whose tree carried it to this robot


# A data message's payload (bytes): the TinyOS 1.x MICA2 packet carries TOSH_DATA_LENGTH = 29
# payload bytes (36 on air with the 5-byte header and 2-byte CRC). Header: origin id 2, reading 2
# (0.1 degC), reading time 2 (0.01 s after the query's issue), query id 2, flags 1 (border flag,
# kind), hop count 1. Then the missing ids (1 count byte, 2 bytes each) and the liveness bitmap
# (2 bytes: its first id; then 1 bit per id). The bitmap's epoch is that of the reading time.
DATA_HEADER_BYTES = 10
MISSING_COUNT_BYTES, ID_BYTES = 1, 2
BITMAP_START_BYTES = 2


def data_layout(payload_bytes: int, n_missing: int) -> dict:
    """Bytes of each part of a data message with ``n_missing`` ids, and the bitmap's ids."""
    used = DATA_HEADER_BYTES + MISSING_COUNT_BYTES + ID_BYTES * n_missing + BITMAP_START_BYTES
    return {"header": DATA_HEADER_BYTES, "missing": MISSING_COUNT_BYTES + ID_BYTES * n_missing,
            "bitmap_start": BITMAP_START_BYTES, "bitmap_ids": max(0, 8 * (payload_bytes - used))}


def liveness_bits(payload_bytes: int, n_missing) -> np.ndarray:
    """Ids a liveness bitmap covers (int array per message) next to ``n_missing`` missing ids:
    ``8 * (payload - 10 - 1 - 2 n - 2)``; 128, 112, 96 for 0, 1, 2 ids at 29 bytes."""
    n = np.asarray(n_missing, dtype=np.int64)
    used = DATA_HEADER_BYTES + MISSING_COUNT_BYTES + ID_BYTES * n + BITMAP_START_BYTES
    return np.maximum(0, 8 * (payload_bytes - used))


# A share packet (one robot's mote to another's, forwarded along the receiver's query tree):
# header kind/flags 1, sender robot 1, hop count 1, reading count 1; per reading: mote id 2,
# reading 2 (0.1 degC), its measurement time 2 (0.1 s before the send), border flag in the id's top bit.
SHARE_HEADER_BYTES, SHARE_READING_BYTES = 4, 6


def share_capacity(payload_bytes: int) -> int:
    """Readings one share packet carries: ``(payload - 4) // 6`` (4 at 29 bytes)."""
    return max(1, (payload_bytes - SHARE_HEADER_BYTES) // SHARE_READING_BYTES)


def max_missing(payload_bytes: int) -> int:
    """Missing ids one data message can list: ``(payload - 10 - 1) // 2`` (9 at 29 bytes)."""
    return (payload_bytes - DATA_HEADER_BYTES - MISSING_COUNT_BYTES) // ID_BYTES


@dataclass(frozen=True)
class Query:
    """Q(qc, r, t_r, dt, t_p): centre (m), radius (m, inf = global), issue time and end (s);
    ``robot``: the robot whose mote issued it (the root of its tree); with pick-up points
    (``network.pickup``) also the pick-up point (m), the time the robot expects to be there (s)
    and the mote nearest it (-1: none)."""

    id: int
    t_r: float
    center: tuple[float, float]
    radius: float
    t_end: float
    t_p: float
    robot: int = 0
    pickup: tuple[float, float] = (math.nan, math.nan)
    pickup_time: float = math.nan
    pickup_mote: int = -1

    def contains(self, positions: np.ndarray) -> np.ndarray:
        """Which ``(M, 2)`` positions lie inside the disc (all, for a global query)."""
        positions = np.asarray(positions, dtype=float).reshape(-1, 2)
        if math.isinf(self.radius):
            return np.ones(len(positions), dtype=bool)
        d = np.hypot(positions[:, 0] - self.center[0], positions[:, 1] - self.center[1])
        return d <= self.radius


@dataclass
class MessageCounts:
    """Radio transmissions counted by kind, receptions, and the two cost metrics (SPEC section 3).

    Stored counts (``to_dict`` keys):

    - ``query``: query broadcasts by the robot's mote and rebroadcasts by motes.
    - ``data_flagged``: data originations with the border flag on (every spatiotemporal one).
    - ``data_heartbeat``, ``data_flag_change``: flag-off originations sent to be forwarded, as a
      quiet mote's heartbeat or as the notice that its flag turned off (``network.mote``).
    - ``data_flag_off``: flag-off originations that are only broadcast: neighbours and the
      parent overhear them, nobody forwards them.
    - ``forward_flagged``, ``forward_heartbeat``, ``forward_flag_change``: forwards (one per hop
      after the first) of flagged, heartbeat and flag-change data.
    - ``shared``: share packets (a robot's mote passing readings to another robot), each hop.
    - ``receptions``: every successful reception by a mote or the robot's mote (heard,
      overheard or addressed); ``robot_receptions`` those by the robot's mote; ``lost`` the
      receptions the channel dropped; ``delivered`` data messages handed to the robot's controller.
    - ``beacon``: the robot's mote's beacons (``network.pickup``); ``wake_resends``: packets sent
      again for neighbours that were asleep at the first transmission (``network.duty``). Both
      0 unless those features are on; both count in ``transmissions`` (and energy), not in
      ``passed``.
    - ``energy_mj`` (float) = transmissions * tx + receptions * rx, with the config's per-packet
      figures (mJ), the robot's mote included.

    Derived (also in ``to_dict``): ``data`` = all originations, ``forward`` = all forwards;
    ``passed`` = messages passed toward the robot, the paper's Figure 5c metric = query +
    every origination meant to be forwarded (flagged, heartbeat, flag change) + every forward
    (+ shared);
    ``transmissions`` = every radio transmission (energy) = ``passed + data_flag_off`` (+ beacons
    and wake resends) = query + data + forward + shared (+ beacon + wake_resends); ``sent`` =
    ``transmissions`` (the name earlier results used for it).
    A heartbeat or flag-change origination counts as passed although its flag is off: it is
    addressed to a parent that forwards it (from depth 1 it reaches the robot with no forward).
    """

    query: int = 0
    data_flagged: int = 0
    data_heartbeat: int = 0
    data_flag_change: int = 0
    data_flag_off: int = 0
    forward_flagged: int = 0
    forward_heartbeat: int = 0
    forward_flag_change: int = 0
    receptions: int = 0
    robot_receptions: int = 0
    lost: int = 0
    delivered: int = 0
    shared: int = 0
    beacon: int = 0
    wake_resends: int = 0
    energy_mj: float = field(default=0.0)

    @property
    def data(self) -> int:
        return self.data_flagged + self.data_heartbeat + self.data_flag_change + self.data_flag_off

    @property
    def forward(self) -> int:
        return self.forward_flagged + self.forward_heartbeat + self.forward_flag_change

    @property
    def passed(self) -> int:
        return (self.query + self.data_flagged + self.data_heartbeat + self.data_flag_change + self.forward
                + self.shared)

    @property
    def transmissions(self) -> int:
        return self.query + self.data + self.forward + self.shared + self.beacon + self.wake_resends

    @property
    def sent(self) -> int:
        return self.transmissions

    def to_dict(self) -> dict:
        d = asdict(self)
        for k in ("data", "forward", "passed", "transmissions", "sent"):
            d[k] = getattr(self, k)
        return d

    @classmethod
    def from_row(cls, row: np.ndarray, tx_mj: float, rx_mj: float) -> "MessageCounts":
        v = [int(x) for x in row]
        c = cls(*v)
        c.energy_mj = c.transmissions * tx_mj + c.receptions * rx_mj
        return c


# column order of the counting arrays in the simulator (MessageCounts' stored integer fields)
COLS = ("query", "data_flagged", "data_heartbeat", "data_flag_change", "data_flag_off", "forward_flagged",
        "forward_heartbeat", "forward_flag_change", "receptions", "robot_receptions", "lost", "delivered",
        "shared", "beacon", "wake_resends")
COL_DATA, COL_FORWARD = 1, 5  # first data / forward column; + FLAGGED, HEARTBEAT, FLAG_CHANGE(, FLAG_OFF)
COL_RX, COL_ROBOT_RX, COL_LOST, COL_DELIVERED, COL_SHARED = 8, 9, 10, 11, 12
COL_BEACON, COL_WAKE = 13, 14


_EMPTY = [np.empty(0, dtype=object)]


def empty_tuples(n: int) -> np.ndarray:
    """(n,) object array of empty tuples (the ``missing`` column of packets with nothing to report)."""
    if n > len(_EMPTY[0]):
        a = np.empty(2 * n, dtype=object)
        a[:] = [()] * (2 * n)
        _EMPTY[0] = a
    return _EMPTY[0][:n].copy()
