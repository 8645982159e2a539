"""The episode bench's side-by-side clock (MuJoCo alone stepped between stretches of the episode)
leaves the episode's result as ``Episode.run`` gives it, and times the same simulated duration."""
import json

import pytest

from experiments.bench.episode import _interleaved
from experiments.episode import Episode
from experiments.scenarios import arena_config
from simulation.world import RobotWorld


def test_interleaved_run_gives_the_episodes_own_result():
    cfg = arena_config(strategy="border")
    cfg = cfg.replace("run", end_time=cfg.run.start_time + 12.3)  # not a whole number of stretches
    alone = Episode(cfg, bound=False).run()
    ep = Episode(cfg, bound=False)
    world = RobotWorld(ep.env, timestep=cfg.run.physics_dt)
    world.set_wheel_speeds(2.0, 2.1)
    result, clocks = _interleaved(ep, world, every=20)
    assert json.dumps(result, sort_keys=True) == json.dumps(alone, sort_keys=True)
    assert all(c > 0 for c in clocks)
    # the bare world stepped whole stretches (13 s) and its time is scaled to the episode's 12.3 s
    assert world.time == pytest.approx(13.0, abs=1e-6)
