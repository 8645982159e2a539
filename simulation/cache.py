"""The user cache folder (computed fire fields and small results derived from them) and its pruning.

Folder: ``$FIRENAV_CACHE`` if set, else ``$XDG_CACHE_HOME/firenav``, else ``~/.cache/firenav``
(the XDG base-directory convention), whatever the current directory. Files are used
least-recently-first: a hit refreshes the file's mtime (``touch``) and ``prune`` keeps the newest
``keep`` files of a kind, so a folder that sees many environments stays bounded. How many fire
fields are kept: ``$FIRENAV_CACHE_KEEP``, default ``DEFAULT_KEEP``.
"""
from __future__ import annotations

import os
import sys
from pathlib import Path

#: Fire fields kept by default (a paper field is ~10-25 MB; the paper's grid uses 10).
DEFAULT_KEEP = 20


def cache_root() -> Path:
    """``$FIRENAV_CACHE``, else ``$XDG_CACHE_HOME/firenav``, else ``~/.cache/firenav``."""
    if os.environ.get("FIRENAV_CACHE"):
        return Path(os.environ["FIRENAV_CACHE"]).expanduser()
    xdg = os.environ.get("XDG_CACHE_HOME")
    base = Path(xdg).expanduser() if xdg and Path(xdg).is_absolute() else Path.home() / ".cache"
    return base / "firenav"


def keep_count() -> int:
    """How many fire fields the cache keeps: ``$FIRENAV_CACHE_KEEP`` (an integer >= 1) or
    ``DEFAULT_KEEP``; ValueError for anything else."""
    raw = os.environ.get("FIRENAV_CACHE_KEEP", "").strip()
    if not raw:
        return DEFAULT_KEEP
    try:
        n = int(raw)
    except ValueError:
        n = 0
    if n < 1:
        raise ValueError(f"FIRENAV_CACHE_KEEP: expected a whole number >= 1, got {raw!r}")
    return n


def touch(path: Path) -> None:
    """Mark ``path`` as just used (mtime now) so pruning keeps it; a read-only cache is left as is."""
    try:
        os.utime(path)
    except OSError:
        pass


def prune(folder: Path, pattern: str, keep: int, what: str = "files", quiet: bool = False) -> list[Path]:
    """Delete all but the ``keep`` most recently used files matching ``pattern`` in ``folder``;
    returns those deleted and, unless ``quiet``, says so on stderr. Files that vanish meanwhile
    (another process pruning) are skipped."""
    entries = []
    for p in Path(folder).glob(pattern):
        try:
            entries.append((p.stat().st_mtime, p.name, p))
        except OSError:
            continue
    entries.sort(reverse=True)
    removed = []
    for _, _, p in entries[keep:]:
        try:
            p.unlink()
            removed.append(p)
        except OSError:
            continue
    if removed and not quiet:
        print(f"cache: removed {len(removed)} least recently used {what} from {folder} (keeping {keep}; "
              f"FIRENAV_CACHE_KEEP sets how many)", file=sys.stderr)
    return removed
