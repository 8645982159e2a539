"""One run's full configuration: every parameter of SPEC sections 2 and 4, in one object.

A ``RunConfig`` has one section per part of the system, each a dataclass owned by that part:

=============  ==========================================  ======================
section        dataclass                                   owner
=============  ==========================================  ======================
``run``        :class:`RunSection` (below)                 the episode
``network``    :class:`network.config.NetworkConfig`       the sensor network
``roadmap``    :class:`planning.roadmap.RoadmapConfig`     the PRM
``planner``    :class:`planning.planner.PlannerConfig`     danger estimate, weights
``controller`` :class:`simulation.controller.TrackingGains` the tracking controller
``fire``       :class:`simulation.fire.model.FireParams`   the fire model
``oracle``     :class:`planning.oracle.OracleConfig`       the space-time bound
``policy``     :class:`planning.policies.PolicyConfig`     the wait and predictive policies
=============  ==========================================  ======================

It reads and writes TOML, takes ``section.key=value`` overrides (``--set``), and checks every
value against the section's field types and the section's own ``validate()``; errors are a
one-line ``ValueError`` naming the offending key and where it came from.
"""
from __future__ import annotations

import dataclasses
import math
import tomllib
import typing
from dataclasses import dataclass
from pathlib import Path

from network.config import STRATEGIES as NETWORK_STRATEGIES

#: The paper's ways to navigate: the ring alone, or the ring plus one of the network's queries.
PAPER_STRATEGIES = ("onboard", *NETWORK_STRATEGIES)
#: References that split each failure into its cause: ``ideal`` is the paper's planner fed the
#: true field at every mote and ring site (no network); ``oracle`` plans on the true field in
#: space and time, waiting allowed (``planning.oracle``).
BOUND_STRATEGIES = ("ideal", "oracle")
STRATEGIES = PAPER_STRATEGIES + BOUND_STRATEGIES
#: How the robot plans on what it knows (``planning.policies``): ``paper`` (the paper's planner:
#: the least-cost route on the latest readings), ``wait`` (wait somewhere cool while every route is
#: too hot) and ``predictive`` (plan against the fire's predicted advance, waiting allowed).
#: The oracle strategy plans on the true field whatever the policy.
POLICIES = ("paper", "wait", "predictive")
#: What robots of a team tell each other (``run.share``): nothing, or, over the sensor network,
#: the readings each robot's mote heard (``experiments.team``).
SHARES = ("none", "network")
#: Strategies that issue no query, so the query range means nothing to them.
RANGELESS = ("onboard", *BOUND_STRATEGIES)
#: Fields of a section that are set from [run], not by the user, so each fact has one home:
#: [section] field <- run field.
DERIVED = {
    "network": {"strategy": "strategy", "query_range": "query_range", "border_threshold": "safety_threshold"},
    "oracle": {"speed": "max_speed", "threshold": "safety_threshold"},
    "controller": {"max_speed": "max_speed"},
    "policy": {"speed": "max_speed", "threshold": "safety_threshold"},
}


@dataclass(frozen=True)
class RunSection:
    """What is run and the episode's own parameters (s, m, degC).

    env: a paper environment id (``"0"`` .. ``"9"``, any non-negative integer) or a scenario
    name (``"real-robot-arena"``). query_range: m, ``inf`` (written ``global`` on the command
    line) for the global query; ignored for ``onboard``.
    message_processing_time: s of controller time per data message delivered by the robot's
    mote before its reading can be used. Default 0.03 s: the paper's controller re-evaluates the
    roadmap for each reading (4950 edges x 100 points ~ 5e5 point temperatures, ~60 ns each on
    its 3 GHz Pentium-IV), which is the paper's explanation for success falling past 50 m.

    Several robots (``experiments.team``): ``robots`` K Pioneers in one world and one network.
    ``start``/``goal``: [] (the environment's, the others spread ``robot_spacing`` m apart
    across the start-goal line), [x, y] (robot 0 there, the others spread about it) or 2K
    numbers [x0, y0, x1, y1, ...]. Robot k has priority over k+1 ...: a robot holds while a
    robot of higher priority is within ``yield_distance`` m ahead of it (0 = never); robot k sets
    off ``k * depart_interval`` s after ``start_time``.
    ``query_ranges``: each robot's query range, m ([] = all ``query_range``). ``share``: one of
    SHARES.
    """

    env: str = "0"
    strategy: str = "border"
    query_range: float = 50.0
    seed: int = 0
    start: tuple[float, ...] = ()  # override of the environment's start (x, y), m; empty = keep
    goal: tuple[float, ...] = ()  # override of the environment's goal (x, y), m; empty = keep
    start_time: float = 400.0  # fire time (s) at which the robot sets off
    end_time: float = 3000.0  # fire time (s) at which the run ends (the fire's end)
    physics_dt: float = 0.002  # MuJoCo step, s
    control_dt: float = 0.05  # tracking controller period, s (20 Hz)
    onboard_period: float = 0.5  # s between readings of the 16-sensor ring (the robot moves <= 0.17 m)
    replan_period: float = 2.0  # s between replans (the motes' data period t_p): new readings are in by then
    hold_above: float = math.inf  # degC: hold (and retry) when the best route's estimated peak is this hot; inf = always go (the paper)
    stall_timeout: float = 300.0  # s without 0.5 m of progress toward the goal ends the run
    goal_tolerance: float = 0.5  # m: the goal counts as reached within this distance of it
    safety_threshold: float = 70.0  # degC at the robot's base: at or above it the run is unsafe (also the border threshold)
    robot_limit_c: float = 150.0  # degC at the robot's base that destroys it (as a mote); the run ends there
    message_processing_time: float = 0.03  # s per delivered data message
    max_speed: float = 0.333  # m/s, the paper's 20 m/min cap: the tracker's cap, the oracle's speed, true-peak timing
    collision_margin: float = 0.2  # m kept between the robot's footprint and obstacles by the planner
    onboard_sensing: bool = True  # the 16-sensor ring (off for the real-robot arena, as in the paper)
    policy: str = "paper"  # one of POLICIES; parameters in [policy]
    robots: int = 1  # robots in the team, each with its own start, goal, planner and mote
    share: str = "none"  # one of SHARES: what the robots tell each other
    robot_spacing: float = 2.0  # m between the team's default starts (and goals)
    depart_interval: float = 0.0  # s: robot k sets off k times this after run.start_time (its mote is on from then)
    yield_distance: float = 2.0  # m: hold while a higher-priority robot is this near ahead; 0 = never
    query_ranges: tuple[float, ...] = ()  # m, one per robot; empty = query_range for every robot

    def validate(self) -> None:
        if self.strategy not in STRATEGIES:
            raise ValueError(f"run.strategy: must be one of {', '.join(STRATEGIES)}, got {self.strategy!r}")
        if self.policy not in POLICIES:
            raise ValueError(f"run.policy: must be one of {', '.join(POLICIES)}, got {self.policy!r}")
        if not (self.query_range > 0):
            raise ValueError(f"run.query_range: must be > 0 m (or 'global'), got {self.query_range}")
        if self.seed < 0:
            raise ValueError(f"run.seed: must be >= 0, got {self.seed}")
        if isinstance(self.robots, bool) or not isinstance(self.robots, int) or not 1 <= self.robots <= 64:
            raise ValueError(f"run.robots: must be an integer in 1..64, got {self.robots!r}")
        if self.share not in SHARES:
            raise ValueError(f"run.share: must be one of {', '.join(SHARES)}, got {self.share!r}")
        if not (math.isfinite(self.robot_spacing) and self.robot_spacing > 0):
            raise ValueError(f"run.robot_spacing: must be a finite distance > 0 m, got {self.robot_spacing}")
        if not (math.isfinite(self.depart_interval) and self.depart_interval >= 0):
            raise ValueError(f"run.depart_interval: must be a finite time >= 0 s, got {self.depart_interval}")
        if not self.yield_distance >= 0:
            raise ValueError(f"run.yield_distance: must be >= 0 m, got {self.yield_distance}")
        if len(self.query_ranges) not in (0, self.robots) or not all(r > 0 for r in self.query_ranges):
            raise ValueError(f"run.query_ranges: expected [] or {self.robots} ranges > 0 m (one per robot), "
                             f"got {list(self.query_ranges)}")
        for key in ("start", "goal"):
            v = getattr(self, key)
            if len(v) not in (0, 2, 2 * self.robots):
                many = f", [x, y] or {2 * self.robots} numbers (x, y per robot)" if self.robots > 1 else " or []"
                raise ValueError(f"run.{key}: expected [x, y]{many}, got {list(v)}")
        positive = ("physics_dt", "control_dt", "onboard_period", "replan_period", "stall_timeout", "goal_tolerance", "max_speed")
        for key in positive:
            if not getattr(self, key) > 0:
                raise ValueError(f"run.{key}: must be > 0, got {getattr(self, key)}")
        if not (math.isfinite(self.robot_limit_c) and self.robot_limit_c > self.safety_threshold):
            raise ValueError(f"run.robot_limit_c: must be a finite temperature above run.safety_threshold "
                             f"({self.safety_threshold:g} degC), got {self.robot_limit_c}")
        if not math.isfinite(self.safety_threshold):
            raise ValueError(f"run.safety_threshold: must be finite, got {self.safety_threshold}")
        if self.collision_margin < 0:
            raise ValueError(f"run.collision_margin: must be >= 0 m, got {self.collision_margin}")
        if self.message_processing_time < 0:
            raise ValueError(f"run.message_processing_time: must be >= 0, got {self.message_processing_time}")
        if not 0 <= self.start_time < self.end_time:
            raise ValueError(f"run.start_time/end_time: need 0 <= start_time < end_time, got {self.start_time}, {self.end_time}")
        if self.start_time + (self.robots - 1) * self.depart_interval >= self.end_time:
            raise ValueError(f"run.depart_interval: the last robot would set off at or after run.end_time "
                             f"({self.end_time:g} s)")
        if self.control_dt < self.physics_dt:
            raise ValueError("run.control_dt: must be at least run.physics_dt")
        self.environment()  # a bad id, name, file, start or goal raises a clear error

    def environment(self):
        """The environment of ``env`` with the ``start``/``goal`` overrides applied and checked."""
        from simulation.environment import by_name, validate

        env = by_name(self.env)
        changes = {k: tuple(getattr(self, k)[:2]) for k in ("start", "goal") if getattr(self, k)}
        if changes:
            env = dataclasses.replace(env, **changes)
            try:
                validate(env)
            except ValueError as exc:
                raise ValueError(f"run: {str(exc).split(': ', 1)[-1]}") from None
        return env


def _section_types() -> dict[str, type]:
    from network.config import NetworkConfig
    from planning.oracle import OracleConfig
    from planning.planner import PlannerConfig
    from planning.policies.config import PolicyConfig
    from planning.roadmap import RoadmapConfig
    from simulation.controller import TrackingGains
    from simulation.fire.model import FireParams

    return {
        "run": RunSection,
        "network": NetworkConfig,
        "roadmap": RoadmapConfig,
        "planner": PlannerConfig,
        "controller": TrackingGains,
        "fire": FireParams,
        "oracle": OracleConfig,
        "policy": PolicyConfig,
    }


@dataclass(frozen=True)
class RunConfig:
    """Every parameter of one episode. Build with ``RunConfig.default()`` or ``from_dict``."""

    run: RunSection
    network: typing.Any
    roadmap: typing.Any
    planner: typing.Any
    controller: typing.Any
    fire: typing.Any
    oracle: typing.Any
    policy: typing.Any

    @classmethod
    def default(cls, **run_fields) -> "RunConfig":
        return cls.from_dict({"run": dict(run_fields)}, where="defaults")

    def replace(self, section: str, **fields) -> "RunConfig":
        """A copy with ``fields`` of ``section`` changed (checked like a file)."""
        d = self.to_dict()
        d[section].update(fields)
        return RunConfig.from_dict(d)

    def to_dict(self) -> dict:
        out = {}
        for f in dataclasses.fields(self):
            sec = getattr(self, f.name)
            hidden = DERIVED.get(f.name, ())
            out[f.name] = {k: _plain(v) for k, v in dataclasses.asdict(sec).items() if k not in hidden}
        return out

    @classmethod
    def from_dict(cls, d: dict, where: str = "config") -> "RunConfig":
        if not isinstance(d, dict):
            raise ValueError(f"{where}: expected tables of settings")
        types = _section_types()
        unknown = sorted(set(d) - set(types))
        if unknown:
            raise ValueError(f"{where}: unknown section [{unknown[0]}] (sections: {', '.join(types)})")
        sections = {}
        for name, t in types.items():
            values = d.get(name, {})
            for k, src in DERIVED.get(name, {}).items():
                if isinstance(values, dict) and k in values:
                    raise ValueError(f"{where}: {name}.{k}: set run.{src} instead")
            sections[name] = _build_section(t, values, f"{where}: {name}")
        run = sections["run"]
        for name, fields in DERIVED.items():
            for k, src in fields.items():
                value = getattr(run, src)
                if (name, k) == ("network", "strategy") and value not in NETWORK_STRATEGIES:
                    value = NETWORK_STRATEGIES[0]  # unused: this run has no network
                try:
                    sections[name] = dataclasses.replace(sections[name], **{k: value})
                except ValueError as exc:  # the section refuses the run's value: name the run field
                    raise ValueError(f"{where}: run.{src}: {exc}") from None
        cfg = cls(**sections)
        cfg.validate(where)
        return cfg

    def validate(self, where: str = "config") -> None:
        for f in dataclasses.fields(self):
            sec = getattr(self, f.name)
            if hasattr(sec, "validate"):
                try:
                    sec.validate()
                except ValueError as exc:
                    msg = str(exc)
                    raise ValueError(msg if msg.startswith(f.name) else f"{f.name}: {msg}") from None
        if self.run.robots > 1 and self.network.pickup:
            raise ValueError("network.pickup: one robot only (run.robots = 1)")

    def to_toml(self) -> str:
        import tomli_w

        return tomli_w.dumps(self.to_dict())

    @classmethod
    def from_toml(cls, path: str | Path) -> "RunConfig":
        return cls.from_dict(read_toml(path), where=str(path))

    def with_overrides(self, assignments: typing.Iterable[str]) -> "RunConfig":
        """Apply ``section.key=value`` strings (values parsed as TOML, else taken as strings)."""
        d = self.to_dict()
        for a in assignments:
            key, sep, raw = a.partition("=")
            section, dot, name = key.strip().partition(".")
            if not sep or not dot or not name:
                raise ValueError(f"--set {a!r}: expected section.key=value")
            if section not in d:
                raise ValueError(f"--set {a!r}: unknown section {section!r} (sections: {', '.join(d)})")
            if name in DERIVED.get(section, {}):
                raise ValueError(f"--set {a!r}: {section}.{name} follows run.{DERIVED[section][name]}; "
                                 f"set run.{DERIVED[section][name]} instead")
            if name not in d[section]:
                raise ValueError(f"--set {a!r}: unknown key {name!r} in [{section}]")
            d[section][name] = parse_value(raw.strip())
        return RunConfig.from_dict(d, where="--set")


def read_toml(path: str | Path) -> dict:
    """A TOML file as a dict; ValueError with a one-line message if unreadable or not TOML."""
    from simulation.environment import read_data

    return read_data(path, kind="TOML")


def parse_value(raw: str):
    """A command-line value: TOML syntax (``0.3``, ``[1, 2]``, ``true``, ``inf``) or a bare string."""
    if raw.lower() == "global":
        return math.inf
    try:
        return tomllib.loads(f"v = {raw}")["v"]
    except tomllib.TOMLDecodeError:
        return raw


def _plain(v):
    if isinstance(v, tuple):
        return [_plain(x) for x in v]
    return v


def _build_section(t: type, values: dict, where: str):
    if not isinstance(values, dict):
        raise ValueError(f"{where}: expected a table")
    hints = typing.get_type_hints(t)
    names = {f.name for f in dataclasses.fields(t)}
    unknown = sorted(set(values) - names)
    if unknown:
        raise ValueError(f"{where}.{unknown[0]}: unknown key")
    kw = {}
    for k, v in values.items():
        kw[k] = _coerce(v, hints[k], f"{where}.{k}")
    try:
        return t(**kw)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{where}: {exc}") from None


def _coerce(v, hint, where: str):
    """Check ``v`` against a dataclass field type; ints are accepted for floats."""
    origin = typing.get_origin(hint)
    args = typing.get_args(hint)
    if origin is typing.Union or str(origin) == "<class 'types.UnionType'>":
        errors = []
        for a in args:
            if a is type(None):
                if v is None:
                    return None
                continue
            try:
                return _coerce(v, a, where)
            except ValueError as exc:
                errors.append(str(exc))
        raise ValueError(errors[0] if errors else f"{where}: bad value {v!r}")
    if origin is tuple:
        if not isinstance(v, (list, tuple)):
            raise ValueError(f"{where}: expected a list, got {v!r}")
        inner = args[0] if args else typing.Any
        return tuple(_coerce(x, inner, where) for x in v)
    if origin is typing.Literal:
        if v not in args:
            raise ValueError(f"{where}: must be one of {', '.join(map(str, args))}, got {v!r}")
        return v
    if hint is typing.Any:
        return v
    if hint is bool:
        if not isinstance(v, bool):
            raise ValueError(f"{where}: expected true or false, got {v!r}")
        return v
    if hint is int:
        if isinstance(v, bool) or not isinstance(v, int):
            raise ValueError(f"{where}: expected an integer, got {v!r}")
        return v
    if hint is float:
        if isinstance(v, str) and v.lower() in ("inf", "global", "infinity"):
            return math.inf  # JSON results write infinity as "inf"
        if isinstance(v, bool) or not isinstance(v, (int, float)) or math.isnan(v):
            raise ValueError(f"{where}: expected a number, got {v!r}")
        return float(v)
    if hint is str:
        if isinstance(v, (int, float)) and not isinstance(v, bool) and where.endswith("run.env"):
            return str(v)  # env = 3 in a file means environment "3"
        if not isinstance(v, str):
            raise ValueError(f"{where}: expected a string, got {v!r}")
        return v
    return v
