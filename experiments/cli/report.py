"""``firenav report DIR``: rebuild the Figure 5 PNGs, report.md and report.html from DIR's results
file; ``--videos K`` first renders the videos of K picked runs (the only thing it runs)."""
from __future__ import annotations

import sys
from pathlib import Path


def add_parser(sub) -> None:
    p = sub.add_parser("report", help="rebuild figures, report.md and report.html from a sweep's results",
                       description="Runs nothing unless --videos K is given: then K picked runs are run again "
                                   "to render their videos into DIR/videos (on Dask) before the report is written.")
    p.add_argument("dir", metavar="DIR", help="sweep output folder (holding results.jsonl)")
    p.add_argument("--videos", type=int, metavar="K",
                   help="render videos of K picked runs (fastest safe arrival and worst failure per strategy, "
                        "an on-board vs border-response pair) into DIR/videos first")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, metavar="N", help="local worker processes for --videos (default: one per core)")
    where.add_argument("--scheduler", metavar="ADDRESS", help="use an existing Dask cluster for --videos")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=main)


def main(args) -> int:
    from experiments.study.report import write_report
    from experiments.study.results import RESULTS_NAME

    out = Path(args.dir)
    if not (out / RESULTS_NAME).is_file():
        raise ValueError(f"{out}: no {RESULTS_NAME} here (run `firenav sweep --out {out}` first)")
    if args.workers is not None and args.workers < 1:
        raise ValueError(f"--workers: must be >= 1, got {args.workers}")
    if args.videos is not None:
        from experiments.study.picks import pick_runs
        from experiments.study.results import load_rows
        from experiments.study.videos import render_videos, summary

        rows = load_rows(out)
        pick_runs(rows, args.videos)  # a bad K fails before a cluster is started
        print(summary(render_videos(rows, out, args.videos, workers=args.workers, scheduler=args.scheduler,
                                    progress=not args.no_progress)), file=sys.stderr)
    written = write_report(out)
    print("\n".join(str(p) for p in written))
    return 0
