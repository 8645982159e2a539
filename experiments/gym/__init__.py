"""Learned navigation: the episode as a Gymnasium environment, ``FireNav-v0``.

Importing this package registers the id (needs the ``gym`` extra: ``pip install 'firenav[gym]'``)::

    import gymnasium as gym
    import experiments.gym  # registers FireNav-v0
    env = gym.make("FireNav-v0", env_id=3, strategy="border", query_range=50)
    obs, info = env.reset(seed=0)
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())

``gym.make("experiments.gym:FireNav-v0", ...)`` imports it on the way. The distribution also
declares ``register_envs`` under the ``gymnasium.envs`` entry-point group (in the root
namespace, ``__root__``) for tools and Gymnasium releases that load plugins from it; Gymnasium
1.x does not, hence the import. Modules: ``env`` (``FireNavEnv``), ``observation`` (spaces and
observations), ``reward`` (``RewardWeights``), ``agents`` (a random and a heuristic agent).
"""
from __future__ import annotations

ENV_ID = "FireNav-v0"
ENTRY_POINT = "experiments.gym.env:FireNavEnv"


def register_envs() -> None:
    """Register ``FireNav-v0`` with Gymnasium (once; later calls do nothing)."""
    from gymnasium.envs.registration import register, registry  # safe while gymnasium itself loads plugins

    if ENV_ID not in registry:
        register(id=ENV_ID, entry_point=ENTRY_POINT)


register_envs()
