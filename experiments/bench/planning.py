"""Planner benchmark: roadmap build time, and replanning time beside a plain per-edge loop.

A replan is: a fresh set of mote readings (values and the missing mask), the 16 ring readings at the
robot's current position, then ``TemperaturePlanner.plan`` (connect the position, all edge
weights, Dijkstra). The baseline does the same work with a Python loop over edges, computing each
edge's 100 points and their covering means with numpy, then the same Dijkstra. The replan is
timed in its parts (readings in; edge temperatures and weights; cheapest routes to the goal;
start connection and path), which sum to one ``plan`` call. Two workloads: every mote's reading
changes at every replan ("all"), or five motes' do ("few", as between two replans of an episode).
On the 10,000-node roadmap the loop would take minutes, so the costs are checked against a
planner built from scratch on the same readings instead.

The predictive policy's replan (``planning.policies.PredictivePlanner``: front model, predicted
edge temperatures per phase, the space-time search) is timed on the 100-node roadmap beside the
paper's planner on the same inputs: a fire spreading from the centre at 0.06 m/s that burns each
place for 450 s (motes above 150 degC are destroyed: MISSING from then on), read by every mote
every 2 s, and the ring's readings as the robot crosses.
"""
from __future__ import annotations

import cProfile
import pstats
import sys
import time

import numpy as np
from tqdm import tqdm

from planning import CollisionWorld, PlannerConfig, Roadmap, RoadmapConfig, TemperaturePlanner
from planning.policies import PolicyConfig, PredictivePlanner
from planning.danger import point_temperatures
from planning.search import shortest_path
from planning.weights import edge_points, edge_weights
from simulation.environment import generate
from simulation.world import footprint_radius

RING = np.column_stack([np.cos(np.arange(16) * np.pi / 8), np.sin(np.arange(16) * np.pi / 8)])
PARTS = ("readings", "temperatures", "search", "start")


#: Targets of the figures that have one (printed beside them by ``firenav bench``).
TARGETS = {"replan_100_full_median_ms": "<= 2 ms", "replan_1000_knn_median_ms": "<= 20 ms",
           "replan_10000_knn_median_ms": "<= 20 ms", "replan_100_full_predictive_median_ms": "<= 10 ms"}


def _readings(rng, motes, step):
    temps = 20.0 + 400.0 * np.exp(-((motes - 50.0) ** 2).sum(1) / (200.0 + 20.0 * step)) + rng.normal(0, 1, len(motes))
    missing = rng.random(len(motes)) < 0.1
    return temps, missing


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


def _workload(env, n: int, changes: str):
    """The replans' inputs, step by step: (mote temps, missing mask, ring readings, position)."""
    rng = np.random.default_rng(0)
    motes = env.mote_array()
    heading = np.subtract(env.goal, env.start) / np.hypot(*np.subtract(env.goal, env.start))
    temps, missing = _readings(rng, motes, 0)
    for step in range(n):
        p = np.asarray(env.start) + step * 0.5 * heading  # 0.5 m per replan: new sites appear
        if changes == "all":
            temps, missing = _readings(rng, motes, step)
        else:
            temps = temps.copy()
            pick = rng.choice(len(motes), 5, replace=False)
            temps[pick] += rng.normal(0, 5, 5)
        yield temps, missing, (p + RING, 20.0 + rng.random(16), float(step)), p


def _replan_case(world, env, rm: Roadmap, n_fast: int, n_slow: int, label: str, changes: str = "all",
                 profile: int = 0) -> dict:
    """Timed replans (parts and total), the loop baseline for the first n_slow, and (profile > 0)
    the profile's top lines over that many further replans of a fresh planner."""
    pl = TemperaturePlanner(rm, world, env.goal, env.mote_array(), PlannerConfig())
    parts = {k: [] for k in PARTS}
    total, slow, agree = [], [], True
    rings = []
    steps = _workload(env, n_fast, changes)
    for step in tqdm(range(n_fast), desc=f"replan {label}", file=sys.stderr, leave=False):
        temps, missing, ring, p = next(steps)
        rings.append(ring)
        t0 = time.perf_counter()
        pl.update_motes(temps, missing)
        pl.add_onboard(*ring)
        t1 = time.perf_counter()
        pl.edge_temperatures()
        t2 = time.perf_counter()
        pl.prepare()
        t3 = time.perf_counter()
        res = pl.plan(p)
        t4 = time.perf_counter()
        for k, dt in zip(PARTS, (t1 - t0, t2 - t1, t3 - t2, t4 - t3)):
            parts[k].append(dt)
        total.append(t4 - t0)
        if step < n_slow:
            t0 = time.perf_counter()
            cost = _baseline_plan(pl, p)
            slow.append(time.perf_counter() - t0)
            agree &= bool(np.isclose(cost, res.cost))
    if not slow:  # check the last replan against a planner built from scratch instead
        ref = TemperaturePlanner(rm, world, env.goal, env.mote_array(), PlannerConfig())
        for r in rings:
            ref.add_onboard(*r)
        ref.update_motes(temps, missing)
        ref = ref.plan(p)
        agree = ref.cost == res.cost and np.array_equal(ref.nodes, res.nodes)
    f = float(np.median(total))
    out = {f"replan_{label}_edges": float(len(pl.graph.edges)), f"replan_{label}_median_ms": 1e3 * f}
    out[f"replan_{label}_parts_ms"] = " / ".join(f"{k} {1e3 * np.median(v):.2f}" for k, v in parts.items())
    if slow:
        s = float(np.median(slow))
        out[f"replan_{label}_loop_median_ms"] = 1e3 * s
        out[f"replan_{label}_speedup"] = s / f
    out[f"replan_{label}_costs_agree"] = "yes" if agree else "NO"
    if profile:
        pl = TemperaturePlanner(rm, world, env.goal, env.mote_array(), PlannerConfig())
        prof = cProfile.Profile()
        for temps, missing, ring, p in _workload(env, profile, changes):
            prof.enable()
            pl.update_motes(temps, missing)
            pl.add_onboard(*ring)
            pl.plan(p)
            prof.disable()
        out[f"replan_{label}_profile_top"] = _top(prof, profile)
    return out


def _fire_workload(env, n: int):
    """(mote temps, statuses, times, ring readings, position, fire time) per replan: a fire front
    from the arena's centre at 0.06 m/s, burning 450 s, pre-heating ahead and behind; from 400 s."""
    motes = env.mote_array()
    dead = np.zeros(len(motes), bool)
    r = np.hypot(*(motes - 50.0).T)
    heading = np.subtract(env.goal, env.start) / np.hypot(*np.subtract(env.goal, env.start))
    for step in range(n):
        t = 400.0 + 2.0 * step
        front, tail = 0.06 * t, 0.06 * (t - 450.0)
        d = np.maximum(np.maximum(tail - r, r - front), 0.0)
        temps = np.where(d == 0.0, 400.0, 20.0 + 50.0 * np.exp(-d / 8.0))
        dead |= temps >= 150.0
        status = dead.copy()  # destroyed motes are missing
        p = np.asarray(env.start) + step * 0.66 * heading
        yield temps, status, np.full(len(motes), t), (p + RING, np.full(16, 21.0), t), p, t


def _predictive_case(world, env, rm: Roadmap, n: int) -> dict:
    """Median replan (ms) of the predictive planner and of the paper's on the same inputs."""
    pred = PredictivePlanner(rm, world, env.goal, env.mote_array(), PlannerConfig(), PolicyConfig())
    paper = TemperaturePlanner(rm, world, env.goal, env.mote_array(), PlannerConfig())
    t_pred, t_paper = [], []
    for temps, status, times, ring, p, t in tqdm(_fire_workload(env, n), total=n, desc="replan predictive",
                                                 file=sys.stderr, leave=False):
        for pl, out in ((pred, t_pred), (paper, t_paper)):
            t0 = time.perf_counter()
            pl.update_motes(temps, status, times)
            pl.add_onboard(*ring)
            pl.plan(p, t)
            out.append(time.perf_counter() - t0)
    f, g = float(np.median(t_pred)), float(np.median(t_paper))
    return {"replan_100_full_predictive_median_ms": 1e3 * f, "replan_100_full_predictive_paper_median_ms": 1e3 * g,
            "replan_100_full_predictive_over_paper": f / g,
            "replan_100_full_predictive_edges": float(len(pred.edges))}


def _top(prof: cProfile.Profile, n_calls: int, n: int = 5) -> str:
    """The n functions with the most own time, as 'name ms-per-replan' (profiled time)."""
    stats = pstats.Stats(prof).stats
    rows = sorted(stats.items(), key=lambda kv: -kv[1][2])[:n]
    return "; ".join(f"{fn[2].strip('<>')} {1e3 * st[2] / n_calls:.2f}" for fn, st in rows) + " (ms/replan, profiled)"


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
    n_fast = 20 if quick else 100
    full = Roadmap.build(world, RoadmapConfig(n_nodes=100, seed=0))
    out.update(_replan_case(world, env, full, n_fast, 2 if quick else 5, "100_full", profile=0 if quick else 30))
    out.update(_predictive_case(world, env, full, 30 if quick else 150))
    knn = Roadmap.build(world, RoadmapConfig(n_nodes=1000, connection="knn", seed=0))
    out.update(_replan_case(world, env, knn, n_fast, 1 if quick else 3, "1000_knn"))
    if not quick:
        big = Roadmap.build(world, RoadmapConfig(n_nodes=10_000, connection="knn", seed=0))
        out.update(_replan_case(world, env, big, 50, 0, "10000_knn", profile=20))
        out.update(_replan_case(world, env, big, 50, 0, "10000_knn_few", changes="few"))
    return out


if __name__ == "__main__":
    for k, v in run(quick="--quick" in sys.argv).items():
        print(f"{k:34s} {v:.4g}" if isinstance(v, float) else f"{k:34s} {v}")
