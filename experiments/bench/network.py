"""Network benchmark: simulated messages per wall second and the real-time ratio, plus
the robot view's false-missing rate under 20 % loss.

Workload: 121 grid motes, global spatiotemporal queries every 10 s (t_p = 2 s,
dt = 10 s), 20 % loss, 600 s simulated, ``advance`` called every 0.1 s as the episode loop does;
the robot's mote sits at the start (10, 10), so the far corner is 9 hops away. At scale (not in
``quick``): 10,000 motes on a 1 km x 1 km grid (10 m apart, the east half hot), one global
spatiotemporal query every 10 s, the robot's mote at (100, 100), 30 s simulated: the real-time
ratio by CPU time, the set-up's CPU time and the process's peak resident memory (~0.15 GB: the
motes' state is kept per radio neighbour, ``network.links`` and ``network.mote.MoteLogic``'s
(M, K) arrays, K ~ 8 neighbours here; only border-response's liveness evidence is (M, M), and
this workload is spatiotemporal).
"""
from __future__ import annotations

import sys
import time

import numpy as np

from network.config import NetworkConfig
from network.robot_view import MISSING, RobotView
from network.simulator import SensorNetwork
from simulation.environment import grid_motes

GRID = np.array(grid_motes())
FRONT = GRID[:, 0] >= 45.0  # a fire front with a large hot interior (for border-response)


def _field(t):
    return np.where(FRONT, 300.0, 20.0)


def _simulate(cfg: NetworkConfig, horizon: float, seed: int = 0, step: float = 0.1, view_every: float = 0.0):
    """Run one network alone; return (CPU s, wall s, counts, false-missing fraction overall and for
    motes 60 m or more from the robot, nan without a view). CPU time is the figure to trust on a
    shared machine; wall time includes waiting for the core."""
    net = SensorNetwork(GRID, _field, cfg, np.random.default_rng(seed))
    view = RobotView(GRID, cfg) if view_every else None
    xy = np.array([10.0, 10.0])
    n = int(round(horizon / step))
    far = np.hypot(*(GRID - xy).T) >= 60.0
    miss, miss_far, samples, next_view = 0, 0, 0, 60.0  # let the first minute pass before judging
    cpu = wall = 0.0
    for i in range(1, n + 1):
        t = i * step
        c0, w0 = time.process_time(), time.perf_counter()
        got = net.advance(t, xy)
        cpu += time.process_time() - c0
        wall += time.perf_counter() - w0
        if view is not None:
            view.update(got, t, queries=net.queries)
            if t >= next_view - 1e-9:
                next_view += view_every
                _, status = view.arrays(t)
                miss += int((status == MISSING).sum())  # no mote fails in this workload
                miss_far += int((status[far] == MISSING).sum())
                samples += 1
    nan = float("nan")
    fm = miss / (samples * len(GRID)) if samples else nan
    fm_far = miss_far / (samples * far.sum()) if samples else nan
    return cpu, wall, net.counts, fm, fm_far


#: Targets of the figures that have one (printed beside them by ``firenav bench``).
TARGETS = {"spatiotemporal_global_cpu_s": "<= 0.3 s (600 s simulated)",
           "global_10000_motes_realtime_ratio_cpu": ">= 100x"}


def _at_scale(horizon: float = 30.0, step: float = 0.1) -> dict[str, float]:
    """10,000 motes on a 1 km grid, a global spatiotemporal query: CPU s of the set-up and of
    ``horizon`` s simulated, and the peak resident memory (GB) of this process."""
    import resource

    grid = np.array(grid_motes((0.0, 0.0, 1000.0, 1000.0), 100))
    hot = grid[:, 0] >= 450.0
    c0 = time.process_time()
    net = SensorNetwork(grid, lambda t: np.where(hot, 300.0, 20.0), NetworkConfig(destroy_temperature=1000.0),
                        np.random.default_rng(0))
    setup = time.process_time() - c0
    xy = np.array([100.0, 100.0])
    c0 = time.process_time()
    for i in range(1, int(round(horizon / step)) + 1):
        net.advance(i * step, xy)
    cpu = time.process_time() - c0
    return {"global_10000_motes_sim_s": horizon, "global_10000_motes_setup_cpu_s": setup,
            "global_10000_motes_cpu_s": cpu, "global_10000_motes_realtime_ratio_cpu": horizon / cpu,
            "global_10000_motes_sent": float(net.counts.sent),
            "global_10000_motes_peak_rss_gb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2**20}


def run(quick: bool = False) -> dict[str, float | str]:
    horizon = 120.0 if quick else 600.0
    out: dict[str, float | str] = {}
    spatio = NetworkConfig(destroy_temperature=1000.0)
    cpu, wall, c, _, _ = _simulate(spatio, horizon)
    out["spatiotemporal_global_sim_s"] = horizon
    out["spatiotemporal_global_cpu_s"] = cpu
    out["spatiotemporal_global_wall_s"] = wall
    out["spatiotemporal_global_realtime_ratio_cpu"] = horizon / cpu
    out["spatiotemporal_global_realtime_ratio_wall"] = horizon / wall
    out["spatiotemporal_global_sent"] = float(c.sent)
    out["spatiotemporal_global_receptions"] = float(c.receptions)
    out["spatiotemporal_global_sent_per_cpu_s"] = c.sent / cpu
    out["spatiotemporal_global_receptions_per_cpu_s"] = c.receptions / cpu
    out["spatiotemporal_global_energy_mj"] = c.energy_mj
    border = NetworkConfig(strategy="border", destroy_temperature=1000.0)
    cpu_b, _, cb, _, _ = _simulate(border, horizon)
    out["border_global_realtime_ratio_cpu"] = horizon / cpu_b
    out["border_over_spatiotemporal_sent"] = cb.sent / c.sent
    out["border_over_spatiotemporal_forward"] = cb.forward / c.forward
    out["border_over_spatiotemporal_delivered"] = cb.delivered / c.delivered
    print("bench network: false-missing rates ...", file=sys.stderr, flush=True)
    fm_horizon = 300.0 if quick else 1200.0
    for name, cfg in (("spatiotemporal", spatio), ("border", border)):
        _, _, _, fm, fm_far = _simulate(cfg, fm_horizon, seed=1, view_every=1.0)
        out[f"{name}_global_false_missing_fraction"] = fm
        out[f"{name}_global_false_missing_fraction_far60m"] = fm_far
    if not quick:
        print("bench network: 10,000 motes ...", file=sys.stderr, flush=True)
        out.update(_at_scale())
    return out


if __name__ == "__main__":
    for k, v in run(quick="--quick" in sys.argv).items():
        print(f"{k:<48} {v:.6g}" if isinstance(v, float) else f"{k:<48} {v}")
