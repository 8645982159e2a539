"""``firenav bench``: print every benchmark figure (``--json`` for one JSON object)."""
from __future__ import annotations

import json

from experiments.bench import AREAS, run_all, targets


def add_parser(sub) -> None:
    p = sub.add_parser("bench", help="measure speed and memory figures side by side")
    p.add_argument("--json", action="store_true",
                   help="print one JSON object instead of a table (targets under the key 'targets')")
    p.add_argument("--quick", action="store_true", help="shorter horizons (smoke test)")
    p.add_argument("--only", action="append", choices=AREAS, default=[], help="run only this area (repeatable)")
    p.set_defaults(func=main)


def main(args) -> int:
    results = run_all(quick=args.quick, only=tuple(args.only))
    goals = {area: targets(area) for area in results}
    if args.json:
        print(json.dumps({**results, "targets": {a: g for a, g in goals.items() if g}}, indent=2, sort_keys=True))
        return 0
    width = max((len(k) for r in results.values() for k in r), default=10)
    for area, figures in results.items():
        print(f"[{area}]")
        for k, v in figures.items():
            vs = f"{v:.4g}" if isinstance(v, float) else str(v)
            goal = goals[area].get(k)
            print(f"  {k:<{width}}  {vs:<10}  target {goal}" if goal else f"  {k:<{width}}  {vs}")
    return 0
