"""Team sizes and sharing as sweep coordinates, and the report's section on teams."""
import math

import pytest

from experiments.cli import sweep as cli_sweep
from experiments.study import grid, report, runner
from experiments.study.teams import team_table


def test_robots_and_share_are_grid_coordinates_with_tags():
    jobs = grid.grid(envs=["0"], roadmaps=1, strategies=["border"], ranges=[50.0], robots=(1, 2, 4),
                     shares=("none", "network"))
    cells = [(j.tags["robots"], j.tags["share"]) for j in jobs]
    assert cells == [(1, "none"), (2, "none"), (2, "network"), (4, "none"), (4, "network")]
    assert all(j.config["run"]["robots"] == j.tags["robots"] and j.config["run"]["share"] == j.tags["share"]
               for j in jobs)
    assert len({j.key for j in jobs}) == 5 and "-k04-network-" in jobs[-1].key


def test_a_plain_grid_has_no_team_tags():
    (job,) = grid.grid(envs=["0"], roadmaps=1, strategies=["border"], ranges=[50.0])
    assert "robots" not in job.tags and "share" not in job.tags


def test_parse_robots_and_shares():
    assert cli_sweep.parse_robots("1,2,4") == (1, 2, 4)
    assert cli_sweep.parse_shares("none,network") == ("none", "network")
    for bad in ("0", "1,a", "2,2", "1.5"):
        with pytest.raises(ValueError, match="--robots"):
            cli_sweep.parse_robots(bad)
    with pytest.raises(ValueError, match="--share"):
        cli_sweep.parse_shares("none,radio")


ROOM = """
name = "sweep-room"
bounds = [0.0, 0.0, 8.0, 8.0]
start = [1.0, 4.0]
goal = [7.0, 4.0]
ignition = [4.0, 7.0]
wall_thickness = 0.1
wall_height = 0.3
motes = [[4.0, 7.0], [2.0, 2.0], [6.0, 2.0], [2.0, 6.0], [6.0, 6.0]]
[[hot_zones]]
cx = 4.0
cy = 7.0
sx = 1.0
sy = 1.0
"""


def test_report_has_a_section_on_teams_from_real_runs(tmp_path):
    from experiments.scenarios import arena_config

    path = tmp_path / "room.toml"
    path.write_text(ROOM)
    base = arena_config("spatiotemporal").replace("run", env=str(path), end_time=120.0)
    jobs = grid.grid(envs=[str(path)], roadmaps=1, strategies=["spatiotemporal"], ranges=[math.inf], base=base,
                     robots=(1, 2), shares=("none", "network"))
    rows = [runner.execute(j)[0] for j in jobs]
    assert all(r["status"] == "ok" for r in rows), [r["error"] for r in rows]
    table = team_table(rows)
    assert [(t["robots"], t["share"]) for t in table] == [(1, "none"), (2, "none"), (2, "network")]
    one, two = rows[0]["result"], rows[2]["result"]
    assert table[0]["messages_per_robot"] == one["messages_sent"]
    assert table[2]["messages_per_robot"] == two["messages_sent"] / 2 and table[2]["shared"] > 0
    assert table[2]["robot_success"] == sum(p["success"] for p in two["robots"]) / 2
    text, _ = report.render(rows)
    assert "## Several robots" in text and "| 2 | network |" in text
