"""Figure 5 of the paper, ``report.md`` and ``report.html``, from the rows of a results file (nothing is run).

Figures: ``experiments.study.figures``; tables: ``experiments.study.tables``; the statements and
their verdicts: ``experiments.study.claims``; the page: ``experiments.study.page``.

``report.md``: the table behind each figure (mean, n, spread), then each statement of SPEC
section 6 with what these runs measured, a verdict computed from the data (agrees / partly /
disagrees / not measured) and the likely reason, also read off the data. Rows of the fault
preset (``tags.fault``) get their own table instead: fault, runs, completed, success, messages.
Rows of teams (``tags.robots`` > 1) enter only the section on teams (``experiments.study.teams``),
written when the rows have several team sizes.

Statistics: travel time is over runs that reached the goal (s); success rate over completed
runs, spread = binomial standard error; messages = messages sent in the network per run, spread
= standard deviation. Tests of "significant" use alpha = 0.05 (Welch t, Fisher exact,
Spearman). Failed runs (software errors) are counted but enter no mean.
"""
from __future__ import annotations

from pathlib import Path

from experiments.study.claims import _mean, statements
from experiments.study.figures import CAUSES_FIGURE, FIGURES, plot, plot_causes
from experiments.study.tables import (cause_markdown, cause_table, env_order, fmt, gap_markdown, gap_table, markdown,
                                      table_markdown, tables)
from simulation.files import write_atomic


# ---------------------------------------------------------------- faults

def fault_table(rows: list[dict]) -> list[dict]:
    """One line per fault: runs, completed (no software failure), success rate, mean messages."""
    from experiments.study.grid import FAULTS

    order = {name: i for i, (name, _, _) in enumerate(FAULTS)}
    by: dict[str, list[dict]] = {}
    for r in rows:
        if r["tags"].get("fault"):
            by.setdefault(r["tags"]["fault"], []).append(r)
    out = []
    for name in sorted(by, key=lambda n: (order.get(n, len(order)), n)):
        rs = by[name]
        ok = [r["result"] for r in rs if r["status"] == "ok"]
        reasons: dict[str, int] = {}
        for r in rs:
            why = r["result"].get("end_reason", "?") if r["status"] == "ok" else f"failed: {r['error']['type']}"
            reasons[why] = reasons.get(why, 0) + 1
        out.append({"fault": name, "runs": len(rs), "completed": len(ok),
                    "success_rate": _mean([1.0 if x.get("success") else 0.0 for x in ok]),
                    "messages": _mean([float(x.get("messages_sent", 0)) for x in ok]),
                    "end_reasons": ", ".join(f"{k} {v}" for k, v in sorted(reasons.items()))})
    return out


def fault_cells(table: list[dict]) -> tuple[list[str], list[list[str]]]:
    """Header and body cells of ``fault_table``."""
    head = ["fault", "runs", "completed", "success rate", "messages", "end reasons"]
    return head, [[t["fault"], str(t["runs"]), str(t["completed"]), fmt(t["success_rate"], 2), fmt(t["messages"], 0),
                   t["end_reasons"]] for t in table]


def fault_markdown(table: list[dict]) -> str:
    return markdown(*fault_cells(table))


# ---------------------------------------------------------------- the report

def render(rows: list[dict], source: str = "results.jsonl") -> tuple[str, dict[str, list[dict]]]:
    """``report.md`` text and the Figure 5 tables, from rows (sorted by key for determinism)."""
    rows = sorted(rows, key=lambda r: r["key"])
    plain = [r for r in rows if not r["tags"].get("fault") and int(r["tags"].get("robots", 1)) == 1]
    faulty = [r for r in rows if r["tags"].get("fault")]
    failed = sum(r["status"] != "ok" for r in rows)
    out = ["# firenav sweep report", "",
           f"{len(rows)} runs from `{source}`, {failed} failed (software errors; counted, not averaged).", ""]
    tabs = tables(plain) if plain else {}
    if plain:
        envs = sorted({r["tags"]["env"] for r in plain}, key=env_order)
        thr = next((r["config"]["run"]["safety_threshold"] for r in plain if r.get("config", {}).get("run")), 70.0)
        out += [f"Environments: {', '.join(envs)}; roadmaps per environment: "
                f"{len({r['tags']['roadmap'] for r in plain})}.", "",
                "Travel time is over runs that reached the goal, safe or not (as the paper's Figure 5a), and "
                f"apart over safe arrivals; success = reached the goal with the base always below {thr:g} degC; "
                "messages = the paper's metric, messages passed toward the robot, and apart every radio "
                "transmission (energy); spread: std for times and messages, binomial standard error and "
                "95 % Wilson interval for rates. The references: ideal sensing (the paper's planner fed the "
                "true field at every mote site, no network) and the oracle (the true field in space and time, "
                "waiting allowed).", ""]
        sections = (("Figure 5a: travel time", ("travel_time", "safe_travel_time")),
                    ("Figure 5b: success rate, and why runs failed", ("success",)),
                    ("Figure 5c: messages", ("messages", "transmissions")))
        for heading, metrics in sections:
            out += [f"## {heading}", ""]
            for metric in metrics:
                out += [f"![{metric}]({FIGURES[metric]})", "", table_markdown(tabs[metric], metric), ""]
            if metrics == ("success",):
                out += [f"![causes]({CAUSES_FIGURE})", "", "Why each run ended (counts; `destroyed`: the robot's base "
                        "reached its limit, a subset of the hot causes):", "", cause_markdown(cause_table(plain)), ""]
        out += ["## Where the gap is, per environment", "",
                "Successes out of runs (all ranges pooled). `safe route existed`: the oracle, searched without "
                "margins, found a safe timed route from the start; where it did not, no strategy could succeed.", "",
                gap_markdown(gap_table(plain)), ""]
        out += ["## The paper's statements (SPEC section 6) against these runs", "",
                "Verdicts are computed from the rows above (alpha = 0.05); nothing was tuned to agree.", ""]
        for s in statements(plain):
            out += [f"### {s['statement']}", "", f"- measured: {s['measured']}", f"- verdict: **{s['verdict']}**",
                    f"- likely reason: {s['reason']}", ""]
    if faulty:
        out += ["## Fault matrix (`--preset faults`)", "", fault_markdown(fault_table(faulty)), ""]
    from experiments.study.teams import team_markdown, team_rows, team_table

    if len({int(r["tags"]["robots"]) for r in team_rows(rows)}) > 1:
        out += ["## Several robots (`--robots`, `--share`)", "",
                "Per team size K and sharing mode: robot success = successful robots / robots; team success = "
                "runs in which every robot succeeded; messages / robot = the network's transmissions per run / K "
                "(mean ± std); shared = share packets per run (each hop); robot collisions = control steps with "
                "two robots touching.", "", team_markdown(team_table(rows)), ""]
    errors = [r for r in rows if r["status"] != "ok"]
    if errors:
        out += ["## Failed runs", "", "| key | error |", "|---|---|"]
        out += [f"| {r['key']} | {r['error']['type']}: {r['error']['message'][:160].replace('|', '/')} |" for r in errors]
        out.append("")
    return "\n".join(out), tabs


def write_report(out_dir: str | Path, rows: list[dict] | None = None) -> list[Path]:
    """Write the figures, ``report.md`` and ``report.html`` (``experiments.study.page``, with the
    picked videos listed in ``out_dir/videos/picked.json`` if any) into ``out_dir`` from ``rows``
    (default: its results file)."""
    from experiments.study.results import RESULTS_NAME, load_rows

    out = Path(out_dir)
    rows = load_rows(out / RESULTS_NAME) if rows is None else rows
    text, tabs = render(rows)
    written = []
    for metric, table in tabs.items():
        if table:
            plot(table, metric, out / FIGURES[metric])
            written.append(out / FIGURES[metric])
    causes = cause_table([r for r in rows if not r["tags"].get("fault")])
    if causes:
        plot_causes(causes, out / CAUSES_FIGURE)
        written.append(out / CAUSES_FIGURE)
    write_atomic(out / "report.md", text)
    written.append(out / "report.md")
    from experiments.study.page import HTML_NAME, render_html

    write_atomic(out / HTML_NAME, render_html(rows, out))
    written.append(out / HTML_NAME)
    return written
