"""The navigation policies side by side (``run.policy``), beside the oracle, from results files.

``python -m experiments.study.policies OUT DIR [DIR ...]`` reads the ``results.jsonl`` of each DIR
(sweeps of one strategy and range and one policy each, and oracle rows; rows of categories that
no policy other than ``paper`` ran are left out, so a whole paper sweep can be one of the DIRs)
and writes ``OUT/report.md`` and ``OUT/policies_success.png``: per group of environments
(``GROUPS``) and category, successes with a 95 % Wilson interval, the oracle's successes on the
same environments and roadmaps and the share of them, travel time of the successful runs,
messages (per run and per 100 s of run), time spent waiting; why the runs ended; the target
(``predictive`` with border-response at 50 m at 80 % of the oracle's success rate with no more
messages than the paper's border-response) judged from the rows; each environment's outcome.
"""
from __future__ import annotations

import functools
import sys
from pathlib import Path

import numpy as np

from experiments.config import RunConfig
from experiments.episode import CAUSES
from experiments.study.results import RESULTS_NAME, load_rows
from experiments.study.tables import env_order, wilson
from simulation.files import write_atomic

#: Groups of environments reported apart: (title, predicate on the environment id).
GROUPS = (("environments 0..9 (the paper's)", lambda e: e.isdigit() and int(e) < 10),
          ("environments 10..29", lambda e: e.isdigit() and 10 <= int(e) < 30),
          ("all environments", lambda e: True))
#: The target: this category's success rate as a share of the oracle's, and its messages against ``TARGET_BASE``'s.
TARGET, TARGET_BASE, TARGET_SHARE = "border 50 predictive", "border 50 paper", 0.8
FIGURE = "policies_success.png"


@functools.lru_cache(maxsize=1)
def _default_policy() -> dict:
    return RunConfig.default().to_dict()["policy"]


def policy_name(row: dict) -> str:
    """The row's policy, with the ``[policy]`` settings that differ from the defaults:
    ``predictive``, ``wait[max_wait=inf]``."""
    policy = row["config"]["run"].get("policy", "paper")
    if policy == "paper":
        return policy
    default = _default_policy()
    mine = row["config"].get("policy", {})
    changed = [f"{k}={mine[k]}" for k in sorted(mine) if k in default and str(mine[k]) != str(default[k])]
    return f"{policy}[{','.join(changed)}]" if changed else policy


def label(row: dict) -> str:
    """The row's category: ``oracle``, or ``<strategy> <range> <policy>`` (on-board: ``onboard
    <policy>``), the policy as ``policy_name``."""
    t = row["tags"]
    if t["strategy"] == "oracle":
        return "oracle"
    policy = policy_name(row)
    if t["range"] == t["strategy"]:
        return f"{t['strategy']} {policy}"
    return f"{t['strategy']} {t['range']} {policy}"


def _family(name: str) -> str:
    """The category without its policy: ``border 50 wait`` -> ``border 50``."""
    return name.rsplit(" ", 1)[0]


def select(rows: list[dict]) -> list[dict]:
    """The finished rows of the oracle and of the (strategy, range) families some policy other than
    ``paper`` ran; the last row of a key wins."""
    ok = {r["key"]: r for r in rows if r["status"] == "ok"}.values()
    families = {_family(label(r)) for r in ok if label(r) != "oracle" and not label(r).endswith(" paper")}
    return [r for r in ok if label(r) == "oracle" or _family(label(r)) in families]


def summary(rows: list[dict]) -> list[dict]:
    """One line per category of ``rows`` (already selected): runs, successes, Wilson interval, the
    oracle's successes on the same (environment, roadmap) pairs and the share of them, mean travel
    time of successes (s), mean messages passed and sent per run and passed per 100 s of run, mean
    wait (s), causes."""
    oracle = {(r["tags"]["env"], r["tags"]["roadmap"]): bool(r["result"]["success"])
              for r in rows if r["tags"]["strategy"] == "oracle"}
    order = {"onboard": 0, "spatiotemporal": 1, "border": 2}
    pol = {"paper": 0, "wait": 1, "predictive": 2}

    def key(name):
        if name == "oracle":
            return (9, "", 9, "")
        fam, p = _family(name), name.rsplit(" ", 1)[1]
        return (order.get(fam.split()[0], 5), fam, pol.get(p.split("[")[0], 5), p)

    out = []
    for name in sorted({label(r) for r in rows}, key=key):
        mine = [r for r in rows if label(r) == name]
        res = [r["result"] for r in mine]
        k, n = sum(bool(x["success"]) for x in res), len(res)
        ko = sum(oracle.get((r["tags"]["env"], r["tags"]["roadmap"]), False) for r in mine)
        times = [x["travel_time_s"] for x in res if x["success"]]
        per100 = [100.0 * x["messages_passed"] / x["travel_time_s"] for x in res if x["travel_time_s"] > 0]
        out.append({
            "category": name, "runs": n, "successes": k, "rate": k / n if n else 0.0, "ci95": wilson(k, n),
            "oracle_successes": ko, "of_oracle": (k / ko) if ko and name != "oracle" else None,
            "travel_s": float(np.mean(times)) if times else None,
            "passed": float(np.mean([x["messages_passed"] for x in res])),
            "sent": float(np.mean([x["messages_sent"] for x in res])),
            "passed_per_100s": float(np.mean(per100)) if per100 else 0.0,
            "wait_s": float(np.mean([x.get("wait_s") or 0.0 for x in res])),
            "causes": {c: sum(x["cause"] == c for x in res) for c in CAUSES},
        })
    return out


def target_verdict(table: list[dict], category: str = TARGET) -> str | None:
    """The target judged on one summary: ``category``'s share of the oracle's successes against
    ``TARGET_SHARE`` and its messages passed per run against ``TARGET_BASE``'s; None when either
    category is missing."""
    s = {x["category"]: x for x in table}
    if category not in s or TARGET_BASE not in s or s[category]["of_oracle"] is None:
        return None
    t, b = s[category], s[TARGET_BASE]
    share_ok, msg_ok = t["of_oracle"] >= TARGET_SHARE, t["passed"] <= b["passed"]
    verdict = "met" if share_ok and msg_ok else "not met"
    return (f"target (>= {100 * TARGET_SHARE:.0f} % of the oracle's successes, messages passed per run "
            f"<= {TARGET_BASE}'s), judged for {category}: **{verdict}**: {100 * t['of_oracle']:.0f} % ({t['successes']}/{t['oracle_successes']}), "
            f"{t['passed']:.0f} vs {b['passed']:.0f} messages passed per run "
            f"({t['passed_per_100s']:.0f} vs {b['passed_per_100s']:.0f} per 100 s of run)")


def _summary_lines(table: list[dict]) -> list[str]:
    lines = ["| category | success | 95 % CI | oracle (same runs) | of oracle | travel time (s) | messages passed | sent | "
             "passed per 100 s | wait (s) |", "|---|---|---|---|---|---|---|---|---|---|"]
    for s in table:
        share = "-" if s["of_oracle"] is None else f"{100 * s['of_oracle']:.0f} %"
        oracle = "-" if s["category"] == "oracle" else f"{s['oracle_successes']}/{s['runs']}"
        travel = "-" if s["travel_s"] is None else f"{s['travel_s']:.0f}"
        lines.append(f"| {s['category']} | {s['successes']}/{s['runs']} | {s['ci95'][0]:.2f}-{s['ci95'][1]:.2f} | "
                     f"{oracle} | {share} | {travel} | {s['passed']:.0f} | {s['sent']:.0f} | "
                     f"{s['passed_per_100s']:.0f} | {s['wait_s']:.0f} |")
    return lines


def markdown(rows: list[dict]) -> str:
    """The report (see the module docstring) of the selected ``rows``."""
    rows = select(rows)
    lines = ["# Navigation policies beyond the paper", "",
             f"{len(rows)} runs. Success = reached the goal with the base always below the threshold; "
             "95 % Wilson interval; `oracle (same runs)` = the oracle's successes on the same environments "
             "and roadmaps, `of oracle` the category's successes over those; travel time over successful runs; "
             "messages per run (passed toward the robot: the paper's metric; sent: every transmission) and "
             "passed per 100 s of run (a robot that waits keeps the network answering); wait = time the plan "
             "held the robot.", ""]
    groups = []
    for title, pred in GROUPS:
        mine = [r for r in rows if pred(str(r["tags"]["env"]))]
        if mine and (not groups or len(mine) != len(groups[-1][1])):
            groups.append((title, mine))
    for title, mine in groups:
        table = summary(mine)
        lines += [f"## {title}", "", *_summary_lines(table), ""]
        family = _family(TARGET) + " "
        for name in [x["category"] for x in table if x["category"].startswith(family) and x["category"] != TARGET_BASE]:
            verdict = target_verdict(table, name)
            if verdict:
                lines += [verdict[0].upper() + verdict[1:] + ".", ""]
    table = summary(rows)
    lines += ["## Why the runs ended", "", "| category | " + " | ".join(c.replace("_", " ") for c in CAUSES) + " |",
              "|---|" + "---|" * len(CAUSES)]
    for s in table:
        lines.append(f"| {s['category']} | " + " | ".join(str(s["causes"][c]) for c in CAUSES) + " |")
    cats = [s["category"] for s in table]
    lines += ["", "## Per environment and roadmap", "", "s: success, else the cause; then the travel time (s).", "",
              "| env | roadmap | " + " | ".join(cats) + " |", "|---|---|" + "---|" * len(cats)]
    by_cell: dict = {}
    for r in rows:
        by_cell.setdefault((label(r), r["tags"]["env"], r["tags"]["roadmap"]), []).append(r["result"])
    for env, rm in sorted({(r["tags"]["env"], r["tags"]["roadmap"]) for r in rows}, key=lambda p: (env_order(p[0]), p[1])):
        cells = []
        for c in cats:
            hit = by_cell.get((c, env, rm), [])
            cells.append(" ".join(("s" if x["success"] else x["cause"].replace("_", " ")) + f" {x['travel_time_s']:.0f}"
                                  for x in hit) or "-")
        lines.append(f"| {env} | {rm} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def plot(rows: list[dict], path: Path) -> None:
    """Success rate per category with its 95 % interval, grouped by strategy family, the oracle's
    rate on all the rows as a line."""
    from simulation.fire.figures import pyplot, save

    table = [s for s in summary(select(rows))]
    bars = [s for s in table if s["category"] != "oracle"]
    oracle = [s for s in table if s["category"] == "oracle"]
    color = {"paper": "#8fb3e8", "wait": "#e67e22", "predictive": "#6c5ce7"}
    fig, ax = pyplot().subplots(figsize=(8, 4), dpi=110)
    fams = list(dict.fromkeys(_family(s["category"]) for s in bars))
    x, ticks, seen = 0.0, [], set()
    for fam in fams:
        mine = [s for s in bars if _family(s["category"]) == fam]
        xs = x + np.arange(len(mine))
        for xi, s in zip(xs, mine):
            p = s["category"].rsplit(" ", 1)[1]
            lo, hi = s["ci95"]
            hatch = "//" if "[" in p else None
            p = p.split("[")[0]
            ax.bar(xi, s["rate"], 0.8, color=color.get(p, "#999999"), edgecolor="black", linewidth=0.3,
                   hatch=hatch, label=None if p in seen else p)
            ax.errorbar(xi, s["rate"], yerr=[[s["rate"] - lo], [hi - s["rate"]]], color="black", capsize=3, lw=0.8)
            seen.add(p)
        ticks.append((xs.mean(), fam.replace("spatiotemporal", "ST").replace("border", "BR")))
        x += len(mine) + 1
    if oracle:
        ax.axhline(oracle[0]["rate"], color="#3a9e5f", lw=1.5, ls="--", label=f"oracle {oracle[0]['rate']:.2f}")
    ax.set_xticks([t[0] for t in ticks], [t[1] for t in ticks])
    ax.set_ylim(0, 1.0)
    ax.set_ylabel("success rate (95 % CI)")
    ax.set_title(f"Policies: success over {oracle[0]['runs'] if oracle else len(bars)} environment-roadmap pairs")
    ax.legend(frameon=False, fontsize=8)
    fig.tight_layout()
    save(fig, path, 110)


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) < 2:
        print("usage: python -m experiments.study.policies OUT DIR [DIR ...]", file=sys.stderr)
        return 2
    out, dirs = Path(argv[0]), argv[1:]
    for d in dirs:
        if not (Path(d) / RESULTS_NAME).is_file():
            print(f"policies: no {RESULTS_NAME} in {d}", file=sys.stderr)
            return 2
    rows = [r for d in dirs for r in load_rows(Path(d) / RESULTS_NAME)]
    write_atomic(out / "report.md", markdown(rows))
    plot(rows, out / FIGURE)
    print(f"policies: {len(select(rows))} runs -> {out / 'report.md'}, {out / FIGURE}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
