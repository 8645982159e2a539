"""Benchmark: does every environment's fire take hold? (``simulation.fire.ignition_survey``)

Environments 0..199 (0..49 with ``quick``) at the model's 0.5 m grid: burning area at 400 s and
800 s (median and 5 % quantile, m2), how many fires died (target: none), how many needed a fuel
redraw, and the wall time.
"""
from __future__ import annotations


def run(quick: bool = False) -> dict:
    from simulation.fire.ignition_survey import survey

    last = 49 if quick else 199
    res = survey(range(last + 1))
    out = {"ids": f"0..{last}", "survey_wall_s": res["wall_s"], "redrawn": len(res["redrawn"]),
           "no_draw_took_hold": len(res["failed"])}
    for t, v in res["times"].items():
        q = dict(zip(res["quantiles"], v["burning_m2"]))
        out[f"burning_m2_at_{t:g}s_q05"] = q[0.05]
        out[f"burning_m2_at_{t:g}s_median"] = q[0.5]
        out[f"died_by_{t:g}s"] = len(v["died"])
    return out
