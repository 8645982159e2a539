"""``firenav fire`` end to end on the (static, fast) real-robot arena."""
from __future__ import annotations

import json

from experiments.cli import main


def test_fire_json_and_snapshots(tmp_path, capsys):
    out = tmp_path / "img"
    rc = main(["fire", "--env", "real-robot-arena", "--json", "--no-progress", "--cache-dir", str(tmp_path / "c"),
               "--out", str(out), "--times", "0", "500"])
    assert rc == 0
    figures = json.loads(capsys.readouterr().out)
    assert figures["env"] == "real-robot-arena" and 0 < figures["frac_above_70_at_400s"] < 1
    pngs = sorted(p.name for p in out.glob("*.png"))
    assert pngs == ["real-robot-arena-montage.png", "real-robot-arena-t0000.png", "real-robot-arena-t0500.png"]
    assert all((out / p).stat().st_size > 1000 for p in pngs)
    assert json.loads((out / "real-robot-arena-metrics.json").read_text())["env"] == "real-robot-arena"


def test_fire_bad_env(capsys):
    assert main(["fire", "--env", "nowhere", "--json", "--no-progress"]) == 2
    assert "error" in capsys.readouterr().err
