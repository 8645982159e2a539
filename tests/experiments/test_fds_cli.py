"""``firenav fds export`` / ``import``: files written on success, one line and exit 2 (nothing written) on bad input."""
import shutil
from pathlib import Path

import numpy as np
import pytest

from experiments.cli import main
from simulation.environment import by_name
from simulation.fire.fds import read_namelist, write_devc_csv
from simulation.fire.fds.namelist import device_positions
from simulation.fire.field import FireField


def exported(tmp_path) -> tuple[Path, list[str]]:
    """Env 0 exported coarsely into tmp_path/run; its device ids."""
    out = tmp_path / "run"
    assert main(["fds", "export", "--env", "0", "--out", str(out), "--cell", "4", "--meshes", "1",
                 "--devc-spacing", "25"]) == 0
    return out, list(device_positions(read_namelist(out / "firenav_paper-0.fds")))


def test_export_then_import(tmp_path, capsys):
    out, names = exported(tmp_path)
    assert capsys.readouterr().out.strip() == str(out / "firenav_paper-0.fds")
    times = np.arange(0.0, 20.0 + 1e-9, 2.0)
    write_devc_csv(out / "firenav_paper-0_devc.csv", times, names, np.full((len(times), len(names)), 25.0))
    dest = tmp_path / "fire.npz"
    assert main(["fds", "import", str(out), "--out", str(dest), "--env", "0"]) == 0
    assert "11 frames to 20 s on 200 x 200 cells" in capsys.readouterr().out
    field = FireField.load(dest)
    assert field.bounds == by_name("0").bounds and field.t_end == 20.0 and abs(field.max_temp() - 25.0) < 0.1


def _bad_csv(tmp_path, body):
    out, _ = exported(tmp_path)
    (out / "firenav_paper-0_devc.csv").write_text(body)
    return ["fds", "import", str(out)]


CASES = {
    "not degrees Celsius": lambda tmp, fds: ["fds", "import", str(fds() / "aspiration_detector_devc.csv")],
    "missing header lines": lambda tmp, fds: ["fds", "import", str(fds() / "thermocouple_time_constant.csv")],
    "are both at": lambda tmp, fds: ["fds", "import", str(fds() / "heat_conduction_a_devc.csv")],
    "has 2 columns, expected 3": lambda tmp, fds: _bad_csv(tmp, 's,C,C\nFDS Time,"mote000 x0 y0","mote001 x10 y0"\n'
                                                           '0,20,20\n2,21\n'),
    "does not increase": lambda tmp, fds: _bad_csv(tmp, 's,C\nFDS Time,"mote000 x0 y0"\n0,20\n2,21\n1,22\n'),
    "has no coordinates": lambda tmp, fds: _no_xyz(tmp, fds()),
    "does not parse": lambda tmp, fds: _bad_namelist(tmp),
    "not paper-1": lambda tmp, fds: _bad_csv(tmp, 's,C\nFDS Time,"mote000 x0 y0"\n0,20\n2,21\n') + ["--env", "1"],
    "no .smv file": lambda tmp, fds: ["fds", "import", str(exported(tmp)[0]), "--slice"],
}


def _no_xyz(tmp, fds_dir):
    run = tmp / "sf"
    run.mkdir()
    shutil.copy(fds_dir / "spreading_fire.fds", run)  # unmodified: its 'Fire Area' device has no XYZ
    write_devc_csv(run / "spreading_fire_devc.csv", [0.0, 1.0], ["Fire Area"], [[20.0], [21.0]])
    return ["fds", "import", str(run)]


def _bad_namelist(tmp):
    run = tmp / "bad"
    run.mkdir()
    (run / "case.fds").write_text("&HEAD CHID='case' /\n&DEVC ID='a', XYZ=1,2,0.3, QUANTITY=((( /\n&TAIL /\n")
    write_devc_csv(run / "case_devc.csv", [0.0, 2.0], ["a"], [[20.0], [30.0]])
    return ["fds", "import", str(run)]


@pytest.mark.parametrize("says", list(CASES))
def test_bad_import_exits_2_with_one_line_and_writes_nothing(tmp_path, capsys, says, request):
    argv = CASES[says](tmp_path, lambda: request.getfixturevalue("fds_dir"))  # only some cases need the fixtures
    capsys.readouterr()
    dest = tmp_path / "never" / "fire.npz"
    assert main(argv[:3] + ["--out", str(dest)] + argv[3:]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("firenav fds: error: ") and says in err
    assert not dest.exists() and not dest.parent.exists()


@pytest.mark.parametrize("args, says", [
    (["--meshes", "0"], "meshes must be a whole number"),
    (["--env", "real-robot-arena"], "fixed hot zones"),
    (["--env", "no-such-place"], "no-such-place"),
    (["--set", "fire.bed_load=-1"], "fire.bed_load"),
])
def test_bad_export_exits_2_with_one_line_and_writes_nothing(tmp_path, capsys, args, says):
    out = tmp_path / "never"
    assert main(["fds", "export", "--out", str(out)] + args) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and says in err
    assert not out.exists()
