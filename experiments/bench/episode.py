"""Benchmark: one full paper episode (no video) against MuJoCo alone stepping the same world.

Both are measured side by side in this run: the episode's wall time, then the wall time of
``RobotWorld.step`` for the same simulated duration with the wheels turning. The ratio is
what the loop (fire sampling, network, planning, control) costs on top of the physics; the same
ratio by this process's CPU time (``episode_over_physics_cpu``) holds better on a busy machine.
The oracle's episode is measured the same way (``oracle_episode_*``).
"""
from __future__ import annotations

import time


#: Targets of the figures that have one (printed beside them by ``firenav bench``).
TARGETS = {"episode_over_physics": "<= 1.5x (aim 1.3x)", "episode_over_physics_cpu": "<= 1.5x (aim 1.3x)"}


def run(quick: bool = False) -> dict:
    from experiments.config import RunConfig
    from experiments.episode import Episode
    from simulation.fire.field import fire_for
    from simulation.world import RobotWorld

    cfg = RunConfig.default(env="0", strategy="border", query_range=50.0)
    if quick:
        cfg = cfg.replace("run", end_time=cfg.run.start_time + 60.0)
    ep = Episode(cfg, fire=fire_for(cfg.run.environment(), cfg.fire, progress=False))
    t0, c0 = time.perf_counter(), time.process_time()
    result = ep.run()
    episode_wall, episode_cpu = time.perf_counter() - t0, time.process_time() - c0
    sim_s = result["travel_time_s"]
    world = RobotWorld(ep.env, timestep=cfg.run.physics_dt)
    world.set_wheel_speeds(2.0, 2.1)
    n = int(round(sim_s / cfg.run.physics_dt))
    t0, c0 = time.perf_counter(), time.process_time()
    world.step(n)
    physics_wall, physics_cpu = time.perf_counter() - t0, time.process_time() - c0
    out = {
        "episode_sim_s": sim_s,
        "episode_wall_s": episode_wall,
        "bare_physics_wall_s": physics_wall,
        "episode_over_physics": episode_wall / physics_wall,
        "episode_over_physics_cpu": episode_cpu / physics_cpu,
        "episode_real_time_factor": sim_s / episode_wall,
        "episode_end_reason": result["end_reason"],
    }
    for part, secs in ep.timing.items():
        out[f"share_{part}"] = secs / episode_wall
    out.update(_oracle(quick))
    return out


def _oracle(quick: bool) -> dict:
    """The oracle's episode (env 1, where it reaches the goal), by CPU time against MuJoCo alone
    for the same simulated time: its replans search the true fire's time-expanded grid, and its
    20 runs are the dearest of the paper sweep's (its set-up, the search's value function, is
    timed apart)."""
    from experiments.config import RunConfig
    from experiments.episode import Episode
    from simulation.fire.field import fire_for
    from simulation.world import RobotWorld

    cfg = RunConfig.default(env="1", strategy="oracle")
    if quick:
        cfg = cfg.replace("run", end_time=cfg.run.start_time + 60.0)
    fire = fire_for(cfg.run.environment(), cfg.fire, progress=False)
    c0 = time.process_time()
    ep = Episode(cfg, fire=fire, bound=False)
    setup = time.process_time() - c0
    c0 = time.process_time()
    result = ep.run()
    cpu = time.process_time() - c0
    world = RobotWorld(ep.env, timestep=cfg.run.physics_dt)
    world.set_wheel_speeds(2.0, 2.1)
    c0 = time.process_time()
    world.step(int(round(result["travel_time_s"] / cfg.run.physics_dt)))
    physics = time.process_time() - c0
    return {"oracle_episode_sim_s": result["travel_time_s"], "oracle_episode_setup_cpu_s": setup,
            "oracle_episode_over_physics_cpu": cpu / physics, "oracle_episode_end_reason": result["end_reason"]}

