"""``FireNav-v0``: Gymnasium's own checker, reproducible resets, the heuristic agent to the end."""
from __future__ import annotations

import tomllib
import warnings

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import experiments.gym  # noqa: F401  (registers FireNav-v0)
from experiments.gym import ENV_ID, register_envs
from experiments.gym.agents import HeuristicAgent, RandomAgent
from experiments.gym.env import FireNavEnv
from experiments.gym.reward import RewardWeights, heat_exposure, step_reward

#: A short horizon: the robot sets off at 400 s of fire time and the run ends 60 s later.
SHORT = {"run": {"end_time": 460.0}}


def make(**kw):
    kw.setdefault("config", SHORT)
    return gymnasium.make(ENV_ID, env_id=kw.pop("env_id", 1), strategy=kw.pop("strategy", "border"),
                          query_range=kw.pop("query_range", 50), **kw)


def test_check_env_passes_without_warnings():
    env = make(render_mode="rgb_array", render_size=(320, 240))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env.unwrapped)  # with its spec (set by make): the render modes are checked too
    gym_warnings = [str(w.message) for w in caught if "gymnasium" in w.filename]
    assert gym_warnings == []
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (240, 320, 3) and frame.dtype == np.uint8 and frame.std() > 5
    env.close()


def test_same_seed_same_episode():
    env = make()

    def rollout(seed):
        obs, info = env.reset(seed=seed)
        out = [obs]
        for k in range(6):
            obs, reward, *_ = env.step([1.0, 0.4 * np.sin(k)])
            out.append(obs)
        return out, env.unwrapped.episode.cfg.run.seed, info

    a, seed_a, info = rollout(7)
    b, seed_b, _ = rollout(7)
    c, seed_c, _ = rollout(8)
    assert seed_a == seed_b != seed_c
    for oa, ob in zip(a, b):
        for k in oa:
            np.testing.assert_array_equal(oa[k], ob[k])
    assert info["motes_xy"].shape == (len(a[0]["mote_temp"]), 2)
    env.close()


def test_heuristic_agent_runs_to_the_end():
    env = make()
    agent = HeuristicAgent()
    obs, info = env.reset(seed=0)
    agent.reset(info["motes_xy"])
    start_dist = info["distance_m"]
    steps, total = 0, 0.0
    while True:
        obs, reward, terminated, truncated, info = env.step(agent(obs))
        steps += 1
        total += reward
        assert env.observation_space.contains(obs)
        if terminated or truncated:
            break
    assert truncated and not terminated and info["end_reason"] == "end_of_fire"
    assert steps == 120  # 60 s in steps of 10 control periods of 0.05 s
    assert info["t"] == pytest.approx(460.0)
    gained = start_dist - info["distance_m"]
    assert gained > 10.0  # it drove toward the goal (0.333 m/s for 60 s is 20 m)
    assert total == pytest.approx(gained, abs=1e-6)  # no heat met in the first minute: progress only
    assert info["messages_sent"] > 0 and obs["mote_status"].any()  # the network answered its queries
    result = info["result"]
    assert result["status"] == "ok" and result["travel_time_s"] == pytest.approx(60.0)
    assert result["messages_sent"] == info["messages_sent"]
    env.close()


def test_onboard_has_no_network_and_random_agent_runs():
    env = make(strategy="onboard", config={"run": {"end_time": 420.0}})
    agent = RandomAgent(env.action_space, seed=0)
    obs, _ = env.reset(seed=1)
    done = False
    while not done:
        obs, _, terminated, truncated, info = env.step(agent(obs))
        done = terminated or truncated
    assert info["messages_sent"] == 0 and not obs["mote_status"].any()
    assert obs["ring"].min() > 0  # the ring was read
    env.close()


def test_reset_options_change_one_episode():
    env = make()
    env.reset(seed=0, options={"config": {"run": {"env": "4", "seed": 5}}})
    cfg = env.unwrapped.episode.cfg
    assert cfg.run.env == "4" and cfg.run.seed == 5
    env.reset(seed=0)
    assert env.unwrapped.episode.cfg.run.env == "1"
    with pytest.raises(ValueError, match="end_time must stay"):
        env.reset(options={"config": {"run": {"end_time": 500.0}}})
    with pytest.raises(ValueError, match="unknown key"):
        env.reset(options={"env": "4"})
    env.close()


@pytest.mark.parametrize("kwargs, match", [
    ({"strategy": "oracle"}, "strategy: must be one of onboard"),
    ({"action_steps": 0}, "action_steps"),
    ({"reward": {"speed": 1.0}}, "unknown weight 'speed'"),
    ({"reward": {"heat": -1.0}}, "reward.heat"),
    ({"render_mode": "human"}, "render_mode"),
    ({"config": {"run": {"bogus": 1}}}, "bogus"),
    ({"query_range": "near"}, "query_range"),
])
def test_bad_arguments_are_one_line_errors(kwargs, match):
    with pytest.raises(ValueError, match=match) as exc:
        FireNavEnv(env_id=1, **{"config": SHORT, **kwargs})
    assert "\n" not in str(exc.value)


def test_bad_action_is_an_error():
    env = FireNavEnv(env_id=1, config=SHORT)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action"):
        env.step([np.nan, 0.0])
    env.close()


def test_reward_terms():
    w = RewardWeights()
    assert heat_exposure(69.9, 0.05, 70.0, 150.0) == 0.0
    assert heat_exposure(70.0, 0.05, 70.0, 150.0) == pytest.approx(0.05)
    assert heat_exposure(150.0, 0.05, 70.0, 150.0) == pytest.approx(0.10)
    assert step_reward(w, 0.5, 0.0, None) == pytest.approx(0.5)
    assert step_reward(w, 0.5, 0.1, "reached_goal") == pytest.approx(0.5 - 0.1 + 100.0)
    assert step_reward(RewardWeights(destruction=7.0), 0.0, 0.0, "destroyed") == pytest.approx(-7.0)


def test_registration_and_entry_point(repo_root):
    """The id is registered by importing the package, and the entry point names that function."""
    register_envs()  # idempotent
    assert gymnasium.spec(ENV_ID).entry_point == "experiments.gym.env:FireNavEnv"
    meta = tomllib.loads((repo_root / "pyproject.toml").read_text())["project"]
    assert meta["entry-points"]["gymnasium.envs"] == {"__root__": "experiments.gym:register_envs"}
    assert any(dep.startswith("gymnasium") for dep in meta["optional-dependencies"]["gym"])


def test_resets_of_one_set_up_share_one_roadmap():
    env = make()
    env.reset(seed=0)
    first = env.unwrapped.episode.roadmap
    env.reset(seed=1)
    assert env.unwrapped.episode.roadmap is first and not first.nodes.flags.writeable
    env.close()
