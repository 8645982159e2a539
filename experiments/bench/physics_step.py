"""The physics-step study: how large a MuJoCo step the tracking runs tolerate.

For each step (0.5, 1, 2, 4, 5, 8 ms) every reference path of the tuning suite
(``experiments.tuning.reference_paths``) is driven by the project's tracker with the committed
gains, and compared with the same drive at a 0.25 ms reference step: the largest distance (m)
between the two robots at the same time, the change of the largest cross-track error (m) and of
the arrival time (relative), and the simulated seconds per wall second of the bare world. The
control period stays 50 ms where the step divides it (0.5, 1, 2, 5 ms); 4 and 8 ms use the
nearest whole number of steps, 48 ms, so those rows change the control rate too (said in the
output). A step passes when, on every path, the robots stay within ``TOL_DEVIATION_M`` of the
reference and the arrival time within ``TOL_ARRIVAL``.
"""
from __future__ import annotations

import math
import time

import numpy as np

STEPS_MS = (0.5, 1.0, 2.0, 4.0, 5.0, 8.0)
REFERENCE_MS = 0.25
CONTROL_DT = 0.05  # s, as a run (RunSection.control_dt)
TOL_DEVIATION_M = 0.02
TOL_ARRIVAL = 0.005


def _control_dt(step_s: float) -> float:
    return max(1, round(CONTROL_DT / step_s)) * step_s


def _drive(ref, step_s: float) -> dict:
    from simulation.controller import PathTracker, TrackingGains, drive_path
    from simulation.world import PhysicsInstability, RobotWorld

    world = RobotWorld(ref.env, timestep=step_s)
    tracker = PathTracker(TrackingGains(), world.wheel_radius, world.wheel_separation)
    wall = time.perf_counter()
    try:
        out = drive_path(world, tracker, ref.points, control_dt=_control_dt(step_s),
                         max_time=3 * ref.length / TrackingGains().max_speed + 20.0)
    except PhysicsInstability as exc:
        return {"unstable": str(exc)}
    out["sim_per_wall"] = world.time / (time.perf_counter() - wall)
    return out


def _deviation(a: dict, b: dict) -> float:
    """Largest distance (m) between drive ``b`` and reference drive ``a`` at the same times."""
    t = b["t"][b["t"] <= a["t"][-1]]
    ax, ay = np.interp(t, a["t"], a["x"]), np.interp(t, a["t"], a["y"])
    bx, by = np.interp(t, b["t"], b["x"]), np.interp(t, b["t"], b["y"])
    return float(np.hypot(ax - bx, ay - by).max())


def study(paths: str = "full", steps_ms=STEPS_MS) -> list[dict]:
    """One row per step: worst deviation (m), worst relative arrival-time change, worst change of
    the max cross-track error (m), mean sim s per wall s, whether it passes, the control period."""
    from experiments.tuning.reference_paths import suite

    refs = suite(paths)
    base = {r.name: _drive(r, REFERENCE_MS / 1000.0) for r in refs}
    rows = []
    for ms in steps_ms:
        dev, arr, cte, speed, unstable = 0.0, 0.0, 0.0, [], ""
        for r in refs:
            out = _drive(r, ms / 1000.0)
            if "unstable" in out:
                unstable = out["unstable"]
                break
            ref = base[r.name]
            dev = max(dev, _deviation(ref, out))
            arr = max(arr, abs(out["time"] - ref["time"]) / ref["time"])
            cte = max(cte, abs(out["max_cte"] - ref["max_cte"]))
            speed.append(out["sim_per_wall"])
        ok = not unstable and dev <= TOL_DEVIATION_M and arr <= TOL_ARRIVAL
        rows.append({"step_ms": ms, "control_ms": round(1000 * _control_dt(ms / 1000.0), 3),
                     "max_deviation_m": math.nan if unstable else dev, "max_arrival_change": math.nan if unstable else arr,
                     "max_cte_change_m": math.nan if unstable else cte,
                     "sim_s_per_wall_s": float(np.mean(speed)) if speed else math.nan,
                     "passes": ok, "unstable": unstable})
    return rows


def run(quick: bool = False) -> dict:
    rows = study("small" if quick else "full", (1.0, 2.0, 5.0) if quick else STEPS_MS)
    out = {"reference_step_ms": REFERENCE_MS, "tolerance": f"{100 * TOL_DEVIATION_M:g} cm, {100 * TOL_ARRIVAL:g} % arrival"}
    for r in rows:
        key = f"step_{r['step_ms']:g}ms"
        out[f"{key}_deviation_cm"] = 100 * r["max_deviation_m"]
        out[f"{key}_arrival_change_pct"] = 100 * r["max_arrival_change"]
        out[f"{key}_sim_per_wall"] = r["sim_s_per_wall_s"]
        out[f"{key}_passes"] = r["passes"] if r["control_ms"] == 1000 * CONTROL_DT else f"{r['passes']} (control {r['control_ms']} ms)"
    good = [r["step_ms"] for r in rows if r["passes"] and r["control_ms"] == 1000 * CONTROL_DT]
    out["largest_passing_step_ms"] = max(good) if good else None
    return out


if __name__ == "__main__":
    import json

    print(json.dumps(study(), indent=1))
