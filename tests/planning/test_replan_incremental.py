"""Incremental replanning: every replan equals a planner built from scratch on the same history,
and Dijkstra from the start over the roadmap plus every start edge (the plain method)."""
import networkx as nx
import numpy as np
import pytest

from planning import CollisionWorld, Roadmap, RoadmapConfig, TemperaturePlanner
from planning.danger import point_temperatures
from planning.search import TargetSearch, shortest_path
from planning.segment_grid import SegmentGrid
from planning.weights import EdgeCoverage, EdgeTemperatures, coverage_intervals, edge_points, edge_weights
from simulation.environment import Box

ROBOT_RADIUS = 0.3  # m, a disc robot for these tests (the Pioneer's comes from its MJCF)

ARENA = (0.0, 0.0, 60.0, 60.0)
RING = np.column_stack([np.cos(np.arange(16) * np.pi / 8), np.sin(np.arange(16) * np.pi / 8)])
MOTES = np.stack(np.meshgrid(np.arange(0, 61, 10.0), np.arange(0, 61, 10.0)), -1).reshape(-1, 2)


def _plain_plan(pl: TemperaturePlanner, p, radius=None):
    """(node sequence, cost) by the plain method: connect p by ``Roadmap.connections``, estimate
    its edges with ``EdgeCoverage``, run Dijkstra from the start."""
    c = pl.config
    idx = pl.graph.connections(p, radius)
    if len(idx) == 0:
        return [], float("inf")
    xy, r, value, has = pl.sensors()
    a, b = np.broadcast_to(p, (len(idx), 2)), pl.graph.nodes[idx]
    t_new = EdgeCoverage.from_intervals(len(idx), len(xy), c.n_points,
                                        coverage_intervals(a, b, xy, r, c.n_points)).temperatures(value, has, c.ambient)
    src = len(pl.graph.nodes)
    edges = np.vstack([pl.graph.edges, np.column_stack([np.full(len(idx), src), idx])])
    lengths = np.concatenate([pl.graph.lengths, np.hypot(*(b - a).T)])
    w = edge_weights(lengths, np.concatenate([pl.edge_temperatures(), t_new]), c.w_dist, c.w_temp)
    return shortest_path(src + 1, edges, w, src, pl.goal_index)


def _history(rng, n_steps):
    """A reproducible sequence of (mote temps (NaN: not heard), missing mask, ring readings or
    None, robot position)."""
    temps = 20.0 + 300.0 * np.exp(-((MOTES - 30.0) ** 2).sum(1) / 150.0)
    heard = np.zeros(len(MOTES), bool)
    missing = np.zeros(len(MOTES), bool)
    p = np.array([6.0, 5.0])
    steps = []
    for i in range(n_steps):
        temps = temps.copy()
        heard, missing = heard.copy(), missing.copy()
        kind = i % 6
        if kind in (0, 1, 3):  # some motes change, some are first heard
            pick = rng.choice(len(MOTES), 5, replace=False)
            temps[pick] += rng.normal(0.0, 40.0, 5)
            heard[pick], missing[pick] = True, False
        if kind == 2:  # some go missing, one is forgotten
            missing[rng.choice(len(MOTES), 3, replace=False)] = True
            j = rng.integers(len(MOTES))
            heard[j], missing[j] = False, False
        readings = np.where(heard, temps, np.nan)
        if kind == 4:  # the robot holds: nothing new at all
            steps.append((readings, missing, None, p.copy()))
            continue
        if kind != 5:
            p = p + rng.uniform(0.2, 1.6, 2)
        ring = (p + RING, 20.0 + 200.0 * rng.random(16), float(i))  # re-reads sites near the last ones
        steps.append((readings, missing, ring, p.copy()))
    return steps


def _fresh(world, rm, goal, motes, history, upto):
    pl = TemperaturePlanner(rm, world, goal, motes)
    for _, _, ring, _ in history[: upto + 1]:
        if ring is not None:
            pl.add_onboard(*ring)
    pl.update_motes(history[upto][0], history[upto][1])
    return pl


@pytest.mark.parametrize("connection,n_nodes", [("full", 50), ("knn", 160)])
def test_every_incremental_replan_equals_a_planner_built_from_scratch(connection, n_nodes):
    world = CollisionWorld([Box(30.0, 42.0, 6.0, 4.0), Box(15.0, 30.0, 3.0, 10.0)], ARENA, ROBOT_RADIUS)
    rm = Roadmap.build(world, RoadmapConfig(n_nodes=n_nodes, connection=connection, k=6, seed=3))
    goal = (55.0, 52.0)
    history = _history(np.random.default_rng(7), 30)
    pl = TemperaturePlanner(rm, world, goal, MOTES)
    n_found = 0
    for i, (temps, missing, ring, p) in enumerate(history):
        pl.update_motes(temps, missing)
        if ring is not None:
            pl.add_onboard(*ring)
        got = pl.plan(p)
        ref = _fresh(world, rm, goal, MOTES, history, i).plan(p)
        assert (got.found, got.reason) == (ref.found, ref.reason)
        assert got.cost == ref.cost and (got.max_temperature == ref.max_temperature or not got.found)
        np.testing.assert_array_equal(got.path, ref.path)
        np.testing.assert_array_equal(got.nodes, ref.nodes)
        np.testing.assert_array_equal(pl.edge_temperatures(), _fresh(world, rm, goal, MOTES, history, i).edge_temperatures())
        seq, cost = _plain_plan(pl, p)
        assert got.found == bool(seq)
        if got.found:
            n_found += 1
            assert list(got.nodes) == seq and got.cost == pytest.approx(cost, rel=1e-12)
            np.testing.assert_allclose(got.path[0], p)
    assert n_found >= 20
    assert len(pl.memory) > 100  # the ring memory really grew and was re-read


def test_edge_temperatures_follow_changes_exactly_and_match_the_pointwise_reference():
    rng = np.random.default_rng(2)
    a = rng.uniform(0, 60, (120, 2))
    b = a + rng.normal(0, 8, (120, 2))
    b[:4] = a[:4]  # zero-length edges
    r_m = np.full(len(MOTES), 10.0)
    model = EdgeTemperatures(a, b, 40, MOTES, r_m)
    batches = []
    value = rng.uniform(0, 300, len(MOTES))
    has = rng.random(len(MOTES)) < 0.7
    site_v = np.zeros(0)
    for step in range(8):
        if step % 3 == 0:  # a batch larger than one internal chunk of added sensors
            new = rng.uniform(0, 60, (70 if step == 0 else 20, 2))
            model.add_sensors(new, np.full(len(new), 1.5))
            batches.append(new)
            site_v = np.concatenate([site_v, rng.uniform(0, 300, len(new))])
        value = value.copy()
        value[rng.choice(len(value), 4, replace=False)] = rng.uniform(0, 300, 4)
        has = has.copy()
        has[rng.integers(len(has))] ^= True
        site_v = site_v.copy()
        site_v[rng.choice(len(site_v), 5, replace=False)] = rng.uniform(0, 300, 5)
        site_has = np.arange(len(site_v)) % 7 != 3
        ambient = 20.0 if step < 6 else 25.0
        got = model.temperatures(value, has, site_v, site_has, ambient)
        fresh = EdgeTemperatures(a, b, 40, MOTES, r_m)
        for new in batches:
            fresh.add_sensors(new, np.full(len(new), 1.5))
        np.testing.assert_array_equal(got, fresh.temperatures(value, has, site_v, site_has, ambient))
        xy = np.vstack([MOTES, *batches])
        r = np.concatenate([r_m, np.full(len(xy) - len(MOTES), 1.5)])
        v, h = np.concatenate([value, site_v]), np.concatenate([has, site_has])
        ref = [point_temperatures(edge_points(p[None], q[None], 40)[0], xy, r, v, h, ambient).max() for p, q in zip(a, b)]
        np.testing.assert_allclose(got, ref, rtol=0, atol=1e-9)
    assert model.n_cells > len(MOTES)
    with pytest.raises(ValueError, match="added sensor values"):
        model.update(value, has, site_v[:-1], site_has[:-1], 20.0)


def test_start_next_to_a_wall_falls_back_to_the_nearest_free_node_as_the_roadmap_does():
    world = CollisionWorld([Box(30.0, 30.0, 1.0, 50.0)], ARENA, ROBOT_RADIUS)
    rm = Roadmap.build(world, RoadmapConfig(n_nodes=120, connection="knn", k=3, seed=1))
    pl = TemperaturePlanner(rm, world, (50.0, 30.0), MOTES)
    pl.update_motes(np.full(len(MOTES), 40.0), np.zeros(len(MOTES), bool))
    fallback = 0
    for y in np.linspace(8.0, 52.0, 45):
        p = np.array([30.0 - 0.5 - world.radius - 0.01, y])  # just west of the wall
        near = np.argsort(np.hypot(*(pl.graph.nodes - p).T), kind="stable")[:3]
        idx = pl.graph.connections(p)
        fallback += len(idx) == 1 and idx[0] not in near
        got, (seq, cost) = pl.plan(p), _plain_plan(pl, p)
        assert got.found == bool(seq) and (not seq or (list(got.nodes) == seq and got.cost == pytest.approx(cost, rel=1e-12)))
    assert fallback > 0  # the rule's second branch was really exercised


def test_target_search_gives_dijkstra_costs_and_routes():
    rng = np.random.default_rng(4)
    for trial in range(10):
        n = int(rng.integers(5, 50))
        g = nx.gnp_random_graph(n, 0.2, seed=trial)
        edges = np.array(list(g.edges()), np.int64).reshape(-1, 2)
        w = rng.uniform(0.1, 5.0, len(edges))
        target = int(rng.integers(n))
        cost, nxt = TargetSearch(n, edges).to_target(w, target)
        for s in range(n):
            _, c = shortest_path(n, edges, w, s, target)
            assert cost[s] == pytest.approx(c)
            if np.isfinite(c) and s != target:
                hop = int(nxt[s])
                k = np.flatnonzero(((edges == [s, hop]) | (edges == [hop, s])).all(1))[0]
                assert cost[s] == pytest.approx(w[k] + cost[hop])
    with pytest.raises(ValueError, match="positive"):
        TargetSearch(2, [[0, 1]]).to_target([0.0], 1)


def test_segment_grid_finds_exactly_the_segments_near_a_point():
    rng = np.random.default_rng(9)
    a = rng.uniform(0, 100, (400, 2))
    b = a + rng.normal(0, 6, (400, 2))
    grid = SegmentGrid(a, b)
    for _ in range(30):
        c, rad = rng.uniform(0, 100, 2), float(rng.uniform(0.5, 8))
        d = b - a
        t = np.clip(((c - a) * d).sum(1) / (d ** 2).sum(1), 0, 1)
        dist = np.hypot(*(a + t[:, None] * d - c).T)
        got = grid.near(c, rad)
        np.testing.assert_array_equal(got, np.flatnonzero(dist <= rad + 1e-7))
        lo, hi = np.minimum(a, b), np.maximum(a, b)
        box = np.flatnonzero(((lo <= c + rad) & (hi >= c - rad)).all(1))
        np.testing.assert_array_equal(grid.query(c - rad, c + rad), box)
