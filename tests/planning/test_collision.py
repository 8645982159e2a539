"""FCL collision checks against hand-computed geometry: points, exact capsule sweeps, arena bounds.

One 2 m x 2 m box spanning x, y in [4, 6] in a 10 m x 10 m arena; the footprint radius is
0.3 m + 0.2 m margin = 0.5 m, so a point is free when it lies more than 0.5 m from the box and
at least 0.5 m inside the arena.
"""
import math

import numpy as np
import pytest

from planning.collision import CollisionWorld
from simulation.environment import Box

BOX = Box(5.0, 5.0, 2.0, 2.0)


@pytest.fixture(scope="module")
def world():
    return CollisionWorld([BOX], (0.0, 0.0, 10.0, 10.0), robot_radius=0.3, margin=0.2)


def test_radius_is_footprint_plus_margin(world):
    assert world.radius == pytest.approx(0.5) and world.boxes.tolist() == [[4.0, 4.0, 6.0, 6.0]]


@pytest.mark.parametrize("xy,free", [
    ((3.49, 5.0), True), ((3.51, 5.0), False),  # 0.51 m / 0.49 m from the west face
    ((5.0, 6.52), True), ((5.0, 6.48), False),  # north face
    ((5.0, 5.0), False),  # inside the box
    # by the corner (4, 4): inside the box's 0.5 m-inflated square, but the disc is what counts
    ((3.6, 3.6), True),  # 0.566 m from the corner
    ((3.7, 3.7), False),  # 0.424 m
])
def test_points_against_a_box(world, xy, free):
    assert world.point_free(xy) is free


def test_points_against_the_arena_bounds(world):
    xy = [(0.5, 2.0), (0.49, 2.0), (2.0, 9.5), (2.0, 9.51), (9.5, 0.5), (10.2, 2.0)]
    np.testing.assert_array_equal(world.points_free(xy), [True, False, True, False, True, False])


def test_radius_override(world):
    assert not world.point_free((3.6, 5.0)) and world.point_free((3.6, 5.0), radius=0.3)


@pytest.mark.parametrize("a,b,free", [
    ((0.6, 3.49), (9.4, 3.49), True),  # under the box, 0.51 m below its south face
    ((0.6, 3.51), (9.4, 3.51), False),  # 0.49 m
    # diagonal past the corner: x + y = 7.2 keeps 0.566 m from (4, 4), x + y = 7.4 only 0.424 m;
    # both cross the box's inflated bounding square, so only the exact sweep tells them apart
    ((2.0, 5.2), (5.2, 2.0), True),
    ((2.0, 5.4), (5.4, 2.0), False),
    # heading straight at the corner along the diagonal: the sweep's end cap decides
    ((1.0, 1.0), (3.62, 3.62), True),  # end 0.537 m from the corner
    ((1.0, 1.0), (3.66, 3.66), False),  # 0.481 m
    ((1.0, 5.0), (9.0, 5.0), False),  # straight through the box
])
def test_capsule_sweep_is_exact(world, a, b, free):
    assert world.segment_free(a, b) is free
    assert world.segment_free(b, a) is free  # direction does not matter


def test_segments_vectorised_and_degenerate(world):
    a = np.array([[0.6, 3.49], [2.0, 5.4], [3.6, 3.6], [0.4, 2.0]])
    b = np.array([[9.4, 3.49], [5.4, 2.0], [3.6, 3.6], [3.0, 2.0]])  # a zero-length one; one starting outside
    np.testing.assert_array_equal(world.segments_free(a, b), [True, False, True, False])
    assert world.segment_free((3.7, 3.7), (3.7, 3.7)) == world.point_free((3.7, 3.7)) is False


def test_no_obstacles_only_bounds():
    w = CollisionWorld([], (0.0, 0.0, 2.0, 3.0), robot_radius=0.3, margin=0.0)
    assert w.segment_free((0.3, 0.3), (1.7, 2.7)) and not w.segment_free((0.3, 0.3), (1.71, 2.7))
    assert math.isclose(w.radius, 0.3)


@pytest.mark.parametrize("kw,says", [({"bounds": (0.0, 0.0, 0.0, 1.0)}, "bounds"),
                                      ({"robot_radius": 0.0}, "robot_radius"), ({"margin": -0.1}, "margin")])
def test_bad_set_ups_are_refused(kw, says):
    args = {"obstacles": [BOX], "bounds": (0.0, 0.0, 10.0, 10.0), "robot_radius": 0.3, "margin": 0.2, **kw}
    with pytest.raises(ValueError, match=says):
        CollisionWorld(**args)
