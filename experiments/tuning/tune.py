"""Tuning the tracking controller's gains in physics: drive the MuJoCo robot over reference paths,
score each drive, search the gains with ``scipy.optimize.differential_evolution``.

Method, and why. One score evaluation drives the robot over every path of a suite in MuJoCo
(about 5 s of CPU for the full suite), so a run affords a few hundred evaluations. The score
is not smooth in the gains: turn-in-place switches on at a threshold, corridor and contact
penalties are steps, corner cutting jumps when the lookahead crosses a vertex, and the physics
adds small noise-like ripples, so gradients (finite differences) are useless and local simplex
searches (Nelder-Mead, Powell) stall on plateaus and run one evaluation after another.
Differential evolution is gradient-free, global, takes ``GAIN_BOUNDS`` as its box directly, and
evaluates a whole generation at once, which is what makes the Dask workers useful. The start
gains are put in the initial population (the rest is a Latin hypercube sample), and DE keeps a
member only when its trial is better, so the result is never worse than the start. ``budget``
is the number of score evaluations: population ``P = max(5, min(2 * d, budget // 8))`` for
``d`` tuned gains, and ``budget // P - 1`` generations after the initial one; no polishing
(``polish=False``: L-BFGS-B's finite differences would spend evaluations on ripples).

Tuned gains: all but ``max_speed`` (the run's speed cap ``run.max_speed``, the paper's 20 m/min,
not a gain: a tuner rewarded for time would only push it to the bound) and ``done_distance`` (it
trades position at the end for time by definition), which keep the start values. The drives use
the run's own settings (``RunSection()``): physics and control steps, the speed cap and the
planner's collision margin. Candidates are rounded to 3 decimals before they are
driven, so the written file holds exactly the gains that were scored.

Score of one drive (lower is better; ``ScoreWeights`` holds the weights)::

    rms_cte * RMS cross-track error / 0.05 m
  + max_cte * max cross-track error / CORRIDOR_M
  + time    * (arrival time / (length / run.max_speed) - 1)      excess over the cap speed
  + heading * |heading error at the end| (rad, vs the last segment)
  + effort  * RMS of (wheel torque / torque limit) over the control steps
  + saturation * fraction of control steps with a wheel at its torque or speed limit
  + PENALTY (+ its share)  for any robot-obstacle contact, for leaving the corridor
    (max cross-track error > CORRIDOR_M = the planner's collision margin (run.collision_margin,
    0.2 m), beyond which the
    footprint may leave the space the planner checked), for not arriving in
    2 x ideal time + 20 s (plus PENALTY x the fraction of the path left), for tipping over;
    10 x PENALTY when MuJoCo reports an instability.

The suite's score is the mean over its paths. Units: m, s, rad.
"""
from __future__ import annotations

import dataclasses
import math
import sys
from dataclasses import dataclass, field

import numpy as np

from experiments.config import DERIVED, RunSection
from experiments.tuning.reference_paths import RefPath
from simulation.controller import GAIN_BOUNDS, TrackingGains
from simulation.polyline import Polyline

#: Gains the search changes (the others keep the start values; see the module docstring).
TUNED = ("max_omega", "max_wheel_accel", "lookahead_min", "lookahead_time", "lookahead_max",
         "decel", "corner_slowdown", "heading_gain", "turn_in_place_angle")
#: The run's settings the drives use (physics and control steps, speed cap, collision margin).
RUN = RunSection()
REF_SPEED = RUN.max_speed  # m/s: the ideal time is length / REF_SPEED, and the drives' speed cap
CTE_SCALE_M = 0.05
CORRIDOR_M = RUN.collision_margin
PENALTY = 100.0
DECIMALS = 3


@dataclass(frozen=True)
class ScoreWeights:
    """Weights of the per-drive score terms (see the module docstring), dimensionless."""

    rms_cte: float = 1.0
    max_cte: float = 0.5
    time: float = 5.0
    heading: float = 0.5
    effort: float = 2.0
    saturation: float = 2.0


# ----------------------------------------------------------------- one drive

_WORLDS: dict = {}  # per process: one RobotWorld per environment, reset before every drive


def _world(env):
    from simulation.world import RobotWorld

    w = _WORLDS.get(env)
    if w is None:
        if len(_WORLDS) >= 16:
            _WORLDS.clear()
        w = _WORLDS[env] = RobotWorld(env, timestep=RUN.physics_dt)
    w.reset()
    return w


class _Recorder:
    """A RobotWorld seen through ``drive_path``, recording wheel torques after every control
    step and whether a commanded wheel speed was beyond the actuator range."""

    def __init__(self, world):
        import mujoco

        self._w = world
        m = world.physics.model.ptr
        self._act = np.array([mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, f"pioneer3dx/{n}")
                              for n in ("left_wheel_vel", "right_wheel_vel")])
        self._fmax = np.abs(m.actuator_forcerange[self._act]).max(axis=1)
        self._cmax = np.abs(m.actuator_ctrlrange[self._act]).max(axis=1)
        self._data = world.physics.data.ptr
        self.force, self.clipped = [], []
        self._clip = False

    def __getattr__(self, name):
        return getattr(self._w, name)

    def set_wheel_speeds(self, left, right):
        self._clip = bool((np.abs((left, right)) > self._cmax).any())
        self._w.set_wheel_speeds(left, right)

    def step(self, n=1):
        self._w.step(n)
        self.force.append(self._data.actuator_force[self._act] / self._fmax)
        self.clipped.append(self._clip)


def drive(ref: RefPath, gains: TrackingGains, trace: bool = False) -> dict:
    """Drive ``ref`` with ``gains`` in MuJoCo; the metrics of the drive (see ``score``).

    trace: also return ``s`` and ``cte`` (arc length, cross-track error along the drive, m)
    and the trajectory ``x``, ``y`` (m), for plots.
    """
    from simulation.controller import PathTracker, drive_path
    from simulation.world import PhysicsInstability

    world = _Recorder(_world(ref.env))
    gains = dataclasses.replace(gains, max_speed=REF_SPEED)  # the run's cap, as in an episode
    tracker = PathTracker(gains, world.wheel_radius, world.wheel_separation)
    t_ideal = ref.length / REF_SPEED
    m = {"path": ref.name, "length": ref.length, "t_ideal": t_ideal, "unstable": ""}
    try:
        out = drive_path(world, tracker, ref.points, control_dt=RUN.control_dt, max_time=2 * t_ideal + 20.0)
    except PhysicsInstability as exc:
        m.update(unstable=str(exc), arrived=False, time=math.nan)
        return m
    xy = np.column_stack([out["x"], out["y"]])
    _, s, cte = Polyline(ref.points).project(xy)
    last = ref.points[-1] - ref.points[-2]
    force = np.asarray(world.force).reshape(-1, 2)
    m.update(
        arrived=bool(out["arrived"]),
        time=float(out["time"]),
        progress=float(s.max() / ref.length) if len(s) else 0.0,
        rms_cte=float(np.sqrt(np.mean(cte**2))),
        max_cte=float(cte.max()),
        heading_error=abs(math.atan2(math.sin(out["yaw"][-1] - math.atan2(last[1], last[0])),
                                     math.cos(out["yaw"][-1] - math.atan2(last[1], last[0])))),
        effort=float(np.sqrt(np.mean(force**2))) if len(force) else 0.0,
        saturation=float(np.mean((np.abs(force) >= 0.99).any(axis=1) | np.asarray(world.clipped)))
        if len(force) else 0.0,
        contact_fraction=out["contact_steps"] / max(len(force), 1),
        tipped=bool(out["tipped"]),
    )
    if trace:
        m.update(s=s, cte=cte, x=out["x"], y=out["y"])
    return m


def score(m: dict, weights: ScoreWeights = ScoreWeights()) -> float:
    """The score of one drive's metrics (lower is better; module docstring)."""
    if m["unstable"]:
        return 10 * PENALTY
    w = weights
    total = (w.rms_cte * m["rms_cte"] / CTE_SCALE_M + w.max_cte * m["max_cte"] / CORRIDOR_M
             + w.time * max(0.0, m["time"] / m["t_ideal"] - 1.0) + w.heading * m["heading_error"]
             + w.effort * m["effort"] + w.saturation * m["saturation"])
    if m["contact_fraction"] > 0:
        total += PENALTY * (1.0 + m["contact_fraction"])
    if m["max_cte"] > CORRIDOR_M:
        total += PENALTY + 10.0 * (m["max_cte"] - CORRIDOR_M) / CORRIDOR_M
    if not m["arrived"]:
        total += PENALTY * (2.0 - m["progress"])
    if m["tipped"]:
        total += PENALTY
    return float(total)


def drive_scored(gains: dict, ref: RefPath, weights: ScoreWeights, trace: bool = False) -> dict:
    """``drive`` plus its ``score`` (a Dask task: plain dict of gains in, metrics dict out)."""
    m = drive(ref, TrackingGains.from_dict(gains), trace)
    m["score"] = score(m, weights)
    return m


# ----------------------------------------------------------------- evaluation

class Evaluator:
    """Scores gain sets over ``paths``: through a Dask ``client`` (one task per gain set and
    path), or in this process when ``client`` is None."""

    def __init__(self, paths: list[RefPath], weights: ScoreWeights = ScoreWeights(), client=None):
        self.paths, self.weights, self.client = list(paths), weights, client
        self._refs = client.scatter(self.paths, broadcast=True) if client is not None else self.paths

    def run(self, gain_sets: list[TrackingGains], trace: bool = False, done=None) -> list[list[dict]]:
        """Per gain set, the metrics of every path (in path order); ``done(i, metrics)`` is
        called as gain set ``i`` finishes (for progress)."""
        n = len(self.paths)
        out = [[None] * n for _ in gain_sets]
        left = [n] * len(gain_sets)
        if self.client is None:
            for i, g in enumerate(gain_sets):
                for j, ref in enumerate(self._refs):
                    out[i][j] = drive_scored(g.to_dict(), ref, self.weights, trace)
                if done:
                    done(i, out[i])
            return out
        from distributed import as_completed

        where, futures = {}, []
        for i, g in enumerate(gain_sets):
            for j, ref in enumerate(self._refs):
                f = self.client.submit(drive_scored, g.to_dict(), ref, self.weights, trace, pure=False)
                where[f.key] = (i, j)
                futures.append(f)
        for f in as_completed(futures):
            i, j = where[f.key]
            out[i][j] = f.result()
            left[i] -= 1
            if left[i] == 0 and done:
                done(i, out[i])
        return out


def total(metrics: list[dict]) -> float:
    """The suite's score: the mean of the paths' scores."""
    return float(np.mean([m["score"] for m in metrics]))


# ----------------------------------------------------------------- search

def encode(g: TrackingGains, names=TUNED) -> np.ndarray:
    return np.array([getattr(g, n) for n in names], float)


def decode(x, start: TrackingGains, names=TUNED) -> TrackingGains:
    """Gains from a search vector: tuned gains from ``x`` (clipped to ``GAIN_BOUNDS``, rounded
    to ``DECIMALS``; ``lookahead_max`` raised to ``lookahead_min`` if below), others from start."""
    d = start.to_dict()
    for n, v in zip(names, x):
        lo, hi = GAIN_BOUNDS[n]
        d[n] = float(np.clip(round(float(v), DECIMALS), math.ceil(lo * 10**DECIMALS) / 10**DECIMALS,
                             math.floor(hi * 10**DECIMALS) / 10**DECIMALS))
    if "lookahead_max" in names:
        d["lookahead_max"] = max(d["lookahead_max"], d["lookahead_min"])
    return TrackingGains.from_dict(d)


def plan_budget(budget: int, dims: int = len(TUNED)) -> tuple[int, int]:
    """(population, generations after the initial one) for ``budget`` evaluations."""
    if budget < 10:
        raise ValueError(f"--budget: need at least 10 score evaluations (2 generations of 5), got {budget}")
    pop = max(5, min(2 * dims, budget // 8))
    return pop, budget // pop - 1


@dataclass
class TuneResult:
    """best: tuned gains; best_score; history: (gains, suite score) per evaluation in order;
    population, generations: the DE plan; evaluations: how many were run."""

    best: TrackingGains
    best_score: float
    start_score: float
    history: list = field(repr=False)
    population: int
    generations: int

    @property
    def evaluations(self) -> int:
        return len(self.history)


def tune(evaluator: Evaluator, budget: int, start: TrackingGains = TrackingGains(), seed: int = 0,
         progress: bool = True) -> TuneResult:
    """Differential evolution over ``TUNED`` within ``GAIN_BOUNDS``, from ``start``, spending at
    most ``budget`` score evaluations; same seed (and suite, start), same result."""
    from scipy.optimize import differential_evolution
    from scipy.stats import qmc
    from tqdm import tqdm

    pop, gens = plan_budget(budget)
    bounds = np.array([GAIN_BOUNDS[n] for n in TUNED], float)
    rng = np.random.default_rng(seed)
    init = qmc.scale(qmc.LatinHypercube(d=len(TUNED), rng=rng).random(pop), bounds[:, 0], bounds[:, 1])
    init[0] = np.clip(encode(start), bounds[:, 0], bounds[:, 1])
    history: list[tuple[TrackingGains, float]] = []
    bar = tqdm(total=pop * (gens + 1), desc="tune", unit="eval", file=sys.stderr, disable=not progress)
    best = [math.inf]

    def mapper(_func, xs):
        gains = [decode(x, start) for x in xs]

        def done(i, metrics):
            best[0] = min(best[0], total(metrics))
            bar.update(1)
            bar.set_postfix(best=f"{best[0]:.4f}")

        scores = [total(ms) for ms in evaluator.run(gains, done=done)]
        history.extend(zip(gains, scores))
        return scores

    try:
        differential_evolution(lambda x: 0.0, bounds, maxiter=gens, init=init, rng=rng, polish=False,
                               tol=0.0, atol=0.0, updating="deferred", workers=mapper)
    finally:
        bar.close()
    k = int(np.argmin([s for _, s in history]))
    return TuneResult(history[k][0], history[k][1], history[0][1], history, pop, gens)


# ----------------------------------------------------------------- output

def gains_dict(gains: TrackingGains) -> dict:
    """The gains a ``[controller]`` table holds: all but those set from ``[run]`` (``DERIVED``)."""
    return {k: v for k, v in gains.to_dict().items() if k not in DERIVED["controller"]}


def gains_toml(gains: TrackingGains, header: list[str]) -> str:
    """A ``[controller]`` table of ``gains`` under ``#`` comment lines ``header`` (the format
    ``firenav run --controller FILE`` reads)."""
    import tomli_w

    lines = "".join(f"# {h}\n" for h in header)
    return lines + tomli_w.dumps({"controller": gains_dict(gains)})


def load_gains(path) -> TrackingGains:
    """Gains from a TOML file (a ``[controller]`` table or top-level keys); ValueError naming
    the file and the bad key (a field set from ``[run]`` is one)."""
    from experiments.config import read_toml

    d = read_toml(path)
    d = d.get("controller", d)
    for k, src in DERIVED["controller"].items():
        if isinstance(d, dict) and k in d:
            raise ValueError(f"{path}: controller.{k}: not a gain, set run.{src} instead")
    try:
        return TrackingGains.from_dict(d)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{path}: {exc}") from None


_COLUMNS = (("score", "score", "{:.3f}"), ("rms_cte", "RMS cte (cm)", "{:.1f}"),
            ("max_cte", "max cte (cm)", "{:.1f}"), ("time_ratio", "time / ideal", "{:.3f}"),
            ("heading_error", "end heading (deg)", "{:.1f}"), ("effort", "RMS torque / limit", "{:.3f}"),
            ("saturation", "saturated", "{:.1%}"), ("contact_fraction", "contact", "{:.1%}"))


def _cell(m: dict, key: str, fmt: str) -> str:
    if m.get("unstable"):
        return "unstable" if key == "score" else "-"
    if key == "time_ratio":
        v = m["time"] / m["t_ideal"]
    else:
        v = m[key]
    if key in ("rms_cte", "max_cte"):
        v *= 100.0
    if key == "heading_error":
        v = math.degrees(v)
    s = fmt.format(v)
    return s + ("" if m.get("arrived", True) or key != "time_ratio" else " (not arrived)")


def table(before: list[dict], after: list[dict]) -> str:
    """Markdown table: per path, every metric for the start gains and the tuned gains."""
    head = "| path | gains | " + " | ".join(c[1] for c in _COLUMNS) + " |"
    rule = "|" + "---|" * (len(_COLUMNS) + 2)
    rows = [head, rule]
    for b, a in zip(before, after):
        for label, m in (("start", b), ("tuned", a)):
            rows.append(f"| {m['path'] if label == 'start' else ''} | {label} | "
                        + " | ".join(_cell(m, k, f) for k, _, f in _COLUMNS) + " |")
    rows.append(f"| **mean** | start | {total(before):.3f} |" + " |" * (len(_COLUMNS) - 1))
    rows.append(f"| | tuned | {total(after):.3f} |" + " |" * (len(_COLUMNS) - 1))
    return "\n".join(rows) + "\n"


def plot(paths: list[RefPath], before: list[dict], after: list[dict], out) -> None:
    """PNG: per path, the driven trajectories (left) and the cross-track error along the path
    (right) for the start and the tuned gains. ``before``/``after`` need ``trace=True``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = len(paths)
    fig, axes = plt.subplots(n, 2, figsize=(10, 2.4 * n), squeeze=False,
                             gridspec_kw={"width_ratios": (1, 2)})
    for (ax_xy, ax_e), ref, b, a in zip(axes, paths, before, after):
        ax_xy.plot(*ref.points.T, color="0.6", lw=3, label="path")
        for m, label, c in ((b, "start", "tab:red"), (a, "tuned", "tab:blue")):
            if "x" in m:
                ax_xy.plot(m["x"], m["y"], color=c, lw=1, label=label)
                ax_e.plot(m["s"], 100 * m["cte"], color=c, lw=1,
                          label=f"{label}: score {m['score']:.3f}")
        ax_xy.set_aspect("equal", adjustable="datalim")
        ax_xy.set_title(ref.name, fontsize=9)
        ax_xy.tick_params(labelsize=7)
        ax_e.axhline(100 * CORRIDOR_M, color="0.4", ls="--", lw=0.8)
        ax_e.set_ylabel("cross-track (cm)", fontsize=8)
        ax_e.tick_params(labelsize=7)
        ax_e.legend(fontsize=7, loc="upper right")
    axes[-1, 1].set_xlabel("arc length along the path (m)", fontsize=8)
    axes[0, 0].legend(fontsize=7)
    fig.suptitle("tracking error: start vs tuned gains (dashed: corridor)", fontsize=10)
    fig.tight_layout()
    fig.savefig(out, dpi=90)
    plt.close(fig)
