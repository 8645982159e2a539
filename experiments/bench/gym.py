"""Benchmark: the Gymnasium environment's step against the episode loop's control step.

Three runs of the same set-up (environment 0, border-response at 50 m, the same horizon), side
by side in this process:

* ``episode``: ``Episode.run`` (planner and tracker driving): control periods per second;
* ``loop``: the episode's steps as the environment drives them (``sense``, ``check_end``,
  ``receive``, ``drive`` with a fixed twist, ``step_physics``), no planner, no observation;
* ``gym``: ``FireNav-v0`` stepped with the same fixed action (full speed, straight on).

``gym_over_loop`` is the cost of a control period in the environment over the bare loop's
(the observation and reward on top, once per step of ``action_steps`` periods), and
``observation_ms`` what that adds per environment step. ``reset_s``: one ``reset`` (a new
``Episode``: world, roadmap, network; the fire is kept between resets), ``first_reset_s`` the
first, which also loads the fire from the cache. ``same_messages_as_loop``:
the environment sent exactly the messages the bare loop did (the same simulation under it).
"""
from __future__ import annotations

import time

ACTION = (1.0, 0.0)


def run(quick: bool = False) -> dict:
    import gymnasium

    import experiments.gym  # noqa: F401  (registers FireNav-v0)
    from experiments.config import RunConfig
    from experiments.episode import Episode
    from simulation.fire.field import fire_for

    horizon = 60.0 if quick else 300.0
    cfg = RunConfig.default(env="0", strategy="border", query_range=50.0)
    cfg = cfg.replace("run", end_time=cfg.run.start_time + horizon)
    fire = fire_for(cfg.run.environment(), cfg.fire, progress=False)

    ep = Episode(cfg, fire=fire, bound=False)
    t0 = time.perf_counter()
    ep.run()
    episode_wall = time.perf_counter() - t0
    episode_steps = len(ep.trajectory)

    env = gymnasium.make("FireNav-v0", config=cfg.to_dict())
    t0 = time.perf_counter()
    env.reset(seed=1)
    first_reset_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    env.reset(seed=0)
    reset_s = time.perf_counter() - t0
    seed = env.unwrapped.episode.cfg.run.seed
    gym_steps, done = 0, False
    t0 = time.perf_counter()
    while not done:
        _, _, terminated, truncated, _ = env.step(ACTION)
        gym_steps += 1
        done = terminated or truncated
    gym_wall = time.perf_counter() - t0
    u = env.unwrapped
    gym_periods = len(u.episode.trajectory) - 1  # the reset's reading is not a step's
    gym_messages = int(u.episode.network.counts.sent)
    env.close()

    loop = Episode(cfg.replace("run", seed=seed), fire=fire, bound=False)  # the same network draws
    v, w = ACTION[0] * u.max_speed, ACTION[1] * u.max_omega
    t0 = time.perf_counter()
    xy = loop.sense()
    loop.check_end(xy)
    loop.receive()
    while not loop.done:
        loop.drive(v, w)
        loop.step_physics()
        xy = loop.sense()
        if loop.check_end(xy):
            break
        loop.receive()
    loop_wall = time.perf_counter() - t0
    loop_periods = len(loop.trajectory) - 1

    per_period = {"episode": episode_wall / episode_steps, "loop": loop_wall / loop_periods,
                  "gym": gym_wall / gym_periods}
    return {
        "horizon_s": horizon,
        "action_steps": u.action_steps,
        "gym_steps_per_s": gym_steps / gym_wall,
        "gym_control_periods_per_s": 1.0 / per_period["gym"],
        "loop_control_periods_per_s": 1.0 / per_period["loop"],
        "episode_control_periods_per_s": 1.0 / per_period["episode"],
        "gym_over_loop": per_period["gym"] / per_period["loop"],
        "gym_over_episode": per_period["gym"] / per_period["episode"],
        "observation_ms": 1e3 * (gym_wall - loop_wall * gym_periods / loop_periods) / gym_steps,
        "first_reset_s": first_reset_s,
        "reset_s": reset_s,
        "same_messages_as_loop": int(loop.network.counts.sent) == gym_messages,
    }
