"""The tables behind Figure 5, from the rows of a results file.

Statistics: travel time is over runs that reached the goal (s), safe or not, as the paper's
Figure 5a; safe travel time over the successful runs only; success rate over completed runs,
spread = binomial standard error; messages = the paper's metric, messages passed toward the robot
per run, and transmissions = every radio transmission (energy), spread = standard deviation.
Failed runs (software errors) are counted but enter no mean. The strategies that issue no query
(on-board only and the two references, ideal sensing and the oracle) are one category each.
"""
from __future__ import annotations

import math

import numpy as np

from experiments.config import NETWORK_STRATEGIES, RANGELESS

LABEL = {"onboard": "on-board only", "spatiotemporal": "spatiotemporal", "border": "border-response",
         "ideal": "ideal sensing", "oracle": "oracle"}
METRIC = {
    "travel_time": ("travel time to the goal (s)", "std"),
    "safe_travel_time": ("travel time of safe arrivals (s)", "std"),
    "success": ("success rate", "s.e."),
    "messages": ("messages passed toward the robot", "std"),
    "transmissions": ("radio transmissions", "std"),
}


def range_value(label: str) -> float:
    return math.inf if label == "global" else float(label)


def categories(rows: list[dict]) -> list[str]:
    """x-axis categories: ``onboard`` first, then the ranges present, ascending, global last, then
    the references (``ideal``, ``oracle``) present."""
    present = {r["tags"]["range"] for r in rows}
    ranges = sorted(present - set(RANGELESS), key=range_value)
    return [c for c in ("onboard",) if c in present] + ranges + [c for c in RANGELESS[1:] if c in present]


def run_values(rows: list[dict], metric: str) -> list[float]:
    ok = [r["result"] for r in rows if r["status"] == "ok"]
    if metric == "travel_time":
        return [float(x["travel_time_s"]) for x in ok if x.get("reached")]
    if metric == "safe_travel_time":
        return [float(x["travel_time_s"]) for x in ok if x.get("success")]
    if metric == "success":
        return [1.0 if x.get("success") else 0.0 for x in ok]
    if metric == "messages":
        return [float(x.get("messages_passed", 0)) for x in ok]
    if metric == "transmissions":
        return [float(x.get("messages_sent", 0)) for x in ok]
    if metric == "path_length":
        return [float(x["path_length_m"]) for x in ok if x.get("reached")]
    if metric == "busy":
        return [float(x.get("controller_busy_s", 0.0)) for x in ok]
    raise KeyError(metric)


def _stats(values: list[float], spread: str) -> dict:
    n = len(values)
    if n == 0:
        return {"mean": None, "n": 0, "spread": None}
    a = np.asarray(values, float)
    mean = float(a.mean())
    if spread == "s.e.":
        s = math.sqrt(mean * (1 - mean) / n)
    else:
        s = float(a.std(ddof=1)) if n > 1 else 0.0
    return {"mean": mean, "n": n, "spread": s}


def groups(rows: list[dict]) -> dict[tuple[str, str], list[dict]]:
    """Rows by (strategy, range label)."""
    out: dict[tuple[str, str], list[dict]] = {}
    for r in rows:
        out.setdefault((r["tags"]["strategy"], r["tags"]["range"]), []).append(r)
    return out


def tables(rows: list[dict]) -> dict[str, list[dict]]:
    """metric -> table rows ``{strategy, range, mean, n, spread, failed}`` in plotting order."""
    g = groups(rows)
    out = {}
    for metric, (_, spread) in METRIC.items():
        t = []
        for cat in categories(rows):
            for strategy in ((cat,) if cat in RANGELESS else NETWORK_STRATEGIES):
                rs = g.get((strategy, cat), [])
                if not rs:
                    continue
                t.append({"strategy": strategy, "range": cat, **_stats(run_values(rs, metric), spread),
                          "runs": len(rs), "failed": sum(r["status"] != "ok" for r in rs)})
        out[metric] = t
    return out


def fmt(v, digits=1) -> str:
    if v is None:
        return "-"
    if isinstance(v, float):
        return f"{v:.{digits}f}"
    return str(v)


def table_markdown(table: list[dict], metric: str) -> str:
    title, spread = METRIC[metric]
    digits = 2 if metric == "success" else 1
    lines = [f"| strategy | range (m) | mean {title} | n | {spread} | runs | failed |", "|---|---|---|---|---|---|---|"]
    for t in table:
        rng = "-" if t["range"] in RANGELESS else t["range"]
        lines.append(f"| {LABEL[t['strategy']]} | {rng} | {fmt(t['mean'], digits)} | {t['n']} | "
                     f"{fmt(t['spread'], digits)} | {t['runs']} | {t['failed']} |")
    return "\n".join(lines)


