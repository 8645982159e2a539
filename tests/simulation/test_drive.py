"""Differential-drive kinematics: the twist <-> wheel speeds maps are inverse to each other."""
import numpy as np
import pytest

from simulation.drive import twist, wheel_speeds


def test_wheel_speeds_by_hand():
    r, b = 0.1, 0.4
    np.testing.assert_allclose(wheel_speeds(0.3, 0.0, r, b), [3.0, 3.0])  # straight: both wheels alike
    np.testing.assert_allclose(wheel_speeds(0.0, 1.0, r, b), [-2.0, 2.0])  # on the spot: rims at 0.2 m/s
    np.testing.assert_allclose(wheel_speeds(0.2, 1.0, r, b), [0.0, 4.0])  # pivot about the left wheel


@pytest.mark.parametrize("v,omega", [(0.333, 0.0), (0.1, -2.0), (-0.2, 0.7)])
def test_twist_inverts_wheel_speeds(v, omega):
    r, b = 0.0975, 0.33
    assert twist(*wheel_speeds(v, omega, r, b), r, b) == pytest.approx((v, omega))
