"""The MuJoCo world: an Environment's arena composed with ``dm_control.mjcf`` plus the Pioneer 3-DX.

``build_world_mjcf(env)`` returns the MJCF model: floor, perimeter walls (``wall_south``,
``wall_north``, ``wall_west``, ``wall_east``), solid box obstacles (``obstacle_<i>``), fuel beds
(``fuel_bed_<i>``) and hot zones (``hot_zone_<i>``) as flat visual patches without collision, sites
``start`` and ``goal``, cameras ``overview`` (top-down, whole arena) and ``chase`` (rides with the
robot, behind and above), and the robot attached with a free joint at ``env.start`` facing
``env.goal``. Robot elements carry the prefix ``pioneer3dx/`` (``ROBOT_PREFIX``).

``RobotWorld`` wraps the compiled physics with a small planar API. Units: m, s, rad.
"""
from __future__ import annotations

import functools
import math
import os

# Headless by default (no X display on CI or here); an explicit MUJOCO_GL wins.
os.environ.setdefault("MUJOCO_GL", "egl")

import mujoco
import numpy as np
from dm_control import mjcf

from simulation.assets import model_dir
from simulation.environment import Environment

#: The robot model's folder (``models/pioneer3dx`` in a checkout, package data when installed).
MODEL_DIR = model_dir("pioneer3dx")
ROBOT_XML = MODEL_DIR / "pioneer3dx.xml"
SCENE_XML = MODEL_DIR / "scene.xml"
ROBOT_PREFIX = "pioneer3dx/"
N_RING = 16
RING_SITES = tuple(f"ring_{i:02d}" for i in range(N_RING))
WALL_SIDES = ("south", "north", "west", "east")
#: Collision bits shared with the robot model: bit 0 ground, bit 1 solid obstacles.
GROUND_BIT, SOLID_BIT = 1, 2
#: Tilt (rad) of the robot's vertical axis beyond which it counts as tipped over.
TIP_ANGLE = math.radians(30.0)


#: (index, name) of every MuJoCo warning counter that step() watches.
_WARNINGS = tuple((int(w), w.name) for w in mujoco.mjtWarning.__members__.values() if w.name != "mjNWARNING")


class PhysicsInstability(RuntimeError):
    """MuJoCo reported a warning (bad qacc/qpos/qvel/ctrl, full buffers) or the state went NaN."""


def load_robot() -> mjcf.RootElement:
    """The robot model for attaching: ``pioneer3dx.xml`` without its own free joint."""
    robot = mjcf.from_path(str(ROBOT_XML))
    robot.find("body", "base").freejoint.remove()
    return robot


@functools.lru_cache(maxsize=1)
def footprint_radius() -> float:
    """Radius (m) of the robot's plan-view footprint about its base (the drive axle's centre): the
    farthest corner of any of its geoms' bounding boxes, read from the compiled MJCF (0.32 m for
    the Pioneer 3-DX, whose deck reaches 0.26 m behind the axle). The planner keeps this plus its
    margin from obstacles; turning on the spot sweeps exactly this disc."""
    model = mujoco.MjModel.from_xml_path(str(ROBOT_XML))
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    base = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "base")
    base_rot = data.xmat[base].reshape(3, 3)
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], float)
    radius = 0.0
    for g in range(model.ngeom):
        if model.body_rootid[model.geom_bodyid[g]] != model.body_rootid[base]:
            continue
        centre, half = model.geom_aabb[g, :3], model.geom_aabb[g, 3:]
        world = data.geom_xpos[g] + (centre + signs * half) @ data.geom_xmat[g].reshape(3, 3).T
        local = (world - data.xpos[base]) @ base_rot
        radius = max(radius, float(np.hypot(local[:, 0], local[:, 1]).max()))
    return radius


def build_world_mjcf(env: Environment, timestep: float = 0.002) -> mjcf.RootElement:
    """Compose the arena of ``env`` with the robot at ``env.start`` facing ``env.goal``.

    timestep: physics step (s). Works for the 100 m paper arenas and the 2 m x 3 m real-robot arena.
    """
    if not timestep > 0:
        raise ValueError(f"timestep must be positive, got {timestep!r}")
    x0, y0, x1, y1 = env.bounds
    w, d = x1 - x0, y1 - y0
    cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
    size = max(w, d)

    root = mjcf.RootElement(model=f"firenav-{env.name}")
    root.compiler.angle = "radian"
    root.option.timestep = timestep
    root.option.integrator = "implicitfast"
    root.statistic.center = (cx, cy, 0.0)
    root.statistic.extent = size
    root.visual.__getattr__("global").offwidth = 1280
    root.visual.__getattr__("global").offheight = 960
    root.visual.map.znear = 0.05 / size  # near plane 5 cm, relative to the extent
    root.visual.map.zfar = 4.0
    root.visual.headlight.ambient = (0.35, 0.35, 0.35)
    root.visual.headlight.diffuse = (0.5, 0.5, 0.5)
    root.visual.headlight.specular = (0.0, 0.0, 0.0)

    checker = max(size / 20.0, 0.25)  # m per checker square
    root.asset.add("texture", name="skybox", type="skybox", builtin="gradient",
                   rgb1=(0.4, 0.6, 0.8), rgb2=(0, 0, 0), width=256, height=1536)
    root.asset.add("texture", name="ground", type="2d", builtin="checker", mark="edge",
                   rgb1=(0.42, 0.40, 0.36), rgb2=(0.38, 0.36, 0.32), markrgb=(0.5, 0.5, 0.5),
                   width=256, height=256)
    root.asset.add("material", name="ground", texture="ground", texuniform=True,
                   texrepeat=(1.0 / checker, 1.0 / checker))
    root.asset.add("material", name="wall", rgba=(0.55, 0.55, 0.6, 1))
    root.asset.add("material", name="obstacle", rgba=(0.35, 0.35, 0.45, 1))
    root.asset.add("material", name="fuel_bed", rgba=(0.45, 0.33, 0.12, 1))
    root.asset.add("material", name="hot_zone", rgba=(0.85, 0.2, 0.1, 1))

    wb = root.worldbody
    wb.add("light", name="sun", pos=(cx, cy, size), dir=(0.2, 0.3, -1), directional=True,
           diffuse=(0.6, 0.6, 0.6), castshadow=False)
    margin = 2.0 * env.wall_thickness + 1.0
    # a plane's third size is its render grid spacing: 0.1 m over 100 m meant a million quads
    wb.add("geom", name="floor", type="plane", pos=(cx, cy, 0), material="ground",
           size=(w / 2 + margin, d / 2 + margin, checker * 4), contype=GROUND_BIT, conaffinity=GROUND_BIT)

    t, h = env.wall_thickness, env.wall_height
    walls = {
        "south": ((cx, y0 - t / 2), (w / 2 + t, t / 2)),
        "north": ((cx, y1 + t / 2), (w / 2 + t, t / 2)),
        "west": ((x0 - t / 2, cy), (t / 2, d / 2)),
        "east": ((x1 + t / 2, cy), (t / 2, d / 2)),
    }
    for side in WALL_SIDES:
        (px, py), (hx, hy) = walls[side]
        wb.add("geom", name=f"wall_{side}", type="box", pos=(px, py, h / 2), size=(hx, hy, h / 2),
               material="wall", contype=SOLID_BIT, conaffinity=SOLID_BIT)
    for i, o in enumerate(env.obstacles):
        wb.add("geom", name=f"obstacle_{i}", type="box", pos=(o.cx, o.cy, o.height / 2),
               size=(o.sx / 2, o.sy / 2, o.height / 2), material="obstacle",
               contype=SOLID_BIT, conaffinity=SOLID_BIT)
    # Flat patches: no collision, no mass; slightly raised so they draw above the floor.
    for kind, rects, z in (("fuel_bed", env.fuel_beds, 0.002), ("hot_zone", env.hot_zones, 0.003)):
        for i, r in enumerate(rects):
            wb.add("geom", name=f"{kind}_{i}", type="box", pos=(r.cx, r.cy, z),
                   size=(r.sx / 2, r.sy / 2, 0.001), material=kind,
                   contype=0, conaffinity=0, group=1, density=0)
    wb.add("site", name="start", pos=(*env.start, 0.01), size=(0.15,), rgba=(0.1, 0.8, 0.1, 0.6))
    wb.add("site", name="goal", pos=(*env.goal, 0.01), size=(0.15,), rgba=(0.9, 0.8, 0.1, 0.8))

    # Top-down overview: fovy 45 deg, whole arena (plus walls) visible at a 4:3 aspect.
    fovy = 45.0
    half_view = 0.5 * max(d, w / (4.0 / 3.0)) + 2 * t
    height = 1.08 * half_view / math.tan(math.radians(fovy / 2))
    wb.add("camera", name="overview", mode="fixed", pos=(cx, cy, height),
           xyaxes=(1, 0, 0, 0, 1, 0), fovy=fovy)

    yaw = env.start_yaw
    frame = root.attach(load_robot())
    frame.pos = (env.start[0], env.start[1], 0.0)
    frame.quat = (math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2))
    frame.add("freejoint", name="robot_root")
    # Chase: follows the robot's centre of mass (the world's only mass: arena geoms are static)
    # at a fixed offset 2 m behind it along the start heading and 1.6 m up, without rolling with
    # the robot's jiggle. The robot model also carries a body-fixed camera 'pioneer3dx/rear'.
    c, s = math.cos(yaw), math.sin(yaw)
    back, up = 2.0, 1.6
    wb.add("camera", name="chase", mode="trackcom", fovy=60,
           pos=(env.start[0] - back * c, env.start[1] - back * s, up),
           xyaxes=(s, -c, 0, c * up, s * up, back))
    return root


class RobotWorld:
    """The robot in ``env``'s arena, stepped at ``timestep`` (s), with a planar API.

    ``physics`` is the dm_control ``mjcf.Physics`` (named accessors, e.g.
    ``physics.named.data.site_xpos['pioneer3dx/mote']``).
    """

    def __init__(self, env: Environment, timestep: float = 0.002):
        self.env = env
        self.timestep = float(timestep)
        self.mjcf_model = build_world_mjcf(env, timestep)
        self.physics = mjcf.Physics.from_mjcf_model(self.mjcf_model)
        self._bind(ROBOT_PREFIX)
        self.reset()
        #: Radius (m) of the robot's plan-view footprint about its base (see ``footprint_radius``).
        self.footprint_radius = footprint_radius()

    @classmethod
    def copy_of(cls, world: "RobotWorld") -> "RobotWorld":
        """A fresh world (at its reset state) of ``world``'s arena and timestep, from a copy of its
        compiled model: what building it again gives, without the MJCF build and compile
        (~0.15 s; a sweep worker keeps one per set-up). The MJCF tree is shared: do not edit it."""
        new = cls.__new__(cls)
        new.env, new.timestep, new.mjcf_model = world.env, world.timestep, world.mjcf_model
        new.physics = world.physics.copy(share_model=False)
        new._bind(ROBOT_PREFIX)
        new.reset()
        new.footprint_radius = world.footprint_radius
        return new

    def _bind(self, prefix: str) -> None:
        """Find the robot whose elements carry ``prefix`` in ``self.physics``."""
        m = self.physics.model.ptr
        self._m, self._d = m, self.physics.data.ptr

        def nid(kind, name):
            i = mujoco.mj_name2id(m, kind, prefix + name)
            if i < 0:
                raise KeyError(f"robot model has no {kind.name} named {name!r}")
            return i

        obj = mujoco.mjtObj
        self._base = nid(obj.mjOBJ_BODY, "base")
        self._ring = np.array([nid(obj.mjOBJ_SITE, s) for s in RING_SITES])
        self._mote = nid(obj.mjOBJ_SITE, "mote")
        self._act = np.array([nid(obj.mjOBJ_ACTUATOR, a) for a in ("left_wheel_vel", "right_wheel_vel")])
        self._ctrl_lo = m.actuator_ctrlrange[self._act, 0].copy()
        self._ctrl_hi = m.actuator_ctrlrange[self._act, 1].copy()
        self._ctrl_range = tuple(zip(self._ctrl_lo.tolist(), self._ctrl_hi.tolist()))
        vel = nid(obj.mjOBJ_SENSOR, "base_velocimeter")
        gyro = nid(obj.mjOBJ_SENSOR, "base_gyro")
        self._vel_adr = int(m.sensor_adr[vel])
        self._gyro_adr = int(m.sensor_adr[gyro])

        lw, rw = nid(obj.mjOBJ_BODY, "left_wheel"), nid(obj.mjOBJ_BODY, "right_wheel")
        #: Drive wheel radius (m) and separation of the wheel centres (m), from the compiled model.
        self.wheel_radius = float(m.geom_size[nid(obj.mjOBJ_GEOM, "left_wheel_collision"), 0])
        self.wheel_separation = float(np.linalg.norm(m.body_pos[lw] - m.body_pos[rw]))

        # Robot geoms: every geom whose body lies in the robot's subtree; solid: walls + obstacles.
        body_root = m.body_rootid[m.geom_bodyid]
        self._is_robot = body_root == m.body_rootid[self._base]
        self._is_solid = np.zeros(m.ngeom, bool)
        for g in range(m.ngeom):
            name = mujoco.mj_id2name(m, obj.mjOBJ_GEOM, g) or ""
            if name.startswith(("wall_", "obstacle_")):
                self._is_solid[g] = True
        # geom ids as Python sets: a contact list is a handful of pairs, read every control period
        self._robot_geoms = frozenset(np.flatnonzero(self._is_robot).tolist())
        self._solid_geoms = frozenset(np.flatnonzero(self._is_solid).tolist())

    # ----------------------------------------------------------------- state
    @property
    def time(self) -> float:
        """Simulated time (s) since reset."""
        return float(self._d.time)

    def reset(self) -> None:
        """Back to the start pose at rest, wheel targets zero, warning counters cleared."""
        mujoco.mj_resetData(self._m, self._d)
        mujoco.mj_forward(self._m, self._d)

    def pose(self) -> tuple[float, float, float]:
        """(x, y, yaw) of the robot base: m, m, rad (yaw in (-pi, pi], 0 = +x)."""
        p = self._d.xpos[self._base]
        R = self._d.xmat[self._base]
        return float(p[0]), float(p[1]), math.atan2(R[3], R[0])

    def velocity(self) -> tuple[float, float]:
        """(forward speed m/s, yaw rate rad/s) of the base, in its own frame."""
        s = self._d.sensordata
        return float(s[self._vel_adr]), float(s[self._gyro_adr + 2])

    def ring_positions(self) -> np.ndarray:
        """(16, 2) world xy (m) of the ring temperature sensor sites, ring_00 straight ahead."""
        return self._d.site_xpos[self._ring, :2].copy()

    def mote_position(self) -> np.ndarray:
        """(2,) world xy (m) of the robot's mote."""
        return self._d.site_xpos[self._mote, :2].copy()

    def tipped(self) -> bool:
        """True when the base's vertical axis tilts more than ``TIP_ANGLE`` from world z."""
        return float(self._d.xmat[self._base][8]) < math.cos(TIP_ANGLE)

    def obstacle_contacts(self) -> int:
        """Number of active contacts between a robot geom and a wall or obstacle."""
        n = self._d.ncon
        if n == 0:
            return 0
        c = self._d.contact
        robot, solid = self._robot_geoms, self._solid_geoms
        return sum(1 for (a, b), dist in zip(c.geom[:n].tolist(), c.dist[:n].tolist())
                   if dist <= 0 and (a in robot and b in solid or b in robot and a in solid))

    # --------------------------------------------------------------- command
    def set_wheel_speeds(self, left: float, right: float) -> None:
        """Wheel speed targets (rad/s, positive drives forward), clipped to the actuator range."""
        (lo0, hi0), (lo1, hi1) = self._ctrl_range  # np.clip's numbers, without its overhead per call
        self._d.ctrl[self._act] = (min(max(left, lo0), hi0), min(max(right, lo1), hi1))

    def step(self, n: int = 1) -> None:
        """Advance n physics steps; PhysicsInstability if MuJoCo warned or the state is not finite."""
        d = self._d
        t0 = d.time
        mujoco.mj_step(self._m, d, int(n))
        bad = [name for i, name in _WARNINGS if d.warning[i].number > 0] if d.warning.number.any() else ()
        qpos, qvel = d.qpos, d.qvel  # a sum of squares is finite iff every entry is (short of 1e154)
        if bad or not math.isfinite(qpos @ qpos + qvel @ qvel):
            what = ", ".join(bad) if bad else "non-finite qpos/qvel"
            raise PhysicsInstability(
                f"MuJoCo reported {what} within {n} step(s) after t = {t0:.3f} s "
                f"(timestep {self.timestep} s)"
            )
