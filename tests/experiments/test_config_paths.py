"""``firenav config --show`` names the cache folder and the robot model, and still loads as TOML."""
from __future__ import annotations

import tomllib

from experiments.cli import main
from experiments.config import RunConfig


def test_config_show_names_the_folders(monkeypatch, tmp_path, capsys):
    monkeypatch.delenv("FIRENAV_CACHE", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    monkeypatch.setenv("FIRENAV_CACHE_KEEP", "7")
    assert main(["config", "--show"]) == 0
    out = capsys.readouterr().out
    head = [line for line in out.splitlines() if line.startswith("#")]
    assert f"# cache: {tmp_path / 'xdg' / 'firenav'} " in head[0]
    assert "keeps the 7 most recently used fire fields" in head[1]
    assert head[2].endswith("pioneer3dx") and "robot model" in head[2]
    assert RunConfig.from_dict(tomllib.loads(out)) == RunConfig.default()


def test_config_show_bad_keep_is_one_line(monkeypatch, capsys):
    monkeypatch.setenv("FIRENAV_CACHE_KEEP", "lots")
    assert main(["config", "--show"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "FIRENAV_CACHE_KEEP" in err
