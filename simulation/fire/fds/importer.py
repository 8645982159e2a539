"""FDS output as a ``FireField``: thermocouple devices (CSV) or, with ``fdsreader``, slices.

Resampling onto the field's grid (square cells of ``cell`` m over ``bounds``) and times (every
``frame_interval`` s from 0 to the last whole frame within the output):

* time: linear between output rows, per device (so at every frame time a device's value is
  the CSV's straight-line interpolation between its two neighbouring rows);
* space (devices): inverse-distance weights (power 2) over the 4 nearest devices of each cell
  centre; a device exactly at a cell centre gives that cell its own value. Devices must have
  distinct (x, y); their z is not used (the exporter puts them all at sensor height);
* space (slices): bilinear on the slice's own regular grid, clamped at its edges.

Values are stored as the field stores them (1/16 K steps above ambient; below ambient reads as
ambient). Ambient is the input's ``&MISC TMPA`` (FDS's default 20 degC). No ignition or burn-out
times are known from FDS output: ``t_ignite`` / ``t_burnout`` stay infinite.
"""
from __future__ import annotations

import fnmatch
import math
from pathlib import Path

import numpy as np

from simulation.fire.fds.devc import read_devc_csv
from simulation.fire.fds.namelist import device_positions, header_value, mesh_extent, parse_groups, read_text
from simulation.fire.field import AMBIENT_C, FireField
from simulation.fire.model import FireParams, encode_excess, env_digest, grid_shape

NEIGHBOURS = 4
CELSIUS = ("C", "DEGC", "°C")


class FdsInput:
    """The parts of an FDS input file the importer needs (parsed once)."""

    def __init__(self, path: Path):
        self.path = Path(path)
        self.text = read_text(self.path)
        self.groups = parse_groups(self.text, where=str(self.path))
        heads = [g for g in self.groups if g.name == "HEAD"]
        self.chid = str(heads[0].get("CHID")) if heads and heads[0].get("CHID") is not None else None
        tmpa = [g.get("TMPA") for g in self.groups if g.name == "MISC" and g.get("TMPA") is not None]
        self.ambient_c = float(tmpa[0]) if tmpa else AMBIENT_C
        self.devices = device_positions(self.groups, str(self.path))

    def bounds(self) -> tuple[float, float, float, float] | None:
        """The arena bounds the exporter recorded, else the extent of the MESH lines."""
        recorded = header_value(self.text, "bounds")
        if recorded:
            try:
                b = tuple(float(v) for v in recorded.split())
                if len(b) == 4:
                    return b
            except ValueError:
                pass
        return mesh_extent(self.groups, str(self.path))


def grid_settings(fds: FdsInput | None, bounds, ambient_c, where: str, keep: str):
    """(bounds, ambient degC) of an import: those given, else the FDS input's; ValueError
    naming ``where`` when there are no bounds (``keep``: which input would have given them)."""
    if bounds is None:
        bounds = fds.bounds() if fds is not None else None
        if bounds is None:
            raise ValueError(f"{where}: no grid bounds (give them, or keep {keep})")
    if ambient_c is None:
        ambient_c = fds.ambient_c if fds is not None else AMBIENT_C
    return bounds, ambient_c


def find_outputs(source: str | Path) -> tuple[Path, Path | None]:
    """(device CSV, matching .fds or None) for a folder of FDS output or a ``_devc.csv`` path."""
    src = Path(source)
    if src.is_file():
        csv_path = src
    elif src.is_dir():
        found = sorted(src.glob("*_devc.csv"))
        if not found:
            raise ValueError(f"{src}: no FDS device file (*_devc.csv) in this folder")
        if len(found) > 1:
            raise ValueError(f"{src}: several device files ({', '.join(p.name for p in found)}); give one of them")
        csv_path = found[0]
    else:
        raise ValueError(f"{src}: no such file or folder")
    chid = csv_path.name[:-len("_devc.csv")] if csv_path.name.endswith("_devc.csv") else csv_path.stem
    fds = csv_path.with_name(chid + ".fds")
    if fds.is_file():
        return csv_path, fds
    for other in sorted(csv_path.parent.glob("*.fds")):
        if f"CHID='{chid}'" in read_text(other).replace('"', "'").replace(" ", ""):
            return csv_path, other
    return csv_path, None


def frame_times(t_last: float, frame_interval: float, where: str) -> np.ndarray:
    """0, dt, 2 dt, ... up to the last whole frame at or before ``t_last`` (s)."""
    if not (math.isfinite(frame_interval) and frame_interval > 0):
        raise ValueError(f"{where}: frame interval must be > 0 s, got {frame_interval}")
    n = int(math.floor(t_last / frame_interval + 1e-9))
    if n < 1:
        raise ValueError(f"{where}: output covers {t_last:g} s, less than one frame interval ({frame_interval:g} s)")
    return np.arange(n + 1) * frame_interval


def idw_weights(sites: np.ndarray, points: np.ndarray, k: int = NEIGHBOURS) -> tuple[np.ndarray, np.ndarray]:
    """(index (P, k), weight (P, k)): inverse-square-distance weights of the k nearest sites."""
    from scipy.spatial import cKDTree

    k = min(k, len(sites))
    dist, idx = cKDTree(sites).query(points, k=k)
    dist, idx = dist.reshape(len(points), k), idx.reshape(len(points), k)
    exact = dist[:, 0] <= 1e-9
    w = 1.0 / np.maximum(dist, 1e-12) ** 2
    w[exact] = 0.0
    w[exact, 0] = 1.0
    return idx, (w / w.sum(axis=1, keepdims=True)).astype(np.float32)


def _grid(bounds, cell: float, where: str):
    x0, y0, x1, y1 = (float(b) for b in bounds)
    if not (x1 > x0 and y1 > y0):
        raise ValueError(f"{where}: empty grid bounds {tuple(bounds)}")
    if not (math.isfinite(cell) and cell > 0):
        raise ValueError(f"{where}: cell must be > 0 m, got {cell}")
    ny, nx = grid_shape((x0, y0, x1, y1), cell)
    xs = x0 + (np.arange(nx) + 0.5) * cell
    ys = y0 + (np.arange(ny) + 0.5) * cell
    X, Y = np.meshgrid(xs, ys)
    return (x0, y0, x1, y1), np.column_stack([X.ravel(), Y.ravel()]), (ny, nx)


def field_from_devices(times, values, sites, bounds, cell: float, frame_interval: float, ambient_c: float,
                       where: str = "FDS devices", meta=None) -> FireField:
    """FireField from device readings ``values`` (R, N) degC at ``times`` (R,) s and ``sites`` (N, 2) m."""
    times, values, sites = np.asarray(times, float), np.asarray(values, float), np.asarray(sites, float)
    if times[0] > 1e-9:
        raise ValueError(f"{where}: output starts at {times[0]:g} s, not at 0 s")
    bounds, centres, (ny, nx) = _grid(bounds, cell, where)
    ft = frame_times(float(times[-1]), frame_interval, where)
    per_frame = np.empty((len(ft), values.shape[1]), np.float32)
    for j in range(values.shape[1]):
        per_frame[:, j] = np.interp(ft, times, values[:, j])
    idx, w = idw_weights(sites, centres)
    codes = np.empty((len(ft), ny * nx), np.uint16)
    chunk = max(1, 2_000_000 // max(1, idx.size))
    for a in range(0, len(ft), chunk):
        block = per_frame[a:a + chunk]
        cells = np.einsum("tpk,pk->tp", block[:, idx], w)
        codes[a:a + chunk] = encode_excess(cells - np.float32(ambient_c))
    return FireField(ft, None, bounds[:2], cell, ambient_c, bounds=bounds, codes=codes.reshape(len(ft), ny, nx),
                     meta=dict(meta or {}, kind="fds", frame_interval=frame_interval))


def import_devc(source: str | Path, *, bounds=None, cell: float = FireParams.cell,
                frame_interval: float = FireParams.frame_interval, devices: str = "*",
                positions: dict | None = None, ambient_c: float | None = None) -> FireField:
    """FireField from FDS device output (a folder or its ``_devc.csv``).

    Positions come from the matching input's ``&DEVC XYZ`` unless ``positions`` (id -> (x, y) m)
    is given; ``devices`` is a glob over device ids (default all); every device used must be in
    degC. bounds: (xmin, ymin, xmax, ymax) m, default the exporter's recorded arena bounds or the
    input's MESH extent.
    """
    csv_path, fds_path = find_outputs(source)
    table = read_devc_csv(csv_path)
    where = str(csv_path)
    names = [n for n in table.names if fnmatch.fnmatchcase(n, devices)]
    if not names:
        raise ValueError(f"{where}: no device matches {devices!r}")
    for n in names:
        unit = table.units[table.names.index(n)]
        if unit.upper() not in CELSIUS:
            raise ValueError(f"{where}: column {n!r} is in {unit!r}, not degrees Celsius (C)")
    fds = FdsInput(fds_path) if fds_path is not None else None
    if positions is None:
        if fds is None:
            raise ValueError(f"{where}: no matching .fds input beside it to give the device positions")
        positions = {}
        for n in names:
            if n not in fds.devices:
                raise ValueError(f"{where}: device {n!r} is not in {fds.path.name}")
            if fds.devices[n] is None:
                raise ValueError(f"{fds.path}: device {n!r} has no coordinates (XYZ)")
            positions[n] = fds.devices[n][:2]
    else:
        missing = [n for n in names if n not in positions]
        if missing:
            raise ValueError(f"{where}: device {missing[0]!r} has no coordinates")
    sites = np.array([[float(positions[n][0]), float(positions[n][1])] for n in names])
    _distinct(sites, names, where)
    bounds, ambient_c = grid_settings(fds, bounds, ambient_c, where, "the .fds with its MESH lines beside it")
    cols = [table.names.index(n) for n in names]
    return field_from_devices(table.times, table.values[:, cols], sites, bounds, cell, frame_interval, ambient_c,
                              where, meta={"source": str(csv_path), "devices": len(names)})


def _distinct(sites: np.ndarray, names, where: str) -> None:
    order = np.lexsort((sites[:, 1], sites[:, 0]))
    s = sites[order]
    same = np.flatnonzero(np.all(np.abs(np.diff(s, axis=0)) <= 1e-9, axis=1))
    if same.size:
        a, b = names[order[same[0]]], names[order[same[0] + 1]]
        x, y = sites[order[same[0]]]
        raise ValueError(f"{where}: devices {a!r} and {b!r} are both at (x, y) = ({x:g}, {y:g}) m")


def check_environment(source: str | Path, env) -> None:
    """ValueError if the input beside ``source`` was exported for another environment."""
    _, fds_path = find_outputs(source)
    if fds_path is None:
        return
    digest = header_value(read_text(fds_path), "env-digest")
    if digest and digest != env_digest(env)[:16]:
        name = header_value(read_text(fds_path), "env") or "another environment"
        raise ValueError(f"{fds_path}: exported for environment {name}, not {env.name}")


def fire_from_source(env, params: FireParams) -> FireField:
    """The FireField named by ``params.source`` (``fds:PATH``) on ``env``'s grid."""
    source = params.source[len("fds:"):].strip()
    check_environment(source, env)
    field = import_devc(source, bounds=env.bounds, cell=params.cell, frame_interval=params.frame_interval)
    field.meta["env"] = env.name
    return field
