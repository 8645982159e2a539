"""Danger estimate, edge weights, Dijkstra and the planner, against independent references."""
import networkx as nx
import numpy as np
import pytest

from planning import CollisionWorld, PlannerConfig, Roadmap, RoadmapConfig, TemperaturePlanner, plot_plan
from planning.danger import OnboardMemory, point_temperatures
from planning.search import shortest_path
from planning.weights import EdgeCoverage, EdgeTemperatures, coverage_intervals, edge_points, edge_weights
from simulation.environment import Box

ROBOT_RADIUS = 0.3  # m, a disc robot for these tests (the Pioneer's comes from its MJCF)

ARENA = (0.0, 0.0, 60.0, 60.0)


def _ref_edge_temps(a, b, xy, r, value, has, n, ambient=20.0):
    """Plain reference: every point of every edge, mean of covering valued sensors, max."""
    out = []
    for p, q in zip(a, b):
        pts = edge_points(p[None], q[None], n)[0]
        out.append(point_temperatures(pts, xy, r, value, has, ambient).max())
    return np.array(out)


def _temps(edges_a, edges_b, xy, r, value, has, n, ambient=20.0):
    iv = coverage_intervals(edges_a, edges_b, xy, r, n)
    return EdgeCoverage.from_intervals(len(edges_a), len(xy), n, iv).temperatures(value, has, ambient)


# ------------------------------------------------------------------ hand-made cases
def test_edge_temperature_is_max_over_points_of_covering_mean():
    a, b = np.array([[0.0, 0.0]]), np.array([[99.0, 0.0]])  # 100 points at integer x
    xy = np.array([[50.0, 0.0], [55.0, 0.0]])
    r = np.array([10.0, 10.0])
    has = np.array([True, True])
    # points 40..44 only mote 0 (100), 45..60 both (75), 61..65 only mote 1 (50)
    assert _temps(a, b, xy, r, np.array([100.0, 50.0]), has, 100)[0] == pytest.approx(100.0)
    assert _temps(a, b, xy, r, np.array([10.0, 50.0]), has, 100)[0] == pytest.approx(50.0)
    # both below ambient: the uncovered points (x < 40) are ambient and give the max
    assert _temps(a, b, xy, r, np.array([5.0, 10.0]), has, 100)[0] == pytest.approx(20.0)
    # point x = 40 lies exactly 10 m from mote 0: covered (the rule is distance <= radius)
    only = _temps(a, b, xy[:1], r[:1], np.array([100.0]), has[:1], 100)
    cov = EdgeCoverage.from_intervals(1, 1, 100, coverage_intervals(a, b, xy[:1], r[:1], 100))
    assert only[0] == 100.0 and cov.matrix.shape[0] == 3  # runs: [0, 40), [40, 60], (60, 99]


def test_only_the_discrete_points_count():
    """A disc crossing the segment between two of its 100 points does not heat the edge."""
    a, b = np.array([[0.0, 0.0]]), np.array([[99.0, 0.0]])
    xy, r, v, h = np.array([[10.5, 0.4]]), np.array([0.45]), np.array([500.0]), np.array([True])
    assert _temps(a, b, xy, r, v, h, 100)[0] == 20.0
    assert _temps(a, b, xy, r, v, h, 199)[0] == 500.0  # x = 10.5 is a point when n = 199


def test_weight_formula():
    w = edge_weights([3.0, 10.0], [20.0, 100.0], w_dist=2.0, w_temp=0.5)
    np.testing.assert_allclose(w, [2 * 3 + 0.5 * 20, 2 * 10 + 0.5 * 100])
    assert (edge_weights([0.0], [0.0], 1.0, 1.0) > 0).all()  # floored for Dijkstra


def test_sparse_temperatures_match_pointwise_reference_on_random_cases():
    rng = np.random.default_rng(5)
    for _ in range(5):
        a = rng.uniform(0, 60, (80, 2))
        b = rng.uniform(0, 60, (80, 2))
        b[:3] = a[:3]  # zero-length edges
        motes = np.stack(np.meshgrid(np.arange(0, 61, 10.0), np.arange(0, 61, 10.0)), -1).reshape(-1, 2)
        kind = rng.choice([0, 1, 2], len(motes), p=[0.2, 0.6, 0.2])  # never heard, heard, missing
        temps = rng.uniform(0, 400, len(motes))
        value = np.where(kind == 1, temps, 150.0)
        has = kind != 0
        model = EdgeTemperatures(a, b, 50, motes, np.full(len(motes), 10.0))
        sites = np.zeros((0, 2))
        for _ in range(3):  # on-board sites arrive in batches
            new = rng.uniform(0, 60, (30, 2))
            model.add_sensors(new, np.full(30, 1.0))
            sites = np.vstack([sites, new])
            site_v = rng.uniform(0, 400, len(sites))
            got = model.temperatures(value, has, site_v, np.ones(len(sites), bool), 20.0)
            xy = np.vstack([motes, sites])
            r = np.concatenate([np.full(len(motes), 10.0), np.full(len(sites), 1.0)])
            ref = _ref_edge_temps(a, b, xy, r, np.concatenate([value, site_v]),
                                  np.concatenate([has, np.ones(len(sites), bool)]), 50)
            np.testing.assert_allclose(got, ref, rtol=0, atol=1e-9)


# ------------------------------------------------------------------ Dijkstra
def test_dijkstra_agrees_with_networkx_on_random_graphs():
    rng = np.random.default_rng(11)
    for trial in range(20):
        n = int(rng.integers(5, 60))
        g = nx.gnp_random_graph(n, float(rng.uniform(0.03, 0.3)), seed=trial)
        edges = np.array(list(g.edges()), np.int64).reshape(-1, 2)
        w = rng.uniform(0.1, 10.0, len(edges))
        for (u, v), x in zip(edges, w):
            g[u][v]["weight"] = x
        s, t = rng.choice(n, 2, replace=False)
        path, cost = shortest_path(n, edges, w, int(s), int(t))
        if nx.has_path(g, s, t):
            assert cost == pytest.approx(nx.dijkstra_path_length(g, s, t))
            assert path[0] == s and path[-1] == t
            assert sum(g[p][q]["weight"] for p, q in zip(path[:-1], path[1:])) == pytest.approx(cost)
        else:
            assert path == [] and cost == float("inf")


# ------------------------------------------------------------------ planner
@pytest.fixture(scope="module")
def open_world():
    world = CollisionWorld([Box(30.0, 45.0, 4.0, 4.0)], ARENA, ROBOT_RADIUS)
    rm = Roadmap.build(world, RoadmapConfig(n_nodes=60, seed=4))
    motes = np.stack(np.meshgrid(np.arange(0, 61, 10.0), np.arange(0, 61, 10.0)), -1).reshape(-1, 2)
    return world, rm, motes


def _hot_centre(motes, peak=400.0):
    return 20.0 + peak * np.exp(-((motes - 30.0) ** 2).sum(1) / 150.0)


def _nx_graph(planner, start, weights):
    """The planner's graph (roadmap + goal + start connections) as networkx, given edge weights."""
    g = nx.Graph()
    idx = planner.graph.connections(start)
    src = len(planner.graph.nodes)
    edges = np.vstack([planner.graph.edges, np.column_stack([np.full(len(idx), src), idx])])
    nodes = np.vstack([planner.graph.nodes, start])
    for (u, v) in edges:
        g.add_edge(int(u), int(v), **weights(nodes[u], nodes[v]))
    return g, src


def test_w_temp_zero_gives_euclidean_shortest_path(open_world):
    world, rm, motes = open_world
    start, goal = np.array([5.0, 5.0]), np.array([55.0, 55.0])
    pl = TemperaturePlanner(rm, world, goal, motes, PlannerConfig(w_temp=0.0))
    pl.update_motes(_hot_centre(motes), np.zeros(len(motes), bool))
    res = pl.plan(start)
    g, src = _nx_graph(pl, start, lambda p, q: {"weight": float(np.hypot(*(q - p)))})
    assert res.found and res.reason == "ok"
    assert res.cost == pytest.approx(nx.dijkstra_path_length(g, src, pl.goal_index))
    assert res.cost == pytest.approx(np.hypot(*np.diff(res.path, axis=0).T).sum())
    np.testing.assert_allclose(res.path[0], start)
    np.testing.assert_allclose(res.path[-1], goal)


def test_w_dist_zero_minimises_hottest_point(open_world):
    world, rm, motes = open_world
    start, goal = np.array([5.0, 5.0]), np.array([55.0, 55.0])
    # a sharp hot block: the 3 x 3 motes around the centre at 400 degC, the rest at ambient
    temps = np.where((np.abs(motes - 30.0) <= 10.0).all(1), 400.0, 20.0)
    safe = TemperaturePlanner(rm, world, goal, motes, PlannerConfig(w_dist=0.0))
    short = TemperaturePlanner(rm, world, goal, motes, PlannerConfig(w_temp=0.0))
    for p in (safe, short):
        p.update_motes(temps, np.zeros(len(motes), bool))
    rs, rd = safe.plan(start), short.plan(start)

    def hottest(p, q):
        pts = edge_points(p[None], q[None], 100)[0]
        return {"t": float(safe.temperature_at(pts).max())}

    g, src = _nx_graph(safe, start, hottest)
    # the minimax (bottleneck) value over all paths, found independently
    levels = sorted({d["t"] for _, _, d in g.edges(data=True)})
    def joins(x):
        sub = g.edge_subgraph([(u, v) for u, v, d in g.edges(data=True) if d["t"] <= x])
        return src in sub and safe.goal_index in sub and nx.has_path(sub, src, safe.goal_index)

    best = next(x for x in levels if joins(x))
    assert rs.max_temperature == pytest.approx(best)
    assert rd.max_temperature > rs.max_temperature + 50  # the straight route is really hotter
    # the reported maximum is the maximum of the estimate along the returned polyline
    along = np.concatenate([edge_points(p[None], q[None], 100)[0] for p, q in zip(rs.path[:-1], rs.path[1:])])
    assert rs.max_temperature == pytest.approx(safe.temperature_at(along).max())


def test_default_weights_detour_around_hot_region(open_world):
    world, rm, motes = open_world
    pl = TemperaturePlanner(rm, world, (55.0, 55.0), motes)
    pl.update_motes(_hot_centre(motes), np.zeros(len(motes), bool))
    res = pl.plan((5.0, 5.0))
    assert res.found and res.max_temperature < 70.0
    w = PlannerConfig()
    seg = np.hypot(*np.diff(res.path, axis=0).T)
    t = [pl.temperature_at(edge_points(p[None], q[None], 100)[0]).max() for p, q in zip(res.path[:-1], res.path[1:])]
    assert res.cost == pytest.approx(np.sum(w.w_dist * seg + w.w_temp * np.array(t)))


def test_unknown_is_ambient_and_missing_is_dangerous(open_world):
    world, rm, motes = open_world
    cfg = PlannerConfig()
    pl = TemperaturePlanner(rm, world, (55.0, 55.0), motes, cfg)
    # nothing heard: all ambient, plan = shortest (same path as w_temp = 0)
    pl.update_motes(np.full(len(motes), np.nan), np.zeros(len(motes), bool))
    res = pl.plan((5.0, 5.0))
    ref = TemperaturePlanner(rm, world, (55.0, 55.0), motes, PlannerConfig(w_temp=0.0)).plan((5.0, 5.0))
    assert res.max_temperature == cfg.ambient
    np.testing.assert_allclose(res.path, ref.path)
    # one mote missing: points only it covers take the assumed temperature, shared points the mean
    missing = np.zeros(len(motes), bool)
    i = int(np.flatnonzero((motes == [30.0, 30.0]).all(1))[0])
    missing[i] = True
    temps = np.full(len(motes), 30.0)
    pl.update_motes(temps, missing)
    # (30, 30) is covered by the missing mote and its four neighbours 10 m away
    assert pl.temperature_at([[30.0, 30.0]])[0] == pytest.approx((cfg.missing_temperature + 4 * 30.0) / 5)
    assert pl.temperature_at([[35.0, 30.0]])[0] == pytest.approx((cfg.missing_temperature + 30.0) / 2)
    pl.update_motes(temps, np.ones(len(motes), bool))
    assert pl.temperature_at([[12.0, 47.0]])[0] == pytest.approx(cfg.missing_temperature)
    # motes never heard (NaN) are not counted: the other covering mote decides
    temps[i] = np.nan
    pl.update_motes(temps, np.zeros(len(motes), bool))
    assert pl.temperature_at([[35.0, 30.0]])[0] == pytest.approx(30.0)
    # a missing region in the way is avoided
    pl.update_motes(np.full(len(motes), 20.0), missing)
    res = pl.plan((5.0, 5.0))
    assert res.found and res.max_temperature < cfg.missing_temperature


def test_onboard_readings_are_remembered(open_world):
    world, rm, motes = open_world
    pl = TemperaturePlanner(rm, world, (55.0, 55.0), motes)
    pl.update_motes(np.full(len(motes), np.nan), np.zeros(len(motes), bool))
    ang = np.arange(16) * 2 * np.pi / 16
    ring = np.array([20.0, 20.0]) + np.column_stack([np.cos(ang), np.sin(ang)])
    pl.add_onboard(ring, np.full(16, 300.0), t=1.0)
    assert pl.temperature_at([[20.0, 20.0]])[0] == pytest.approx(300.0)
    assert pl.temperature_at([[20.0, 23.5]])[0] == 20.0  # beyond 1 m of every site
    pl.add_onboard(ring, np.full(16, 100.0), t=0.5)  # older: ignored
    assert pl.temperature_at([[20.0, 20.0]])[0] == pytest.approx(300.0)
    pl.add_onboard(ring, np.full(16, 100.0), t=2.0)  # newer: replaces
    assert pl.temperature_at([[20.0, 20.0]])[0] == pytest.approx(100.0)
    # the robot has moved on, the memory stays and feeds the edge temperatures
    pl.add_onboard(ring + 20.0, np.full(16, 25.0), t=3.0)
    g = pl.graph
    a, b = g.nodes[g.edges[:, 0]], g.nodes[g.edges[:, 1]]
    xy, r, v, h = pl.sensors()
    np.testing.assert_allclose(pl.edge_temperatures(), _ref_edge_temps(a, b, xy, r, v, h, 100), atol=1e-9)
    assert pl.edge_temperatures().max() == pytest.approx(100.0)


def test_onboard_memory_lattice():
    mem = OnboardMemory((0.0, 0.0), spacing=0.5)
    new = mem.add([[1.1, 1.1], [0.9, 1.05], [3.0, 3.0]], [10.0, 20.0, 30.0], t=0.0)
    assert list(new) == [0, 1] and len(mem) == 2
    np.testing.assert_allclose(mem.sites, [[1.0, 1.0], [3.0, 3.0]])
    np.testing.assert_allclose(mem.temps, [15.0, 30.0])  # same-instant readings on one site: mean
    assert len(mem.add([[1.0, 1.0]], [5.0], t=1.0)) == 0 and mem.temps[0] == 5.0


def test_wall_across_the_arena_gives_no_path():
    world = CollisionWorld([Box(30.0, 30.0, 62.0, 2.0)], ARENA, ROBOT_RADIUS)
    rm = Roadmap.build(world, RoadmapConfig(n_nodes=40, seed=1))
    pl = TemperaturePlanner(rm, world, (30.0, 55.0), np.array([[30.0, 10.0]]))
    res = pl.plan((30.0, 5.0))
    assert not res.found and res.path.shape == (0, 2) and res.cost == float("inf")
    assert "cut off" in res.reason


def test_start_within_the_margin_still_plans(open_world):
    world, rm, motes = open_world
    pl = TemperaturePlanner(rm, world, (55.0, 55.0), motes)
    near = (30.0, 45.0 - 2.0 - world.robot_radius - 0.1)  # clear of the box, inside the margin
    assert not world.point_free(near)
    assert pl.plan(near).found
    res = pl.plan((30.0, 45.0))  # inside the obstacle
    assert not res.found and "collision" in res.reason


def test_goal_within_the_margin_is_reached(open_world):
    world, rm, motes = open_world
    near = (30.0, 45.0 - 2.0 - world.robot_radius - 0.1)  # clear of the box, inside the margin
    res = TemperaturePlanner(rm, world, near, motes).plan((5.0, 5.0))
    assert res.found and np.allclose(res.path[-1], near)
    inside = TemperaturePlanner(rm, world, (30.0, 45.0), motes).plan((5.0, 5.0))  # goal in the box
    assert not inside.found and "goal" in inside.reason


def test_plot_writes_png(open_world, tmp_path):
    world, rm, motes = open_world
    pl = TemperaturePlanner(rm, world, (55.0, 55.0), motes)
    pl.update_motes(_hot_centre(motes), np.zeros(len(motes), bool))
    out = tmp_path / "plan.png"
    plot_plan(pl, pl.plan((5.0, 5.0)), out, resolution=1.0)
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("field,value", [("w_dist", -1.0), ("n_points", 1), ("mote_radius", 0.0),
                                         ("onboard_spacing", 0.0), ("ambient", float("nan"))])
def test_planner_config_validation_names_field(field, value):
    with pytest.raises(ValueError, match=field):
        PlannerConfig(**{field: value}).validate()


def test_bad_readings_are_rejected(open_world):
    world, rm, motes = open_world
    pl = TemperaturePlanner(rm, world, (55.0, 55.0), motes)
    with pytest.raises(ValueError, match="boolean"):
        pl.update_motes(np.zeros(len(motes)), np.full(len(motes), 7))
    with pytest.raises(ValueError, match="mote readings"):
        pl.update_motes(np.zeros(3), np.zeros(3, bool))
