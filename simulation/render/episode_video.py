"""``EpisodeVideo``: the recorder an episode calls every control step, and the episode it reads.

``EpisodeLike`` names everything the recorder reads of an episode (``experiments.episode.Episode``
is one); nothing else is looked up.
"""
from __future__ import annotations

import math
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Protocol, runtime_checkable

import numpy as np

from simulation.render import overlay
from simulation.render.scene import VIEWS, SceneRenderer, parse_views
from simulation.render.video import AUTO, VideoWriter, progress_bar

if TYPE_CHECKING:
    from simulation.environment import Environment
    from simulation.fire import FireField
    from simulation.world import RobotWorld

#: Default fire-time seconds per video second: a ~500 s episode makes a ~35 s video.
EPISODE_SPEEDUP = 15.0


class RoadmapLike(Protocol):
    nodes: np.ndarray  #: (N, 2) milestones, m
    edges: np.ndarray  #: (E, 2) node indices


class MessageCountsLike(Protocol):
    sent: int  #: transmissions so far


class NetworkLike(Protocol):
    """A ``network.simulator.SensorNetwork``: mote states at fire time t and message counts."""

    counts: MessageCountsLike

    def mote_states(self, t: float) -> np.ndarray:
        """(M,) states at t s: indices into ``EpisodeLike.mote_state_names``."""


class RunSettings(Protocol):
    strategy: str  #: the strategy's name, shown in the caption
    query_range: float  #: m (inf: global query)
    safety_threshold: float  #: degC at the robot's base; drawn as the contour of the fire


class ConfigLike(Protocol):
    run: RunSettings  #: ``RunConfig.run``


@runtime_checkable
class EpisodeLike(Protocol):
    """What ``EpisodeVideo`` reads of an episode (units m, s, degC)."""

    world: RobotWorld  #: the robot's MuJoCo world (pose, sensor ring, robot's mote position)
    env: Environment  #: the arena (``bounds`` m)
    fire: FireField  #: the fire replayed at fire time t
    roadmap: RoadmapLike  #: drawn faintly on the floor
    motes: np.ndarray  #: (M, 2) mote positions, m
    network: NetworkLike | None  #: None for a run without a network (on-board sensing only)
    mote_state_names: Sequence[str]  #: the name of each value of ``network.mote_states(t)`` (keys of ``overlay.MOTE_RGBA``)
    path: np.ndarray  #: (K, 2) the current path, m
    cfg: ConfigLike  #: the run's configuration
    base_temp: float  #: degC at the robot's base at the last control step (NaN before the first)

    def query_tree(self) -> np.ndarray:
        """(E, 2, 2) m: each mote in the latest query's tree and its parent's position (the
        robot's mote for the root's children); (0, 2, 2) without a network or a query."""


class EpisodeVideo:
    """Recorder of an ``EpisodeLike``: ``capture(episode, t)`` every control step (t = fire
    time, s), ``close()`` at the end (a run that failed leaves no file).

    One frame every ``speedup / fps`` s of fire time: the fire's temperature on the floor (fire
    colours above ``overlay.FIRE_VISIBLE_C``, the contour of ``cfg.run.safety_threshold`` in
    cyan), the roadmap faintly and the current path strongly, motes coloured by state (answering
    green, border yellow, silent blue, dead black, outside the query grey), the current query
    tree (child -> parent), the robot's sensor ring coloured by temperature; views 'both'
    (overview and chase side by side), 'overview' or 'chase', each ``size`` = (w, h) px; a caption
    with fire time, strategy, range, messages so far and the robot's temperature. ``samples``:
    multisampling (0 = off, fastest in software; None keeps the model's 4x). ``codec``: as
    ``VideoWriter``'s; the one used is ``codec``. Progress bar on stderr (default: when it is a
    terminal). ``path`` None: no file, frames only through ``render_frame``.
    """

    def __init__(self, episode: EpisodeLike, path, fps: float = 15.0, speedup: float = EPISODE_SPEEDUP,
                 size=(640, 480), views="both", progress: bool | None = None, samples: int | None = 0,
                 codec: str = AUTO):
        if not (fps > 0 and speedup > 0):
            raise ValueError(f"video fps and speedup must be positive, got {fps}, {speedup}")
        self.views = parse_views(views)
        for v in self.views:
            if v not in VIEWS:
                raise ValueError(f"video views: expected 'both', 'overview' or 'chase', got {views!r}")
        self.period = float(speedup) / float(fps)
        self.threshold_c = float(episode.cfg.run.safety_threshold)
        self.renderer = SceneRenderer(episode.world.physics.model.ptr, size, self.views, max_geom=8000,
                                      samples=samples)
        self.writer = None
        try:
            if path is not None:
                self.writer = VideoWriter(path, fps, (len(self.views) * self.renderer.width, self.renderer.height),
                                          codec)
        except BaseException:
            self.renderer.close()
            raise
        self.state_names = tuple(episode.mote_state_names)
        if episode.network is not None:
            overlay.mote_rgba([], self.state_names)  # every state the network names has a colour
        bounds = episode.env.bounds
        self.scale = overlay.marker_scale(bounds)
        self.floor = overlay.FloorPicture(bounds)
        self.floor.draw_roadmap(episode.roadmap.nodes, episode.roadmap.edges)
        self.lw = max(1.0, self.renderer.height / 200.0)
        self.mote_r = max(0.03, 0.005 * self.scale)
        self._next = None
        self._states_seen: set[int] = set()  # the legend lists the mote states shown so far
        self.frames = 0
        self._bar = progress_bar(sys.stderr.isatty() if progress is None else progress)

    @property
    def path(self) -> Path | None:
        return None if self.writer is None else self.writer.path

    @property
    def codec(self) -> str | None:
        """The video's codec: 'h264' or 'mp4v' (None without a file)."""
        return None if self.writer is None else self.writer.codec

    def capture(self, episode: EpisodeLike, t: float) -> None:
        """Render a frame if fire time ``t`` (s) has reached the next frame time."""
        if self._next is None:
            self._next = float(t)
        if t + 1e-9 < self._next:
            return
        while self._next <= t + 1e-9:
            self._next += self.period
        frame = self.render_frame(episode, t)
        if self.writer is not None:
            self.writer.write(frame)
        self.frames += 1
        if self._bar is not None:
            self._bar.update(1)

    def _decorate(self, ep: EpisodeLike, t: float, states):
        """The scene decorator of one frame: path, query tree, motes, sensor ring, robot marker."""
        ov, world = overlay, ep.world
        motes = np.asarray(ep.motes, dtype=float).reshape(-1, 2)
        tree = ep.query_tree()
        mote_rgba = ov.mote_rgba(states, self.state_names) if states is not None else [ov.ONBOARD_MOTE_RGBA] * len(motes)
        r, lw, scale = self.mote_r, self.lw, self.scale
        path = np.asarray(ep.path, dtype=float).reshape(-1, 2)
        ring = world.ring_positions()
        ring_t = ep.fire.sample(ring, self._fire_t(ep, t), clamp=True)
        ring_rgb = np.where((ring_t < ov.FIRE_VISIBLE_C)[:, None], 0.85, ov.fire_colours(ring_t) / 255.0)
        x, y, yaw = world.pose()

        def decorate(scene, k):
            if len(path) >= 2:
                ov.add_polyline(scene, path, 0.05, ov.PATH_RGBA, 2 * lw + 1)
            if len(tree):  # child -> parent
                z = np.full(len(tree), r)
                ov.add_segments(scene, np.column_stack([tree[:, 0], z]), np.column_stack([tree[:, 1], z]),
                                ov.TREE_RGBA, lw)
            for m, rgba in zip(motes, mote_rgba):  # flat discs: they never hide the robot in the chase view
                ov.add_disc(scene, (m[0], m[1], 0.5 * r), r, 0.5 * r, rgba)
            for p, c in zip(ring, ring_rgb):
                ov.add_sphere(scene, (p[0], p[1], 0.3), 0.05, (*c, 1.0))
            if self.views[k] == "overview":
                ring_c = np.column_stack([ring, np.full(len(ring), 0.05)])
                ov.add_segments(scene, ring_c, np.roll(ring_c, -1, axis=0), (1.0, 0.6, 0.2, 1.0), lw)
                ov.add_disc(scene, (x, y, 0.02), 0.008 * scale, 0.01, (1.0, 1.0, 1.0, 0.95))
                tip = (x + 0.025 * scale * math.cos(yaw), y + 0.025 * scale * math.sin(yaw), 0.06)
                ov.add_segments(scene, [(x, y, 0.06)], [tip], (1.0, 1.0, 1.0, 1.0), lw + 1)

        return decorate

    @staticmethod
    def _fire_t(ep: EpisodeLike, t: float) -> float:
        return min(max(float(t), 0.0), float(ep.fire.t_end))

    def render_frame(self, ep: EpisodeLike, t: float) -> np.ndarray:
        """One (h, n_views * w, 3) uint8 RGB frame of episode ``ep`` at fire time t (s)."""
        net = ep.network
        states = net.mote_states(t) if net is not None else None
        picture = self.floor.with_fire(ep.fire, self._fire_t(ep, t), self.threshold_c)
        img = self.renderer.render(ep.world.physics.data.ptr, self._decorate(ep, t, states), self.floor, picture)
        run = ep.cfg.run
        if net is None:
            rng_s = "on-board only"
        else:
            rng_s = "global" if math.isinf(run.query_range) else f"range {run.query_range:g} m"
        sent = int(net.counts.sent) if net is not None else 0
        temp_s = f"{ep.base_temp:5.1f} degC" if math.isfinite(ep.base_temp) else "  -  "
        overlay.put_caption(img, [f"fire time {t:6.1f} s   {run.strategy}, {rng_s}",
                                  f"messages {sent:,}   robot {temp_s}"])
        if states is not None:
            self._states_seen.update(np.unique(states).tolist())
            overlay.put_legend(img, overlay.legend_items(self._states_seen, self.state_names),
                               (8, int(img.shape[0] * 0.72)))
        return img

    def close(self) -> None:
        """Finish the video; if an exception is propagating (a failed run), delete it instead."""
        if self._bar is not None:
            self._bar.close()
            self._bar = None
        try:
            if self.writer is None:
                pass
            elif sys.exc_info()[0] is not None or self.frames == 0:
                self.writer.abort()
            else:
                self.writer.close()
        finally:
            self.renderer.close()
