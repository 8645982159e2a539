"""Build script beside ``pyproject.toml`` (which holds the metadata): what goes in the wheel.

The code packages are found as usual, with their data files (the tuned tracking gains, the
report page's template). The
robot models stay in the repository's top-level
``models/`` folder (one folder per robot); the wheel carries each as package data under
``simulation/models/<robot>/``, where ``simulation.assets.model_dir`` finds it once installed.
"""
from pathlib import Path

from setuptools import find_packages, setup

CODE = find_packages(include=["simulation*", "network*", "planning*", "experiments*"])
ROBOTS = sorted(p.name for p in Path(__file__).resolve().parent.joinpath("models").iterdir() if p.is_dir())
MODELS = {f"simulation.models.{r}": f"models/{r}" for r in ROBOTS}

setup(
    packages=CODE + list(MODELS),
    package_dir=MODELS,
    package_data={"experiments.tuning": ["*.toml"], "experiments.study": ["templates/*.j2"],
                  **{name: ["*"] for name in MODELS}},
)
