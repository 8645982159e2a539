"""The policies in the closed loop (MuJoCo robot, ideal sensing) on a synthetic wall of fire that
crosses the arena: the paper's robot drives into it, the wait policy's waits somewhere cool and
leaves once it has passed, the predictive policy's gets through too."""
import numpy as np
import pytest

from experiments.config import POLICIES, RunConfig
from experiments.episode import Episode
from simulation.environment import Environment, save
from simulation.fire.field import FireField

ARENA = (0.0, 0.0, 60.0, 30.0)
SPEED, BURN = 0.2, 75.0  # m/s eastwards; s each place burns
T_START, T_END = 150.0, 700.0


def _wall_temp(X, Y, t):
    """The wall: x in [0.5 + SPEED (t - BURN), 0.5 + SPEED t] at 400 degC, pre-heating ahead and
    behind (20 + 50 exp(-d / 8 m) degC at d m)."""
    front, tail = 0.5 + SPEED * t, 0.5 + SPEED * (t - BURN)
    d = np.maximum(np.maximum(tail - X, X - front), 0.0)
    return np.where(d == 0.0, 400.0, 20.0 + 50.0 * np.exp(-d / 8.0))


@pytest.fixture(scope="module")
def world(tmp_path_factory):
    env = Environment(name="fire-wall", bounds=ARENA, start=(5.0, 15.0), goal=(55.0, 15.0), ignition=(0.5, 15.0),
                      motes=tuple((float(x), float(y)) for y in range(0, 31, 10) for x in range(0, 61, 10)))
    path = tmp_path_factory.mktemp("env") / "fire-wall.toml"
    save(env, path)
    times = np.arange(0.0, T_END + 1e-9, 2.0)
    X, Y = np.meshgrid(np.arange(60) + 0.5, np.arange(30) + 0.5)
    fire = FireField.from_grid(times, np.stack([_wall_temp(X, Y, t) for t in times]), (0.0, 0.0), 1.0, bounds=ARENA)
    return str(path), env, fire


def _run(world, policy, **policy_fields):
    path, env, fire = world
    cfg = RunConfig.default(env=path, strategy="ideal", policy=policy, start_time=T_START, end_time=T_END)
    cfg = cfg.replace("roadmap", n_nodes=50)
    if policy_fields:
        cfg = cfg.replace("policy", **policy_fields)
    ep = Episode(cfg, fire=fire, bound=False)
    log = []
    while not ep.step():
        log.append((ep.t, *ep.world.pose()[:2], ep.waiting))
    return ep, np.array(log, float)


def test_the_policies_are_a_fixed_vocabulary():
    assert POLICIES == ("paper", "wait", "predictive")
    with pytest.raises(ValueError, match="^run.policy: must be one of paper, wait, predictive, got 'brave'$"):
        RunConfig.default(policy="brave")
    with pytest.raises(ValueError, match="policy.threshold follows run.safety_threshold"):
        RunConfig.default().with_overrides(["policy.threshold=50"])


def test_paper_robot_drives_into_the_wall(world):
    ep, _ = _run(world, "paper")
    r = ep.result()
    assert not r.success and r.max_temperature_c >= 70.0 and r.wait_s == 0.0


def test_wait_robot_holds_somewhere_cool_and_leaves_once_the_wall_has_passed(world):
    ep, log = _run(world, "wait")
    r = ep.result()
    assert r.success and r.reached and r.max_temperature_c < 70.0
    held = log[log[:, 3] > 0]
    assert len(held) and r.wait_s == pytest.approx(len(held) * ep.dt)
    motes = ep.motes
    for t, x, y, _ in held[::20]:  # where it holds, no mote within its 10 m disc is hot
        hot = motes[ep.fire.sample(motes, t, clamp=True) >= 70.0]
        assert len(hot) == 0 or np.hypot(*(hot - [x, y]).T).min() > 10.0
    # it leaves once the wall has passed: its tail leaves the goal's x at (55 - 0.5) / SPEED + BURN
    # = 347 s, and the goal's motes (10 m discs) are cool some 50 s before
    assert held[-1, 0] >= (55.0 - 0.5) / SPEED + BURN - 60.0
    assert r.end_reason == "reached_goal"


def test_predictive_robot_gets_through_too(world):
    ep, log = _run(world, "predictive")
    r = ep.result()
    assert r.success and r.max_temperature_c < 70.0
    assert r.travel_time_s < T_END - T_START


@pytest.mark.parametrize("policy", ["wait", "predictive"])
def test_waiting_without_a_limit_runs_and_gets_through(world, policy):
    ep, log = _run(world, policy, max_wait=float("inf"))
    r = ep.result()
    assert r.success and r.max_temperature_c < 70.0 and r.cause == "success"


@pytest.mark.parametrize("before_end", [1.0, 2.0, 3.0, 4.0])
def test_a_run_to_the_fire_s_last_frame_ends_there_without_reading_past_it(world, before_end):
    path, env, fire = world
    cfg = RunConfig.default(env=path, strategy="ideal", start_time=T_END - before_end, end_time=T_END)
    ep = Episode(cfg.replace("roadmap", n_nodes=50), fire=fire, bound=False)
    r = ep.run()
    assert r["end_reason"] == "end_of_fire" and r["status"] == "ok", r.get("error")
