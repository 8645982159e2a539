"""Which runs of a sweep get a video: a pure function of the rows, the same rows give the same picks.

In order, until ``k`` distinct runs are picked:

1. the **pair**: one environment and roadmap where on-board only and border-response ended
   differently (one succeeded, the other did not; border-response at any range), preferring the
   paper's case (on-board failed, border-response succeeded), then the largest difference in
   peak base temperature; both runs are picked, on-board first (only if ``k`` >= 2);
2. per strategy (spatiotemporal, border-response, on-board only, then the references ideal and
   oracle, those present): its **fastest safe arrival** (least travel time among successes) and
   its **worst failure** (destroyed before hotter-than-the-threshold, then highest peak base
   temperature).

Only completed one-robot runs of the plain grid take part (no fault-preset or team rows, no software failures).
Ties are broken by key. A run picked for two reasons is picked once, under its first reason.
"""
from __future__ import annotations

import math
import re

from experiments.config import NETWORK_STRATEGIES, RANGELESS
from experiments.study.tables import LABEL

#: Strategy order of the per-strategy picks.
ORDER = (*NETWORK_STRATEGIES, *RANGELESS)
VIDEOS_DIR = "videos"
PICKED_NAME = "picked.json"


def video_name(key: str) -> str:
    """The file name of a run's video: its key, with anything but letters, digits, ``.-_`` as ``_``."""
    return re.sub(r"[^A-Za-z0-9._-]", "_", key) + ".mp4"


def _eligible(rows: list[dict]) -> list[dict]:
    return sorted((r for r in rows if r["status"] == "ok" and not r["tags"].get("fault")
                   and int(r["tags"].get("robots", 1)) == 1), key=lambda r: r["key"])


def _peak(r: dict) -> float:
    v = r["result"].get("max_temperature_c")
    return float(v) if v is not None and math.isfinite(float(v)) else -math.inf


def _fastest_safe(rs: list[dict]) -> dict | None:
    safe = [r for r in rs if r["result"].get("success")]
    return min(safe, key=lambda r: (float(r["result"]["travel_time_s"]), r["key"])) if safe else None


def _worst_failure(rs: list[dict]) -> dict | None:
    bad = [r for r in rs if not r["result"].get("success")]
    return min(bad, key=lambda r: (r["result"].get("end_reason") != "destroyed", -_peak(r), r["key"])) if bad else None


def _pair(rows: list[dict]) -> tuple[dict, dict] | None:
    onboard = {(r["tags"]["env"], r["tags"]["roadmap"]): r for r in rows if r["tags"]["strategy"] == "onboard"}
    best = None
    for b in rows:
        if b["tags"]["strategy"] != "border":
            continue
        o = onboard.get((b["tags"]["env"], b["tags"]["roadmap"]))
        if o is None or bool(o["result"].get("success")) == bool(b["result"].get("success")):
            continue
        rank = (bool(o["result"].get("success")), -abs(_peak(o) - _peak(b)), o["key"], b["key"])
        if best is None or rank < best[0]:
            best = (rank, o, b)
    return None if best is None else (best[1], best[2])


def _range_text(r: dict) -> str:
    rng = r["tags"]["range"]
    if r["tags"]["strategy"] in RANGELESS:
        return "no queries"
    return "global query" if rng == "global" else f"{rng} m query range"


def describe(r: dict) -> str:
    """One sentence from a row: strategy, range, environment, how it ended, travel time, peak."""
    res, tags = r["result"], r["tags"]
    where = f"environment {tags['env']}, roadmap {tags['roadmap']}"
    if res.get("success"):
        ended = f"reached the goal safely in {float(res['travel_time_s']):.1f} s"
    else:
        how = {"reached_goal": "reached the goal too hot", "destroyed": "was destroyed by the heat",
               "end_of_fire": "was still on its way at the run's end time", "stall_timeout": "stalled",
               "no_path_timeout": "found no path", "physics_instability": "ended in a physics failure"}
        ended = (f"{how.get(res.get('end_reason'), str(res.get('end_reason')))} after "
                 f"{float(res['travel_time_s']):.1f} s (cause: {str(res.get('cause', '?')).replace('_', ' ')})")
    peak = _peak(r)
    peak_text = f"peak base temperature {peak:.1f} degC" if math.isfinite(peak) else "peak base temperature not recorded"
    return f"{LABEL.get(tags['strategy'], tags['strategy'])}, {_range_text(r)}, {where}: {ended}; {peak_text}."


def _entry(r: dict, title: str, group: str) -> dict:
    res, tags = r["result"], r["tags"]
    return {"key": r["key"], "video": f"{VIDEOS_DIR}/{video_name(r['key'])}", "title": title, "group": group,
            "caption": describe(r), "strategy": tags["strategy"], "range": tags["range"], "env": tags["env"],
            "roadmap": tags["roadmap"], "success": bool(res.get("success")), "end_reason": res.get("end_reason"),
            "cause": res.get("cause"), "travel_time_s": res.get("travel_time_s"),
            "max_temperature_c": res.get("max_temperature_c")}


def pick_runs(rows: list[dict], k: int) -> list[dict]:
    """Up to ``k`` picked runs, each ``{key, video, title, group, caption, strategy, range, env,
    roadmap, success, end_reason, cause, travel_time_s, max_temperature_c}``; ``video`` is the
    path relative to the sweep folder, ``group`` names the pick's reason (``pair``, ``fastest``,
    ``worst``). ``k`` < 0 is a ``ValueError``."""
    if isinstance(k, bool) or not isinstance(k, int) or k < 0:
        raise ValueError(f"--videos: must be a whole number >= 0, got {k!r}")
    rows = _eligible(rows)
    cands: list[tuple[dict, str, str]] = []
    pair = _pair(rows)
    if pair is not None and k >= 2:  # both halves or neither
        o, b = pair
        head = f"on-board only vs border-response, environment {o['tags']['env']}"
        cands += [(o, f"{head}: on-board only", "pair"), (b, f"{head}: border-response", "pair")]
    for s in ORDER:
        rs = [r for r in rows if r["tags"]["strategy"] == s]
        fast, worst = _fastest_safe(rs), _worst_failure(rs)
        if fast is not None:
            cands.append((fast, f"fastest safe arrival of {LABEL[s]}", "fastest"))
        if worst is not None:
            cands.append((worst, f"worst failure of {LABEL[s]}", "worst"))
    out, seen = [], set()
    for r, title, group in cands:
        if len(out) == k:
            break
        if r["key"] not in seen:
            seen.add(r["key"])
            out.append(_entry(r, title, group))
    return out
