"""Whether recorded runs reproduce: re-run a seeded sample of a results file's rows from their own
configs (on Dask, as the sweep ran them) and compare each new result with its row, field by field.

A row records its whole config, so the same code gives the same result bytes; a difference means
the code changed since the row was written (or the row came from another machine's libraries).
"""
from __future__ import annotations

import math
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from experiments.study.grid import Job
from experiments.study.results import RESULTS_NAME, load_rows


@dataclass
class Difference:
    """One result field (dotted path into nested results, e.g. ``messages.sent``) of one row that
    came out otherwise on re-running; ``recorded`` or ``now`` is ``ABSENT`` for a field only one has."""

    key: str
    field: str
    recorded: object
    now: object

    @property
    def added(self) -> bool:
        """A field the row does not record (the code has added it since the row was written)."""
        return self.recorded is ABSENT

    @property
    def gap(self) -> float:
        """|now - recorded| for numbers (nan otherwise)."""
        a, b = self.recorded, self.now
        num = (int, float)
        if isinstance(a, num) and isinstance(b, num) and not isinstance(a, bool) and not isinstance(b, bool):
            return abs(float(b) - float(a))
        return math.nan

    def __str__(self) -> str:
        gap = f" ({self.gap:.3g})" if self.gap == self.gap else ""
        return f"{self.field} {self.recorded!r} -> {self.now!r}{gap}"


class _Absent:
    def __repr__(self) -> str:
        return "<absent>"


#: The value of a field a result does not hold.
ABSENT = _Absent()


@dataclass
class Reproduction:
    """The outcome: rows in the file, the sampled keys, and every field that differs. A row
    reproduces when every field it records comes out the same (fields added since are listed
    apart: ``added_fields``)."""

    source: Path
    rows: int
    sampled: list[str]
    differences: list[Difference] = field(default_factory=list)
    failed: list[str] = field(default_factory=list)  # sampled rows whose re-run failed (software errors)
    errors: dict = field(default_factory=dict)  # key -> the failed re-run's error message

    @property
    def changed(self) -> list[Difference]:
        """Differences in fields the rows record (changed values, or fields the code no longer gives)."""
        return [d for d in self.differences if not d.added]

    @property
    def differing_rows(self) -> list[str]:
        return sorted({d.key for d in self.changed})

    @property
    def added_fields(self) -> list[str]:
        """Fields the re-runs give that some sampled rows do not record."""
        return sorted({d.field for d in self.differences if d.added})

    @property
    def ok(self) -> bool:
        return not self.changed and not self.failed

    def summary(self) -> str:
        """A few lines: counts, each differing row's changed fields (recorded -> now), and the
        fields added since the rows were written."""
        n, bad = len(self.sampled), self.differing_rows
        lines = [f"reproduce: {self.source}: {n} of {self.rows} rows re-run: {n - len(bad) - len(self.failed)} "
                 f"reproduce every recorded field, {len(bad)} differ, {len(self.failed)} failed"]
        for key in bad:
            diffs = [d for d in self.changed if d.key == key]
            more = f" (+{len(diffs) - 4} more)" if len(diffs) > 4 else ""
            lines.append(f"  {key}: {', '.join(str(d) for d in diffs[:4])}{more}")
        lines.extend(f"  {key}: the re-run failed: {self.errors.get(key, 'no row')}" for key in self.failed)
        added = self.added_fields
        if added:
            rows = len({d.key for d in self.differences if d.added})
            shown = ", ".join(added[:8]) + (f" (+{len(added) - 8} more)" if len(added) > 8 else "")
            lines.append(f"  fields the code gives now that {rows} of the rows do not record (added since): {shown}")
        return "\n".join(lines)


def results_path(source: str | Path) -> Path:
    """``source`` as a results file: a ``.jsonl`` file, or a folder holding ``results.jsonl``."""
    p = Path(source)
    path = p / RESULTS_NAME if p.is_dir() else p
    if not path.is_file():
        raise ValueError(f"{source}: no results file here (a sweep folder with {RESULTS_NAME}, or a .jsonl file)")
    return path


def sample_rows(rows: list[dict], n: int, seed: int = 0) -> list[dict]:
    """``n`` of the ok rows (all if fewer), picked by a seeded generator, in the rows' order."""
    if n < 1:
        raise ValueError(f"--sample: must be >= 1, got {n}")
    ok = [r for r in rows if r.get("status") == "ok" and r.get("result") is not None]
    if len(ok) <= n:
        return ok
    pick = np.random.default_rng(np.random.SeedSequence(seed)).choice(len(ok), size=n, replace=False)
    return [ok[i] for i in sorted(pick.tolist())]


def _leaves(d: dict, prefix: str = "") -> dict:
    """Nested dicts and lists of dicts (a team's ``robots``) as {dotted path: leaf value}, list
    items by index (``robots.1.max_temperature_c``)."""
    out = {}
    for k, v in d.items():
        if isinstance(v, list) and v and all(isinstance(x, dict) for x in v):
            v = {str(i): x for i, x in enumerate(v)}
        if isinstance(v, dict) and v:
            out.update(_leaves(v, f"{prefix}{k}."))
        else:
            out[f"{prefix}{k}"] = v
    return out


def compare(recorded: dict, now: dict, key: str) -> list[Difference]:
    """The fields (dotted paths into nested dicts) of two results that differ: exact, since the
    same code gives the same bytes (NaN equals NaN)."""
    a_all, b_all = _leaves(recorded), _leaves(now)
    out = []
    for name in sorted(set(a_all) | set(b_all)):
        a, b = a_all.get(name, ABSENT), b_all.get(name, ABSENT)
        same = a == b or (isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b))
        if not same:
            out.append(Difference(key, name, a, b))
    return out


def reproduce(source: str | Path, n: int = 10, seed: int = 0, *, workers: int | None = None,
              scheduler: str | None = None, out: str | Path | None = None, progress: bool = True) -> Reproduction:
    """Re-run ``n`` sampled rows of ``source`` and compare. The new rows go to ``out`` (a fresh
    folder; by default a temporary one), never into the source file."""
    from experiments.study.runner import run_sweep

    path = results_path(source)
    rows = load_rows(path)
    picked = sample_rows(rows, n, seed)
    if not picked:
        raise ValueError(f"{path}: no finished (ok) rows to re-run")
    jobs = [Job(r["key"], r["config"], r.get("tags", {})) for r in picked]
    with tempfile.TemporaryDirectory(prefix="firenav-reproduce-") as tmp:
        dest = Path(out) if out is not None else Path(tmp)
        if dest.resolve() == path.parent.resolve():
            raise ValueError(f"--out: {dest} holds the rows being checked; choose another folder")
        run_sweep(jobs, dest, workers=workers, scheduler=scheduler, progress=progress)
        fresh = {r["key"]: r for r in load_rows(dest / RESULTS_NAME)}
    rep = Reproduction(path, len(rows), [r["key"] for r in picked])
    for r in picked:
        new = fresh.get(r["key"])
        if new is None or new["status"] != "ok":
            rep.failed.append(r["key"])
            err = (new or {}).get("error") or {}
            rep.errors[r["key"]] = f"{err.get('type', '?')}: {err.get('message', '')}" if err else "no row"
        else:
            rep.differences.extend(compare(r["result"], new["result"], r["key"]))
    return rep
