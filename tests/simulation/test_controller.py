"""The path tracker: gains validation, and following paths in MuJoCo physics at full speed."""
import math

import numpy as np
import pytest

from simulation.controller import GAIN_BOUNDS, PathTracker, TrackingGains, drive_path
from simulation.environment import Environment
from simulation.world import RobotWorld

OPEN = Environment(name="open", bounds=(-6.0, -6.0, 6.0, 6.0), start=(0.0, 0.0), goal=(5.0, 0.0),
                   ignition=(0.0, 0.0), motes=((0.0, 0.0),), wall_thickness=0.2, wall_height=0.5)
V = 0.333


@pytest.fixture(scope="module")
def world():
    return RobotWorld(OPEN)


#: The pre-tuning hand-set gains: a gentle profile, long lookahead (the mechanism tests use them).
GENTLE = dict(max_omega=1.5, max_wheel_accel=5.0, lookahead_min=0.15, lookahead_time=0.6, lookahead_max=0.6,
              decel=0.3, corner_slowdown=0.6, heading_gain=2.5, turn_in_place_angle=1.2)


def tracker_for(world, **gains):
    return PathTracker(TrackingGains(**gains), world.wheel_radius, world.wheel_separation)


# --------------------------------------------------------------------- gains
def test_gain_defaults_within_bounds_and_round_trip():
    g = TrackingGains()
    assert g.max_speed == pytest.approx(0.333)
    assert set(g.to_dict()) == set(GAIN_BOUNDS)
    for k, v in g.to_dict().items():
        lo, hi = GAIN_BOUNDS[k]
        assert lo <= v <= hi
    assert TrackingGains.from_dict(g.to_dict()) == g
    assert TrackingGains.from_dict({"max_omega": 2}).max_omega == 2.0


@pytest.mark.parametrize("bad,key", [
    ({"lookahed_min": 0.2}, "lookahed_min"),       # unknown key
    ({"max_speed": "fast"}, "max_speed"),          # wrong type
    ({"max_omega": True}, "max_omega"),            # bool is not a number
    ({"max_speed": 1.5}, "max_speed"),             # above the Pioneer 3-DX's top speed
    ({"decel": float("nan")}, "decel"),
    ({"lookahead_min": 0.5, "lookahead_max": 0.3}, "lookahead_max"),
])
def test_bad_gains_rejected_naming_the_key(bad, key):
    with pytest.raises(ValueError, match=key):
        TrackingGains.from_dict(bad)


def test_bad_path_rejected(world):
    tr = tracker_for(world)
    with pytest.raises(ValueError):
        tr.set_path(np.zeros((3, 3)))
    with pytest.raises(ValueError):
        tr.set_path([[0, 0], [np.nan, 1]])


# ----------------------------------------------------------- pure geometry
def test_cross_track_error_and_done_flag(world):
    tr = tracker_for(world)
    tr.set_path([[0, 0], [2, 0], [2, 2]])
    assert tr.cross_track_error((1.0, 0.3, 0.0)) == pytest.approx(0.3)
    assert tr.cross_track_error((2.5, 1.0, 0.0)) == pytest.approx(0.5)
    assert not tr.done
    tr.command((2.0, 1.99, math.pi / 2), 0.05)
    assert tr.done
    assert tr.command((2.0, 1.99, math.pi / 2), 0.05) == (0.0, 0.0)


def test_wheel_speeds_respect_accel_limit_and_keep_curvature(world):
    g = TrackingGains(max_wheel_accel=4.0)
    tr = PathTracker(g, world.wheel_radius, world.wheel_separation)
    tr.command((0, 0, 0), 0.05)  # sets dt
    prev = np.zeros(2)
    for _ in range(10):
        cur = np.array(tr.wheel_speeds(0.3, 0.6))
        assert np.abs(cur - prev).max() <= 4.0 * 0.05 + 1e-12
        # same ratio as the target: (v - w b/2) / (v + w b/2)
        b = world.wheel_separation
        assert cur[0] / cur[1] == pytest.approx((0.3 - 0.3 * b) / (0.3 + 0.3 * b))
        prev = cur


def test_slows_for_sharp_corners(world):
    """Commanded speed just before a vertex falls with the vertex's turning angle."""
    speeds = []
    for turn in (0.0, math.pi / 2, 0.8 * math.pi):
        tr = tracker_for(world, **GENTLE)  # 0.2 m before the vertex lies inside this profile
        tr.set_path([[0, 0], [3, 0], [3 + 2 * math.cos(turn), 2 * math.sin(turn)]])
        for _ in range(200):  # spin the wheel-state up to speed at the approach point
            tr.wheel_speeds(*tr.command((2.8, 0.0, 0.0), 0.05))
        speeds.append(tr.command((2.8, 0.0, 0.0), 0.05)[0])
    assert speeds[0] == pytest.approx(V, rel=0.01)
    assert speeds[0] > speeds[1] > speeds[2] > 0


# ------------------------------------------------------------ in physics
def check_run(r, path):
    length = np.linalg.norm(np.diff(np.asarray(path, float), axis=0), axis=1).sum()
    nominal = length / V
    assert r["arrived"] and not r["tipped"]
    assert r["max_cte"] < 0.15
    assert abs(r["time"] - nominal) <= 0.2 * nominal, (r["time"], nominal)
    assert r["contact_steps"] == 0
    return nominal


def test_follows_L_path_at_full_speed(world):
    world.reset()
    path = [(0, 0), (4, 0), (4, 4)]
    r = drive_path(world, tracker_for(world), np.array(path, float))
    check_run(r, path)
    x, y, _ = world.pose()
    assert math.hypot(x - 4, y - 4) < 0.1  # stopped at the end
    # it did run at the cap on the straight legs, never above it
    v = np.hypot(np.diff(r["x"]), np.diff(r["y"])) / np.diff(r["t"])
    assert v.max() == pytest.approx(V, rel=0.03)


def test_follows_square_at_full_speed(world):
    world.reset()
    path = [(0, 0), (3, 0), (3, 3), (0, 3), (0, 0)]  # closed loop: ends where it starts
    r = drive_path(world, tracker_for(world), np.array(path, float))
    check_run(r, path)
    # the robot went round: it visited the far corner
    assert np.min(np.hypot(r["x"] - 3, r["y"] - 3)) < 0.15


def test_turns_in_place_when_path_starts_behind(world):
    world.reset()
    path = [(0, 0), (-2, 0)]
    r = drive_path(world, tracker_for(world), np.array(path, float))
    assert r["arrived"] and r["max_cte"] < 0.15
    assert world.pose()[0] == pytest.approx(-2, abs=0.1)


def test_replan_mid_run_is_smooth(world):
    """Replacing the path while driving: no jump in wheel commands, the new path is followed."""
    world.reset()
    tr = tracker_for(world)
    tr.set_path([(0, 0), (5, 0)])
    dt, n_sub = 0.05, 25
    wheels = []
    for _ in range(60):  # 3 s on the first path
        wheels.append(tr.wheel_speeds(*tr.command(world.pose(), dt)))
        world.set_wheel_speeds(*wheels[-1])
        world.step(n_sub)
    x, y, _ = world.pose()
    new = np.array([(x, y), (x + 1.0, 0.0), (x + 1.0, 2.0)])
    tr.set_path(new)
    cte = []
    for _ in range(200):
        wheels.append(tr.wheel_speeds(*tr.command(world.pose(), dt)))
        world.set_wheel_speeds(*wheels[-1])
        world.step(n_sub)
        cte.append(tr.cross_track_error(world.pose()))
        if tr.done:
            break
    jumps = np.abs(np.diff(np.asarray(wheels), axis=0)).max()
    assert jumps <= tr.gains.max_wheel_accel * dt + 1e-9
    assert tr.done and max(cte) < 0.15
