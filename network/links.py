"""Who hears whom: the radio links of M motes and R robots' motes, stored per neighbour.

The motes' links are fixed at deployment and kept as sorted neighbour lists (CSR: the
receivers of mote s are ``indices[indptr[s]:indptr[s + 1]]``, ascending), so memory grows
with M x neighbours rather than M x M; the robots' motes move, so their links are dense rows
((R, M) to the motes, (R, R) between them). Node ids: motes 0..M-1, robot r's mote M + r.
Links need not be symmetric: ``i -> j`` means j hears i.
"""
from __future__ import annotations

import numpy as np
from network.small import every as _every
from network.small import nz as _nz

#: Up to this many nodes (M + R) a dense (N, N) copy is kept as well: cheaper per batch.
DENSE_MAX = 2048


class Links:
    """Links of ``n_motes`` motes given as CSR out-lists (``indptr`` (M + 1,), ``indices``,
    each row ascending) and of ``n_robots`` robots' motes (none until set)."""

    def __init__(self, n_motes: int, n_robots: int, indptr: np.ndarray, indices: np.ndarray):
        m = self.m = int(n_motes)
        self.nr = int(n_robots)
        self.indptr = np.asarray(indptr, dtype=np.int64)
        self.indices = np.asarray(indices, dtype=np.int64)
        if self.indptr.shape != (m + 1,) or self.indptr[-1] != len(self.indices):
            raise ValueError(f"links: indptr must have {m + 1} entries ending at {len(self.indices)}")
        self.degree = np.diff(self.indptr)
        self._src = np.repeat(np.arange(m, dtype=np.int64), self.degree)
        self._key = self._src * m + self.indices  # sorted: the lookup of a pair
        self.robot_out = np.zeros((self.nr, m), dtype=bool)  # robot r -> mote i (and i -> r)
        self.robot_in = np.zeros((self.nr, m), dtype=bool)  # mote i -> robot r
        self.robots = np.zeros((self.nr, self.nr), dtype=bool)  # robot a -> robot b
        self._keep = m + self.nr <= DENSE_MAX
        self._dense = None
        self._rows = None  # small networks: each node's receivers (motes, then robots' motes), an array each
        if self._keep:
            self.dense()
            self._mote_rows = [self.indices[a:b] for a, b in zip(self.indptr[:-1].tolist(), self.indptr[1:].tolist())]
            self._rows = self._mote_rows + [self._robot_row(a) for a in range(self.nr)]
            self._cnt = np.fromiter(map(len, self._rows), np.int64, len(self._rows))  # the length of each
            self._flat = None  # the rows end to end (built on demand, again when a row changes) and
            self._start = None  # where each starts there
            self._ar = np.arange(len(self.indices) + 64, dtype=np.int64)  # 0, 1, ... (grown on demand)

    @classmethod
    def from_dense(cls, links: np.ndarray, n_robots: int) -> "Links":
        """From an (M, M) bool matrix (``links[i, j]``: j hears i; kept as it is, diagonal too)."""
        a = np.asarray(links, dtype=bool)
        s, r = np.nonzero(a)
        return cls(len(a), n_robots, np.r_[0, np.cumsum(np.bincount(s, minlength=len(a)))], r)

    def set_robot(self, robot: int, hears: np.ndarray, heard_by: np.ndarray | None = None) -> None:
        """Robot ``robot``'s mote links to the motes: ``hears`` (M,) bool the motes it hears,
        ``heard_by`` those that hear it (default the same)."""
        changed = np.flatnonzero(self.robot_in[robot] != hears) if self._rows is not None else ()
        self.robot_in[robot] = hears
        self.robot_out[robot] = hears if heard_by is None else heard_by
        for i in changed.tolist() if len(changed) else ():
            extra = self.m + np.flatnonzero(self.robot_in[:, i])
            self._rows[i] = np.r_[self._mote_rows[i], extra] if len(extra) else self._mote_rows[i]
            self._cnt[i] = len(self._rows[i])
            self._flat = None
        if self._rows is not None:
            self._set_robot_rows([robot])
        if self._keep:
            i = self.m + robot
            self._dense[i, :self.m] = self.robot_out[robot]
            self._dense[:self.m, i] = self.robot_in[robot]
        else:
            self._dense = None

    def set_robot_pair(self, a: int, others, near: np.ndarray) -> None:
        """Symmetric links between robot ``a``'s mote and robots ``others``' (``near`` bool each)."""
        others = np.asarray(others, dtype=np.int64)
        self.robots[a, others] = near
        self.robots[others, a] = near
        if self._rows is not None:
            self._set_robot_rows([a] + others.tolist())
        if self._keep:
            self._dense[self.m:, self.m:] = self.robots
        else:
            self._dense = None

    def _set_robot_rows(self, robots) -> None:
        for a in robots:
            row = self._robot_row(a)
            if not np.array_equal(row, self._rows[self.m + a]):
                self._rows[self.m + a] = row
                self._cnt[self.m + a] = len(row)
                self._flat = None

    def dense(self) -> np.ndarray:
        """(M + R, M + R) bool: ``[i, j]`` when j hears i (built on demand, kept until a robot moves)."""
        if self._dense is None:
            m, n = self.m, self.m + self.nr
            d = np.zeros((n, n), dtype=bool)
            d[self._src, self.indices] = True
            d[m:, :m] = self.robot_out
            d[:m, m:] = self.robot_in.T
            d[m:, m:] = self.robots
            self._dense = d
        return self._dense

    def __getitem__(self, index):
        return self.dense()[index]

    def has(self, senders: np.ndarray, receivers: np.ndarray) -> np.ndarray:
        """(n,) bool: whether each ``receivers[i]`` hears ``senders[i]``."""
        s = np.asarray(senders, dtype=np.int64)
        r = np.asarray(receivers, dtype=np.int64)
        if self._keep:
            return self._dense[s, r]
        m = self.m
        out = np.zeros(len(s), dtype=bool)
        mm = (s < m) & (r < m)
        if _nz(mm):
            k = s[mm] * m + r[mm]
            pos = np.minimum(np.searchsorted(self._key, k), max(len(self._key) - 1, 0))
            out[mm] = self._key[pos] == k if len(self._key) else False
        sr = (s >= m) & (r < m)
        out[sr] = self.robot_out[s[sr] - m, r[sr]]
        rs = (s < m) & (r >= m)
        out[rs] = self.robot_in[r[rs] - m, s[rs]]
        rr = (s >= m) & (r >= m)
        out[rr] = self.robots[s[rr] - m, r[rr] - m]
        return out

    def receivers(self, senders: np.ndarray, can_hear: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Every link from ``senders`` (n,) to a node with ``can_hear`` (M + R,; None: every node): (index into
        ``senders``, receiver id) in row-major order (sender by sender, receivers ascending), as
        ``np.nonzero(dense[senders] & can_hear)`` gives them, and the links per sender."""
        s = np.asarray(senders, dtype=np.int64)
        if self._rows is not None:  # the senders' rows joined: what the dense matrix's nonzero gives
            n = len(s)
            if not n:
                return np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0, np.int64)
            if self._flat is None:
                self._flat = np.concatenate(self._rows)
                self._start = np.r_[0, np.cumsum(self._cnt)[:-1]].astype(np.int64)
            cnt = self._cnt.take(s)
            ends = cnt.cumsum()
            total = int(ends[-1])
            if max(total, n) > len(self._ar):
                self._ar = np.arange(2 * max(total, n), dtype=np.int64)
            at = (self._start.take(s) - (ends - cnt)).repeat(cnt)  # each receiver's place in the flat rows
            at += self._ar[:total]
            rj = self._flat.take(at)
            ti = self._ar[:n].repeat(cnt)
            if can_hear is None:
                return ti, rj, cnt
            keep = can_hear[rj]
            if not _every(keep):
                ti, rj = ti[keep], rj[keep]
                cnt = np.bincount(ti, minlength=n)
            return ti, rj, cnt
        n, m = len(s), self.m
        mote = s < m
        sm = np.where(mote, s, 0)
        cnt = np.where(mote, self.degree[sm], 0)
        ends = np.cumsum(cnt)
        total = int(ends[-1]) if n else 0
        ti = np.repeat(np.arange(n, dtype=np.int64), cnt)
        first = np.repeat(self.indptr[sm] - (ends - cnt), cnt)
        rj = self.indices[first + np.arange(total, dtype=np.int64)]
        extra = self._robot_receivers(s, mote) if self.nr else None
        if extra is not None:  # the robots' links: after each row's motes (robot ids exceed mote ids)
            et, er = extra
            at = ends[et] if len(et) else et
            ti = np.insert(ti, at, et)
            rj = np.insert(rj, at, er)
        keep = can_hear[rj] if can_hear is not None else None
        if keep is not None and not _every(keep):
            ti, rj = ti[keep], rj[keep]
        return ti, rj, np.bincount(ti, minlength=n)

    def _robot_row(self, a: int) -> np.ndarray:
        """The receivers of robot ``a``'s mote: motes, then robots' motes, ascending."""
        return np.r_[np.flatnonzero(self.robot_out[a]), self.m + np.flatnonzero(self.robots[a])].astype(np.int64)

    def _robot_receivers(self, s: np.ndarray, mote: np.ndarray):
        """Links of ``s`` that involve a robot's mote, (row, receiver) sorted by row then receiver."""
        m = self.m
        rows, recv = [], []
        sm = np.flatnonzero(mote)
        if len(sm):
            hit = self.robot_in[:, s[sm]]  # (R, n_mote_senders)
            if _nz(hit):
                r, c = np.nonzero(hit.T)  # sender by sender, robots ascending
                rows.append(sm[r])
                recv.append(m + c)
        for i in np.flatnonzero(~mote).tolist():
            a = int(s[i]) - m
            ids = np.r_[np.flatnonzero(self.robot_out[a]), m + np.flatnonzero(self.robots[a])]
            rows.append(np.full(len(ids), i, dtype=np.int64))
            recv.append(ids.astype(np.int64))
        if not rows:
            return None
        rows, recv = np.concatenate(rows), np.concatenate(recv)
        if not len(rows):
            return None
        order = np.lexsort((recv, rows))
        return rows[order], recv[order]

    def in_neighbours(self) -> tuple[np.ndarray, np.ndarray]:
        """Each mote's motes it hears, ascending: (M, K) ids (padding 0) and (M, K) bool valid."""
        m = self.m
        order = np.lexsort((self._src, self.indices))
        r, s = self.indices[order], self._src[order]
        deg = np.bincount(r, minlength=m)
        k = int(deg.max()) if m else 0
        start = np.r_[0, np.cumsum(deg)[:-1]]
        col = np.arange(len(r)) - start[r]
        nbr = np.zeros((m, k), dtype=np.int64)
        valid = np.zeros((m, k), dtype=bool)
        nbr[r, col] = s
        valid[r, col] = True
        return nbr, valid
