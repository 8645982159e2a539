"""Fire benchmark: compute time of one paper environment, sampling time, cache size.

Figures: ``compute_s`` (wall) and ``compute_cpu_s`` (this process's CPU
time, robust to a shared machine) of the model for 3000 s at 0.5 m (aim <= 10 s on one core),
``save_s`` / ``load_s`` of the cache file, a cache miss against a hit side by side,
``sample121_us`` per call of a 121-point ``sampler`` (aim <= 50 us), ``sample121_direct_us``
for ``sample`` (weights recomputed each call) measured side by side, ``cache_mb`` (aim <= 50).
"""
from __future__ import annotations

import dataclasses
import tempfile
import time
from pathlib import Path

import numpy as np

from simulation.environment import generate
from simulation.fire.field import FireField, compute_field, fire_for
from simulation.fire.model import FireParams


#: Targets of the figures that have one (printed beside them by ``firenav bench``).
TARGETS = {"compute_s": "<= 5 s", "cache_mb": "<= 50 MB", "sample121_us": "<= 50 us"}


def run(quick: bool = False) -> dict[str, float | str]:
    env = generate(0)
    params = FireParams() if not quick else dataclasses.replace(FireParams(), duration=600.0)
    with tempfile.TemporaryDirectory() as tmp:
        t0, c0 = time.perf_counter(), time.process_time()
        field = compute_field(env, params, progress=False)
        compute_s, compute_cpu_s = time.perf_counter() - t0, time.process_time() - c0
        path = Path(tmp) / "fire.npz"
        t0 = time.perf_counter()
        field.save(path)
        save_s = time.perf_counter() - t0
        cache_mb = path.stat().st_size / 1e6
        t0 = time.perf_counter()
        FireField.load(path)
        load_s = time.perf_counter() - t0
        t0 = time.perf_counter()
        fire_for(env, params, cache_dir=tmp, progress=False)  # miss: compute + save
        miss_s = time.perf_counter() - t0
        t0 = time.perf_counter()
        fire_for(env, params, cache_dir=tmp, progress=False)  # hit: load
        hit_s = time.perf_counter() - t0
    motes = env.mote_array()
    s = field.sampler(motes)
    rng = np.random.default_rng(0)
    ts = rng.uniform(400.0, field.t_end, 2000 if quick else 20000)
    t0 = time.perf_counter()
    for t in ts:
        s(t)
    sampler_us = (time.perf_counter() - t0) / len(ts) * 1e6
    ring = np.array([[50 + np.cos(a), 50 + np.sin(a)] for a in np.linspace(0, 2 * np.pi, 16, endpoint=False)])
    t0 = time.perf_counter()
    for t in ts[:2000]:
        field.sample(motes, t)
    direct_us = (time.perf_counter() - t0) / 2000 * 1e6
    t0 = time.perf_counter()
    for t in ts[:2000]:
        field.sample(ring, t)
    ring_us = (time.perf_counter() - t0) / 2000 * 1e6
    t0 = time.perf_counter()
    for t in ts[:200]:
        field.frame(t)
    frame_ms = (time.perf_counter() - t0) / 200 * 1e3
    return {
        "env": env.name,
        "simulated_s": params.duration,
        "compute_s": compute_s,
        "compute_cpu_s": compute_cpu_s,
        "save_s": save_s,
        "load_s": load_s,
        "cache_miss_s": miss_s,
        "cache_hit_s": hit_s,
        "miss_over_hit": miss_s / max(hit_s, 1e-9),
        "cache_mb": cache_mb,
        "memory_mb": field.codes.nbytes / 1e6,
        "sample121_us": sampler_us,
        "sample121_direct_us": direct_us,
        "direct_over_sampler": direct_us / sampler_us,
        "sample16_ring_us": ring_us,
        "frame_ms": frame_ms,
    }


if __name__ == "__main__":
    for k, v in run().items():
        print(f"{k:<22} {v:.4g}" if isinstance(v, float) else f"{k:<22} {v}")
