"""The run config: TOML and JSON round trips, ``--set`` parsing, fields derived from [run],
unknown keys and sections, infinity in float fields. Every error is one line naming its key."""
import math

import pytest

from experiments.config import DERIVED, RunConfig, parse_value
from experiments.jsonio import dumps, loads


def one_line_error(call, *says):
    with pytest.raises(ValueError) as exc:
        call()
    msg = str(exc.value)
    assert "\n" not in msg, msg
    for s in says:
        assert s in msg, msg
    return msg


@pytest.fixture(scope="module")
def custom():
    """A config away from the defaults in every kind of field: str, int, bool, tuple, inf."""
    return RunConfig.default(env="1", strategy="spatiotemporal", query_range=math.inf, seed=4, start=(12.0, 8.5),
                             onboard_sensing=False, max_speed=0.25).replace("network", loss=0.35)


def test_toml_round_trip(tmp_path, custom):
    path = tmp_path / "run.toml"
    path.write_text(custom.to_toml())
    back = RunConfig.from_toml(path)
    assert back == custom
    assert back.run.query_range == math.inf and back.run.start == (12.0, 8.5) and back.network.loss == 0.35


def test_json_round_trip_writes_inf_as_a_string(custom):
    text = dumps(custom.to_dict())
    assert '"query_range":"inf"' in text
    assert RunConfig.from_dict(loads(text)) == custom


def test_set_parses_toml_values_and_bare_strings(custom):
    cfg = custom.with_overrides(["network.loss=0.3", "run.query_range=global", "run.goal=[50, 60.5]",
                                 "run.onboard_sensing=true", "run.env=3", "run.strategy = border"])
    assert cfg.network.loss == 0.3 and cfg.run.query_range == math.inf and cfg.run.goal == (50.0, 60.5)
    assert cfg.run.onboard_sensing is True and cfg.run.env == "3" and cfg.run.strategy == "border"
    assert isinstance(cfg.run.goal[0], float)  # ints are taken for floats
    assert parse_value("inf") == math.inf and parse_value("GLOBAL") == math.inf
    assert parse_value("[1, 2]") == [1, 2] and parse_value("real-robot-arena") == "real-robot-arena"


@pytest.mark.parametrize("assignment,says", [
    ("network.loss", "expected section.key=value"),
    ("loss=0.3", "expected section.key=value"),
    ("netwrk.loss=0.3", "unknown section 'netwrk'"),
    ("network.los=0.3", "unknown key 'los' in [network]"),
    ("run.seed=1.5", "run.seed: expected an integer"),
    ("run.onboard_sensing=1", "expected true or false"),
    ("network.loss=lots", "network.loss: expected a number"),
])
def test_set_errors_name_the_key(assignment, says):
    one_line_error(lambda: RunConfig.default().with_overrides([assignment]), says)


@pytest.mark.parametrize("section,field", [(s, k) for s, fields in DERIVED.items() for k in fields])
def test_derived_fields_refuse_direct_setting_naming_the_run_field(section, field):
    src = DERIVED[section][field]
    d = RunConfig.default().to_dict()
    assert field not in d[section]  # not written: [run] holds the fact
    value = RunConfig.default().to_dict()["run"][src]
    one_line_error(lambda: RunConfig.from_dict({section: {field: value}}), f"{section}.{field}", f"run.{src}")
    one_line_error(lambda: RunConfig.default().with_overrides([f"{section}.{field}={dumps(value)}"]), f"run.{src}")


def test_derived_fields_follow_the_run():
    cfg = RunConfig.default(strategy="border", query_range=30.0, safety_threshold=60.0, max_speed=0.2)
    assert (cfg.network.strategy, cfg.network.query_range, cfg.network.border_threshold) == ("border", 30.0, 60.0)
    assert (cfg.oracle.speed, cfg.oracle.threshold) == (0.2, 60.0)
    assert cfg.controller.max_speed == 0.2  # the tracker drives at the run's speed cap
    # a cap the tracker cannot drive is refused naming the run field
    one_line_error(lambda: RunConfig.default(max_speed=1.5), "run.max_speed", "1.2")


def test_unknown_sections_and_keys():
    one_line_error(lambda: RunConfig.from_dict({"runn": {}}), "unknown section [runn]")
    one_line_error(lambda: RunConfig.from_dict({"run": {"colour": 1}}), "run.colour: unknown key")
    one_line_error(lambda: RunConfig.from_dict({"controller": {"goal_tolerance": 0.05}}), "goal_tolerance")
    one_line_error(lambda: RunConfig.from_dict({"run": 3}), "run: expected a table")
    one_line_error(lambda: RunConfig.from_dict([]), "expected tables")


def test_float_fields_take_inf_strings():
    for text in ("inf", "Infinity", "global"):
        cfg = RunConfig.from_dict({"run": {"hold_above": text, "query_range": text}})
        assert cfg.run.hold_above == math.inf and cfg.run.query_range == math.inf
    assert RunConfig.from_dict({"network": {"failure_time": "inf"}}).network.failure_time == math.inf
    one_line_error(lambda: RunConfig.from_dict({"run": {"hold_above": "hot"}}), "run.hold_above: expected a number")
    one_line_error(lambda: RunConfig.from_dict({"run": {"hold_above": float("nan")}}), "run.hold_above")


def test_section_validation_is_named():
    one_line_error(lambda: RunConfig.default(strategy="teleport"), "run.strategy", "onboard")
    one_line_error(lambda: RunConfig.default(start_time=500.0, end_time=400.0), "run.start_time")
    one_line_error(lambda: RunConfig.default(env="no-such-place"), "no-such-place")


def test_pickup_points_for_a_team_are_refused_before_anything_is_built():
    with pytest.raises(ValueError, match=r"^network.pickup: one robot only \(run.robots = 1\)$"):
        RunConfig.default().with_overrides(["run.robots=2", "network.pickup=true"]).validate()
