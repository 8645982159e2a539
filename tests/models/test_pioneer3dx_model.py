"""The compiled Pioneer 3-DX model against SPEC section 5, and its named elements."""
import math

import mujoco
import numpy as np
import pytest

from simulation.world import RING_SITES, ROBOT_XML, SCENE_XML

SPEC = {  # SPEC section 5
    "mass": 9.0,
    "length": 0.455,
    "width": 0.381,
    "height": 0.237,
    "wheel_diameter": 0.195,
    "wheel_width": 0.0475,
    "wheel_separation": 0.33,
}


@pytest.fixture(scope="module")
def scene():
    m = mujoco.MjModel.from_xml_path(str(SCENE_XML))
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    return m, d


def close(value, spec, rel=0.05):
    return abs(value - spec) <= rel * spec


def test_total_mass(scene):
    m, _ = scene
    base = m.body("base").id
    assert close(m.body_subtreemass[base], SPEC["mass"])


def test_wheel_geometry(scene):
    m, d = scene
    for side in ("left", "right"):
        assert close(2 * m.geom(f"{side}_wheel_collision").size[0], SPEC["wheel_diameter"])
        assert close(2 * m.geom(f"{side}_wheel_visual").size[1], SPEC["wheel_width"])
    sep = np.linalg.norm(d.xpos[m.body("left_wheel").id] - d.xpos[m.body("right_wheel").id])
    assert close(sep, SPEC["wheel_separation"])
    # wheels rest on the floor: axle height equals the wheel radius
    assert close(d.xpos[m.body("left_wheel").id][2], SPEC["wheel_diameter"] / 2, rel=0.01)


def test_body_size_from_collision_geoms(scene):
    """Axis-aligned extent of every robot collision geom (boxes and ellipsoids) at rest."""
    m, d = scene
    lo, hi = np.full(3, np.inf), np.full(3, -np.inf)
    for g in range(m.ngeom):
        if m.geom_bodyid[g] == 0 or m.geom_contype[g] == 0 and m.geom_conaffinity[g] == 0:
            continue
        R = d.geom_xmat[g].reshape(3, 3)
        if m.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX:
            half = np.abs(R) @ m.geom_size[g]
        else:
            assert m.geom_type[g] == mujoco.mjtGeom.mjGEOM_ELLIPSOID
            half = np.sqrt((R * m.geom_size[g]) ** 2 @ np.ones(3))
        lo = np.minimum(lo, d.geom_xpos[g] - half)
        hi = np.maximum(hi, d.geom_xpos[g] + half)
    ext = hi - lo
    assert close(ext[0], SPEC["length"])
    assert close(ext[1], SPEC["width"])
    assert close(hi[2], SPEC["height"])
    assert lo[2] == pytest.approx(0.0, abs=1e-3)  # standing on the ground


NAMED = {
    mujoco.mjtObj.mjOBJ_BODY: ["base", "left_wheel", "right_wheel", "caster_swivel", "caster_wheel"],
    mujoco.mjtObj.mjOBJ_JOINT: ["root", "left_wheel", "right_wheel", "caster_swivel", "caster_wheel"],
    mujoco.mjtObj.mjOBJ_ACTUATOR: ["left_wheel_vel", "right_wheel_vel"],
    mujoco.mjtObj.mjOBJ_SITE: ["base", "mote", *RING_SITES],
    mujoco.mjtObj.mjOBJ_SENSOR: ["left_wheel_speed", "right_wheel_speed", "base_velocimeter", "base_gyro"],
    mujoco.mjtObj.mjOBJ_GEOM: ["chassis_collision", "deck_collision", "left_wheel_collision",
                               "right_wheel_collision", "caster_wheel_collision"],
}


def test_named_elements_exist(scene):
    m, _ = scene
    for kind, names in NAMED.items():
        for name in names:
            assert mujoco.mj_name2id(m, kind, name) >= 0, f"{kind.name} {name!r} missing"


def test_every_element_named():
    m = mujoco.MjModel.from_xml_path(str(ROBOT_XML))
    for kind, count in ((mujoco.mjtObj.mjOBJ_BODY, m.nbody), (mujoco.mjtObj.mjOBJ_JOINT, m.njnt),
                        (mujoco.mjtObj.mjOBJ_GEOM, m.ngeom), (mujoco.mjtObj.mjOBJ_SITE, m.nsite),
                        (mujoco.mjtObj.mjOBJ_ACTUATOR, m.nu), (mujoco.mjtObj.mjOBJ_SENSOR, m.nsensor)):
        start = 1 if kind == mujoco.mjtObj.mjOBJ_BODY else 0  # body 0 is the world
        for i in range(start, count):
            assert mujoco.mj_id2name(m, kind, i), f"unnamed {kind.name} #{i}"


def test_caster_is_swivel_plus_wheel_hinges(scene):
    m, _ = scene
    for name, axis in (("caster_swivel", (0, 0, 1)), ("caster_wheel", (0, 1, 0))):
        j = m.joint(name)
        assert j.type[0] == mujoco.mjtJoint.mjJNT_HINGE
        assert np.allclose(j.axis, axis)


def test_ring_sites_on_1m_circle(scene):
    m, _ = scene
    pos = np.array([m.site(s).pos for s in RING_SITES])
    assert np.allclose(np.linalg.norm(pos[:, :2], axis=1), 1.0, atol=1e-5)
    angles = np.unwrap(np.arctan2(pos[:, 1], pos[:, 0]))
    assert np.allclose(np.diff(angles), 2 * math.pi / 16, atol=1e-5)
    assert np.allclose(pos[:, 2], 0.3)


def test_actuator_limits_and_integrator(scene):
    m, _ = scene
    assert m.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    assert m.opt.timestep == pytest.approx(0.002)
    for a in ("left_wheel_vel", "right_wheel_vel"):
        act = m.actuator(a)
        # top speed 1.2 m/s at the wheel rim, torque limited
        assert act.ctrlrange[1] * 0.0975 == pytest.approx(1.2, rel=0.01)
        assert m.actuator_forcelimited[act.id] and 0 < act.forcerange[1] < 10
