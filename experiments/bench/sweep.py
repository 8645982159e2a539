"""Sweep throughput and worker load on a real 2-process LocalCluster with the real episode.

Figures: runs per minute and worker CPU use (CPU s / (wall s x workers)) on a short small-arena
sweep; a load test: peak resident memory (MB) of each worker after the first runs
and at the end of a longer small-arena sweep (200 runs; ``quick``: 16), which should be flat;
the estimate of the full 340-run paper sweep from the mean time of paper-environment runs
(not in ``quick``: a paper run is minutes of CPU).
"""
from __future__ import annotations

import json
import math
import tempfile
import time

from experiments.config import STRATEGIES

WORKERS = 2


#: Targets of the figures that have one (printed beside them by ``firenav bench``).
TARGETS = {"paper_full_sweep_estimate_min": "<= 15 min"}


def _worker_stats() -> dict:
    """On a worker: CPU s used, peak and current resident memory (MB)."""
    import os
    import resource

    ru = resource.getrusage(resource.RUSAGE_SELF)
    with open("/proc/self/statm") as fh:
        rss_pages = int(fh.read().split()[1])
    return {"cpu_s": ru.ru_utime + ru.ru_stime, "peak_rss_mb": ru.ru_maxrss / 1024.0,
            "rss_mb": rss_pages * os.sysconf("SC_PAGE_SIZE") / 2**20}


def _sweep(client, jobs, warm: int) -> dict:
    """Run ``jobs``; worker stats after ``warm`` rows and at the end; wall time."""
    from experiments.study import runner

    marks = {}

    def on_row(_row, n):
        if n == warm:
            marks["start"] = client.run(_worker_stats)

    before = client.run(_worker_stats)
    with tempfile.TemporaryDirectory() as d:
        t0 = time.perf_counter()
        s = runner.run_sweep(jobs, d, client=client, progress=False, on_row=on_row)
        wall = time.perf_counter() - t0
        with open(f"{d}/{runner.TIMINGS_NAME}") as fh:
            run_s = sum(json.loads(line)["wall_time_s"] or 0.0 for line in fh)
    end = client.run(_worker_stats)
    cpu = sum(end[w]["cpu_s"] - before[w]["cpu_s"] for w in end if w in before)
    return {"runs": s.done, "failed": s.failed, "wall_s": wall, "cpu_s": cpu, "run_s": run_s, "start": marks.get("start", before), "end": end}


def run(quick: bool = False) -> dict[str, float | str]:
    from experiments.study import grid, runner

    out: dict[str, float | str] = {"workers": float(WORKERS)}
    client = runner.make_client(workers=WORKERS)
    try:
        # throughput: a short small-arena sweep (30 s of fire time per run)
        short = grid.grid(envs=["real-robot-arena"], roadmaps=2 if quick else 4, strategies=STRATEGIES,
                           ranges=[1.5, math.inf], overrides=["run.end_time=430"])
        r = _sweep(client, short, warm=WORKERS)
        out["arena_short_runs"] = float(r["runs"])
        out["arena_short_runs_per_min"] = 60.0 * r["runs"] / r["wall_s"]
        out["arena_short_worker_cpu_use"] = r["cpu_s"] / (r["wall_s"] * WORKERS)
        # load: many runs, memory at the start and the end
        n_load = 16 if quick else 200
        horizon = 430 if quick else 460
        per = 5  # cells per roadmap: onboard + 2 strategies x 2 ranges
        load = grid.grid(envs=["real-robot-arena"], roadmaps=math.ceil(n_load / per), strategies=STRATEGIES,
                          ranges=[1.5, math.inf], overrides=[f"run.end_time={horizon}"])[:n_load]
        r = _sweep(client, load, warm=2 * WORKERS)
        out["load_runs"] = float(r["runs"])
        out["load_failed"] = float(r["failed"])
        out["load_runs_per_min"] = 60.0 * r["runs"] / r["wall_s"]
        out["load_worker_cpu_use"] = r["cpu_s"] / (r["wall_s"] * WORKERS)
        for i, w in enumerate(sorted(r["end"])):
            s0, s1 = r["start"].get(w, {}), r["end"][w]
            out[f"load_worker{i}_peak_rss_start_mb"] = s0.get("peak_rss_mb", math.nan)
            out[f"load_worker{i}_peak_rss_end_mb"] = s1["peak_rss_mb"]
            out[f"load_worker{i}_rss_end_over_start"] = s1["rss_mb"] / s0["rss_mb"] if s0 else math.nan
        if not quick:
            # the paper's grid: time a few paper runs (fires cached first), extrapolate to 340
            paper = grid.grid(envs=["0"], roadmaps=1, strategies=["onboard", "border"], ranges=[50.0])
            paper += grid.grid(envs=["0"], roadmaps=1, strategies=["spatiotemporal"], ranges=[math.inf])
            client.submit(runner.prepare_fire, paper[0].config, pure=False).result()
            r = _sweep(client, paper, warm=1)
            per_run = r["run_s"] / max(r["runs"], 1)  # worker-seconds per paper run
            out["paper_runs_timed"] = float(r["runs"])
            out["paper_worker_s_per_run"] = per_run
            out["paper_full_sweep_estimate_min"] = 340 * per_run / WORKERS / 60.0
            out["paper_worker_cpu_use"] = r["cpu_s"] / (r["wall_s"] * WORKERS)
    finally:
        runner.close_client(client)
    return out


if __name__ == "__main__":
    import sys

    print(json.dumps(run(quick="--quick" in sys.argv), indent=2))
