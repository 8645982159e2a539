"""Benchmark: one full paper episode (no video) against MuJoCo alone stepping the same world.

Both are measured side by side, interleaved: after every second of the episode (``CHUNK``
control periods), ``RobotWorld.step`` of a bare copy of the world (the wheels turning) steps as
long, so a neighbour's load on the shared machine weighs on both alike (one run after the other,
the ratio swung 1.9-3.4x on a busy machine). The ratio is what the loop (fire sampling, network,
planning, control) costs on top of the physics, by wall and by this process's CPU time
(``episode_over_physics_cpu``); ``episode_over_own_physics`` divides by the episode's own physics
time (its ``world.step`` calls, the robot's real contacts) instead.
The oracle's episode is measured the same way (``oracle_episode_*``).
"""
from __future__ import annotations

import time


#: Targets of the figures that have one (printed beside them by ``firenav bench``).
#: Control periods of the episode between two stretches of MuJoCo alone (1 s simulated).
CHUNK = 20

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
    world = RobotWorld(ep.env, timestep=cfg.run.physics_dt)
    world.set_wheel_speeds(2.0, 2.1)
    result, clocks = _interleaved(ep, world)
    episode_wall, episode_cpu, physics_wall, physics_cpu = clocks
    sim_s = result["travel_time_s"]
    out = {
        "episode_sim_s": sim_s,
        "episode_wall_s": episode_wall,
        "bare_physics_wall_s": physics_wall,
        "episode_over_physics": episode_wall / physics_wall,
        "episode_over_physics_cpu": episode_cpu / physics_cpu,
        "episode_over_own_physics": episode_wall / ep.timing["physics"],
        "episode_real_time_factor": sim_s / episode_wall,
        "episode_end_reason": result["end_reason"],
    }
    for part, secs in ep.timing.items():
        out[f"share_{part}"] = secs / episode_wall
    out.update(_oracle(quick))
    return out


def _interleaved(ep, world, every: int = CHUNK) -> tuple[dict, tuple[float, float, float, float]]:
    """Run ``ep`` to its end and, after every ``every`` control periods, step the bare ``world``
    for as many physics steps: both see the machine's load alike. -> (result, (episode wall s,
    episode CPU s, MuJoCo wall s, MuJoCo CPU s))."""
    wall = time.perf_counter
    cpu = time.process_time
    clocks = [0.0, 0.0, 0.0, 0.0]
    done = False
    while not done:
        w0, c0 = wall(), cpu()
        for _ in range(every):
            if ep.step():
                done = True
                break
        clocks[0] += wall() - w0
        clocks[1] += cpu() - c0
        w0, c0 = wall(), cpu()
        world.step(every * ep.n_sub)
        clocks[2] += wall() - w0
        clocks[3] += cpu() - c0
    # the bare world stepped whole chunks: scale it to the episode's simulated time
    sim_s, bare_s = ep.t - ep.cfg.run.start_time, world.time
    scale = sim_s / bare_s if bare_s > 0 else 0.0
    return ep.result().to_dict(), (clocks[0], clocks[1], clocks[2] * scale, clocks[3] * scale)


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
    world = RobotWorld(ep.env, timestep=cfg.run.physics_dt)
    world.set_wheel_speeds(2.0, 2.1)
    result, (_, cpu, _, physics) = _interleaved(ep, world)
    return {"oracle_episode_sim_s": result["travel_time_s"], "oracle_episode_setup_cpu_s": setup,
            "oracle_episode_over_physics_cpu": cpu / physics, "oracle_episode_end_reason": result["end_reason"]}

