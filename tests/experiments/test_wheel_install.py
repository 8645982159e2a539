"""The wheel alone carries a run: built from the tree, installed into a throwaway venv, run elsewhere.

The venv has no pip and none of the repository on its path: the wheel is installed into it with
``--no-deps``, and a ``.pth`` file lets it see this interpreter's installed dependencies (a
path line only, so their ``.pth`` files, among them an editable install of this checkout, are
not run). Commands run from an empty folder with the user cache folder in a temporary place.
"""
from __future__ import annotations

import json
import os
import shutil
import site
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow

SHORT = ["--set", "run.end_time=420"]


def _run(cmd, cwd, env, timeout=600):
    proc = subprocess.run([str(c) for c in cmd], cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)
    assert proc.returncode == 0, f"{cmd}\nstdout:\n{proc.stdout[-3000:]}\nstderr:\n{proc.stderr[-3000:]}"
    return proc


@pytest.fixture(scope="module")
def installed(tmp_path_factory, repo_root):
    """(venv folder, environment for its commands, an empty working folder, the cache folder)."""
    tmp = tmp_path_factory.mktemp("wheel")
    src = tmp / "src"  # build from a copy: the build's own folders stay out of the checkout
    shutil.copytree(repo_root, src, ignore=shutil.ignore_patterns(
        ".git", ".venv", ".cache", "out", "build", "dist", "*.egg-info", "__pycache__", ".pytest_cache"))
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "FIRENAV_CACHE", "PYTHONHOME")}
    env.update(MUJOCO_GL=os.environ.get("MUJOCO_GL", "egl"), XDG_CACHE_HOME=str(tmp / "xdg"), PYTHONNOUSERSITE="1")
    quiet = ["--quiet", "--disable-pip-version-check"]
    _run([sys.executable, "-m", "pip", "wheel", *quiet, "--no-deps", "--no-build-isolation", "--no-index",
          "-w", tmp / "dist", src], tmp, env)
    wheel = next((tmp / "dist").glob("firenav-*.whl"))
    venv = tmp / "venv"
    _run([sys.executable, "-m", "venv", "--without-pip", venv], tmp, env)
    vpy = venv / "bin" / "python"
    purelib = Path(_run([vpy, "-c", "import sysconfig; print(sysconfig.get_path('purelib'))"], tmp, env).stdout.strip())
    deps = [p for p in {*site.getsitepackages(), sysconfig.get_path("purelib"), sysconfig.get_path("platlib")}
            if Path(p).is_dir() and Path(p).resolve() != repo_root.resolve()]
    (purelib / "firenav_test_deps.pth").write_text("".join(f"{p}\n" for p in sorted(deps)))
    _run([sys.executable, "-m", "pip", "--python", vpy, "install", *quiet, "--no-deps", "--no-index", wheel], tmp, env)
    work = tmp / "elsewhere"
    work.mkdir()
    return venv, env, work, tmp / "xdg" / "firenav"


def test_imports_come_from_the_wheel(installed, repo_root):
    venv, env, work, _ = installed
    probe = ("import json, sys, simulation, experiments, simulation.world as w; "
             "print(json.dumps([simulation.__file__, experiments.__file__, str(w.ROBOT_XML), sys.path]))")
    sim, exp, robot, path = json.loads(_run([venv / "bin" / "python", "-c", probe], work, env).stdout)
    for f in (sim, exp, robot):
        assert Path(f).resolve().is_relative_to(venv.resolve()), f
    assert Path(robot).is_file() and robot.endswith("simulation/models/pioneer3dx/pioneer3dx.xml")
    assert not any(p and Path(p).resolve() == repo_root.resolve() for p in path)


def test_config_show_names_the_user_cache(installed):
    venv, env, work, cache = installed
    out = _run([venv / "bin" / "firenav", "config", "--show"], work, env).stdout
    assert f"# cache: {cache} " in out
    assert "site-packages/simulation/models/pioneer3dx" in out


def test_demo_and_run_from_another_folder(installed):
    venv, env, work, cache = installed
    firenav = venv / "bin" / "firenav"
    _run([firenav, "demo", "--no-video", *SHORT], work, env)
    for half in ("onboard", "border"):
        result = json.loads((work / "out" / "demo" / half / "result.json").read_text())
        assert result["status"] == "ok" and result["end_reason"] == "end_of_fire"
    proc = _run([firenav, "run", "--env", "1", "--strategy", "border", "--range", "50", *SHORT, "--json"], work, env)
    result = json.loads(proc.stdout)
    assert result["config"]["run"]["env"] == "1" and result["travel_time_s"] == pytest.approx(20.0, abs=0.1)
    assert result["messages_sent"] > 0
    assert len(list(cache.glob("fire-paper-1-*.npz"))) == 1  # computed once, in the user cache folder
    assert sorted(p.name for p in work.iterdir()) == ["out"]  # nothing else written where it ran


def test_gym_entry_point_from_the_wheel(installed):
    """The installed metadata's ``gymnasium.envs`` entry point registers FireNav-v0, which runs."""
    venv, env, work, _ = installed
    probe = """
import importlib.metadata as md, gymnasium
(ep,) = [e for e in md.entry_points(group="gymnasium.envs") if e.dist.name == "firenav"]
ep.load()()
env = gymnasium.make("FireNav-v0", env_id=1, config={"run": {"end_time": 420.0}})
obs, info = env.reset(seed=0)
obs, reward, terminated, truncated, info = env.step([1.0, 0.0])
print(ep.name, sorted(obs), round(info["t"], 3))
"""
    out = _run([venv / "bin" / "python", "-c", probe], work, env).stdout.split()
    assert out[0] == "__root__" and out[-1] == "400.5"
