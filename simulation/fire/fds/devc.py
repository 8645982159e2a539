"""FDS device output (``CHID_devc.csv``): reading and writing.

Layout, as FDS writes it: line 1 the units (``s,C,C,...``), line 2 the column names, the first
``FDS Time`` (older versions: ``Time``) and then the device IDs in double quotes, then one row of
numbers per output time. Times must increase strictly.
"""
from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from simulation.files import write_atomic
from simulation.fire.fds.namelist import read_text

TIME_NAMES = ("FDS Time", "Time")


@dataclass(frozen=True)
class DevcTable:
    """A device file: times (R,) s, values (R, N) in ``units``, one column per device ``names``."""

    path: Path
    time_name: str
    names: tuple[str, ...]
    units: tuple[str, ...]
    times: np.ndarray
    values: np.ndarray

    def column(self, name: str) -> np.ndarray:
        return self.values[:, self.names.index(name)]


def _fields(line: str) -> list[str]:
    return [f.strip() for f in next(csv.reader([line], skipinitialspace=True))] if line.strip() else []


def read_devc_csv(path: str | Path) -> DevcTable:
    """Read an FDS device CSV; ValueError naming the file and line for any layout problem."""
    path = Path(path)
    lines = read_text(path).splitlines()
    if len(lines) < 2:
        raise ValueError(f"{path}: missing header lines (an FDS device file starts with a units line and a names line)")
    units, names = _fields(lines[0]), _fields(lines[1])
    if not units or units[0] != "s":
        found = lines[0].strip()[:40]
        raise ValueError(f"{path}: line 1 is not a units line (expected 's,...', found {found!r}); "
                         "missing header lines")
    if not names or names[0] not in TIME_NAMES:
        found = lines[1].strip()[:40]
        raise ValueError(f"{path}: line 2 is not a names line starting with 'FDS Time' or 'Time' (found {found!r})")
    if len(units) != len(names):
        raise ValueError(f"{path}: line 1 has {len(units)} units but line 2 has {len(names)} names")
    seen = set()
    for n in names[1:]:
        if n in seen:
            raise ValueError(f"{path}: line 2: device {n!r} appears twice")
        seen.add(n)
    ncol = len(names)
    rows = []
    lineno = []
    for k, line in enumerate(lines[2:], start=3):
        if not line.strip():
            continue
        parts = line.split(",")
        if len(parts) != ncol:
            raise ValueError(f"{path}: line {k} has {len(parts)} columns, expected {ncol}")
        try:
            row = [float(p) for p in parts]
        except ValueError:
            bad = next(p for p in parts if not _is_number(p))
            raise ValueError(f"{path}: line {k}: {bad.strip()!r} is not a number") from None
        if not all(math.isfinite(v) for v in row):
            raise ValueError(f"{path}: line {k}: a value is not finite")
        rows.append(row)
        lineno.append(k)
    if not rows:
        raise ValueError(f"{path}: no data rows after the two header lines")
    data = np.asarray(rows, dtype=float)
    times = data[:, 0]
    back = np.flatnonzero(np.diff(times) <= 0)
    if back.size:
        i = int(back[0]) + 1
        raise ValueError(f"{path}: line {lineno[i]}: time {times[i]:g} s does not increase "
                         f"(previous row {times[i - 1]:g} s)")
    return DevcTable(path, names[0], tuple(names[1:]), tuple(units[1:]), times, data[:, 1:])


def _is_number(s: str) -> bool:
    try:
        float(s)
        return True
    except ValueError:
        return False


def fds_number(v: float) -> str:
    """A number as FDS prints it in CSV files: `` 2.0000000E+001`` (15 characters)."""
    if v == 0:
        return " 0.0000000E+000"
    e = math.floor(math.log10(abs(v)))
    m = v / 10.0**e
    if abs(round(m, 7)) >= 10.0:
        m, e = m / 10.0, e + 1
    return f"{m:10.7f}E{e:+04d}"


def format_devc_csv(times, names, values, units="C") -> str:
    """The text of a device CSV in FDS's layout (``values`` (R, N), one unit or one per column)."""
    times = np.asarray(times, dtype=float)
    values = np.asarray(values, dtype=float).reshape(len(times), len(names))
    units = [units] * len(names) if isinstance(units, str) else list(units)
    for n in names:
        if '"' in n or "\n" in n:
            raise ValueError(f"device name {n!r}: no quotes or line breaks allowed")
    out = [",".join(["s"] + units), ",".join(["FDS Time"] + [f'"{n}"' for n in names])]
    for t, row in zip(times, values):
        out.append(",".join([fds_number(float(t))] + [fds_number(float(v)) for v in row]))
    return "\n".join(out) + "\n"


def write_devc_csv(path: str | Path, times, names, values, units="C") -> Path:
    """Write a device CSV in FDS's layout, atomically."""
    return write_atomic(path, format_devc_csv(times, names, values, units))
