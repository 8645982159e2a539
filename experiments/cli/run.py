"""``firenav run``: one navigation episode, its result printed with its full config."""
from __future__ import annotations

import sys

from experiments.cli.common import add_config_options, build_config, query_range
from experiments.config import STRATEGIES
from experiments.jsonio import dumps
from simulation.files import writable_dir, writable_file, write_atomic


def add_parser(sub) -> None:
    p = sub.add_parser("run", help="run one navigation episode",
                       description="Run one episode. Precedence: defaults < --config < flags < --controller < --set.")
    p.add_argument("--env", help="paper environment id (0-9, any integer >= 0) or 'real-robot-arena'")
    p.add_argument("--strategy", choices=STRATEGIES)
    p.add_argument("--range", dest="query_range", type=str, help="query range in m, or 'global'")
    p.add_argument("--roadmap", type=int, metavar="K", help="roadmap seed (the paper uses 0 and 1)")
    p.add_argument("--seed", type=int, metavar="X", help="run seed (network loss, failures)")
    add_config_options(p)
    p.add_argument("--video", metavar="FILE", help="write an MP4 of the run")
    p.add_argument("--out", metavar="DIR", help="write result.json, trajectory.npz and config.toml here")
    p.add_argument("--json", action="store_true", help="print the result as one JSON object")
    p.set_defaults(func=main)


def config_from_args(args):
    qr = query_range(args.query_range) if args.query_range is not None else None
    cfg = build_config(args, env=args.env, strategy=args.strategy, query_range=qr, seed=args.seed)
    if args.roadmap is not None:
        cfg = cfg.replace("roadmap", seed=args.roadmap)
    return cfg


def main(args) -> int:
    cfg = config_from_args(args)
    if args.video:
        from simulation.render import check_gl

        check_gl()  # before anything imports mujoco: a clear error if no off-screen GL works
    from experiments.episode import run_episode

    out = writable_dir(args.out) if args.out else None
    video = writable_file(args.video) if args.video else None
    keep: dict = {}
    result = run_episode(cfg, video=video, out_dir=out, progress=not args.json and sys.stderr.isatty(), keep=keep)
    if out is not None:
        write_atomic(out / "config.toml", cfg.to_toml())
    if args.json:
        print(dumps(result, compact=False))
    else:
        print_summary(result)
        print(f"{'wall_time_s':24s} {keep['episode'].wall_time_s:.2f}")
        print("\n# config (reproduce with --config FILE)")
        print(cfg.to_toml())
    return 0


def print_summary(result: dict) -> None:
    keys = ("success", "reached", "safe", "end_reason", "travel_time_s", "path_length_m", "max_temperature_c",
            "time_above_threshold_s", "messages_sent", "messages_delivered", "controller_busy_s", "replans",
            "contacts")
    for k in keys:
        v = result.get(k)
        print(f"{k:24s} {v:.2f}" if isinstance(v, float) else f"{k:24s} {v}")
    for r in result.get("robots", ()):  # a team: one line per robot
        print(f"robot {r['robot']:<18d} success {r['success']}, {r['end_reason']}, {r['travel_time_s']:.2f} s, "
              f"{r['messages_sent']} messages, {r['robot_collisions']} robot contacts, yielded {r['yield_s']:.1f} s")
    if "team" in result:
        t = result["team"]
        print(f"{'team':24s} {t['successes']}/{t['robots']} succeeded, {t['messages_sent_per_robot']:.0f} messages "
              f"per robot, {t['shared_messages']} shared, {t['robot_collisions']} control steps with robots touching")
