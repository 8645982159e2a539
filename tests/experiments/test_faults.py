"""Injected faults: every run completes, its result says what happened, nothing is NaN.

The matrix runs on the small arena (seconds per run) and, for the network faults, on a paper
environment with a shortened horizon. ``firenav sweep --preset faults`` runs it at full size.
"""
import math

import pytest

from experiments.scenarios import arena_config
from experiments.config import RunConfig
from experiments.episode import Episode, run_episode

FAULTS = {
    "failures 0%": {"network": {"failure_rate": 0.0}},
    "failures 10%": {"network": {"failure_rate": 0.1, "failure_time": 5.0}},
    "failures 30%": {"network": {"failure_rate": 0.3, "failure_time": 5.0}},
    "failures 50%": {"network": {"failure_rate": 0.5, "failure_time": 5.0}},
    "loss 0%": {"network": {"loss": 0.0}},
    "loss 50%": {"network": {"loss": 0.5}},
    "loss 90%": {"network": {"loss": 0.9}},
    "lying 10%": {"network": {"lying_fraction": 0.1, "lie_mode": "stuck", "lie_value": 20.0}},
    "every mote dead": {"network": {"failure_rate": 1.0, "failure_time": 0.0}},
    "robot mote out of range": {"network": {"radio_range": 0.05}},
}


def finite(result):
    for k, v in result.items():
        if isinstance(v, float):
            assert math.isfinite(v), (k, v)


def with_fault(cfg, fault):
    d = cfg.to_dict()
    for section, fields in fault.items():
        d[section].update(fields)
    return RunConfig.from_dict(d)


@pytest.mark.parametrize("name", list(FAULTS))
def test_arena_faults_complete(name):
    cfg = with_fault(arena_config(strategy="spatiotemporal").replace("run", stall_timeout=30.0), FAULTS[name])
    r = run_episode(cfg)
    finite(r)
    assert r["status"] == "ok"
    assert r["end_reason"] in ("reached_goal", "stall_timeout", "no_path_timeout", "end_of_fire")
    if name in ("every mote dead", "robot mote out of range"):
        assert r["messages_delivered"] == 0  # nothing reaches the robot...
        assert r["reached"]  # ...and it still drives (planning on what it knows: nothing)
    if name == "loss 0%":
        assert r["success"]


@pytest.mark.parametrize("name", ["failures 30%", "loss 90%", "lying 10%", "every mote dead"])
def test_paper_environment_faults_complete(name):
    base = RunConfig.default(env="0", strategy="border", query_range=50.0)
    fault = {k: dict(v) for k, v in FAULTS[name].items()}
    if "failure_time" in fault.get("network", {}):
        fault["network"]["failure_time"] = base.run.start_time + fault["network"]["failure_time"]
    cfg = with_fault(base.replace("run", end_time=base.run.start_time + 30.0), fault)
    r = run_episode(cfg)
    finite(r)
    assert r["status"] == "ok" and r["end_reason"] == "end_of_fire"
    assert r["messages_sent"] > 0


def test_goal_cut_off_holds_and_times_out():
    """Every route hotter than hold_above: the robot holds, retries, and ends on the timeout."""
    cfg = arena_config(strategy="spatiotemporal").replace("planner", mote_radius=1.6)
    cfg = cfg.replace("run", hold_above=70.0, stall_timeout=15.0)
    ep = Episode(cfg)
    r = ep.run()
    finite(r)
    assert r["end_reason"] == "no_path_timeout" and not r["reached"]
    assert r["no_path_replans"] >= 10
    # it set off before the first readings arrived, then held still until the timeout
    traj = ep.trajectory
    late = traj[traj[:, 0] > traj[-1, 0] - 10.0]
    assert abs(late[:, 1:3] - late[-1, 1:3]).max() < 0.02


def test_physics_warning_marks_run_failed():
    ep = Episode(arena_config(strategy="spatiotemporal"))
    ep.world.physics.data.qvel[:] = 1e12  # provoke MuJoCo's own bad-qvel warning
    r = ep.run()
    assert r["status"] == "failed" and r["end_reason"] == "physics_instability"
    assert "mjWARN_BADQVEL" in r["error"]
    finite(r)
