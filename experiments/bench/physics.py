"""Physics speed: the full 100 m world with the robot against the bare robot scene.

Both models drive the same wheel commands (a 1 m-radius circle at 0.333 m/s, clear of
obstacles) and are stepped in alternating chunks in one run, so machine load hits both alike.
Figures: steps per second of each (best chunk) and the world / scene cost ratio (median over
the paired chunks; target <= 1.3). Run: ``python -m experiments.bench.physics``.
"""
from __future__ import annotations

import time

import mujoco
import numpy as np

from simulation.drive import wheel_speeds
from simulation.environment import generate
from simulation.world import SCENE_XML, RobotWorld


def _circle_ctrl(world: RobotWorld, radius: float = 1.0, v: float = 0.333) -> tuple[float, float]:
    """(left, right) wheel speeds (rad/s) for a circle of ``radius`` m at ``v`` m/s."""
    left, right = wheel_speeds(v, v / radius, world.wheel_radius, world.wheel_separation)
    return float(left), float(right)


def _rate(m, d, chunk: int) -> float:
    """Steps per second over one chunk of ``chunk`` steps."""
    t = time.perf_counter()
    mujoco.mj_step(m, d, chunk)
    return chunk / (time.perf_counter() - t)


def run(quick: bool = False) -> dict[str, float | str]:
    chunk, rounds = (2000, 5) if quick else (5000, 21)
    scene_m = mujoco.MjModel.from_xml_path(str(SCENE_XML))
    scene_d = mujoco.MjData(scene_m)
    world = RobotWorld(generate(0))
    world_m, world_d = world.physics.model.ptr, world.physics.data.ptr
    left, right = _circle_ctrl(world)
    scene_d.ctrl[:] = (left, right)
    world.set_wheel_speeds(left, right)
    for m, d in ((scene_m, scene_d), (world_m, world_d)):  # warm up, reach steady motion
        mujoco.mj_step(m, d, 500)
    scene_rates, world_rates = [], []
    for _ in range(rounds):  # paired, alternating chunks: load drift cancels in each ratio
        scene_rates.append(_rate(scene_m, scene_d, chunk))
        world_rates.append(_rate(world_m, world_d, chunk))
    world.step(1)  # raises PhysicsInstability if the world run went bad
    ratios = np.divide(scene_rates, world_rates)
    best_world = max(world_rates)
    return {
        "scene_steps_per_s": max(scene_rates),
        "world_steps_per_s": best_world,
        "world_vs_scene_cost": float(np.median(ratios)),
        "world_realtime_factor": best_world * world.timestep,
        "world_ngeom": float(world_m.ngeom),
    }


if __name__ == "__main__":
    for k, v in run().items():
        print(f"{k:<24} {v:.4g}" if isinstance(v, float) else f"{k:<24} {v}")
