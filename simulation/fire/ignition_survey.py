"""Does every environment's fire take hold? Burning area over many environment ids.

``survey(ids, cell, times)`` runs the fire model (no sensor frames: only the spread is needed)
on ``generate(id)`` for each id and reports, per time t (s): quantiles of the burning area (m2,
cells flaming at t), quantiles of the burnt area (m2, ignited at or before t), the ids whose
fire is out at t (nothing flaming) and the ids whose fire has not spread beyond the burner;
and which fuel draw each fire took hold on (model docstring, point 5). Target: no fire out.

The default grid is the model's 0.5 m: its spread is grid-dependent (flame contact acts per
neighbouring cell), so a coarser grid would survey other fires (at 1 m, half of environments
0..9 go out on their first draw; at 2 m the 1 m burner disc holds no cell centre). Only the
spread is run, to the last time asked, with no sensor frames in between.
"""
from __future__ import annotations

import argparse
import dataclasses
import math
import sys
import time as _time

import numpy as np

from simulation.environment import generate
from simulation.fire.model import FireParams, simulate

QUANTILES = (0.0, 0.05, 0.25, 0.5, 0.75, 0.95, 1.0)


def fire_state(env, params: FireParams, times, seed: int = 0) -> dict:
    """Burning and burnt area (m2) and spread beyond the burner at each of ``times`` (s), and the
    fuel draw that took hold (key "draw"). ValueError if no fuel draw's fire takes hold."""
    t_end = max(times)
    p = dataclasses.replace(params, duration=float(t_end), frame_interval=float(t_end))
    run = simulate(env, p, seed, progress=False)
    area = p.cell**2
    first = run.t_ignite == 0.0
    out = {}
    for t in times:
        burning = (run.t_ignite <= t) & (t < run.t_burnout)
        burnt = run.t_ignite <= t
        out[float(t)] = dict(burning_m2=float(burning.sum() * area), burnt_m2=float(burnt.sum() * area),
                             spread=bool((burnt & ~first).any()))
    out["draw"] = int(run.draw)
    return out


def survey(ids, cell: float = FireParams().cell, times=(400.0, 800.0), params: FireParams | None = None,
           seed: int = 0) -> dict:
    """Per time t: burning/burnt area quantiles (m2), died ids (nothing flaming at t, or no fire
    that takes hold at all: ``failed``), ids that never spread beyond the burner; the ids
    redrawn ({id: draw}) and the wall time (s)."""
    ids = [int(i) for i in ids]
    times = [float(t) for t in times]
    if not ids:
        raise ValueError("ignition survey: no environment ids")
    if not times or not all(math.isfinite(t) and t > 0 for t in times):
        raise ValueError(f"ignition survey: times must be positive numbers of seconds, got {times}")
    p = dataclasses.replace(params or FireParams(), cell=float(cell))
    envs = {i: generate(i) for i in ids}
    t0 = _time.perf_counter()
    states, failed = {}, {}
    for i in ids:
        try:
            states[i] = fire_state(envs[i], p, times, seed)
        except ValueError as exc:  # no fuel draw whose fire takes hold
            failed[i] = str(exc)
            states[i] = {t: dict(burning_m2=0.0, burnt_m2=0.0, spread=False) for t in times} | {"draw": None}
    res = {"ids": [ids[0], ids[-1]], "n": len(ids), "cell_m": p.cell, "quantiles": list(QUANTILES),
           "times": {}, "wall_s": round(_time.perf_counter() - t0, 1)}
    for t in times:
        burning = np.array([states[i][t]["burning_m2"] for i in ids])
        burnt = np.array([states[i][t]["burnt_m2"] for i in ids])
        res["times"][t] = dict(
            burning_m2=[float(q) for q in np.quantile(burning, QUANTILES)],
            burnt_m2=[float(q) for q in np.quantile(burnt, QUANTILES)],
            died=[i for i in ids if states[i][t]["burning_m2"] == 0.0],
            not_spread=[i for i in ids if not states[i][t]["spread"]],
        )
    res["redrawn"] = {i: states[i]["draw"] for i in ids if states[i]["draw"]}
    res["failed"] = failed
    res["per_id"] = {i: states[i] for i in ids}
    return res


def format_survey(res: dict) -> str:
    """A short text table of ``survey``'s result."""
    qs = " ".join(f"q{round(q * 100):02d}".rjust(7) for q in res["quantiles"])
    head = (f"ignition survey: {res['n']} environments (ids {res['ids'][0]}..{res['ids'][-1]}), "
            f"cell {res['cell_m']} m, {res['wall_s']} s")
    lines = [head, f"{'':>22}{qs}"]
    for t, r in res["times"].items():
        lines.append(f"t={t:5.0f} s burning m2  " + " ".join(f"{v:7.0f}" for v in r["burning_m2"]))
        lines.append(f"t={t:5.0f} s burnt m2    " + " ".join(f"{v:7.0f}" for v in r["burnt_m2"]))
        lines.append(f"t={t:5.0f} s died: {len(r['died'])} {r['died']}; not spread beyond the burner: "
                     f"{len(r['not_spread'])} {r['not_spread']}")
    lines.append(f"fires that took hold on a later fuel draw: {len(res['redrawn'])} {res['redrawn']}")
    if res["failed"]:
        lines.append(f"no fuel draw took hold: {len(res['failed'])} {sorted(res['failed'])}")
    return "\n".join(lines)


def main(argv=None) -> int:
    """Print the survey of ids ``--first``..``--last``; bad input: one line on stderr, status 2."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--first", type=int, default=0)
    ap.add_argument("--last", type=int, default=199)
    ap.add_argument("--cell", type=float, default=FireParams().cell, help="m (default: the model's grid)")
    ap.add_argument("--times", type=float, nargs="+", default=[400.0, 800.0])
    a = ap.parse_args(argv)
    try:
        res = survey(range(a.first, a.last + 1), a.cell, a.times)
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(format_survey(res))
    return 0


if __name__ == "__main__":
    sys.exit(main())
