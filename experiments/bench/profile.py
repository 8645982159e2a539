"""Profiles: where a full episode's time goes, and where a sweep worker's time per run goes.

``episode``: ``cProfile`` of one paper episode (env 0, border 50 m, no video) from its set-up
(fire load, world, roadmap, planner) to its end. ``sweep worker``: the worker's own task,
``runner.execute``, for a few runs of env 0 in this process with the worker's memos emptied first
(the first run loads the fire and the route bound as a fresh worker does; the rest reuse them),
profiled, beside the episodes' loop time (``Episode.run``) measured in the same runs unprofiled
(what a run costs on a worker on top of its own loop) and beside MuJoCo alone stepping the same
simulated time after each run (by wall and by CPU time) (the fire is cached on disk: a new environment adds its fire, ~8 s, and its route
bound, ~1 s, once per sweep). The top lines are printed
as figures ``<what>_top_cum_<i>`` and ``<what>_top_own_<i>`` ('file:line(function) cumulative s,
own s, calls'), by cumulative time (without the calls that hold 90 % or more of it all: the
loop itself) and by own time. Profiled times are ~1.3x unprofiled ones.
"""
from __future__ import annotations

import cProfile
import pstats
import time

TOP = 10


#: Targets of the figures that have one (printed beside them by ``firenav bench``).
TARGETS = {"sweep_worker_over_physics": "<= 2x", "sweep_worker_over_physics_cpu": "<= 2x"}


def _lines(prof: cProfile.Profile, key: str, n: int = TOP) -> list[str]:
    """The n functions with the most cumulative (key 'cum') or own ('own') time."""
    stats = pstats.Stats(prof).stats
    col = 3 if key == "cum" else 2
    rows = sorted(stats.items(), key=lambda kv: -kv[1][col])
    total = max(st[3] for st in stats.values())
    out = []
    for (path, line, name), (_cc, nc, tt, ct, _callers) in rows:
        where = path.rsplit("/", 2)
        where = "/".join(where[-2:]) if len(where) > 1 else path
        if key == "cum" and ct >= 0.9 * total:
            continue  # the chain of calls that holds everything (run, step, execute, ...)
        out.append(f"{where}:{line}({name}) cum {ct:.3f} s own {tt:.3f} s x{nc}")
        if len(out) == n:
            break
    return out


def _put(out: dict, what: str, prof: cProfile.Profile) -> None:
    for key in ("cum", "own"):
        for i, line in enumerate(_lines(prof, key)):
            out[f"{what}_top_{key}_{i + 1:02d}"] = line


def _paper_config(quick: bool):
    from experiments.config import RunConfig

    cfg = RunConfig.default(env="0", strategy="border", query_range=50.0)
    return cfg.replace("run", end_time=cfg.run.start_time + 60.0) if quick else cfg


def run(quick: bool = False) -> dict[str, float | str]:
    import experiments.bound as bound
    from experiments.episode import Episode
    from experiments.study import grid, runner
    from simulation.fire.field import fire_for
    from simulation.world import RobotWorld

    out: dict[str, float | str] = {}
    cfg = _paper_config(quick)
    prof = cProfile.Profile()
    t0 = time.perf_counter()
    prof.enable()
    ep = Episode(cfg, fire=fire_for(cfg.run.environment(), cfg.fire, progress=False))
    t1 = time.perf_counter()
    ep.run()
    prof.disable()
    out["episode_profiled_setup_s"] = t1 - t0
    out["episode_profiled_loop_s"] = time.perf_counter() - t1
    _put(out, "episode", prof)

    # a sweep worker: runner.execute on a few runs of one set-up, memos emptied as on a fresh worker
    over = ["run.end_time=460"] if quick else []
    jobs = grid.grid(envs=["0"], roadmaps=1, strategies=["onboard", "border", "spatiotemporal"], ranges=[50.0],
                     overrides=over)
    loops = []
    keep_run = Episode.run

    def timed_run(self, *a, **k):
        r0 = time.perf_counter()
        try:
            return keep_run(self, *a, **k)
        finally:
            loops.append(time.perf_counter() - r0)

    def fresh():
        runner._FIRES.clear()
        runner._ROADMAPS.clear()
        runner._WORLDS.clear()
        bound._MEMO.clear()

    Episode.run = timed_run
    try:
        fresh()  # unprofiled: the worker's time per run beside its episodes' loop time
        world = RobotWorld(cfg.run.environment(), timestep=cfg.run.physics_dt)  # MuJoCo alone, same sim time
        world.set_wheel_speeds(2.0, 2.1)
        worker = worker_cpu = physics = physics_cpu = 0.0
        for j in jobs:  # each run, then MuJoCo alone as long: a neighbour's load weighs on both alike
            w0, c0 = time.perf_counter(), time.process_time()
            sim_s = runner.execute(j)[0]["result"]["travel_time_s"]
            worker, worker_cpu = worker + time.perf_counter() - w0, worker_cpu + time.process_time() - c0
            w0, c0 = time.perf_counter(), time.process_time()
            world.step(int(round(sim_s / cfg.run.physics_dt)))
            physics, physics_cpu = physics + time.perf_counter() - w0, physics_cpu + time.process_time() - c0
        fresh()
        prof = cProfile.Profile()
        prof.enable()
        for j in jobs:
            runner.execute(j)
        prof.disable()
    finally:
        Episode.run = keep_run
    loop = sum(loops[:len(jobs)])
    out["sweep_worker_runs"] = float(len(jobs))
    out["sweep_worker_s_per_run"] = worker / len(jobs)
    out["sweep_episode_loop_s_per_run"] = loop / len(jobs)
    out["sweep_worker_over_episode_loop"] = worker / loop
    out["sweep_worker_over_physics"] = worker / physics
    out["sweep_worker_over_physics_cpu"] = worker_cpu / physics_cpu
    _put(out, "sweep_worker", prof)
    return out


if __name__ == "__main__":
    for k, v in run().items():
        print(f"{k:<28} {v:.4g}" if isinstance(v, float) else f"{k:<28} {v}")
