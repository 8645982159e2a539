"""Planner benchmark: roadmap build time, and replanning time beside a plain per-edge loop.

A replan is: a fresh set of mote readings (values and statuses), the 16 ring readings at the
robot's current position, then ``TemperaturePlanner.plan`` (connect the position, all edge
weights, Dijkstra). The baseline does the same work with a Python loop over edges, computing each
edge's 100 points and their covering means with numpy, then the same Dijkstra.
"""
from __future__ import annotations

import sys
import time

import numpy as np
from tqdm import tqdm

from planning import KNOWN, MISSING, CollisionWorld, PlannerConfig, Roadmap, RoadmapConfig, TemperaturePlanner
from planning.danger import point_temperatures
from planning.search import shortest_path
from planning.weights import edge_points, edge_weights
from simulation.environment import generate
from simulation.world import footprint_radius

RING = np.column_stack([np.cos(np.arange(16) * np.pi / 8), np.sin(np.arange(16) * np.pi / 8)])


def _readings(rng, motes, step):
    temps = 20.0 + 400.0 * np.exp(-((motes - 50.0) ** 2).sum(1) / (200.0 + 20.0 * step)) + rng.normal(0, 1, len(motes))
    status = np.where(rng.random(len(motes)) < 0.1, MISSING, KNOWN).astype(np.int8)
    return temps, status


def _baseline_plan(pl: TemperaturePlanner, p: np.ndarray) -> float:
    """The same replan with a per-edge Python loop for the temperatures; returns the cost."""
    c = pl.config
    idx = pl.graph.connections(p)
    src = len(pl.graph.nodes)
    nodes = np.vstack([pl.graph.nodes, p])
    edges = np.vstack([pl.graph.edges, np.column_stack([np.full(len(idx), src), idx])])
    xy, r, value, has = pl.sensors()
    lengths = np.empty(len(edges))
    temps = np.empty(len(edges))
    for q, (u, v) in enumerate(edges):
        pts = edge_points(nodes[u][None], nodes[v][None], c.n_points)[0]
        temps[q] = point_temperatures(pts, xy, r, value, has, c.ambient).max()
        lengths[q] = np.hypot(*(nodes[v] - nodes[u]))
    w = edge_weights(lengths, temps, c.w_dist, c.w_temp)
    return shortest_path(src + 1, edges, w, src, pl.goal_index)[1]


def _replan_case(world, env, cfg: RoadmapConfig, n_fast: int, n_slow: int, label: str) -> dict:
    rm = Roadmap.build(world, cfg)
    pl = TemperaturePlanner(rm, world, env.goal, env.mote_array(), PlannerConfig())
    rng = np.random.default_rng(0)
    motes = env.mote_array()
    heading = np.subtract(env.goal, env.start) / np.hypot(*np.subtract(env.goal, env.start))
    fast, slow, agree = [], [], True
    for step in tqdm(range(n_fast), desc=f"replan {label}", file=sys.stderr, leave=False):
        p = np.asarray(env.start) + step * 0.5 * heading  # 0.5 m per replan: new sites appear
        temps, status = _readings(rng, motes, step)
        t0 = time.perf_counter()
        pl.update_motes(temps, status)
        pl.add_onboard(p + RING, 20.0 + rng.random(16), float(step))
        res = pl.plan(p)
        fast.append(time.perf_counter() - t0)
        if step < n_slow:
            t0 = time.perf_counter()
            cost = _baseline_plan(pl, p)
            slow.append(time.perf_counter() - t0)
            agree &= bool(np.isclose(cost, res.cost))
    f, s = float(np.median(fast)), float(np.median(slow))
    return {
        f"replan_{label}_edges": float(len(pl.graph.edges)),
        f"replan_{label}_median_ms": 1e3 * f,
        f"replan_{label}_loop_median_ms": 1e3 * s,
        f"replan_{label}_speedup": s / f,
        f"replan_{label}_costs_agree": "yes" if agree else "NO",
    }


def run(quick: bool = False) -> dict[str, float | str]:
    env = generate(0)
    world = CollisionWorld(env.obstacles, env.bounds, footprint_radius())
    builds = []
    for seed in range(1 if quick else 3):
        t0 = time.perf_counter()
        rm = Roadmap.build(world, RoadmapConfig(n_nodes=100, seed=seed))
        builds.append(time.perf_counter() - t0)
    out: dict[str, float | str] = {
        "roadmap_build_100_full_s": float(np.median(builds)),
        "roadmap_build_100_full_edges": float(len(rm.edges)),
    }
    out.update(_replan_case(world, env, RoadmapConfig(n_nodes=100, seed=0), 20 if quick else 100,
                            2 if quick else 5, "100_full"))
    out.update(_replan_case(world, env, RoadmapConfig(n_nodes=1000, connection="knn", seed=0),
                            20 if quick else 100, 1 if quick else 3, "1000_knn"))
    return out


if __name__ == "__main__":
    for k, v in run(quick="--quick" in sys.argv).items():
        print(f"{k:34s} {v:.4g}" if isinstance(v, float) else f"{k:34s} {v}")
