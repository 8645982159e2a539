"""FDS files in and out, on FDS's own verification files (shared/fixtures/fds, used unmodified).

Small files of this test's own are written only where no real one exists: a title with '&' in
it, CSVs with broken layouts, and the device CSV of the round trip (made from this project's fire).
"""
import dataclasses
import math
import re
import shutil

import f90nml
import numpy as np
import pytest

from experiments.config import RunConfig
from experiments.episode import run_episode
from simulation.environment import by_name
from simulation.fire.fds import (FDS_KEYWORDS, export_fds, field_from_slice, fds_input, import_devc, import_slice,
                                 parse_groups, read_devc_csv, read_namelist, write_devc_csv)
from simulation.fire.fds.namelist import device_positions, mesh_extent
from simulation.fire.field import FireField, cache_key, fire_for
from simulation.fire.model import TEMP_CODE_K, FireParams

HALF_CODE = TEMP_CODE_K / 2 + 1e-4  # K: the field stores 1/16 K steps, so rounding is within half of one


def refuses_in_one_line(read, path, text: str, says: str) -> None:
    """``read(path)`` of a file holding ``text`` raises a one-line ValueError naming the file and ``says``."""
    path.write_text(text)
    with pytest.raises(ValueError) as exc:
        read(path)
    msg = str(exc.value)
    assert "\n" not in msg and str(path) in msg and says in msg


FDS_FILES = ("aspiration_detector", "heat_conduction_a", "spreading_fire", "thermocouple_time_constant")


# ------------------------------------------------------------------ namelist reader on real inputs
@pytest.mark.parametrize("stem", FDS_FILES)
def test_every_fixture_input_parses(stem, fds_dir):
    path = fds_dir / f"{stem}.fds"
    groups = read_namelist(path)
    text = path.read_text()
    assert len(groups) == len(re.findall(r"^&", text, re.M))  # one group per '&' opening a line
    assert groups[0].name == "HEAD" and groups[0].get("CHID") == stem
    assert groups[-1].name == "TAIL" and groups[-1].params == {}
    for g in groups:
        assert text.splitlines()[g.line - 1].startswith("&" + g.name)


def test_free_text_with_ampersands_needs_the_cut(fds_dir):
    path = fds_dir / "heat_conduction_a.fds"  # its notes after &TAIL say "Carslaw & Jaeger"
    with pytest.raises(Exception):
        f90nml.read(str(path))  # the whole file straight into f90nml: a phantom group
    groups = read_namelist(path)
    assert "JAEGER" not in {g.name for g in groups}
    misc = next(g for g in groups if g.name == "MISC")  # "/  Case A" after the slash is a comment
    assert misc.params == {"SOLID_PHASE_ONLY": True, "ASSUMED_GAS_TEMPERATURE": 120}
    surf = next(g for g in groups if g.name == "SURF")  # a group over several lines
    assert surf.get("ID") == "SLAB" and surf.get("BACKING") == "INSULATED" and surf.get("THICKNESS") == 0.1
    assert [g.get("ID") for g in groups if g.name == "DEVC"] == ["Back", "8 cm", "6 cm", "4 cm", "2 cm", "Front"]


def test_repeated_groups_and_comments_after_slash(fds_dir):
    groups = read_namelist(fds_dir / "spreading_fire.fds")
    ramps = [g for g in groups if g.name == "RAMP" and g.get("ID") == "HRR"]
    assert [r.get("T") for r in ramps] == [0, 10, 20, 30, 40, 50, 60, 70, 80, 90, 100, 150, 180]
    assert [r.get("F") for r in ramps][-3:] == [10000.0, 10000.0, 0.0]
    ctrl = next(g for g in groups if g.name == "CTRL" and g.get("ID") == "HRR+EPS")  # "/ Prevents divide-by-zero"
    assert ctrl.get("INPUT_ID") == ["HRR", "CONSTANT"] and ctrl.get("CONSTANT") == 1e-10
    vents = [g for g in groups if g.name == "VENT"]
    assert len(vents) == 6 and vents[-1].get("SPREAD_RATE") == 0.1
    assert mesh_extent(groups) == (0.0, 0.0, 8.0, 8.0)  # one 4 m MESH copied 2 x 2 by its MULT
    assert device_positions(groups) == {"TIMER": (1.0, 1.0, 1.0), "Fire Area": None}


def test_strings_with_ampersands():
    # no fixture has an '&' inside a quoted string: a small text of our own
    text = "Title line\n&HEAD CHID='amp', TITLE='smoke & heat / a test' / and & more\n&TAIL /\n"
    groups = parse_groups(text)
    assert [g.name for g in groups] == ["HEAD", "TAIL"]
    assert groups[0].get("TITLE") == "smoke & heat / a test"


@pytest.mark.parametrize("text, says", [
    ("&HEAD CHID='x' /\n&MESH IJK=10,10,10, XB=0,1,0,1,0,1\n&TIME T_END=1. /\n", "line 2: group &MESH is not closed"),
    ("&HEAD CHID='x', TITLE='open quote /\n", "line 1: group &HEAD is not closed"),
    ("&HEAD CHID='x' /\n&MESH IJK=10,10,10 XB=((0,1 /\n", "line 2: group &MESH does not parse"),
])
def test_namelist_that_does_not_parse(tmp_path, text, says):
    refuses_in_one_line(read_namelist, tmp_path / "bad.fds", text, says)


# ------------------------------------------------------------------ device CSVs
def test_read_both_device_files(fds_dir):
    asp = read_devc_csv(fds_dir / "aspiration_detector_devc.csv")
    assert asp.time_name == "FDS Time" and asp.names == ("sp1", "sp2", "sp3", "asp1")
    assert asp.units == ("kg/m3", "kg/m3", "kg/m3", "%/m")
    assert asp.values.shape == (201, 4) and asp.times[0] == 0.0 and asp.times[-1] == 2.0017191e2
    assert asp.column("asp1")[-1] == 9.5211271e1
    hc = read_devc_csv(fds_dir / "heat_conduction_a_devc.csv")
    assert hc.names == ("Back", "8 cm", "6 cm", "4 cm", "2 cm", "Front") and hc.units == ("C",) * 6
    assert hc.values.shape == (1001, 6) and hc.times[1] == 2.1067998 and hc.times[-1] == 2.0004132e3
    assert hc.column("Front")[-1] == 1.1875412e2


def test_expected_values_table_is_not_device_output(fds_dir):
    # thermocouple_time_constant.csv is a names line then rows: no units line
    with pytest.raises(ValueError, match="line 1 is not a units line.*missing header lines"):
        read_devc_csv(fds_dir / "thermocouple_time_constant.csv")


@pytest.mark.parametrize("body, says", [
    ("", "missing header lines"),
    ('s,C\n0,1\n', "line 2 is not a names line"),
    ('s,C,C\nFDS Time,"a","b"\n0,20,20\n2,21\n', "line 4 has 2 columns, expected 3"),
    ('s,C\nTime,"a"\n0,20\n2,21\n2,22\n', "line 5: time 2 s does not increase"),
    ('s,C\nTime,"a"\n0,20\n1,hot\n', "line 4: 'hot' is not a number"),
    ('s,C\nTime,"a"\n', "no data rows"),
])
def test_broken_device_files(tmp_path, body, says):
    refuses_in_one_line(read_devc_csv, tmp_path / "x_devc.csv", body, says)


def test_write_devc_round_trips(tmp_path):
    t = np.array([0.0, 1.5, 3.0])
    v = np.array([[20.0, -0.5], [123.456789, 1e-7], [1999.0, 0.0]])
    path = write_devc_csv(tmp_path / "y_devc.csv", t, ["a b", "c"], v)
    assert path.read_text().splitlines()[:3] == ["s,C,C", 'FDS Time,"a b","c"',
                                                  " 0.0000000E+000, 2.0000000E+001,-5.0000000E-001"]
    back = read_devc_csv(path)
    assert back.names == ("a b", "c") and np.allclose(back.values, v, rtol=1e-7) and np.array_equal(back.times, t)


# ------------------------------------------------------------------ import of device output
def test_units_other_than_celsius_refused(fds_dir):
    with pytest.raises(ValueError, match="column 'sp1' is in 'kg/m3', not degrees Celsius"):
        import_devc(fds_dir / "aspiration_detector_devc.csv")


def test_devices_at_one_point_refused(fds_dir):
    # heat_conduction_a puts all six devices at XYZ = 0,0,0 (depths into a wall)
    with pytest.raises(ValueError, match="devices 'Back' and '8 cm' are both at"):
        import_devc(fds_dir / "heat_conduction_a_devc.csv")


def test_device_without_coordinates_refused(tmp_path, fds_dir):
    shutil.copy(fds_dir / "spreading_fire.fds", tmp_path)  # its 'Fire Area' device has XB, no XYZ
    write_devc_csv(tmp_path / "spreading_fire_devc.csv", [0.0, 1.0], ["Fire Area"], [[20.0], [21.0]])
    with pytest.raises(ValueError, match="device 'Fire Area' has no coordinates"):
        import_devc(tmp_path)


def test_import_samples_equal_the_csv_at_the_devices(fds_dir):
    """Devices placed at the cell centres of a 3 x 2 grid: the field reproduces their readings."""
    path = fds_dir / "heat_conduction_a_devc.csv"
    table = read_devc_csv(path)
    centres = [(0.5, 0.5), (1.5, 0.5), (2.5, 0.5), (0.5, 1.5), (1.5, 1.5), (2.5, 1.5)]
    positions = dict(zip(table.names, centres))
    dt = 1.0
    field = import_devc(path, positions=positions, bounds=(0.0, 0.0, 3.0, 2.0), cell=1.0, frame_interval=dt)
    assert (field.ny, field.nx) == (2, 3) and field.t_end == 2000.0 and field.dt == dt
    assert field.meta["kind"] == "fds" and field.ambient_c == 20.0
    pts = np.array(centres)
    for k, t in enumerate(field.times):  # frame times: the CSV interpolated linearly in time
        want = [np.interp(t, table.times, table.column(n)) for n in table.names]
        assert np.allclose(field.stored(k).ravel(), want, atol=HALF_CODE, rtol=0)
    inside = table.times <= field.t_end
    for t, row in zip(table.times[inside], table.values[inside]):  # the CSV's own times
        got = field.sample(pts, float(t))
        # between two frames a and b the field is linear; the CSV's kink at t adds (t-a)(b-t)|ds|/dt
        a = math.floor(t / dt) * dt
        b = a + dt
        i = int(np.searchsorted(table.times, t))
        if 0 < i < len(table.times) - 1:
            s0 = (table.values[i] - table.values[i - 1]) / (table.times[i] - table.times[i - 1])
            s1 = (table.values[i + 1] - table.values[i]) / (table.times[i + 1] - table.times[i])
            bound = (t - a) * (b - t) / dt * np.abs(s1 - s0) + HALF_CODE
        else:
            bound = HALF_CODE
        assert np.all(np.abs(got - row) <= bound + 1e-6)
    assert np.allclose(field.sample(pts, 0.0), 20.0) and field.max_temp() > 118.0  # the front face ends near 118.75


def test_slice_resampling_is_bilinear_and_linear_in_time():
    """No FDS slice file is among the fixtures: the resampling is checked on arrays, the reader's
    refusal of a folder without its .smv on a folder of our own."""
    xs, ys = np.linspace(0.0, 10.0, 11), np.linspace(0.0, 6.0, 7)
    times = np.array([0.0, 1.3, 2.9, 4.0])
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    temps = np.stack([20.0 + 3 * X + 2 * Y + 5 * t for t in times])  # linear: resampled exactly
    field = field_from_slice(times, xs, ys, temps, (0.0, 0.0, 10.0, 6.0), cell=0.5, frame_interval=1.0)
    Xc, Yc = field.cell_centres()
    for k, t in enumerate(field.times):
        assert np.allclose(field.stored(k), 20.0 + 3 * Xc + 2 * Yc + 5 * t, atol=HALF_CODE)
    assert field.t_end == 4.0


def test_slice_import_needs_a_complete_output_folder(tmp_path, fds_dir):
    import fdsreader  # noqa: F401  (the dev extra installs it: the test runs, never skips)
    shutil.copy(fds_dir / "thermocouple_time_constant.fds", tmp_path)
    with pytest.raises(ValueError, match="not a complete FDS output folder"):
        import_slice(tmp_path)


# ------------------------------------------------------------------ export
def test_export_parses_back_with_documented_keywords_only(tmp_path):
    env = by_name("0")
    p = FireParams()
    path = export_fds(env, tmp_path, p, cell=1.0, meshes=6, devc_spacing=5.0)
    assert path.name == "firenav_paper-0.fds"
    raw = f90nml.read(str(path))  # the whole file: its free text has no '&'
    groups = read_namelist(path)
    assert len(list(raw.items())) == len(groups)
    for g in groups:
        assert g.name in FDS_KEYWORDS, g.name
        assert set(g.params) <= FDS_KEYWORDS[g.name], (g.name, set(g.params) - FDS_KEYWORDS[g.name])
    by = {}
    for g in groups:
        by.setdefault(g.name, []).append(g)
    assert [g.name for g in groups][0] == "HEAD" and groups[-1].name == "TAIL"
    # meshes: 6 blocks of equal cells tiling arena + walls
    meshes = by["MESH"]
    assert len(meshes) == 6
    area = 0.0
    for m in meshes:
        x0, x1, y0, y1, z0, z1 = (float(v) for v in m.get("XB"))
        i, j, k = m.get("IJK")
        assert math.isclose((x1 - x0) / i, 1.0, rel_tol=0.02) and math.isclose((y1 - y0) / j, 1.0, rel_tol=0.02)
        assert (z0, z1) == (0.0, 4 * p.bed_flame_height) and k == 6
        area += (x1 - x0) * (y1 - y0)
    assert math.isclose(area, 101.0 * 101.0) and mesh_extent(groups) == (-0.5, -0.5, 100.5, 100.5)
    assert by["TIME"][0].get("T_END") == p.duration and by["MISC"][0].get("TMPA") == p.ambient_c
    surf = {g.get("ID"): g for g in by["SURF"]}
    assert surf["FUEL BED"].get("HRRPUA") == p.heat_of_combustion * p.bed_load / p.bed_residence == 200.0
    assert surf["FUEL BED"].get("BURN_DURATION") == p.bed_residence
    assert surf["GROUND FUEL"].get("HRRPUA") == 125.0 and surf["GROUND FUEL"].get("DEFAULT") is True
    assert surf["GROUND FUEL"].get("IGNITION_TEMPERATURE") == p.ignition_temp_c
    matl = {g.get("ID"): g for g in by["MATL"]}
    fuel = matl["FUEL BED"]  # heating it to ignition costs the model's preignition energy per m2
    e_ig = fuel.get("DENSITY") * surf["FUEL BED"].get("THICKNESS") * fuel.get("SPECIFIC_HEAT") * (
        p.ignition_temp_c - p.ambient_c)
    assert math.isclose(e_ig, p.bed_heating_number * p.bed_load * (250 + 1116 * p.moisture), rel_tol=1e-5)
    burner = next(v for v in by["VENT"] if v.get("ID") == "BURNER")
    assert burner.get("XYZ")[:2] == list(env.ignition) and burner.get("RADIUS") == p.ignition_radius
    assert sum(v.get("SURF_ID") == "FUEL BED" for v in by["VENT"]) == len(env.fuel_beds)
    assert len(by["OBST"]) == len(env.obstacles) + 4
    devc = {g.get("ID"): tuple(float(c) for c in g.get("XYZ")) for g in by["DEVC"]}
    assert len(devc) == len(by["DEVC"])  # ids unique
    assert all(g.get("QUANTITY") == "THERMOCOUPLE" for g in by["DEVC"])
    for i, (x, y) in enumerate(env.motes):
        assert devc[f"mote{i:03d} x{x:g} y{y:g}"] == (x, y, p.sensor_height)
    for name, (x, y, z) in devc.items():  # the names carry the positions
        assert re.fullmatch(rf"(mote\d{{3}}|grid) x{x:g} y{y:g}", name)
    grid = [n for n in devc if n.startswith("grid")]
    assert len(grid) > 300 and len(devc) == len(env.motes) + len(grid)
    assert by["SLCF"][0].get("PBZ") == p.sensor_height and by["SLCF"][0].get("QUANTITY") == "TEMPERATURE"
    assert by["PROP"][0].get("TIME_CONSTANT") == p.tc_tau and by["PROP"][0].get("HEAT_TRANSFER_COEFFICIENT") == 150.0
    assert "WIND" not in by
    windy = parse_groups(fds_input(env, dataclasses.replace(p, wind=(2.0, -1.0)), cell=4.0, meshes=1))
    wind = next(g for g in windy if g.name == "WIND")
    assert (wind.get("U0"), wind.get("V0")) == (2.0, -1.0)


@pytest.mark.parametrize("env, kw, says", [
    ("real-robot-arena", {}, "fixed hot zones"),
    ("0", {"meshes": 0}, "meshes must be a whole number"),
    ("0", {"cell": -1.0}, "cell must be a positive number"),
    ("0", {"height": 0.2}, "must exceed the sensor height"),
])
def test_export_bad_input_writes_nothing(tmp_path, env, kw, says):
    out = tmp_path / "out"
    with pytest.raises(ValueError, match=says):
        export_fds(by_name(env), out, FireParams(), **kw)
    assert not out.exists()


# ------------------------------------------------------------------ fire.source and the round trip
def test_source_parameter():
    assert "source" not in FireParams().to_dict()
    names = {f.name for f in dataclasses.fields(FireParams)}
    assert set(FireParams().to_dict()) == names - {"source", "seed"}  # the seed is keyed on its own
    env = by_name("0")
    assert cache_key(env, FireParams(source=""), 0) == cache_key(env, FireParams(), 0)
    assert FireParams(source="fds:/x").to_dict()["source"] == "fds:/x"
    assert cache_key(env, FireParams(source="fds:/x"), 0) != cache_key(env, FireParams(), 0)
    for bad in ("fds:", "fds:  ", "/some/folder", "FDS:/x"):
        with pytest.raises(ValueError, match="fire.source"):
            FireParams(source=bad)
    cfg = RunConfig.default().with_overrides(["fire.source=fds:/data/run 1"])
    assert cfg.fire.source == "fds:/data/run 1"


def test_round_trip_export_devices_import_and_episode(tmp_path):
    """Export env 0, write a device CSV from this project's own fire at the exported thermocouples,
    import it through fire.source, and run a shortened episode on the imported fire."""
    env = by_name("0")
    path = export_fds(env, tmp_path, FireParams(), cell=2.0, meshes=4, devc_spacing=5.0)
    devices = device_positions(read_namelist(path))
    names = list(devices)
    sites = np.array([devices[n][:2] for n in names])
    model = fire_for(env, FireParams(), progress=False)
    times = np.arange(0.0, 600.0 + 1e-9, 2.0)  # what FDS would write with DT_DEVC = 2 s, to 600 s
    at = model.sampler(sites)
    readings = np.stack([at(t) for t in times])
    write_devc_csv(tmp_path / "firenav_paper-0_devc.csv", times, names, readings)

    field = fire_for(env, FireParams(source=f"fds:{tmp_path}"), progress=False)
    assert isinstance(field, FireField) and field.meta["kind"] == "fds" and field.meta["devices"] == len(names)
    assert (field.ny, field.nx, field.cell, field.t_end) == (model.ny, model.nx, model.cell, 600.0)
    motes = env.mote_array()
    for t in (100.0, 300.0, 500.0):  # at the motes the imported fire follows the model's readings
        got, want = field.sample(motes, t), model.sample(motes, t)
        assert np.max(np.abs(got - want)) < 0.2 * (want.max() - 20.0) + 1.0
    assert abs(field.max_temp() - readings.max()) < 0.2 * (readings.max() - 20.0)
    with pytest.raises(ValueError, match="exported for environment paper-0, not paper-1"):
        fire_for(by_name("1"), FireParams(source=f"fds:{tmp_path}"), progress=False)

    cfg = RunConfig.default(env="0", strategy="border", query_range=50.0, end_time=460.0)
    keep = {}
    result = run_episode(cfg, fire=field, keep=keep)
    ep = keep["episode"]
    assert result["status"] == "ok" and ep.fire is field
    assert result["path_length_m"] > 5.0 and result["messages_delivered"] > 0
    traj = ep.trajectory  # (t, x, y, yaw, temperature at the base): read from the imported fire
    seen = np.array([field.point(x, y, t) for t, x, y in traj[:, :3]])
    assert np.array_equal(seen, traj[:, 4]) and result["max_temperature_c"] == round(traj[:, 4].max(), 6)
