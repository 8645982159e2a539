"""FDS input files (Fortran namelists): reading them, and the keywords FDS documents.

An FDS input is a sequence of namelist groups ``&NAME key=value, ... /``. FDS ignores all text
outside groups (titles, notes, a comment after a group's closing ``/``), and so does this reader:
groups are cut out first, then parsed with ``f90nml``. A group starts at an ``&`` that begins a
line (after blanks) and ends at the first ``/`` outside a quoted string; parsing the whole file
directly would let an ``&`` in free text ("Carslaw & Jaeger") start a phantom group.

Group names and keys come back upper case (as FDS writes them), array indices dropped
(``SPEC_ID(1)`` is ``SPEC_ID``); values as ``f90nml`` gives them (``T``/``F`` as booleans,
integers stay ints: cast coordinates with ``float``).
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path

#: Namelist groups and keys of the FDS User's Guide (the tables of its appendix "Alphabetical
#: List of Input Parameters"): the groups and keys this project writes, and a few neighbours.
FDS_KEYWORDS: dict[str, frozenset[str]] = {k: frozenset(v) for k, v in {
    "HEAD": {"CHID", "TITLE"},
    "TIME": {"T_BEGIN", "T_END", "DT", "WALL_INCREMENT"},
    "MESH": {"ID", "IJK", "XB", "MULT_ID", "COLOR", "RGB", "MPI_PROCESS"},
    "MULT": {"ID", "DX", "DY", "DZ", "DX0", "DY0", "DZ0", "DXB", "I_LOWER", "I_UPPER", "J_LOWER", "J_UPPER",
             "K_LOWER", "K_UPPER", "N_LOWER", "N_UPPER"},
    "MISC": {"TMPA", "HUMIDITY", "SIMULATION_MODE", "SOLID_PHASE_ONLY"},
    "WIND": {"SPEED", "DIRECTION", "U0", "V0", "W0", "Z_0", "Z_REF"},
    "SPEC": {"ID", "FORMULA", "C", "H", "O", "N"},
    "REAC": {"ID", "FUEL", "HEAT_OF_COMBUSTION", "RADIATIVE_FRACTION", "SOOT_YIELD", "CO_YIELD"},
    "MATL": {"ID", "CONDUCTIVITY", "DENSITY", "SPECIFIC_HEAT", "EMISSIVITY"},
    "SURF": {"ID", "HRRPUA", "IGNITION_TEMPERATURE", "BURN_DURATION", "MATL_ID", "THICKNESS", "BACKING", "COLOR",
             "DEFAULT", "RAMP_Q", "TAU_Q", "EMISSIVITY", "HEAT_TRANSFER_COEFFICIENT", "TMP_FRONT", "ADIABATIC",
             "FREE_SLIP"},
    "VENT": {"ID", "XB", "XYZ", "RADIUS", "SURF_ID", "MB", "COLOR", "SPREAD_RATE", "PBX", "PBY", "PBZ"},
    "OBST": {"ID", "XB", "SURF_ID", "COLOR"},
    "PROP": {"ID", "TIME_CONSTANT", "HEAT_TRANSFER_COEFFICIENT", "EMISSIVITY", "DIAMETER", "DENSITY",
             "SPECIFIC_HEAT"},
    "DEVC": {"ID", "XYZ", "XB", "QUANTITY", "PROP_ID", "IOR", "SPEC_ID", "TIME_AVERAGED"},
    "SLCF": {"ID", "PBX", "PBY", "PBZ", "XB", "QUANTITY", "CELL_CENTERED", "VECTOR"},
    "DUMP": {"DT_DEVC", "DT_SLCF", "DT_HRR", "NFRAMES", "MASS_FILE", "FLUSH_FILE_BUFFERS"},
    "TAIL": set(),
}.items()}

_GROUP_START = re.compile(r"^[ \t]*&([A-Za-z][A-Za-z0-9_]*)", re.M)


@dataclass(frozen=True)
class Group:
    """One namelist group: its name (upper case), parameters (upper-case keys) and first line."""

    name: str
    params: dict
    line: int

    def get(self, key: str, default=None):
        return self.params.get(key.upper(), default)


def cut_groups(text: str, where: str = "FDS input") -> list[tuple[int, str, str]]:
    """(line, name, text) of every group, free text dropped; ValueError for an unclosed group."""
    out = []
    pos = 0
    n = len(text)
    while True:
        m = _GROUP_START.search(text, pos)
        if m is None:
            return out
        line = text.count("\n", 0, m.start()) + 1
        j, quote = m.end(), None
        while j < n:
            c = text[j]
            if quote:
                if c == quote:
                    quote = None
            elif c in "'\"":
                quote = c
            elif c == "!":  # Fortran comment inside a group: to the end of the line
                j = text.find("\n", j)
                if j < 0:
                    j = n
                    break
                continue
            elif c == "/":
                break
            elif c == "\n" and _GROUP_START.match(text, j + 1):
                nxt = text.count("\n", 0, j + 1) + 1
                raise ValueError(f"{where}: line {line}: group &{m.group(1).upper()} is not closed by '/' "
                                 f"before the next group on line {nxt}")
            j += 1
        if j >= n:
            raise ValueError(f"{where}: line {line}: group &{m.group(1).upper()} is not closed by '/'")
        out.append((line, m.group(1).upper(), text[m.start():j + 1].lstrip()))
        pos = j + 1


def _parse_one(f90nml, line: int, name: str, chunk: str, where: str) -> Group:
    try:
        nml = f90nml.reads(chunk)
    except Exception as exc:  # f90nml raises many kinds: all are "this group does not parse"
        msg = " ".join(str(exc).split()) or type(exc).__name__
        raise ValueError(f"{where}: line {line}: group &{name} does not parse ({msg})") from None
    items = list(nml.items())
    if len(items) != 1:
        raise ValueError(f"{where}: line {line}: group &{name} does not parse")
    params = {str(k).upper(): v for k, v in dict(items[0][1]).items()}
    return Group(name, params, line)


def parse_groups(text: str, where: str = "FDS input") -> list[Group]:
    """The namelist groups of an FDS input text, in order (repeated groups kept apart)."""
    try:
        import f90nml
    except ImportError:  # pragma: no cover - a dependency of the project
        raise ValueError("reading FDS input needs the f90nml package (pip install f90nml)") from None
    return [_parse_one(f90nml, line, name, chunk, where) for line, name, chunk in cut_groups(text, where)]


def read_text(path: str | Path) -> str:
    """A text file's content; ValueError with a one-line message if it cannot be read."""
    path = Path(path)
    try:
        return path.read_text(encoding="utf-8", errors="replace")
    except OSError as exc:
        raise ValueError(f"{path}: cannot read ({exc.strerror or exc})") from None


def read_namelist(path: str | Path) -> list[Group]:
    """The namelist groups of the FDS input file ``path``."""
    return parse_groups(read_text(path), where=str(path))


def floats(value, n: int, where: str) -> tuple[float, ...]:
    """``value`` as exactly ``n`` finite floats (a namelist array such as XB or XYZ)."""
    vals = value if isinstance(value, (list, tuple)) else [value]
    try:
        out = tuple(float(v) for v in vals)
    except (TypeError, ValueError):
        out = ()
    if len(out) != n or not all(math.isfinite(v) for v in out):
        raise ValueError(f"{where}: expected {n} numbers, got {value!r}")
    return out


def device_positions(groups: list[Group], where: str = "FDS input") -> dict[str, tuple[float, float, float] | None]:
    """DEVC ID -> (x, y, z) of its XYZ (m), or None for a device without XYZ."""
    out = {}
    for g in groups:
        if g.name != "DEVC" or g.get("ID") is None:
            continue
        xyz = g.get("XYZ")
        out[str(g.get("ID"))] = None if xyz is None else floats(xyz, 3, f"{where}: line {g.line}: DEVC XYZ")
    return out


def mesh_extent(groups: list[Group], where: str = "FDS input") -> tuple[float, float, float, float] | None:
    """(xmin, ymin, xmax, ymax) (m) covered by all MESH lines (MULT copies included), or None."""
    mults = {str(g.get("ID")): g for g in groups if g.name == "MULT"}
    box = None
    for g in groups:
        if g.name != "MESH" or g.get("XB") is None:
            continue
        x0, x1, y0, y1, _, _ = floats(g.get("XB"), 6, f"{where}: line {g.line}: MESH XB")
        shifts_x, shifts_y = [0.0], [0.0]
        m = mults.get(str(g.get("MULT_ID"))) if g.get("MULT_ID") is not None else None
        if m is not None:
            shifts_x = [float(m.get("DX0", 0.0)) + i * float(m.get("DX", 0.0))
                        for i in range(int(m.get("I_LOWER", 0)), int(m.get("I_UPPER", 0)) + 1)]
            shifts_y = [float(m.get("DY0", 0.0)) + j * float(m.get("DY", 0.0))
                        for j in range(int(m.get("J_LOWER", 0)), int(m.get("J_UPPER", 0)) + 1)]
        b = (min(x0, x1) + min(shifts_x), min(y0, y1) + min(shifts_y),
             max(x0, x1) + max(shifts_x), max(y0, y1) + max(shifts_y))
        box = b if box is None else (min(box[0], b[0]), min(box[1], b[1]), max(box[2], b[2]), max(box[3], b[3]))
    return box


def header_value(text: str, key: str) -> str | None:
    """The value of a ``firenav-<key>: value`` line in an input's free text (the exporter's header)."""
    m = re.search(rf"^firenav-{re.escape(key)}:[ \t]*(.*?)[ \t]*$", text, re.M)
    return m.group(1) if m else None
