"""The wait and predictive policies on synthetic fires (``FireField.from_grid``) read by an ideal
mote grid: what each plans, where it waits, and how well the front model predicts."""
import numpy as np
import pytest

from planning import CollisionWorld, PlannerConfig, PlanResult, Roadmap, RoadmapConfig
from planning.policies import FrontModel, PolicyConfig, make_planner
from planning.policies.schedule import robot_schedule
from planning.policies.wait import GAVE_UP, NO_REFUGE, WAITING
from simulation.fire.field import FireField

ROBOT_RADIUS = 0.3  # m, a disc robot for these tests
SPEED = 0.333  # m/s
CELL = 1.0  # m, the synthetic fires' grid
READ_EVERY = 2.0  # s between the motes' readings
THRESHOLD = 70.0


def _grid_motes(arena, spacing=10.0):
    xs = np.arange(arena[0], arena[2] + 1e-9, spacing)
    ys = np.arange(arena[1], arena[3] + 1e-9, spacing)
    return np.array([(x, y) for y in ys for x in xs])


def _field(temp, arena, t_end):
    """FireField on ``arena`` (1 m cells, frames every 2 s) from temp(X, Y, t) -> degC."""
    times = np.arange(0.0, t_end + 1e-9, 2.0)
    nx, ny = int((arena[2] - arena[0]) / CELL), int((arena[3] - arena[1]) / CELL)
    X, Y = np.meshgrid(arena[0] + (np.arange(nx) + 0.5) * CELL, arena[1] + (np.arange(ny) + 0.5) * CELL)
    return FireField.from_grid(times, np.stack([temp(X, Y, t) for t in times]), (arena[0], arena[1]), CELL,
                               bounds=arena)


def _band(x0, x1, speed, burn, hot=300.0):
    """A strip x0 <= x <= x1 that a front crosses northwards at ``speed`` m/s, at the first row of
    cell centres (y = 0.5 m, what a mote at y = 0 reads) at t = 0; each cell burns (``hot`` degC)
    for ``burn`` s; elsewhere the pre-heating of a fire front, 20 + 50 exp(-d / 8 m) degC at d m
    from the burning cells."""
    def temp(X, Y, t):
        top, bottom = 0.5 + speed * t, 0.5 + speed * (t - burn)
        dx = np.maximum(np.maximum(x0 - X, X - x1), 0.0)
        dy = np.maximum(np.maximum(bottom - Y, Y - top), 0.0)
        d = np.hypot(dx, dy) if top >= 0 else np.full(X.shape, np.inf)
        return np.where(d == 0.0, hot, 20.0 + 50.0 * np.exp(-d / 8.0))
    return temp


class _Setup:
    """A roadmap on an open arena, a mote grid and a synthetic fire the motes read."""

    def __init__(self, arena, temp, t_end, start, goal, n_nodes=80, seed=0):
        self.arena, self.start, self.goal = arena, np.asarray(start, float), np.asarray(goal, float)
        self.fire = _field(temp, arena, t_end)
        self.collision = CollisionWorld((), arena, ROBOT_RADIUS, margin=0.2)
        self.roadmap = Roadmap.build(self.collision, RoadmapConfig(n_nodes=n_nodes, seed=seed))
        self.motes = _grid_motes(arena)

    def planner(self, policy, **kw):
        cfg = PolicyConfig(threshold=THRESHOLD, speed=SPEED, **kw)
        return make_planner(policy, self.roadmap, self.collision, self.goal, self.motes, PlannerConfig(), cfg)

    def readings(self, t):
        """(temps, status, times) of every mote at fire time t (read now)."""
        temps = self.fire.sample(self.motes, t, clamp=True)
        return temps, np.zeros(len(self.motes), bool), np.full(len(self.motes), float(t))

    def feed(self, planners, t_from, t_to):
        """Every mote's reading every READ_EVERY s from t_from to t_to, to every planner."""
        for t in np.arange(t_from, t_to + 1e-9, READ_EVERY):
            for pl in planners:
                pl.update_motes(*self.readings(t))

    def crossings(self) -> np.ndarray:
        """(M,) true fire time (s) each mote site first reaches the threshold (inf: never),
        interpolated between the field's 2 s frames."""
        T = np.stack([self.fire.sample(self.motes, t, clamp=True) for t in self.fire.times])
        out = np.full(len(self.motes), np.inf)
        for i in np.flatnonzero((T >= THRESHOLD).any(axis=0)):
            k = int(np.argmax(T[:, i] >= THRESHOLD))
            t0, t1, a, b = self.fire.times[k - 1], self.fire.times[k], T[k - 1, i], T[k, i]
            out[i] = t0 + (THRESHOLD - a) / (b - a) * (t1 - t0) if k else self.fire.times[0]
        return out

    def true_peak(self, plan: PlanResult, t0: float) -> float:
        """The hottest true temperature (degC) a robot driving ``plan`` from t0 at SPEED meets."""
        pts, times = robot_schedule(plan.path, plan.depart, t0, SPEED, spacing=0.25)
        return float(self.fire.sample_along(pts, times).max())


# ------------------------------------------------------------------ a front that sweeps the direct route
#: The band: a strip x in [15, 65] of an 80 m x 60 m arena, crossed northwards at 0.04 m/s (it
#: reaches the direct route, y = 25, at about t = 612 s), burning 400 s per cell.
SWEEP = dict(arena=(0.0, 0.0, 80.0, 60.0), temp=_band(15.0, 65.0, 0.04, 400.0), t_end=1400.0,
             start=(5.0, 25.0), goal=(75.0, 25.0))
T_PLAN = 460.0  # s: the motes at y = 20 cross at 475 s, so the paper's estimate of the direct route is still cool
T_FRONT = 600.0  # s: two rows of motes have been seen to cross


@pytest.fixture(scope="module")
def sweep():
    return _Setup(**SWEEP)


def test_predictive_takes_the_route_the_front_will_not_reach_and_the_paper_does_not(sweep):
    """At T_PLAN the front is 6 m short of the direct route and will cross it while the robot is in
    the strip; the paper's planner sees nothing yet."""
    # (only one row of motes has been seen to cross, so the front's speed is the prior's: here, right;
    # and the crossing is 2 to 3 minutes ahead, so the prediction is trusted that far)
    paper, predictive = sweep.planner("paper"), sweep.planner("predictive", front_speed=0.04, trust=300.0)
    sweep.feed([paper, predictive], 0.0, T_PLAN)
    a, b = paper.plan(sweep.start, T_PLAN), predictive.plan(sweep.start, T_PLAN)
    assert a.found and b.found and b.depart is not None
    # the paper's route is estimated cool (nothing near it has crossed yet) and drives into the front
    assert a.max_temperature < THRESHOLD <= sweep.true_peak(a, T_PLAN)
    assert np.all(np.abs(a.path[:, 1] - 25.0) < 12.0)  # it stays near the straight line
    # the predictive route (timed, waits included) is one the front does not reach in time
    assert b.max_temperature < THRESHOLD and sweep.true_peak(b, T_PLAN) < THRESHOLD
    assert np.hypot(*(b.path[-1] - sweep.goal)) < 1e-9
    # it knows why: the motes at y = 20 and 30 in the strip are predicted to be reached when they are
    arrive, _ = predictive.last_prediction
    in_strip = (sweep.motes[:, 0] >= 20) & (sweep.motes[:, 0] <= 60)
    true = sweep.crossings()
    for y in (20.0, 30.0):  # (the row at y = 20, 15 s from crossing, is bounded by its reading)
        sel = in_strip & (sweep.motes[:, 1] == y)
        assert np.abs(arrive[sel] - true[sel]).max() <= 10.0


def test_prediction_error_on_a_constant_speed_front_is_within_a_reading_period_and_the_speed_error():
    """Front at 0.04 m/s over the mote grid, read every 2 s: the crossing times are bracketed to a
    reading period, the speed is the grid spacing over the crossing interval, so a mote d m ahead
    is predicted within 2 s + d |dv| / v**2 s; here the bound is 5 s up to 30 m ahead."""
    s = _Setup(**SWEEP)
    model = FrontModel(s.motes, THRESHOLD, front_speed=0.2, burn_s=100.0)  # priors far off on purpose
    for t in np.arange(0.0, T_FRONT + 1e-9, READ_EVERY):
        model.observe(*s.readings(t), t)
    assert model.speed() == pytest.approx(0.04, rel=0.01)
    in_strip = (s.motes[:, 0] >= 20) & (s.motes[:, 0] <= 60)
    arrive, true = model.arrival(T_FRONT), s.crossings()
    for y in (30.0, 40.0, 50.0):  # 10, 20 and 30 m ahead of the last crossed row
        sel = in_strip & (s.motes[:, 1] == y)
        assert np.abs(arrive[sel] - true[sel]).max() <= 5.0
    # the rows already crossed keep their crossing times (within a reading period)
    for y in (10.0, 20.0):
        sel = in_strip & (s.motes[:, 1] == y)
        assert np.abs(model.t_hot[sel] - true[sel]).max() <= READ_EVERY
    # burn-out: the spells read at y = 0 (first read hot at t = 0) give the 400 s burn
    assert model.burn_duration() == pytest.approx(400.0, abs=2 * READ_EVERY)
    # the model does not know where the fuel is: motes off the strip are predicted to be reached too
    # (the safe side), but not before the strip's motes of their row
    for y in (30.0, 40.0, 50.0):
        row = s.motes[:, 1] == y
        assert arrive[row & ~in_strip].min() >= arrive[row & in_strip].max()


def test_a_mote_that_went_missing_after_warming_is_a_crossing():
    m = FrontModel(np.array([[0.0, 0.0], [10.0, 0.0]]), THRESHOLD, 0.05, 300.0)
    m.observe([40.0, 20.0], [False, False], [100.0, 100.0], 100.0)
    m.observe([40.0, 20.0], [True, False], [100.0, 110.0], 130.0)
    assert m.crossed.tolist() == [True, False] and m.t_hot[0] == 100.0
    assert m.arrival(130.0)[1] == pytest.approx(max(100.0 + 10.0 / 0.05, 110.0 + 422.0))  # 20 degC: no sooner
    m.observe([25.0, 20.0], [False, False], [140.0, 140.0], 140.0)  # heard again, cool: it was not fire
    assert not m.crossed[0]


def test_a_mote_listed_alive_after_its_last_reading_brackets_its_crossing_from_the_listing():
    """Border-response networks list quiet motes alive (below the threshold) without readings: the
    crossing lies between the last listing and the hot reading, not the old reading."""
    m = FrontModel(np.array([[0.0, 0.0], [10.0, 0.0]]), THRESHOLD, 0.05, 300.0)
    m.observe([30.0, 30.0], [False, False], [100.0, 100.0], 100.0, heard=[100.0, 100.0])
    m.observe([30.0, 30.0], [False, False], [100.0, 100.0], 300.0, heard=[300.0, 290.0])  # listed at 300 / 290
    m.observe([230.0, 30.0], [False, True], [310.0, 100.0], 320.0, heard=[310.0, 290.0])
    assert m.bracketed[0] and 300.0 <= m.t_hot[0] <= 310.0
    assert m.t_hot[0] == pytest.approx(300.0 + (THRESHOLD - 30.0) / 200.0 * 10.0)
    assert m.t_hot[1] == 290.0  # gone missing: crossed when last known alive
    plain = FrontModel(np.array([[0.0, 0.0], [10.0, 0.0]]), THRESHOLD, 0.05, 300.0)
    plain.observe([30.0, 30.0], [False, False], [100.0, 100.0], 100.0)
    plain.observe([230.0, 30.0], [False, True], [310.0, 100.0], 320.0)
    assert plain.t_hot.tolist() == [pytest.approx(100.0 + (THRESHOLD - 30.0) / 200.0 * 210.0), 100.0]


# ------------------------------------------------------------------ a wall of fire that passes
def _wall(speed, burn, hot=400.0):
    """A front across the whole arena height moving east at ``speed`` m/s (at x = 0.5 m at t = 0);
    each cell burns (``hot`` degC) for ``burn`` s, then cools; pre-heating as ``_band``."""
    def temp(X, Y, t):
        front, tail = 0.5 + speed * t, 0.5 + speed * (t - burn)
        d = np.maximum(np.maximum(tail - X, X - front), 0.0)
        return np.where(d == 0.0, hot, 20.0 + 50.0 * np.exp(-d / 8.0))
    return temp


#: A 15 m deep wall of fire crossing a 60 m x 30 m arena eastwards at 0.2 m/s (faster than the
#: robot can follow is not needed: it is slower, but there is no way round it): at t = 150 s it
#: spans x in [15.5, 30.5]; it has passed the goal (55, 15) at about t = 350 s.
WALL = dict(arena=(0.0, 0.0, 60.0, 30.0), temp=_wall(0.2, 75.0), t_end=700.0,
            start=(5.0, 15.0), goal=(55.0, 15.0), n_nodes=50)
T_WALL = 150.0


@pytest.fixture(scope="module")
def wall():
    return _Setup(**WALL)


def test_wait_holds_at_a_cool_place_and_leaves_once_the_fire_has_passed(wall):
    pl = wall.planner("wait")
    xy = wall.start.copy()
    wall.feed([pl], 0.0, T_WALL - READ_EVERY)
    hot_motes = lambda t: wall.motes[wall.readings(t)[0] >= THRESHOLD]
    waited, left = [], None
    for t in np.arange(T_WALL, 600.0, READ_EVERY):
        pl.update_motes(*wall.readings(t))
        plan = pl.plan(xy, t)
        assert plan.found
        if plan.reason == WAITING:
            assert plan.depart is not None and plan.depart[-1] > t
            refuge = plan.path[-1]
            # a cool place: outside every hot mote's 10 m disc, and the way there is estimated safe
            assert np.hypot(*(hot_motes(t) - refuge).T).min() > 10.0
            assert plan.max_temperature < THRESHOLD and pl.paper.temperature_at(refuge[None])[0] < THRESHOLD - 20.0
            assert wall.true_peak(plan, t) < THRESHOLD
            xy = refuge  # the robot drives there and holds
            waited.append(t)
        else:
            left = (t, plan)
            break
    assert waited and waited[0] == T_WALL  # every route crossed the fire from the start
    t_left, go = left
    burnt = wall.crossings()  # the motes on the way have cooled again by the time it leaves
    assert 300.0 <= t_left <= 400.0 and go.depart is None and go.reason == "ok"  # the paper's route again
    assert go.max_temperature < THRESHOLD and wall.true_peak(go, t_left) < THRESHOLD
    # the paper's planner, meanwhile, drives into the fire at the start
    fresh = wall.planner("paper")
    wall.feed([fresh], 0.0, T_WALL)
    assert wall.true_peak(fresh.plan(wall.start, T_WALL), T_WALL) >= THRESHOLD


def test_predictive_follows_the_wall_once_it_has_burnt_out(wall):
    pl = wall.planner("predictive")
    wall.feed([pl], 0.0, T_WALL)
    plan = pl.plan(wall.start, T_WALL)
    assert plan.found and plan.depart is not None and plan.reason == "ok"
    assert np.hypot(*(plan.path[-1] - wall.goal)) < 1e-9
    assert plan.max_temperature < THRESHOLD and wall.true_peak(plan, T_WALL) < THRESHOLD
    # it has learnt from the cooled motes how long a place burns (75 s), not the prior's 450 s
    assert pl.front.burn_duration() == pytest.approx(75.0, abs=10.0)  # (sites read between cells: up to a cell longer)


def test_wait_without_a_refuge_and_after_max_wait_says_so(wall):
    pl = wall.planner("wait", max_wait=20.0)
    wall.feed([pl], 0.0, T_WALL)
    assert pl.plan(wall.start, T_WALL).reason == WAITING
    assert pl.plan(wall.start, T_WALL + 10.0).reason == WAITING
    gone = pl.plan(wall.start, T_WALL + 22.0)
    assert gone.reason == GAVE_UP and gone.depart is None and gone.max_temperature >= THRESHOLD
    assert pl.plan(wall.start, T_WALL + 24.0).reason == GAVE_UP  # and it does not start waiting again
    strict = wall.planner("wait", margin=60.0)  # safe below 10 degC: nowhere
    wall.feed([strict], 0.0, T_WALL)
    assert strict.plan(wall.start, T_WALL).reason == NO_REFUGE


def test_bad_policy_input_is_one_line():
    with pytest.raises(ValueError, match="^policy must be one of"):
        make_planner("patient", None, None, None, None, None, PolicyConfig())
    for bad, match in ((dict(margin=-1.0), "margin"), (dict(time_step=0.0), "time_step"),
                       (dict(phase=5.0, time_step=10.0), "time_step <= phase"), (dict(max_wait=0.0), "max_wait"),
                       (dict(know_ignition=1), "know_ignition")):
        with pytest.raises(ValueError, match=match) as e:
            PolicyConfig(**bad).validate()
        assert "\n" not in str(e.value)


def test_a_schedule_that_waits_for_good_ends_at_the_horizon_still_holding():
    path = np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 0.0], [8.0, 0.0]])
    pts, times = robot_schedule(path, np.array([10.0, 22.0, np.inf, np.inf]), 10.0, 0.5, spacing=0.5, end=100.0)
    assert times[-1] == 100.0 and np.all(np.diff(times) > 0)
    assert np.allclose(pts[-1], [4.0, 0.0]) and pts[:, 0].max() == 4.0  # never drives the last step
    pts, times = robot_schedule(path, np.array([10.0, 22.0, 40.0, 40.0]), 10.0, 0.5, spacing=0.5, end=100.0)
    assert np.allclose(pts[-1], [8.0, 0.0]) and times[-1] == pytest.approx(48.0)


def test_wait_forgets_motes_missing_longer_than_forget_missing():
    """A wall of missing motes across the arena (how a burnt-out region looks) blocks every route
    for good in the paper's estimate; with forget_missing the wait policy stops believing it."""
    s = _Setup(arena=(0.0, 0.0, 60.0, 30.0), temp=lambda X, Y, t: np.full(X.shape, 20.0), t_end=10.0,
               start=(5.0, 15.0), goal=(55.0, 15.0), n_nodes=60)
    temps = np.full(len(s.motes), 25.0)
    missing = np.isin(s.motes[:, 0], (30.0,))  # the column x = 30 m: no way round it
    keeps, forgets = s.planner("wait", forget_missing=float("inf")), s.planner("wait", forget_missing=300.0)
    for pl in (keeps, forgets):
        pl.update_motes(temps, missing, np.zeros(len(temps)))
        assert pl.plan(s.start, 100.0).reason == WAITING  # newly missing: every route is hot
    assert keeps.plan(s.start, 500.0).reason == WAITING
    plan = forgets.plan(s.start, 500.0)  # 400 s missing: forgotten
    assert plan.reason == "ok" and plan.max_temperature < THRESHOLD
    with pytest.raises(ValueError, match="^forget_missing must be > 0 s"):
        PolicyConfig(forget_missing=0.0).validate()
