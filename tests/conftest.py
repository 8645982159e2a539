"""Fixtures shared across the test tree: the repository root, the FDS fixture files, the small
arena and its fire."""
from __future__ import annotations

import os
from pathlib import Path

import pytest

REPO_ROOT = Path(__file__).resolve().parents[1]
# The tests keep their fire fields in the checkout (removed by `make clean`), not in the user's
# cache folder; an explicit FIRENAV_CACHE wins.
os.environ.setdefault("FIRENAV_CACHE", str(REPO_ROOT / ".cache" / "fire"))


@pytest.fixture(scope="session")
def repo_root() -> Path:
    """The checkout's top folder (where ``pyproject.toml`` is)."""
    return REPO_ROOT


@pytest.fixture(scope="session")
def fds_dir() -> Path:
    """The folder of FDS fixture files (inputs, device CSVs): ``$FIRENAV_FIXTURES/fds`` or the
    shared fixtures beside the checkout; the test is skipped when there is none."""
    env = os.environ.get("FIRENAV_FIXTURES")
    for root in ([Path(env)] if env else []) + [REPO_ROOT.parent / "shared" / "fixtures",
                                                  Path("/work/shared/fixtures")]:
        if (root / "fds").is_dir():
            return root / "fds"
    pytest.skip("FDS fixtures not found: set FIRENAV_FIXTURES to the folder holding fds/")


@pytest.fixture(scope="session")
def arena_env():
    """The paper's real-robot arena (2 m x 3 m, static danger square): the small, fast set-up."""
    from simulation.environment import by_name

    return by_name("real-robot-arena")


@pytest.fixture(scope="session")
def arena_fire(arena_env):
    """The arena's (static) fire field, computed once per test session."""
    from simulation.fire.field import fire_for

    return fire_for(arena_env, progress=False)
