"""Environment generation: deterministic by id, SPEC section 4 constraints, file round trip."""
import json
import math

import pytest

from simulation import environment as E


def test_deterministic_by_id():
    assert E.generate(7) == E.generate(7)
    assert E.generate(7) != E.generate(8)


@pytest.mark.parametrize("env_id", range(100))
def test_spec_constraints(env_id):
    env = E.generate(env_id)
    assert env.bounds == (0.0, 0.0, 100.0, 100.0)
    assert env.start == (10.0, 10.0) and env.goal == (90.0, 90.0) and env.ignition == (50.0, 50.0)
    assert len(env.fuel_beds) == 10
    for bed in env.fuel_beds:
        assert bed.sx >= 2.0 and bed.sy >= 2.0
        x0, y0, x1, y1 = bed.bounds
        assert x0 >= -1e-9 and y0 >= -1e-9 and x1 <= 100 + 1e-9 and y1 <= 100 + 1e-9
    assert 6 <= len(env.obstacles) <= 12
    for i, box in enumerate(env.obstacles):
        assert 1.0 <= box.sx <= 6.0 and 1.0 <= box.sy <= 6.0
        for p in (env.start, env.goal, env.ignition):
            assert box.distance_to(*p) >= E.CLEARANCE_M
        for other in env.obstacles[i + 1:]:
            assert E._box_gap(box, other) >= E.OBSTACLE_GAP_M
    assert len(env.motes) == 121
    motes = env.mote_array()
    assert motes.min() == 0.0 and motes.max() == 100.0


def test_fuel_side_law():
    """Sides follow N(20, var 5) over many environments (clipping at 2 m never binds there)."""
    sides = [s for i in range(200) for b in E.generate(i).fuel_beds for s in (b.sx, b.sy)]
    mean = sum(sides) / len(sides)
    var = sum((s - mean) ** 2 for s in sides) / (len(sides) - 1)
    assert abs(mean - 20.0) < 0.15
    assert 4.3 < var < 5.7


@pytest.mark.parametrize("suffix", [".toml", ".json"])
def test_round_trip(tmp_path, suffix):
    for env in (E.generate(3), E.real_robot_arena()):
        path = tmp_path / f"env{suffix}"
        E.save(env, path)
        assert E.load(path) == env


def test_real_robot_arena():
    env = E.real_robot_arena()
    assert env.start == (0.0, 0.0) and env.goal == (0.0, 3.0)
    assert len(env.motes) == 7
    square = env.hot_zones[0]
    corners = {(square.cx + dx * square.sx / 2, square.cy + dy * square.sy / 2) for dx in (-1, 1) for dy in (-1, 1)}
    assert corners <= set(env.motes)
    assert math.isclose(env.start_yaw, math.pi / 2)


@pytest.mark.parametrize(
    "mutate, message",
    [
        (lambda d: d.update(colour="red"), "unknown field 'colour'"),
        (lambda d: d.pop("start"), "missing field 'start'"),
        (lambda d: d.update(start=[500.0, 10.0]), "outside the arena"),
        (lambda d: d.update(motes=[]), "mote list is empty"),
        (lambda d: d.update(bounds=[0, 0, 100]), "list of 4 numbers"),
        (lambda d: d.update(start=["a", 1]), "expected a finite number"),
        (lambda d: d["obstacles"][0].update(sx=-1.0), "positive sides"),
        (lambda d: d["obstacles"][0].update(weight=3), "unknown field 'weight'"),
    ],
)
def test_bad_files_rejected(tmp_path, mutate, message):
    d = E.generate(1).to_dict()
    mutate(d)
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(d))
    with pytest.raises(ValueError, match=message):
        E.load(path)


def test_start_inside_obstacle_rejected(tmp_path):
    d = E.generate(1).to_dict()
    box = d["obstacles"][0]
    d["start"] = [box["cx"], box["cy"]]
    path = tmp_path / "bad.toml"
    import tomli_w

    path.write_text(tomli_w.dumps(d))
    with pytest.raises(ValueError, match="inside obstacle 0"):
        E.load(path)


def test_non_toml_bytes_rejected(tmp_path):
    path = tmp_path / "junk.toml"
    path.write_bytes(b"\x00\xff not = [toml")
    with pytest.raises(ValueError, match="not valid TOML"):
        E.load(path)


@pytest.mark.parametrize("bad", [-1, "x", "1.5", 2.5, True])
def test_bad_ids(bad):
    with pytest.raises(ValueError, match="non-negative integer"):
        E.by_name(bad) if isinstance(bad, str) else E.generate(bad)
