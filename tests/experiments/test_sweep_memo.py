"""A sweep worker's roadmap memo: one build per environment and roadmap config, shared read-only."""
from __future__ import annotations

import numpy as np
import pytest

from experiments.config import RunConfig
from experiments.episode import Episode, run_episode
from experiments.jsonio import dumps
from experiments.study import runner


def arena(**run):
    return RunConfig.default(env="real-robot-arena", **run).replace("run", end_time=425.0)


def test_one_roadmap_per_environment_and_config():
    runner._ROADMAPS.clear()
    a = runner.worker_roadmap(arena(strategy="onboard"))
    b = runner.worker_roadmap(arena(strategy="border", query_range=1.5))
    c = runner.worker_roadmap(arena(strategy="onboard").replace("roadmap", seed=1))
    assert a is b and c is not a and not np.array_equal(a.nodes, c.nodes)
    with pytest.raises(ValueError):
        a.nodes[0, 0] = 0.0  # shared by runs: read-only


def test_memoised_roadmap_gives_the_same_result_and_must_match():
    runner._ROADMAPS.clear()
    cfg = arena(strategy="border", query_range=1.5)
    fire = runner.worker_fire(cfg)
    runner.worker_roadmap(arena(strategy="onboard"))  # built for another run of the set-up
    assert dumps(runner.run_cached(cfg)) == dumps(run_episode(cfg, fire=fire))
    other = runner.worker_roadmap(cfg.replace("roadmap", seed=1))
    with pytest.raises(ValueError, match="roadmap"):
        Episode(cfg, fire=fire, roadmap=other)


def test_memoised_world_is_a_fresh_copy_that_gives_the_same_run():
    runner._WORLDS.clear()
    cfg = arena(strategy="border", query_range=1.5)
    fire = runner.worker_fire(cfg)
    w1, w2 = runner.worker_world(cfg), runner.worker_world(cfg)
    assert len(runner._WORLDS) == 1 and w1.physics is not w2.physics
    assert w1.physics.model.ptr is not w2.physics.model.ptr  # each run its own model and data
    w1.set_wheel_speeds(3.0, 3.0)
    w1.step(50)
    assert w2.time == 0.0 and w2.pose() == runner.worker_world(cfg).pose()  # stepping one moves no other
    keep = {}
    fresh = run_episode(cfg, fire=fire, keep=keep)
    copied = Episode(cfg, fire=fire, world=w2)
    assert dumps(copied.run()) == dumps(fresh)
    assert copied.trajectory.tobytes() == keep["episode"].trajectory.tobytes()
    with pytest.raises(ValueError, match="world"):
        Episode(cfg, fire=fire, world=w1)  # stepped: not fresh
