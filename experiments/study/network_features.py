"""Pick-up points, sensor noise and duty-cycled motes side by side, from results files.

``python -m experiments.study.network_features OUT DIR [DIR ...]`` reads the ``results.jsonl``
of each DIR (sweeps that differ in ``run.max_speed``, ``network.pickup``, ``network.noise_c``
or ``network.awake_fraction``) and writes ``OUT/report.md``:

- pick-up points (runs without noise or sleep): per strategy and range, top speed and pick-up
  on/off, successes and the answers meant for the robot against those its mote received (pooled
  over the runs: sum delivered / sum generated), their age at delivery, and messages;
- noise and sleep (runs at the paper's speed without pick-up points): per strategy, noise and
  awake fraction, successes, the answers' delivered fraction, per-mote energy and the network
  lifetime (``network.energy``).
"""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from experiments.study.results import RESULTS_NAME, load_rows
from network.config import NetworkConfig
from experiments.study.tables import env_order, wilson
from simulation.files import write_atomic


def setting(row: dict) -> dict:
    """What distinguishes a row: strategy, range tag, loss, top speed (m/s), pick-up, noise (degC), awake fraction."""
    net, run = row["config"]["network"], row["config"]["run"]
    return {"strategy": row["tags"]["strategy"], "range": row["tags"]["range"], "loss": float(net["loss"]),
            "speed": float(run["max_speed"]),
            "pickup": bool(net.get("pickup", False)), "noise": float(net.get("noise_c", 0.0)),
            "awake": float(net.get("awake_fraction", 1.0))}


def _mean(xs) -> float | None:
    xs = [x for x in xs if x is not None]
    return float(np.mean(xs)) if xs else None


def summarise(rows: list[dict]) -> dict:
    """Counts and means over ``rows`` (runs of one setting): successes, answers, age, messages, energy."""
    res = [r["result"] for r in rows]
    ans = [x["answers"] for x in res]
    gen, got = sum(a["generated"] for a in ans), sum(a["delivered"] for a in ans)
    k, n = sum(bool(x["success"]) for x in res), len(res)
    age = sum((a["age_mean_s"] or 0.0) * a["delivered"] for a in ans) / got if got else None
    en = [x["energy"] for x in res]
    power = [e["mean_mote_j"] / x["travel_time_s"] * 1000.0 for e, x in zip(en, res) if x["travel_time_s"] > 0]
    return {"runs": n, "successes": k, "ci95": wilson(k, n), "generated": gen, "delivered": got,
            "fraction": got / gen if gen else None, "age_s": age,
            "age_p90_s": _mean(a["age_p90_s"] for a in ans),
            "held": sum(a.get("held", 0) for a in ans), "expired": sum(a.get("expired", 0) for a in ans),
            "sent": float(np.mean([x["messages_sent"] for x in res])),
            "passed": float(np.mean([x["messages_passed"] for x in res])),
            "wake_resends": float(np.mean([x["messages"].get("wake_resends", 0) for x in res])),
            "max_mote_j": _mean(e["max_mote_j"] for e in en), "mean_mote_mw": _mean(power),
            "max_mote_mw": _mean(e["max_mote_w"] * 1000.0 for e in en),
            "lifetime_h_min": min(e["lifetime_h"] for e in en), "lifetime_h_median": float(np.median([e["lifetime_h"] for e in en])),
            "travel_s": _mean(x["travel_time_s"] for x in res if x["success"]),
            "speed": _mean(x["path_length_m"] / x["travel_time_s"] for x in res if x["travel_time_s"] > 0)}


def _groups(rows, keys):
    out: dict[tuple, list] = {}
    for r in rows:
        s = setting(r)
        out.setdefault(tuple(s[k] for k in keys), []).append(r)
    return dict(sorted(out.items()))


def _f(v, fmt="{:.2f}") -> str:
    return "-" if v is None else fmt.format(v)


def pickup_section(rows: list[dict]) -> list[str]:
    rows = [r for r in rows if setting(r)["noise"] == 0.0 and setting(r)["awake"] == 1.0]
    if not rows:
        return []
    lines = ["## Pick-up points", "",
             "Answers = data originations meant for the robot (every spatiotemporal one; border-response: "
             "flagged, heartbeat and flag-change messages); delivered = those its mote received and handed "
             "to the controller, pooled over the runs. Age = s from the reading to the robot's mote, mean "
             "over delivered answers; p90 = mean over runs of each run's 90th percentile. Mean speed = path "
             "length over travel time (m/s, mean over runs).", "",
             "| strategy | range | loss | top speed (m/s) | mean speed | pick-up | success | 95 % CI | answers | "
             "delivered | fraction | age (s) | age p90 (s) | held | expired | sent |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    groups = _groups(rows, ("strategy", "range", "loss", "speed", "pickup"))
    table = {g: summarise(rs) for g, rs in groups.items()}
    for (st, rg, ls, v, pk), s in table.items():
        lines.append(f"| {st} | {rg} | {ls:g} | {v:g} | {_f(s['speed'])} | {'on' if pk else 'off'} | "
                     f"{s['successes']}/{s['runs']} | "
                     f"{s['ci95'][0]:.2f}-{s['ci95'][1]:.2f} | {s['generated']} | {s['delivered']} | {_f(s['fraction'], '{:.3f}')} | "
                     f"{_f(s['age_s'])} | {_f(s['age_p90_s'])} | {s['held'] if pk else '-'} | {s['expired'] if pk else '-'} | {s['sent']:.0f} |")
    lines += ["", "Delivered fraction with pick-up points over without (on the same environments), per "
              "strategy, loss and speed:", ""]
    for (st, rg, ls, v, pk), rs in groups.items():
        off_rows = groups.get((st, rg, ls, v, False))
        if not pk or not off_rows:
            continue
        envs = {r["tags"]["env"] for r in rs} & {r["tags"]["env"] for r in off_rows}
        on = summarise([r for r in rs if r["tags"]["env"] in envs])
        off = summarise([r for r in off_rows if r["tags"]["env"] in envs])
        if on["fraction"] is not None and off["fraction"]:
            lines.append(f"- {st} {rg}, loss {ls:g}, {v:g} m/s, {len(envs)} environments: {on['fraction']:.3f} / "
                         f"{off['fraction']:.3f} = {on['fraction'] / off['fraction']:.2f}x; age {_f(on['age_s'])} s vs "
                         f"{_f(off['age_s'])} s; successes {on['successes']} vs {off['successes']}")
    lines += ["", "Per environment (s = success, else the cause; delivered fraction):", ""]
    cats = list(groups)
    lines += ["| env | " + " | ".join(f"{st} {rg} loss {ls:g} {v:g} {'on' if pk else 'off'}" for st, rg, ls, v, pk in cats)
              + " |",
              "|---|" + "---|" * len(cats)]
    envs = sorted({r["tags"]["env"] for r in rows}, key=env_order)
    for env in envs:
        cells = []
        for g in cats:
            hit = [r["result"] for r in groups[g] if r["tags"]["env"] == env]
            cells.append(" ".join(("s" if x["success"] else x["cause"].replace("_", " "))
                                  + f" {_f(x['answers']['delivered_fraction'])}" for x in hit) or "-")
        lines.append(f"| {env} | " + " | ".join(cells) + " |")
    return lines + [""]


def _common_envs(rows: list[dict]) -> list[dict]:
    """Per strategy and range that ran more than one (noise, awake) setting, only the
    environments every setting ran, so that the settings are compared on the same runs."""
    keep = []
    for rs in _groups(rows, ("strategy", "range")).values():
        sets = [{r["tags"]["env"] for r in g} for g in _groups(rs, ("noise", "awake")).values()]
        if len(sets) < 2:
            continue
        common = set.intersection(*sets)
        keep += [r for r in rs if r["tags"]["env"] in common]
    return keep


def sleep_noise_section(rows: list[dict]) -> list[str]:
    loss = NetworkConfig().loss
    rows = [r for r in rows if not setting(r)["pickup"] and setting(r)["speed"] < 0.34 and setting(r)["loss"] == loss]
    if not rows:
        return []
    rows = _common_envs(rows)
    lines = ["## Noise and sleep", "",
             "Per strategy, reading noise (std, degC) and awake fraction of the motes' radios. Energy per mote "
             "from its transmissions, receptions, idle listening and sleep (MICA2 figures, `network.energy`); "
             "mean mote power = its energy over the run's length; lifetime = time until the first mote's "
             "2 AA battery (27 kJ) would be empty at the rate it spent energy in the run (min and median over "
             "runs). Wake resends = packets sent again for neighbours that were asleep (mean per run). Each "
             "strategy's settings are compared on the environments all of them ran.", "",
             "| strategy | range | noise (degC) | awake | success | 95 % CI | delivered fraction | age (s) | sent | wake resends | max mote (J) | mean mote (mW) | max mote (mW) | lifetime min (h) | lifetime median (h) |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for (st, rg, nz, aw), rs in _groups(rows, ("strategy", "range", "noise", "awake")).items():
        s = summarise(rs)
        lines.append(f"| {st} | {rg} | {nz:g} | {100 * aw:.0f} % | {s['successes']}/{s['runs']} | "
                     f"{s['ci95'][0]:.2f}-{s['ci95'][1]:.2f} | {_f(s['fraction'], '{:.3f}')} | {_f(s['age_s'])} | "
                     f"{s['sent']:.0f} | {s['wake_resends']:.0f} | {_f(s['max_mote_j'])} | {_f(s['mean_mote_mw'])} | "
                     f"{_f(s['max_mote_mw'])} | {s['lifetime_h_min']:.0f} | {s['lifetime_h_median']:.0f} |")
    return lines + [""]


def markdown(rows: list[dict]) -> str:
    ok = [r for r in rows if r["status"] == "ok"]
    lines = ["# Pick-up points, noisy and sleeping motes", "",
             f"{len(ok)} runs ({len(rows) - len(ok)} failed). Success = reached the goal with the base always "
             "below the threshold; 95 % Wilson interval; messages sent = every transmission per run (mean).", ""]
    return "\n".join(lines + pickup_section(ok) + sleep_noise_section(ok))


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) < 2:
        print("usage: python -m experiments.study.network_features OUT DIR [DIR ...]", file=sys.stderr)
        return 2
    out, dirs = Path(argv[0]), argv[1:]
    rows = [r for d in dirs for r in load_rows(Path(d) / RESULTS_NAME)]
    write_atomic(out / "report.md", markdown(rows))
    print(f"network features: {len(rows)} runs -> {out / 'report.md'}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
