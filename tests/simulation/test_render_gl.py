"""Off-screen GL: the default backend, and one-line errors that say what was tried and what to do."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def _run_check_gl(env_changes):
    env = dict(os.environ)
    env.pop("MUJOCO_GL", None)
    env.pop("PYOPENGL_PLATFORM", None)
    env.update(env_changes)
    code = ("import sys\nfrom simulation.render import check_gl\n"
            "try:\n    print(check_gl())\nexcept ValueError as e:\n    print(e, file=sys.stderr); sys.exit(2)\n")
    return subprocess.run([sys.executable, "-c", code], cwd=ROOT, env=env, capture_output=True, text=True,
                          timeout=120)


def test_check_gl_unknown_backend_names_it_and_what_else_was_tried():
    r = _run_check_gl({"MUJOCO_GL": "nonexistent-backend"})
    assert r.returncode == 2, r.stderr
    msg = r.stderr.strip().splitlines()[-1]
    assert "MUJOCO_GL=nonexistent-backend" in msg
    assert "egl" in msg and "osmesa" in msg


def test_check_gl_no_backend_at_all_says_how_to_install_one():
    # glvnd finds no EGL vendor library and OSMesa is absent: nothing can render off-screen
    r = _run_check_gl({"__EGL_VENDOR_LIBRARY_FILENAMES": "/nonexistent/egl_vendor.json"})
    if r.returncode == 0:  # a machine with OSMesa (or another EGL path) installed: cannot hide them all
        pytest.skip(f"an off-screen backend still works here: {r.stdout.strip()}")
    msg = r.stderr.strip().splitlines()[-1]
    assert "tried MUJOCO_GL=egl, osmesa" in msg
    assert "apt-get install libegl1" in msg and "libosmesa6" in msg


def test_check_gl_default_is_egl():
    r = _run_check_gl({})
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip().splitlines()[-1] == "egl"
