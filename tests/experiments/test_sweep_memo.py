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
