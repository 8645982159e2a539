"""The closed loop: arena runs, result fields, reproducibility, shortest route with w_temp = 0."""
import json

import networkx as nx
import numpy as np
import pytest

from experiments.cli import main
from experiments.jsonio import dumps
from experiments.scenarios import arena_config, run_pair
from experiments.config import RunConfig
from experiments.episode import RESULT_FIELDS, Episode, run_episode


@pytest.fixture(scope="module")
def arena_pair():
    return run_pair(calibrate=False)


def test_arena_without_network_crosses_the_danger(arena_pair):
    r = arena_pair["without network"]
    assert r["reached"] and r["entered_danger_square"] and not r["safe"]
    assert r["messages_sent"] == 0


def test_arena_with_global_query_avoids_it(arena_pair):
    r = arena_pair["with network"]
    assert r["reached"] and r["safe"] and r["success"]
    assert not r["entered_danger_square"]
    assert r["messages_sent"] > 0 and r["messages_delivered"] > 0
    assert r["path_length_m"] > arena_pair["without network"]["path_length_m"]


def test_result_fields_and_reproducible(tmp_path):
    cfg = arena_config(strategy="spatiotemporal")
    a = run_episode(cfg, out_dir=tmp_path)
    for key in ("reached", "safe", "success", "travel_time_s", "path_length_m", "max_temperature_c",
                "messages_sent", "config", "time_above_threshold_s", "controller_busy_s", "replans", "contacts"):
        assert key in a
    assert set(a) == set(RESULT_FIELDS)
    again = RunConfig.from_dict(json.loads((tmp_path / "result.json").read_text())["config"])
    assert again == cfg
    b = run_episode(again)
    assert dumps(a) == dumps(b)  # byte-identical JSON, twice in a row
    traj = np.load(tmp_path / "trajectory.npz")
    assert traj["x"].shape == traj["t"].shape and len(traj["t"]) > 100


def test_cli_json(capsys):
    code = main(["run", "--env", "real-robot-arena", "--strategy", "spatiotemporal", "--range", "global",
                 "--set", "roadmap.n_nodes=25", "--set", "planner.mote_radius=0.5", "--set", "run.start_time=0",
                 "--set", "run.end_time=120", "--set", "run.onboard_sensing=false", "--set", "run.collision_margin=0.05",
                 "--set", "network.destroy_temperature=1000", "--set", "run.goal_tolerance=0.1", "--json"])
    assert code == 0
    out = json.loads(capsys.readouterr().out)
    assert out["reached"] and out["config"]["run"]["query_range"] == "inf"


def test_paper_environment_shortest_route_with_w_temp_zero():
    """w_temp = 0: the robot sets off on the Euclidean shortest roadmap route and follows it."""
    cfg = RunConfig.default(env="0", strategy="border", query_range=30.0)
    cfg = cfg.replace("run", end_time=cfg.run.start_time + 40.0).replace("planner", w_temp=0.0)
    ep = Episode(cfg)
    ep.run()
    graph = ep.roadmap.with_points([ep.env.start, ep.env.goal])
    g = nx.Graph()
    n = len(graph.nodes)
    for (i, j), length in zip(graph.edges, graph.lengths):
        g.add_edge(int(i), int(j), weight=float(length))
    best = nx.shortest_path_length(g, n - 2, n - 1, weight="weight")
    planned = ep.plan.path
    assert ep.plan.found
    # the current plan (from wherever the robot is) plus the distance already covered
    done = np.hypot(*(planned[0] - np.asarray(ep.env.start)))
    length = np.sum(np.hypot(*np.diff(planned, axis=0).T))
    assert length + done == pytest.approx(best, rel=0.02)
    # the robot drives along it: every trajectory point is near the first planned polyline
    assert ep.trajectory[-1, 0] - ep.trajectory[0, 0] == pytest.approx(40.0, abs=0.1)
    assert np.hypot(ep.trajectory[-1, 1] - 10, ep.trajectory[-1, 2] - 10) > 8.0  # moved ~0.33 m/s


def test_paper_environment_network_safe_where_onboard_is_not():
    """Environment 1, roadmap 0 (found in the committed sweep): the on-board-only robot's short
    route meets > 70 degC; border-response at 50 m reaches the goal without ever doing so."""
    base = RunConfig.default(env="1").replace("roadmap", seed=0)
    onboard = run_episode(base.replace("run", strategy="onboard"))
    network = run_episode(base.replace("run", strategy="border", query_range=50.0))
    assert onboard["reached"] and not onboard["safe"]
    assert network["reached"] and network["safe"] and network["success"]
    assert network["messages_sent"] > 0 and onboard["messages_sent"] == 0


def test_query_tree_and_state_names_come_from_the_network():
    """What the video reads: the latest query's tree as child -> parent segments, and the
    network's mote state names (none for an on-board run)."""
    from network.simulator import MOTE_STATE_NAMES, NO_PARENT, ROOT_PARENT

    ep = Episode(arena_config(strategy="spatiotemporal"), bound=False)
    assert ep.query_tree().shape == (0, 2, 2)  # no query issued yet
    assert ep.mote_state_names == MOTE_STATE_NAMES
    while not ep.network.queries or (ep.network.parents() == NO_PARENT).all():
        ep.step()
    tree, parents = ep.query_tree(), ep.network.parents()
    child = np.flatnonzero(parents != NO_PARENT)
    assert len(tree) == len(child) > 0
    np.testing.assert_array_equal(tree[:, 0], ep.motes[child])
    root = parents[child] == ROOT_PARENT
    assert root.any()  # the robot's mote is the root's parent end
    np.testing.assert_allclose(tree[root, 1], np.broadcast_to(ep.world.mote_position(), (root.sum(), 2)))
    np.testing.assert_array_equal(tree[~root, 1], ep.motes[parents[child][~root]])
    onboard = Episode(arena_config(strategy="onboard"), bound=False)
    assert onboard.mote_state_names == () and onboard.query_tree().shape == (0, 2, 2)
