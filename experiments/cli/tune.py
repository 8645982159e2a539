"""``firenav tune``: search the tracking controller's gains by driving the MuJoCo robot over a suite
of reference paths (``experiments.tuning.tune``, ``experiments.tuning.reference_paths``).

Writes the tuned gains as TOML (``--out``; read by ``firenav run --controller FILE`` and the
sweep), a Markdown before/after table per path (``--table``) and a PNG of the tracking error
along each path for the start and the tuned gains (``--plot``); the last two default to the
``--out`` name with ``.md`` / ``.png``.
"""
from __future__ import annotations

import os
import sys

from experiments.study.runner import close_client, make_client

DEFAULT_BUDGET = 200


def add_parser(subparsers) -> None:
    p = subparsers.add_parser(
        "tune", help="tune the tracking controller's gains in physics",
        description="Differential evolution over the tracking gains, each candidate scored by "
                    "driving the MuJoCo robot over a suite of reference paths.")
    p.add_argument("--budget", type=int, default=DEFAULT_BUDGET, metavar="N",
                   help=f"score evaluations the search may spend (default {DEFAULT_BUDGET}, at least 10)")
    p.add_argument("--paths", default="full", metavar="SUITE",
                   help="suite 'small' or 'full' (default), or comma-separated path names")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, default=None, metavar="N",
                       help="local Dask worker processes (default: one per core; 0: no Dask, in this process)")
    where.add_argument("--scheduler", metavar="ADDRESS", help="an existing Dask scheduler to use")
    p.add_argument("--out", default="tuned_gains.toml", metavar="FILE", help="gains TOML to write")
    p.add_argument("--table", metavar="FILE", help="before/after Markdown table (default: --out with .md)")
    p.add_argument("--plot", metavar="FILE", help="tracking-error plot PNG (default: --out with .png)")
    p.add_argument("--seed", type=int, default=0, metavar="S", help="search seed (default 0)")
    p.add_argument("--start", metavar="FILE", help="gains TOML to start from (default: the code's defaults)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=run)


def command_line(args) -> str:
    """The canonical command that reproduces this run (worker count does not change results)."""
    parts = ["firenav tune", f"--budget {args.budget}", f"--paths {args.paths}", f"--seed {args.seed}"]
    if args.start:
        parts.append(f"--start {args.start}")
    parts.append(f"--scheduler {args.scheduler}" if args.scheduler else
                 f"--workers {args.workers if args.workers is not None else os.cpu_count()}")
    parts.append(f"--out {args.out}")
    parts += [f"--{k} {getattr(args, k)}" for k in ("table", "plot") if getattr(args, k)]
    return " ".join(parts)


def run(args) -> int:
    from simulation.files import writable_file
    from experiments.tuning.reference_paths import suite
    from experiments.tuning.tune import (TUNED, Evaluator, gains_dict, gains_toml, load_gains, plan_budget, plot,
                                         table, total, tune)
    from simulation.controller import TrackingGains

    pop, gens = plan_budget(args.budget)
    if args.seed < 0:
        raise ValueError(f"--seed: must be >= 0, got {args.seed}")
    if args.workers is not None and args.workers < 0:
        raise ValueError(f"--workers: must be >= 0, got {args.workers}")
    start = load_gains(args.start) if args.start else TrackingGains()
    out = writable_file(args.out)
    table_path = writable_file(args.table or out.with_suffix(".md"))
    plot_path = writable_file(args.plot or out.with_suffix(".png"))
    paths = suite(args.paths)

    client = None if args.workers == 0 and not args.scheduler else make_client(args.workers, args.scheduler)
    try:
        ev = Evaluator(paths, client=client)
        result = tune(ev, args.budget, start, args.seed, progress=not args.no_progress)
        before, after = ev.run([start, result.best], trace=True)
    finally:
        if client is not None:
            close_client(client)
    if abs(total(after) - result.best_score) > 1e-9:
        print(f"firenav tune: warning: re-evaluated tuned score {total(after):.6f} differs from the "
              f"search's {result.best_score:.6f}", file=sys.stderr)

    names = ", ".join(p.name for p in paths)
    header = [
        "Tracking gains from a tuning run (experiments/tune.py: differential evolution over",
        "simulation.controller.GAIN_BOUNDS, MuJoCo drives over reference paths).",
        f"command: {command_line(args)}",
        f"budget: {args.budget} score evaluations (used {result.evaluations}: population {pop} x "
        f"{gens + 1} generations), seed {args.seed}",
        f"suite: {args.paths} ({names})",
        f"score (mean over the suite, lower is better): start {total(before):.6f} -> tuned {total(after):.6f}",
        f"tuned: {', '.join(TUNED)}; the others are kept from the start gains",
    ]
    out.write_text(gains_toml(result.best, header))
    tab = table(before, after)
    best = gains_dict(result.best)
    gains_rows = ["| gain | start | tuned |", "|---|---|---|"] + [
        f"| {k} | {v:g} | {best[k]:g} |" for k, v in gains_dict(start).items()]
    table_path.write_text("# Controller tuning: start vs tuned gains\n\n"
                          + "".join(f"    {h}\n" for h in header) + "\n" + tab + "\n"
                          + "\n".join(gains_rows) + "\n\n"
                          + f"Plot of the tracking error along each path: `{plot_path.name}`.\n"
                          "Score terms and weights: `experiments/tune.py` module docstring.\n")
    plot(paths, before, after, plot_path)
    print(tab, end="")
    print(f"score {total(before):.4f} -> {total(after):.4f} in {result.evaluations} evaluations; "
          f"wrote {out}, {table_path}, {plot_path}")
    return 0
