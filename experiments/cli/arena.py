"""``firenav arena``: the paper's real-robot test, without and with the network
(``experiments.scenarios``)."""
from __future__ import annotations

import sys

from experiments.cli.common import add_config_options, build_config
from experiments.jsonio import dumps
from experiments.scenarios import PAPER_TIMES_S, run_pair
from simulation.files import writable_dir, write_atomic


def add_parser(sub) -> None:
    p = sub.add_parser("arena", help="the paper's real-robot scenario, without and with the network")
    p.add_argument("--out", metavar="DIR", help="write both results as arena.json here")
    p.add_argument("--json", action="store_true", help="print both results as one JSON object")
    add_config_options(p)
    p.set_defaults(func=main)


def main(args) -> int:
    out = writable_dir(args.out) if args.out else None
    pair = run_pair(lambda cfg: build_config(args, base=cfg))
    if out is not None:
        write_atomic(out / "arena.json", dumps(pair) + "\n")
    if args.json:
        print(dumps(pair, compact=False))
        return 0
    print(f"speed cap calibrated to {pair['speed_cap_m_s']:.4f} m/s (straight route ~39 s as in the paper)")
    print(f"{'run':18s} {'time (s)':>9s} {'paper (s)':>9s} {'reached':>8s} {'entered square':>15s} {'max degC':>9s}")
    for name, paper in PAPER_TIMES_S.items():
        r = pair[name]
        print(f"{name:18s} {r['travel_time_s']:9.1f} {paper:9.1f} {str(r['reached']):>8s} "
              f"{str(r['entered_danger_square']):>15s} {r['max_temperature_c']:9.1f}")
    sys.stdout.flush()
    return 0
