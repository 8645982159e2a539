"""A sweep's execution: the runs of a grid (``experiments.study.grid``) on Dask, each finished
run appended to ``DIR/results.jsonl``; ``resume`` skips the keys already recorded.

Execution: a ``LocalCluster`` of one single-threaded process per core (or an existing cluster by
address). Fires are computed once per environment up front (one task per environment, filling
the on-disk fire cache) and every run depends on its environment's task; each worker keeps the
fires it loaded and the roadmaps it built in small in-process memos, so it loads each fire and
builds each roadmap once. A run that raises, or
whose worker dies, becomes a row with ``status: "failed"`` and its error; the sweep goes on.

Rows are deterministic (no wall times, no worker names): the same config gives the same bytes
with 1 or 2 workers. Wall times go to ``DIR/timings.jsonl`` beside the results.
"""
from __future__ import annotations

import hashlib
import logging
import os
import sys
import time
import traceback
from collections import OrderedDict
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from experiments.config import RunConfig
from experiments.jsonio import dumps
from simulation.files import writable_dir
from experiments.study.grid import Job
from experiments.study.results import RESULTS_NAME, ResultsWriter, read_rows, repair

TIMINGS_NAME = "timings.jsonl"
#: How many fires a worker keeps in memory (runs are submitted environment by environment).
FIRE_MEMO_SIZE = 2


# ---------------------------------------------------------------- worker side

_FIRES: "OrderedDict[str, object]" = OrderedDict()


def worker_fire(cfg: RunConfig):
    """The fire of ``cfg``'s environment, loaded once per worker process (small LRU memo)."""
    from simulation.fire.field import fire_for

    d = cfg.to_dict()
    memo_key = dumps({"env": d["run"]["env"], "start": d["run"]["start"], "goal": d["run"]["goal"], "fire": d["fire"]})
    fire = _FIRES.get(memo_key)
    if fire is None:
        fire = fire_for(cfg.run.environment(), cfg.fire, progress=False)
        _FIRES[memo_key] = fire
        while len(_FIRES) > FIRE_MEMO_SIZE:
            _FIRES.popitem(last=False)
    else:
        _FIRES.move_to_end(memo_key)
    return fire


_ROADMAPS: "OrderedDict[str, object]" = OrderedDict()
#: How many roadmaps a worker keeps (a grid runs every strategy and range on each roadmap).
ROADMAP_MEMO_SIZE = 4


def worker_roadmap(cfg: RunConfig):
    """The roadmap of ``cfg``'s environment and ``cfg.roadmap``, built once per worker process
    (small LRU memo; its arrays are made read-only, since runs share it)."""
    from experiments.episode import collision_world
    from planning.roadmap import Roadmap

    d = cfg.to_dict()
    env = cfg.run.environment()
    memo_key = dumps({"env": env.to_dict(), "margin": d["run"]["collision_margin"], "roadmap": d["roadmap"]})
    rm = _ROADMAPS.get(memo_key)
    if rm is None:
        rm = Roadmap.build(collision_world(cfg, env), cfg.roadmap)
        for a in (rm.nodes, rm.edges, rm.lengths):
            a.flags.writeable = False
        _ROADMAPS[memo_key] = rm
        while len(_ROADMAPS) > ROADMAP_MEMO_SIZE:
            _ROADMAPS.popitem(last=False)
    else:
        _ROADMAPS.move_to_end(memo_key)
    return rm


_WORLDS: "OrderedDict[str, object]" = OrderedDict()
#: How many compiled worlds a worker keeps (one per environment and physics step).
WORLD_MEMO_SIZE = 4


def worker_world(cfg: RunConfig):
    """A fresh ``RobotWorld`` of ``cfg``'s environment: a copy of the one this worker compiled
    first (small LRU memo of compiled worlds, never stepped themselves)."""
    from simulation.world import RobotWorld

    env = cfg.run.environment()
    memo_key = dumps({"env": env.to_dict(), "dt": cfg.run.physics_dt})
    template = _WORLDS.get(memo_key)
    if template is None:
        template = _WORLDS[memo_key] = RobotWorld(env, timestep=cfg.run.physics_dt)
        while len(_WORLDS) > WORLD_MEMO_SIZE:
            _WORLDS.popitem(last=False)
    else:
        _WORLDS.move_to_end(memo_key)
    return RobotWorld.copy_of(template)


def run_cached(cfg: RunConfig) -> dict:
    """The default run function: ``run_episode`` with the worker's memoised fire, roadmap and
    compiled world (a team run builds its own world)."""
    from experiments.episode import run_episode

    world = worker_world(cfg) if cfg.run.robots == 1 else None
    return run_episode(cfg, fire=worker_fire(cfg), roadmap=worker_roadmap(cfg), world=world)


def prepare_fire(config: dict) -> str:
    """Task: compute (or load) the fire of ``config``'s environment; fills disk cache and memo."""
    try:
        from experiments.bound import oracle_arrival

        cfg = RunConfig.from_dict(config)
        oracle_arrival(cfg, worker_fire(cfg))  # cached: the runs of this set-up only read it
        return "ok"
    except Exception as exc:  # the runs of this environment will record the error themselves
        return f"{type(exc).__name__}: {exc}"


def failed_row(job: Job, exc: BaseException, where: str = "run") -> dict:
    tb = "".join(traceback.format_exception(type(exc), exc, exc.__traceback__)[-6:])
    return {"key": job.key, "status": "failed", "tags": job.tags, "config": job.config, "result": None,
            "error": {"type": type(exc).__name__, "message": str(exc), "where": where, "traceback": tb}}


def execute(job: Job, run_fn: Callable[[RunConfig], dict] | None = None, *_deps) -> tuple[dict, dict]:
    """Task: one run -> (row, timing). Never raises for a failure of the run itself."""
    run_fn = run_fn or run_cached
    t0 = time.perf_counter()
    try:
        result = dict(run_fn(RunConfig.from_dict(job.config)))
        wall = result.pop("wall_time_s", None)
        result.pop("config", None)  # the row carries the config once
        dumps(result)  # must be JSON-able, else the run is failed here, not the writer
        row = {"key": job.key, "status": "ok", "tags": job.tags, "config": job.config, "result": result, "error": None}
    except Exception as exc:
        row, wall = failed_row(job, exc), None
    timing = {"key": job.key, "wall_time_s": round(time.perf_counter() - t0, 3), "episode_wall_time_s": wall,
              "pid": os.getpid()}
    return row, timing


# ---------------------------------------------------------------- client side

@dataclass
class SweepSummary:
    total: int  # runs in the grid
    skipped: int  # already recorded (resume)
    done: int  # finished in this call
    failed: int  # of ``done``, rows with status failed
    wall_s: float
    results: Path


def make_client(workers: int | None = None, scheduler: str | None = None):
    """A Dask client: to ``scheduler`` if given, else a LocalCluster of single-threaded processes."""
    from distributed import Client, LocalCluster

    quiet_dask_logs()
    if scheduler:
        try:
            return Client(scheduler, timeout="20s")
        except (OSError, TimeoutError) as exc:
            raise ValueError(f"--scheduler {scheduler}: cannot connect ({exc})") from None
    n = workers or os.cpu_count() or 1
    if n < 1:
        raise ValueError(f"--workers: must be >= 1, got {n}")
    import dask

    # runs take seconds to minutes: no prefetching, so a worker that dies takes only its running
    # run with it (Dask counts every task assigned to a dead worker against its retry limit)
    with dask.config.set({"distributed.scheduler.worker-saturation": 1.0}):
        # no dashboard; the scheduler's small HTTP server (health, metrics) on a free port
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None,
                               scheduler_kwargs={"dashboard": False, "dashboard_address": ":0"},
                               silence_logs=logging.ERROR)
    return Client(cluster)


def quiet_dask_logs(level: int = logging.WARNING) -> None:
    """Dask's loggers in this process at ``level``: a sweep prints its progress bar and summary,
    not the cluster's start-up and shut-down chatter (some imported libraries configure the root
    logger at INFO)."""
    logging.getLogger("distributed").setLevel(level)
    for name, logger in list(logging.Logger.manager.loggerDict.items()):
        if name.startswith("distributed.") and isinstance(logger, logging.Logger) and logger.level != logging.NOTSET:
            logger.setLevel(max(logger.level, level))


def close_client(client) -> None:
    cluster = client.cluster if hasattr(client, "cluster") else None
    client.close()
    if cluster is not None:
        cluster.close()


def pending(jobs: list[Job], out_dir: str | Path, resume: bool) -> tuple[list[Job], int]:
    """The jobs still to run and how many bytes of torn tail were cut from the results file."""
    path = Path(out_dir) / RESULTS_NAME
    rows, torn = read_rows(path)
    if (rows or torn) and not resume:
        raise ValueError(f"{path}: already holds {len(rows)} results; pass --resume to continue it, or choose another --out")
    cut = repair(path) if torn else 0
    done = {r["key"] for r in rows}
    return [j for j in jobs if j.key not in done], cut


def run_sweep(jobs: list[Job], out_dir: str | Path, *, run_fn: Callable[[RunConfig], dict] | None = None,
              workers: int | None = None, scheduler: str | None = None, client=None, resume: bool = False,
              progress: bool = True, on_row: Callable[[dict, int], None] | None = None) -> SweepSummary:
    """Run ``jobs`` on Dask, appending each finished run to ``out_dir/results.jsonl``.

    run_fn: ``f(cfg: RunConfig) -> dict`` (picklable; default ``run_cached``, the real episode).
    client: an existing ``distributed.Client`` (else one is made from ``workers``/``scheduler``
    and closed at the end). on_row(row, n_done): called on the client after each row is durable.
    """
    from tqdm import tqdm

    out = writable_dir(out_dir)
    todo, cut = pending(jobs, out, resume)
    if cut:
        print(f"sweep: repaired {out / RESULTS_NAME}: cut a torn last row ({cut} bytes)", file=sys.stderr)
    summary = SweepSummary(len(jobs), len(jobs) - len(todo), 0, 0, 0.0, out / RESULTS_NAME)
    if not todo:
        return summary
    t0 = time.perf_counter()
    own = client is None
    with ResultsWriter(out / RESULTS_NAME) as writer, open(out / TIMINGS_NAME, "a") as timings:
        if own:
            client = make_client(workers, scheduler)
        try:
            from distributed import as_completed

            fires = {}
            for j in todo:
                fkey = dumps({"env": j.config["run"]["env"], "fire": j.config["fire"]})
                if fkey not in fires:
                    fires[fkey] = client.submit(prepare_fire, j.config, pure=False,
                                                key=f"fire-{hashlib.sha256(fkey.encode()).hexdigest()[:12]}-{time.time_ns()}")
            futures = {}
            for j in todo:
                fkey = dumps({"env": j.config["run"]["env"], "fire": j.config["fire"]})
                f = client.submit(execute, j, run_fn, fires[fkey], pure=False, key=f"run-{j.key}-{time.time_ns()}")
                futures[f] = j
            bar = tqdm(total=len(jobs), initial=summary.skipped, desc="sweep", unit="run", file=sys.stderr,
                       disable=not progress, dynamic_ncols=True)
            bar.set_postfix(failed=0)
            try:
                for f in as_completed(list(futures)):
                    job = futures.pop(f)
                    try:
                        row, timing = f.result()
                    except Exception as exc:  # worker died (KilledWorker), cancelled, unpicklable result
                        row, timing = failed_row(job, exc, where="dask"), {"key": job.key, "wall_time_s": None}
                    writer.append(row)
                    timings.write(dumps(timing) + "\n")
                    timings.flush()
                    summary.done += 1
                    summary.failed += row["status"] != "ok"
                    bar.update(1)
                    bar.set_postfix(failed=summary.failed)
                    f.release()
                    if on_row is not None:
                        on_row(row, summary.done)
            finally:
                bar.close()
                for f in futures:
                    f.cancel()
        finally:
            if own:
                close_client(client)
    summary.wall_s = time.perf_counter() - t0
    return summary
