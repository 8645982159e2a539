"""The robot controller's message queue: each delivered reading costs processing time first.

SPEC section 4 ("controller load"): every data message the robot's mote hands to the controller
waits in a first-in first-out queue and takes ``processing_time`` s of controller time before its
reading can be used; the controller works on one message at a time. A burst of messages is
therefore usable only gradually, which is the paper's explanation for success falling at large
query ranges.
"""
from __future__ import annotations

from collections import deque


class MessageInbox:
    """FIFO of deliveries with a single-server processing time (s per message)."""

    def __init__(self, processing_time: float, t0: float):
        self.processing_time = float(processing_time)
        self.busy_until = float(t0)  # fire time (s) at which the controller is free again
        self.received = 0  # messages taken in so far
        self._queue: deque = deque()  # (usable_at, delivery), in arrival order

    def put(self, deliveries) -> None:
        """Queue deliveries (each with ``arrival_time``, s) in the order they arrived."""
        for d in deliveries:
            start = max(d.arrival_time, self.busy_until)
            self.busy_until = start + self.processing_time
            self._queue.append((self.busy_until, d))
            self.received += 1

    def ready(self, t: float) -> list:
        """The deliveries whose processing has finished by fire time ``t`` (s), oldest first."""
        q = self._queue
        out = []
        while q and q[0][0] <= t:
            out.append(q.popleft()[1])
        return out

    @property
    def busy_s(self) -> float:
        """Controller seconds spent on messages so far (received x processing time)."""
        return self.received * self.processing_time

    def __len__(self) -> int:
        return len(self._queue)
