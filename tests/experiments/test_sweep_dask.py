"""Tiny real sweeps on a real 2-process LocalCluster with the real episode on the small arena.

Runs are shortened to 30 s of fire time after the robot sets off (``run.end_time=430``).
"""
from __future__ import annotations

import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import cloudpickle
import dask
import distributed  # noqa: F401  (its config defaults must be loaded before dask.config.set)
import pytest

from experiments.study import figures, grid, report, runner
from experiments.cli import build_parser, main as cli
from experiments.cli.sweep import jobs_from_args
from experiments.jsonio import dumps, plain
from experiments.study.results import RESULTS_NAME, load_rows, read_rows

cloudpickle.register_pickle_by_value(sys.modules[__name__])  # workers cannot import tests/

SHORT = ["run.end_time=430"]
ROOT = Path(__file__).resolve().parents[2]


def flaky(cfg):
    """The real episode, except one cell raises and one kills its worker process."""
    if cfg.run.strategy == "spatiotemporal" and cfg.roadmap.seed == 1 and cfg.run.query_range == 1.5:
        raise RuntimeError("injected failure")
    if cfg.run.strategy == "onboard" and cfg.roadmap.seed == 1 and cfg.run.seed == 7:
        os._exit(3)  # a segfault-like death of the worker
    return runner.run_cached(cfg)


def tiny_grid():
    return grid.grid(envs=["real-robot-arena"], roadmaps=2, strategies=["onboard", "spatiotemporal", "border"],
                      ranges=[1.5, math.inf], overrides=SHORT)


@pytest.fixture(scope="module")
def client():
    with dask.config.set({"distributed.scheduler.allowed-failures": 0}):  # a worker death fails at once
        c = runner.make_client(workers=2)
    yield c
    runner.close_client(c)


def test_tiny_sweep_rows_failures_report(client, tmp_path):
    jobs = tiny_grid()
    dying = grid.grid(envs=["real-robot-arena"], roadmaps=2, strategies=["onboard"], overrides=[*SHORT, "run.seed=7"])[1:]
    s = runner.run_sweep(jobs + dying, tmp_path, run_fn=flaky, client=client, progress=False)
    assert (s.total, s.done, s.failed) == (len(jobs) + 1, len(jobs) + 1, 2)
    rows = load_rows(tmp_path)
    assert [r["key"] for r in rows] == sorted(j.key for j in jobs + dying)
    by = {r["key"]: r for r in rows}
    failed = {k for k, r in by.items() if r["status"] == "failed"}
    raised = [j.key for j in jobs if j.tags == {"env": "real-robot-arena", "roadmap": 1, "strategy": "spatiotemporal", "range": "1.5"}]
    assert failed == {raised[0], dying[0].key}
    assert by[raised[0]]["error"]["type"] == "RuntimeError" and "injected failure" in by[raised[0]]["error"]["message"]
    assert by[dying[0].key]["error"]["where"] == "dask"  # the worker died; the sweep went on
    for r in rows:
        assert r["config"] == plain(next(j.config for j in jobs + dying if j.key == r["key"]))  # as written
        if r["status"] == "ok":
            res = r["result"]
            assert {"reached", "safe", "success", "travel_time_s", "messages_sent", "messages"} <= set(res)
            assert "wall_time_s" not in res  # rows are deterministic; timings live beside them
            assert (res["messages_sent"] == 0) == (r["tags"]["strategy"] == "onboard")
    # the report, then `firenav report DIR` rebuilds the same from the file alone
    written = report.write_report(tmp_path)
    first = (tmp_path / "report.md").read_text()
    assert "injected failure" in first  # the figures, the failure causes' figure and report.md:
    assert sorted(p.name for p in written) == sorted([*figures.FIGURES.values(), figures.CAUSES_FIGURE, "report.md"])
    for p in written:
        p.unlink()
    assert cli(["report", str(tmp_path)]) == 0
    assert (tmp_path / "report.md").read_text() == first
    assert all((tmp_path / name).stat().st_size > 5000 for name in figures.FIGURES.values())
    # the same grid on 1 worker gives byte-identical rows
    one = tmp_path / "one"
    c1 = runner.make_client(workers=1)
    try:
        runner.run_sweep(jobs, one, run_fn=flaky, client=c1, progress=False)
    finally:
        runner.close_client(c1)
    lines = lambda rows: [dumps(r) for r in rows]  # noqa: E731
    assert lines(load_rows(one)) == lines([by[j.key] for j in sorted(jobs, key=lambda j: j.key)])


def test_killed_sweep_resumes_to_exactly_one_row_per_run(client, tmp_path):
    argv = ["sweep", "--envs", "real-robot-arena", "--roadmaps", "3", "--strategies", "onboard,border",
            "--ranges", "1.5,3,global", "--out", str(tmp_path), "--workers", "2", "--no-progress",
            *[x for s in SHORT for x in ("--set", s)]]
    jobs = jobs_from_args(build_parser().parse_args(argv))
    assert len(jobs) == 12
    proc = subprocess.Popen([sys.executable, "-m", "experiments.cli", *argv], cwd=ROOT, start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    path = tmp_path / RESULTS_NAME
    deadline = time.monotonic() + 60
    try:
        while time.monotonic() < deadline and len(read_rows(path)[0]) < 3:
            time.sleep(0.05)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)  # the client and its whole LocalCluster, mid-sweep
        proc.wait()
    before = path.read_bytes()
    done_before, _ = read_rows(path)
    assert 3 <= len(done_before) < len(jobs), "kill landed after the sweep finished: grid too small"
    with open(path, "ab") as fh:  # and as if the kill had torn a row half-written
        fh.write(dumps({"key": "x", "status": "ok"}).encode()[:20])
    s = runner.run_sweep(jobs, tmp_path, scheduler=client.scheduler.address, resume=True, progress=False)  # --scheduler
    assert s.skipped == len(done_before) and s.done == len(jobs) - len(done_before)
    rows = load_rows(tmp_path)
    assert sorted(r["key"] for r in rows) == sorted(j.key for j in jobs)
    assert len(read_rows(path)[0]) == len(jobs) and not read_rows(path)[1]  # one row per run, no torn tail
    assert path.read_bytes().startswith(before[: before.rfind(b"\n") + 1])  # finished rows untouched
    assert all(r["status"] == "ok" for r in rows)
    # resuming a complete sweep runs nothing
    assert runner.run_sweep(jobs, tmp_path, client=client, resume=True, progress=False).done == 0


def _nan_paths(obj, path=""):
    if isinstance(obj, float) and math.isnan(obj):
        return [path]
    if isinstance(obj, dict):
        return [p for k, v in obj.items() for p in _nan_paths(v, f"{path}.{k}")]
    if isinstance(obj, list):
        return [p for i, v in enumerate(obj) for p in _nan_paths(v, f"{path}[{i}]")]
    return []


def test_fault_preset_on_the_arena(tmp_path, capsys):
    argv = ["sweep", "--preset", "faults", "--envs", "real-robot-arena", "--roadmaps", "1", "--ranges", "global",
            "--out", str(tmp_path), "--workers", "2", "--no-progress", "--set", "run.end_time=430",
            "--set", "network.failure_time=410"]  # failures strike inside the short run
    assert cli(argv) == 0
    rows = load_rows(tmp_path)
    assert sorted(r["tags"]["fault"] for r in rows) == sorted(f[0] for f in grid.FAULTS)
    for r in rows:
        assert r["status"] == "ok", (r["key"], r["error"])  # every fault is survived
        assert not _nan_paths(r["result"]), (r["key"], _nan_paths(r["result"]))
    by = {r["tags"]["fault"]: r["result"] for r in rows}
    assert by["robot-isolated"]["messages"].get("delivered", 0) == 0  # the robot heard nothing
    text = (tmp_path / "report.md").read_text()
    table = text.split("## Fault matrix")[1]
    for name, _, _ in grid.FAULTS:
        assert f"| {name} | 1 | 1 |" in table
