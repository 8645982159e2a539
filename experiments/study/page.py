"""``report.html``: a sweep's report as one page that opens from the file system, no server.

Self-contained but for the videos: the figures (the PNGs ``report.write_report`` wrote beside
it) are inlined as ``data:image/png;base64`` URIs, the style is inline, there is no script; the
picked runs' videos (``DIR/videos/picked.json``, see ``experiments.study.videos``) are referenced
by their relative path ``videos/<key>.mp4``. Rendered with jinja2 (autoescaped) from the package
template ``templates/report.html.j2``; the tables are the cells of ``report.md``'s tables.
"""
from __future__ import annotations

import base64
from pathlib import Path

from experiments.study.claims import statements
from experiments.study.figures import CAUSES_FIGURE, FIGURES, TITLES
from experiments.study.tables import cause_cells, cause_table, env_order, gap_cells, gap_table, table_cells, tables

TEMPLATE = "report.html.j2"
HTML_NAME = "report.html"
#: Sections of Figure 5: heading and the metrics whose panel and table it shows.
SECTIONS = (("Figure 5a: travel time", ("travel_time", "safe_travel_time")),
            ("Figure 5b: success rate", ("success",)),
            ("Figure 5c: messages", ("messages", "transmissions")))


def data_uri(path: str | Path) -> str:
    """A PNG file as a ``data:image/png;base64,...`` URI."""
    return "data:image/png;base64," + base64.b64encode(Path(path).read_bytes()).decode("ascii")


def _table(cells: tuple[list[str], list[list[str]]]) -> dict:
    return {"head": cells[0], "body": cells[1]}


def _figure(out: Path, name: str, title: str) -> dict | None:
    path = out / name
    return {"src": data_uri(path), "alt": title, "name": name} if path.is_file() else None


def context(rows: list[dict], out_dir: str | Path, source: str = "results.jsonl") -> dict:
    """What the template shows, from ``rows`` and the figures and picked videos in ``out_dir``."""
    from experiments.study.report import fault_cells, fault_table
    from experiments.study.videos import read_picked

    out = Path(out_dir)
    rows = sorted(rows, key=lambda r: r["key"])
    plain = [r for r in rows if not r["tags"].get("fault") and int(r["tags"].get("robots", 1)) == 1]
    faulty = [r for r in rows if r["tags"].get("fault")]
    tabs = tables(plain) if plain else {}
    sections = []
    for heading, metrics in SECTIONS if plain else ():
        panels = [{"title": TITLES[m], "figure": _figure(out, FIGURES[m], TITLES[m]),
                   "table": _table(table_cells(tabs[m], m))} for m in metrics if tabs.get(m)]
        sections.append({"heading": heading, "panels": panels})
    videos = [v for v in read_picked(out) if isinstance(v, dict) and (out / str(v.get("video", ""))).is_file()]
    pair = [v for v in videos if v.get("group") == "pair"]
    thr = next((r["config"]["run"]["safety_threshold"] for r in plain if r.get("config", {}).get("run")), 70.0)
    return {
        "title": "firenav sweep report",
        "source": source,
        "runs": len(rows),
        "failed": sum(r["status"] != "ok" for r in rows),
        "envs": sorted({r["tags"]["env"] for r in plain}, key=env_order),
        "roadmaps": len({r["tags"]["roadmap"] for r in plain}),
        "threshold": f"{thr:g}",
        "sections": sections,
        "causes": ({"figure": _figure(out, CAUSES_FIGURE, "why runs ended"),
                    "table": _table(cause_cells(cause_table(plain)))} if plain else None),
        "gap": _table(gap_cells(gap_table(plain))) if plain else None,
        "statements": [{**s, "css": "v-" + s["verdict"].replace(" ", "-")} for s in statements(plain)] if plain else [],
        "pair": pair,
        "pair_heading": (f"On-board only vs border-response, environment {pair[0]['env']}, roadmap {pair[0]['roadmap']}"
                         if pair else ""),
        "videos": [v for v in videos if v.get("group") != "pair"],
        "faults": _table(fault_cells(fault_table(faulty))) if faulty else None,
        "errors": [{"key": r["key"], "error": f"{r['error']['type']}: {r['error']['message'][:300]}"}
                   for r in rows if r["status"] != "ok"],
    }


def environment():
    """The jinja2 environment of the package's templates (autoescaping on, undefined names an error)."""
    import jinja2

    return jinja2.Environment(loader=jinja2.PackageLoader("experiments.study", "templates"), autoescape=True,
                              undefined=jinja2.StrictUndefined, trim_blocks=True, lstrip_blocks=True,
                              keep_trailing_newline=True)


def render_html(rows: list[dict], out_dir: str | Path, source: str = "results.jsonl") -> str:
    """The text of ``report.html`` for ``rows``, with the figures and videos found in ``out_dir``."""
    return environment().get_template(TEMPLATE).render(**context(rows, out_dir, source))
