"""Several Pioneer 3-DX robots in one MuJoCo world, colliding with each other.

``build_fleet_mjcf(env, starts, goals)`` composes ``env``'s arena (``simulation.world``) with
robot 0 at ``starts[0]`` facing ``goals[0]`` (prefix ``pioneer3dx/``, as in the one-robot world)
and robot k at ``starts[k]`` facing ``goals[k]`` (prefix ``pioneer3dx_k/``, free joint
``robot_root_k``, sites ``start_k`` and ``goal_k``). Each robot's chassis and deck boxes get
collision bit 2 (``ROBOT_BIT``) in both contype and conaffinity, so the robots' bodies collide
with each other as well as with the walls and obstacles; wheels still touch the ground only.

``FleetWorld`` compiles it once; ``bodies[k]`` is a ``RobotWorld`` view of robot k on the
shared physics (pose, ring, mote, wheels, its own obstacle contacts); ``step`` advances them
all; ``robot_contacts()`` lists the pairs of robots touching. Units: m, s, rad.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np
from dm_control import mjcf

from simulation.world import GROUND_BIT, ROBOT_PREFIX, SOLID_BIT, RobotWorld, build_world_mjcf, footprint_radius, \
    load_robot

#: Collision bit of the robots' chassis in a fleet (bits 0, 1: ground, solid obstacles).
ROBOT_BIT = 4
_BODY_GEOMS = ("chassis_collision", "deck_collision")


def robot_prefix(k: int) -> str:
    """Name prefix of robot ``k``'s elements: ``pioneer3dx/`` for robot 0, ``pioneer3dx_k/`` after."""
    return ROBOT_PREFIX if k == 0 else f"pioneer3dx_{k}/"


def _solid_to_robots(model: mjcf.RootElement, prefix: str) -> None:
    for name in _BODY_GEOMS:
        g = model.find("geom", prefix + name)
        g.contype = ROBOT_BIT
        g.conaffinity = GROUND_BIT | SOLID_BIT | ROBOT_BIT


def build_fleet_mjcf(env, starts, goals, timestep: float = 0.002) -> mjcf.RootElement:
    """The arena of ``env`` with one robot per start (x, y m) facing its goal (x, y m)."""
    starts, goals = [tuple(map(float, p)) for p in starts], [tuple(map(float, p)) for p in goals]
    if not starts or len(starts) != len(goals):
        raise ValueError(f"build_fleet_mjcf: need as many goals as starts (>= 1), got {len(starts)} and {len(goals)}")
    root = build_world_mjcf(dataclasses.replace(env, start=starts[0], goal=goals[0]), timestep)
    if len(starts) > 1:
        _solid_to_robots(root, ROBOT_PREFIX)
    for k in range(1, len(starts)):
        (sx, sy), (gx, gy) = starts[k], goals[k]
        robot = load_robot()
        robot.model = robot_prefix(k)[:-1]
        yaw = math.atan2(gy - sy, gx - sx)
        frame = root.attach(robot)
        frame.pos = (sx, sy, 0.0)
        frame.quat = (math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2))
        frame.add("freejoint", name=f"robot_root_{k}")
        _solid_to_robots(root, robot_prefix(k))
        root.worldbody.add("site", name=f"start_{k}", pos=(sx, sy, 0.01), size=(0.15,), rgba=(0.1, 0.8, 0.1, 0.6))
        root.worldbody.add("site", name=f"goal_{k}", pos=(gx, gy, 0.01), size=(0.15,), rgba=(0.9, 0.8, 0.1, 0.8))
    return root


class FleetWorld:
    """K robots in ``env``'s arena, stepped together at ``timestep`` (s)."""

    def __init__(self, env, starts, goals, timestep: float = 0.002):
        self.env = env
        self.timestep = float(timestep)
        self.mjcf_model = build_fleet_mjcf(env, starts, goals, timestep)
        self.physics = mjcf.Physics.from_mjcf_model(self.mjcf_model)
        self.bodies: list[RobotWorld] = []
        for k in range(len(starts)):
            body = RobotWorld.__new__(RobotWorld)
            body.env, body.timestep, body.mjcf_model, body.physics = env, self.timestep, self.mjcf_model, self.physics
            body._bind(robot_prefix(k))
            body.footprint_radius = footprint_radius()
            self.bodies.append(body)
        self.bodies[0].reset()
        m = self.physics.model.ptr
        roots = np.array([m.body_rootid[b._base] for b in self.bodies])
        geom_root = m.body_rootid[m.geom_bodyid]
        #: (ngeom,) which robot each geom belongs to (-1: none).
        self.geom_robot = np.full(m.ngeom, -1, dtype=np.int64)
        for k, r in enumerate(roots):
            self.geom_robot[geom_root == r] = k

    @property
    def time(self) -> float:
        """Simulated time (s) since reset."""
        return self.bodies[0].time

    def step(self, n: int = 1) -> None:
        """Advance every robot n physics steps (``RobotWorld.step``'s checks)."""
        self.bodies[0].step(n)

    def robot_contacts(self) -> set[tuple[int, int]]:
        """Pairs (i, j), i < j, of robots whose geoms are in active contact now."""
        d = self.physics.data.ptr
        n = d.ncon
        if n == 0:
            return set()
        g = d.contact.geom[:n]
        a, b = self.geom_robot[g[:, 0]], self.geom_robot[g[:, 1]]
        hit = (a >= 0) & (b >= 0) & (a != b) & (d.contact.dist[:n] <= 0)
        return {(int(min(i, j)), int(max(i, j))) for i, j in zip(a[hit], b[hit])}
