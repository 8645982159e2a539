"""The radio channel, kept apart from the mote logic (as TOSSIM and ns-3 separate them).

A channel decides who hears a broadcast. The simulator asks it for the links once per
deployment (and for the robot's mote whenever the robot moves) and for the receivers of a batch
of simultaneous broadcasts. Swap it by passing another object with the same three methods
(``links``, ``links_from``, ``receive``: it then gets the links as an (N, N) bool matrix); a
channel that also has ``neighbours`` (as this one) gets them as ``network.links.Links``, per
neighbour, which is what lets 10,000 motes fit in memory.
"""
from __future__ import annotations

import numpy as np


class DiskChannel:
    """Unit-disc, symmetric links of ``radio_range`` m; every receiver independently loses each
    packet with probability ``loss`` (no retransmission). Delays are per hop, in s."""

    def __init__(self, radio_range: float, loss: float, radio_delay: float):
        self.radio_range = float(radio_range)
        self.loss = float(loss)
        self.radio_delay = float(radio_delay)

    def links(self, positions: np.ndarray) -> np.ndarray:
        """``(N, N)`` bool: i hears j (symmetric, no self links), positions ``(N, 2)`` m."""
        p = np.asarray(positions, dtype=float)
        d = np.hypot(p[:, None, 0] - p[None, :, 0], p[:, None, 1] - p[None, :, 1])
        a = d <= self.radio_range
        np.fill_diagonal(a, False)
        return a

    def neighbours(self, positions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The links of :meth:`links` as CSR (indptr (N + 1,), indices: each node's neighbours,
        ascending), found with a k-d tree; each candidate pair's distance is then computed as
        :meth:`links` computes it, so the two agree to the last bit at the range's edge."""
        from scipy.spatial import cKDTree

        p = np.asarray(positions, dtype=float).reshape(-1, 2)
        n = len(p)
        pairs = cKDTree(p).query_pairs(self.radio_range * (1.0 + 1e-9) + 1e-12, output_type="ndarray")
        i, j = pairs[:, 0].astype(np.int64), pairs[:, 1].astype(np.int64)
        ok = np.hypot(p[i, 0] - p[j, 0], p[i, 1] - p[j, 1]) <= self.radio_range
        i, j = i[ok], j[ok]
        s, r = np.r_[i, j], np.r_[j, i]
        order = np.lexsort((r, s))
        return np.r_[0, np.cumsum(np.bincount(s, minlength=n))].astype(np.int64), r[order]

    def links_from(self, xy: np.ndarray, positions: np.ndarray) -> np.ndarray:
        """``(N,)`` bool: which of ``positions`` share a link with a node at ``xy``."""
        p = np.asarray(positions, dtype=float)
        return np.hypot(p[:, 0] - xy[0], p[:, 1] - xy[1]) <= self.radio_range

    def receive(self, links: np.ndarray, senders: np.ndarray, can_hear: np.ndarray,
                rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Receptions of one batch of simultaneous broadcasts.

        ``links`` (N, N) bool or ``network.links.Links``, ``senders`` (n,) node ids, ``can_hear``
        (N,) bool (alive radios; None: all). Returns (tx index into ``senders``, receiver id, links tried
        per sender); one uniform draw per link tried, in row-major order, so results depend only
        on the rng state.
        """
        if isinstance(links, np.ndarray):
            tried = links[senders] if can_hear is None else links[senders] & can_hear[None, :]
            ti, rj = np.nonzero(tried)
            per_tx = tried.sum(axis=1)
        else:
            ti, rj, per_tx = links.receivers(senders, can_hear)
        if self.loss > 0.0 and len(ti):
            keep = (rng.random(len(ti)) >= self.loss).nonzero()[0]
            return ti.take(keep), rj.take(keep), per_tx
        return ti, rj, per_tx
