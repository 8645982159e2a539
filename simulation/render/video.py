"""``VideoWriter``: RGB frames to an MP4 file, written under a temporary name and renamed at close.

Codec ``h264`` (H.264, ``yuv420p``, plays in browsers) through ``imageio-ffmpeg``, whose wheel
ships its own ffmpeg; ``mp4v`` (MPEG-4 Part 2) through OpenCV when imageio-ffmpeg is missing or
when asked for. Frames of odd width or height are padded by one replicated column or row, so the
encoded size is even (``yuv420p`` needs it); 640 x 480 views are multiples of 16 already.
"""
from __future__ import annotations

import importlib.util
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import cv2
import numpy as np

CODECS = ("h264", "mp4v")
AUTO = "auto"
#: x264 settings of the H.264 videos: constant quality (CRF, lower is better) and encoder speed.
H264_CRF = 23
H264_PRESET = "veryfast"


def h264_available() -> bool:
    """Whether imageio-ffmpeg (and so H.264 encoding) is installed."""
    return importlib.util.find_spec("imageio_ffmpeg") is not None


def even_size(size) -> tuple[int, int]:
    """(width, height) rounded up to even numbers of pixels."""
    w, h = int(size[0]), int(size[1])
    return w + (w % 2), h + (h % 2)


def progress_bar(enabled: bool, total=None, desc: str = "video", unit: str = "frame"):
    """A tqdm bar on stderr, or None when not ``enabled``."""
    if not enabled:
        return None
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, unit=unit, file=sys.stderr, leave=False)


class VideoWriter:
    """MP4 of RGB uint8 frames of ``size`` = (width, height) px at ``fps`` frames/s.

    codec: 'h264', 'mp4v', or 'auto' (h264 when imageio-ffmpeg is installed, else mp4v); the one
    used is ``codec``, the encoded (even) size ``frame_size``. Frames go to a hidden part file
    beside ``path``; ``close()`` renames it into place, ``abort()`` (or leaving a ``with`` block
    on an exception) deletes it. A missing folder is created; an unwritable place, a bad size or
    an unavailable codec raise a one-line ``ValueError``.
    """

    def __init__(self, path: str | Path, fps: float, size: tuple[int, int], codec: str = AUTO):
        self.path = Path(path)
        self.fps = float(fps)
        self.size = (int(size[0]), int(size[1]))
        if not (self.fps > 0 and self.size[0] > 0 and self.size[1] > 0):
            raise ValueError(f"{self.path}: video needs fps > 0 and a positive size, got {fps}, {size}")
        if self.path.suffix.lower() != ".mp4":
            raise ValueError(f"{self.path}: video file name must end in .mp4")
        if codec == AUTO:
            codec = "h264" if h264_available() else "mp4v"
        elif codec not in CODECS:
            raise ValueError(f"video codec: expected {', '.join(CODECS)} or {AUTO}, got {codec!r}")
        elif codec == "h264" and not h264_available():
            raise ValueError("video codec h264 needs imageio-ffmpeg (pip install imageio-ffmpeg)")
        self.codec = codec
        self.frame_size = even_size(self.size)
        if self.path.is_dir():
            raise ValueError(f"{self.path}: is a folder, not a video file")
        self._tmp = self.path.parent / f".{self.path.stem}.{os.getpid()}.part.mp4"
        try:  # the part file now: an encoder would only find out later
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self._tmp.open("wb").close()
        except OSError as exc:
            raise ValueError(f"{self.path}: cannot write a video there ({exc.strerror or exc})") from None
        self._sink = self._open_h264() if codec == "h264" else self._open_mp4v()
        self.frames = 0

    # ------------------------------------------------------------------ encoders
    def _open_h264(self):
        import imageio_ffmpeg

        w, h = self.frame_size
        cmd = [imageio_ffmpeg.get_ffmpeg_exe(), "-y", "-hide_banner", "-loglevel", "error", "-nostdin",
               "-f", "rawvideo", "-pix_fmt", "rgb24", "-s", f"{w}x{h}", "-r", f"{self.fps:g}", "-i", "pipe:0",
               "-an", "-c:v", "libx264", "-pix_fmt", "yuv420p", "-crf", str(H264_CRF), "-preset", H264_PRESET,
               "-movflags", "+faststart", "-f", "mp4", str(self._tmp)]
        self._log = tempfile.TemporaryFile()  # ffmpeg's error lines, read if it fails
        try:
            return subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.DEVNULL, stderr=self._log)
        except OSError as exc:
            self._log.close()
            self._tmp.unlink(missing_ok=True)
            raise ValueError(f"{self.path}: cannot start ffmpeg ({exc.strerror or exc})") from None

    def _ffmpeg_error(self, proc) -> str:
        """The last line ffmpeg wrote to stderr (or its exit status)."""
        self._log.seek(0)
        lines = [ln.strip() for ln in self._log.read().decode(errors="replace").splitlines() if ln.strip()]
        return lines[-1] if lines else f"exit status {proc.returncode}"

    def _open_mp4v(self):
        cv = cv2.VideoWriter(str(self._tmp), cv2.VideoWriter_fourcc(*"mp4v"), self.fps, self.frame_size)
        if not cv.isOpened():
            cv.release()
            self._tmp.unlink(missing_ok=True)
            raise ValueError(f"{self.path}: OpenCV cannot write an mp4v video there")
        return cv

    def _finish(self, keep: bool) -> None:
        """Stop the encoder: let it finish the file (``keep``) or kill it. ValueError if it failed."""
        sink, self._sink = self._sink, None
        if sink is None:
            return
        if self.codec == "mp4v":
            sink.release()
            return
        try:
            if not keep:
                sink.kill()
            try:
                sink.stdin.close()
            except OSError:  # ffmpeg is gone; its exit status says why
                pass
            sink.wait()
            if keep and sink.returncode != 0:
                raise ValueError(f"{self.path}: ffmpeg failed ({self._ffmpeg_error(sink)})")
        finally:
            self._log.close()

    # ------------------------------------------------------------------ frames
    def write(self, rgb: np.ndarray) -> None:
        """Append one (height, width, 3) uint8 RGB frame."""
        if self._sink is None:
            raise ValueError(f"{self.path}: video already closed")
        w, h = self.size
        if rgb.shape != (h, w, 3) or rgb.dtype != np.uint8:
            raise ValueError(f"frame of shape {rgb.shape} {rgb.dtype}; expected {(h, w, 3)} uint8")
        fw, fh = self.frame_size
        if (fw, fh) != (w, h):
            rgb = cv2.copyMakeBorder(rgb, 0, fh - h, 0, fw - w, cv2.BORDER_REPLICATE)
        if self.codec == "h264":
            try:
                self._sink.stdin.write(np.ascontiguousarray(rgb).data)
            except OSError:  # ffmpeg exited: a full disk, a removed folder, ...
                self._sink.wait()
                raise ValueError(f"{self.path}: ffmpeg stopped writing the video "
                                 f"({self._ffmpeg_error(self._sink)})") from None
        else:
            self._sink.write(cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR))
        self.frames += 1

    def close(self) -> Path:
        """Finish the file and move it to ``path``; returns ``path``."""
        if self._sink is None:
            return self.path
        try:
            self._finish(keep=self.frames > 0)
            if self.frames == 0:
                raise ValueError(f"{self.path}: no frames were written")
            if not self._tmp.is_file() or self._tmp.stat().st_size == 0:
                raise ValueError(f"{self.path}: the {self.codec} encoder wrote no file")
        except BaseException:
            self._tmp.unlink(missing_ok=True)
            raise
        os.replace(self._tmp, self.path)
        return self.path

    def abort(self) -> None:
        """Drop the partial file."""
        self._finish(keep=False)
        self._tmp.unlink(missing_ok=True)

    def __enter__(self):
        return self

    def __exit__(self, exc_type, exc, tb):
        if exc_type is None:
            self.close()
        else:
            self.abort()


def read_frames(path: str | Path):
    """Yield the (height, width, 3) uint8 RGB frames of an MP4 (through imageio-ffmpeg's ffmpeg
    when installed, else OpenCV)."""
    path = Path(path)
    if h264_available():
        import imageio_ffmpeg

        reader = imageio_ffmpeg.read_frames(str(path))
        meta = next(reader)
        w, h = meta["size"]
        for buf in reader:
            yield np.frombuffer(buf, np.uint8).reshape(h, w, 3)
        return
    cap = cv2.VideoCapture(str(path))
    try:
        while True:
            ok, bgr = cap.read()
            if not ok:
                return
            yield cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)
    finally:
        cap.release()


def side_by_side(paths, out: str | Path, fps: float, codec: str = AUTO) -> VideoWriter:
    """One video of ``paths``' videos next to each other, left to right, frame by frame; a video that
    ends first holds its last frame. Returns the closed writer (its ``codec``, ``frames``)."""
    readers = [read_frames(p) for p in paths]
    current = [next(r, None) for r in readers]
    if any(f is None for f in current):
        raise ValueError(f"side by side: {paths[[f is None for f in current].index(True)]} has no frames")
    h = max(f.shape[0] for f in current)
    w = sum(f.shape[1] for f in current)
    with VideoWriter(out, fps, (w, h), codec) as writer:
        while True:
            row = [np.pad(f, ((0, h - f.shape[0]), (0, 0), (0, 0))) for f in current]
            writer.write(np.ascontiguousarray(np.hstack(row)))
            nxt = [next(r, None) for r in readers]
            if all(f is None for f in nxt):
                break
            current = [c if n is None else n for c, n in zip(current, nxt)]
    return writer
