"""One navigation episode of the paper's experiment, in simulated time.

The robot sets off at ``run.start_time`` of fire time. Each control period (``run.control_dt``,
a whole number of ``run.physics_dt`` MuJoCo steps) is one ``Episode.step``, in this order (the
shape of ``dm_control``'s ``control.Environment.step``):

1. ``sense``: the temperature at the robot's base (for safety) and, every ``run.onboard_period``,
   the 16 ring sensors; the trajectory and the running figures are updated.
2. ``check_end``: at the goal, when the base reaches ``run.robot_limit_c`` (the robot is
   destroyed), at ``run.end_time``, or after ``run.stall_timeout`` s without 0.5 m of progress
   toward the goal, the episode is over.
3. ``receive``: the sensor network is advanced to now (queries go out on schedule, data arrive
   with radio delays); deliveries queue in the controller's ``MessageInbox`` and become readings
   of the ``RobotView`` once processed.
4. ``replan_if_due``: every ``run.replan_period`` (the data period), and after a quarter of it
   when news came in (a mote heard for the first time, a reading that crossed the safety
   threshold, the ring meeting danger), the planner reweights the roadmap with everything known
   and replans from the robot's current position. With no path the robot holds and retries.
5. ``control``: the tracking controller's twist goes to the wheels through ``drive`` (zero
   while the plan says wait).
6. ``step_physics``: MuJoCo advances one control period.

Something else can drive the robot in place of the planner and tracker (``experiments.gym``
does): call ``sense``, ``check_end`` and ``receive``, then ``drive(v, omega)`` and
``step_physics``, each control period.

Strategies (``run.strategy``): ``onboard`` (the ring alone), ``spatiotemporal`` and ``border``
(the ring plus the network's queries), and two references that split each failure into its
cause: ``ideal`` (the paper's planner fed the true field at every mote site at each replan, no
network) and ``oracle`` (``planning.oracle``: the true field in space and time, waiting allowed;
the robot drives to the plan's next waiting point and holds there until the plan says go).

Policies (``run.policy``, ``planning.policies``): how the robot plans on what it knows: ``paper``
(the paper's planner), ``wait`` and ``predictive``; the planner gets each mote's reading time
too (``update_motes(temps, status, times=...)``) when its ``update_motes`` takes ``times``, and
the time each mote was last known alive (``heard=``: a reading or a liveness listing) when it
takes ``heard``. Time
the plan holds the robot (a timed plan's waits) is counted in ``wait_s`` and does not count
toward ``run.stall_timeout``.

Why a run ended (``EpisodeResult.cause``, see ``CAUSES``): every replan records the chosen
route's estimated peak (what the planner believed) and its true peak (the true field along the
route at the times the robot would pass at its top speed); the route being driven when the base
first reached the safety threshold decides between ``believed_safe`` and ``knowingly_hot``, and a
run with no safe route on the true field at all (``experiments.bound``) is ``no_safe_route``.

``run_episode(cfg)`` returns the ``EpisodeResult`` as a JSON-able dict; the full config is in it,
so ``RunConfig.from_dict(result["config"])`` reproduces the run. With ``run.robots`` > 1 it runs the
robots as an ``experiments.team.Team`` (one ``Episode`` per robot on shared parts).

What a video or a user may read off a running ``Episode``: ``cfg``, ``env``, ``fire``,
``world``, ``roadmap``, ``motes`` ((M, 2) m), ``network`` (None for on-board only),
``mote_state_names`` (the name of each value of ``network.mote_states(t)``), ``query_tree()``
(the latest query's tree as (E, 2, 2) m child -> parent segments), ``view``, ``planner``,
``plan`` (the last ``PlanResult``), ``path`` ((K, 2) m, the path being tracked), ``base_temp``
(degC at the robot's base), ``t`` (fire time, s). ``simulation.render.EpisodeLike`` is that
interface as the episode video reads it.
"""
from __future__ import annotations

import dataclasses
import inspect
import math
import sys
import time
from pathlib import Path

import numpy as np

from experiments.bound import route_existed
from experiments.config import NETWORK_STRATEGIES, RunConfig
from experiments.inbox import MessageInbox
from experiments.jsonio import dumps
from simulation.files import write_atomic
from simulation.polyline import Polyline
from simulation.world import PhysicsInstability

#: Seed-stream index of each component (children of SeedSequence(run.seed)).
STREAM_NETWORK = 0
#: Why a run ended, in the order they are decided: it succeeded; no safe route existed on the true
#: field (the oracle found none, so no strategy could succeed); it met the heat on a route its
#: planner believed safe (estimated peak below the threshold, true peak at or above); it met the
#: heat on a route its planner knew was hot (estimated peak at or above the threshold); it stayed
#: safe but stopped making progress with a path; it stayed safe but had no path.
CAUSES = ("success", "no_safe_route", "believed_safe", "knowingly_hot", "stalled", "no_path")
#: Spacing (m) of the points at which a route's true peak is read.
PEAK_SPACING_M = 0.5
#: Progress toward the goal (m) that resets the stall clock.
PROGRESS_M = 0.5
TRAJECTORY_COLUMNS = ("t", "x", "y", "yaw", "temperature")


class Timer:
    """Wall-clock seconds spent per named part of the loop: ``with timer("physics"): ...``."""

    PARTS = ("physics", "fire", "network", "planning", "control")

    def __init__(self):
        self.seconds = dict.fromkeys(self.PARTS, 0.0)

    def __call__(self, part: str) -> "_Span":
        return _Span(self.seconds, part)


class _Span:
    """One timed stretch of a ``Timer`` part (a plain context manager: cheap at 20 Hz x 5 parts)."""

    __slots__ = ("seconds", "part", "t0")

    def __init__(self, seconds: dict, part: str):
        self.seconds, self.part = seconds, part

    def __enter__(self):
        self.t0 = time.perf_counter()

    def __exit__(self, *exc):
        self.seconds[self.part] += time.perf_counter() - self.t0
        return False


@dataclasses.dataclass
class EpisodeResult:
    """What one run measured (units in the names: s, m, degC). ``to_dict`` is its JSON form."""

    status: str  # "ok", or "failed" when the simulation itself broke (see ``error``)
    error: str | None
    reached: bool  # within run.goal_tolerance of the goal before run.end_time
    safe: bool  # the base temperature stayed below run.safety_threshold at every control step
    success: bool  # reached and safe
    end_reason: str  # reached_goal, destroyed, end_of_fire, stall_timeout, no_path_timeout, physics_instability
    cause: str  # one of CAUSES
    safe_route_existed: bool | None  # the no-margin oracle's verdict from the start (None: not asked)
    oracle_arrival_s: float | None  # its earliest safe arrival, s after the start (inf: none)
    travel_time_s: float
    path_length_m: float
    max_temperature_c: float
    time_above_threshold_s: float
    messages_sent: int  # all radio transmissions (energy)
    messages_passed: int  # the paper's metric: messages passed toward the robot
    messages: dict  # the network's counts by kind
    messages_delivered: int  # data messages handed to the controller
    controller_busy_s: float
    replans: int
    no_path_replans: int
    no_path_reason: str | None
    contacts: int  # control steps with a robot-obstacle contact
    min_goal_distance_m: float
    first_unsafe_s: float | None  # s after the start when the base first reached the threshold
    first_unsafe_estimated_peak_c: float | None  # the route then driven: its estimated peak
    first_unsafe_true_peak_c: float | None  # ... and its true peak
    replans_believed_safe_were_not: int  # replans whose route was estimated safe but truly hot
    wait_s: float  # s the plan held the robot (the waits of timed plans)
    answers: dict | None  # answers meant for the robot vs delivered, and their age (network.simulator.answer_stats)
    energy: dict | None  # per-mote energy (J) and network lifetime (network.simulator.energy)
    config: dict

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


#: The fields of every result, in their documented order.
RESULT_FIELDS = tuple(f.name for f in dataclasses.fields(EpisodeResult))


@dataclasses.dataclass
class _Progress:
    """The loop's running state and accumulators (fire time t in s)."""

    t: float
    next_ring: float  # fire time of the next ring reading
    best_t: float  # fire time of the last 0.5 m of progress toward the goal
    best_dist: float = math.inf
    last_replan: float = -math.inf
    urgent: bool = False  # news since the last replan: replan after a quarter period
    ring_was_hot: bool = False
    n_queries: int = 0  # queries the view has been told of
    ring: tuple | None = None  # (positions (16, 2) m, temps (16,) degC) read this step, if any
    route_peaks: tuple = (math.nan, math.nan)  # (estimated, true) peak of the route being driven, degC
    first_unsafe: tuple | None = None  # (t, estimated, true, plan found) when the base first got hot
    max_temp: float = -math.inf
    above_s: float = 0.0
    path_len: float = 0.0
    replans: int = 0
    no_path: int = 0
    contacts: int = 0
    min_goal_dist: float = math.inf
    wait_s: float = 0.0


class Episode:
    """The parts of one run, wired together; ``run()`` executes it, ``step()`` one control period."""

    def __init__(self, cfg: RunConfig, fire=None, bound: bool = True, roadmap=None, parts=None, world=None):
        """``bound``: ask the oracle (cached per set-up) whether a safe route existed at all, for
        the result's ``cause``; False skips it (``safe_route_existed`` is then None). ``roadmap``:
        the ``Roadmap`` of ``cfg``'s environment and ``cfg.roadmap`` built before (a sweep
        worker's memo, ``experiments.study.runner.worker_roadmap``), else it is built here.
        ``parts``: what a robot of a team shares with the others (``experiments.team.SharedParts``:
        its body in the team's world, the collision world, the roadmap, its port into the network).
        ``world``: a fresh ``RobotWorld`` of ``cfg``'s environment at ``run.physics_dt`` (a sweep
        worker's copy of its memo, ``experiments.study.runner.worker_world``), else it is built here."""
        from planning.oracle import SpaceTimeOracle
        from planning.policies import make_planner
        from planning.roadmap import Roadmap
        from simulation.controller import PathTracker
        from simulation.fire.field import fire_for
        from simulation.world import RobotWorld

        cfg.validate()
        self.cfg = cfg
        run = cfg.run
        if run.robots > 1:
            raise ValueError(f"run.robots: an Episode drives one robot; {run.robots} run as an experiments.team.Team "
                             "(run_episode does that)")
        self.env = run.environment()
        self.fire = fire if fire is not None else fire_for(self.env, cfg.fire, progress=False)
        if self.fire.t_end < run.end_time:
            raise ValueError(f"run.end_time: {run.end_time} s is past the fire's end ({self.fire.t_end} s)")
        if parts is None:
            if world is not None and (world.env != self.env or world.timestep != run.physics_dt or world.time != 0.0):
                raise ValueError("world: not a fresh world of the run's environment and physics step")
            self.world = world if world is not None else RobotWorld(self.env, timestep=run.physics_dt)
            self.collision = collision_world(cfg, self.env)
            if roadmap is not None and roadmap.config != cfg.roadmap:
                raise ValueError("roadmap: built with another roadmap config than the run's")
            self.roadmap = roadmap if roadmap is not None else Roadmap.build(self.collision, cfg.roadmap)
        else:
            self.world, self.collision, self.roadmap = parts.body, parts.collision, parts.roadmap
        self.motes = self.env.mote_array()
        if run.strategy == "oracle":
            self.planner = SpaceTimeOracle(self.fire, self.collision, self.env.goal, cfg.oracle, t_start=run.start_time)
        else:
            ignition = (*self.env.ignition, 0.0) if cfg.policy.know_ignition else None
            self.planner = make_planner(run.policy, self.roadmap, self.collision, np.asarray(self.env.goal),
                                        self.motes, cfg.planner, cfg.policy, ignition=ignition)
        accepts = inspect.signature(self.planner.update_motes).parameters
        self._pass_times, self._pass_heard = "times" in accepts, "heard" in accepts
        self.tracker = PathTracker(cfg.controller, self.world.wheel_radius, self.world.wheel_separation)
        self.network = None
        self.view = None
        self.mote_state_names: tuple[str, ...] = ()
        streams = np.random.SeedSequence(run.seed).spawn(1)
        if run.strategy in NETWORK_STRATEGIES:
            from network.robot_view import RobotView
            from network.simulator import MOTE_STATE_NAMES, SensorNetwork

            self.mote_state_names = MOTE_STATE_NAMES

            self.network = parts.network if parts is not None else SensorNetwork(
                self.motes, self.fire.sampler(self.motes), cfg.network, np.random.default_rng(streams[STREAM_NETWORK]),
                t0=run.start_time)
            self.view = RobotView(self.motes, cfg.network)
        self.inbox = MessageInbox(run.message_processing_time, run.start_time)
        self.n_sub = max(1, int(round(run.control_dt / run.physics_dt)))
        self.dt = self.n_sub * run.physics_dt  # s per control step
        self.goal = np.asarray(self.env.goal, dtype=float)
        self._goal_xy = (float(self.goal[0]), float(self.goal[1]))
        self.path = np.zeros((0, 2))
        self.plan = None
        self.base_temp = float("nan")
        self.timer = Timer()
        self.progress = _Progress(t=run.start_time, next_ring=run.start_time, best_t=run.start_time)
        self.end_reason: str | None = None  # set when the episode is over
        self.error: str | None = None
        self._trajectory: list[tuple] = []
        self._replans: list[tuple] = []  # (t, found, estimated peak, true peak) per replan
        self._prev_xy = self.world.pose()[:2]  # (x, y) m as floats
        self.oracle_arrival = None
        if bound:
            from experiments.bound import oracle_arrival

            self.oracle_arrival = oracle_arrival(cfg, self.fire)

    # -- the steps of one control period -----------------------------------------------------
    @property
    def t(self) -> float:
        """Fire time (s)."""
        return self.progress.t

    @property
    def timing(self) -> dict:
        """Wall seconds per part of the loop."""
        return self.timer.seconds

    @property
    def done(self) -> bool:
        return self.end_reason is not None

    def sense(self) -> np.ndarray:
        """Read the base temperature (and the ring when due); update the running figures. -> xy (m)."""
        run, p = self.cfg.run, self.progress
        x, y, yaw = self.world.pose()
        xy = np.array([x, y])
        with self.timer("fire"):
            self.base_temp = self.fire.point(x, y, p.t)
            p.ring = None
            if run.onboard_sensing and p.t >= p.next_ring:
                ring_xy = self.world.ring_positions()
                p.ring = (ring_xy, self.fire.sample(ring_xy, p.t, clamp=True))
                p.next_ring = p.t + run.onboard_period
        px, py = self._prev_xy
        p.path_len += float(np.hypot(x - px, y - py))  # on floats: numpy's hypot, cheaper than on arrays
        self._prev_xy = (x, y)
        p.max_temp = max(p.max_temp, self.base_temp)
        if self.base_temp >= run.safety_threshold:
            p.above_s += self.dt
            if p.first_unsafe is None:
                found = self.plan is not None and self.plan.found
                p.first_unsafe = (p.t, *p.route_peaks, found)
        gx, gy = self._goal_xy
        p.min_goal_dist = min(p.min_goal_dist, float(np.hypot(gx - x, gy - y)))
        self._trajectory.append((p.t, x, y, yaw, self.base_temp))
        return xy

    def check_end(self, xy) -> bool:
        """Whether the episode is over at ``xy`` (m) now; sets ``end_reason``."""
        run, p = self.cfg.run, self.progress
        gx, gy = self._goal_xy
        dist = float(np.hypot(gx - float(xy[0]), gy - float(xy[1])))
        if dist <= run.goal_tolerance:
            self.end_reason = "reached_goal"
        elif self.base_temp >= run.robot_limit_c:
            self.end_reason = "destroyed"
        elif p.t >= run.end_time or p.t + 0.5 * self.dt > self.fire.t_end:  # MuJoCo's clock is a float
            self.end_reason = "end_of_fire"  # sum: at the fire's last frame it may stop just short of it
        elif dist < p.best_dist - PROGRESS_M:
            p.best_dist, p.best_t = dist, p.t
        elif p.t - p.best_t > run.stall_timeout:
            no_path = self.plan is not None and not self.plan.found
            self.end_reason = "no_path_timeout" if no_path else "stall_timeout"
        return self.done

    def receive(self) -> None:
        """Advance the network to now; processed deliveries become the view's readings."""
        if self.network is None:
            return
        p = self.progress
        with self.timer("network"):
            if self.cfg.network.pickup:  # queries name a pick-up point on the route ahead
                self.network.set_route(self.path, self.cfg.run.max_speed)
            self.inbox.put(self.network.advance(p.t, self.world.mote_position()))
            usable = self.inbox.ready(p.t)
            if usable and not p.urgent:
                p.urgent = self._news(usable)
            queries = self.network.queries
            if usable or len(queries) != p.n_queries:
                self.view.update(usable, p.t, queries=queries[p.n_queries:])
                p.n_queries = len(queries)

    def replan_if_due(self, xy) -> None:
        """Feed the ring reading to the planner; replan from ``xy`` (m) when due."""
        run, p = self.cfg.run, self.progress
        with self.timer("planning"):
            if p.ring is not None:
                ring_xy, ring_temps = p.ring
                self.planner.add_onboard(ring_xy, ring_temps, p.t)
                ring_hot = bool(ring_temps.max() >= run.safety_threshold)
                p.urgent |= ring_hot and not p.ring_was_hot  # the ring has just met danger
                p.ring_was_hot = ring_hot
            since = p.t - p.last_replan
            if since >= run.replan_period or self.plan is None or p.urgent and since >= run.replan_period / 4:
                self.replan(xy)

    def replan(self, xy) -> None:
        """Plan from ``xy`` (m) now with everything known; the tracker takes a found path."""
        run, p = self.cfg.run, self.progress
        p.urgent = False
        if self.view is not None:  # statuses age (quiet -> missing) even without new messages
            from network.robot_view import MISSING

            temps, status = self.view.arrays(p.t)  # temps NaN exactly where never heard
            self._update_motes(temps, status == MISSING, self.view.reading_time, self.view.heard_time)
        elif run.strategy == "ideal":  # the true field at every mote site, no network, none missing
            n = len(self.motes)
            self._update_motes(self.fire.sample(self.motes, p.t, clamp=True), np.zeros(n, bool), np.full(n, p.t))
        plan = self.planner.plan(xy, p.t)
        p.replans += 1
        p.last_replan = p.t
        if plan.found and plan.max_temperature >= run.hold_above:
            plan = dataclasses.replace(plan, found=False, reason="every route too hot")
        self.plan = plan
        if plan.found:
            oracle = run.strategy == "oracle"  # its plans carry their true peak
            true_peak = plan.max_temperature if oracle else self.true_peak(plan.path, plan.depart)
            p.route_peaks = (plan.max_temperature, true_peak)
            self.path = plan.path if plan.depart is None else self._timed_path(plan.path)
            self.tracker.set_path(self.path)
        else:
            p.route_peaks = (math.nan, math.nan)
            p.no_path += 1
        self._replans.append((p.t, plan.found, *p.route_peaks))

    def _update_motes(self, temps, missing, times, heard=None) -> None:
        if self._pass_times and self._pass_heard and heard is not None:
            self.planner.update_motes(temps, missing, times=np.array(times, float), heard=np.array(heard, float))
        elif self._pass_times:
            self.planner.update_motes(temps, missing, times=np.array(times, float))
        else:
            self.planner.update_motes(temps, missing)

    def true_peak(self, path, depart=None) -> float:
        """The hottest true temperature (degC) along ``path`` (m) for a robot leaving now at its
        top speed: each point read at the time it would be passed. With ``depart`` (a timed
        plan's fire times, s) it holds at the start until depart[0] and at each repeated waypoint
        until the repeat's depart, read every PEAK_SPACING_M / max_speed s while it holds."""
        v = self.cfg.run.max_speed
        if depart is None:
            along, pts = Polyline(path).resample(PEAK_SPACING_M)
            times = self.t + along / v
        else:
            from planning.policies.schedule import robot_schedule

            pts, times = robot_schedule(np.asarray(path, float).reshape(-1, 2), depart, self.t, v, PEAK_SPACING_M,
                                        end=max(self.cfg.run.end_time, self.t))
        return float(self.fire.sample_along(pts, times).max())

    def _timed_path(self, path: np.ndarray) -> np.ndarray:
        """What the tracker drives of a timed plan: up to its next waiting point; with none left,
        the whole path and the last step from its arrival node onto the goal itself (with the bare
        footprint, as a goal near a wall needs)."""
        head = _to_next_wait(path)
        if len(head) == len(path) and np.hypot(*(self.goal - path[-1])) > 1e-9 \
                and self.collision.segment_free(path[-1], self.goal, self.collision.robot_radius):
            head = np.vstack([path, self.goal])
        return head

    def query_tree(self) -> np.ndarray:
        """(E, 2, 2) m: each mote in the latest query's tree and its parent's position (the
        robot's mote for the root's children); (0, 2, 2) without a network or a query."""
        if self.network is None or not self.network.queries:
            return np.zeros((0, 2, 2))
        from network.simulator import NO_PARENT, ROOT_PARENT

        parents = self.network.parents()
        child = np.flatnonzero(parents != NO_PARENT)
        par = parents[child]
        ends = np.where((par == ROOT_PARENT)[:, None], self.world.mote_position()[None, :], self.motes[np.maximum(par, 0)])
        return np.stack([self.motes[child], ends], axis=1).reshape(-1, 2, 2)

    @property
    def waiting(self) -> bool:
        """Whether the current plan says to wait where the robot is (timed plans only)."""
        plan = self.plan
        return plan is not None and plan.found and plan.depart is not None and plan.depart[0] > self.t + 1e-6

    def control(self) -> None:
        """Wheel speeds from the tracker along the current path (zero while there is none)."""
        with self.timer("control"):
            if self.plan is not None and self.plan.found and not self.waiting:
                v, w = self.tracker.command(self.world.pose(), self.dt)
            else:
                v, w = 0.0, 0.0  # hold position and retry at the next replan
                if self.waiting:  # the plan holds the robot on purpose: not a stall
                    self.progress.wait_s += self.dt
                    self.progress.best_t += self.dt
            self.drive(v, w)

    def drive(self, v: float, omega: float) -> None:
        """Set the wheel servos for the twist (v m/s forward, omega rad/s), as the tracker does:
        its wheel kinematics, with the wheels' acceleration limited over one control period."""
        self.world.set_wheel_speeds(*self.tracker.wheel_speeds(v, omega, self.dt))

    def step_physics(self) -> None:
        """Advance MuJoCo one control period; an unstable simulation ends the episode."""
        p = self.progress
        try:
            with self.timer("physics"):
                self.world.step(self.n_sub)
        except PhysicsInstability as exc:
            self.end_reason, self.error = "physics_instability", str(exc)
            return
        p.contacts += self.world.obstacle_contacts() > 0
        p.t = self.cfg.run.start_time + self.world.time

    def step(self, video=None) -> bool:
        """One control period; ``video`` (optional) gets ``capture(episode, t)`` before physics.
        Returns whether the episode is over."""
        if self.done:
            return True
        xy = self.sense()
        if self.check_end(xy):
            return True
        self.receive()
        self.replan_if_due(xy)
        self.control()
        if video is not None:
            video.capture(self, self.t)
        self.step_physics()
        return self.done

    def _news(self, deliveries) -> bool:
        """Whether any delivery is news: a mote first heard, or one whose reading crossed the
        safety threshold since the robot last heard it (read before ``view.update``)."""
        threshold = self.cfg.run.safety_threshold
        known = self.view.temps
        for d in deliveries:
            before = known[d.mote_id]
            if before != before or (before >= threshold) != (d.temperature >= threshold):  # NaN: first heard
                return True
        return False

    # -- the whole run --------------------------------------------------------------------
    def run(self, video=None, progress: bool = False) -> dict:
        """Execute the episode to its end; returns ``EpisodeResult.to_dict()``."""
        run = self.cfg.run
        wall0 = time.perf_counter()
        bar = None
        if progress:
            from tqdm import tqdm

            bar = tqdm(total=int(run.end_time - run.start_time), unit="sim s", desc="episode (fire time left)",
                       leave=False, file=sys.stderr, mininterval=1.0)
        while not self.step(video):
            if bar is not None and int(self.t - run.start_time) > bar.n:
                bar.update(int(self.t - run.start_time) - bar.n)
        if bar is not None:
            bar.close()
        self.wall_time_s = time.perf_counter() - wall0  # kept out of the result: results are deterministic
        return self.result().to_dict()

    @property
    def trajectory(self) -> np.ndarray:
        """(N, 5) rows of ``TRAJECTORY_COLUMNS``: fire time s, x m, y m, yaw rad, base degC."""
        return np.asarray(self._trajectory, dtype=float).reshape(-1, len(TRAJECTORY_COLUMNS))

    @property
    def replan_log(self) -> np.ndarray:
        """(R, 4) rows per replan: fire time s, found (0/1), estimated and true peak of the route degC."""
        return np.asarray(self._replans, dtype=float).reshape(-1, 4)

    def cause(self) -> str:
        """Why the run ended (one of ``CAUSES``); call when it is over."""
        run, p = self.cfg.run, self.progress
        if self.end_reason == "reached_goal" and p.max_temp < run.safety_threshold:
            return "success"
        if self.oracle_arrival is not None and not route_existed(self.oracle_arrival, run.end_time):
            return "no_safe_route"
        if p.first_unsafe is not None:
            _, estimated, _, found = p.first_unsafe
            return "believed_safe" if found and estimated < run.safety_threshold else "knowingly_hot"
        return "no_path" if self.plan is None or not self.plan.found else "stalled"

    def result(self) -> EpisodeResult:
        run, p = self.cfg.run, self.progress
        reached = self.end_reason == "reached_goal"
        safe = p.max_temp < run.safety_threshold
        counts = self.network.counts.to_dict() if self.network is not None else {"sent": 0, "passed": 0}
        messages = {k: int(v) for k, v in counts.items() if isinstance(v, (int, np.integer))}
        log = self.replan_log
        thr = run.safety_threshold
        fooled = int(((log[:, 1] > 0) & (log[:, 2] < thr) & (log[:, 3] >= thr)).sum())
        unsafe = p.first_unsafe
        arrival = self.oracle_arrival
        return EpisodeResult(
            status="ok" if self.error is None else "failed",
            error=self.error,
            reached=reached,
            safe=bool(safe),
            success=bool(reached and safe),
            end_reason=self.end_reason,
            cause=self.cause(),
            safe_route_existed=None if arrival is None else route_existed(arrival, run.end_time),
            oracle_arrival_s=None if arrival is None else _round(arrival - run.start_time),
            travel_time_s=round(p.t - run.start_time, 6),
            path_length_m=round(p.path_len, 6),
            max_temperature_c=round(p.max_temp, 6),
            time_above_threshold_s=round(p.above_s, 6),
            messages_sent=int(messages.get("sent", 0)),
            messages_passed=int(messages.get("passed", 0)),
            messages=messages,
            messages_delivered=self.inbox.received,
            controller_busy_s=round(self.inbox.busy_s, 6),
            replans=p.replans,
            no_path_replans=p.no_path,
            no_path_reason=None if self.plan is None or self.plan.found else self.plan.reason,
            contacts=p.contacts,
            min_goal_distance_m=round(p.min_goal_dist, 6),
            first_unsafe_s=None if unsafe is None else _round(unsafe[0] - run.start_time),
            first_unsafe_estimated_peak_c=None if unsafe is None else _round(unsafe[1]),
            first_unsafe_true_peak_c=None if unsafe is None else _round(unsafe[2]),
            replans_believed_safe_were_not=fooled,
            wait_s=round(p.wait_s, 6),
            answers=None if self.network is None else self.network.answer_stats(),
            energy=None if self.network is None else self.network.energy(),
            config=self.cfg.to_dict(),
        )


def collision_world(cfg: RunConfig, env):
    """What the planners treat as solid for ``cfg``: ``env``'s obstacles against the robot's
    footprint (from its MJCF) plus ``run.collision_margin``."""
    from planning.collision import CollisionWorld
    from simulation.world import footprint_radius

    return CollisionWorld(env.obstacles, env.bounds, footprint_radius(), cfg.run.collision_margin)


def _round(v: float) -> float:
    """Six decimals for finite values (results stay short and byte-stable); inf and NaN as they are."""
    return round(float(v), 6) if math.isfinite(v) else float(v)


def _to_next_wait(path: np.ndarray) -> np.ndarray:
    """The part of a timed path up to its first waiting point (a waypoint repeated), inclusive."""
    same = np.flatnonzero((np.abs(np.diff(path[1:], axis=0)) < 1e-9).all(axis=1))
    return path if len(same) == 0 else path[:same[0] + 2]


def run_episode(cfg: RunConfig, *, video=None, out_dir=None, progress: bool = False, fire=None,
                keep: dict | None = None, bound: bool = True, video_views: str = "both", roadmap=None,
                world=None) -> dict:
    """Run one episode; write result.json and trajectory.npz to ``out_dir`` if given.

    ``video``: a path for the run's MP4 (the result then names its ``video_codec``), with
    ``video_views`` ('both', 'overview' or 'chase'). ``keep``, if given, receives the finished
    ``Episode`` under ``"episode"`` (for pictures). ``bound``, ``roadmap``, ``world``: see ``Episode``. With
    ``run.robots`` > 1 the run is an ``experiments.team.Team`` (result.json only, no video).
    """
    if cfg.run.robots > 1:
        from experiments.team import run_team

        if video is not None:
            raise ValueError("--video: a video shows one robot (run.robots = 1)")
        result = run_team(cfg, fire=fire, bound=bound, keep=keep)
        if out_dir is not None:
            write_atomic(Path(out_dir) / "result.json", dumps(result, indent=2) + "\n")
        return result
    ep = Episode(cfg, fire=fire, bound=bound, roadmap=roadmap, world=world)
    if keep is not None:
        keep["episode"] = ep
    recorder = None
    if video is not None:
        from simulation.render import EpisodeVideo

        recorder = EpisodeVideo(ep, video, views=video_views, progress=False)  # the episode's bar shows progress
    try:
        result = ep.run(video=recorder, progress=progress)
    finally:
        if recorder is not None:
            recorder.close()
    if recorder is not None:
        result["video_codec"] = recorder.codec
    if out_dir is not None:
        out = Path(out_dir)
        write_atomic(out / "result.json", dumps(result, indent=2) + "\n")
        traj, log = ep.trajectory, ep.replan_log
        series = {n: traj[:, i] for i, n in enumerate(TRAJECTORY_COLUMNS)}
        series.update({f"replan_{n}": log[:, i] for i, n in enumerate(("t", "found", "estimated_peak", "true_peak"))})
        np.savez_compressed(out / "trajectory.npz", **series)
    return result
