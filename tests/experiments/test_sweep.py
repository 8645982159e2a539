"""Sweep grid, results file (append, torn tail, resume) and the CLI's refusals; no cluster here."""
from __future__ import annotations

import json
import math

import pytest

from experiments.study import grid, runner
from experiments.cli import sweep as cli_sweep
from experiments.cli import main as cli
from experiments.jsonio import dumps
from experiments.study.results import ResultsWriter, load_rows, read_rows, repair


def test_default_grid_is_the_papers_340_runs_plus_the_references():
    jobs = grid.grid()
    assert len(jobs) == 380 and len({j.key for j in jobs}) == 380
    by = {}
    for j in jobs:
        by.setdefault(j.tags["strategy"], []).append(j)
    assert len(by["onboard"]) == 20 and len(by["spatiotemporal"]) == 160 and len(by["border"]) == 160
    assert len(by["ideal"]) == 20 and len(by["oracle"]) == 20  # once per roadmap, like on-board
    assert {j.tags["range"] for s in ("onboard", "ideal", "oracle") for j in by[s]} == {"onboard", "ideal", "oracle"}
    assert {j.config["roadmap"]["seed"] for j in jobs} == {0, 1}
    assert {j.config["run"]["env"] for j in jobs} == {str(i) for i in range(10)}
    ranges = {j.config["run"]["query_range"] for j in by["border"]}
    assert ranges == {15.0, 20.0, 30.0, 40.0, 50.0, 60.0, 70.0, math.inf}
    # every (env, roadmap, strategy, range) cell once, config consistent with the tags
    for j in jobs:
        assert j.config["run"]["strategy"] == j.tags["strategy"] and j.config["roadmap"]["seed"] == j.tags["roadmap"]
    assert [j.key for j in grid.grid()] == [j.key for j in jobs]  # stable


def test_key_follows_the_config():
    a = grid.grid(envs=["3"], roadmaps=1, strategies=["border"], ranges=[50.0])
    b = grid.grid(envs=["3"], roadmaps=1, strategies=["border"], ranges=[50.0], overrides=["network.loss=0.5"])
    assert a[0].key != b[0].key and b[0].config["network"]["loss"] == 0.5
    assert a[0].key.startswith("env0003-rm0-border-r0050.00-s0-")


def test_fault_preset_grid():
    jobs = grid.fault_grid()
    names = [f[0] for f in grid.FAULTS]
    assert len(jobs) == len(names) * 20 and len({j.key for j in jobs}) == len(jobs)
    dead = [j for j in jobs if j.tags["fault"] == "all-dead"]
    assert dead and all(j.config["network"]["failure_rate"] == 1.0 and j.config["network"]["failure_time"] == 0 for j in dead)
    assert all(j.config["network"]["failure_time"] == grid.FAULT_TIME for j in jobs if j.tags["fault"] == "failure-30")
    lossy = [j for j in jobs if j.tags["fault"] == "loss-90"]
    assert all(j.config["network"]["loss"] == 0.9 and j.config["run"]["strategy"] == "border" for j in lossy)


@pytest.mark.parametrize("text", ["-1", "a", "3-1", "1,,2", "2.5"])
def test_bad_envs(text):
    with pytest.raises(ValueError, match="--envs"):
        cli_sweep.parse_envs(text)


def test_env_ranges_and_ranges():
    assert cli_sweep.parse_envs("0-2,5,real-robot-arena") == ["0", "1", "2", "5", "real-robot-arena"]
    assert cli_sweep.parse_ranges("15, 50,global") == [15.0, 50.0, math.inf]
    for bad in ("0", "-3", "far"):
        with pytest.raises(ValueError, match="--ranges"):
            cli_sweep.parse_ranges(bad)
    with pytest.raises(ValueError, match="--strategies"):
        cli_sweep.parse_strategies("border,fast")


def _row(i, status="ok"):
    return {"key": f"k{i:03d}", "status": status, "tags": {}, "config": {"run": {"query_range": math.inf}},
            "result": {"x": i * 0.1}, "error": None}


def test_torn_last_line_is_repaired_keeping_every_whole_row(tmp_path):
    path = tmp_path / "results.jsonl"
    with ResultsWriter(path) as w:
        for i in range(5):
            w.append(_row(i))
    whole = path.read_bytes()
    assert whole.count(b"\n") == 5 and json.loads(whole.splitlines()[0])["config"]["run"]["query_range"] == "inf"  # experiments.jsonio
    for tail in (dumps(_row(5))[:37].encode(), dumps(_row(5)).encode(), b"\x00\x00\x00"):
        path.write_bytes(whole + tail)  # a kill during the 6th append
        rows, torn = read_rows(path)
        assert torn and [r["key"] for r in rows] == [f"k{i:03d}" for i in range(5)]
        assert repair(path) == len(tail)
        assert path.read_bytes() == whole  # whole rows kept byte for byte
    assert repair(path) == 0


def test_corrupt_middle_line_is_an_error_not_a_repair(tmp_path):
    path = tmp_path / "results.jsonl"
    path.write_text(dumps(_row(0)) + "\n" + "garbage\n" + dumps(_row(1)) + "\n")
    with pytest.raises(ValueError, match=":2: not a results row"):
        read_rows(path)


def test_rows_sorted_by_key_and_last_row_of_a_key_wins(tmp_path):
    path = tmp_path / "results.jsonl"
    with ResultsWriter(path) as w:
        for i in (3, 1, 2):
            w.append(_row(i))
        w.append(dict(_row(1), status="failed"))
    rows = load_rows(tmp_path)
    assert [r["key"] for r in rows] == ["k001", "k002", "k003"] and rows[0]["status"] == "failed"


def test_second_writer_is_refused(tmp_path):
    with ResultsWriter(tmp_path / "results.jsonl"):
        with pytest.raises(ValueError, match="another sweep"):
            with ResultsWriter(tmp_path / "results.jsonl"):
                pass


def test_pending_resumes_and_refuses_to_overwrite(tmp_path):
    jobs = grid.grid(envs=["real-robot-arena"], roadmaps=2, strategies=["onboard", "border"], ranges=[math.inf])
    with ResultsWriter(tmp_path / "results.jsonl") as w:
        w.append({"key": jobs[1].key, "status": "ok", "tags": jobs[1].tags, "config": jobs[1].config,
                  "result": {}, "error": None})
    with open(tmp_path / "results.jsonl", "ab") as fh:
        fh.write(b'{"key": "half')
    before = (tmp_path / "results.jsonl").read_bytes()
    with pytest.raises(ValueError, match="--resume"):
        runner.pending(jobs, tmp_path, resume=False)
    assert (tmp_path / "results.jsonl").read_bytes() == before  # nothing touched
    todo, cut = runner.pending(jobs, tmp_path, resume=True)
    assert [j.key for j in todo] == [j.key for j in jobs if j.key != jobs[1].key] and cut == len(b'{"key": "half')


def test_cli_refusals(tmp_path, capsys):
    out = tmp_path / "s"
    out.mkdir()
    (out / "results.jsonl").write_text(dumps(_row(0)) + "\n")
    before = (out / "results.jsonl").read_bytes()
    assert cli(["sweep", "--envs", "real-robot-arena", "--out", str(out), "--no-progress"]) == 2
    assert "--resume" in capsys.readouterr().err
    assert (out / "results.jsonl").read_bytes() == before
    assert cli(["sweep", "--envs", "-4", "--out", str(tmp_path / "t")]) == 2
    assert cli(["sweep", "--set", "network.loss=2", "--out", str(tmp_path / "t")]) == 2
    assert "loss" in capsys.readouterr().err
    (tmp_path / "file").write_text("not a folder")  # unwritable even for root
    assert cli(["sweep", "--envs", "real-robot-arena", "--out", str(tmp_path / "file" / "x"), "--no-progress"]) == 2
    assert "cannot create output folder" in capsys.readouterr().err
    assert cli(["report", str(tmp_path / "nothing")]) == 2
    assert not (tmp_path / "t").exists()
