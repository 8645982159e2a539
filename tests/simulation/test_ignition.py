"""The ignition rule (fire model docstring, point 5): every environment's fire takes hold.

Runs the real fire model on the paper-style environments at the default 0.5 m grid, the
coarsest at which the model's spread is the one the experiments use (at 1 m half of
environments 0..9 behave differently), spread only (no sensor frames).
"""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from simulation.environment import Box, Environment, generate, grid_motes
from simulation.fire.ignition_survey import survey
from simulation.fire.model import FireParams, burner_mask, cell_centres, fire_rng, fuel_map, simulate

#: spread only, up to the hold time: one frame at the end
P = FireParams(duration=800.0, frame_interval=800.0)
#: environments whose first fuel draw's fire dies within a minute (burnt area <= 7 m2)
DIES_AT_FIRST_DRAW = (18, 21, 23, 39, 40, 42)


@pytest.fixture(scope="module")
def first_fifty():
    return survey(range(50), cell=P.cell, times=(400.0, 800.0), params=P)


def test_every_fire_takes_hold(first_fifty):
    """Ids 0..49: at 400 s and 800 s every fire still flames and has spread beyond the burner."""
    burner_m2 = np.pi * P.ignition_radius**2
    for t in (400.0, 800.0):
        r = first_fifty["times"][t]
        assert r["died"] == [] and r["not_spread"] == []
        assert r["burning_m2"][0] > 0.0
        for i, s in first_fifty["per_id"].items():
            assert s[t]["burnt_m2"] > 5 * burner_m2, (i, t)


def test_only_dying_fires_are_redrawn(first_fifty):
    """The paper's environments keep their first fuel draw; fires that died get a later one."""
    redrawn = first_fifty["redrawn"]
    assert not set(redrawn) & set(range(10))
    assert set(DIES_AT_FIRST_DRAW) <= set(redrawn)
    assert all(1 <= k < P.hold_draws for k in redrawn.values())


def test_redraw_is_the_next_map_of_the_fire_stream():
    """Draw k is the k-th map from the fire's Generator: deterministic per (environment, seed)."""
    env = generate(18)
    run = simulate(env, P, seed=0, progress=False)
    rng = fire_rng(env, 0)
    maps = [fuel_map(env, P, rng).load for _ in range(run.draw + 1)]
    assert run.draw >= 1
    assert np.array_equal(run.load, maps[-1].astype(np.float32))
    assert not np.array_equal(run.load, maps[0].astype(np.float32))
    again = simulate(env, P, seed=0, progress=False)
    assert again.draw == run.draw and np.array_equal(again.t_ignite, run.t_ignite)


def test_first_draw_kept_when_it_takes_hold():
    env = generate(0)
    run = simulate(env, P, seed=0, progress=False)
    assert run.draw == 0
    assert np.array_equal(run.load, fuel_map(env, P, fire_rng(env, 0)).load.astype(np.float32))


def test_no_fire_that_takes_hold_is_an_error():
    with pytest.raises(ValueError, match=r"^fire of paper-18: out before 800 s in all 1 fuel draws") as exc:
        simulate(generate(18), dataclasses.replace(P, hold_draws=1), progress=False)
    assert "\n" not in str(exc.value)


def test_no_fuel_under_the_burner_is_an_error():
    env = Environment(name="blocked", bounds=(0.0, 0.0, 20.0, 20.0), start=(2.0, 2.0), goal=(18.0, 18.0),
                      ignition=(10.0, 10.0), obstacles=(Box(10.0, 10.0, 4.0, 4.0),), motes=grid_motes((0, 0, 20, 20), 3))
    with pytest.raises(ValueError, match=r"^fire of blocked: no fuel under the burner"):
        simulate(env, dataclasses.replace(P, duration=100.0, frame_interval=100.0), progress=False)


def test_burner_on_a_coarse_grid_keeps_the_cell_of_the_ignition_point():
    """With cells wider than the burner disc, the cell containing the ignition point still burns."""
    env = generate(0)
    p = dataclasses.replace(P, cell=2.0)
    X, Y = cell_centres(env.bounds, p.cell)
    b = burner_mask(env, p, X, Y)
    assert b.sum() == 1
    assert abs(X[b][0] - 50.0) <= 1.0 and abs(Y[b][0] - 50.0) <= 1.0
    fine = burner_mask(env, P, *cell_centres(env.bounds, P.cell))
    X5, Y5 = cell_centres(env.bounds, P.cell)
    assert np.array_equal(fine, np.hypot(X5 - 50.0, Y5 - 50.0) <= P.ignition_radius)


@pytest.mark.parametrize("bad", [dict(hold_time=0.0), dict(hold_time=float("nan")), dict(hold_draws=0),
                                 dict(hold_draws=1.5), dict(hold_draws=True)])
def test_hold_params_validated(bad):
    with pytest.raises(ValueError, match=r"^fire\.hold_") as exc:
        FireParams(**bad)
    assert "\n" not in str(exc.value)
