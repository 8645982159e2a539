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
        return {"mean": mean, "n": n, "spread": s, "ci95": wilson(int(round(a.sum())), n)}
    s = float(a.std(ddof=1)) if n > 1 else 0.0
    return {"mean": mean, "n": n, "spread": s}


def wilson(k: int, n: int, z: float = 1.959964) -> tuple[float, float]:
    """95 % Wilson score interval of a rate of ``k`` successes in ``n`` runs."""
    if n == 0:
        return (math.nan, math.nan)
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return (max(0.0, centre - half), min(1.0, centre + half))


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


def markdown(head: list[str], body: list[list[str]]) -> str:
    """A Markdown table of header cells and body rows of cells."""
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    return "\n".join(lines + ["| " + " | ".join(row) + " |" for row in body])


def table_cells(table: list[dict], metric: str) -> tuple[list[str], list[list[str]]]:
    """Header and body cells of a Figure-5 table (as in ``report.md`` and ``report.html``)."""
    title, spread = METRIC[metric]
    digits = 2 if metric == "success" else 1
    ci = spread == "s.e."
    head = ["strategy", "range (m)", f"mean {title}", "n", spread, *(["95 % CI"] if ci else []), "runs", "failed"]
    body = []
    for t in table:
        rng = "-" if t["range"] in RANGELESS else t["range"]
        interval = ([f"{t['ci95'][0]:.2f}-{t['ci95'][1]:.2f}" if t.get("ci95") else "-"] if ci else [])
        body.append([LABEL[t["strategy"]], rng, fmt(t["mean"], digits), str(t["n"]), fmt(t["spread"], digits),
                     *interval, str(t["runs"]), str(t["failed"])])
    return head, body


def table_markdown(table: list[dict], metric: str) -> str:
    return markdown(*table_cells(table, metric))


def env_order(e: str):
    return (not e.isdigit(), int(e) if e.isdigit() else 0, e)


def gap_table(rows: list[dict]) -> list[dict]:
    """Per environment: whether a safe route existed (the oracle bound) and each strategy's
    successes out of its runs (all ranges pooled)."""
    out = []
    for env in sorted({r["tags"]["env"] for r in rows}, key=env_order):
        rs = [r for r in rows if r["tags"]["env"] == env and r["status"] == "ok"]
        existed = {r["result"].get("safe_route_existed") for r in rs} - {None}
        line = {"env": env, "safe_route": None if not existed else bool(existed.pop())}
        for s in (*RANGELESS, *NETWORK_STRATEGIES):
            mine = [r for r in rs if r["tags"]["strategy"] == s]
            line[s] = (sum(bool(r["result"].get("success")) for r in mine), len(mine))
        out.append(line)
    return out


def gap_cells(table: list[dict]) -> tuple[list[str], list[list[str]]]:
    """Header and body cells of ``gap_table``: successes/runs per strategy."""
    order = ("oracle", "ideal", "onboard", *NETWORK_STRATEGIES)
    head = ["env", "safe route existed", *(LABEL[s] for s in order)]
    body = []
    for t in table:
        sr = "-" if t["safe_route"] is None else ("yes" if t["safe_route"] else "no")
        body.append([t["env"], sr, *(f"{t[s][0]}/{t[s][1]}" if t[s][1] else "-" for s in order)])
    return head, body


def gap_markdown(table: list[dict]) -> str:
    return markdown(*gap_cells(table))


def cause_table(rows: list[dict]) -> list[dict]:
    """Per (strategy, range) category: how many runs ended for each cause, and how many robots burned."""
    from experiments.episode import CAUSES

    out = []
    g = groups(rows)
    for cat in categories(rows):
        for strategy in ((cat,) if cat in RANGELESS else NETWORK_STRATEGIES):
            rs = [r["result"] for r in g.get((strategy, cat), []) if r["status"] == "ok"]
            if not rs:
                continue
            line = {"strategy": strategy, "range": cat, "runs": len(rs),
                    "destroyed": sum(r.get("end_reason") == "destroyed" for r in rs)}
            for c in CAUSES:
                line[c] = sum(r.get("cause") == c for r in rs)
            out.append(line)
    return out


def cause_cells(table: list[dict]) -> tuple[list[str], list[list[str]]]:
    """Header and body cells of ``cause_table``: runs per cause."""
    from experiments.episode import CAUSES

    head = ["strategy", "range (m)", "runs", *(c.replace("_", " ") for c in CAUSES), "destroyed"]
    body = [[LABEL[t["strategy"]], "-" if t["range"] in RANGELESS else t["range"], str(t["runs"]),
             *(str(t[c]) for c in CAUSES), str(t["destroyed"])] for t in table]
    return head, body


def cause_markdown(table: list[dict]) -> str:
    return markdown(*cause_cells(table))
