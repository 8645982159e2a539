"""Where a robot following a timed plan is, and when: at top speed, holding at the plan's waits."""
from __future__ import annotations

import numpy as np


def robot_schedule(path, depart, t0: float, speed: float, spacing: float = 0.5,
                   end: float = np.inf) -> tuple[np.ndarray, np.ndarray]:
    """Points (N, 2) m and fire times (N,) s of a robot on ``path`` ((K, 2) m) from fire time t0
    at ``speed`` (m/s), every ``spacing`` m while it drives and every spacing / speed s while it
    holds: at path[0] until depart[0], and on each zero-length step i -> i + 1 until
    depart[i + 1] (a timed plan's wait). ``depart`` None: no holds (an untimed plan). A hold
    that lasts to ``end`` (fire time, s; a depart may be inf: wait for good) ends the schedule
    there, with the robot still holding."""
    path = np.asarray(path, float).reshape(-1, 2)
    pts, times = [path[:1]], [np.array([float(t0)])]
    t = float(t0)
    hold_dt = spacing / speed

    def hold(p, until) -> bool:
        """Hold at p until ``until``; False when the hold reaches ``end``."""
        nonlocal t
        stop = until >= end
        until = min(until, end)
        if until > t:
            ts = np.append(np.arange(t + hold_dt, until, hold_dt), until)
            pts.append(np.repeat(p[None], len(ts), axis=0))
            times.append(ts)
            t = until
        return not stop

    if depart is not None:
        depart = np.asarray(depart, float).reshape(-1)
        if not hold(path[0], depart[0]):
            return np.vstack(pts), np.concatenate(times)
    for i in range(len(path) - 1):
        a, b = path[i], path[i + 1]
        length = float(np.hypot(*(b - a)))
        if length < 1e-9:
            if depart is not None and not hold(a, depart[i + 1]):
                break
            continue
        along = np.append(np.arange(spacing, length, spacing), length)
        pts.append(a + (along / length)[:, None] * (b - a))
        times.append(t + along / speed)
        t += length / speed
    return np.vstack(pts), np.concatenate(times)
