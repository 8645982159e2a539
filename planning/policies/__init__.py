"""Navigation policies beyond the paper, each a planner behind the paper planner's interface
(``update_motes(temps, missing, times=None)``, ``add_onboard(xy, temps, t)``, ``plan(xy, t)``).

``WaitPlanner`` (wait): the paper's route while it is estimated safe, else a wait at the nearest
safe, safely reachable place. ``PredictivePlanner`` (predictive): a space-time search against the
fire's predicted advance (``FrontModel``), waiting allowed. ``make_planner`` builds one by name.
"""
from planning.policies.config import PolicyConfig
from planning.policies.front import FrontModel
from planning.policies.predictive import PredictivePlanner
from planning.policies.wait import WaitPlanner

#: The policies by name; "paper" is ``planning.planner.TemperaturePlanner`` itself.
POLICY_PLANNERS = {"wait": WaitPlanner, "predictive": PredictivePlanner}


def make_planner(policy: str, roadmap, collision, goal, mote_positions, config, policy_config: PolicyConfig,
                 ignition=None):
    """The planner of ``policy`` ("paper", "wait" or "predictive"); ValueError for another name.
    ``ignition``: (x m, y m, t s) where and when the fire started, if known (the predictive
    policy's prior for motes the fire destroyed before they were heard)."""
    from planning.planner import TemperaturePlanner

    if policy == "paper":
        return TemperaturePlanner(roadmap, collision, goal, mote_positions, config)
    if policy == "wait":
        return WaitPlanner(roadmap, collision, goal, mote_positions, config, policy_config)
    if policy == "predictive":
        return PredictivePlanner(roadmap, collision, goal, mote_positions, config, policy_config, ignition=ignition)
    raise ValueError(f"policy must be one of paper, {', '.join(POLICY_PLANNERS)}, got {policy!r}")


__all__ = ["PolicyConfig", "FrontModel", "PredictivePlanner", "WaitPlanner", "POLICY_PLANNERS", "make_planner"]
