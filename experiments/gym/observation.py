"""What an agent of ``FireNav-v0`` observes: a ``Dict`` space built from a running ``Episode``.

Keys (float32 unless said; units m, s, rad, degC; values clipped to the space):

=============== ======== ===========================================================================
``pose``        (3,)     x, y (m) and yaw (rad, 0 = +x, counter-clockwise) of the robot's base
``velocity``    (2,)     forward speed (m/s) and yaw rate (rad/s), in the robot's frame
``ring``        (16,)    the last reading of the ring sensors (degC), ring_00 straight ahead, then
                         every 22.5 deg counter-clockwise, 1 m out; read every ``run.onboard_period``
                         s; 0 before the first reading or with ``run.onboard_sensing`` off
``mote_temp``   (M,)     the robot's view of the mote grid: each mote's last delivered reading
                         (degC), 0 where never heard (M = the environment's motes, in its order)
``mote_age``    (M,)     s since that reading was taken; ``run.end_time`` where never heard
``mote_status`` (M,)     int64: 0 unknown (never heard), 1 known, 2 missing (planned as dangerous),
                         as ``network.robot_view`` decides; all 0 with on-board sensing only
``goal``        (2,)     the goal's x, y (m)
``time``        (1,)     fire time (s)
=============== ======== ===========================================================================
"""
from __future__ import annotations

import math

import numpy as np
from gymnasium import spaces

from simulation.world import N_RING

#: Upper bound of any temperature in the observation (degC; the fire field stores up to 4095 K of excess).
TEMP_HIGH_C = 5000.0
#: Bounds of the base's measured forward speed (m/s) and yaw rate (rad/s); a collision can exceed
#: the commanded ones, never these.
SPEED_HIGH = 2.0
YAW_RATE_HIGH = 10.0
#: Margin (m) around the arena in the pose and goal bounds.
ARENA_MARGIN_M = 1.0


def observation_space(bounds, n_motes: int, end_time: float) -> spaces.Dict:
    """The space for an arena of ``bounds`` (xmin, ymin, xmax, ymax) m with ``n_motes`` motes and
    runs ending at fire time ``end_time`` s."""
    x0, y0, x1, y1 = (float(b) for b in bounds)
    m = ARENA_MARGIN_M
    f32 = np.float32

    def box(low, high):
        return spaces.Box(np.asarray(low, f32), np.asarray(high, f32), dtype=f32)

    return spaces.Dict({
        "pose": box([x0 - m, y0 - m, -math.pi], [x1 + m, y1 + m, math.pi]),
        "velocity": box([-SPEED_HIGH, -YAW_RATE_HIGH], [SPEED_HIGH, YAW_RATE_HIGH]),
        "ring": box(np.zeros(N_RING), np.full(N_RING, TEMP_HIGH_C)),
        "mote_temp": box(np.zeros(n_motes), np.full(n_motes, TEMP_HIGH_C)),
        "mote_age": box(np.zeros(n_motes), np.full(n_motes, end_time)),
        "mote_status": spaces.MultiDiscrete(np.full(n_motes, 3, dtype=np.int64)),
        "goal": box([x0 - m, y0 - m], [x1 + m, y1 + m]),
        "time": box([0.0], [end_time]),
    })


def observe(ep, ring_temps: np.ndarray, space: spaces.Dict) -> dict:
    """The observation of episode ``ep`` now; ``ring_temps``: the last ring reading (degC)."""
    t = ep.t
    end = float(space["time"].high[0])
    n = len(ep.motes)
    if ep.view is not None:
        temps, status = ep.view.arrays(t)
        heard = np.isfinite(temps)
        temp = np.where(heard, temps, 0.0)
        age = np.where(heard, t - ep.view.reading_time, end)
    else:
        temp, age, status = np.zeros(n), np.full(n, end), np.zeros(n)
    x, y, yaw = ep.world.pose()
    obs = {
        "pose": [x, y, yaw],
        "velocity": ep.world.velocity(),
        "ring": ring_temps,
        "mote_temp": temp,
        "mote_age": age,
        "goal": ep.goal,
        "time": [t],
    }
    out = {k: np.clip(np.asarray(v, np.float32), space[k].low, space[k].high) for k, v in obs.items()}
    out["mote_status"] = np.asarray(status, np.int64)
    return out
