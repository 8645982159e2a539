"""The videos' overlay: fire colours, the threshold contour, the floor picture's pixel mapping, mote states."""
from __future__ import annotations

import numpy as np
import pytest

from simulation.fire import FireField
from simulation.render import overlay


def gradient_fire(extent=(0.0, 0.0, 10.0, 5.0), cell=0.05, t_lo=20.0, t_hi=120.0) -> FireField:
    """A still fire whose temperature rises linearly with x from t_lo to t_hi degC over ``extent``."""
    x0, y0, x1, y1 = extent
    nx, ny = round((x1 - x0) / cell), round((y1 - y0) / cell)
    x = x0 + (np.arange(nx) + 0.5) * cell
    temps = np.broadcast_to(t_lo + (t_hi - t_lo) * (x - x0) / (x1 - x0), (ny, nx))
    return FireField.from_grid([0.0, 10.0], np.stack([temps, temps]), (x0, y0), cell)


def test_fire_colours_grow_brighter_with_temperature():
    rgb = overlay.fire_colours(np.linspace(20.0, 630.0, 500)).astype(int)
    assert (np.diff(rgb, axis=0) >= 0).all()  # every channel is monotone
    assert (np.diff(rgb.sum(axis=1)) >= 0).all() and rgb[-1].sum() > rgb[0].sum() + 400
    assert (overlay.fire_colours([-50.0, 20.0]) == overlay.fire_colours([20.0, 20.0])).all()  # clamped


@pytest.mark.parametrize("threshold", [50.0, 70.0, 100.0])
def test_contour_lies_at_the_threshold_passed_in(threshold):
    extent = (0.0, 0.0, 10.0, 5.0)
    floor = overlay.FloorPicture(extent, max_pixels=400)
    pic = floor.with_fire(gradient_fire(extent), 5.0, threshold)
    contour = (pic[..., :3] == overlay.CONTOUR_RGB).all(axis=-1) & (pic[..., 3] == 255)
    cols = np.flatnonzero(contour.any(axis=0))
    assert len(cols) and cols.max() - cols.min() <= 2  # one straight line across the picture
    assert contour[:, cols].any(axis=1).mean() > 0.95
    x_contour = floor.extent[0] + (cols.mean() + 0.5) * floor.res  # m; T rises 10 degC per m
    assert x_contour == pytest.approx((threshold - 20.0) / 10.0, abs=2 * floor.res + 0.05)


def test_fire_opacity_ramps_from_visible_to_threshold():
    extent = (0.0, 0.0, 10.0, 5.0)
    floor = overlay.FloorPicture(extent, max_pixels=400)
    alpha = floor.with_fire(gradient_fire(extent), 5.0, 100.0)[floor.shape[0] // 2, :, 3].astype(int)

    def col(temp):  # the picture column at temperature temp (degC)
        return int((temp - 20.0) / 10.0 / floor.res)

    assert alpha[col(25.0)] == 0  # below FIRE_VISIBLE_C the floor shows through
    assert 0 < alpha[col(65.0)] < alpha[col(90.0)] < int(overlay.FIRE_ALPHA * 255)
    assert alpha[col(110.0)] == int(overlay.FIRE_ALPHA * 255)
    with pytest.raises(ValueError):
        floor.with_fire(gradient_fire(extent), 5.0, overlay.FIRE_VISIBLE_C)


def test_floor_picture_maps_world_points_to_their_pixels():
    extent = (-1.0, 2.0, 3.0, 4.0)  # 4 m x 2 m
    floor = overlay.FloorPicture(extent, max_pixels=200)
    assert floor.res == pytest.approx(0.02) and floor.shape == (100, 200)
    np.testing.assert_allclose(floor.to_pixels([(-1.0, 2.0), (3.0, 4.0), (0.01, 2.51)]),
                               [(0.0, 0.0), (200.0, 100.0), (50.5, 25.5)])
    # a hot cell of the fire lands on the pixels to_pixels names (row along +y, column along +x)
    cell = 0.1
    temps = np.full((20, 40), 20.0)
    temps[7, 29] = 500.0  # centred at (-1 + 2.95, 2 + 0.75) m
    fire = FireField.from_grid([0.0, 1.0], np.stack([temps, temps]), (-1.0, 2.0), cell)
    pic = floor.with_fire(fire, 0.5, 70.0)
    rows, cols = np.nonzero(pic[..., 3])
    c, r = floor.to_pixels([(1.95, 2.75)])[0]
    assert 0 < len(rows) < 200  # a spot of about one fire cell (5 x 5 pixels) plus its blur
    assert abs(cols.mean() + 0.5 - c) <= 0.5 and abs(rows.mean() + 0.5 - r) <= 0.5
    # the roadmap goes into the base layer along the same mapping
    floor.draw_roadmap([(0.0, 3.0), (2.0, 3.0)], [(0, 1)])
    r0, c0 = (int(v) for v in floor.to_pixels([(1.0, 3.0)])[0][::-1])
    assert floor.base[r0, c0, 3] > 0 and floor.base[r0 + 10, c0, 3] == 0


def test_every_network_state_has_a_colour_and_a_legend_row():
    from network import simulator

    names = simulator.MOTE_STATE_NAMES
    assert names[simulator.DEAD] == "dead" and names[simulator.QUIET] == "quiet"
    assert set(names) == set(overlay.MOTE_RGBA) == {name for name, _ in overlay.MOTE_LEGEND}
    states = np.array([simulator.DEAD, simulator.BORDER, simulator.OUTSIDE], np.int8)
    np.testing.assert_allclose(overlay.mote_rgba(states, names), [overlay.MOTE_RGBA["dead"], overlay.MOTE_RGBA["border"],
                                                                 overlay.MOTE_RGBA["outside"]])
    labels = [label for _, label in overlay.legend_items({simulator.QUIET, simulator.ANSWERING}, names)]
    assert labels == ["answering", "silent"]  # in legend order, with the legend's label


def test_a_state_without_a_colour_is_refused():
    with pytest.raises(ValueError, match="'burning' has no colour"):
        overlay.mote_rgba([0], ("outside", "burning"))
