"""Off-screen rendering of the MuJoCo world to MP4: the robot driving a path, and episode videos.

One job per module:

* ``gl``: the off-screen OpenGL backend (``check_gl``, ``open_gl_context``); imported first, it
  sets ``MUJOCO_GL=egl`` when unset, before MuJoCo is imported;
* ``video``: ``VideoWriter``, H.264 (or mp4v) MP4 files written atomically;
* ``camera``: the GL camera of a rendered view and the floor plane it sees;
* ``scene``: ``SceneRenderer``, views side by side with a picture projected on the floor;
* ``overlay``: what is drawn on top (markers, the fire on the floor, captions, colours);
* ``path_video``: ``render_path_video``, a ``RobotWorld`` filmed driving a path;
* ``episode_video``: ``EpisodeVideo``, the recorder of an episode, and ``EpisodeLike``, what it reads.

Units: m, s, degC; image sizes are (width, height) pixels per view.
"""
from simulation.render.gl import GL_BACKENDS, check_gl, open_gl_context  # noqa: I001 (first: sets MUJOCO_GL)
from simulation.render.video import CODECS, VideoWriter, h264_available
from simulation.render.scene import SceneRenderer
from simulation.render.path_video import render_path_video
from simulation.render.episode_video import EPISODE_SPEEDUP, EpisodeLike, EpisodeVideo

__all__ = ["GL_BACKENDS", "check_gl", "open_gl_context", "CODECS", "VideoWriter", "h264_available",
           "SceneRenderer", "render_path_video", "EPISODE_SPEEDUP", "EpisodeLike", "EpisodeVideo"]
