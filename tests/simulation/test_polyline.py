"""Polyline maths against hand-computed geometry: arc length, point at arc length, projection."""
import math

import numpy as np
import pytest

from simulation.polyline import Polyline

L_PATH = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0]])


def test_arc_lengths_and_turns():
    line = Polyline(L_PATH)
    assert line.length == 4.0 and len(line) == 2
    np.testing.assert_array_equal(line.s, [0.0, 2.0, 4.0])
    np.testing.assert_allclose(line.turning_angles(), [math.pi / 2])
    zigzag = Polyline([[0, 0], [1, 0], [0, 0]])  # a U-turn turns by pi
    assert zigzag.turning_angles() == pytest.approx([math.pi])


def test_point_at_clips_to_the_ends():
    line = Polyline(L_PATH)
    np.testing.assert_allclose(line.point_at(1.0), [1.0, 0.0])
    np.testing.assert_allclose(line.point_at(3.5), [2.0, 1.5])
    np.testing.assert_allclose(line.point_at(2.0), [2.0, 0.0])
    np.testing.assert_allclose(line.point_at(-1.0), [0.0, 0.0])
    np.testing.assert_allclose(line.point_at(9.0), [2.0, 2.0])


def test_projection_gives_segment_arc_length_and_cross_track_distance():
    line = Polyline(L_PATH)
    seg, s, d = line.project([[1.0, 0.5], [2.5, 1.0], [3.0, 3.0], [-1.0, 0.0]])
    np.testing.assert_array_equal(seg, [0, 1, 1, 0])
    np.testing.assert_allclose(s, [1.0, 3.0, 4.0, 0.0])
    np.testing.assert_allclose(d, [0.5, 0.5, math.hypot(1, 1), 1.0])
    # a window of segments: only segment 1 is searched, so (1, 0.5) lands on (2, 0.5), 1 m away
    seg, s, d = line.project([1.0, 0.5], lo=1, hi=2)
    assert (seg[0], s[0], d[0]) == (1, 2.5, 1.0)


def test_zero_length_segments_and_resampling():
    line = Polyline([[0.0, 0.0], [0.0, 0.0], [3.0, 0.0]])
    assert line.length == 3.0
    np.testing.assert_allclose(line.point_at(1.0), [1.0, 0.0])
    assert line.project([[1.0, 1.0]])[2][0] == pytest.approx(1.0)
    along, pts = Polyline(L_PATH).resample(1.5)
    np.testing.assert_allclose(along, [0.0, 1.5, 3.0, 4.0])
    np.testing.assert_allclose(pts, [[0.0, 0.0], [1.5, 0.0], [2.0, 1.0], [2.0, 2.0]])


def test_rejects_what_is_not_a_polyline():
    for bad in ([[0.0, 0.0]], [0.0, 1.0, 2.0], np.zeros((3, 3))):
        with pytest.raises(ValueError, match="polyline"):
            Polyline(bad)
