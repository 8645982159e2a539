"""``firenav reproduce``: recorded runs re-run from their own configs come out the same; a row
that does not is named with its fields, and the source file is never written."""
import json

from experiments.cli import main as cli
from experiments.study.reproduce import ABSENT, compare, sample_rows

SWEEP = ["sweep", "--envs", "real-robot-arena", "--roadmaps", "1", "--strategies", "onboard,border",
         "--ranges", "global", "--workers", "1", "--no-progress", "--set", "run.end_time=430"]


def test_recorded_runs_reproduce_and_a_changed_row_is_named(tmp_path, capsys):
    src = tmp_path / "sweep"
    assert cli([*SWEEP, "--out", str(src)]) == 0
    capsys.readouterr()
    before = (src / "results.jsonl").read_bytes()
    assert cli(["reproduce", str(src), "--sample", "5", "--workers", "1", "--no-progress"]) == 0
    out = capsys.readouterr().out
    assert "2 of 2 rows re-run: 2 reproduce every recorded field, 0 differ, 0 failed" in out
    assert (src / "results.jsonl").read_bytes() == before  # never written

    rows = [json.loads(line) for line in before.decode().splitlines()]
    rows[0]["result"]["travel_time_s"] += 1.0  # as if written by other code
    del rows[1]["result"]["messages"]["sent"]  # as if written before the field existed
    tampered = tmp_path / "tampered.jsonl"
    tampered.write_text("".join(json.dumps(r) + "\n" for r in rows))
    assert cli(["reproduce", str(tampered), "--workers", "1", "--no-progress"]) == 1
    out = capsys.readouterr().out
    assert "1 reproduce every recorded field, 1 differ" in out and f"{rows[0]['key']}: travel_time_s" in out
    assert "1 of the rows do not record (added since): messages.sent" in out

    rows[0]["config"]["run"]["physics_dt"] = -1.0  # a config this code refuses: the re-run fails, saying why
    bad = tmp_path / "bad.jsonl"
    bad.write_text(json.dumps(rows[0]) + "\n")
    assert cli(["reproduce", str(bad), "--workers", "1", "--no-progress"]) == 1
    out = capsys.readouterr().out
    assert "0 differ, 1 failed" in out and "the re-run failed: ValueError: run.physics_dt" in out


def test_bad_input_is_one_line_and_exit_2(tmp_path, capsys):
    assert cli(["reproduce", str(tmp_path / "none")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("firenav reproduce: error:") and "\n" not in err
    (tmp_path / "results.jsonl").write_text("")
    assert cli(["reproduce", str(tmp_path), "--sample", "0"]) == 2


def test_sample_is_seeded_and_skips_failed_rows():
    rows = [{"key": f"k{i}", "status": "ok" if i % 3 else "failed", "result": {} if i % 3 else None} for i in range(30)]
    a, b = sample_rows(rows, 5, seed=1), sample_rows(rows, 5, seed=1)
    assert [r["key"] for r in a] == [r["key"] for r in b] and len(a) == 5
    assert all(r["status"] == "ok" for r in a)
    assert [r["key"] for r in sample_rows(rows, 5, seed=2)] != [r["key"] for r in a]


def test_compare_is_exact_by_dotted_field_and_names_absent_fields():
    assert compare({"a": 1.0, "b": float("nan")}, {"a": 1.0, "b": float("nan")}, "k") == []
    d = compare({"a": 1.0, "b": 2, "m": {"x": 1}}, {"a": 1.0000001, "c": 3, "m": {"x": 1, "y": 2}}, "k")
    assert [(x.field, x.recorded, x.now) for x in d] == [("a", 1.0, 1.0000001), ("b", 2, ABSENT), ("c", ABSENT, 3),
                                                        ("m.y", ABSENT, 2)]
    assert abs(d[0].gap - 1e-7) < 1e-12
    assert [x.added for x in d] == [False, False, True, True]
    team = compare({"robots": [{"t": 1.0}, {"t": 2.0}]}, {"robots": [{"t": 1.0}, {"t": 2.5, "w": 0}]}, "k")
    assert [(x.field, x.recorded, x.now) for x in team] == [("robots.1.t", 2.0, 2.5), ("robots.1.w", ABSENT, 0)]
