"""The episode as named steps, the references (oracle, ideal) and why a run ended, on the small arena."""
import math

import numpy as np
import pytest

from experiments.cli import main
from experiments.episode import CAUSES, Episode, run_episode
from experiments.scenarios import arena_config


def test_one_step_at_a_time_advances_one_control_period():
    ep = Episode(arena_config(strategy="spatiotemporal"), bound=False)
    t0 = ep.t
    xy = ep.sense()
    assert not ep.check_end(xy)
    ep.receive()
    assert ep.network.queries, "the first query goes out at the start"
    ep.replan_if_due(xy)
    assert ep.plan is not None and ep.plan.found and ep.progress.replans == 1
    ep.control()
    ep.step_physics()
    assert ep.t == pytest.approx(t0 + ep.dt) and len(ep.trajectory) == 1
    for _ in range(40):
        assert not ep.step()
    assert ep.t == pytest.approx(t0 + 41 * ep.dt)
    assert ep.progress.replans >= 2  # every replan_period (2 s)


def test_oracle_waits_for_nothing_here_and_arrives_safely():
    """In the arena the danger never moves, so the oracle's best is a safe detour, driven in MuJoCo."""
    r = run_episode(arena_config(strategy="oracle"))
    assert r["success"] and r["cause"] == "success" and r["safe_route_existed"] is True
    assert r["messages_sent"] == 0 and r["max_temperature_c"] < 70.0


def test_without_network_the_route_was_believed_safe_and_was_not():
    """No ring and no network in the arena: the planner believes the straight route cool."""
    r = run_episode(arena_config(strategy="onboard"))
    assert not r["success"] and r["cause"] == "believed_safe"
    assert r["first_unsafe_estimated_peak_c"] < 70.0 <= r["first_unsafe_true_peak_c"]
    assert r["replans_believed_safe_were_not"] >= 1 and r["cause"] in CAUSES


def test_ideal_sensing_sees_the_square_without_a_network():
    r = run_episode(arena_config(strategy="ideal"))
    assert r["success"] and r["messages_sent"] == 0 and r["messages_delivered"] == 0


def test_a_robot_that_meets_its_limit_is_destroyed():
    cfg = arena_config(strategy="onboard").replace("run", robot_limit_c=100.0)
    r = run_episode(cfg)
    assert r["end_reason"] == "destroyed" and not r["reached"] and r["max_temperature_c"] >= 100.0


def test_true_peak_reads_the_field_when_the_robot_would_pass():
    ep = Episode(arena_config(strategy="onboard"), bound=False)
    sq = ep.env.hot_zones[0]
    through = np.array([[sq.cx, sq.cy - 1.0], [sq.cx, sq.cy + 1.0]])
    beside = through - [1.2, 0.0]  # the free side of the room
    assert ep.true_peak(through) >= ep.env.hot_zone_temperature_c - 1e-6
    assert ep.true_peak(beside) < 70.0


@pytest.mark.parametrize("argv, says", [
    (["run", "--strategy", "magic"], "invalid choice"),
    (["run", "--set", "run.robot_limit_c=-5"], "run.robot_limit_c"),
    (["run", "--set", "run.robot_limit_c=60"], "above run.safety_threshold"),
    (["run", "--strategy", "oracle", "--set", "fire.source=fds:/nonexistent/fds-output"], "/nonexistent/fds-output"),
    (["run", "--set", "network.border_threshold=50"], "set run.safety_threshold instead"),
    (["run", "--set", "oracle.speed=1"], "set run.max_speed instead"),
])
def test_bad_input_is_one_line_and_exit_2(capsys, argv, says):
    with pytest.raises(SystemExit) if argv[1] == "--strategy" and argv[2] == "magic" else _no_raise() as ctx:
        code = main(argv)
    code = ctx.value.code if isinstance(ctx, pytest.ExceptionInfo) else code
    err = capsys.readouterr().err.strip()
    assert code == 2 and says in err and len(err.splitlines()) == 1, err


class _no_raise:
    def __enter__(self):
        return None

    def __exit__(self, *exc):
        return False


def test_causes_are_a_fixed_vocabulary():
    assert CAUSES[0] == "success" and len(set(CAUSES)) == len(CAUSES)
    assert not math.isnan(len(CAUSES))
