"""The composed MuJoCo world and the robot's driving physics (real contacts, 2 ms steps)."""
import dataclasses
import math

import mujoco
import numpy as np
import pytest

from simulation.drive import wheel_speeds
from simulation.environment import Box, Environment, generate, real_robot_arena
from simulation.world import (RING_SITES, WALL_SIDES, PhysicsInstability, RobotWorld,
                              build_world_mjcf)
from dm_control import mjcf

OPEN = Environment(name="open", bounds=(-6.0, -6.0, 6.0, 6.0), start=(0.0, 0.0), goal=(5.0, 0.0),
                   ignition=(0.0, 0.0), motes=((0.0, 0.0),), wall_thickness=0.2, wall_height=0.5)


@pytest.fixture(scope="module")
def open_world():
    return RobotWorld(OPEN)


def set_twist(world, v, omega):
    """Drive the twist (v m/s, omega rad/s) through the world's own wheel geometry."""
    world.set_wheel_speeds(*wheel_speeds(v, omega, world.wheel_radius, world.wheel_separation))


def settle(world, v, omega, seconds):
    set_twist(world, v, omega)
    world.step(int(round(seconds / world.timestep)))


@pytest.mark.parametrize("env", [generate(0), real_robot_arena()], ids=["paper-0", "real-robot-arena"])
def test_world_composition(env):
    physics = mjcf.Physics.from_mjcf_model(build_world_mjcf(env))
    m = physics.model.ptr
    names = {mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, i) for i in range(m.ngeom)}
    assert {f"wall_{s}" for s in WALL_SIDES} <= names
    assert {f"obstacle_{i}" for i in range(len(env.obstacles))} <= names
    for kind, rects in (("fuel_bed", env.fuel_beds), ("hot_zone", env.hot_zones)):
        for i in range(len(rects)):
            g = m.geom(f"{kind}_{i}")
            assert g.contype[0] == 0 and g.conaffinity[0] == 0  # flat visual patch, no collision
            assert g.size[2] < 0.01
    for cam in ("overview", "chase"):
        assert mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_CAMERA, cam) >= 0
    assert m.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    # the overview camera sees the whole arena: its view half-height covers the arena
    cam = m.camera("overview")
    half = cam.pos[2] * math.tan(math.radians(cam.fovy[0]) / 2)
    x0, y0, x1, y1 = env.bounds
    assert half >= (y1 - y0) / 2 and half * 4 / 3 >= (x1 - x0) / 2


@pytest.mark.parametrize("env", [generate(3), real_robot_arena()], ids=["paper-3", "real-robot-arena"])
def test_start_pose_faces_goal(env):
    w = RobotWorld(env)
    x, y, yaw = w.pose()
    assert (x, y) == pytest.approx(env.start, abs=1e-6)
    assert yaw == pytest.approx(env.start_yaw, abs=1e-6)
    assert w.wheel_radius == pytest.approx(0.0975, rel=0.05)
    assert w.wheel_separation == pytest.approx(0.33, rel=0.05)
    ring = w.ring_positions()
    assert ring.shape == (len(RING_SITES), 2)
    assert np.allclose(np.linalg.norm(ring - env.start, axis=1), 1.0, atol=1e-3)
    assert ring[0] == pytest.approx(np.add(env.start, (math.cos(yaw), math.sin(yaw))), abs=1e-3)
    assert np.linalg.norm(w.mote_position() - env.start) < 0.3


def test_chase_camera_follows_robot(open_world):
    w = open_world
    w.reset()
    cam = w.physics.named.data.cam_xpos["chase"].copy()
    settle(w, 0.333, 0.0, 3.0)
    moved = w.physics.named.data.cam_xpos["chase"] - cam
    x, y, _ = w.pose()
    assert moved[:2] == pytest.approx(np.subtract((x, y), OPEN.start), abs=0.02)


@pytest.mark.parametrize("v", [0.333, 0.1])
def test_straight_driving_settles_to_commanded_speed(open_world, v):
    w = open_world
    w.reset()
    settle(w, v, 0.0, 2.0)
    x0, y0, _ = w.pose()
    t0 = w.time
    speeds = []
    for _ in range(10):
        w.step(50)
        speeds.append(w.velocity()[0])
    x1, y1, yaw = w.pose()
    measured = math.hypot(x1 - x0, y1 - y0) / (w.time - t0)
    assert abs(measured - v) <= 0.03 * v
    assert np.all(np.abs(np.array(speeds) - v) <= 0.03 * v)
    assert abs(yaw) < 0.02 and abs(y1) < 0.01  # straight


def test_spin_in_place_keeps_centre(open_world):
    w = open_world
    w.reset()
    yaws = []
    for _ in range(100):  # 5 s at 2 rad/s: more than one and a half turns
        set_twist(w, 0.0, 2.0)
        w.step(25)
        yaws.append(w.pose()[2])
        x, y, _ = w.pose()
        assert math.hypot(x, y) < 0.1
    turned = np.unwrap(yaws)[-1] - yaws[0]
    assert turned > 1.5 * math.pi
    assert not w.tipped()


@pytest.mark.parametrize("left,right", [(0.333, -0.333), (0.333, 0.0), (1.2, -1.2), (1.2, 0.0)])
def test_full_speed_turns_do_not_tip(open_world, left, right):
    """Rim speeds (m/s) up to the 1.2 m/s hardware top speed, switched on abruptly."""
    w = open_world
    w.reset()
    r = w.wheel_radius
    tilt = 0.0
    for _ in range(80):
        w.set_wheel_speeds(left / r, right / r)
        w.step(25)
        R = w.physics.data.xmat[w._base]
        tilt = max(tilt, math.acos(min(1.0, R[8])))
        assert not w.tipped()
    assert tilt < math.radians(10)
    assert w.velocity()[1] != pytest.approx(0.0, abs=0.1)  # it really was turning


def test_driving_into_obstacle_stops_at_it():
    box = Box(0.0, 1.2, 0.6, 0.2, height=0.3)
    env = dataclasses.replace(real_robot_arena(), obstacles=(box,))
    w = RobotWorld(env)  # starts at (0, 0) facing +y, the box face is at y = 1.1
    front = 0.1975  # chassis front ahead of the axle (m)
    contacts = 0
    for _ in range(160):  # 8 s at 0.333 m/s would cover 2.7 m without the box
        set_twist(w, 0.333, 0.0)
        w.step(25)
        contacts = max(contacts, w.obstacle_contacts())
    x, y, _ = w.pose()
    assert contacts > 0
    assert y + front == pytest.approx(box.cy - box.sy / 2, abs=0.02)  # at the face, not through it
    assert abs(w.velocity()[0]) < 0.02
    assert not w.tipped()


def test_contacts_are_robot_vs_solids_only(open_world):
    w = open_world
    w.reset()
    settle(w, 0.2, 0.0, 1.0)
    assert w.obstacle_contacts() == 0  # wheels on the floor do not count


def test_instability_is_raised():
    w = RobotWorld(OPEN)
    w.step(10)
    w.physics.data.qvel[:] = 1e12  # beyond MuJoCo's mjMAXVAL: flagged as bad velocity
    with pytest.raises(PhysicsInstability, match="BADQ"):
        w.step(5)
    w.reset()
    w.step(10)  # a reset clears the warning counters
    w.physics.data.ctrl[:] = np.nan
    with pytest.raises(PhysicsInstability, match="BADCTRL"):
        w.step(1)


def test_reset_restores_start(open_world):
    w = open_world
    settle(w, 0.3, 0.5, 1.0)
    w.reset()
    assert w.time == 0.0
    assert w.pose() == pytest.approx((*OPEN.start, OPEN.start_yaw), abs=1e-9)
    assert w.velocity() == pytest.approx((0.0, 0.0), abs=1e-9)
