"""Several robots on one sensor network: ``run.robots`` = K Pioneers in one MuJoCo world.

Each robot is a whole ``experiments.episode.Episode`` (its own start, goal, planner, tracker,
``RobotView``, inbox and figures) built on parts it shares with the others (``SharedParts``): its
body in the team's ``simulation.fleet.FleetWorld`` (the robots collide physically), the collision
world, the roadmap, and a ``NetworkPort`` into the one ``SensorNetwork`` in which its mote is
node ``M + k`` and issues its own queries (``run.query_ranges``, default ``run.query_range``).
``Team.step`` runs each robot's ``sense``, ``check_end``, ``receive`` and ``replan_if_due``, then
sharing, then each robot's ``control``, then one MuJoCo step for all. A robot that is done (at
its goal, destroyed, stalled) stops its wheels and its mote stops querying (it still relays);
the team is done when every robot is.

Robot k sets off ``k * run.depart_interval`` s after ``run.start_time`` (its result's times count
from then); until then its body stands at its start and its mote queries and listens, and its
controller takes in what arrives.

Starts and goals (``team_positions``): ``run.start``/``run.goal`` as 2K numbers, or else robot 0
at the environment's start and goal (or the [x, y] given) and the others spread
``run.robot_spacing`` m apart across the start-goal line (offsets +s, -s, +2s, ...), each
checked free of the obstacles (footprint plus ``run.collision_margin``, FCL) and inside the
arena; an occupied slot is skipped.

Keeping robots apart: priorities. Robot 0 goes first; a robot holds (zero twist) while a robot
of higher priority that is not done is within ``run.yield_distance`` m and in front of it (in
the half-plane ahead of its heading). Head-on, holding is not enough: when such a robot is also
coming at it (the holder lies ahead of it, within its corridor of two footprints plus
``run.collision_margin``), the lower robot steps aside, off that corridor, to the side it already
leans to (else the other side, else 1.5 m back the way it came; FCL-checked with its bare
footprint), holds there and replans once the other has passed (or, backing off, once it is
out of the other's way); and the higher one holds while a robot is in its corridor
within two footprints plus 0.2 m ahead, so it never pushes one out of its way. The roadmap and
the plans ignore the other robots: a robot 2 s away is not where a plan would place it, and
the yield is immediate. What is left (a robot with nowhere to step, robots meeting side-on, a
destroyed robot's body, which the others do not yield to) shows in ``robot_collisions``
(control steps with a MuJoCo contact between two robots' geoms, one of them still running).

Sharing (``run.share = "network"``): every data period (``network.t_p`` s) each robot's mote
sends each other robot what it heard first-hand since it last reached it: per mote its newest
reading (mote id, degC, measurement time, border flag), in share packets along the newest live
tree of the receiver it has joined (``SensorNetwork.share``: real hops, loss and delay, counted
in ``messages.shared``); with no such tree the readings wait for the next period. A shared
reading keeps its original measurement time; the receiving robot's mote hands it on only if it
is newer than what it already handed on for that mote (each one handed on costs
``run.message_processing_time`` like a data message), and the ``RobotView`` keeps the newer of
two readings of one mote, so the reading ages there like one of its own.

Results (``Team.result``): ``robots`` (each robot's result, its ``start``, ``goal``, ``depart_s``,
``robot_collisions``, ``yield_s``, ``shared_packets`` sent, ``shared_readings`` received and
handed to its controller and ``shared_stale`` received but dropped as not newer, without the
config), ``team`` (successes, mean travel time of the successes, messages in total
and per robot, shared packets, robot collisions), and the top-level keys of a one-robot result
for the whole team: success, reached, safe: every robot; travel time: from ``run.start_time``
until the last robot ended; worst figures: the maximum; counts and durations: sums; messages:
the network's totals; end reason, cause and the first-unsafe figures: those of the first robot
that failed (robot 0 if none did). ``answers``: each robot's own (``SensorNetwork.answer_stats``
of its queries), and at the top all robots' pooled; ``energy`` (per-mote energy and network
lifetime, ``SensorNetwork.energy``): once for the team's network at the top, None per robot.
Pick-up points (``network.pickup``) need one robot: a team with them is refused.
"""
from __future__ import annotations

import dataclasses
import math
import time

import numpy as np

from experiments.config import NETWORK_STRATEGIES, RunConfig


@dataclasses.dataclass
class SharedParts:
    """What robot k of a team takes from the team instead of building it (see ``Episode``)."""

    body: object  # its simulation.world.RobotWorld view in the team's FleetWorld
    collision: object
    roadmap: object
    network: object | None  # its NetworkPort, or None without a network


class NetworkPort:
    """Robot ``robot``'s side of the team's ``SensorNetwork``: what an ``Episode`` uses of it.
    It records the readings the robot's mote heard first-hand, for sharing, and hands the
    controller a shared reading only when it is newer than any reading of that mote the robot's
    mote has handed on (an older one would cost controller time and change nothing)."""

    def __init__(self, network, robot: int):
        self.net, self.robot = network, robot
        self.heard: dict[int, tuple] = {}  # mote id -> (id, degC, measurement time s, border), first-hand
        self.first_hand: set[int] = set()  # motes it ever heard from through its own queries
        self._newest: dict[int, float] = {}  # mote id -> newest measurement time handed on (s)
        self.shared_readings = 0  # readings from other robots handed to the controller
        self.shared_stale = 0  # ... and dropped by the robot's mote as not newer

    def advance(self, t: float, robot_xy):
        out = self.net.advance(t, robot_xy, robot=self.robot)
        if not out:
            return out
        keep = []
        newest = self._newest
        for d in out:
            if d.shared_by >= 0:
                if d.reading_time <= newest.get(d.mote_id, -math.inf):
                    self.shared_stale += 1
                    continue
                self.shared_readings += 1
            else:
                self.first_hand.add(d.mote_id)
                old = self.heard.get(d.mote_id)
                if old is None or d.reading_time > old[2]:
                    self.heard[d.mote_id] = (d.mote_id, d.temperature, d.reading_time, d.border)
            newest[d.mote_id] = max(newest.get(d.mote_id, -math.inf), d.reading_time)
            keep.append(d)
        return keep

    @property
    def queries(self):
        return self.net.robot_queries[self.robot]

    @property
    def counts(self):
        return self.net.robot_counts(self.robot)

    def parents(self, query=None):
        return self.net.parents(query if query is not None else self.queries[-1].id)

    def mote_states(self, t):
        return self.net.mote_states(t)

    def answer_stats(self):
        return self.net.answer_stats(self.robot)

    def energy(self) -> None:
        """None: the motes' energy is the team's network's, reported once in ``Team.result``."""


def team_positions(run, env, collision) -> tuple[list[tuple[float, float]], list[tuple[float, float]]]:
    """(starts, goals) of the ``run.robots`` robots, m (see the module docstring)."""
    k = run.robots
    start0 = tuple(run.start[:2]) if run.start else tuple(env.start)
    goal0 = tuple(run.goal[:2]) if run.goal else tuple(env.goal)
    d = np.subtract(goal0, start0)
    n = np.array([-d[1], d[0]]) / max(float(np.hypot(*d)), 1e-9)  # across the start-goal line

    def spread(given, centre, what):
        if len(given) == 2 * k:
            return [(float(given[2 * i]), float(given[2 * i + 1])) for i in range(k)]
        out = [centre]
        x0, y0, x1, y1 = env.bounds
        r = collision.radius
        for j in range(1, 4 * k + 40):
            if len(out) == k:
                break
            off = ((j + 1) // 2) * (1 if j % 2 else -1) * run.robot_spacing
            p = np.asarray(centre) + off * n
            if x0 + r <= p[0] <= x1 - r and y0 + r <= p[1] <= y1 - r and collision.point_free(p):
                out.append((round(float(p[0]), 6), round(float(p[1]), 6)))
        if len(out) < k:
            raise ValueError(f"run.robots: only {len(out)} free {what} positions {run.robot_spacing:g} m apart "
                             f"across the start-goal line; give run.{what} as {2 * k} numbers")
        return out

    return spread(run.start, start0, "start"), spread(run.goal, goal0, "goal")


def _member_config(cfg: RunConfig, start, goal, query_range: float, depart: float) -> RunConfig:
    return cfg.replace("run", start=list(start), goal=list(goal), robots=1, share="none", query_ranges=[],
                       query_range=query_range, start_time=depart, depart_interval=0.0)


class Team:
    """K robots, one world, one network; ``run()`` executes it, ``step()`` one control period."""

    def __init__(self, cfg: RunConfig, fire=None, bound: bool = True):
        from experiments.episode import STREAM_NETWORK, Episode, collision_world
        from planning.roadmap import Roadmap
        from simulation.fire.field import fire_for
        from simulation.fleet import FleetWorld

        cfg.validate()
        self.cfg = cfg
        run = cfg.run
        self.env = run.environment()
        self.fire = fire if fire is not None else fire_for(self.env, cfg.fire, progress=False)
        collision = collision_world(cfg, self.env)
        self.starts, self.goals = team_positions(run, self.env, collision)
        ranges = list(run.query_ranges) or [run.query_range] * run.robots
        departs = [run.start_time + k * run.depart_interval for k in range(run.robots)]
        # one config per robot (each checked: a start or goal in an obstacle is one line)
        member_cfgs = [_member_config(cfg, *sgrd) for sgrd in zip(self.starts, self.goals, ranges, departs)]
        self.world = FleetWorld(self.env, self.starts, self.goals, timestep=run.physics_dt)
        roadmap = Roadmap.build(collision, cfg.roadmap)
        self.network = None
        if run.strategy in NETWORK_STRATEGIES:
            from network.simulator import SensorNetwork

            motes = self.env.mote_array()
            rng = np.random.default_rng(np.random.SeedSequence(run.seed).spawn(1)[STREAM_NETWORK])
            self.network = SensorNetwork(motes, self.fire.sampler(motes), cfg.network, rng, t0=run.start_time,
                                         n_robots=run.robots, query_ranges=ranges)
        self.ports = [NetworkPort(self.network, k) if self.network is not None else None for k in range(run.robots)]
        self.robots: list[Episode] = [
            Episode(mc, fire=self.fire, bound=bound, parts=SharedParts(self.world.bodies[k], collision, roadmap,
                                                                        self.ports[k]))
            for k, mc in enumerate(member_cfgs)]
        for r in self.robots:  # its controller is on from the start, whenever it sets off
            r.inbox.busy_until = run.start_time
        first = self.robots[0]
        self.n_sub, self.dt = first.n_sub, first.dt
        self.sharing = run.share == "network" and self.network is not None and run.robots > 1
        self._outbox = [[{} for _ in range(run.robots)] for _ in range(run.robots)]  # [from][to]: mote -> reading
        self._next_share = run.start_time + cfg.network.t_p
        self.shared_packets = [0] * run.robots  # share packets each robot's mote originated
        self.yield_s = [0.0] * run.robots
        self.robot_collisions = [0] * run.robots  # control steps touching another robot
        self._aside = [None] * run.robots  # the robot it is stepping aside for, while it does
        self.collision = collision
        r = collision.robot_radius
        self._corridor = 2 * r + run.collision_margin  # m: half width of a robot's corridor to keep clear
        self._stop = 2 * r + 0.2  # m: a robot holds with another in its corridor this near ahead
        self.team_collisions = 0  # control steps with any two robots touching
        self._retired = [False] * run.robots
        self._t = run.start_time
        self.end_reason: str | None = None
        self.error: str | None = None

    @property
    def t(self) -> float:
        """Fire time (s)."""
        return self._t

    @property
    def done(self) -> bool:
        return self.end_reason is not None

    def step(self) -> bool:
        """One control period for every robot still running; returns whether the team is done."""
        if self.done:
            return True
        live, waiting = [], []
        for r in self.robots:
            if r.done:
                continue
            r.progress.t = self._t
            if r.cfg.run.start_time > self._t + 1e-9:  # not yet set off: its mote listens
                waiting.append(r)
                continue
            xy = r.sense()
            if not r.check_end(xy):
                live.append((r, xy))
        self._retire_finished()
        if not live and not waiting:
            self.end_reason = "all_done"
            return True
        if self.network is not None:
            for k, r in enumerate(self.robots):
                self.network.place(k, r.world.mote_position())
        for r, _ in live:
            r.receive()
        for r in waiting:
            r.receive()
        if self.sharing:
            self._share()
        for r, xy in live:
            if self._aside[self.robots.index(r)] is not None:  # stepping aside: no replan until it is over
                r.progress.last_replan, r.progress.urgent = r.t, False
            r.replan_if_due(xy)
        poses = [np.array(r.world.pose()) for r in self.robots]
        for r in self.robots:
            if r.done or r in waiting:
                r.drive(0.0, 0.0)
        for r, xy in live:
            k = self.robots.index(r)
            if self._steps_aside(k, poses, xy):
                r.drive(*r.tracker.command(r.world.pose(), self.dt))
                self.yield_s[k] += self.dt
            elif self._must_yield(k, poses):
                self.yield_s[k] += self.dt
                r.drive(0.0, 0.0)
            else:
                r.control()
        self._step_physics(live)
        return self.done

    def _retire_finished(self) -> None:
        for k, r in enumerate(self.robots):
            if r.done and not self._retired[k]:
                self._retired[k] = True
                if self.network is not None:
                    self.network.retire(k)

    def _in_corridor(self, j: int, k: int, poses, reach: float) -> tuple[bool, float]:
        """Whether robot k lies in robot j's corridor within ``reach`` m ahead of it, and its
        signed offset (m, + to j's left) from j's heading line."""
        x, y, yaw = poses[j]
        h = np.array([math.cos(yaw), math.sin(yaw)])
        rel = poses[k][:2] - (x, y)
        along, side = float(rel @ h), float(h[0] * rel[1] - h[1] * rel[0])
        return 0 < along < reach and abs(side) < self._corridor, side

    def _threat(self, k: int, poses):
        """A higher-priority robot coming at robot k head-on within the yield distance, or None."""
        dist = self.cfg.run.yield_distance
        for j in range(k):
            if not self.robots[j].done and self._in_corridor(j, k, poses, dist)[0]:
                return j
        return None

    def _steps_aside(self, k: int, poses, xy) -> bool:
        """Robot k clears the corridor of a higher-priority robot coming at it (True while it
        drives or holds there); when the other has passed it replans."""
        if self.cfg.run.yield_distance <= 0:
            return False
        r = self.robots[k]
        j = self._aside[k]
        if j is not None:
            if not r.tracker.done:
                return True  # on its way aside
            if self.robots[j].done or not self._in_corridor(j, k, poses, self.cfg.run.yield_distance + 1.0)[0]:
                self._aside[k] = None  # out of the other's way (or it is done): go on
                r.replan(xy)
                return False
            # still in the way where it stopped (it backed off): step aside again from here
        j = self._threat(k, poses) if j is None else j
        if j is None:
            return False
        _, side = self._in_corridor(j, k, poses, math.inf)
        yaw = poses[j][2]
        left = np.array([-math.sin(yaw), math.cos(yaw)])
        first = 1.0 if side >= 0 else -1.0
        back = -np.array([math.cos(poses[k][2]), math.sin(poses[k][2])])
        goals = [np.asarray(xy) + sign * (self._corridor + 0.1 - sign * side) * left + 0.5 * back  # just off the
                 for sign in (first, -first)]  # corridor, and back a little: it turns on the spot first
        goals.append(np.asarray(xy) + 1.5 * back)  # else back off along where it came from
        for goal in goals:
            if self.collision.segment_free(xy, goal, self.collision.robot_radius):
                self._aside[k] = j
                r.tracker.set_path(np.array([xy, goal]))
                return True
        return False  # nowhere to go: hold (the yield rule); the other stops short

    @staticmethod
    def _near(j: int, k: int, poses, dist: float) -> bool:
        return float(np.hypot(*(poses[j][:2] - poses[k][:2]))) < dist

    def _must_yield(self, k: int, poses) -> bool:
        """Robot k holds: a higher-priority robot is near ahead of it, or any robot (of lower
        priority, stepping aside) is in its own corridor just ahead."""
        dist = self.cfg.run.yield_distance
        if dist <= 0:
            return False
        x, y, yaw = poses[k]
        ahead = np.array([math.cos(yaw), math.sin(yaw)])
        for j in range(len(self.robots)):
            if j == k or self.robots[j].done:
                continue
            rel = poses[j][:2] - (x, y)
            if j < k and float(np.hypot(*rel)) < dist and float(rel @ ahead) > 0:
                return True
            if j > k and self._in_corridor(k, j, poses, self._stop)[0]:
                return True
        return False

    def _share(self) -> None:
        """Queue what each mote heard first-hand; every data period, send each robot its queue."""
        for i, port in enumerate(self.ports):
            if port.heard:
                for j in range(len(self.robots)):
                    if j != i:
                        box = self._outbox[i][j]
                        for mid, rd in port.heard.items():
                            old = box.get(mid)
                            if old is None or rd[2] > old[2]:
                                box[mid] = rd
                port.heard = {}
        t = self._t
        if t + 1e-9 < self._next_share:
            return
        self._next_share += self.cfg.network.t_p * max(1, math.floor((t - self._next_share) / self.cfg.network.t_p) + 1)
        for i in range(len(self.robots)):
            for j, r in enumerate(self.robots):
                box = self._outbox[i][j]
                if j == i or r.done or not box:
                    continue
                sent = self.network.share(t, i, j, [box[m] for m in sorted(box)])
                if sent:
                    self.shared_packets[i] += sent
                    box.clear()

    def _step_physics(self, live) -> None:
        from simulation.world import PhysicsInstability

        first = self.robots[0]
        try:
            with first.timer("physics"):
                self.world.step(self.n_sub)
        except PhysicsInstability as exc:
            for r, _ in live:
                r.end_reason, r.error = "physics_instability", str(exc)
            self.end_reason, self.error = "physics_instability", str(exc)
            return
        self._t = self.cfg.run.start_time + self.world.time
        pairs = {p for p in self.world.robot_contacts() if not (self.robots[p[0]].done and self.robots[p[1]].done)}
        if pairs:  # two finished robots at rest against each other are not counted
            self.team_collisions += 1
            for k in {k for p in pairs for k in p}:
                self.robot_collisions[k] += 1
        for r, _ in live:
            p = r.progress
            p.contacts += r.world.obstacle_contacts() > 0
            p.t = self._t

    def run(self, progress: bool = False) -> dict:
        """Execute the team's run to its end; returns ``result()``."""
        wall0 = time.perf_counter()
        while not self.step():
            pass
        self._retire_finished()
        self.wall_time_s = time.perf_counter() - wall0
        return self.result()

    def result(self) -> dict:
        """The team's result dict (see the module docstring)."""
        per = []
        for k, r in enumerate(self.robots):
            d = r.result().to_dict()
            del d["config"]
            d.update(robot=k, start=list(self.starts[k]), goal=list(self.goals[k]),
                     depart_s=round(r.cfg.run.start_time - self.cfg.run.start_time, 6),
                     robot_collisions=self.robot_collisions[k], yield_s=round(self.yield_s[k], 6),
                     shared_packets=self.shared_packets[k],
                     shared_readings=self.ports[k].shared_readings if self.ports[k] is not None else 0,
                     shared_stale=self.ports[k].shared_stale if self.ports[k] is not None else 0)
            per.append(d)
        net = self.network
        return team_result(per, self._network_messages(), self.team_collisions, self.cfg.to_dict(), self.error,
                           answers=None if net is None else net.answer_stats(),
                           energy=None if net is None else net.energy())

    def _network_messages(self) -> dict:
        counts = self.network.counts.to_dict() if self.network is not None else {"sent": 0, "passed": 0}
        return {k: int(v) for k, v in counts.items() if isinstance(v, (int, np.integer))}


def team_result(per: list[dict], messages: dict, collisions: int, config: dict, error: str | None,
                answers: dict | None = None, energy: dict | None = None) -> dict:
    """One result dict for the team from each robot's (see the module docstring); ``answers`` and
    ``energy``: the network's, for all robots."""
    lead = next((d for d in per if not d["success"]), per[0])
    arrivals = [d["oracle_arrival_s"] for d in per]
    existed = [d["safe_route_existed"] for d in per]
    ok = [d for d in per if d["success"]]
    k = len(per)

    def total(key):
        return round(sum(d[key] for d in per), 6) if isinstance(per[0][key], float) else sum(d[key] for d in per)

    out = {
        "status": "failed" if error is not None or any(d["status"] != "ok" for d in per) else "ok",
        "error": error if error is not None else next((d["error"] for d in per if d["error"]), None),
        "reached": all(d["reached"] for d in per),
        "safe": all(d["safe"] for d in per),
        "success": all(d["success"] for d in per),
        "end_reason": lead["end_reason"],
        "cause": lead["cause"],
        "safe_route_existed": None if None in existed else all(existed),
        "oracle_arrival_s": None if None in arrivals else max(arrivals),
        "travel_time_s": round(max(d["depart_s"] + d["travel_time_s"] for d in per), 6),
        "path_length_m": total("path_length_m"),
        "max_temperature_c": max(d["max_temperature_c"] for d in per),
        "time_above_threshold_s": total("time_above_threshold_s"),
        "messages_sent": int(messages.get("sent", 0)),
        "messages_passed": int(messages.get("passed", 0)),
        "messages": messages,
        "messages_delivered": total("messages_delivered"),
        "controller_busy_s": total("controller_busy_s"),
        "replans": total("replans"),
        "no_path_replans": total("no_path_replans"),
        "no_path_reason": lead["no_path_reason"],
        "contacts": total("contacts"),
        "min_goal_distance_m": max(d["min_goal_distance_m"] for d in per),
        "first_unsafe_s": lead["first_unsafe_s"],
        "first_unsafe_estimated_peak_c": lead["first_unsafe_estimated_peak_c"],
        "first_unsafe_true_peak_c": lead["first_unsafe_true_peak_c"],
        "replans_believed_safe_were_not": total("replans_believed_safe_were_not"),
        "wait_s": total("wait_s"),
        "answers": answers,
        "energy": energy,
        "config": config,
        "robot_collisions": collisions,
        "robots": per,
        "team": {
            "robots": k,
            "successes": len(ok),
            "success_fraction": round(len(ok) / k, 6),
            "mean_travel_time_s": round(sum(d["travel_time_s"] for d in ok) / len(ok), 6) if ok else None,
            "messages_sent": int(messages.get("sent", 0)),
            "messages_passed": int(messages.get("passed", 0)),
            "messages_sent_per_robot": round(messages.get("sent", 0) / k, 6),
            "messages_passed_per_robot": round(messages.get("passed", 0) / k, 6),
            "shared_messages": int(messages.get("shared", 0)),
            "shared_packets_originated": sum(d["shared_packets"] for d in per),
            "robot_collisions": collisions,
        },
    }
    return out


def run_team(cfg: RunConfig, *, fire=None, bound: bool = True, keep: dict | None = None) -> dict:
    """Run a team of ``cfg.run.robots`` robots; ``keep`` receives the finished ``Team``."""
    team = Team(cfg, fire=fire, bound=bound)
    if keep is not None:
        keep["episode"] = team
    return team.run()
