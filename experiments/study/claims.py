"""The paper's statements (SPEC section 6) as checks computed from the rows of a sweep.

Each statement has a function of the per-run values that returns what was measured, a verdict
(agrees / partly / disagrees / not measured) and the likely reason, read off the data; nothing
is tuned to agree. Tests of "significant" use alpha = 0.05 (Welch t, Fisher exact, Spearman).
"""
from __future__ import annotations

import math

import numpy as np

from experiments.config import NETWORK_STRATEGIES, RANGELESS
from experiments.study.tables import LABEL, categories, fmt, groups, range_value, run_values

ALPHA = 0.05


def _at(c: str) -> str:
    return c if c == "global" else f"{c} m"


def _mean(v):
    return float(np.mean(v)) if len(v) else None


def _welch_p(a, b) -> float:
    from scipy import stats

    if len(a) < 2 or len(b) < 2:
        return math.nan
    if np.std(a) == 0 and np.std(b) == 0:
        return 1.0 if np.mean(a) == np.mean(b) else 0.0
    return float(stats.ttest_ind(a, b, equal_var=False).pvalue)


def _fisher_p(a, b, alternative="two-sided") -> float:
    from scipy import stats

    if not len(a) or not len(b):
        return math.nan
    sa, sb = int(sum(a)), int(sum(b))
    return float(stats.fisher_exact([[sa, len(a) - sa], [sb, len(b) - sb]], alternative=alternative).pvalue)


def _spearman(x, y) -> tuple[float, float]:
    from scipy import stats

    if len(x) < 3 or len(set(x)) < 2 or len(set(y)) < 2:
        return math.nan, math.nan
    res = stats.spearmanr(x, y)
    return float(res.statistic), float(res.pvalue)


def _p(p: float) -> str:
    return "n/a" if math.isnan(p) else (f"{p:.3f}" if p >= 0.001 else "<0.001")


class _Data:
    """Per-run values by (strategy, range) for the statements."""

    def __init__(self, rows):
        self.g = groups(rows)
        self.cats = categories(rows)
        self.ranges = [c for c in self.cats if c not in RANGELESS]

    def v(self, strategy, cat, metric):
        return run_values(self.g.get((strategy, cat), []), metric)

    def pooled(self, strategy, metric, cats=None):
        return [x for c in (cats if cats is not None else self.ranges) for x in self.v(strategy, c, metric)]

    def by_range(self, strategy, metric):
        """(range ranks, values) over all runs, global ranked last."""
        xs, ys = [], []
        for i, c in enumerate(self.ranges):
            vals = self.v(strategy, c, metric)
            xs += [i] * len(vals)
            ys += vals
        return xs, ys


def _verdict(ok_all: bool, ok_some: bool) -> str:
    return "agrees" if ok_all else ("partly" if ok_some else "disagrees")


def _s_travel_falls(d: _Data) -> dict:
    if len(d.ranges) < 3:
        return {"measured": f"{len(d.ranges)} query ranges", "verdict": "not measured", "reason": "fewer than 3 ranges"}
    parts, fall, sig = [], [], []
    for s in NETWORK_STRATEGIES:
        x, y = d.by_range(s, "travel_time")
        rho, p = _spearman(x, y)
        first, last = d.ranges[0], d.ranges[-1]
        m0, m1 = _mean(d.v(s, first, "travel_time")), _mean(d.v(s, last, "travel_time"))
        parts.append(f"{LABEL[s]}: {fmt(m0)} s at {_at(first)} -> {fmt(m1)} s at {_at(last)} "
                     f"(Spearman rho {fmt(rho, 2)}, p {_p(p)})")
        fall.append(not math.isnan(rho) and rho < 0)
        sig.append(not math.isnan(p) and rho < 0 and p < ALPHA)
    if len(d.ranges) < 3 or any(math.isnan(_spearman(*d.by_range(s, "travel_time"))[0]) for s in NETWORK_STRATEGIES):
        return {"measured": "; ".join(parts), "verdict": "not measured", "reason": "fewer than 3 ranges or too few arrivals"}
    verdict = _verdict(all(sig), any(fall))
    lens = {s: (_mean(d.v(s, d.ranges[0], "path_length")), _mean(d.v(s, d.ranges[-1], "path_length"))) for s in NETWORK_STRATEGIES}
    reason = "; ".join(f"{LABEL[s]} path length {fmt(a)} m at {_at(d.ranges[0])} vs {fmt(b)} m at {_at(d.ranges[-1])}"
                       for s, (a, b) in lens.items())
    if verdict == "agrees":
        reason = "the wider the query, the earlier the robot plans around the fire instead of meeting it locally: " + reason
    else:
        reason = ("travel time is not driven by range here; route lengths: " + reason
                  + ". With the fire known from the start the chosen route changes little, or the noise across "
                  "20 environments hides it")
    return {"measured": "; ".join(parts), "verdict": verdict, "reason": reason}


def _s_travel_flat_past_50(d: _Data) -> dict:
    at = [c for c in d.ranges if range_value(c) == 50]
    past = [c for c in d.ranges if range_value(c) > 50]
    if not at or not past:
        return {"measured": "no 50 m runs or none past 50 m", "verdict": "not measured", "reason": "-"}
    parts, flat = [], []
    for s in NETWORK_STRATEGIES:
        a, b = d.v(s, at[0], "travel_time"), d.pooled(s, "travel_time", past)
        p = _welch_p(a, b)
        parts.append(f"{LABEL[s]}: {fmt(_mean(a))} s at 50 m vs {fmt(_mean(b))} s past 50 m (Welch p {_p(p)})")
        flat.append(not math.isnan(p) and p >= ALPHA)
    verdict = _verdict(all(flat), any(flat))
    reason = ("past 50 m the query already covers the fire between start and goal, so more motes add little"
              if verdict == "agrees" else
              "travel time still changes past 50 m: the extra motes change the route (see table a)")
    return {"measured": "; ".join(parts), "verdict": verdict, "reason": reason}


def _s_onboard_fast(d: _Data) -> dict:
    ob = d.v("onboard", "onboard", "travel_time")
    if not ob:
        return {"measured": "no on-board runs reached the goal", "verdict": "not measured", "reason": "-"}
    parts, faster, sig = [f"on-board only: {fmt(_mean(ob))} s (n {len(ob)})"], [], []
    if not any(d.pooled(s, "travel_time") for s in NETWORK_STRATEGIES):
        return {"measured": parts[0], "verdict": "not measured", "reason": "no network runs reached the goal"}
    for s in NETWORK_STRATEGIES:
        net = d.pooled(s, "travel_time")
        if not net:
            continue
        p = _welch_p(ob, net)
        parts.append(f"{LABEL[s]} over all ranges: {fmt(_mean(net))} s (Welch p {_p(p)})")
        faster.append(bool(net) and _mean(ob) < _mean(net))
        sig.append(faster[-1] and not math.isnan(p) and p < ALPHA)
    verdict = _verdict(all(sig), any(faster))
    lob = _mean(d.v("onboard", "onboard", "path_length"))
    lnet = _mean([x for s in NETWORK_STRATEGIES for x in d.pooled(s, "path_length")])
    reason = (f"on-board routes are {fmt(lob)} m long vs {fmt(lnet)} m with the network: unknown regions are "
              "planned as ambient, so distance dominates the edge weights")
    if verdict == "disagrees":
        reason += "; yet the on-board robot is not faster (it meets the fire on its short route and has to wait or detour)"
    return {"measured": "; ".join(parts), "verdict": verdict, "reason": reason}


def _s_success_peak(d: _Data) -> dict:
    if len(d.ranges) < 3:
        return {"measured": "fewer than 3 ranges", "verdict": "not measured", "reason": "-"}
    parts, rise, fall = [], [], []
    for s in NETWORK_STRATEGIES:
        rates = {c: _mean(d.v(s, c, "success")) for c in d.ranges}
        rates = {c: r for c, r in rates.items() if r is not None}
        if not rates:
            continue
        peak = max(rates, key=lambda c: (rates[c], -range_value(c)))
        parts.append(f"{LABEL[s]}: " + ", ".join(f"{c}: {rates[c]:.2f}" for c in rates) + f" (peak at {peak})")
        low = [c for c in rates if range_value(c) < 50]
        high = [c for c in rates if range_value(c) > 50]
        r50 = [rates[c] for c in rates if range_value(c) == 50]
        if low and r50:
            rise.append(r50[0] > _mean([rates[c] for c in low]))
        if high and r50:
            fall.append(_mean([rates[c] for c in high]) < r50[0])
    if not rise or not fall:
        return {"measured": "; ".join(parts) or "-", "verdict": "not measured", "reason": "no 50 m runs, or none on one side"}
    verdict = _verdict(all(rise) and all(fall), any(rise) or any(fall))
    big = [c for c in d.ranges if range_value(c) > 50]
    busy = _mean([x for s in NETWORK_STRATEGIES for x in d.pooled(s, "busy", big)])
    busy50 = _mean([x for s in NETWORK_STRATEGIES for x in d.pooled(s, "busy", [c for c in d.ranges if range_value(c) == 50])])
    tt = _mean([x for s in NETWORK_STRATEGIES for x in d.pooled(s, "travel_time", big)]) or math.nan
    frac = busy / tt if busy is not None and tt and not math.isnan(tt) else math.nan
    flood = f"controller busy {fmt(busy50)} s per run at 50 m vs {fmt(busy)} s past 50 m ({fmt(100 * frac)} % of travel time)"
    if all(fall):
        reason = flood + ": the message flood delays readings and the fire catches up, as the paper says"
    elif not math.isnan(frac) and frac < 0.05:
        reason = flood + ": too little to let the fire catch up, so success does not fall past 50 m"
    else:
        reason = flood + ": the controller is loaded but success does not fall consistently"
    all_rates = [x for s in NETWORK_STRATEGIES for x in d.pooled(s, "success")]
    if all_rates and min(all_rates) == 1.0:
        reason += "; every network run succeeded, so there is no peak to find"
    return {"measured": "; ".join(parts), "verdict": verdict, "reason": reason}


def _s_network_safer(d: _Data) -> dict:
    ob = d.v("onboard", "onboard", "success")
    if not ob:
        return {"measured": "no on-board runs", "verdict": "not measured", "reason": "-"}
    parts, better, sig = [f"on-board only: {_mean(ob):.2f} (n {len(ob)})"], [], []
    for s in NETWORK_STRATEGIES:
        net = d.pooled(s, "success")
        if not net:
            continue
        p = _fisher_p(net, ob, "greater")
        parts.append(f"{LABEL[s]} over all ranges: {_mean(net):.2f} (n {len(net)}, Fisher p {_p(p)})")
        better.append(_mean(net) > _mean(ob))
        sig.append(better[-1] and p < ALPHA)
    if not better:
        return {"measured": "; ".join(parts), "verdict": "not measured", "reason": "no network runs"}
    verdict = _verdict(bool(sig) and all(sig), any(better))
    if verdict == "agrees":
        reason = "the network shows the fire beyond the ring's 1 m, so routes avoid it before the robot is close"
    elif _mean(ob) == 1.0:
        reason = "on-board runs all succeeded: these fires rarely cross the short route in time"
    else:
        reason = "the network's extra knowledge did not turn into more safe arrivals (see table b)"
    return {"measured": "; ".join(parts), "verdict": verdict, "reason": reason}


def _s_border_messages(d: _Data) -> dict:
    big = [c for c in d.ranges if range_value(c) >= 50]
    if not big:
        return {"measured": "no ranges of 50 m or more", "verdict": "not measured", "reason": "-"}
    parts, ratios = [], []
    for c in big:
        sp, bo = _mean(d.v("spatiotemporal", c, "messages")), _mean(d.v("border", c, "messages"))
        if sp and bo is not None:
            ratios.append(bo / sp)
            parts.append(f"{_at(c)}: border {fmt(bo, 0)} vs spatiotemporal {fmt(sp, 0)} ({100 * bo / sp:.0f} %)")
    if not ratios:
        return {"measured": "-", "verdict": "not measured", "reason": "-"}
    verdict = _verdict(all(r < 0.5 for r in ratios), all(r < 1 for r in ratios))
    reason = ("only motes near the fire's edge forward their data; the rest are heard by neighbours only"
              if verdict != "disagrees" else
              "most motes in the query disc sit on a border (mixed readings among neighbours) or lose their parent, so they keep forwarding")
    return {"measured": "; ".join(parts), "verdict": verdict, "reason": reason}


def _s_border_no_cost(d: _Data) -> dict:
    ts, tb = d.pooled("spatiotemporal", "travel_time"), d.pooled("border", "travel_time")
    ss, sb = d.pooled("spatiotemporal", "success"), d.pooled("border", "success")
    if not ts or not tb or not ss or not sb:
        return {"measured": "-", "verdict": "not measured", "reason": "missing a strategy"}
    pt = _welch_p(tb, ts)
    ps = _fisher_p(sb, ss, "less")
    slower = _mean(tb) > _mean(ts) and not math.isnan(pt) and pt < ALPHA
    less_safe = not math.isnan(ps) and ps < ALPHA
    measured = (f"travel time border {fmt(_mean(tb))} s vs spatiotemporal {fmt(_mean(ts))} s (Welch p {_p(pt)}); "
                f"success border {_mean(sb):.2f} vs {_mean(ss):.2f} (Fisher p, border lower, {_p(ps)})")
    verdict = _verdict(not slower and not less_safe, not slower or not less_safe)
    reason = ("quiet motes keep their last reading at the robot, which is what the planner needs away from the fire's edge"
              if verdict == "agrees" else
              "readings the robot no longer hears (flag off) went stale while the fire moved, misleading the planner")
    return {"measured": measured, "verdict": verdict, "reason": reason}


def _s_recommendation(d: _Data) -> dict:
    cands = [(s, c) for s in NETWORK_STRATEGIES for c in d.ranges if d.v(s, c, "success")]
    if not cands:
        return {"measured": "-", "verdict": "not measured", "reason": "-"}
    rate = {k: _mean(d.v(*k, "success")) for k in cands}
    msgs = {k: _mean(d.v(*k, "messages")) or 0.0 for k in cands}
    best = max(rate.values())
    # configurations not significantly less safe than the best one, then the fewest messages
    best_k = max(cands, key=lambda k: (rate[k], -msgs[k]))
    tied = [k for k in cands if k == best_k or _fisher_p(d.v(*k, "success"), d.v(*best_k, "success"), "less") >= ALPHA]
    choice = min(tied, key=lambda k: (msgs[k], -rate[k]))
    target = [k for k in cands if k[0] == "border" and range_value(k[1]) == 50]
    measured = (f"best success {best:.2f} at {LABEL[best_k[0]]} {_at(best_k[1])}; fewest messages among those as safe: "
                f"{LABEL[choice[0]]} {_at(choice[1])} ({fmt(msgs[choice], 0)} messages, success {rate[choice]:.2f})")
    if not target:
        return {"measured": measured, "verdict": "not measured", "reason": "no border-response runs at 50 m"}
    t = target[0]
    measured += f"; border-response 50 m: success {rate[t]:.2f}, {fmt(msgs[t], 0)} messages"
    verdict = "agrees" if choice == t else ("partly" if t in tied else "disagrees")
    if verdict == "agrees":
        reason = "border-response at 50 m is as safe as the best setting and the cheapest in messages"
    elif verdict == "partly":
        reason = (f"border-response at 50 m is as safe as the best within the noise, but {LABEL[choice[0]]} {_at(choice[1])} "
                  "sends fewer messages")
    else:
        reason = "border-response at 50 m is significantly less safe than the best setting here"
    return {"measured": measured, "verdict": verdict, "reason": reason}


#: What the abstract's "a small fraction" of the global query's cost is taken to mean.
SMALL_FRACTION = 1.0 / 3.0


def _s_abstract_network_better(d: _Data) -> dict:
    ob = d.v("onboard", "onboard", "success")
    net = [x for s in NETWORK_STRATEGIES for x in d.pooled(s, "success")]
    if not ob or not net:
        return {"measured": "-", "verdict": "not measured", "reason": "needs on-board and network runs"}
    p = _fisher_p(net, ob, "greater")
    per = {s: _mean(d.pooled(s, "success")) for s in NETWORK_STRATEGIES if d.pooled(s, "success")}
    measured = (f"success with the network (both strategies, all ranges) {_mean(net):.2f} (n {len(net)}) vs "
                f"on-board only {_mean(ob):.2f} (n {len(ob)}), Fisher one-sided p {_p(p)}; "
                + ", ".join(f"{LABEL[s]} {v:.2f}" for s, v in per.items()))
    better_each = all(v > _mean(ob) for v in per.values())
    verdict = _verdict(p < ALPHA and better_each, _mean(net) > _mean(ob))
    reason = ("the network shows the fire beyond the ring's 1 m, so routes avoid it before the robot is close"
              if verdict == "agrees" else
              "better on average but not significantly at this n: see the failure causes (where the oracle and ideal "
              "sensing also fail, no sensing could help)" if verdict == "partly" else
              "the network's extra knowledge did not turn into more safe arrivals")
    return {"measured": measured, "verdict": verdict, "reason": reason}


def _s_abstract_tradeoff(d: _Data) -> dict:
    if len(d.ranges) < 3:
        return {"measured": f"{len(d.ranges)} query ranges", "verdict": "not measured", "reason": "fewer than 3 ranges"}
    parts, cost_up, perf_up = [], [], []
    for s in NETWORK_STRATEGIES:
        xm, ym = d.by_range(s, "messages")
        xs, ys = d.by_range(s, "success")
        rm, pm = _spearman(xm, ym)
        rs, ps = _spearman(xs, ys)
        if math.isnan(rm):
            continue
        cost_up.append(rm > 0 and pm < ALPHA)
        perf_up.append(not math.isnan(rs) and rs > 0 and ps < ALPHA)
        parts.append(f"{LABEL[s]}: messages vs range Spearman {rm:+.2f} (p {_p(pm)}), success vs range "
                     f"{rs:+.2f} (p {_p(ps)})")
    if not cost_up:
        return {"measured": "-", "verdict": "not measured", "reason": "no network runs"}
    verdict = _verdict(all(cost_up) and all(perf_up), any(cost_up) and any(perf_up) or all(cost_up))
    reason = ("a larger query area costs more messages and buys more safe arrivals" if verdict == "agrees" else
              "the cost grows with the area but the success does not grow significantly with it" if all(cost_up) else
              "neither cost nor success follows the query area consistently")
    return {"measured": "; ".join(parts), "verdict": verdict, "reason": reason}


def _s_abstract_border_fraction(d: _Data) -> dict:
    cands = [(s, c) for s in NETWORK_STRATEGIES for c in d.ranges if d.v(s, c, "success")]
    border = [k for k in cands if k[0] == "border"]
    glob = d.v("spatiotemporal", "global", "messages")
    if not border or not glob:
        return {"measured": "-", "verdict": "not measured", "reason": "needs border-response runs and global spatiotemporal runs"}
    rate = {k: _mean(d.v(*k, "success")) for k in cands}
    msgs = {k: _mean(d.v(*k, "messages")) or 0.0 for k in cands}
    best_k = max(cands, key=lambda k: (rate[k], -msgs[k]))
    # border-response at its best navigation (highest success; of those, the fewest messages)
    pick = max(border, key=lambda k: (rate[k], -msgs[k]))
    as_safe = pick == best_k or _fisher_p(d.v(*pick, "success"), d.v(*best_k, "success"), "less") >= ALPHA
    frac = msgs[pick] / _mean(glob) if _mean(glob) else math.nan
    small = frac <= SMALL_FRACTION
    measured = (f"best success {rate[best_k]:.2f} ({LABEL[best_k[0]]} {_at(best_k[1])}); border-response at its best: "
                f"{_at(pick[1])}, success {rate[pick]:.2f} ({'not significantly below' if as_safe else 'significantly below'} "
                f"the best), {fmt(msgs[pick], 0)} messages passed = {100 * frac:.0f} % of global "
                f"spatiotemporal's {fmt(_mean(glob), 0)} (small: at most {100 * SMALL_FRACTION:.0f} %)")
    verdict = _verdict(as_safe and small, as_safe or frac < 1)
    reason = ("in-network processing keeps quiet motes' data local" if verdict == "agrees" else
              "as safe, but the quiet motes' liveness messages (needed so the robot does not plan them as dangerous "
              "under packet loss) keep the cost above a small fraction" if as_safe else
              "border-response is significantly less safe than the best setting")
    return {"measured": measured, "verdict": verdict, "reason": reason}


STATEMENTS = (
    ("Abstract (1): sensor network queries give significantly better navigation than on-board sensors.",
     _s_abstract_network_better),
    ("Abstract (2): the local query's area trades communication cost against navigation performance.",
     _s_abstract_tradeoff),
    ("Abstract (3): border-response reaches the best navigation at a small fraction of the global "
     "spatiotemporal query's cost.", _s_abstract_border_fraction),
    ("(a) Travel time falls as the query range grows, for both strategies.", _s_travel_falls),
    ("(a) Little change in travel time past 50 m.", _s_travel_flat_past_50),
    ("(a) On-board-only robots arrive fast, because distance dominates their edge weights.", _s_onboard_fast),
    ("(b) Success rate rises up to 50 m, then falls (controller flooded, fire catches up).", _s_success_peak),
    ("(b) Both network strategies are safer than on-board sensing.", _s_network_safer),
    ("(c) Border-response sends far fewer messages than spatiotemporal at large ranges.", _s_border_messages),
    ("(c) ... at no significant cost in travel time or success.", _s_border_no_cost),
    ("Recommendation: border-response at half the arena (50 m).", _s_recommendation),
)


def statements(rows: list[dict]) -> list[dict]:
    """Each SPEC section 6 statement: ``{statement, measured, verdict, reason}``."""
    d = _Data([r for r in rows if not r["tags"].get("fault")])
    return [{"statement": text, **fn(d)} for text, fn in STATEMENTS]


