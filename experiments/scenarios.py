"""Named set-ups beyond the paper's 100 m environments.

``real-robot-arena``: the paper's real-robot test (section 6.3, SPEC section 2), run twice.
2 m x 3 m arena, start (0, 0), goal (0, 3), a 1 m x 1 m danger square centred at (0.5, 1.5)
whose four corner motes report high temperature, 7 motes, a 25-node roadmap. First without the
network (no temperature information: the robot takes the shortest route, through the danger),
then with the global spatiotemporal query. As in the paper the robot has no on-board
temperature sensing here.

Scenario settings and why:
- motes sense 0.5 m around them (not the paper-arena 10 m, which would cover the whole room);
- the robot keeps 0.05 m of margin (not 0.2 m) so the 2 m wide room leaves a passage;
- neither the corner motes nor the robot are destroyed (in the paper the motes were only set to
  report high temperature; nothing burned);
- goal tolerance 0.1 m; the fire field is static, so the run starts at fire time 0;
- the speed cap is calibrated (one calibration run) so the straight route takes the paper's 39 s;
  the detour's time is then measured, not set.
"""
from __future__ import annotations

import math
from typing import Callable

from experiments.config import RunConfig

PAPER_TIMES_S = {"without network": 39.0, "with network": 52.0}
ARENA_SETTINGS = {
    "run": {"env": "real-robot-arena", "start_time": 0.0, "end_time": 400.0, "goal_tolerance": 0.1,
            "onboard_sensing": False, "stall_timeout": 60.0, "query_range": math.inf,
            "collision_margin": 0.05, "robot_limit_c": 1.0e6},
    "roadmap": {"n_nodes": 25},
    "planner": {"mote_radius": 0.5},
    "network": {"destroy_temperature": 1.0e6},  # the corner motes only report heat, they do not burn
}


def arena_config(strategy: str = "spatiotemporal", max_speed: float | None = None,
                 customize: Callable[[RunConfig], RunConfig] | None = None) -> RunConfig:
    """The scenario's config; ``customize`` (e.g. the command line's overrides) is applied last."""
    base = RunConfig.default()
    d = base.to_dict()
    for section, fields in ARENA_SETTINGS.items():
        d[section].update(fields)
    d["run"]["strategy"] = strategy
    if max_speed is not None:
        d["run"]["max_speed"] = max_speed
    cfg = RunConfig.from_dict(d)
    return customize(cfg) if customize is not None else cfg


def entered_square(env, trajectory, half_width: float = 0.19) -> bool:
    """Whether the robot's body (half width ``half_width`` m) overlapped the danger square."""
    sq = env.hot_zones[0]
    dx = abs(trajectory[:, 1] - sq.cx) - sq.sx / 2
    dy = abs(trajectory[:, 2] - sq.cy) - sq.sy / 2
    dist = ((dx.clip(0)) ** 2 + (dy.clip(0)) ** 2) ** 0.5
    return bool((dist < half_width).any())


def run_pair(customize: Callable[[RunConfig], RunConfig] | None = None, calibrate: bool = True) -> dict:
    """Both runs; returns {"without network": result, "with network": result, "speed_cap_m_s": v}."""
    from experiments.episode import run_episode

    cfg0 = arena_config("onboard", customize=customize)
    v = cfg0.run.max_speed
    keep: dict = {}
    res0 = run_episode(cfg0, keep=keep)
    target = PAPER_TIMES_S["without network"]
    for _ in range(4 if calibrate else 0):  # time scales ~1/v on the same route: a few corrections
        if not res0["reached"] or abs(res0["travel_time_s"] - target) < 0.01 * target:
            break
        v = v * res0["travel_time_s"] / target
        cfg0 = arena_config("onboard", v, customize)
        res0 = run_episode(cfg0, keep=keep)
    res0["entered_danger_square"] = entered_square(keep["episode"].env, keep["episode"].trajectory)
    cfg1 = arena_config("spatiotemporal", v, customize)
    res1 = run_episode(cfg1, keep=keep)
    res1["entered_danger_square"] = entered_square(keep["episode"].env, keep["episode"].trajectory)
    return {"without network": res0, "with network": res1, "speed_cap_m_s": v}
