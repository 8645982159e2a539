"""The results file of a sweep: JSON lines, one row per run, appended and fsynced as runs finish.

Why JSON lines (not Parquet or CSV): a row is the full nested result and config, which JSON
keeps as it is (CSV would flatten and quote it); a finished run costs one ``write`` of one line
plus an ``fsync``, never a rewrite (Parquet cannot append a row without rewriting its footer);
and a kill can only ever tear the *last* line, which is detectable (no newline, or not JSON) and
repaired by dropping it, so every whole row survives. It needs no extra dependency and is
readable with ``grep``/``jq``. Text is the project's JSON (``experiments.jsonio``: infinity as
``"inf"``).

Rows are written canonically (sorted keys, compact separators), so the same run gives the same
bytes; ``load_rows`` returns rows sorted by ``key``, so nothing depends on completion order.
"""
from __future__ import annotations

import fcntl
import json
import os
from pathlib import Path

from experiments.jsonio import dumps, loads

RESULTS_NAME = "results.jsonl"


def _parse(raw: bytes, path: Path) -> tuple[list[dict], int]:
    """Whole rows of ``raw`` and the byte length of the sound part (``len(raw)`` if not torn).

    A torn tail is what a kill or crash during the last append leaves: bytes after the last
    newline, or a last line that is not a JSON row. Any other bad line is a ``ValueError``.
    """
    rows: list[dict] = []
    good = raw.rfind(b"\n") + 1  # everything after the last newline is a torn tail
    lines = raw[:good].split(b"\n")[:-1]
    offset = 0
    for i, line in enumerate(lines):
        try:
            row = loads(line)
            ok = isinstance(row, dict) and "key" in row
        except (json.JSONDecodeError, UnicodeDecodeError):
            ok = False
        if not ok:
            if i == len(lines) - 1:
                return rows, offset  # a last line that is not a row: torn as well
            raise ValueError(f"{path}:{i + 1}: not a results row (corrupt file; only a torn last line is repaired)")
        rows.append(row)
        offset += len(line) + 1
    return rows, offset


def read_rows(path: str | Path) -> tuple[list[dict], bool]:
    """Every whole row of the results file at ``path`` (file order) and whether its tail is torn.

    A missing file has no rows. A corrupt line other than the last one is a ``ValueError``.
    """
    path = Path(path)
    try:
        raw = path.read_bytes()
    except FileNotFoundError:
        return [], False
    except OSError as exc:
        raise OSError(f"{path}: cannot read ({exc.strerror})") from None
    rows, offset = _parse(raw, path)
    return rows, offset < len(raw)


def load_rows(path: str | Path) -> list[dict]:
    """Whole rows of a results file (or of ``DIR/results.jsonl``), sorted by key; the last row of a key wins."""
    path = Path(path)
    if path.is_dir():
        path = path / RESULTS_NAME
    if not path.exists():
        raise ValueError(f"{path}: no results file")
    rows, _ = read_rows(path)
    by_key = {r["key"]: r for r in rows}
    return [by_key[k] for k in sorted(by_key)]


def repair(path: str | Path) -> int:
    """Cut a torn tail off ``path`` in place, keeping every whole row byte for byte; returns bytes cut."""
    path = Path(path)
    try:
        raw = path.read_bytes()
    except FileNotFoundError:
        return 0
    _, offset = _parse(raw, path)
    if offset == len(raw):
        return 0
    with open(path, "r+b") as fh:
        fh.truncate(offset)
        fh.flush()
        os.fsync(fh.fileno())
    return len(raw) - offset


def _fsync_dir(d: Path) -> None:
    fd = os.open(d, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


class ResultsWriter:
    """Appends rows to a results file, one ``write`` + ``fsync`` per row, under an exclusive lock.

    The lock (``flock`` on the file) keeps a second sweep from writing the same folder at once.
    Use as a context manager.
    """

    def __init__(self, path: str | Path):
        self.path = Path(path)
        self._fh = None

    def __enter__(self) -> "ResultsWriter":
        try:
            self._fh = open(self.path, "ab")
        except OSError as exc:
            raise OSError(f"{self.path}: cannot write ({exc.strerror})") from None
        try:
            fcntl.flock(self._fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            self._fh.close()
            raise ValueError(f"{self.path}: another sweep is writing this folder") from None
        _fsync_dir(self.path.parent)
        return self

    def append(self, row: dict) -> None:
        """Write ``row`` as one whole line and make it durable before returning."""
        data = (dumps(row) + "\n").encode()
        self._fh.write(data)  # unbuffered-enough: flushed and fsynced right away
        self._fh.flush()
        os.fsync(self._fh.fileno())

    def __exit__(self, *exc) -> None:
        if self._fh is not None:
            self._fh.close()
            self._fh = None
