"""The policies' side-by-side report, on hand-made rows."""
import json

import pytest

from experiments.study.policies import main, markdown, select, summary, target_verdict


def _row(env, strategy, policy, success, cause, travel=400.0, wait=0.0, passed=10, rng="50"):
    rng = strategy if strategy in ("oracle", "onboard") else rng
    return {"key": f"{env}-{strategy}-{rng}-{policy}", "status": "ok",
            "tags": {"env": str(env), "roadmap": 0, "strategy": strategy, "range": rng},
            "config": {"run": {"policy": policy}},
            "result": {"success": success, "cause": cause, "travel_time_s": travel, "messages_passed": passed,
                       "messages_sent": 20, "wait_s": wait}}


ROWS = [_row(0, "oracle", "paper", True, "success", 700.0), _row(1, "oracle", "paper", True, "success"),
        _row(2, "oracle", "paper", False, "knowingly_hot"),
        _row(0, "border", "paper", False, "knowingly_hot"), _row(1, "border", "paper", True, "success", 380.0),
        _row(2, "border", "paper", False, "believed_safe"),
        _row(0, "border", "wait", True, "success", 900.0, 300.0), _row(1, "border", "wait", True, "success", 380.0),
        _row(2, "border", "wait", False, "knowingly_hot", 600.0, 200.0)]


def test_summary_counts_successes_against_the_oracle_on_the_same_runs():
    s = {x["category"]: x for x in summary(ROWS)}
    assert list(s) == ["border 50 paper", "border 50 wait", "oracle"]
    assert s["border 50 paper"]["successes"] == 1 and s["border 50 paper"]["of_oracle"] == pytest.approx(0.5)
    assert s["border 50 wait"]["successes"] == 2 and s["border 50 wait"]["of_oracle"] == pytest.approx(1.0)
    assert s["border 50 wait"]["travel_s"] == pytest.approx(640.0) and s["border 50 wait"]["wait_s"] == pytest.approx(500 / 3)
    assert s["border 50 wait"]["passed_per_100s"] == pytest.approx(100 * 10 * (1 / 900 + 1 / 380 + 1 / 600) / 3)
    assert s["oracle"]["of_oracle"] is None and s["border 50 paper"]["causes"]["believed_safe"] == 1
    lo, hi = s["border 50 wait"]["ci95"]
    assert 0 < lo < 2 / 3 < hi < 1


def test_markdown_has_a_line_per_category_and_environment():
    text = markdown(ROWS)
    assert "| border 50 wait | 2/3 |" in text and "| 2/3 | 100 % |" in text
    assert "| 2 | 0 | believed safe 400 | knowingly hot 600 | knowingly hot 400 |" in text


def test_paper_families_no_policy_ran_are_left_out_and_groups_split_the_environments():
    rows = ROWS + [_row(0, "spatiotemporal", "paper", True, "success", rng="15"),
                   _row(12, "oracle", "paper", True, "success"), _row(12, "border", "wait", False, "stalled"),
                   _row(12, "onboard", "paper", False, "knowingly_hot"), _row(12, "onboard", "predictive", True, "success")]
    kept = {r["key"] for r in select(rows)}
    assert "0-spatiotemporal-15-paper" not in kept and "12-onboard-onboard-predictive" in kept
    text = markdown(rows)
    assert "## environments 0..9 (the paper's)" in text and "## environments 10..29" in text
    assert "## all environments" in text and "| onboard predictive | 1/1 |" in text


def test_the_target_is_judged_on_share_and_messages():
    rows = [_row(e, "oracle", "paper", True, "success") for e in range(5)]
    rows += [_row(e, "border", "paper", e < 2, "success" if e < 2 else "knowingly_hot", passed=100) for e in range(5)]
    rows += [_row(e, "border", "predictive", e < 4, "success" if e < 4 else "believed_safe", passed=90) for e in range(5)]
    verdict = target_verdict(summary(rows))
    assert "**met**" in verdict and "80 % (4/5)" in verdict
    rows[-1]["result"]["messages_passed"] = 10_000
    assert "**not met**" in target_verdict(summary(rows))


def test_main_writes_the_report_and_figure_and_refuses_a_missing_folder(tmp_path, capsys):
    d = tmp_path / "runs"
    d.mkdir()
    (d / "results.jsonl").write_text("".join(json.dumps(r) + "\n" for r in ROWS))
    assert main([str(tmp_path / "out"), str(d)]) == 0
    assert (tmp_path / "out" / "report.md").is_file() and (tmp_path / "out" / "policies_success.png").stat().st_size > 1000
    assert main([str(tmp_path / "out2"), str(tmp_path / "nowhere")]) == 2
    assert "no results.jsonl" in capsys.readouterr().err and not (tmp_path / "out2").exists()


def test_a_policy_run_with_other_settings_is_a_category_of_its_own():
    from experiments.config import RunConfig

    patient = _row(0, "border", "wait", True, "success")
    patient["key"] += "-patient"
    patient["config"]["policy"] = dict(RunConfig.default().to_dict()["policy"], max_wait="inf")
    plain = _row(0, "border", "wait", False, "knowingly_hot")
    plain["config"]["policy"] = RunConfig.default().to_dict()["policy"]
    names = [s["category"] for s in summary(ROWS[:1] + [plain, patient])]
    assert names == ["border 50 wait", "border 50 wait[max_wait=inf]", "oracle"]
