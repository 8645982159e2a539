"""``firenav demo``: the main job on embedded defaults, the paper's point in one video.

Environment 1, roadmap 0, seed 0, run twice: with on-board sensing only, then with the
border-response query at 50 m (the paper's recommendation). On-board sensing sees 1 m around the
robot, so it takes the short route and meets the fire; the network shows the fire ahead and the
robot detours around it. Writes to ``out/demo/``: ``demo.mp4`` (the two runs side by side, same
fire time in both halves: on-board left, border-response right), ``onboard/`` and ``border/``
(each: ``result.json``, ``config.toml``, ``trajectory.npz``, ``trajectory.png`` and the run's own
video), and prints both results.
"""
from __future__ import annotations

import sys
from pathlib import Path

from experiments.cli.common import add_config_options, build_config
from experiments.cli.run import print_summary
from simulation.files import writable_dir, write_atomic

DEMO_RUN = {"env": "1", "strategy": "border", "query_range": 50.0, "seed": 0}
#: The two halves of the video, left to right: (folder, strategy).
HALVES = (("onboard", "onboard"), ("border", "border"))


def add_parser(sub) -> None:
    p = sub.add_parser("demo", help="the main job: environment 1 with on-board sensing and with border-response "
                                    "at 50 m, one side-by-side video")
    p.add_argument("--out", metavar="DIR", default="out/demo", help="output folder (default out/demo)")
    p.add_argument("--no-video", action="store_true", help="skip the videos")
    add_config_options(p)
    p.set_defaults(func=main)


def main(args) -> int:
    cfg = build_config(args, **DEMO_RUN)
    if not args.no_video:
        from simulation.render import check_gl

        check_gl()  # before anything imports mujoco: a clear error if no off-screen GL works
    from experiments.episode import run_episode
    from experiments.trajectory_plot import plot_trajectory

    out = writable_dir(args.out)
    videos, results = [], {}
    for folder, strategy in HALVES:
        run_cfg = cfg.replace("run", strategy=strategy)
        what = "on-board sensing only" if strategy == "onboard" else f"{strategy} at {run_cfg.run.query_range:g} m"
        print(f"firenav demo: environment {run_cfg.run.env}, {what} -> {out / folder}/", file=sys.stderr)
        sub = writable_dir(out / folder)
        video = None if args.no_video else sub / "run.mp4"
        holder: dict = {}
        result = run_episode(run_cfg, video=video, out_dir=sub, progress=True, keep=holder, video_views="overview")
        write_atomic(sub / "config.toml", run_cfg.to_toml())
        ep = holder["episode"]
        plot_trajectory(ep.env, ep.fire, ep.trajectory, sub / "trajectory.png", run_cfg.run.safety_threshold,
                        title=f"{ep.env.name}: {what}, {'success' if result['success'] else result['cause']}")
        print(f"\n## {what}")
        print_summary(result)
        videos.append(video)
        results[folder] = result
    if not args.no_video:
        from simulation.render.video import side_by_side

        writer = side_by_side(videos, out / "demo.mp4", fps=15.0)
        print(f"\ndemo.mp4: {writer.frames} frames, {writer.codec}; left on-board only, right border-response")
    written = sorted(str(p.relative_to(out)) for p in Path(out).rglob("*") if p.is_file() and not p.name.startswith("."))
    print(f"wrote {', '.join(written)} to {out}/")
    return 0
