"""How well ``planning.policies.front.FrontModel`` predicts the fire, against the true field.

The model is fed what a robot hearing every mote would hold (the true temperature at each mote
site every ``period`` s; a mote reading at or above ``destroy_c`` is destroyed, MISSING from then
on, as in the network), from fire time 0. At each evaluation time (every ``every`` s from
``t_from`` to ``t_to``) every mote that is still cool and whose true arrival (first frame at or
above the threshold) falls within the next ``horizon`` s is scored: predicted minus true arrival
(s; negative = predicted early, the safe side; a mote predicted never to be reached is counted
apart). Crossed motes are scored on their burn-out:
predicted minus true time (the first frame back below the threshold).

``python -m experiments.study.front_error 0-9`` prints the error quantiles per environment set.
"""
from __future__ import annotations

import math
import sys

import numpy as np

from planning.policies.front import FrontModel


def true_times(fire, motes, threshold: float) -> tuple[np.ndarray, np.ndarray]:
    """(arrival, burn-out) true fire times (s) per mote site: first stored frame at or above
    ``threshold``, first frame after it back below (inf when never)."""
    T = np.stack([fire.sample(motes, float(t), clamp=True) for t in fire.times])
    hot = T >= threshold
    arrive = np.where(hot.any(0), fire.times[hot.argmax(0)], math.inf)
    out = np.full(len(motes), math.inf)
    for i in np.flatnonzero(hot.any(0)):
        k = int(hot[:, i].argmax())
        after = np.flatnonzero(~hot[k:, i])
        if len(after):
            out[i] = fire.times[k + after[0]]
    return arrive, out


def errors(fire, motes, threshold: float = 70.0, front_speed: float = 0.05, burn_s: float = 400.0,
           period: float = 2.0, destroy_c: float = 150.0, t_from: float = 400.0, t_to: float = 1600.0,
           every: float = 50.0, horizon: float = 600.0) -> dict:
    """{"arrival": errors (s), "lead": their lead times (s), "burnout": errors (s), "missed": lead
    times (s) of the arrivals predicted never} on one fire."""
    true_in, true_out = true_times(fire, motes, threshold)
    model = FrontModel(motes, threshold, front_speed, burn_s)
    dead = np.zeros(len(motes), bool)
    temps = np.full(len(motes), math.nan)
    times = np.full(len(motes), -math.inf)
    arr, lead, burn, missed = [], [], [], []
    scored_out = np.zeros(len(motes), bool)
    t_eval = t_from
    for t in np.arange(0.0, t_to + 1e-9, period):
        now = fire.sample(motes, float(t), clamp=True)
        dead |= now >= destroy_c
        alive = ~dead
        temps[alive], times[alive] = now[alive], t
        status = dead.copy()  # destroyed motes are missing
        model.observe(temps, status, times, float(t))
        if t + 1e-9 >= t_eval:
            t_eval += every
            arrive, out = model.schedule(float(t))
            due = ~model.crossed & (true_in > t) & (true_in <= t + horizon)
            missed.extend((true_in[due & ~np.isfinite(arrive)] - t).tolist())
            due &= np.isfinite(arrive)
            arr.extend((arrive[due] - true_in[due]).tolist())
            lead.extend((true_in[due] - t).tolist())
            done = model.crossed & ~scored_out & np.isfinite(true_out) & (true_out > t)
            burn.extend((out[done] - true_out[done]).tolist())
            scored_out |= done
    return {"arrival": np.asarray(arr), "lead": np.asarray(lead), "burnout": np.asarray(burn),
            "missed": np.asarray(missed)}


def summary(values) -> str:
    v = np.asarray(values, float)
    if len(v) == 0:
        return "n=0"
    q = np.percentile(v, [10, 50, 90])
    return (f"n={len(v)} median {q[1]:+.0f} s, 10-90 % [{q[0]:+.0f}, {q[2]:+.0f}] s, "
            f"median |err| {np.median(np.abs(v)):.0f} s")


def main(argv=None) -> int:
    from experiments.cli.sweep import parse_envs
    from simulation.environment import by_name
    from simulation.fire.field import fire_for

    argv = sys.argv[1:] if argv is None else argv
    envs = parse_envs(argv[0] if argv else "0-9")
    pooled = {"arrival": [], "lead": [], "burnout": [], "missed": []}
    for e in envs:
        env = by_name(e)
        r = errors(fire_for(env, progress=False), env.mote_array())
        for k in pooled:
            pooled[k].extend(r[k].tolist())
        print(f"env {e}: arrival {summary(r['arrival'])}; burn-out {summary(r['burnout'])}")
    lead = np.asarray(pooled["lead"])
    a = np.asarray(pooled["arrival"])
    for lo, hi in ((0, 120), (120, 300), (300, 600)):
        sel = (lead > lo) & (lead <= hi)
        miss = np.asarray(pooled["missed"])
        n_miss = int(((miss > lo) & (miss <= hi)).sum())
        print(f"arrival, {lo}-{hi} s ahead: {summary(a[sel])}; predicted never: {n_miss}")
    print(f"burn-out: {summary(pooled['burnout'])}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
