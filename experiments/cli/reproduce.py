"""``firenav reproduce DIR``: re-run a seeded sample of DIR's recorded runs from their own configs
and say whether each came out the same (exit status 1 if any differs or fails)."""
from __future__ import annotations

import sys


def add_parser(sub) -> None:
    p = sub.add_parser("reproduce", help="re-run a sample of a sweep's recorded runs and compare them with their rows",
                       description="Each sampled row is run again from the config it records (on Dask, as the "
                                   "sweep ran it) and its result compared field by field; the source file is "
                                   "never written. Exit status 1 if any row differs or its re-run fails.")
    p.add_argument("dir", metavar="DIR", help="sweep output folder (holding results.jsonl) or a results .jsonl file")
    p.add_argument("--sample", type=int, default=10, metavar="N", help="rows to re-run (default 10; all if fewer)")
    p.add_argument("--seed", type=int, default=0, metavar="S", help="seed of the sample (default 0)")
    p.add_argument("--out", metavar="DIR", help="keep the re-run rows in this new folder (default: a temporary one)")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, metavar="N", help="local worker processes (default: one per core)")
    where.add_argument("--scheduler", metavar="ADDRESS", help="use an existing Dask cluster")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=main)


def main(args) -> int:
    from experiments.study.reproduce import reproduce

    if args.workers is not None and args.workers < 1:
        raise ValueError(f"--workers: must be >= 1, got {args.workers}")
    rep = reproduce(args.dir, args.sample, args.seed, workers=args.workers, scheduler=args.scheduler, out=args.out,
                    progress=not args.no_progress)
    print(rep.summary(), file=sys.stdout)
    return 0 if rep.ok else 1
