"""Rendering speed at 640x480: the bare robot scene against the full arena with the run video's overlays.

Three renders measured in alternating rounds in one run, so machine load hits them alike:

* ``bare``: ``models/pioneer3dx/scene.xml``, one free-camera view, nothing drawn on top;
* ``arena``: environment 0 with the robot, the overview camera, no overlays;
* ``overlay``: an ``EpisodeVideo`` frame of environment 0 at 420 s fire time - overview and
  chase side by side, fire on the floor, roadmap, motes, query tree, path, ring, caption.

Figures: frames per second (best round) of each, views per second of the overlay frame (two
views per frame; the target is 15+ per view), and the per-view cost of the overlay frame and of
the bare arena relative to the bare robot scene (median of the paired rounds). All without
multisampling, as the videos render (on a software GL renderer 4x MSAA costs up to 4x).
Then the same overlay frames, one per second of fire time as in a run's video, are encoded as
H.264 and as mp4v: wall and CPU time (the encoder process included) per frame, KiB per frame.
Run: ``python -m experiments.bench.render [--quick]``.
"""
from __future__ import annotations

import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

SIZE = (640, 480)


def _fps(fn, n: int) -> float:
    t = time.perf_counter()
    for _ in range(n):
        fn()
    return n / (time.perf_counter() - t)


def _encode(frames, path: Path, codec: str) -> dict[str, float]:
    """Encode ``frames`` with ``codec``: wall ms, CPU ms (encoder process included) and KiB per frame."""
    from simulation.render import VideoWriter

    h, w = frames[0].shape[:2]
    c0, t0 = os.times(), time.perf_counter()
    with VideoWriter(path, 15, (w, h), codec=codec) as writer:
        for f in frames:
            writer.write(f)
    wall, c1 = time.perf_counter() - t0, os.times()
    cpu = sum(c1[:4]) - sum(c0[:4])  # user, system, children's user, children's system
    n = len(frames)
    return {f"{codec}_wall_ms_per_frame": 1e3 * wall / n, f"{codec}_cpu_ms_per_frame": 1e3 * cpu / n,
            f"{codec}_kib_per_frame": path.stat().st_size / 1024 / n}


def run(quick: bool = False) -> dict[str, float | str]:
    import mujoco

    from experiments.config import RunConfig
    from experiments.episode import Episode
    from simulation.render import EpisodeVideo, SceneRenderer
    from simulation.world import SCENE_XML

    n, rounds = (3, 3) if quick else (8, 7)
    scene_m = mujoco.MjModel.from_xml_path(str(SCENE_XML))
    scene_d = mujoco.MjData(scene_m)
    mujoco.mj_forward(scene_m, scene_d)
    bare = SceneRenderer(scene_m, SIZE, [mujoco.MjvCamera()], samples=0)  # as the videos: no MSAA

    cfg = RunConfig.default()
    print("bench render: building environment 0 (fire from the cache or computed once)", file=sys.stderr)
    ep = Episode(cfg)
    t = 420.0
    ep.network.advance(t, ep.world.mote_position())
    ep.path = ep.planner.plan(np.asarray(ep.world.pose()[:2])).path
    arena = SceneRenderer(ep.world.physics.model.ptr, SIZE, ["overview"], samples=0)
    with tempfile.TemporaryDirectory() as tmp:
        rec = EpisodeVideo(ep, Path(tmp) / "bench.mp4", size=SIZE, progress=False)
        try:
            jobs = {
                "bare": lambda: bare.render(scene_d),
                "arena": lambda: arena.render(ep.world.physics.data.ptr),
                "overlay": lambda: rec.render_frame(ep, t),
            }
            for fn in jobs.values():  # warm up
                fn()
            rates = {k: [] for k in jobs}
            for _ in range(rounds):
                for k, fn in jobs.items():
                    rates[k].append(_fps(fn, n))
            frames = []
            for k in range(1, (10 if quick else 40) + 1):  # a frame per fire second, as the videos
                ep.network.advance(t + k, ep.world.mote_position())
                frames.append(rec.render_frame(ep, t + k))
            encoding = {}
            for codec in ("h264", "mp4v"):
                encoding |= _encode(frames, Path(tmp) / f"{codec}.mp4", codec)
        finally:
            rec.writer.abort()
            rec.renderer.close()
            bare.close()
            arena.close()
    views = len(rec.views)
    per_view = np.asarray(rates["overlay"]) * views
    return {
        "bare_scene_fps": max(rates["bare"]),
        "arena_fps": max(rates["arena"]),
        "overlay_frame_fps": max(rates["overlay"]),
        "overlay_views_per_s": float(per_view.max()),
        "arena_vs_bare_cost": float(np.median(np.divide(rates["bare"], rates["arena"]))),
        "overlay_view_vs_bare_cost": float(np.median(np.divide(rates["bare"], per_view))),
        **encoding,
        "size": f"{SIZE[0]}x{SIZE[1]} per view, {views} views per overlay frame; {len(frames)} frames encoded",
    }


if __name__ == "__main__":
    for k, v in run(quick="--quick" in sys.argv).items():
        print(f"{k:<28} {v:.4g}" if isinstance(v, float) else f"{k:<28} {v}")
