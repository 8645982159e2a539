"""Environments as plain data: arena bounds, solid obstacles, fuel beds, start, goal, motes.

Units: metres, degrees Celsius; world frame x east, y north, z up.

The paper's set is ``generate(0) .. generate(9)``; any non-negative id is a valid,
deterministic environment (SPEC section 4). ``real_robot_arena()`` is the paper's 2 m x 3 m
real-robot test (SPEC section 2). Environments round-trip through TOML or JSON
(``save`` / ``load``) and ``validate`` rejects bad ones with a one-line ``ValueError``.
"""
from __future__ import annotations

import dataclasses
import json
import math
import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from simulation.files import write_atomic

#: Salt mixed with the environment id so environment streams differ from every other stream.
ENV_SEED_SALT = 0x5EED_F1E0

PAPER_ENV_IDS = tuple(range(10))
ARENA_SIZE_M = 100.0
START_XY = (10.0, 10.0)
GOAL_XY = (90.0, 90.0)
IGNITION_XY = (50.0, 50.0)
N_FUEL_BEDS = 10
FUEL_SIDE_MEAN_M = 20.0
FUEL_SIDE_VAR_M2 = 5.0  # the paper's N(mu=20, sigma^2=5)
FUEL_SIDE_MIN_M = 2.0
OBSTACLE_COUNT_RANGE = (6, 12)
OBSTACLE_SIDE_RANGE_M = (1.0, 6.0)
OBSTACLE_HEIGHT_M = 1.0
#: Free radius kept around start, goal and ignition point (m): robot footprint plus room to turn.
CLEARANCE_M = 3.0
#: Minimum gap between two obstacles (m), so the robot (0.38 m wide plus margin) can pass.
OBSTACLE_GAP_M = 1.5


@dataclass(frozen=True)
class Box:
    """A solid axis-aligned box obstacle standing on the floor.

    cx, cy: centre (m); sx, sy: full side lengths (m); height (m).
    """

    cx: float
    cy: float
    sx: float
    sy: float
    height: float = OBSTACLE_HEIGHT_M

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """(xmin, ymin, xmax, ymax) in m."""
        return (self.cx - self.sx / 2, self.cy - self.sy / 2, self.cx + self.sx / 2, self.cy + self.sy / 2)

    def distance_to(self, x: float, y: float) -> float:
        """Euclidean distance (m) from point (x, y) to the box footprint, 0 inside."""
        dx = max(abs(x - self.cx) - self.sx / 2, 0.0)
        dy = max(abs(y - self.cy) - self.sy / 2, 0.0)
        return math.hypot(dx, dy)


@dataclass(frozen=True)
class Rect:
    """A flat axis-aligned rectangle on the floor (fuel bed or hot zone): centre and sides (m)."""

    cx: float
    cy: float
    sx: float
    sy: float

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        return (self.cx - self.sx / 2, self.cy - self.sy / 2, self.cx + self.sx / 2, self.cy + self.sy / 2)

    def contains(self, x, y):
        """True where (x, y) lies inside (arrays broadcast)."""
        x0, y0, x1, y1 = self.bounds
        return (np.asarray(x) >= x0) & (np.asarray(x) <= x1) & (np.asarray(y) >= y0) & (np.asarray(y) <= y1)


@dataclass(frozen=True)
class Environment:
    """One world the robot navigates.

    bounds: (xmin, ymin, xmax, ymax) of the walled arena (m). Walls stand just outside.
    obstacles: solid boxes (do not burn). fuel_beds: combustible floor patches (drivable).
    hot_zones: fixed-temperature patches used instead of a spreading fire (real-robot arena).
    motes: positions (m) of the deployed sensor motes.
    """

    name: str
    bounds: tuple[float, float, float, float]
    start: tuple[float, float]
    goal: tuple[float, float]
    ignition: tuple[float, float]
    obstacles: tuple[Box, ...] = ()
    fuel_beds: tuple[Rect, ...] = ()
    hot_zones: tuple[Rect, ...] = ()
    hot_zone_temperature_c: float = 300.0
    motes: tuple[tuple[float, float], ...] = ()
    env_id: int | None = None
    wall_thickness: float = 0.5
    wall_height: float = 1.0

    @property
    def width(self) -> float:
        return self.bounds[2] - self.bounds[0]

    @property
    def depth(self) -> float:
        return self.bounds[3] - self.bounds[1]

    @property
    def start_yaw(self) -> float:
        """Heading (rad) of the start pose: facing the goal."""
        return math.atan2(self.goal[1] - self.start[1], self.goal[0] - self.start[0])

    def mote_array(self) -> np.ndarray:
        """Mote positions as a (M, 2) float array (m)."""
        return np.asarray(self.motes, dtype=float).reshape(-1, 2)

    def to_dict(self) -> dict:
        d = dataclasses.asdict(self)
        d["motes"] = [list(m) for m in self.motes]
        if d["env_id"] is None:
            del d["env_id"]
        return d

    @classmethod
    def from_dict(cls, d: dict, where: str = "environment") -> "Environment":
        """Build from a plain dict (as read from TOML/JSON); raises ValueError naming the field."""
        if not isinstance(d, dict):
            raise ValueError(f"{where}: expected a table of environment fields")
        known = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(d) - known)
        if unknown:
            raise ValueError(f"{where}: unknown field {unknown[0]!r}")
        missing = [k for k in ("name", "bounds", "start", "goal", "ignition") if k not in d]
        if missing:
            raise ValueError(f"{where}: missing field {missing[0]!r}")
        try:
            kw = dict(d)
            kw["bounds"] = _floats(d["bounds"], 4, f"{where}.bounds")
            for k in ("start", "goal", "ignition"):
                kw[k] = _floats(d[k], 2, f"{where}.{k}")
            kw["obstacles"] = tuple(_record(Box, o, f"{where}.obstacles[{i}]") for i, o in enumerate(d.get("obstacles", ())))
            kw["fuel_beds"] = tuple(_record(Rect, o, f"{where}.fuel_beds[{i}]") for i, o in enumerate(d.get("fuel_beds", ())))
            kw["hot_zones"] = tuple(_record(Rect, o, f"{where}.hot_zones[{i}]") for i, o in enumerate(d.get("hot_zones", ())))
            kw["motes"] = tuple(_floats(m, 2, f"{where}.motes[{i}]") for i, m in enumerate(d.get("motes", ())))
            for k in ("hot_zone_temperature_c", "wall_thickness", "wall_height"):
                if k in d:
                    kw[k] = _number(d[k], f"{where}.{k}")
            if "env_id" in d and (not isinstance(d["env_id"], int) or isinstance(d["env_id"], bool)):
                raise ValueError(f"{where}.env_id: expected an integer")
            if not isinstance(d["name"], str):
                raise ValueError(f"{where}.name: expected a string")
        except TypeError as exc:  # e.g. a list where a table is expected
            raise ValueError(f"{where}: {exc}") from None
        env = cls(**kw)
        validate(env)
        return env


def _number(v, where: str) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise ValueError(f"{where}: expected a finite number, got {v!r}")
    return float(v)


def _floats(v, n: int, where: str) -> tuple[float, ...]:
    if not isinstance(v, (list, tuple)) or len(v) != n:
        raise ValueError(f"{where}: expected a list of {n} numbers, got {v!r}")
    return tuple(_number(x, where) for x in v)


def _record(cls, v, where: str):
    if not isinstance(v, dict):
        raise ValueError(f"{where}: expected a table")
    names = [f.name for f in dataclasses.fields(cls)]
    unknown = sorted(set(v) - set(names))
    if unknown:
        raise ValueError(f"{where}: unknown field {unknown[0]!r}")
    kw = {k: _number(x, f"{where}.{k}") for k, x in v.items()}
    try:
        return cls(**kw)
    except TypeError:
        missing = [n for n in names if n not in v and n != "height"]
        raise ValueError(f"{where}: missing field {missing[0]!r}") from None


def grid_motes(bounds=(0.0, 0.0, ARENA_SIZE_M, ARENA_SIZE_M), n: int = 11) -> tuple[tuple[float, float], ...]:
    """The paper's n x n uniform mote grid spanning ``bounds`` (10 m apart for 11 x 11 over 100 m)."""
    xs = np.linspace(bounds[0], bounds[2], n)
    ys = np.linspace(bounds[1], bounds[3], n)
    return tuple((float(x), float(y)) for y in ys for x in xs)


def generate(env_id: int) -> Environment:
    """The paper-style 100 m environment number ``env_id`` (deterministic, any id >= 0).

    Fuel beds: 10 rectangles, sides ~ N(20, 5) m clipped to >= 2 m, placed uniformly inside the
    arena. Obstacles: 6..12 boxes with sides uniform in [1, 6] m, kept 3 m clear of start, goal
    and ignition point and 1.5 m apart from each other (SPEC section 4).
    """
    if isinstance(env_id, bool) or not isinstance(env_id, (int, np.integer)) or env_id < 0:
        raise ValueError(f"environment id must be a non-negative integer, got {env_id!r}")
    env_id = int(env_id)
    rng = np.random.default_rng(np.random.SeedSequence([ENV_SEED_SALT, env_id]))
    L = ARENA_SIZE_M
    beds = []
    for _ in range(N_FUEL_BEDS):
        sx, sy = np.maximum(rng.normal(FUEL_SIDE_MEAN_M, math.sqrt(FUEL_SIDE_VAR_M2), 2), FUEL_SIDE_MIN_M)
        cx = rng.uniform(sx / 2, L - sx / 2)
        cy = rng.uniform(sy / 2, L - sy / 2)
        beds.append(Rect(round(float(cx), 3), round(float(cy), 3), round(float(sx), 3), round(float(sy), 3)))
    keep_clear = (START_XY, GOAL_XY, IGNITION_XY)
    n_obs = int(rng.integers(OBSTACLE_COUNT_RANGE[0], OBSTACLE_COUNT_RANGE[1] + 1))
    obstacles: list[Box] = []
    attempts = 0
    while len(obstacles) < n_obs and attempts < 10_000:
        attempts += 1
        sx, sy = rng.uniform(*OBSTACLE_SIDE_RANGE_M, 2)
        cx = rng.uniform(5.0 + sx / 2, L - 5.0 - sx / 2)
        cy = rng.uniform(5.0 + sy / 2, L - 5.0 - sy / 2)
        box = Box(round(float(cx), 3), round(float(cy), 3), round(float(sx), 3), round(float(sy), 3))
        if any(box.distance_to(*p) < CLEARANCE_M for p in keep_clear):
            continue
        if any(_box_gap(box, o) < OBSTACLE_GAP_M for o in obstacles):
            continue
        obstacles.append(box)
    env = Environment(
        name=f"paper-{env_id}",
        env_id=env_id,
        bounds=(0.0, 0.0, L, L),
        start=START_XY,
        goal=GOAL_XY,
        ignition=IGNITION_XY,
        obstacles=tuple(obstacles),
        fuel_beds=tuple(beds),
        motes=grid_motes(),
    )
    validate(env)
    return env


def _box_gap(a: Box, b: Box) -> float:
    """Distance (m) between the footprints of two axis-aligned boxes (0 when they overlap)."""
    dx = max(abs(a.cx - b.cx) - (a.sx + b.sx) / 2, 0.0)
    dy = max(abs(a.cy - b.cy) - (a.sy + b.sy) / 2, 0.0)
    return math.hypot(dx, dy)


def real_robot_arena() -> Environment:
    """The paper's real-robot test (section 6.3, SPEC section 2).

    A 2 m x 3 m test area with start (0, 0) and goal (0, 3); the walls stand 0.4 m beyond the
    start and goal lines so the 0.455 m robot fits there (bounds x in [-1, 1], y in [-0.4, 3.4]).
    Danger: the 1 m x 1 m square centred at (0.5, 1.5), held at 300 degC. Seven motes: four on
    the square's corners, three along the safe (west) side.
    """
    square = Rect(0.5, 1.5, 1.0, 1.0)
    motes = ((0.0, 1.0), (1.0, 1.0), (0.0, 2.0), (1.0, 2.0), (-0.7, 0.3), (-0.7, 1.5), (-0.7, 2.7))
    env = Environment(
        name="real-robot-arena",
        bounds=(-1.0, -0.4, 1.0, 3.4),
        start=(0.0, 0.0),
        goal=(0.0, 3.0),
        ignition=(0.5, 1.5),
        hot_zones=(square,),
        motes=motes,
        wall_thickness=0.05,
        wall_height=0.3,
    )
    validate(env)
    return env


#: Named scenarios besides the numbered paper-style environments.
SCENARIOS = {"real-robot-arena": real_robot_arena}


def by_name(name: str | int) -> Environment:
    """An environment by id (``3`` or ``"3"``), scenario name (``"real-robot-arena"``) or the
    path of an environment file (``*.toml`` / ``*.json``)."""
    if isinstance(name, str) and name in SCENARIOS:
        return SCENARIOS[name]()
    if isinstance(name, str) and name.endswith((".toml", ".json")):
        return load(name)
    if isinstance(name, str):
        if not name.strip().isdigit():
            raise ValueError(
                f"environment must be a non-negative integer, one of {sorted(SCENARIOS)} "
                f"or a .toml/.json file, got {name!r}"
            )
        name = int(name)
    return generate(name)


def validate(env: Environment, robot_radius: float | None = None) -> None:
    """Raise ValueError (one line, naming the field) unless ``env`` is usable; start and goal
    must leave room for the robot's footprint (``robot_radius``, m; default the Pioneer's)."""
    if robot_radius is None:
        from simulation.world import footprint_radius

        robot_radius = footprint_radius()
    x0, y0, x1, y1 = env.bounds
    if not (x1 > x0 and y1 > y0):
        raise ValueError(f"{env.name}: bounds must have xmax > xmin and ymax > ymin, got {env.bounds}")

    def inside(p, margin=0.0):
        return x0 + margin <= p[0] <= x1 - margin and y0 + margin <= p[1] <= y1 - margin

    for key in ("start", "goal"):
        p = getattr(env, key)
        if not inside(p, robot_radius):
            raise ValueError(f"{env.name}: {key} {p} is outside the arena {env.bounds}")
        for i, o in enumerate(env.obstacles):
            if o.distance_to(*p) < robot_radius:
                raise ValueError(f"{env.name}: {key} {p} is inside obstacle {i}")
    if not inside(env.ignition):
        raise ValueError(f"{env.name}: ignition {env.ignition} is outside the arena")
    for kind in ("obstacles", "fuel_beds", "hot_zones"):
        for i, r in enumerate(getattr(env, kind)):
            if not (r.sx > 0 and r.sy > 0):
                raise ValueError(f"{env.name}: {kind}[{i}] must have positive sides, got {r.sx} x {r.sy}")
            if isinstance(r, Box) and not r.height > 0:
                raise ValueError(f"{env.name}: {kind}[{i}] must have positive height")
    if not env.motes:
        raise ValueError(f"{env.name}: the mote list is empty")
    for i, m in enumerate(env.motes):
        if not inside(m):
            raise ValueError(f"{env.name}: mote {i} at {m} is outside the arena")
    if not env.wall_thickness > 0 or not env.wall_height > 0:
        raise ValueError(f"{env.name}: wall thickness and height must be positive")


def save(env: Environment, path: str | Path) -> None:
    """Write ``env`` as TOML (``.toml``) or JSON (anything else), atomically."""
    path = Path(path)
    data = env.to_dict()
    if path.suffix == ".toml":
        import tomli_w

        text = tomli_w.dumps(data)
    else:
        text = json.dumps(data, indent=2)
    write_atomic(path, text)


def read_data(path: str | Path, kind: str | None = None) -> dict:
    """A TOML or JSON file as a dict (``kind`` "TOML"/"JSON", by default from the suffix);
    ValueError with a one-line message if it cannot be read or parsed."""
    path = Path(path)
    kind = kind or ("TOML" if path.suffix == ".toml" else "JSON")
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise ValueError(f"{path}: cannot read ({exc.strerror})") from None
    try:
        text = raw.decode("utf-8")
        return tomllib.loads(text) if kind == "TOML" else json.loads(text)
    except (UnicodeDecodeError, tomllib.TOMLDecodeError, json.JSONDecodeError) as exc:
        raise ValueError(f"{path}: not valid {kind} ({exc})") from None


def load(path: str | Path) -> Environment:
    """Read an environment file (TOML or JSON by suffix); ValueError with a clear message if bad."""
    return Environment.from_dict(read_data(path), where=str(path))
