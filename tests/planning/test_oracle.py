"""The space-time oracle on synthetic fires (checked with FireField's own sampling) and on a paper
environment."""
import math

import numpy as np
import pytest

from planning import CollisionWorld, PlanResult
from planning.oracle import OracleConfig, SpaceTimeOracle, _touched, schedule_points
from simulation.environment import Box
from simulation.fire.field import FireField

ROBOT_RADIUS = 0.3  # m, a disc robot for these tests (the Pioneer's comes from its MJCF)

ARENA = (0.0, 0.0, 20.0, 10.0)
CELL = 0.5
START, GOAL = (2.0, 5.0), (18.0, 5.0)
CFG = OracleConfig()
V_MAX = CFG.speed


def _field(temp, t_end=400.0, arena=ARENA):
    """FireField on ``arena`` (0.5 m cells, frames every 2 s) from temp(X, Y, t) -> degC."""
    times = np.arange(0.0, t_end + 1e-9, 2.0)
    nx, ny = int((arena[2] - arena[0]) / CELL), int((arena[3] - arena[1]) / CELL)
    X, Y = np.meshgrid(arena[0] + (np.arange(nx) + 0.5) * CELL, arena[1] + (np.arange(ny) + 0.5) * CELL)
    return FireField.from_grid(times, np.stack([temp(X, Y, t) for t in times]), (arena[0], arena[1]), CELL,
                               bounds=arena)


def _cold(X, Y, t):
    return np.full(X.shape, 20.0)


def _sweep(X, Y, t):
    """A strip x in [6, 14] that a front crosses from y = 0 to y = 10 between t = 0 and 20 s;
    each cell burns (400 degC) for 100 s after the front passes, then is cold again."""
    ignite = 2.0 * Y
    hot = (X >= 6) & (X <= 14) & (t >= ignite) & (t < ignite + 100.0)
    return np.where(hot, 400.0, 20.0)


def _wall(X, Y, t):
    """A strip x in [9, 11] over the whole arena height, burning for good."""
    return np.where((X >= 9) & (X <= 11), 300.0, 20.0)


def _oracle(temp, obstacles=(), cfg=CFG, t_start=0.0, goal=GOAL):
    fire = _field(temp)
    return fire, SpaceTimeOracle(fire, CollisionWorld(obstacles, ARENA, ROBOT_RADIUS, margin=0.2), goal, cfg, t_start)


def _timings(path, depart, offsets=((0.0, 0.0),)):
    """Points and times of a nominal, an early (max speed, then wait) and a late (wait, then max
    speed) robot keeping to the windows, each also shifted by the given (dx, dy) offsets (m)."""
    out_p, out_t = [], []
    for mode in ("nominal", "early", "late"):
        for a, b, ta, tb in zip(path[:-1], path[1:], depart[:-1], depart[1:]):
            dur = np.hypot(*(b - a)) / V_MAX
            t = np.linspace(ta, tb, 40)
            if mode == "nominal":
                s = (t - ta) / max(tb - ta, 1e-12)
            elif mode == "early":
                s = np.clip((t - ta) / max(dur, 1e-12), 0, 1)
            else:
                s = np.clip((t - (tb - dur)) / max(dur, 1e-12), 0, 1)
            for off in offsets:
                out_p.append(a + s[:, None] * (b - a) + np.asarray(off))
                out_t.append(t)
    return np.vstack(out_p), np.concatenate(out_t)


def _assert_valid(fire, oracle, res, threshold):
    """Timed path: starts at the start time, windows need at most the planning speed, and the
    true field (FireField.sample) stays below ``threshold`` along it; collision-free."""
    assert res.found and res.reason == "ok"
    assert res.depart is not None and len(res.depart) == len(res.path)
    assert np.all(np.diff(res.depart) >= 0)
    seg = np.hypot(*np.diff(res.path, axis=0).T)
    assert np.all(seg <= oracle.config.plan_speed * np.diff(res.depart) + 1e-9)
    assert np.hypot(*(res.path[-1] - oracle.goal)) <= oracle.config.goal_radius + 1e-9
    assert res.cost == pytest.approx(res.depart[-1])
    pts, times = schedule_points(res.path, res.depart, 0.1)
    true = np.array([fire.sample(p[None], t)[0] for p, t in zip(pts, times)])
    assert true.max() < threshold
    assert res.max_temperature == pytest.approx(oracle.true_temperatures(pts, times).max(), abs=0.05)
    assert oracle.collision.segments_free(res.path[:-1], res.path[1:]).all()
    return true


# ------------------------------------------------------------------ the safety bound itself
def test_touched_nodes_bound_the_field_on_any_segment():
    """The field's max on a segment never exceeds the max over its touched nodes (random field,
    random segments, FireField's own bilinear sampling)."""
    rng = np.random.default_rng(3)
    temps = 20 + 500 * rng.random((2, 20, 40))
    fire = FireField.from_grid([0.0, 2.0], temps, (0.0, 0.0), CELL, bounds=ARENA)
    frame = fire.stored(0)
    for _ in range(300):
        a, b = rng.uniform([0.3, 0.3], [19.7, 9.7], size=(2, 2))
        if rng.random() < 0.3:  # along a grid line, or from a node
            b[1] = a[1] = 0.25 + 0.5 * rng.integers(1, 18)
        nodes = _touched(a / CELL - 0.5, b / CELL - 0.5)
        i, j = np.clip(nodes[:, 0], 0, 19), np.clip(nodes[:, 1], 0, 39)
        pts = a + np.linspace(0, 1, 400)[:, None] * (b - a)
        assert fire.sample(pts, 0.0).max() <= frame[i, j].max() + 1e-3


# ------------------------------------------------------------------ synthetic fires
def test_waits_for_a_sweeping_front_to_burn_out_then_goes():
    fire, oracle = _oracle(_sweep)
    res = oracle.plan(START, 0.0)
    true = _assert_valid(fire, oracle, res, CFG.plan_threshold)
    assert true.max() < 25.0  # it never even gets near the flames
    # it waits: a repeated waypoint held for a long time, before the strip
    waits = [(p, t1 - t0) for p, q, t0, t1 in zip(res.path[:-1], res.path[1:], res.depart[:-1], res.depart[1:])
             if np.array_equal(p, q)]
    assert max(w for _, w in waits) > 60.0
    assert all(p[0] < 6.0 for p, w in waits if w > 60.0)
    # and crosses only once the strip has burnt out (cell y burns until 2 y + 100 s)
    pts, times = schedule_points(res.path, res.depart, 0.1)
    inside = (pts[:, 0] > 5.5) & (pts[:, 0] < 14.5)
    assert np.all(times[inside] >= 2.0 * pts[inside, 1] + 100.0)
    assert 120.0 < res.cost < 200.0
    assert oracle.earliest_arrival(START, 0.0) == res.cost
    # any timing within the windows, and up to dilate cells off the line, is still safe
    off = 0.45
    pts, times = _timings(res.path, res.depart, ((0, 0), (off, off), (-off, off), (off, -off), (-off, -off)))
    assert max(fire.sample(p[None], t)[0] for p, t in zip(pts, times)) < CFG.plan_threshold


def test_a_wall_that_never_burns_out_leaves_no_route():
    _, oracle = _oracle(_wall)
    res = oracle.plan(START, 0.0)
    assert not res.found and res.reason == "no safe route exists on the true field"
    assert res.path.shape == (0, 2) and math.isinf(res.cost) and res.depart is None
    assert math.isinf(oracle.earliest_arrival(START, 0.0))
    # without the wall the same oracle set-up has a route
    assert math.isfinite(_oracle(_cold)[1].earliest_arrival(START, 0.0))


def test_goes_around_an_obstacle():
    box = Box(10.0, 5.0, 2.0, 6.0)  # leaves 2 m gaps at y < 2 and y > 8; the inflated robot is 1 m wide
    fire, oracle = _oracle(_cold, obstacles=[box])
    res = oracle.plan(START, 0.0)
    _assert_valid(fire, oracle, res, CFG.plan_threshold)
    length = np.hypot(*np.diff(res.path, axis=0).T).sum()
    assert length > 17.2  # around a corner of the inflated box: about 17.5 m, the straight line is 16 m
    assert np.any(np.abs(res.path[:, 1] - 5.0) > 3.4)  # through one of the gaps


@pytest.mark.parametrize("goal", [(18.0, 5.0), (18.0, 9.0), (14.0, 9.0)])
def test_cold_field_arrival_close_to_the_straight_line_time(goal):
    """Never faster than the planning speed; at most the lattice's worst direction (2/sqrt5 of
    it) plus two steps (the first hop and the step rounding) slower."""
    _, oracle = _oracle(_cold, goal=goal)
    straight = np.hypot(*(np.subtract(goal, START))) / CFG.plan_speed
    arrival = oracle.earliest_arrival(START, 10.0) - 10.0
    assert straight - CFG.goal_radius / CFG.plan_speed <= arrival <= straight * math.sqrt(5) / 2 + 2 * oracle.dt
    if goal == (18.0, 9.0):  # the (2, 1) direction: moves at the full planning speed
        assert arrival <= straight + 2 * oracle.dt


def test_deterministic():
    _, a = _oracle(_sweep)
    _, b = _oracle(_sweep)
    assert np.array_equal(a.arrival_steps, b.arrival_steps)
    ra, rb = a.plan(START, 3.0), b.plan(START, 3.0)
    assert np.array_equal(ra.path, rb.path) and np.array_equal(ra.depart, rb.depart) and ra.cost == rb.cost


def test_margins_make_it_conservative():
    """Without margins the search is permissive: never later, and the plan is still below the
    safety threshold itself."""
    fire, strict = _oracle(_sweep)
    _, loose = _oracle(_sweep, cfg=CFG.without_margins())
    assert loose.earliest_arrival(START, 0.0) <= strict.earliest_arrival(START, 0.0)
    _assert_valid(fire, loose, loose.plan(START, 0.0), CFG.threshold)


def test_start_cases_and_errors():
    _, oracle = _oracle(_cold, obstacles=[Box(10.0, 5.0, 2.0, 2.0)], t_start=5.0)
    assert oracle.plan((10.0, 5.0), 5.0).reason == "start position is in collision"
    res = oracle.plan(GOAL, 7.0)  # already at the goal
    assert res.found and len(res.path) == 2 and res.cost <= 7.0 + oracle.dt
    late = oracle.plan(START, 399.0)
    assert not late.found and "fire's end" in late.reason
    with pytest.raises(ValueError, match="before the precomputed start"):
        oracle.plan(START, 4.0)
    oracle.update_motes(np.zeros(3), np.zeros(3))  # readings are not needed
    oracle.add_onboard(np.zeros((16, 2)), np.zeros(16), 5.0)
    assert oracle.plan(START, 5.0).found


@pytest.mark.parametrize("bad, match", [
    (dict(speed=0.0), "speed must be positive"),
    (dict(speed_factor=1.5), r"speed_factor must be in \(0, 1\]"),
    (dict(threshold=float("nan")), "threshold must be a finite number"),
    (dict(threshold_margin=-1.0), "threshold_margin must be >= 0"),
    (dict(dilate=1.5), "dilate must be an integer"),
    (dict(time_margin=-0.1), "time_margin must be >= 0"),
    (dict(reach=0.5), "reach must be at least 1 cell"),
    (dict(goal_radius="x"), "goal_radius must be a finite number"),
])
def test_config_errors_are_one_line(bad, match):
    with pytest.raises(ValueError, match=match) as err:
        OracleConfig(**bad).validate()
    assert "\n" not in str(err.value)


def test_untimed_plan_results_keep_depart_none():
    assert PlanResult(False, np.zeros((0, 2)), math.inf, math.nan, "x").depart is None


# ------------------------------------------------------------------ a paper environment
def test_paper_environment_0_from_400_s():
    from simulation.environment import by_name
    from simulation.fire.field import fire_for

    env = by_name("0")
    fire = fire_for(env, progress=False)
    collision = CollisionWorld(env.obstacles, env.bounds, ROBOT_RADIUS, margin=0.2)
    oracle = SpaceTimeOracle(fire, collision, env.goal, OracleConfig(), t_start=400.0)
    res = oracle.plan((10.0, 10.0), 400.0)
    print(f"\nenvironment 0 from (10, 10) at 400 s: found {res.found} ({res.reason}), arrival {res.cost:.1f} s, "
          f"true peak {res.max_temperature:.1f} degC, {len(res.path)} waypoints, precomputed {oracle.nbytes / 1e6:.1f} MB")
    if res.found:
        for p, t in zip(res.path, res.depart):  # the true field at each waypoint time
            assert fire.sample(p[None], t)[0] < 70.0
        _assert_valid(fire, oracle, res, 70.0)
