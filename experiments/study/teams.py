"""The sweep report's section on teams: success and messages per robot against the team size K,
with and without sharing (rows tagged ``robots`` and ``share``, ``experiments.study.grid``).

Per (K, share): runs completed; robot success = successful robots / robots (a K = 1 run is one
robot), with its binomial standard error; team success = runs in which every robot succeeded;
messages per robot = the network's transmissions in a run / K (mean, std); shared = share packets
per run (each hop); robot collisions = control steps with two robots touching, per run; travel
time = mean over the robots that succeeded (s).
"""
from __future__ import annotations

import math

from experiments.study.tables import fmt as _fmt
from experiments.study.tables import markdown


def fmt(v, digits=1) -> str:
    return "-" if isinstance(v, float) and math.isnan(v) else _fmt(v, digits)


def team_rows(rows: list[dict]) -> list[dict]:
    """The rows of a team sweep (those with a ``robots`` tag)."""
    return [r for r in rows if "robots" in r.get("tags", {}) and not r["tags"].get("fault")]


def _robots(result: dict) -> list[dict]:
    return result.get("robots") or [result]


def team_table(rows: list[dict]) -> list[dict]:
    """One line per (K, share), K ascending, ``none`` before ``network``."""
    by: dict[tuple[int, str], list[dict]] = {}
    for r in team_rows(rows):
        by.setdefault((int(r["tags"]["robots"]), r["tags"].get("share", "none")), []).append(r)
    out = []
    for (k, share) in sorted(by, key=lambda ks: (ks[0], ks[1] != "none", ks[1])):
        ok = [r["result"] for r in by[(k, share)] if r["status"] == "ok"]
        robots = [p for x in ok for p in _robots(x)]
        n = len(robots)
        rate = sum(bool(p["success"]) for p in robots) / n if n else math.nan
        per = [float(x.get("messages_sent", 0)) / k for x in ok]
        mean = sum(per) / len(per) if per else math.nan
        std = math.sqrt(sum((v - mean) ** 2 for v in per) / (len(per) - 1)) if len(per) > 1 else math.nan
        times = [p["travel_time_s"] for p in robots if p["success"]]
        out.append({"robots": k, "share": share, "runs": len(by[(k, share)]), "completed": len(ok),
                    "robot_success": rate, "robot_success_se": math.sqrt(rate * (1 - rate) / n) if n else math.nan,
                    "team_success": sum(bool(x["success"]) for x in ok) / len(ok) if ok else math.nan,
                    "messages_per_robot": mean, "messages_per_robot_std": std,
                    "shared": sum(x.get("messages", {}).get("shared", 0) for x in ok) / len(ok) if ok else math.nan,
                    "robot_collisions": sum(x.get("robot_collisions", 0) for x in ok) / len(ok) if ok else math.nan,
                    "travel_time_s": sum(times) / len(times) if times else math.nan})
    return out


def team_markdown(table: list[dict]) -> str:
    head = ["K", "share", "runs", "robot success", "team success", "messages / robot", "shared / run",
            "robot collisions / run", "travel time (s)"]
    body = [[str(t["robots"]), t["share"], f"{t['completed']}/{t['runs']}",
             f"{fmt(t['robot_success'], 2)} ± {fmt(t['robot_success_se'], 2)}", fmt(t["team_success"], 2),
             f"{fmt(t['messages_per_robot'], 0)} ± {fmt(t['messages_per_robot_std'], 0)}", fmt(t["shared"], 0),
             fmt(t["robot_collisions"], 1), fmt(t["travel_time_s"], 0)] for t in table]
    return markdown(head, body)
