"""``firenav bench``: every benchmark figure of the project in one table (or one JSON object).

Each area is a module of this package (``experiments/bench/<area>.py``) with
``run(quick: bool) -> dict`` mapping a figure name to a number or string, and optionally
``TARGETS``, a dict of figure name -> target (text), printed beside the figure. Figures are measured side by side in one run and printed
as ratios where a ratio is what matters, since these machines are shared and noisy.
"""
from __future__ import annotations

import importlib
import sys

#: The benchmark areas, in the order they run (each a module of this package).
AREAS = ("physics", "physics_step", "render", "fire", "ignition", "network", "planning", "episode", "profile", "gym",
         "sweep")


def targets(area: str) -> dict[str, str]:
    """Figure name -> target (text) of an area's figures that have one."""
    return dict(getattr(importlib.import_module(f"experiments.bench.{area}"), "TARGETS", {}))


def run_all(quick: bool = False, only: tuple[str, ...] = ()) -> dict[str, dict]:
    results: dict[str, dict] = {}
    for area in AREAS:
        if only and area not in only:
            continue
        print(f"bench: {area} ...", file=sys.stderr, flush=True)
        results[area] = importlib.import_module(f"experiments.bench.{area}").run(quick=quick)
    return results
