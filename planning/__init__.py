"""Path planning: FCL collision checking, OMPL PRM roadmap, temperature-weighted Dijkstra.

Public API: ``CollisionWorld`` (collision), ``Roadmap``/``RoadmapConfig`` (roadmap),
``TemperaturePlanner``/``PlannerConfig``/``PlanResult`` (planner), ``SpaceTimeOracle``/
``OracleConfig`` (oracle: the space-time bound on the true fire) and ``plot_plan`` (plot); navigation policies beyond the paper (wait,
predictive) are in ``planning.policies``. Mote
readings come in as temperatures (NaN: never heard) and a boolean mask of missing motes (danger).
Knows nothing of MuJoCo or the radio.
"""
from planning.collision import CollisionWorld
from planning.oracle import OracleConfig, SpaceTimeOracle
from planning.planner import PlannerConfig, PlanResult, TemperaturePlanner
from planning.plot import plot_plan
from planning.roadmap import Roadmap, RoadmapConfig

__all__ = ["CollisionWorld", "Roadmap", "RoadmapConfig", "TemperaturePlanner", "PlannerConfig",
           "PlanResult", "SpaceTimeOracle", "OracleConfig", "plot_plan"]
