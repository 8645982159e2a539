"""Bad input: one line on stderr naming what is wrong, exit status 2, no traceback, nothing touched."""
import os
import subprocess
import sys

import pytest

from experiments.cli import main
from experiments.config import RunConfig


def fails(capsys, argv, expect):
    code = main(argv)
    err = capsys.readouterr().err.strip()
    assert code == 2, (argv, err)
    assert len(err.splitlines()) == 1, err
    assert "Traceback" not in err
    assert expect in err, err
    return err


@pytest.mark.parametrize(
    "setting, expect",
    [
        ("run.colour=1", "unknown key 'colour'"),
        ("wheels.x=1", "unknown section 'wheels'"),
        ("run.seed=abc", "run.seed: expected an integer"),
        ("network.loss=1.5", "loss"),
        ("network.loss=-0.1", "loss"),
        ("run.query_range=0", "run.query_range"),
        ("run.query_range=-5", "run.query_range"),
        ("network.t_p=0", "t_p"),
        ("network.dt=-1", "dt"),
        ("run.max_speed=-0.1", "run.max_speed"),
        ("run.start=[500.0, 10.0]", "outside the arena"),
        ("run.goal=[-3.0, 10.0]", "outside the arena"),
        ("roadmap.n_nodes=1", "n_nodes"),
        ("run.strategy=teleport", "run.strategy"),
        ("run.env=-1", "non-negative integer"),
        ("run.env=2.5", "non-negative integer"),
        ("noequals", "expected section.key=value"),
    ],
)
def test_bad_set(capsys, setting, expect):
    fails(capsys, ["config", "--set", setting], expect)


def test_start_inside_obstacle(capsys):
    from simulation.environment import generate

    box = generate(0).obstacles[0]
    fails(capsys, ["config", "--set", f"run.start=[{box.cx}, {box.cy}]"], "inside obstacle")


def test_bad_config_files(capsys, tmp_path):
    junk = tmp_path / "junk.toml"
    junk.write_bytes(b"\x89PNG\r\n\x1a\n\x00\x00")
    fails(capsys, ["config", "--config", str(junk)], "not valid TOML")
    typo = tmp_path / "typo.toml"
    typo.write_text("[network]\nloss_rate = 0.3\n")
    fails(capsys, ["config", "--config", str(typo)], "loss_rate: unknown key")
    wrong = tmp_path / "wrong.toml"
    wrong.write_text("[run]\nseed = 'one'\n")
    fails(capsys, ["config", "--config", str(wrong)], "run.seed: expected an integer")
    fails(capsys, ["config", "--config", str(tmp_path / "missing.toml")], "cannot read")


def test_empty_mote_list_in_environment_file(capsys, tmp_path):
    from simulation.environment import generate, save

    d = generate(0)
    path = tmp_path / "env.json"
    save(d, path)
    text = path.read_text()
    import json

    data = json.loads(text)
    data["motes"] = []
    path.write_text(json.dumps(data))
    fails(capsys, ["config", "--set", f"run.env={str(path)!r}".replace("'", '"')], "mote list is empty")


def test_bad_env_ids_on_run(capsys):
    fails(capsys, ["run", "--env", "-3"], "non-negative integer")
    fails(capsys, ["run", "--env", "x1"], "non-negative integer")
    fails(capsys, ["run", "--range", "0"], "--range")


def test_unwritable_output_folder(capsys, tmp_path):
    ro = tmp_path / "ro"
    ro.mkdir()
    (ro / "keep.txt").write_text("precious")
    ro.chmod(0o500)
    try:
        if os.access(ro, os.W_OK):  # root ignores permission bits: use a path under a file instead
            target = str(ro / "keep.txt" / "sub")
        else:
            target = str(ro / "sub")
        fails(capsys, ["run", "--env", "real-robot-arena", "--out", target], "cannot create output folder")
        fails(capsys, ["run", "--env", "real-robot-arena", "--video", target + "/v.mp4"], "cannot create output folder")
    finally:
        ro.chmod(0o700)
    assert (ro / "keep.txt").read_text() == "precious"


def test_config_show_round_trips(capsys, tmp_path):
    assert main(["config", "--show"]) == 0
    text = capsys.readouterr().out
    path = tmp_path / "c.toml"
    path.write_text(text)
    assert RunConfig.from_toml(path) == RunConfig.default()


def test_set_overrides_apply():
    cfg = RunConfig.default().with_overrides(["network.loss=0.35", "run.query_range=global", "run.env=4"])
    assert cfg.network.loss == 0.35 and cfg.run.query_range == float("inf") and cfg.run.env == "4"


def test_subprocess_error_has_no_traceback():
    r = subprocess.run([sys.executable, "-m", "experiments.cli", "run", "--set", "network.loss=2"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 2
    assert "Traceback" not in r.stderr and len(r.stderr.strip().splitlines()) == 1


def test_demo_runs_both_halves_on_a_short_horizon(tmp_path, capsys):
    from experiments.cli import main

    out = tmp_path / "demo"
    assert main(["demo", "--no-video", "--out", str(out), "--set", "run.end_time=420"]) == 0
    for half in ("onboard", "border"):
        assert (out / half / "result.json").is_file() and (out / half / "trajectory.png").is_file()
    text = capsys.readouterr().out
    assert "## on-board sensing only" in text and "## border at 50 m" in text


def test_bad_video_counts_fail_before_anything_runs(capsys, tmp_path):
    out = tmp_path / "sweep"
    fails(capsys, ["sweep", "--envs", "real-robot-arena", "--videos", "-2", "--out", str(out)], "--videos")
    assert not out.exists()
    out.mkdir()
    (out / "results.jsonl").write_text("")
    fails(capsys, ["report", str(out), "--videos", "-1"], "--videos: must be a whole number >= 0")
    fails(capsys, ["report", str(out), "--videos", "2", "--workers", "0"], "--workers")
    assert sorted(p.name for p in out.iterdir()) == ["results.jsonl"]
