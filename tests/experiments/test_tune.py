"""Controller tuning: real MuJoCo drives over short paths, tiny budgets."""
from __future__ import annotations

import re

import numpy as np
import pytest

from experiments.cli import main
from experiments.tuning.reference_paths import RefPath, cut_window, open_arena, suite
from experiments.tuning.tune import (CORRIDOR_M, PENALTY, Evaluator, drive_scored, load_gains,
                              score, total, tune, ScoreWeights)
from simulation.controller import GAIN_BOUNDS, TrackingGains
from simulation.environment import Box
import dataclasses

#: Deliberately poor: long fixed lookahead (cuts corners), no corner slowdown, weak wheels that
#: cannot brake as hard as the speed profile assumes (overshoots the end).
POOR = dict(max_wheel_accel=1.0, lookahead_min=0.6, lookahead_time=0.0, lookahead_max=0.6,
            corner_slowdown=0.0, decel=1.0, max_omega=0.8)


def _toml(path, table: dict, section="controller"):
    body = "".join(f"{k} = {v!r}\n" for k, v in table.items())
    path.write_text(f"[{section}]\n{body}")
    return path


def test_cli_tunes_poor_start_better_on_every_path_and_file_reproduces(tmp_path, capsys):
    start = _toml(tmp_path / "poor.toml", POOR)
    out = tmp_path / "g.toml"
    rc = main(["tune", "--budget", "10", "--paths", "small", "--workers", "1", "--seed", "3",
               "--start", str(start), "--out", str(out), "--no-progress"])
    assert rc == 0
    assert (tmp_path / "g.md").read_text().count("|  | tuned |") == 3  # one row per path
    assert (tmp_path / "g.png").stat().st_size > 10_000
    text = out.read_text()
    assert "command: firenav tune --budget 10 --paths small --seed 3" in text
    tuned = load_gains(out)  # the [controller] table loads through TrackingGains.from_dict
    poor = load_gains(start)
    # re-evaluated here, in this process (the search ran on a Dask worker)
    before, after = Evaluator(suite("small")).run([poor, tuned])
    for b, a in zip(before, after):
        assert a["score"] < b["score"], (b["path"], b["score"], a["score"])
    claimed = re.search(r"start ([\d.]+) -> tuned ([\d.]+)", text)
    assert float(claimed.group(1)) == pytest.approx(total(before), abs=1e-6)
    assert float(claimed.group(2)) == pytest.approx(total(after), abs=1e-6)
    # the file is what `firenav run --controller FILE` reads
    assert main(["config", "--controller", str(out)]) == 0
    assert "lookahead_min = " + repr(tuned.lookahead_min) in capsys.readouterr().out


def test_same_seed_same_result_and_never_worse_than_start():
    paths = suite("short-straight")
    ev = Evaluator(paths)
    start = TrackingGains(**POOR)
    a = tune(ev, 10, start, seed=7, progress=False)
    b = tune(ev, 10, start, seed=7, progress=False)
    assert [(g, s) for g, s in a.history] == [(g, s) for g, s in b.history]
    assert a.best == b.best and a.evaluations == 10
    assert a.history[0][0] == start  # the start is in the initial population
    assert a.best_score <= a.start_score
    c = tune(ev, 10, start, seed=8, progress=False)
    assert [g for g, _ in c.history[1:]] != [g for g, _ in a.history[1:]]
    for g, _ in a.history:  # every candidate within bounds
        for k, v in g.to_dict().items():
            lo, hi = GAIN_BOUNDS[k]
            assert lo <= v <= hi


def test_bad_gain_files_rejected(tmp_path, capsys):
    unknown = _toml(tmp_path / "unknown.toml", {"lookahead": 0.3})
    assert main(["run", "--controller", str(unknown)]) == 2
    err = capsys.readouterr().err
    assert "lookahead" in err and "unknown" in err
    high = _toml(tmp_path / "high.toml", {"max_omega": 50.0})
    assert main(["run", "--controller", str(high)]) == 2
    assert "max_omega" in capsys.readouterr().err
    with pytest.raises(ValueError, match="max_omega.*outside"):
        TrackingGains.from_dict({"max_omega": 50.0})
    with pytest.raises(ValueError, match="high.toml.*max_omega"):
        load_gains(high)
    assert main(["tune", "--start", str(unknown), "--paths", "small", "--workers", "0",
                 "--out", str(tmp_path / "x.toml"), "--no-progress"]) == 2
    assert "lookahead" in capsys.readouterr().err
    assert main(["tune", "--budget", "3", "--out", str(tmp_path / "x.toml")]) == 2
    assert "--budget" in capsys.readouterr().err
    assert main(["tune", "--paths", "nosuch", "--workers", "0", "--out", str(tmp_path / "x.toml")]) == 2
    assert "nosuch" in capsys.readouterr().err
    assert not (tmp_path / "x.toml").exists()


def test_obstacle_contact_is_penalised():
    pts = np.array([[0.0, 0.0], [3.0, 0.0]])
    free = open_arena("wall", pts)
    blocked = dataclasses.replace(free, obstacles=(Box(1.5, 0.0, 0.4, 2.0),))
    w = ScoreWeights()
    g = TrackingGains().to_dict()
    ok = drive_scored(g, RefPath("free", pts, free), w)
    hit = drive_scored(g, RefPath("blocked", pts, blocked), w)
    assert ok["contact_fraction"] == 0 and ok["score"] < 1.0
    assert hit["contact_fraction"] > 0 and not hit["arrived"]
    assert hit["score"] > 2 * PENALTY


def test_score_terms():
    m = dict(unstable="", rms_cte=0.0, max_cte=0.0, time=10.0, t_ideal=10.0, heading_error=0.0,
             effort=0.0, saturation=0.0, contact_fraction=0.0, arrived=True, progress=1.0, tipped=False)
    assert score(m) == 0.0
    assert score({**m, "max_cte": CORRIDOR_M * 1.01}) > PENALTY > score({**m, "max_cte": CORRIDOR_M * 0.99})
    assert score({**m, "time": 11.0}) == pytest.approx(ScoreWeights().time * 0.1)
    assert score({**m, "unstable": "bad qacc"}) >= 10 * PENALTY


def test_window_around_the_sharpest_vertex():
    long = np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 1.0], [20.0, 1.0], [30.0, 30.0]])
    w = cut_window(long, 6.0)
    assert np.linalg.norm(np.diff(w, axis=0), axis=1).sum() == pytest.approx(6.0)
    seg = np.diff(long, axis=0)
    turns = np.abs(np.angle(np.exp(1j * np.diff(np.arctan2(seg[:, 1], seg[:, 0])))))
    sharpest = long[1 + int(np.argmax(turns))]
    assert any(np.allclose(p, sharpest) for p in w)
