"""``firenav demo``: the main job on embedded defaults.

Environment 0, border-response at 50 m, roadmap 0, seed 0: writes ``result.json``,
``config.toml``, ``trajectory.npz``, ``trajectory.png`` (the path over the fire) and
``demo.mp4`` (the run video) to ``out/demo/``.
"""
from __future__ import annotations

import sys
from pathlib import Path

from experiments.cli.common import add_config_options, build_config
from simulation.files import writable_dir, write_atomic
from experiments.cli.run import print_summary


def add_parser(sub) -> None:
    p = sub.add_parser("demo", help="the main job: environment 0, border-response at 50 m, with video")
    p.add_argument("--out", metavar="DIR", default="out/demo", help="output folder (default out/demo)")
    p.add_argument("--no-video", action="store_true", help="skip the video")
    add_config_options(p)
    p.set_defaults(func=main)


def main(args) -> int:
    cfg = build_config(args, env="0", strategy="border", query_range=50.0, seed=0)
    if not args.no_video:
        from simulation.render import check_gl

        check_gl()  # before anything imports mujoco: a clear error if no off-screen GL works
    from experiments.episode import run_episode
    from experiments.trajectory_plot import plot_trajectory

    out = writable_dir(args.out)
    print(f"firenav demo: environment {cfg.run.env}, {cfg.run.strategy} at {cfg.run.query_range:g} m -> {out}/",
          file=sys.stderr)
    video = None if args.no_video else out / "demo.mp4"
    holder = {}
    result = run_episode(cfg, video=video, out_dir=out, progress=True, keep=holder)
    write_atomic(out / "config.toml", cfg.to_toml())
    ep = holder["episode"]
    plot_trajectory(ep.env, ep.fire, ep.trajectory, out / "trajectory.png", cfg.run.safety_threshold,
                    title=f"{ep.env.name}: {cfg.run.strategy} {cfg.run.query_range:g} m, "
                          f"{'success' if result['success'] else result['end_reason']}")
    print_summary(result)
    print(f"{'wall_time_s':24s} {ep.wall_time_s:.2f}")
    written = sorted(p.name for p in Path(out).iterdir() if not p.name.startswith("."))
    print(f"wrote {', '.join(written)} to {out}/")
    return 0
