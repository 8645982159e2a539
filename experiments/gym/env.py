"""``FireNavEnv``: one navigation episode as a Gymnasium environment (registered as ``FireNav-v0``).

Under it runs the project's own ``experiments.episode.Episode``: the same MuJoCo physics, fire
field, sensor network (queries issued on schedule, radio delays, message costs) and robot view.
The agent takes the place of the planner and tracking controller: every control period
(``run.control_dt`` s) the episode senses, checks for its end and takes in the network's
deliveries, then the agent's twist goes to the wheel servos through ``Episode.drive`` (the
tracker's wheel kinematics and wheel-acceleration limit) and MuJoCo advances.

Action: ``Box(-1, 1, (2,))``: forward speed as a fraction of the speed cap (``run.max_speed``,
at most ``controller.max_speed``) and yaw rate as a fraction of ``controller.max_omega``; held
for ``action_steps`` control periods (default 10: 0.5 s, one ring reading). Observation:
``experiments.gym.observation``. Reward: ``experiments.gym.reward``. ``terminated`` when the
robot reaches the goal (``run.goal_tolerance``) or is destroyed (``run.robot_limit_c``);
``truncated`` at the fire's end (``run.end_time``), after ``run.stall_timeout`` s without 0.5 m
of progress toward the goal, or if the physics became unstable (``info["error"]``).

Configuration: ``config`` is a ``RunConfig``, a dict of its sections (``{"run": {...},
"network": {...}}``, unnamed fields keep their defaults) or a TOML file as ``firenav config
--show`` writes; ``env_id``, ``strategy`` and ``query_range`` set those ``run`` fields on top.
Strategies: ``onboard`` (the ring alone, no network), ``spatiotemporal`` and ``border`` (the
ring plus that query).

``reset(seed=s)`` seeds the environment's generator, which draws each episode's ``run.seed``
(the network's losses and failures), so the same seed gives the same episodes; the fire and the
roadmap are the config's. ``options={"config": {...}}`` overrides config fields for that episode
(e.g. another paper environment: ``{"run": {"env": "4"}}``); the arena's bounds, mote count and
end time must stay as they were (they shape the spaces).
"""
from __future__ import annotations

import math
import os

import gymnasium
import numpy as np
from gymnasium import spaces

from experiments.config import NETWORK_STRATEGIES, RunConfig
from experiments.gym.observation import observation_space, observe
from experiments.gym.reward import RewardWeights, heat_exposure, step_reward
from simulation.world import N_RING

#: Strategies an agent can navigate with (the planner references ``ideal``/``oracle`` plan for it).
GYM_STRATEGIES = ("onboard", *NETWORK_STRATEGIES)
#: End reasons that are the task's own ends (``terminated``); any other end is ``truncated``.
TERMINAL = ("reached_goal", "destroyed")
RENDER_VIEWS = ("overview", "chase", "both")


def make_config(env_id=None, strategy=None, query_range=None, config=None) -> RunConfig:
    """The ``RunConfig`` of the constructor's arguments (see the module docstring)."""
    if config is None:
        cfg = RunConfig.default()
    elif isinstance(config, RunConfig):
        cfg = config
    elif isinstance(config, (str, os.PathLike)):
        cfg = RunConfig.from_toml(config)
    elif isinstance(config, dict):
        cfg = RunConfig.from_dict(config, where="config")
    else:
        raise ValueError(f"config: expected a RunConfig, a dict of sections or a TOML path, got {type(config).__name__}")
    fields = {}
    if env_id is not None:
        fields["env"] = str(env_id)
    if strategy is not None:
        fields["strategy"] = strategy
    if query_range is not None:
        from experiments.config import parse_value

        qr = parse_value(query_range) if isinstance(query_range, str) else query_range
        if isinstance(qr, bool) or not isinstance(qr, (int, float)):
            raise ValueError(f"query_range: expected metres or 'global', got {query_range!r}")
        fields["query_range"] = float(qr)
    if fields:
        cfg = cfg.replace("run", **fields)
    if cfg.run.strategy not in GYM_STRATEGIES:
        raise ValueError(f"strategy: must be one of {', '.join(GYM_STRATEGIES)} for an agent, got {cfg.run.strategy!r}")
    return cfg


class FireNavEnv(gymnasium.Env):
    """See the module docstring. ``render_mode="rgb_array"``: ``render()`` returns the project's
    episode frame (``simulation.render.EpisodeVideo.render_frame``: fire on the floor, motes by
    state, query tree, the ring), ``render_size`` = (w, h) px per view, ``render_view`` one of
    ``RENDER_VIEWS``. ``reward``: a ``RewardWeights`` or a dict of some of its fields."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 2}

    def __init__(self, env_id=None, strategy=None, query_range=None, config=None, action_steps: int = 10,
                 reward=None, render_mode: str | None = None, render_size=(640, 480), render_view: str = "overview"):
        self.config = make_config(env_id, strategy, query_range, config)
        if isinstance(action_steps, bool) or not isinstance(action_steps, (int, np.integer)) or action_steps < 1:
            raise ValueError(f"action_steps: expected a whole number >= 1 of control periods, got {action_steps!r}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode: expected None or one of {self.metadata['render_modes']}, got {render_mode!r}")
        if render_view not in RENDER_VIEWS:
            raise ValueError(f"render_view: expected one of {', '.join(RENDER_VIEWS)}, got {render_view!r}")
        self.action_steps = int(action_steps)
        self.weights = RewardWeights.from_any(reward)
        self.render_mode = render_mode
        self.render_size = tuple(int(s) for s in render_size)
        self.render_view = render_view
        run = self.config.run
        arena = run.environment()
        self._layout = self._layout_of(self.config)
        self.observation_space = observation_space(arena.bounds, len(arena.motes), run.end_time)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
        #: Speed (m/s) and yaw rate (rad/s) of a full action.
        self.max_speed = min(run.max_speed, self.config.controller.max_speed)
        self.max_omega = self.config.controller.max_omega
        control_dt = max(1, round(run.control_dt / run.physics_dt)) * run.physics_dt
        #: Simulated seconds per step.
        self.step_seconds = self.action_steps * control_dt
        self.metadata = {**type(self).metadata, "render_fps": 1.0 / self.step_seconds}  # real time
        self.episode = None
        self._fire = (None, None)  # (cache key, field) of the last episode
        self._video = None
        self._ring = np.zeros(N_RING)
        self._dist = math.nan

    # -- configuration of an episode ----------------------------------------------------------
    @staticmethod
    def _layout_of(cfg: RunConfig):
        env = cfg.run.environment()
        return tuple(float(b) for b in env.bounds), len(env.motes), float(cfg.run.end_time)

    def _episode_config(self, options) -> RunConfig:
        options = dict(options or {})
        overrides = options.pop("config", {}) or {}
        if options:
            raise ValueError(f"reset options: unknown key {sorted(options)[0]!r} (known: config)")
        if not isinstance(overrides, dict) or not all(isinstance(v, dict) for v in overrides.values()):
            raise ValueError("reset options: 'config' must be a dict of sections, e.g. {'run': {'env': '4'}}")
        d = self.config.to_dict()
        for section, fields in overrides.items():
            d.setdefault(section, {}).update(fields)
        if "seed" not in overrides.get("run", {}):
            d["run"]["seed"] = int(self.np_random.integers(0, 2**31 - 1))
        cfg = RunConfig.from_dict(d, where="reset options")
        if cfg.run.strategy not in GYM_STRATEGIES:
            raise ValueError(f"reset options: run.strategy must be one of {', '.join(GYM_STRATEGIES)}")
        if self._layout_of(cfg) != self._layout:
            raise ValueError("reset options: the arena's bounds, mote count and run.end_time must stay as they were "
                             "(they shape the observation space)")
        return cfg

    def _fire_for(self, cfg: RunConfig):
        from simulation.fire.field import cache_key, fire_for

        env = cfg.run.environment()
        key = None if cfg.fire.source else cache_key(env, cfg.fire, cfg.fire.seed)
        if key is None or key != self._fire[0]:
            self._fire = (key, fire_for(env, cfg.fire, progress=False))
        return self._fire[1]

    # -- the Gymnasium API ----------------------------------------------------------------------
    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        from experiments.episode import Episode
        from experiments.study.runner import worker_roadmap

        cfg = self._episode_config(options)
        self._close_video()
        # the roadmap is the same for every reset of one set-up: built once per process
        self.episode = ep = Episode(cfg, fire=self._fire_for(cfg), bound=False, roadmap=worker_roadmap(cfg))
        self._ring = np.zeros(N_RING)
        xy = ep.sense()
        self._take_ring()
        ep.check_end(xy)
        ep.receive()
        self._dist = self._goal_distance()
        info = self._info()
        info["motes_xy"] = np.array(ep.motes, dtype=float)
        return self._observe(), info

    def step(self, action):
        ep = self.episode
        if ep is None:
            raise ValueError("step: call reset() first")
        a = np.asarray(action, dtype=float).reshape(-1)
        if a.shape != (2,) or not np.isfinite(a).all():
            raise ValueError(f"action: expected 2 finite numbers in [-1, 1], got {action!r}")
        a = np.clip(a, -1.0, 1.0)
        v, omega = float(a[0]) * self.max_speed, float(a[1]) * self.max_omega
        run = ep.cfg.run
        was_done = ep.done
        exposure = 0.0
        if not was_done:
            for _ in range(self.action_steps):
                ep.drive(v, omega)
                ep.step_physics()
                if ep.done:  # the physics became unstable
                    break
                xy = ep.sense()
                self._take_ring()
                exposure += heat_exposure(ep.base_temp, ep.dt, run.safety_threshold, run.robot_limit_c)
                if ep.check_end(xy):
                    break
                ep.receive()
        dist = self._goal_distance()
        ended = None if was_done or not ep.done else ep.end_reason
        reward = step_reward(self.weights, self._dist - dist, exposure, ended)
        self._dist = dist
        terminated = ep.end_reason in TERMINAL
        truncated = ep.done and not terminated
        return self._observe(), reward, terminated, truncated, self._info()

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        if self.episode is None:
            raise ValueError("render: call reset() first")
        if self._video is None:
            from simulation.render import EpisodeVideo

            self._video = EpisodeVideo(self.episode, None, size=self.render_size, views=self.render_view,
                                       progress=False)
        return self._video.render_frame(self.episode, self.episode.t)

    def close(self):
        self._close_video()
        self.episode = None

    # -- helpers ------------------------------------------------------------------------------
    def _close_video(self):
        if self._video is not None:
            self._video.close()
            self._video = None

    def _take_ring(self):
        ring = self.episode.progress.ring
        if ring is not None:
            self._ring = np.asarray(ring[1], dtype=float)

    def _goal_distance(self) -> float:
        x, y, _ = self.episode.world.pose()
        return float(math.hypot(self.episode.goal[0] - x, self.episode.goal[1] - y))

    def _observe(self) -> dict:
        return observe(self.episode, self._ring, self.observation_space)

    def _info(self) -> dict:
        ep = self.episode
        net = ep.network
        info = {
            "t": ep.t,
            "base_temp_c": ep.base_temp,
            "distance_m": self._dist,
            "messages_sent": int(net.counts.sent) if net is not None else 0,
            "messages_passed": int(net.counts.passed) if net is not None else 0,
            "end_reason": ep.end_reason,
        }
        if ep.done:
            result = ep.result().to_dict()
            info.update(success=result["success"], error=ep.error, result=result)
        return info
