"""Whether any safe route existed: the oracle's earliest arrival, once per set-up, cached.

A run that failed where the oracle (``planning.oracle``, searched without its robustness margins:
the most permissive search, at the safety threshold and the robot's full speed) finds no safe
timed route from the start at the start time failed for a reason no strategy could have avoided:
``no_safe_route``. That answer depends on the fire, the environment, the start, goal and start
time, the speed, threshold, footprint and margin, not on the strategy or the roadmap, so it is
computed once per set-up and kept: in this process, and on disk beside the fire cache as a small
JSON file when the fire has a cache key (fires computed by ``fire_for``), pruned like the fires
(the ``BOUNDS_PER_FIRE`` times ``simulation.cache.keep_count()`` most recently used are kept).
"""
from __future__ import annotations

import dataclasses
import hashlib
import math

from experiments.jsonio import dumps, loads
from simulation.files import write_atomic

_MEMO: dict[str, float] = {}
#: Bound files kept per fire field kept (set-ups differing in start time, margin, ... share a fire).
BOUNDS_PER_FIRE = 10


def _key(cfg, fire, collision) -> str | None:
    fire_key = fire.meta.get("key")
    if not fire_key:
        return None
    oracle = dataclasses.asdict(cfg.oracle.without_margins())
    blob = dumps({"fire": fire_key, "env": cfg.run.environment().to_dict(), "start_time": cfg.run.start_time,
                  "oracle": oracle, "radius": collision.robot_radius, "margin": collision.margin})
    return hashlib.sha256(blob.encode()).hexdigest()[:24]


def oracle_arrival(cfg, fire) -> float:
    """Earliest fire time (s) at which the no-margin oracle reaches the goal from the start of
    ``cfg``'s environment at ``run.start_time`` on ``fire``, or inf."""
    from experiments.episode import collision_world
    from planning.oracle import SpaceTimeOracle
    from simulation import cache
    from simulation.fire.field import default_cache_dir

    env = cfg.run.environment()
    collision = collision_world(cfg, env)
    key = _key(cfg, fire, collision)
    if key is not None and key in _MEMO:
        return _MEMO[key]
    path = default_cache_dir() / f"bound-{key}.json" if key else None
    if path is not None and path.exists():
        try:
            value = float(loads(path.read_text())["arrival_s"])
            _MEMO[key] = value
            cache.touch(path)
            return value
        except (ValueError, KeyError, TypeError):
            pass  # unreadable: recompute and replace
    oracle = SpaceTimeOracle(fire, collision, env.goal, cfg.oracle.without_margins(), t_start=cfg.run.start_time)
    value = oracle.earliest_arrival(env.start, cfg.run.start_time)
    del oracle  # ~60 MB of value function
    if key is not None:
        _MEMO[key] = value
        write_atomic(path, dumps({"arrival_s": value}) + "\n")
        cache.prune(path.parent, "bound-*.json", BOUNDS_PER_FIRE * cache.keep_count(), what="route bounds")
    return value


def route_existed(arrival_s: float, end_time: float) -> bool:
    """Whether a safe arrival (fire time, s) came before the run's end."""
    return math.isfinite(arrival_s) and arrival_s <= end_time
