"""FDS input for an environment: the arena, its fuel and obstacles, thermocouples at the motes.

``fds_input(env, params)`` returns the text of ``<chid>.fds``; ``export_fds`` writes it. Every
value comes from the environment or ``FireParams``; the file's header (free text, which FDS
ignores) says which. What the fire model assumes, in FDS terms:

* fuel burns at a fixed heat release per area for a fixed time once it reaches its ignition
  temperature: ``&SURF HRRPUA = heat_of_combustion * load / residence``, ``BURN_DURATION =
  residence``, ``IGNITION_TEMPERATURE = ignition_temp_c``, for the beds and for the ground
  (the ground at its mean load; the model's random heterogeneity and bare patches are not
  exported);
* the fuel heated before ignition (``heating number * load`` kg/m2) is a thin insulated layer
  whose heat capacity makes heating it to ignition cost the model's preignition energy
  ``250 + 1116 * moisture`` kJ/kg (Rothermel 1972);
* the burner disc at the ignition point burns from t = 0 like the fuel under it.
"""
from __future__ import annotations

import math
from pathlib import Path

from simulation.files import write_atomic
from simulation.fire.model import FireParams, env_digest

#: Typical wood values for the fuel layer's density (kg/m3) and conductivity (W/(m K)): not
#: parameters of the fire model (its fuel is a heat store, not a conducting solid).
FUEL_DENSITY = 500.0
FUEL_CONDUCTIVITY = 0.1


def _f(v: float) -> str:
    """A real as Fortran reads it (always with a decimal point)."""
    s = f"{float(v):.10g}"
    return s if any(c in s for c in ".eE") else s + "."


def _xb(*v) -> str:
    return ",".join(_f(x) for x in v)


def chid_for(env) -> str:
    """FDS job id of an environment: ``firenav_<name>`` (letters, digits, - and _ only)."""
    return "firenav_" + "".join(c if c.isalnum() or c in "-_" else "_" for c in env.name)


def mesh_split(width: float, depth: float, meshes: int) -> tuple[int, int]:
    """(nx, ny) meshes with nx * ny = ``meshes`` whose blocks are closest to square."""
    best = None
    for nx in range(1, meshes + 1):
        if meshes % nx:
            continue
        ny = meshes // nx
        a, b = width / nx, depth / ny
        score = max(a, b) / min(a, b)
        if best is None or score < best[0] - 1e-12:
            best = (score, nx, ny)
    return best[1], best[2]


def device_sites(env, spacing: float) -> list[tuple[str, float, float]]:
    """(id, x, y) of the thermocouples: every mote, then a regular grid (``spacing`` m) where
    no mote is and no obstacle stands. Ids carry the positions (``mote012 x10 y20``)."""
    sites = [(f"mote{i:03d} x{x:g} y{y:g}", float(x), float(y)) for i, (x, y) in enumerate(env.motes)]
    x0, y0, x1, y1 = env.bounds
    nx = int(math.floor((x1 - x0) / spacing + 1e-9)) + 1
    ny = int(math.floor((y1 - y0) / spacing + 1e-9)) + 1
    motes = {(round(x, 6), round(y, 6)) for _, x, y in sites}
    for j in range(ny):
        for i in range(nx):
            x, y = round(x0 + i * spacing, 9), round(y0 + j * spacing, 9)
            if (round(x, 6), round(y, 6)) in motes or any(o.distance_to(x, y) == 0 for o in env.obstacles):
                continue
            sites.append((f"grid x{x:g} y{y:g}", x, y))
    return sites


def _check(env, p: FireParams, cell, meshes, devc_spacing, height):
    if env.hot_zones:
        raise ValueError(f"fds export: environment {env.name!r} has fixed hot zones, not a spreading fire")
    for name, v in (("cell", cell), ("devc spacing", devc_spacing), ("height", height)):
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise ValueError(f"fds export: {name} must be a positive number of metres, got {v!r}")
    if isinstance(meshes, bool) or not isinstance(meshes, int) or meshes < 1:
        raise ValueError(f"fds export: meshes must be a whole number >= 1, got {meshes!r}")
    if height <= p.sensor_height:
        raise ValueError(f"fds export: height {height} m must exceed the sensor height {p.sensor_height} m")
    if cell > min(env.width, env.depth, height):
        raise ValueError(f"fds export: cell {cell} m is larger than the domain")


def fds_input(env, params: FireParams = FireParams(), *, cell: float = 0.5, meshes: int = 4,
              devc_spacing: float = 5.0, height: float | None = None) -> str:
    """The FDS input text for ``env`` (m, s, degC, kW).

    cell: FDS cell size (m); meshes: number of meshes (one MPI process each), split into a
    near-square nx x ny layout; devc_spacing: grid thermocouple spacing (m); height: domain
    height (m), default 4 x ``bed_flame_height`` (the beds' flames, about 2 x that long, stay in).
    """
    p = params
    height = 4.0 * p.bed_flame_height if height is None else height
    _check(env, p, cell, meshes, devc_spacing, height)
    bx0, by0, bx1, by1 = env.bounds
    wt, wh = env.wall_thickness, env.wall_height
    X0, Y0, X1, Y1 = bx0 - wt, by0 - wt, bx1 + wt, by1 + wt
    W, D = X1 - X0, Y1 - Y0
    mx, my = mesh_split(W, D, meshes)
    I, J, K = (max(1, round(W / mx / cell)), max(1, round(D / my / cell)), max(1, round(height / cell)))
    q_ig = 250.0 + 1116.0 * p.moisture  # kJ/kg, Rothermel's heat of preignition
    cp = q_ig / (p.ignition_temp_c - p.ambient_c)  # kJ/(kg K)
    fuels = {  # id: (load kg/m2, residence s, heating number, colour)
        "FUEL BED": (p.bed_load, p.bed_residence, p.bed_heating_number, "BROWN"),
        "GROUND FUEL": (p.ground_load, p.ground_residence, p.ground_heating_number, "OLIVE DRAB"),
    }
    hrr = {k: p.heat_of_combustion * v[0] / v[1] for k, v in fuels.items()}
    ix, iy = env.ignition
    in_bed = any(b.contains(ix, iy) for b in env.fuel_beds)
    burner_fuel = "FUEL BED" if in_bed else "GROUND FUEL"
    sites = device_sites(env, devc_spacing)
    in_obstacle = [s[0] for s in sites if any(o.distance_to(s[1], s[2]) == 0 for o in env.obstacles)]

    head = [
        f"firenav FDS input for environment {env.name}, written by 'firenav fds export'.",
        f"firenav-env: {env.name}",
        f"firenav-env-digest: {env_digest(env)[:16]}",
        f"firenav-bounds: {_f(bx0)} {_f(by0)} {_f(bx1)} {_f(by1)}",
        "",
        "Where the values come from (FireParams: the fire model's parameters; env: the environment):",
        f"  MESH: env.bounds {env.bounds} m plus the walls (env.wall_thickness {wt} m), {height:g} m high",
        f"    (4 x FireParams.bed_flame_height unless --height); cells of about {cell:g} m (--cell),",
        f"    {mx} x {my} meshes (--meshes {meshes}) of {I} x {J} x {K} cells: one MPI process per mesh.",
        f"  TIME T_END = FireParams.duration = {p.duration:g} s; DUMP DT_DEVC = DT_SLCF = FireParams.frame_interval"
        f" = {p.frame_interval:g} s.",
        f"  MISC TMPA = FireParams.ambient_c = {p.ambient_c:g} C.",
        "  SPEC, REAC: cellulose (C6H10O5) as the fuel gas; HEAT_OF_COMBUSTION = FireParams.heat_of_combustion"
        f" = {p.heat_of_combustion:g} kJ/kg,",
        f"    RADIATIVE_FRACTION = FireParams.radiative_fraction = {p.radiative_fraction:g}; no soot.",
        f"  SURF 'FUEL BED' (VENTs over env.fuel_beds): HRRPUA = heat_of_combustion x bed_load / bed_residence"
        f" = {hrr['FUEL BED']:g} kW/m2,",
        f"    BURN_DURATION = bed_residence = {p.bed_residence:g} s, IGNITION_TEMPERATURE = ignition_temp_c"
        f" = {p.ignition_temp_c:g} C.",
        f"  SURF 'GROUND FUEL' (the default surface, so the floor): the same with the mean ground_load"
        f" {p.ground_load:g} kg/m2",
        f"    and ground_residence {p.ground_residence:g} s: {hrr['GROUND FUEL']:g} kW/m2; the model's fuel"
        " heterogeneity and bare patches are not exported.",
        "  MATL of each fuel: a layer of DENSITY x THICKNESS = heating number x load kg/m2 (the fuel heated",
        f"    before ignition), SPECIFIC_HEAT = (250 + 1116 x moisture) / (ignition_temp_c - ambient_c) = {cp:.4g}"
        " kJ/(kg K),",
        "    so heating it to ignition takes the model's preignition energy; BACKING='INSULATED'.",
        f"    DENSITY {FUEL_DENSITY:g} kg/m3 and CONDUCTIVITY {FUEL_CONDUCTIVITY:g} W/(m K) are typical wood values,"
        " not model parameters.",
        f"  SURF 'BURNER' (VENT at env.ignition {env.ignition}, RADIUS = ignition_radius = {p.ignition_radius:g} m):"
        f" the {burner_fuel.lower()} burning from t = 0.",
        f"  OBST: env.obstacles ({len(env.obstacles)}, INERT) and the 4 walls (wall_thickness {wt:g} m,"
        f" wall_height {wh:g} m) at the domain's edge;",
        "    the sides are OPEN above the walls, the top is OPEN.",
        f"  PROP 'THERMOCOUPLE': TIME_CONSTANT = tc_tau = {p.tc_tau:g} s, HEAT_TRANSFER_COEFFICIENT = tc_h"
        f" = {p.tc_h * 1000:g} W/(m2 K),",
        f"    EMISSIVITY = tc_emissivity = {p.tc_emissivity:g}.",
        f"  DEVC THERMOCOUPLE at sensor_height {p.sensor_height:g} m: one per mote (env.motes, {len(env.motes)}),"
        f" then one every {devc_spacing:g} m (--devc-spacing)",
        "    where there is no mote and no obstacle; each id names its position (mote012 x10 y20, grid x5 y0).",
    ]
    if in_obstacle:
        head.append(f"    Inside an obstacle: {', '.join(in_obstacle)}.")
    head += [f"  SLCF: gas TEMPERATURE at PBZ = sensor_height = {p.sensor_height:g} m.",
             "  WIND U0, V0 = FireParams.wind (east, north) m/s." if any(p.wind) else "  No wind (FireParams.wind = 0).",
             "Not exported: the model's flame-contact and radiation kernels (FDS computes its own heat transfer).",
             ""]

    g = [f"&HEAD CHID='{chid_for(env)}', TITLE='firenav environment {env.name}' /", ""]
    for j in range(my):
        for i in range(mx):
            xa, xb = X0 + W * i / mx, X0 + W * (i + 1) / mx
            ya, yb = Y0 + D * j / my, Y0 + D * (j + 1) / my
            g.append(f"&MESH ID='M{j * mx + i + 1:02d}', IJK={I},{J},{K}, XB={_xb(xa, xb, ya, yb, 0.0, height)} /")
    g += ["", f"&TIME T_END={_f(p.duration)} /", f"&DUMP DT_DEVC={_f(p.frame_interval)}, DT_SLCF={_f(p.frame_interval)} /",
          f"&MISC TMPA={_f(p.ambient_c)} /"]
    if any(p.wind):
        g.append(f"&WIND U0={_f(p.wind[0])}, V0={_f(p.wind[1])} /")
    g += ["", "&SPEC ID='CELLULOSE', FORMULA='C6H10O5' /",
          f"&REAC FUEL='CELLULOSE', HEAT_OF_COMBUSTION={_f(p.heat_of_combustion)}, "
          f"RADIATIVE_FRACTION={_f(p.radiative_fraction)} /", ""]
    for name, (load, residence, heating, colour) in fuels.items():
        g.append(f"&MATL ID='{name}', DENSITY={_f(FUEL_DENSITY)}, SPECIFIC_HEAT={_f(round(cp, 6))}, "
                 f"CONDUCTIVITY={_f(FUEL_CONDUCTIVITY)} /")
    for name, (load, residence, heating, colour) in fuels.items():
        default = ", DEFAULT=T" if name == "GROUND FUEL" else ""
        g.append(f"&SURF ID='{name}', HRRPUA={_f(round(hrr[name], 6))}, BURN_DURATION={_f(residence)}, "
                 f"IGNITION_TEMPERATURE={_f(p.ignition_temp_c)}, MATL_ID='{name}', "
                 f"THICKNESS={_f(round(heating * load / FUEL_DENSITY, 9))}, BACKING='INSULATED', COLOR='{colour}'{default} /")
    load, residence, _, _ = fuels[burner_fuel]
    g += [f"&SURF ID='BURNER', HRRPUA={_f(round(hrr[burner_fuel], 6))}, BURN_DURATION={_f(residence)}, COLOR='RED' /",
          "", "(the first VENT listed wins where VENTs overlap: the burner, then the beds)"]
    r = p.ignition_radius
    g.append(f"&VENT ID='BURNER', SURF_ID='BURNER', XB={_xb(ix - r, ix + r, iy - r, iy + r, 0.0, 0.0)}, "
             f"XYZ={_xb(ix, iy, 0.0)}, RADIUS={_f(r)} /")
    for k, b in enumerate(env.fuel_beds):
        x0, y0, x1, y1 = b.bounds
        x0, y0, x1, y1 = max(x0, bx0), max(y0, by0), min(x1, bx1), min(y1, by1)
        g.append(f"&VENT ID='BED {k}', SURF_ID='FUEL BED', XB={_xb(x0, x1, y0, y1, 0.0, 0.0)} /")
    for side, xb in (("XMIN", (X0, X0, Y0, Y1)), ("XMAX", (X1, X1, Y0, Y1)), ("YMIN", (X0, X1, Y0, Y0)),
                     ("YMAX", (X0, X1, Y1, Y1))):
        g.append(f"&VENT ID='OPEN {side}', SURF_ID='OPEN', XB={_xb(*xb, wh, height)} /")  # above the walls
    g.append(f"&VENT ID='OPEN ZMAX', SURF_ID='OPEN', XB={_xb(X0, X1, Y0, Y1, height, height)} /")
    g.append("")
    for k, o in enumerate(env.obstacles):
        x0, y0, x1, y1 = o.bounds
        g.append(f"&OBST ID='OBSTACLE {k}', XB={_xb(x0, x1, y0, y1, 0.0, o.height)}, SURF_ID='INERT', COLOR='GRAY' /")
    walls = {"SOUTH": (X0, X1, Y0, by0), "NORTH": (X0, X1, by1, Y1), "WEST": (X0, bx0, by0, by1),
             "EAST": (bx1, X1, by0, by1)}
    for side, (xa, xb_, ya, yb) in walls.items():
        g.append(f"&OBST ID='WALL {side}', XB={_xb(xa, xb_, ya, yb, 0.0, wh)}, SURF_ID='INERT', COLOR='SILVER' /")
    g += ["", f"&PROP ID='THERMOCOUPLE', TIME_CONSTANT={_f(p.tc_tau)}, HEAT_TRANSFER_COEFFICIENT={_f(p.tc_h * 1000)}, "
          f"EMISSIVITY={_f(p.tc_emissivity)} /"]
    z = p.sensor_height
    for name, x, y in sites:
        g.append(f"&DEVC ID='{name}', QUANTITY='THERMOCOUPLE', PROP_ID='THERMOCOUPLE', XYZ={_xb(x, y, z)} /")
    g += ["", f"&SLCF PBZ={_f(z)}, QUANTITY='TEMPERATURE' /", "", "&TAIL /"]
    return "\n".join(head + g) + "\n"


def export_fds(env, out_dir: str | Path, params: FireParams = FireParams(), **options) -> Path:
    """Write ``<out_dir>/<chid>.fds`` for ``env`` atomically (options: see ``fds_input``)."""
    text = fds_input(env, params, **options)  # all checks before anything is written
    return write_atomic(Path(out_dir) / f"{chid_for(env)}.fds", text)
