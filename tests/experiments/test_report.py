"""Figure 5 tables, statements and fault table computed from rows (synthetic rows with known laws)."""
from __future__ import annotations

import math
from html.parser import HTMLParser

import numpy as np
import pytest

from experiments.study import claims, figures, report, tables
from experiments.config import NETWORK_STRATEGIES
from experiments.study.results import ResultsWriter, load_rows

RANGES = ("15", "20", "30", "40", "50", "60", "70", "global")


def _rv(label):
    return 100.0 if label == "global" else float(label)


def synth_rows(rng: np.random.Generator, travel, success, messages, n_env=10, roadmaps=2, fail_every=0):
    """Rows of a Figure-5 grid whose per-run values follow the given laws f(strategy, range m)."""
    rows = []
    i = 0
    for env in range(n_env):
        for rm in range(roadmaps):
            cells = [("onboard", "onboard")] + [(s, r) for s in NETWORK_STRATEGIES for r in RANGES]
            for strategy, rl in cells:
                x = 0.0 if rl == "onboard" else _rv(rl)
                i += 1
                tags = {"env": str(env), "roadmap": rm, "strategy": strategy, "range": rl}
                key = f"env{env:04d}-rm{rm}-{strategy}-{rl}"
                if fail_every and i % fail_every == 0:
                    rows.append({"key": key, "status": "failed", "tags": tags, "config": {}, "result": None,
                                 "error": {"type": "RuntimeError", "message": "boom", "where": "run", "traceback": ""}})
                    continue
                ok = bool(rng.random() < success(strategy, x))
                cause = "success" if ok else ("believed_safe", "knowingly_hot", "stalled")[int(rng.integers(3))]
                res = {"reached": ok or bool(rng.random() < 0.5), "success": ok, "end_reason": "goal",
                       "cause": cause, "safe_route_existed": env != 3,
                       "travel_time_s": float(travel(strategy, x) + rng.normal(0, 5)),
                       "path_length_m": float(110 + rng.normal(0, 3)),
                       "messages_passed": int(max(0, messages(strategy, x) + rng.normal(0, 20))),
                       "messages_sent": int(max(0, 1.3 * messages(strategy, x) + rng.normal(0, 20))),
                       "controller_busy_s": float(0.01 * messages(strategy, x))}
                rows.append({"key": key, "status": "ok", "tags": tags, "config": {}, "result": res, "error": None})
    return rows


def paperlike(rng, **kw):
    """Rows that follow the paper's statements."""
    return synth_rows(
        rng,
        travel=lambda s, x: 330 if s == "onboard" else 420 - 1.5 * min(x, 50),
        success=lambda s, x: 0.3 if s == "onboard" else 0.95 - 0.004 * abs(x - 50),
        messages=lambda s, x: 0 if s == "onboard" else (40 * x if s == "spatiotemporal" else (40 * x if x < 50 else 8 * x)),
        **kw)


def verdicts(rows):
    return {s["statement"][:60]: s["verdict"] for s in claims.statements(rows)}


def find(rows, prefix):
    (v,) = [s for s in claims.statements(rows) if s["statement"].startswith(prefix)]
    return v


def test_tables_match_the_rows():
    rows = paperlike(np.random.default_rng(1), fail_every=17)
    tabs = tables.tables(rows)
    for t in tabs["travel_time"] + tabs["messages"] + tabs["success"]:
        rs = [r for r in rows if r["tags"]["strategy"] == t["strategy"] and r["tags"]["range"] == t["range"]]
        assert t["runs"] == len(rs)
        assert t["failed"] == sum(r["status"] == "failed" for r in rs)
    # recompute one of each metric from scratch
    t = next(x for x in tabs["travel_time"] if x["strategy"] == "border" and x["range"] == "30")
    v = [r["result"]["travel_time_s"] for r in rows if r["status"] == "ok" and r["result"]["reached"]
         and r["tags"]["strategy"] == "border" and r["tags"]["range"] == "30"]
    assert t["n"] == len(v) and t["mean"] == pytest.approx(np.mean(v)) and t["spread"] == pytest.approx(np.std(v, ddof=1))
    t = next(x for x in tabs["success"] if x["strategy"] == "onboard")
    v = [r["result"]["success"] for r in rows if r["status"] == "ok" and r["tags"]["strategy"] == "onboard"]
    p = np.mean(v)
    assert t["mean"] == pytest.approx(p) and t["spread"] == pytest.approx(math.sqrt(p * (1 - p) / len(v)))
    # plotting order: on-board first, ranges ascending, global last
    order = [x["range"] for x in tabs["messages"]]
    assert order[0] == "onboard" and order[-1] == "global" and order.index("15") < order.index("70")


def test_statements_agree_on_paperlike_data():
    v = verdicts(paperlike(np.random.default_rng(2)))
    assert list(v.values()).count("agrees") >= 6, v
    assert v[claims.STATEMENTS[0][0][:60]] == "agrees"  # travel time falls
    assert v[claims.STATEMENTS[4][0][:60]] == "agrees"  # network safer
    assert v[claims.STATEMENTS[5][0][:60]] == "agrees"  # border fewer messages


def test_statements_flip_when_the_data_contradicts_the_paper():
    rows = synth_rows(
        np.random.default_rng(3),
        travel=lambda s, x: 200 if s == "onboard" else 300 + 2 * x,  # travel time grows with range
        success=lambda s, x: 0.9 if s == "onboard" else 0.3,  # network less safe
        messages=lambda s, x: 100 * x if s == "border" else 50 * x)  # border sends more
    assert find(rows, "(a) Travel time falls")["verdict"] == "disagrees"
    assert find(rows, "(b) Both network")["verdict"] == "disagrees"
    assert find(rows, "(c) Border-response sends")["verdict"] == "disagrees"
    onboard = find(rows, "(a) On-board")
    assert onboard["verdict"] == "agrees"  # on-board is still the fastest here
    mean = np.mean([r["result"]["travel_time_s"] for r in rows if r["tags"]["strategy"] == "onboard" and r["result"]["reached"]])
    assert f"{mean:.1f} s" in onboard["measured"]


def test_report_from_file_equals_report_from_rows(tmp_path):
    rows = paperlike(np.random.default_rng(4), fail_every=23)
    rng = np.random.default_rng(5)
    with ResultsWriter(tmp_path / "results.jsonl") as w:
        for i in rng.permutation(len(rows)):  # completion order must not matter
            w.append(rows[i])
    written = report.write_report(tmp_path)
    assert {p.name for p in written} == {*figures.FIGURES.values(), figures.CAUSES_FIGURE, "report.md", "report.html"}
    for name in figures.FIGURES.values():
        data = (tmp_path / name).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 5000
    text = (tmp_path / "report.md").read_text()
    assert text == report.render(rows)[0]
    assert report.render(load_rows(tmp_path))[1] == tables.tables(rows)
    for statement, _ in claims.STATEMENTS:
        assert statement in text
    assert "## Failed runs" in text and "boom" in text


def test_fault_table():
    rng = np.random.default_rng(6)
    rows = []
    for fault, p in (("baseline", 0.9), ("loss-90", 0.2), ("all-dead", 0.0)):
        for k, r in enumerate(paperlike(rng, n_env=3, roadmaps=1)[:6]):
            r = dict(r, key=f"{fault}-{k}", tags={**r["tags"], "fault": fault})
            if fault == "all-dead" and k == 0:
                r = dict(r, status="failed", result=None, error={"type": "PhysicsInstability", "message": "x"})
            elif r["status"] == "ok":
                r["result"] = dict(r["result"], success=bool(rng.random() < p))
            rows.append(r)
    t = report.fault_table(rows)
    assert [x["fault"] for x in t] == ["baseline", "all-dead", "loss-90"]  # the preset's order
    dead = t[1]
    assert dead["runs"] == 6 and dead["completed"] == 5 and dead["success_rate"] == 0.0
    assert "failed: PhysicsInstability 1" in dead["end_reasons"]
    text = report.render(rows)[0]
    assert "## Fault matrix" in text and "## Figure 5a" not in text


@pytest.mark.parametrize("keep", [{"onboard"}, {"border"}, {"onboard", "spatiotemporal"}])
def test_partial_grids_are_not_measured_rather_than_judged(keep, tmp_path):
    rows = [r for r in paperlike(np.random.default_rng(7), n_env=2) if r["tags"]["strategy"] in keep]
    st = claims.statements(rows)
    assert len(st) == len(claims.STATEMENTS)
    judged = {s["statement"][:12] for s in st if s["verdict"] != "not measured"}
    if keep == {"onboard"}:
        assert not judged
    assert find(rows, "(c) Border-response sends")["verdict"] == "not measured"
    report.write_report(tmp_path, rows)
    assert (tmp_path / "report.md").exists()


def test_cause_table_counts_every_completed_run_once():
    rows = paperlike(np.random.default_rng(6), fail_every=19)
    t = tables.cause_table(rows)
    from experiments.episode import CAUSES

    for line in t:
        done = [r for r in rows if r["status"] == "ok" and r["tags"]["strategy"] == line["strategy"]
                and r["tags"]["range"] == line["range"]]
        assert sum(line[c] for c in CAUSES) == line["runs"] == len(done)
        assert line["success"] == sum(r["result"]["success"] for r in done)
    gap = {g["env"]: g for g in tables.gap_table(rows)}
    assert gap["3"]["safe_route"] is False and gap["0"]["safe_route"] is True
    assert sum(g["border"][1] for g in gap.values()) == sum(1 for r in rows if r["status"] == "ok"
                                                          and r["tags"]["strategy"] == "border")


def test_abstract_claim_3_needs_a_small_fraction_of_global_messages():
    agree = find(paperlike(np.random.default_rng(7)), "Abstract (3)")
    assert agree["verdict"] == "agrees", agree  # border at 50 m: 400 vs 40 x 100 m-equivalent global
    costly = synth_rows(np.random.default_rng(7), travel=lambda s, x: 400,
                        success=lambda s, x: 0.3 if s == "onboard" else 0.9,
                        messages=lambda s, x: 0 if s == "onboard" else (1000 if s == "spatiotemporal" else 900))
    v = find(costly, "Abstract (3)")
    assert v["verdict"] == "partly" and "small: at most 33 %" in v["measured"], v


class _Page(HTMLParser):
    """The parts of report.html the tests read: images, videos, captions, table rows, all tags."""

    def __init__(self, text):
        super().__init__()
        self.tags, self.images, self.videos, self.captions, self.rows = [], [], [], [], []
        self._cap = self._row = self._cell = None
        self.feed(text)

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        self.tags.append((tag, a))
        if tag == "img":
            self.images.append(a)
        elif tag == "video":
            self.videos.append(a)
        elif tag == "figcaption":
            self._cap = []
        elif tag == "tr":
            self._row = []
        elif tag in ("td", "th"):
            self._cell = []

    def handle_endtag(self, tag):
        if tag == "figcaption":
            self.captions.append("".join(self._cap))
            self._cap = None
        elif tag in ("td", "th") and self._row is not None:
            self._row.append("".join(self._cell).strip())
            self._cell = None
        elif tag == "tr":
            self.rows.append(self._row)
            self._row = None

    def handle_data(self, data):
        for part in (self._cap, self._cell):
            if part is not None:
                part.append(data)


def _with_peaks(rows, rng):
    """Rows with the fields a video pick reads (peak temperature, end reason)."""
    for r in rows:
        if r["status"] == "ok":
            hot = not r["result"]["success"]
            r["result"]["max_temperature_c"] = float(rng.uniform(70, 200) if hot else rng.uniform(25, 69))
            r["result"]["end_reason"] = "destroyed" if hot and r["result"]["max_temperature_c"] > 150 else "reached_goal"
    return rows


def test_report_html_is_one_self_contained_page(tmp_path):
    import base64

    from experiments.jsonio import dumps
    from experiments.study.picks import pick_runs

    rows = _with_peaks(paperlike(np.random.default_rng(8), fail_every=29), np.random.default_rng(9))
    rows[28]["error"]["message"] = "<b>boom</b> & <script>alert(1)</script>"  # autoescaped, not markup
    picks = pick_runs(rows, 6)
    (tmp_path / "videos").mkdir()
    for p in picks[:-1]:  # the last one's file is missing: it is left out of the page
        (tmp_path / p["video"]).write_bytes(b"placeholder")  # content only; a real video plays in test_report_browser
    (tmp_path / "videos" / "picked.json").write_text(dumps({"videos": picks}))
    report.write_report(tmp_path, rows)
    text = (tmp_path / "report.html").read_text()
    page = _Page(text)
    # figures: every panel inline, byte for byte the PNG written beside it
    names = {a["data-name"]: a["src"] for a in page.images}
    assert set(names) == {*figures.FIGURES.values(), figures.CAUSES_FIGURE}
    for name, src in names.items():
        assert src.startswith("data:image/png;base64,")
        assert base64.b64decode(src.split(",", 1)[1]) == (tmp_path / name).read_bytes()
    # self-contained: no script, no stylesheet or resource from elsewhere; links are relative
    assert not [t for t, _ in page.tags if t in ("script", "link", "iframe")]
    for _, a in page.tags:
        for k in ("src", "href"):
            assert not str(a.get(k, "")).startswith(("http:", "https:", "//", "/")), a
    assert "<script>alert(1)</script>" not in text and "&lt;script&gt;alert(1)&lt;/script&gt;" in text
    # the claims with their verdicts, as computed from the rows
    cells = {r[0]: r[1] for r in page.rows if r and len(r) == 4}
    assert len(cells) == len(claims.STATEMENTS) + 1  # and the header
    for s in claims.statements(rows):
        assert cells[s["statement"]] == s["verdict"]
    # the picked videos, by relative path, each with its caption; the one without a file is not shown
    assert [v["src"] for v in page.videos] == [p["video"] for p in picks[:-1]]
    assert all("muted" in v and "controls" in v for v in page.videos)
    for p, cap in zip(picks[:-1], page.captions):
        assert cap == p["title"] + p["caption"]
    # the cause breakdown and the per-environment table
    plain = [r for r in rows if not r["tags"].get("fault")]
    for head, body in (tables.cause_cells(tables.cause_table(plain)), tables.gap_cells(tables.gap_table(plain))):
        assert head in page.rows and all(line in page.rows for line in body)
    assert [r[0] for r in page.rows if r and r[0].isdigit()] == [str(e) for e in range(10)]  # one line per env


def test_report_html_without_videos_or_network_runs(tmp_path):
    rows = [r for r in paperlike(np.random.default_rng(10), n_env=2) if r["tags"]["strategy"] == "onboard"]
    report.write_report(tmp_path, rows)
    page = _Page((tmp_path / "report.html").read_text())
    assert not page.videos and "Picked runs" not in (tmp_path / "report.html").read_text()
    cells = {r[0]: r[1] for r in page.rows if r and len(r) == 4 and r[0] != "statement"}
    assert len(cells) == len(claims.STATEMENTS) and set(cells.values()) == {"not measured"}
