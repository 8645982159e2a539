"""The fire cache: its folder, its key (the model's version, not its source text), its pruning."""
from __future__ import annotations

import dataclasses
import hashlib
import os
from pathlib import Path

import numpy as np
import pytest

from simulation import cache
from simulation.environment import Box, Environment, Rect, by_name, grid_motes
from simulation.fire import field as field_mod
from simulation.fire import model
from simulation.fire.field import cache_key, compute_field, fire_for
from simulation.fire.model import FireParams

#: The digest of ``_digest()`` for each FIRE_MODEL_VERSION. A change that alters any fire must
#: bump model.FIRE_MODEL_VERSION and record the new digest here (cached fires are then recomputed).
RECORDED = {2: "c699db3f4d0a76a016548f7bef713472d7192b093e873c0ac5e3582b441f7933"}


def _digest() -> str:
    """SHA-256 of a small fixed environment's computed field plus the arena's static field."""
    env = Environment(name="digest", bounds=(0.0, 0.0, 16.0, 16.0), start=(2.0, 2.0), goal=(14.0, 14.0),
                      ignition=(8.0, 8.0), fuel_beds=(Rect(11.0, 8.0, 4.0, 4.0),),
                      obstacles=(Box(8.0, 12.0, 3.0, 1.0),), motes=grid_motes((0.0, 0.0, 16.0, 16.0), 3))
    h = hashlib.sha256()
    for f in (compute_field(env, FireParams(duration=120.0, hold_time=60.0), seed=0, progress=False),
              compute_field(by_name("real-robot-arena"), FireParams(duration=60.0), progress=False)):
        h.update(np.ascontiguousarray(f.codes).tobytes())
        h.update(np.round(f.t_ignite.astype(np.float64), 3).tobytes())
        h.update(np.round(f.t_burnout.astype(np.float64), 3).tobytes())
        h.update(str(f.meta.get("fuel_draw", 0)).encode())
    return h.hexdigest()


def test_model_version_guards_the_numbers():
    """An unbumped change of the fire's numbers would reuse stale cached fires: fail loudly."""
    v = model.FIRE_MODEL_VERSION
    assert v in RECORDED, f"record the digest of FIRE_MODEL_VERSION = {v} in RECORDED"
    assert _digest() == RECORDED[v], (
        "the fire model's numbers changed: bump FIRE_MODEL_VERSION in simulation/fire/model.py and "
        "record the new digest in RECORDED")


def test_key_is_what_changes_a_fire(monkeypatch):
    env = by_name("0")
    p = FireParams()
    k = cache_key(env, p, 0)
    assert k == cache_key(env, FireParams(), 0)  # deterministic, and no source text in it
    assert k != cache_key(env, p, 1)
    assert k != cache_key(env, dataclasses.replace(p, moisture=0.1), 0)
    assert k != cache_key(by_name("1"), p, 0)
    monkeypatch.setattr(model, "FIRE_MODEL_VERSION", model.FIRE_MODEL_VERSION + 1)
    assert cache_key(env, p, 0) != k
    assert not hasattr(field_mod, "code_version")


def test_cache_folder_precedence(monkeypatch, tmp_path):
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    monkeypatch.delenv("FIRENAV_CACHE", raising=False)
    monkeypatch.delenv("XDG_CACHE_HOME", raising=False)
    assert cache.cache_root() == tmp_path / "home" / ".cache" / "firenav"
    monkeypatch.setenv("XDG_CACHE_HOME", "relative/ignored")  # the XDG spec: relative paths are invalid
    assert cache.cache_root() == tmp_path / "home" / ".cache" / "firenav"
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert cache.cache_root() == tmp_path / "xdg" / "firenav"
    monkeypatch.setenv("FIRENAV_CACHE", str(tmp_path / "mine"))
    assert cache.cache_root() == tmp_path / "mine"
    assert field_mod.default_cache_dir() == tmp_path / "mine"


def test_keep_count(monkeypatch):
    monkeypatch.delenv("FIRENAV_CACHE_KEEP", raising=False)
    assert cache.keep_count() == cache.DEFAULT_KEEP
    monkeypatch.setenv("FIRENAV_CACHE_KEEP", "3")
    assert cache.keep_count() == 3
    for bad in ("0", "-2", "many", "2.5"):
        monkeypatch.setenv("FIRENAV_CACHE_KEEP", bad)
        with pytest.raises(ValueError, match="FIRENAV_CACHE_KEEP"):
            cache.keep_count()


def _age(path: Path, seconds_ago: float) -> None:
    t = path.stat().st_mtime - seconds_ago
    os.utime(path, (t, t))


def test_prune_keeps_the_most_recently_used(tmp_path, capsys):
    files = [tmp_path / f"fire-{i}.npz" for i in range(5)]
    for i, f in enumerate(files):
        f.write_bytes(b"x")
        _age(f, 100 - i)  # fire-4 newest
    (tmp_path / "other.txt").write_text("not a fire")
    removed = cache.prune(tmp_path, "fire-*.npz", 2, what="fire fields")
    assert sorted(p.name for p in removed) == ["fire-0.npz", "fire-1.npz", "fire-2.npz"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fire-3.npz", "fire-4.npz", "other.txt"]
    assert "removed 3 least recently used fire fields" in capsys.readouterr().err
    assert cache.prune(tmp_path, "fire-*.npz", 2) == []
    assert capsys.readouterr().err == ""


def test_fire_for_prunes_least_recently_used(tmp_path, monkeypatch, capsys):
    """A hit marks a field used, so the one not read since is the one pruned."""
    monkeypatch.setenv("FIRENAV_CACHE_KEEP", "2")
    arena = by_name("real-robot-arena")
    envs = [dataclasses.replace(arena, hot_zone_temperature_c=c) for c in (200.0, 250.0, 300.0)]
    p = FireParams(duration=60.0)
    a = fire_for(envs[0], p, cache_dir=tmp_path, progress=False)
    fire_for(envs[1], p, cache_dir=tmp_path, progress=False)
    paths = [field_mod.cache_path(e, p, 0, tmp_path) for e in envs]
    _age(paths[0], 20)
    _age(paths[1], 10)
    again = fire_for(envs[0], p, cache_dir=tmp_path, progress=False)  # hit: now the most recent
    assert np.array_equal(again.codes, a.codes)
    capsys.readouterr()
    fire_for(envs[2], p, cache_dir=tmp_path, progress=False)
    assert [q.exists() for q in paths] == [True, False, True]
    assert "removed 1 least recently used fire fields" in capsys.readouterr().err


def test_bad_keep_fails_before_computing(tmp_path, monkeypatch):
    monkeypatch.setenv("FIRENAV_CACHE_KEEP", "none")
    with pytest.raises(ValueError, match="FIRENAV_CACHE_KEEP"):
        fire_for(by_name("real-robot-arena"), FireParams(duration=60.0), cache_dir=tmp_path, progress=False)
    assert list(tmp_path.iterdir()) == []
