"""The runs of a sweep: the paper's grid, the fault matrix, and each run's stable key.

The paper's grid (section 6.2) is environments 0..9 x two roadmaps (roadmap seeds 0 and 1) x
(on-board only, plus spatiotemporal and border-response at 15, 20, 30, 40, 50, 60, 70 m and
global) = 340 runs. Every run has a stable key built from its grid coordinates and a hash of its
full config, so a resumed sweep can skip what is recorded and rows sort the same whatever order
they finished in.

Teams (``robots``, ``shares``): each run of the grid once per team size K and, for K > 1, per
sharing mode (``run.share``); the rows then carry the tags ``robots`` and ``share``.
"""
from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass, field
from typing import Iterable

from experiments.config import RANGELESS, STRATEGIES, RunConfig
from experiments.jsonio import dumps

PAPER_ENVS = tuple(str(i) for i in range(10))
PAPER_RANGES = (15.0, 20.0, 30.0, 40.0, 50.0, 60.0, 70.0, math.inf)
PAPER_ROADMAPS = 2


@dataclass(frozen=True)
class Job:
    """One run of a sweep: its key, full config (as a dict) and grid coordinates (``tags``)."""

    key: str
    config: dict
    tags: dict = field(default_factory=dict)


def range_label(r: float) -> str:
    """``15`` -> ``"15"``, ``inf`` -> ``"global"``."""
    return "global" if math.isinf(r) else f"{r:g}"


def run_key(cfg: dict, tags: dict) -> str:
    """Stable, sortable key: grid coordinates plus a hash of the full config."""
    run = cfg["run"]
    env = run["env"]
    env_part = f"env{int(env):04d}" if str(env).isdigit() else f"env-{env}"
    parts = [tags["fault"]] if tags.get("fault") else []
    parts += [env_part, f"rm{cfg['roadmap']['seed']}", run["strategy"]]
    if run["strategy"] not in RANGELESS:
        r = run["query_range"]
        parts.append("rglobal" if math.isinf(r) else f"r{r:07.2f}")
    if run.get("robots", 1) > 1:
        parts.append(f"k{run['robots']:02d}-{run['share']}")
    digest = hashlib.sha256(dumps(cfg).encode()).hexdigest()[:10]
    parts += [f"s{run['seed']}", digest]
    return "-".join(parts)


def grid(envs: Iterable[str] = PAPER_ENVS, roadmaps: int = PAPER_ROADMAPS,
         strategies: Iterable[str] = STRATEGIES, ranges: Iterable[float] = PAPER_RANGES,
         base: RunConfig | None = None, overrides: Iterable[str] = (), tags: dict | None = None,
         robots: Iterable[int] = (1,), shares: Iterable[str] = ("none",)) -> list[Job]:
    """The runs of a sweep, environment by environment (a strategy without queries, ``RANGELESS``,
    once per roadmap, not per range).

    ``base``: the config every run starts from (default ``RunConfig.default()``); ``overrides``:
    extra ``section.key=value`` strings applied to every run; ``tags``: extra labels for each row.
    ``robots``: team sizes; ``shares``: ``run.share`` modes for teams (K = 1 runs once, "none").
    """
    if roadmaps < 1:
        raise ValueError(f"--roadmaps: must be >= 1, got {roadmaps}")
    robots, shares = tuple(robots), tuple(shares)
    teams = [(k, s) for k in robots for s in (shares if k > 1 else ("none",))]
    team_tags = robots != (1,) or shares != ("none",)
    base = base if base is not None else RunConfig.default()
    overrides = list(overrides)
    if overrides:
        base = base.with_overrides(overrides)
    jobs: list[Job] = []
    for env in envs:
        for rm in range(roadmaps):
            for strategy in strategies:
                for r in (ranges if strategy not in RANGELESS else (None,)):
                    for k, share in teams:
                        run = {"env": str(env), "strategy": strategy}
                        if r is not None:
                            run["query_range"] = float(r)
                        if team_tags:
                            run.update(robots=k, share=share)
                        cfg = base.replace("run", **run).replace("roadmap", seed=rm).to_dict()
                        t = {"env": str(env), "roadmap": rm, "strategy": strategy,
                             "range": strategy if r is None else range_label(r), **(tags or {})}
                        if team_tags:
                            t.update(robots=k, share=share)
                        jobs.append(Job(run_key(cfg, t), cfg, t))
    keys = [j.key for j in jobs]
    if len(set(keys)) != len(keys):
        raise ValueError("sweep grid: duplicate runs (repeated strategy or range?)")
    return jobs


#: The fault matrix of ``--preset faults``: (name, overrides, what it tests). Mote
#: failures strike at ``network.failure_time``; if the config leaves it at inf (never), the preset
#: uses ``FAULT_TIME`` = 500 s, 100 s after the robot sets off, so trees break mid-run.
FAULTS: tuple[tuple[str, tuple[str, ...], str], ...] = (
    ("baseline", (), "paper defaults (20 % loss, no failures)"),
    ("failure-10", ("network.failure_rate=0.1",), "10 % of motes break at the failure time"),
    ("failure-30", ("network.failure_rate=0.3",), "30 % of motes break at the failure time"),
    ("failure-50", ("network.failure_rate=0.5",), "50 % of motes break at the failure time"),
    ("all-dead", ("network.failure_rate=1.0", "network.failure_time=0.0"), "every mote dead from the start"),
    ("loss-0", ("network.loss=0.0",), "no packet loss"),
    ("loss-50", ("network.loss=0.5",), "50 % packet loss"),
    ("loss-70", ("network.loss=0.7",), "70 % packet loss"),
    ("loss-90", ("network.loss=0.9",), "90 % packet loss"),
    ("lying-10-cold", ("network.lying_fraction=0.1", "network.lie_mode=\"stuck\"", "network.lie_value=20.0"),
     "10 % of motes stuck at 20 degC"),
    ("lying-10-hot", ("network.lying_fraction=0.1", "network.lie_mode=\"stuck\"", "network.lie_value=300.0"),
     "10 % of motes stuck at 300 degC"),
    ("robot-isolated", ("network.radio_range=0.01",), "1 cm radio: the robot's mote (and every mote) hears no one"),
)
#: Grid defaults of ``--preset faults``: the paper's environments, the recommended setting.
FAULT_TIME = 500.0
FAULT_GRID = {"envs": PAPER_ENVS, "roadmaps": PAPER_ROADMAPS, "strategies": ("border",), "ranges": (50.0,)}


def fault_grid(envs=None, roadmaps=None, strategies=None, ranges=None, base: RunConfig | None = None,
               overrides: Iterable[str] = (), faults=FAULTS) -> list[Job]:
    """The fault matrix: every fault of ``faults`` over the grid (defaults ``FAULT_GRID``)."""
    base = base if base is not None else RunConfig.default()
    if math.isinf(base.network.failure_time):
        base = base.replace("network", failure_time=FAULT_TIME)
    jobs: list[Job] = []
    for name, fault_sets, _ in faults:
        jobs += grid(envs or FAULT_GRID["envs"], roadmaps or FAULT_GRID["roadmaps"],
                     strategies or FAULT_GRID["strategies"], ranges or FAULT_GRID["ranges"],
                     base=base, overrides=[*overrides, *fault_sets], tags={"fault": name})
    return jobs
