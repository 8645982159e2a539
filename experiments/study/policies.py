"""The navigation policies side by side (``run.policy``), beside the oracle, from results files.

``python -m experiments.study.policies OUT [DIR ...]`` reads the ``results.jsonl`` of each DIR
(sweeps of one strategy and range, one policy each, and oracle rows) and writes ``OUT/report.md``:
per policy, successes with a 95 % Wilson interval and as a share of the oracle's on the same
environments and roadmaps, travel time of the successful runs, messages, time spent waiting and
why the runs ended; then each environment's outcome per policy.
"""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from experiments.episode import CAUSES
from experiments.study.results import RESULTS_NAME, load_rows
from experiments.study.tables import env_order, wilson
from simulation.files import write_atomic


def label(row: dict) -> str:
    """The row's category: ``oracle``, or ``<strategy> <range> <policy>``."""
    t = row["tags"]
    if t["strategy"] == "oracle":
        return "oracle"
    return f"{t['strategy']} {t['range']} {row['config']['run'].get('policy', 'paper')}"


def summary(rows: list[dict]) -> list[dict]:
    """One line per category: runs, successes, Wilson interval, share of the oracle's rate on the
    same (environment, roadmap) pairs, mean travel time of successes (s), mean messages passed and
    sent, mean wait (s), causes."""
    ok = [r for r in rows if r["status"] == "ok"]
    oracle = {(r["tags"]["env"], r["tags"]["roadmap"]): bool(r["result"]["success"])
              for r in ok if r["tags"]["strategy"] == "oracle"}
    out = []
    for name in sorted({label(r) for r in ok}, key=lambda s: (s == "oracle", s)):
        mine = [r for r in ok if label(r) == name]
        res = [r["result"] for r in mine]
        k, n = sum(bool(x["success"]) for x in res), len(res)
        pairs = [(r["tags"]["env"], r["tags"]["roadmap"]) for r in mine]
        ko = sum(oracle.get(p, False) for p in pairs)
        times = [x["travel_time_s"] for x in res if x["success"]]
        out.append({
            "category": name, "runs": n, "successes": k, "ci95": wilson(k, n),
            "of_oracle": (k / ko) if ko and name != "oracle" else None, "oracle_successes": ko,
            "travel_s": float(np.mean(times)) if times else None,
            "passed": float(np.mean([x["messages_passed"] for x in res])),
            "sent": float(np.mean([x["messages_sent"] for x in res])),
            "wait_s": float(np.mean([x.get("wait_s", 0.0) for x in res])),
            "causes": {c: sum(x["cause"] == c for x in res) for c in CAUSES},
        })
    return out


def markdown(rows: list[dict]) -> str:
    lines = ["# Navigation policies beyond the paper", "",
             f"{len(rows)} runs. Success = reached the goal with the base always below the threshold; "
             "95 % Wilson interval; `of oracle` = successes over the oracle's successes on the same "
             "environments and roadmaps; travel time over successful runs; messages per run (passed "
             "toward the robot: the paper's metric; sent: every transmission); wait = time the plan held "
             "the robot.", "",
             "| category | success | 95 % CI | of oracle | travel time (s) | messages passed | sent | wait (s) |",
             "|---|---|---|---|---|---|---|---|"]
    table = summary(rows)
    for s in table:
        share = "-" if s["of_oracle"] is None else f"{100 * s['of_oracle']:.0f} % ({s['successes']}/{s['oracle_successes']})"
        travel = "-" if s["travel_s"] is None else f"{s['travel_s']:.0f}"
        lines.append(f"| {s['category']} | {s['successes']}/{s['runs']} | {s['ci95'][0]:.2f}-{s['ci95'][1]:.2f} | "
                     f"{share} | {travel} | {s['passed']:.0f} | {s['sent']:.0f} | {s['wait_s']:.0f} |")
    lines += ["", "Why the runs ended:", "", "| category | " + " | ".join(c.replace("_", " ") for c in CAUSES) + " |",
              "|---|" + "---|" * len(CAUSES)]
    for s in table:
        lines.append(f"| {s['category']} | " + " | ".join(str(s["causes"][c]) for c in CAUSES) + " |")
    cats = [s["category"] for s in table]
    lines += ["", "Per environment and roadmap (s: success, then the cause and travel time):", "",
              "| env | roadmap | " + " | ".join(cats) + " |", "|---|---|" + "---|" * len(cats)]
    ok = [r for r in rows if r["status"] == "ok"]
    for env, rm in sorted({(r["tags"]["env"], r["tags"]["roadmap"]) for r in ok}, key=lambda p: (env_order(p[0]), p[1])):
        cells = []
        for c in cats:
            hit = [r["result"] for r in ok if label(r) == c and r["tags"]["env"] == env and r["tags"]["roadmap"] == rm]
            cells.append(" ".join(("s" if x["success"] else x["cause"].replace("_", " ")) + f" {x['travel_time_s']:.0f}"
                                  for x in hit) or "-")
        lines.append(f"| {env} | {rm} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) < 2:
        print("usage: python -m experiments.study.policies OUT DIR [DIR ...]", file=sys.stderr)
        return 2
    out, dirs = Path(argv[0]), argv[1:]
    rows = [r for d in dirs for r in load_rows(Path(d) / RESULTS_NAME)]
    write_atomic(out / "report.md", markdown(rows))
    print(f"policies: {len(rows)} runs -> {out / 'report.md'}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
