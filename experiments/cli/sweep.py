"""``firenav sweep``: the paper's Figure 5 grid (or your own) on Dask, then its report."""
from __future__ import annotations

import sys

from experiments.cli.common import add_config_options, build_config
from simulation.files import writable_dir
from experiments.config import STRATEGIES


def add_parser(sub) -> None:
    p = sub.add_parser(
        "sweep", help="run a grid of episodes on Dask (default: the paper's 340-run Figure 5 grid)",
        description="Each finished run is appended to DIR/results.jsonl; --resume skips recorded runs. "
                    "Then --videos K renders K picked runs into DIR/videos, and DIR/report.md, DIR/report.html "
                    "and the Figure 5 PNGs are written.")
    p.add_argument("--envs", metavar="IDS", help="environments, e.g. 0-9, 0,3,5-7 or real-robot-arena (default 0-9)")
    p.add_argument("--roadmaps", type=int, metavar="N", help="roadmaps per environment, roadmap seeds 0..N-1 (default 2)")
    p.add_argument("--strategies", metavar="LIST", help="comma list of onboard, spatiotemporal, border (default all)")
    p.add_argument("--ranges", metavar="LIST", help="query ranges in m, e.g. 15,20,50,global (default the paper's)")
    p.add_argument("--robots", metavar="LIST", help="team sizes, e.g. 1,2,4 (run.robots; default 1)")
    p.add_argument("--share", metavar="LIST", help="for teams: none, network or none,network (run.share; default none)")
    p.add_argument("--out", metavar="DIR", default="out/sweep", help="output folder (default out/sweep)")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, metavar="N", help="local worker processes (default: one per core)")
    where.add_argument("--scheduler", metavar="ADDRESS", help="use an existing Dask cluster, e.g. tcp://host:8786")
    p.add_argument("--resume", action="store_true", help="continue DIR's results file, skipping recorded runs")
    p.add_argument("--preset", choices=("faults",), help="faults: the fault matrix of mote failures, loss and lies")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--videos", type=int, metavar="K", default=0,
                   help="then render videos of K picked runs (fastest safe arrival and worst failure per "
                        "strategy, an on-board vs border-response pair) into DIR/videos, on the same workers")
    add_config_options(p)
    p.set_defaults(func=main)


def jobs_from_args(args):
    """The sweep's runs from the command line (checked before anything is started)."""
    from experiments.study import grid

    base = build_config(args)
    kw = {
        "envs": parse_envs(args.envs) if args.envs else None,
        "roadmaps": args.roadmaps,
        "strategies": parse_strategies(args.strategies) if args.strategies else None,
        "ranges": parse_ranges(args.ranges) if args.ranges else None,
    }
    if args.workers is not None and args.workers < 1:
        raise ValueError(f"--workers: must be >= 1, got {args.workers}")
    team = {"robots": parse_robots(args.robots) if args.robots else (1,),
            "shares": parse_shares(args.share) if args.share else ("none",)}
    if args.preset == "faults":
        if args.robots or args.share:
            raise ValueError("--robots/--share: not with --preset faults")
        return grid.fault_grid(**kw, base=base)
    defaults = {"envs": grid.PAPER_ENVS, "roadmaps": grid.PAPER_ROADMAPS, "strategies": STRATEGIES,
                "ranges": grid.PAPER_RANGES}
    return grid.grid(**{k: v if v is not None else defaults[k] for k, v in kw.items()}, base=base, **team)


def main(args) -> int:
    from experiments.study import report, runner
    from experiments.study.picks import pick_runs

    jobs = jobs_from_args(args)
    pick_runs([], args.videos)  # a bad --videos fails before anything is run
    out = writable_dir(args.out)
    client = runner.make_client(args.workers, args.scheduler) if args.videos else None
    try:
        s = runner.run_sweep(jobs, out, workers=args.workers, scheduler=args.scheduler, client=client,
                             resume=args.resume, progress=not args.no_progress)
        print(f"sweep: {s.total} runs in the grid, {s.skipped} already recorded, {s.done} run now "
              f"({s.failed} failed) in {s.wall_s:.0f} s -> {s.results}", file=sys.stderr)
        if args.videos:
            from experiments.study.results import load_rows
            from experiments.study.videos import render_videos, summary

            print(summary(render_videos(load_rows(out), out, args.videos, client=client,
                                        progress=not args.no_progress)), file=sys.stderr)
    finally:
        if client is not None:
            runner.close_client(client)
    written = report.write_report(out)
    print(f"sweep: report written: {', '.join(str(p) for p in written)}", file=sys.stderr)
    return 0


def parse_envs(text: str) -> list[str]:
    """``"0-9"``, ``"0,3,5-7"`` or names (``"real-robot-arena"``) -> environment ids, in order."""
    from simulation.environment import by_name

    out: list[str] = []
    for part in str(text).split(","):
        part = part.strip()
        if not part:
            raise ValueError(f"--envs {text!r}: empty item")
        lo, dash, hi = part.partition("-")
        if dash and lo.strip().isdigit() and hi.strip().isdigit():
            a, b = int(lo), int(hi)
            if a > b:
                raise ValueError(f"--envs {text!r}: range {part} is empty")
            ids = [str(i) for i in range(a, b + 1)]
        else:
            ids = [part]
        for i in ids:
            try:
                by_name(i)
            except (ValueError, KeyError) as exc:
                raise ValueError(f"--envs {text!r}: {exc}") from None
            if i not in out:
                out.append(i)
    return out


def parse_ranges(text: str) -> list[float]:
    """``"15,20,global"`` -> query ranges in m (``inf`` for global)."""
    from experiments.config import parse_value

    out = []
    for part in str(text).split(","):
        v = parse_value(part.strip())
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not v > 0:
            raise ValueError(f"--ranges {text!r}: {part.strip()!r} is not a range in m > 0 or 'global'")
        out.append(float(v))
    return out


def parse_strategies(text: str) -> list[str]:
    out = [s.strip() for s in str(text).split(",")]
    for s in out:
        if s not in STRATEGIES:
            raise ValueError(f"--strategies {text!r}: {s!r} is not one of {', '.join(STRATEGIES)}")
    return out


def parse_robots(text: str) -> tuple[int, ...]:
    """``"1,2,4"`` -> team sizes (integers >= 1, no repeats)."""
    out = []
    for part in str(text).split(","):
        part = part.strip()
        if not part.isdigit() or int(part) < 1 or int(part) > 64:
            raise ValueError(f"--robots {text!r}: {part!r} is not a team size in 1..64")
        if int(part) in out:
            raise ValueError(f"--robots {text!r}: {part} repeated")
        out.append(int(part))
    return tuple(out)


def parse_shares(text: str) -> tuple[str, ...]:
    """``"none,network"`` -> ``run.share`` modes."""
    from experiments.config import SHARES

    out = tuple(s.strip() for s in str(text).split(","))
    for s in out:
        if s not in SHARES:
            raise ValueError(f"--share {text!r}: {s!r} is not one of {', '.join(SHARES)}")
    if len(set(out)) != len(out):
        raise ValueError(f"--share {text!r}: repeated")
    return out
