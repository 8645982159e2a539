"""Videos: H.264 (or the mp4v fallback) MP4s decoded again, written atomically, showing the fire."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import imageio_ffmpeg
import numpy as np
import pytest

from simulation.render import EpisodeLike, EpisodeVideo, VideoWriter, render_path_video


def read_video(path) -> tuple[list[np.ndarray], dict]:
    """Every frame of an MP4 as (h, w, 3) uint8 RGB, decoded by the bundled ffmpeg, and its metadata."""
    gen = imageio_ffmpeg.read_frames(str(path))
    meta = next(gen)
    w, h = meta["size"]
    frames = [np.frombuffer(b, np.uint8).reshape(h, w, 3) for b in gen]
    return frames, meta


def stream_line(path) -> str:
    """The 'Video:' stream line ffmpeg prints for ``path`` (codec, profile, pixel format, size)."""
    r = subprocess.run([imageio_ffmpeg.get_ffmpeg_exe(), "-hide_banner", "-i", str(path)], capture_output=True,
                       text=True)
    return next(ln.strip() for ln in r.stderr.splitlines() if "Video:" in ln)


def fire_pixels(img) -> np.ndarray:
    """Mask of pixels in the fire map's yellow-orange range."""
    r, g, b = (img[..., k].astype(int) for k in range(3))
    return (r > 200) & (g > 110) & (b < 130) & (r - b > 100)


def ramp(k: int, size=(64, 48)) -> np.ndarray:
    """A frame with a moving gradient, so frames differ."""
    w, h = size
    x = (np.arange(w)[None, :] * 4 + 10 * k) % 256
    img = np.broadcast_to(x, (h, w)).astype(np.uint8)
    return np.dstack([img, img[::-1], np.full((h, w), 40 * k % 256, np.uint8)])


# ----------------------------------------------------------------------------- writer
@pytest.mark.parametrize("codec, decoded", [("h264", "h264"), ("mp4v", "mpeg4")])
def test_writer_codec_frames_and_no_half_file(tmp_path, codec, decoded):
    out = tmp_path / "new" / "deeper" / "v.mp4"
    with VideoWriter(out, 10, (64, 48), codec=codec) as w:
        for k in range(5):
            w.write(ramp(k))
    assert w.codec == codec
    frames, meta = read_video(out)
    assert meta["codec"] == decoded and len(frames) == 5 and frames[0].shape == (48, 64, 3)
    assert np.abs(frames[4].astype(int) - ramp(4).astype(int)).mean() < 12  # lossy, but the same picture
    failed = tmp_path / "failed.mp4"
    with pytest.raises(RuntimeError):
        with VideoWriter(failed, 10, (64, 48), codec=codec) as w:
            w.write(ramp(0))
            raise RuntimeError("run failed")
    assert not failed.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["new"]  # no part file left behind


def test_writer_default_is_browser_playable_h264(tmp_path):
    w = VideoWriter(tmp_path / "v.mp4", 10, (64, 48))
    try:
        assert w.codec == "h264"
    finally:
        w.abort()
    assert not list(tmp_path.iterdir())


def test_without_imageio_ffmpeg_the_default_falls_back_to_mp4v(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "imageio_ffmpeg", None)  # as if not installed: its import fails
    with VideoWriter(tmp_path / "v.mp4", 10, (64, 48)) as w:
        w.write(ramp(0))
    assert w.codec == "mp4v"
    with pytest.raises(ValueError, match="imageio-ffmpeg"):
        VideoWriter(tmp_path / "w.mp4", 10, (64, 48), codec="h264")
    monkeypatch.undo()
    assert read_video(tmp_path / "v.mp4")[1]["codec"] == "mpeg4"
    assert [p.name for p in tmp_path.iterdir()] == ["v.mp4"]


def test_h264_stream_is_yuv420p_with_odd_sizes_made_even(tmp_path):
    out = tmp_path / "odd.mp4"
    with VideoWriter(out, 10, (65, 47), codec="h264") as w:
        assert w.frame_size == (66, 48)
        for k in range(3):
            w.write(ramp(k, (65, 47)))
    line = stream_line(out)
    assert "h264" in line and "yuv420p" in line and "66x48" in line
    frames, meta = read_video(out)
    assert meta["size"] == (66, 48) and len(frames) == 3
    # the padding repeats the last column and row
    assert np.abs(frames[2][:47, 65].astype(int) - frames[2][:47, 64].astype(int)).mean() < 12


def test_mp4v_fallback_pads_odd_sizes_too(tmp_path):
    with VideoWriter(tmp_path / "odd.mp4", 10, (33, 25), codec="mp4v") as w:
        w.write(ramp(0, (33, 25)))
    frames, meta = read_video(tmp_path / "odd.mp4")
    assert meta["codec"] == "mpeg4" and meta["size"] == (34, 26) and len(frames) == 1


@pytest.mark.parametrize("where", ["file_as_folder", "proc"])
def test_writer_unwritable_place_is_a_one_line_value_error(tmp_path, where):
    if where == "file_as_folder":
        (tmp_path / "plain.txt").write_text("x")
        target = tmp_path / "plain.txt" / "v.mp4"
    else:
        target = Path("/proc/firenav-test-video.mp4")
    with pytest.raises(ValueError) as err:
        VideoWriter(target, 10, (64, 48))
    msg = str(err.value)
    assert "\n" not in msg and str(target) in msg


@pytest.mark.parametrize("bad", [dict(codec="avi"), dict(fps=0), dict(size=(0, 48)), dict(path="v.avi")])
def test_writer_bad_arguments_are_value_errors(tmp_path, bad):
    args = dict(path=tmp_path / "v.mp4", fps=10, size=(64, 48)) | bad
    with pytest.raises(ValueError):
        VideoWriter(**args)
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize("codec", ["h264", "mp4v"])
def test_writer_rejects_wrong_frame_shape_and_empty_videos(tmp_path, codec):
    w = VideoWriter(tmp_path / "v.mp4", 10, (64, 48), codec=codec)
    with pytest.raises(ValueError):
        w.write(np.zeros((64, 48, 3), np.uint8))
    with pytest.raises(ValueError, match="no frames"):
        w.close()
    assert not list(tmp_path.iterdir())


def test_h264_encoder_failure_is_a_value_error_and_leaves_nothing(tmp_path):
    out = tmp_path / "sub" / "v.mp4"
    w = VideoWriter(out, 10, (64, 48), codec="h264")
    w.write(ramp(0))
    for p in (tmp_path / "sub").iterdir():  # the folder vanishes under the encoder
        p.unlink()
    (tmp_path / "sub").rmdir()
    with pytest.raises(ValueError, match="ffmpeg"):
        for k in range(200):
            w.write(ramp(k))
        w.close()
    w.abort()
    assert not out.exists()


# ----------------------------------------------------------------------------- path video
@pytest.fixture(scope="module")
def arena_world():
    from simulation.environment import real_robot_arena
    from simulation.world import RobotWorld

    return RobotWorld(real_robot_arena())


def _short_path(world):
    x, y, yaw = world.pose()
    return np.array([[x, y], [x + 0.4 * np.cos(yaw), y + 0.4 * np.sin(yaw)],
                     [x + 0.4 * np.cos(yaw) - 0.3 * np.sin(yaw), y + 0.4 * np.sin(yaw) + 0.3 * np.cos(yaw)]])


def _tracker(world):
    from simulation.controller import PathTracker, TrackingGains

    return PathTracker(TrackingGains(), world.wheel_radius, world.wheel_separation)


def test_drive_path_per_step_hook_drives_the_same(arena_world):
    from simulation.controller import drive_path

    world = arena_world
    world.reset()
    path = _short_path(world)
    plain = drive_path(world, _tracker(world), path, max_time=4.0)
    world.reset()
    seen = []
    hooked = drive_path(world, _tracker(world), path, max_time=4.0, on_step=seen.append)
    for k in ("t", "x", "y", "yaw"):
        np.testing.assert_array_equal(plain[k], hooked[k])
    assert seen[0] == 0.0 and np.allclose(np.diff(seen), world.timestep)
    assert seen[-1] == pytest.approx(world.time)  # called after the last step too


def test_path_video_frame_count_and_content(tmp_path, arena_world):
    world = arena_world
    world.reset()
    out = tmp_path / "drive.mp4"
    fps, speedup = 8.0, 2.0
    res = render_path_video(world, _tracker(world), _short_path(world), out, fps=fps, size=(160, 120),
                            progress=False, speedup=speedup, max_time=12.0)
    frames, meta = read_video(out)
    # one frame at t = 0 and one every speedup / fps s of simulated time while driving
    assert res["frames"] == len(frames) and res["codec"] == "h264" == meta["codec"]
    assert len(frames) == int(np.floor(world.time / (speedup / fps) + 1e-9)) + 1
    assert res["arrived"] and len(res["x"]) > 0
    assert frames[0].shape == (120, 320, 3)
    for f in frames:
        assert f.std() > 10  # not blank
    diffs = [np.abs(a.astype(int) - b.astype(int)).mean() for a, b in zip(frames, frames[1:])]
    assert max(diffs) > 0.5  # the robot moves: frames differ
    assert np.abs(frames[0].astype(int) - frames[-1].astype(int)).mean() > 1.0


# ----------------------------------------------------------------------------- episode video
def _arena_episode(**run):
    from experiments.config import RunConfig
    from experiments.episode import Episode

    run.setdefault("robot_limit_c", 1.0e6)  # the arena's danger square is a reported heat, not a fire
    return Episode(RunConfig.default().replace("run", env="real-robot-arena", **run))


def _floor_pixel(renderer, view: int, xy) -> tuple[int, int]:
    """(row, column) in the frame of floor point ``xy`` (m) in ``view``, from the last render."""
    H = renderer.gl_cameras[view].floor_homography(renderer.width, renderer.height)
    u, v, s = H @ np.array([xy[0], xy[1], 1.0])
    return int(round(v / s)), int(round(u / s)) + view * renderer.width


def test_episode_video_decodes_as_h264_and_shows_the_fire_where_it_is_hot(tmp_path):
    """A short real episode (real-robot arena, global query) recorded end to end and decoded."""
    ep = _arena_episode(strategy="spatiotemporal", query_range=float("inf"), end_time=406.0)
    assert isinstance(ep, EpisodeLike)
    out = tmp_path / "run.mp4"
    rec = EpisodeVideo(ep, out, fps=5, speedup=5.0, size=(160, 120), progress=False)
    try:
        ep.run(video=rec)
    finally:
        rec.close()
    assert rec.codec == "h264"
    frames, meta = read_video(out)
    assert meta["codec"] == "h264" and "yuv420p" in meta["pix_fmt"]
    assert len(frames) == rec.frames == int(np.floor((406.0 - 400.0) / 1.0 + 1e-9)) + 1
    assert frames[0].shape == (120, 320, 3)
    assert [p.name for p in tmp_path.iterdir()] == ["run.mp4"]

    # the hot square (300 degC, centred at (0.5, 1.5) m) shows in fire colours in both views; a
    # cold floor point does not; a render without the floor picture shows no fire there
    rec2 = EpisodeVideo(ep, tmp_path / "unused.mp4", size=(160, 120), progress=False)
    try:
        plain = rec2.renderer.render(ep.world.physics.data.ptr)
        rec2.render_frame(ep, 405.0)
        hot = [_floor_pixel(rec2.renderer, 0, xy) for xy in [(0.35, 1.3), (0.65, 1.65), (0.6, 1.35)]]
        cold = _floor_pixel(rec2.renderer, 0, (0.7, 0.2))
    finally:
        rec2.writer.abort()
        rec2.renderer.close()
    for f in frames:
        mask = fire_pixels(f)
        assert all(mask[r - 1:r + 2, c - 1:c + 2].mean() > 0.5 for r, c in hot)
        assert not mask[cold[0] - 2:cold[0] + 3, cold[1] - 2:cold[1] + 3].any()
        assert mask[:, 160:].mean() > 0.01  # the chase view shows fire too
    assert not any(fire_pixels(plain)[r, c] for r, c in hot)
    assert not (tmp_path / "unused.mp4").exists()


def test_episode_video_failed_run_leaves_no_file(tmp_path):
    ep = _arena_episode(strategy="onboard", end_time=405.0)
    out = tmp_path / "crash.mp4"
    rec = EpisodeVideo(ep, out, size=(96, 72), progress=False)

    class Boom(Exception):
        pass

    def capture(episode, t):
        EpisodeVideo.capture(rec, episode, t)
        if rec.frames >= 2:
            raise Boom

    rec.capture = capture
    with pytest.raises(Boom):
        try:
            ep.run(video=rec)
        finally:
            rec.close()
    assert not list(tmp_path.iterdir())


def test_episode_video_mp4v_when_asked(tmp_path):
    ep = _arena_episode(strategy="border", query_range=50.0, end_time=402.0)
    rec = EpisodeVideo(ep, tmp_path / "v.mp4", fps=5, speedup=5.0, size=(96, 72), progress=False, codec="mp4v")
    try:
        ep.run(video=rec)
    finally:
        rec.close()
    frames, meta = read_video(tmp_path / "v.mp4")
    assert rec.codec == "mp4v" and meta["codec"] == "mpeg4" and len(frames) == rec.frames >= 2


def test_side_by_side_holds_the_shorter_video_on_its_last_frame(tmp_path):
    from simulation.render.video import read_frames, side_by_side

    paths = []
    for n, colour in ((3, (200, 0, 0)), (5, (0, 0, 200))):
        with VideoWriter(tmp_path / f"{n}.mp4", 5, (32, 16)) as w:
            for k in range(n):
                frame = np.zeros((16, 32, 3), np.uint8)
                frame[:, :] = colour
                frame[:, : 4 * (k + 1)] = 255  # a white bar that grows frame by frame
                w.write(frame)
        paths.append(tmp_path / f"{n}.mp4")
    out = side_by_side(paths, tmp_path / "both.mp4", fps=5)
    frames = list(read_frames(tmp_path / "both.mp4"))
    assert out.frames == len(frames) == 5 and frames[0].shape == (16, 64, 3)
    left_bar = [int((f[8, :32, 1] > 200).sum()) for f in frames]  # white columns in the left half
    right_bar = [int((f[8, 32:, 1] > 200).sum()) for f in frames]
    assert right_bar == sorted(right_bar) and right_bar[-1] > right_bar[0]
    assert left_bar[2] == left_bar[3] == left_bar[4] > left_bar[0]  # held after its third frame
    assert frames[-1][8, 20, 0] > 150 and frames[-1][8, 52, 2] > 150  # red left, blue right
