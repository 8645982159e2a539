"""FDS temperature slices as a ``FireField`` (needs ``fdsreader``: ``pip install firenav[fds]``).

``import_slice(folder)`` reads the horizontal ``TEMPERATURE`` slice nearest the sensor height
from a complete FDS output folder (with its ``.smv``) and resamples it like the device import:
linear in time onto frames every ``frame_interval`` s, bilinear in space on the slice's grid
(clamped at its edges) onto the field's cell centres; nodes FDS left unwritten read as ambient.
``field_from_slice`` does the resampling for arrays already in hand.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from simulation.fire.fds.importer import FdsInput, _grid, frame_times, grid_settings
from simulation.fire.field import AMBIENT_C, FireField
from simulation.fire.model import FireParams, encode_excess


def _axis_weights(coords: np.ndarray, at: np.ndarray):
    """Indices (i0, i1) and weight of i1 for linear interpolation along a sorted axis, clamped."""
    if len(coords) == 1:
        z = np.zeros(len(at), np.int64)
        return z, z, np.zeros(len(at), np.float32)
    f = np.interp(at, coords, np.arange(len(coords), dtype=float))
    i0 = np.clip(np.floor(f).astype(np.int64), 0, len(coords) - 2)
    return i0, i0 + 1, (f - i0).astype(np.float32)


def field_from_slice(times, xs, ys, temps, bounds, cell: float = FireParams.cell,
                     frame_interval: float = FireParams.frame_interval, ambient_c: float = AMBIENT_C,
                     where: str = "FDS slice", meta=None) -> FireField:
    """FireField from slice temperatures ``temps`` (T, nx, ny) degC at ``times`` (T,) s on the
    increasing axes ``xs`` (nx,) and ``ys`` (ny,) m."""
    times, xs, ys = np.asarray(times, float), np.asarray(xs, float), np.asarray(ys, float)
    temps = np.asarray(temps, dtype=np.float32)
    temps = np.where(np.isfinite(temps), temps, np.float32(ambient_c))  # nodes FDS left unwritten (NaN)
    if temps.shape != (len(times), len(xs), len(ys)):
        raise ValueError(f"{where}: temperatures shaped {temps.shape}, expected {(len(times), len(xs), len(ys))}")
    if len(times) < 2 or np.any(np.diff(times) <= 0):
        raise ValueError(f"{where}: slice times must increase")
    if np.any(np.diff(xs) <= 0) or np.any(np.diff(ys) <= 0):
        raise ValueError(f"{where}: slice coordinates must increase")
    if times[0] > 1e-9:
        raise ValueError(f"{where}: output starts at {times[0]:g} s, not at 0 s")
    bounds, centres, (ny, nx) = _grid(bounds, cell, where)
    ft = frame_times(float(times[-1]), frame_interval, where)
    ix0, ix1, wx = _axis_weights(xs, centres[:, 0])
    iy0, iy1, wy = _axis_weights(ys, centres[:, 1])
    k = np.searchsorted(times, ft, side="right") - 1
    k = np.clip(k, 0, len(times) - 2)
    a = np.clip((ft - times[k]) / (times[k + 1] - times[k]), 0.0, 1.0).astype(np.float32)
    codes = np.empty((len(ft), ny * nx), np.uint16)
    for j in range(len(ft)):
        frame = temps[k[j]] + a[j] * (temps[k[j] + 1] - temps[k[j]])
        v = ((1 - wx) * (1 - wy) * frame[ix0, iy0] + wx * (1 - wy) * frame[ix1, iy0]
             + (1 - wx) * wy * frame[ix0, iy1] + wx * wy * frame[ix1, iy1])
        codes[j] = encode_excess(v - np.float32(ambient_c))
    return FireField(ft, None, bounds[:2], cell, ambient_c, bounds=bounds, codes=codes.reshape(len(ft), ny, nx),
                     meta=dict(meta or {}, kind="fds-slice", frame_interval=frame_interval))


def read_slice(folder: str | Path, z: float):
    """(times, xs, ys, temps (T, nx, ny)) of the horizontal TEMPERATURE slice nearest height z (m)."""
    folder = Path(folder)
    if not folder.is_dir() or not any(folder.glob("*.smv")):
        raise ValueError(f"{folder}: not a complete FDS output folder (no .smv file)")
    try:
        import fdsreader
    except ImportError:
        raise ValueError("slice import needs fdsreader: pip install 'firenav[fds]'") from None
    try:
        sim = fdsreader.Simulation(str(folder))
        candidates = []
        for slc in sim.slices.filter_by_quantity("TEMPERATURE"):
            coords = slc.get_coordinates()
            zc = np.atleast_1d(coords["z"])
            if len(zc) == 1:
                candidates.append((abs(float(zc[0]) - z), slc))
        if not candidates:
            raise ValueError(f"{folder}: no horizontal TEMPERATURE slice (add &SLCF PBZ=..., QUANTITY='TEMPERATURE')")
        slc = min(candidates, key=lambda c: c[0])[1]
        out = slc.to_global(masked=False, return_coordinates=True)
        data, coords = (out[0][0], out[1][0]) if isinstance(out[0], tuple) else out
        data = np.asarray(data, dtype=np.float32)
        return (np.asarray(slc.times, float), np.asarray(coords["x"], float), np.asarray(coords["y"], float),
                data.reshape(len(slc.times), len(coords["x"]), len(coords["y"])))
    except ValueError:
        raise
    except Exception as exc:  # fdsreader's own errors: a damaged or partial output folder
        raise ValueError(f"{folder}: fdsreader could not read the slices ({type(exc).__name__}: {exc})") from None


def import_slice(folder: str | Path, *, bounds=None, cell: float = FireParams.cell,
                 frame_interval: float = FireParams.frame_interval, z: float = FireParams.sensor_height,
                 ambient_c: float | None = None) -> FireField:
    """FireField from the temperature slice at height ``z`` (m) of an FDS output folder."""
    folder = Path(folder)
    fds_files = sorted(folder.glob("*.fds")) if folder.is_dir() else []
    fds = FdsInput(fds_files[0]) if len(fds_files) == 1 else None
    bounds, ambient_c = grid_settings(fds, bounds, ambient_c, str(folder), "the one .fds input in the folder")
    if not (math.isfinite(z)):
        raise ValueError(f"{folder}: slice height must be a number, got {z}")
    times, xs, ys, temps = read_slice(folder, z)
    return field_from_slice(times, xs, ys, temps, bounds, cell, frame_interval, ambient_c, str(folder),
                            meta={"source": str(folder)})
