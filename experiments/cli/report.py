"""``firenav report DIR``: rebuild the Figure 5 PNGs and report.md from DIR's results file."""
from __future__ import annotations

from pathlib import Path


def add_parser(sub) -> None:
    p = sub.add_parser("report", help="rebuild figures and report.md from a sweep's results (runs nothing)")
    p.add_argument("dir", metavar="DIR", help="sweep output folder (holding results.jsonl)")
    p.set_defaults(func=main)


def main(args) -> int:
    from experiments.study.report import write_report
    from experiments.study.results import RESULTS_NAME

    out = Path(args.dir)
    if not (out / RESULTS_NAME).is_file():
        raise ValueError(f"{out}: no {RESULTS_NAME} here (run `firenav sweep --out {out}` first)")
    written = write_report(out)
    print("\n".join(str(p) for p in written))
    return 0
