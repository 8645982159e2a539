"""Where the files a run reads live, in a checkout and in an installed wheel.

The MJCF robot models sit in the repository's top-level ``models/`` folder (one folder per
robot, Menagerie-style). A wheel ships that folder as package data ``simulation/models/``
(``setup.py`` maps it there), so ``model_dir`` looks in the installed package first and falls
back to the checkout.
"""
from __future__ import annotations

from importlib import resources
from pathlib import Path

#: The checkout's top folder (the parent of the ``simulation`` package).
_CHECKOUT = Path(__file__).resolve().parent.parent


def model_dir(robot: str = "pioneer3dx") -> Path:
    """The folder of ``robot``'s MJCF files: ``simulation/models/<robot>`` in an installed wheel,
    else ``models/<robot>`` at the repository root. OSError if neither exists."""
    packaged = resources.files("simulation") / "models" / robot
    for candidate in (Path(str(packaged)), _CHECKOUT / "models" / robot):
        if candidate.is_dir():
            return candidate
    raise OSError(f"robot model {robot!r}: no folder simulation/models/{robot} (installed) "
                  f"or {_CHECKOUT / 'models' / robot} (checkout)")
