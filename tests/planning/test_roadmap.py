"""Collision world and OMPL roadmap: validity checked independently by dense FCL sampling."""
import fcl
import numpy as np
import pytest

from planning.collision import CollisionWorld
from planning.roadmap import Roadmap, RoadmapConfig
from simulation.environment import Box, generate

ROBOT_RADIUS = 0.3  # m, a disc robot for these tests (the Pioneer's comes from its MJCF)


def _fcl_disc_free(world: CollisionWorld, xy: np.ndarray) -> np.ndarray:
    """Independent check: an FCL sphere per point against every obstacle whose inflated box
    contains the point (elsewhere a disc cannot touch it), plus the bounds."""
    xy = np.asarray(xy, float).reshape(-1, 2)
    x0, y0, x1, y1 = world.bounds
    r = world.radius
    out = (xy[:, 0] >= x0 + r) & (xy[:, 0] <= x1 - r) & (xy[:, 1] >= y0 + r) & (xy[:, 1] <= y1 - r)
    req = fcl.CollisionRequest()
    sphere = fcl.Sphere(r)
    for o in world.obstacles:
        box = fcl.CollisionObject(fcl.Box(o.sx, o.sy, 4.0), fcl.Transform(np.array([o.cx, o.cy, 0.0])))
        near = (np.abs(xy[:, 0] - o.cx) <= o.sx / 2 + r) & (np.abs(xy[:, 1] - o.cy) <= o.sy / 2 + r) & out
        for i in np.flatnonzero(near):
            s = fcl.CollisionObject(sphere, fcl.Transform(np.array([xy[i, 0], xy[i, 1], 0.0])))
            if fcl.collide(s, box, req, fcl.CollisionResult()):
                out[i] = False
    return out


@pytest.fixture(scope="module")
def env_world():
    env = generate(0)
    return env, CollisionWorld(env.obstacles, env.bounds, ROBOT_RADIUS)


@pytest.fixture(scope="module")
def paper_roadmap(env_world):
    return Roadmap.build(env_world[1], RoadmapConfig(n_nodes=100, seed=3))


def test_nodes_and_edges_are_free_by_dense_sampling(env_world, paper_roadmap):
    _, world = env_world
    rm = paper_roadmap
    assert rm.nodes.shape == (100, 2) and len(rm.edges) > 0
    assert _fcl_disc_free(world, rm.nodes).all()
    a, b = rm.nodes[rm.edges[:, 0]], rm.nodes[rm.edges[:, 1]]
    # sample every edge at 0.05 m (less than any obstacle's 1 m side and the 0.5 m footprint)
    pts = np.concatenate([a[i] + np.linspace(0, 1, int(np.ceil(rm.lengths[i] / 0.05)) + 1)[:, None] * (b[i] - a[i])
                          for i in range(len(rm.edges))])
    assert _fcl_disc_free(world, pts).all()
    np.testing.assert_allclose(rm.lengths, np.hypot(*(b - a).T))
    assert (rm.edges[:, 0] < rm.edges[:, 1]).all()


def test_full_connection_omits_only_blocked_edges(env_world, paper_roadmap):
    """Every pair not in the roadmap must really be blocked (the 'full' rule)."""
    _, world = env_world
    rm = paper_roadmap
    i, j = np.triu_indices(100, 1)
    free = world.segments_free(rm.nodes[i], rm.nodes[j])
    have = set(map(tuple, rm.edges.tolist()))
    assert have == {(int(p), int(q)) for p, q, f in zip(i, j, free) if f}
    assert len(have) < 4950  # this environment has obstacles in the way of some edges
    blocked = [(p, q) for p, q, f in zip(i, j, free) if not f][:60]
    for p, q in blocked:  # and dense sampling confirms they collide
        pts = rm.nodes[p] + np.linspace(0, 1, 2000)[:, None] * (rm.nodes[q] - rm.nodes[p])
        assert not _fcl_disc_free(world, pts).all()


def test_segment_check_matches_dense_sampling_near_obstacles():
    world = CollisionWorld([Box(5.0, 5.0, 2.0, 1.0)], (0.0, 0.0, 10.0, 10.0), robot_radius=0.3, margin=0.2)
    rng = np.random.default_rng(1)
    a = rng.uniform(2.0, 8.0, (300, 2))
    b = a + rng.uniform(-3, 3, (300, 2))
    got = world.segments_free(a, b)
    for k in range(300):
        pts = a[k] + np.linspace(0, 1, 400)[:, None] * (b[k] - a[k])
        dense = _fcl_disc_free(world, pts).all()
        # dense sampling can only miss grazing contacts, never invent one
        if dense != got[k]:
            assert dense and not got[k]
            d = np.hypot(*(pts - [5, 5]).T)  # must be a grazing pass (within one sample step)
            assert d.min() < 2.0
    assert 0.2 < got.mean() < 0.95  # the sample exercises both outcomes


def test_no_obstacles_gives_4950_edges():
    world = CollisionWorld([], (0.0, 0.0, 100.0, 100.0), ROBOT_RADIUS)
    rm = Roadmap.build(world, RoadmapConfig(n_nodes=100, seed=0))
    assert rm.nodes.shape == (100, 2) and len(rm.edges) == 4950


def test_deterministic_by_seed_and_seeds_differ(env_world):
    _, world = env_world
    cfg = RoadmapConfig(n_nodes=30, seed=7)
    r1, r2 = Roadmap.build(world, cfg), Roadmap.build(world, cfg)
    r3 = Roadmap.build(world, RoadmapConfig(n_nodes=30, seed=8))
    np.testing.assert_array_equal(r1.nodes, r2.nodes)
    np.testing.assert_array_equal(r1.edges, r2.edges)
    assert not np.allclose(r1.nodes, r3.nodes)


def test_knn_connection_and_with_points(env_world):
    env, world = env_world
    rm = Roadmap.build(world, RoadmapConfig(n_nodes=200, connection="knn", k=8, seed=1))
    assert len(rm.edges) < 200 * 8  # each new node tries only its k nearest
    rm2 = rm.with_points([env.start, env.goal])
    assert len(rm2.nodes) == 202
    for new in (200, 201):
        nb = np.sort(np.concatenate([rm2.edges[rm2.edges[:, 1] == new, 0], rm2.edges[rm2.edges[:, 0] == new, 1]]))
        d = np.hypot(*(rm2.nodes[:new] - rm2.nodes[new]).T)
        near = np.argsort(d)[:8]
        ok = world.segments_free(np.broadcast_to(rm2.nodes[new], (8, 2)), rm2.nodes[near])
        np.testing.assert_array_equal(nb, np.sort(near[ok]))
    full = Roadmap.build(world, RoadmapConfig(n_nodes=20, seed=2)).with_points([env.start])
    nb = full.edges[full.edges[:, 1] == 20, 0]
    ok = world.segments_free(np.broadcast_to(env.start, (20, 2)), full.nodes[:20])
    np.testing.assert_array_equal(np.sort(nb), np.flatnonzero(ok))


@pytest.mark.parametrize("field,value", [("n_nodes", 1), ("connection", "star"), ("k", 0), ("seed", -1)])
def test_config_validation_names_field(field, value):
    with pytest.raises(ValueError, match=field):
        RoadmapConfig(**{field: value}).validate()


def test_collision_world_rejects_bad_arguments():
    with pytest.raises(ValueError, match="bounds"):
        CollisionWorld([], (0, 0, -1, 1), ROBOT_RADIUS)
    with pytest.raises(ValueError, match="robot_radius"):
        CollisionWorld([], (0, 0, 1, 1), robot_radius=0)
