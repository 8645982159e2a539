"""Differential-drive kinematics: body twist <-> wheel speeds.

v: forward speed (m/s); omega: yaw rate (rad/s, counter-clockwise); wheel speeds in rad/s,
positive driving forward; wheel radius and separation of the wheel centres in m (``RobotWorld``
reads both from the robot's MJCF).
"""
from __future__ import annotations

import numpy as np


def wheel_speeds(v: float, omega: float, wheel_radius: float, wheel_separation: float) -> np.ndarray:
    """(2,) (left, right) wheel speeds (rad/s) that drive the twist (v, omega)."""
    half = 0.5 * wheel_separation * omega
    return np.array([v - half, v + half]) / wheel_radius


def twist(left: float, right: float, wheel_radius: float, wheel_separation: float) -> tuple[float, float]:
    """(v m/s, omega rad/s) driven by wheel speeds (left, right) in rad/s."""
    return 0.5 * wheel_radius * (left + right), wheel_radius * (right - left) / wheel_separation
