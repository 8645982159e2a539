"""``render_path_video``: film a ``RobotWorld`` driving a path with ``controller.drive_path``."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from simulation.controller import drive_path
from simulation.render import overlay
from simulation.render.scene import SceneRenderer, parse_views
from simulation.render.video import AUTO, VideoWriter, progress_bar


def render_path_video(world, tracker, path, out_path, fps: float = 30.0, views=("overview", "chase"),
                      size=(640, 480), progress: bool = True, control_dt: float = 0.05,
                      max_time: float | None = None, speedup: float = 1.0, samples: int | None = 0,
                      codec: str = AUTO) -> dict:
    """Drive ``world`` (a ``RobotWorld``) along ``path`` ((K, 2) m) with ``tracker`` (a
    ``PathTracker``) through ``drive_path`` and write an MP4 of it to ``out_path``.

    Physics runs at ``world.timestep``, the controller every ``control_dt`` s, and a frame is
    rendered at the first physics step at or after every ``speedup / fps`` s of simulated time
    (``speedup`` > 1 plays faster than real time). ``views``: camera names ('overview', 'chase')
    or 'both', side by side, each ``size`` = (w, h) px. The path is drawn in the scene; the
    caption shows time and speed. ``max_time`` as in ``drive_path``. ``samples``: off-screen
    multisampling (0 = off, fastest). ``codec``: as ``VideoWriter``'s.
    Returns ``drive_path``'s dict plus 'frames', 'codec' and 'path' (``out_path``).
    """
    path = np.asarray(path, dtype=float).reshape(-1, 2)
    if not (fps > 0 and speedup > 0):
        raise ValueError(f"fps and speedup must be positive, got {fps}, {speedup}")
    views = parse_views(views)
    frame_dt = speedup / fps
    scale = overlay.marker_scale(world.env.bounds)
    lw = max(1.0, size[1] / 160.0)

    def decorate(scene, k):
        overlay.add_polyline(scene, path, 0.03, overlay.PATH_RGBA, lw + 1.0)
        for p in world.ring_positions():
            overlay.add_sphere(scene, (*p, 0.3), 0.04, (1.0, 0.55, 0.1, 1.0))
        if views[k] == "overview":  # the robot is a few pixels wide from above: mark it
            x, y, yaw = world.pose()
            overlay.add_disc(scene, (x, y, 0.02), 0.012 * scale, 0.01, (1.0, 0.3, 0.1, 0.9))
            tip = np.array([x + 0.03 * scale * math.cos(yaw), y + 0.03 * scale * math.sin(yaw), 0.05])
            overlay.add_segments(scene, [(x, y, 0.05)], [tip], (1.0, 1.0, 1.0, 1.0), lw + 1.0)

    renderer = SceneRenderer(world.physics.model.ptr, size, views, max_geom=5000, samples=samples)
    writer = bar = None
    try:
        writer = VideoWriter(out_path, fps, (len(views) * renderer.width, renderer.height), codec)
        bar = progress_bar(progress, desc="video")

        def film(t: float) -> None:
            if t + 1e-9 < writer.frames * frame_dt:
                return
            img = renderer.render(world.physics.data.ptr, decorate)
            speed, yaw_rate = world.velocity()
            overlay.put_caption(img, [f"t = {t:6.1f} s   v = {speed:5.3f} m/s   omega = {yaw_rate:+5.2f} rad/s"])
            writer.write(img)
            if bar is not None:
                bar.update(1)

        result = drive_path(world, tracker, path, control_dt=control_dt, max_time=max_time, on_step=film)
        writer.close()
    except BaseException:
        if writer is not None:
            writer.abort()
        raise
    finally:
        renderer.close()
        if bar is not None:
            bar.close()
    return {**result, "frames": writer.frames, "codec": writer.codec, "path": Path(out_path)}
