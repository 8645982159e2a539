"""The policies' side-by-side report, on hand-made rows."""
import pytest

from experiments.study.policies import markdown, summary


def _row(env, strategy, policy, success, cause, travel=400.0, wait=0.0):
    return {"key": f"{env}-{strategy}-{policy}", "status": "ok",
            "tags": {"env": str(env), "roadmap": 0, "strategy": strategy, "range": "50" if strategy != "oracle" else "oracle"},
            "config": {"run": {"policy": policy}},
            "result": {"success": success, "cause": cause, "travel_time_s": travel, "messages_passed": 10,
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
    assert s["oracle"]["of_oracle"] is None and s["border 50 paper"]["causes"]["believed_safe"] == 1
    lo, hi = s["border 50 wait"]["ci95"]
    assert 0 < lo < 2 / 3 < hi < 1


def test_markdown_has_a_line_per_category_and_environment():
    text = markdown(ROWS)
    assert "| border 50 wait | 2/3 |" in text and "100 % (2/2)" in text
    assert "| 2 | 0 | believed safe 400 | knowingly hot 600 | knowingly hot 400 |" in text
