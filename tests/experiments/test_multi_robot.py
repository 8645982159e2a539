"""Several robots in one world and one network (experiments.team), in a small static room."""
import math

import pytest

from experiments.config import RunConfig
from experiments.episode import run_episode
from experiments.scenarios import ARENA_SETTINGS

#: An 8 m x 8 m room, no obstacles, one hot square (300 degC) centred at (4, 6.5) with a mote at
#: its centre; the other motes lie well away from the robots' lanes.
ROOM = """
name = "team-room"
bounds = [0.0, 0.0, 8.0, 8.0]
start = [1.0, 1.0]
goal = [7.0, 7.0]
ignition = [4.0, 6.5]
wall_thickness = 0.1
wall_height = 0.3
motes = [[4.0, 6.5], [4.0, 3.5], [2.5, 3.0], [5.5, 3.0], [4.0, 0.3]]
[[hot_zones]]
cx = 4.0
cy = 6.5
sx = 1.0
sy = 1.0
"""


@pytest.fixture(scope="module")
def room(tmp_path_factory):
    path = tmp_path_factory.mktemp("team") / "room.toml"
    path.write_text(ROOM)
    return str(path)


def room_config(room, loss: float = 0.2, **run) -> RunConfig:
    d = {section: dict(fields) for section, fields in ARENA_SETTINGS.items()}
    d["run"].update(env=room, end_time=150.0, **run)
    d["planner"] = {"mote_radius": 0.8}
    d["network"]["loss"] = loss
    return RunConfig.from_dict(d)


CROSSING = {"robots": 2, "strategy": "onboard", "start": [1.0, 1.0, 7.0, 1.0], "goal": [7.0, 7.0, 1.0, 7.0]}


def test_two_robots_whose_straight_routes_cross_do_not_collide(room):
    r = run_episode(room_config(room, **CROSSING), bound=False)
    assert r["success"] and r["team"]["successes"] == 2
    assert r["robot_collisions"] == 0 and all(p["robot_collisions"] == 0 for p in r["robots"])
    assert r["robots"][1]["yield_s"] > 0 and r["robots"][0]["yield_s"] == 0  # robot 1 gave way
    assert r["travel_time_s"] == max(p["travel_time_s"] for p in r["robots"])  # both set off at once


def test_without_yielding_the_same_robots_do_collide(room):
    r = run_episode(room_config(room, **CROSSING, yield_distance=0.0), bound=False)
    assert r["robot_collisions"] > 0 and r["robots"][0]["robot_collisions"] > 0


ROUTES = {"robots": 2, "strategy": "spatiotemporal", "start": [0.8, 1.0, 0.8, 6.5], "goal": [7.2, 1.0, 7.2, 6.5],
          "query_ranges": [math.inf, 0.05], "yield_distance": 0.0, "depart_interval": 10.0}


def test_with_sharing_the_robot_behind_avoids_heat_it_never_queried(room):
    """Robot 1 sets off 10 s after robot 0; its own query disc (5 cm) holds no mote; its lane runs
    through the hot square. Robot 0 (global query, a cool lane) hears the square's mote and passes it on (no loss here:
    robot 0 joins robot 1's first tree for sure)."""
    keep = {}
    shared = run_episode(room_config(room, loss=0.0, **ROUTES, share="network"), bound=False, keep=keep)
    alone = run_episode(room_config(room, loss=0.0, **ROUTES, share="none"), bound=False)
    hot_mote = 0
    team = keep["episode"]
    assert hot_mote not in team.ports[1].first_hand and hot_mote in team.ports[0].first_hand
    assert team.ports[1].shared_readings > 0 and shared["robots"][0]["shared_packets"] > 0
    assert shared["robots"][1]["success"] and shared["robots"][1]["max_temperature_c"] < 70.0
    assert not alone["robots"][1]["safe"]  # without the news it drives into the square
    assert shared["robots"][0]["success"] and alone["robots"][0]["success"]
    one = shared["robots"][1]  # its time counts from its departure
    assert one["depart_s"] == 10.0 and shared["travel_time_s"] == pytest.approx(10.0 + one["travel_time_s"])


def test_message_counts_add_up(room):
    r = run_episode(room_config(room, loss=0.0, **ROUTES, share="network"), bound=False)
    per, team = r["robots"], r["team"]
    for key in ("sent", "passed", "query", "receptions", "delivered", "shared", "lost"):
        assert r["messages"][key] == sum(p["messages"][key] for p in per), key
    assert r["messages_sent"] == team["messages_sent"] == sum(p["messages_sent"] for p in per)
    assert team["shared_messages"] == r["messages"]["shared"] >= team["shared_packets_originated"] > 0
    assert r["messages_sent"] == sum(r["messages"][k] for k in ("query", "data", "forward", "shared"))
    assert r["messages_delivered"] == sum(p["messages_delivered"] for p in per)


@pytest.mark.parametrize("fields, says", [
    ({"robots": 0}, "run.robots"),
    ({"robots": 2.5}, "run.robots"),
    ({"share": "radio"}, "run.share"),
    ({"robot_spacing": 0.0}, "run.robot_spacing"),
    ({"yield_distance": -1.0}, "run.yield_distance"),
    ({"robots": 2, "query_ranges": [10.0]}, "run.query_ranges"),
    ({"robots": 2, "start": [1.0, 1.0, 2.0]}, "run.start"),
    ({"depart_interval": -1.0}, "run.depart_interval"),
    ({"robots": 3, "depart_interval": 2000.0}, "run.depart_interval"),
])
def test_bad_team_settings_are_one_line(fields, says):
    with pytest.raises(ValueError) as exc:
        RunConfig.default(**fields)
    assert says in str(exc.value) and "\n" not in str(exc.value)


def test_default_starts_spread_across_the_start_goal_line_and_are_free():
    from experiments.episode import collision_world
    from experiments.team import team_positions

    cfg = RunConfig.default(robots=4)
    env = cfg.run.environment()
    starts, goals = team_positions(cfg.run, env, collision_world(cfg, env))
    assert starts[0] == tuple(env.start) and goals[0] == tuple(env.goal) and len(set(starts)) == 4
    c = collision_world(cfg, env)
    for p in starts + goals:
        assert c.point_free(p)
    d = [math.dist(a, b) for i, a in enumerate(starts) for b in starts[i + 1:]]
    assert min(d) >= cfg.run.robot_spacing - 1e-5  # positions are rounded to 1 um


def test_too_crowded_a_room_is_one_line(room):
    with pytest.raises(ValueError, match="run.robots: only"):
        from experiments.team import Team

        Team(room_config(room, robots=40, strategy="onboard"), bound=False)


HEAD_ON = {"robots": 2, "strategy": "onboard", "start": [1.0, 4.0, 7.0, 4.0], "goal": [7.0, 4.0, 1.0, 4.0]}


@pytest.mark.parametrize("yield_m, touch", [(2.0, False), (0.0, True)])
def test_head_on_the_lower_priority_robot_steps_aside(room, yield_m, touch):
    """Both on one line, facing each other: robot 1 leaves robot 0's corridor, then goes on;
    without the rule (yield distance 0) they meet."""
    r = run_episode(room_config(room, **HEAD_ON, yield_distance=yield_m), bound=False)
    assert (r["robot_collisions"] > 0) == touch
    if not touch:
        assert r["success"] and r["robots"][1]["yield_s"] > 0 and r["robots"][0]["yield_s"] == 0


def test_an_episode_is_one_robot():
    from experiments.episode import Episode

    with pytest.raises(ValueError, match="run.robots: an Episode drives one robot"):
        Episode(RunConfig.default(robots=2), bound=False)
