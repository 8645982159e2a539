"""``firenav fire``: compute (or load) an environment's fire, print its figures, write snapshots."""
from __future__ import annotations

import json
import sys
from pathlib import Path

from experiments.config import RunSection
from simulation.environment import by_name
from simulation.fire.field import cache_path, fire_for
from simulation.fire.figures import DEFAULT_TIMES_S, montage, snapshots
from simulation.fire.metrics import fire_metrics
from simulation.fire.model import FireParams


def add_parser(sub) -> None:
    p = sub.add_parser("fire", help="compute or load an environment's fire; figures and snapshot images")
    p.add_argument("--env", default="0", help="environment id (0..9 the paper's) or scenario name (default 0)")
    p.add_argument("--seed", type=int, default=0, help="fire seed (fuel heterogeneity), default 0")
    p.add_argument("--out", type=Path, help="folder for snapshot PNGs (Figure-4 style) and metrics.json")
    p.add_argument("--times", type=float, nargs="+", default=list(DEFAULT_TIMES_S), help="snapshot times (s)")
    p.add_argument("--json", action="store_true", help="print the figures as one JSON object")
    p.add_argument("--wind", type=float, nargs=2, metavar=("U_EAST", "U_NORTH"), default=(0.0, 0.0),
                   help="wind vector (m/s), default 0 0")
    p.add_argument("--cache-dir", type=Path, help="cache folder (default: see `firenav config --show`)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=main)


def main(args) -> int:
    env = by_name(args.env)
    if args.seed < 0:
        raise ValueError(f"--seed must be >= 0, got {args.seed}")
    for t in args.times:
        if not 0.0 <= t:
            raise ValueError(f"--times must be >= 0 s, got {t}")
    params = FireParams(wind=(float(args.wind[0]), float(args.wind[1])))
    field = fire_for(env, params, seed=args.seed, cache_dir=args.cache_dir, progress=not args.no_progress)
    threshold = RunSection().safety_threshold
    figures = fire_metrics(field, env, threshold)
    figures["cache_file"] = str(cache_path(env, params, args.seed, args.cache_dir))
    if args.out is not None:
        try:
            args.out.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise OSError(f"cannot create output folder {args.out}: {exc.strerror}") from None
        paths = snapshots(field, env, args.out, threshold, times=args.times)
        paths.append(montage(field, env, args.out / f"{env.name}-montage.png", threshold, times=args.times))
        (args.out / f"{env.name}-metrics.json").write_text(json.dumps(figures, indent=2) + "\n")
        figures["images"] = [str(p) for p in paths]
    if args.json:
        print(json.dumps(figures))
    else:
        width = max(len(k) for k in figures)
        for k, v in figures.items():
            if k == "images":
                v = f"{len(v)} PNG files in {args.out}"
            print(f"{k:<{width}}  {v:.4g}" if isinstance(v, float) else f"{k:<{width}}  {v}")
    sys.stdout.flush()
    return 0
