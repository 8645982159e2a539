"""The rule that picks a sweep's runs for videos (pure function of the rows)."""
from __future__ import annotations

import random

import pytest

from experiments.study.picks import describe, pick_runs, video_name


def row(env, strategy, rng="onboard", rm=0, success=False, travel=300.0, peak=60.0, end="reached_goal",
        cause=None, status="ok", fault=None):
    rng = strategy if strategy in ("onboard", "ideal", "oracle") else rng
    tags = {"env": str(env), "roadmap": rm, "strategy": strategy, "range": rng, **({"fault": fault} if fault else {})}
    key = f"{fault + '-' if fault else ''}env{int(env):04d}-rm{rm}-{strategy}-{rng}"
    res = {"success": success, "reached": end == "reached_goal", "end_reason": end, "travel_time_s": travel,
           "max_temperature_c": peak, "cause": cause or ("success" if success else "believed_safe")}
    return {"key": key, "status": status, "tags": tags, "config": {}, "result": None if status != "ok" else res}


def grid():
    return [
        row(0, "onboard", success=True, travel=250, peak=40),
        row(0, "border", "50", success=True, travel=280, peak=45),  # same outcome: no pair here
        row(1, "onboard", success=False, travel=200, peak=90, cause="believed_safe"),
        row(1, "border", "20", success=True, travel=320, peak=50),  # differs by 40 degC
        row(2, "onboard", success=False, travel=150, peak=150, end="destroyed"),
        row(2, "border", "global", success=True, travel=310, peak=30),  # differs by 120 degC: the pair
        row(3, "onboard", success=True, travel=240, peak=50),
        row(3, "border", "30", success=False, travel=260, peak=200, end="end_of_fire"),  # wrong way round
        row(0, "spatiotemporal", "15", success=True, travel=290, peak=40),
        row(1, "spatiotemporal", "15", success=True, travel=270, peak=69),
        row(2, "spatiotemporal", "50", success=False, travel=100, peak=151, end="destroyed"),
        row(3, "spatiotemporal", "50", success=False, travel=500, peak=400, end="end_of_fire"),  # hotter, not destroyed
        row(4, "spatiotemporal", "50", status="failed"),
        row(4, "onboard", success=False, travel=10, peak=900, end="destroyed", fault="all-dead"),
    ]


def keys(picks):
    return [(p["group"], p["key"]) for p in picks]


def test_picks_follow_the_rule_in_order():
    picks = pick_runs(grid(), 20)
    assert keys(picks) == [
        ("pair", "env0002-rm0-onboard-onboard"), ("pair", "env0002-rm0-border-global"),  # the paper's case, widest gap
        ("fastest", "env0001-rm0-spatiotemporal-15"), ("worst", "env0002-rm0-spatiotemporal-50"),  # destroyed first
        ("fastest", "env0000-rm0-border-50"),
        ("worst", "env0003-rm0-border-30"),
        ("fastest", "env0003-rm0-onboard-onboard"),
        # on-board's worst failure is the pair's on-board run: picked once
    ]
    assert [p["title"] for p in picks[:2]] == ["on-board only vs border-response, environment 2: on-board only",
                                               "on-board only vs border-response, environment 2: border-response"]
    assert picks[0]["video"] == "videos/env0002-rm0-onboard-onboard.mp4"
    assert all(p["key"] for p in picks) and len({p["key"] for p in picks}) == len(picks)


def test_k_limits_and_order_does_not_matter():
    rows = grid()
    full = pick_runs(rows, 20)
    for k in range(len(full) + 2):
        got = pick_runs(rows, k)
        assert got == (full[:k] if k != 1 else [full[2]])  # the pair needs two slots
    shuffled = rows[:]
    random.Random(3).shuffle(shuffled)
    assert pick_runs(shuffled, 6) == full[:6]


def test_no_pair_where_on_board_and_border_agree():
    rows = [r for r in grid() if r["tags"]["env"] == "0"]
    picks = pick_runs(rows, 10)
    assert "pair" not in {p["group"] for p in picks}
    assert {p["key"] for p in picks} == {r["key"] for r in rows}  # each is the fastest safe of its strategy


def test_fault_rows_and_failed_runs_are_never_picked():
    picks = pick_runs(grid(), 50)
    assert not any(p["key"].startswith("all-dead") or p["key"].startswith("env0004") for p in picks)
    assert pick_runs([r for r in grid() if r["status"] != "ok" or r["tags"].get("fault")], 5) == []


def test_caption_says_what_the_video_shows():
    (b,) = [r for r in grid() if r["key"] == "env0002-rm0-spatiotemporal-50"]
    assert describe(b) == ("spatiotemporal, 50 m query range, environment 2, roadmap 0: was destroyed by the heat "
                           "after 100.0 s (cause: believed safe); peak base temperature 151.0 degC.")
    (g,) = [r for r in grid() if r["key"] == "env0002-rm0-border-global"]
    assert describe(g) == ("border-response, global query, environment 2, roadmap 0: reached the goal safely in "
                           "310.0 s; peak base temperature 30.0 degC.")
    (o,) = [r for r in grid() if r["key"] == "env0000-rm0-onboard-onboard"]
    assert describe(o).startswith("on-board only, no queries, environment 0")


@pytest.mark.parametrize("k", [-1, 2.5, True, "3"])
def test_bad_k_is_a_value_error(k):
    with pytest.raises(ValueError, match="--videos"):
        pick_runs(grid(), k)


def test_video_names_are_plain_file_names():
    assert video_name("env-real-robot-arena-rm0-border-rglobal-s0-ab12") == "env-real-robot-arena-rm0-border-rglobal-s0-ab12.mp4"
    assert video_name("a/b c") == "a_b_c.mp4"
