"""A random and a heuristic agent on ``FireNav-v0``; prints each episode and their success.

    python -m experiments.examples.gym_agents --env 1 --strategy border --range 50 --episodes 2

Each agent gets the same episodes (``reset(seed=first_seed + k)``). Needs the ``gym`` extra.
"""
from __future__ import annotations

import argparse
import sys

import gymnasium

import experiments.gym  # noqa: F401  (registers FireNav-v0)
from experiments.gym.agents import HeuristicAgent, RandomAgent

COLUMNS = ("agent", "env", "seed", "end_reason", "success", "return", "steps", "sim_s", "max_temp_c", "messages")


def run_episode(env, agent, seed: int) -> dict:
    """One episode of ``agent`` on ``env`` from ``reset(seed=seed)``: its row of ``COLUMNS``."""
    obs, info = env.reset(seed=seed)
    agent.reset(info["motes_xy"])
    total, steps, done = 0.0, 0, False
    while not done:
        obs, reward, terminated, truncated, info = env.step(agent(obs))
        total += reward
        steps += 1
        done = terminated or truncated
    r = info["result"]
    return {"end_reason": r["end_reason"], "success": r["success"], "return": round(total, 1), "steps": steps,
            "sim_s": round(r["travel_time_s"], 1), "max_temp_c": round(r["max_temperature_c"], 1),
            "messages": r["messages_sent"]}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--env", default="1", help="paper environment id (default 1)")
    p.add_argument("--strategy", default="border", choices=("onboard", "spatiotemporal", "border"))
    p.add_argument("--range", dest="query_range", default="50", help="query range in m, or 'global'")
    p.add_argument("--episodes", type=int, default=1, help="episodes per agent")
    p.add_argument("--seed", type=int, default=0, help="seed of the first episode")
    p.add_argument("--end-time", type=float, help="fire time (s) at which episodes end (default: the config's)")
    args = p.parse_args(argv)
    config = {"run": {"end_time": args.end_time}} if args.end_time is not None else None
    try:
        env = gymnasium.make("FireNav-v0", env_id=args.env, strategy=args.strategy, query_range=args.query_range,
                             config=config)
    except ValueError as exc:
        print(f"gym_agents: error: {exc}", file=sys.stderr)
        return 2
    agents = {"random": RandomAgent(env.action_space, seed=args.seed), "heuristic": HeuristicAgent()}
    print("  ".join(f"{c:>13s}" for c in COLUMNS))
    wins = dict.fromkeys(agents, 0)
    for name, agent in agents.items():
        for k in range(args.episodes):
            row = {"agent": name, "env": args.env, "seed": args.seed + k, **run_episode(env, agent, args.seed + k)}
            wins[name] += bool(row["success"])
            print("  ".join(f"{str(row[c]):>13s}" for c in COLUMNS), flush=True)
    env.close()
    print("success: " + ", ".join(f"{n} {w}/{args.episodes}" for n, w in wins.items()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
