"""Atomic file output: a reader sees the old file or the whole new one, never a part.

Everything this project writes that a later run or a user reads (fire caches, environments,
results, reports, videos) goes through here: the data is written to a temporary file in the same
folder, then renamed over the target (``os.replace`` is atomic on POSIX). If writing fails, the
temporary file is removed and the target is left as it was.
"""
from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path
from typing import Iterator


@contextlib.contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """A temporary path beside ``path``; renamed to ``path`` when the block ends without error.

    The folder is created if missing; the file gets the usual permissions (0666 less umask).
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".part", dir=path.parent)
    os.close(fd)
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)
    try:
        yield Path(tmp)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def write_atomic(path: str | Path, data: str | bytes) -> Path:
    """Write ``data`` (text as UTF-8) to ``path`` atomically; returns ``path``."""
    with atomic_path(path) as tmp:
        tmp.write_bytes(data.encode() if isinstance(data, str) else data)
    return Path(path)


def writable_dir(path: str | Path) -> Path:
    """Create ``path`` if needed and check a file can be written there (ValueError if not)."""
    path = Path(path)
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ValueError(f"{path}: cannot create output folder ({exc.strerror})") from None
    if not os.access(path, os.W_OK | os.X_OK):
        raise ValueError(f"{path}: output folder is not writable")
    return path


def writable_file(path: str | Path) -> Path:
    """Check a file can be written at ``path`` (its folder is created if missing)."""
    path = Path(path)
    writable_dir(path.parent if str(path.parent) else ".")
    if path.exists() and not os.access(path, os.W_OK):
        raise ValueError(f"{path}: file is not writable")
    return path
