"""report.html with a real picked video (rendered on a Dask worker), opened in headless Chromium
through the DevTools protocol: every image loads, every video has a duration and plays, no
console errors. The screenshot is kept in the test's tmp folder and ``out/test-artefacts/``."""
from __future__ import annotations

import json
import math
import shutil
import subprocess
import time
import urllib.request

import numpy as np
import pytest

from experiments.config import RunConfig
from experiments.episode import run_episode
from experiments.study import report
from experiments.study.picks import PICKED_NAME, VIDEOS_DIR
from experiments.study.videos import read_picked, render_videos
from test_report import paperlike  # the synthetic Figure-5 rows (same folder)

BROWSERS = ("chromium", "chromium-browser", "google-chrome")
FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--remote-debugging-port=0", "--window-size=1400,1000", "--autoplay-policy=no-user-gesture-required")


def arena_row() -> dict:
    """A real run (the arena, global spatiotemporal query, a few seconds) as a results row."""
    cfg = RunConfig.default().replace("run", env="real-robot-arena", strategy="spatiotemporal",
                                      query_range=math.inf, end_time=406.0, robot_limit_c=1e6)
    res = run_episode(cfg, bound=False)
    res.pop("config"), res.pop("wall_time_s", None)
    tags = {"env": "real-robot-arena", "roadmap": 0, "strategy": "spatiotemporal", "range": "global"}
    return {"key": "env-real-robot-arena-rm0-spatiotemporal-rglobal", "status": "ok", "tags": tags,
            "config": cfg.to_dict(), "result": res, "error": None}


@pytest.fixture(scope="module")
def rendered(tmp_path_factory):
    """A sweep folder whose one real run got its video through ``render_videos`` on one worker."""
    out = tmp_path_factory.mktemp("sweep")
    row = arena_row()
    entries = render_videos([row], out, 1, workers=1, progress=False)
    return out, row, entries


def test_render_videos_writes_the_picked_run(rendered, tmp_path):
    out, row, entries = rendered
    (e,) = entries
    assert e["key"] == row["key"] and e["title"] == "worst failure of spatiotemporal"
    assert e["codec"] == "h264" and e["reproduced"] is True  # the re-run on the worker is the row's run
    video = out / e["video"]
    assert video.is_file() and e["bytes"] == video.stat().st_size > 1000
    assert read_picked(out) == entries
    # again: the listed video is kept, not rendered again; then picked no more, it is deleted
    again = tmp_path / "again"
    shutil.copytree(out, again)
    before = (again / e["video"]).stat().st_mtime_ns
    assert render_videos([row], again, 1, progress=False) == entries
    assert (again / e["video"]).stat().st_mtime_ns == before
    assert render_videos([row], again, 0, progress=False) == []
    assert not (again / e["video"]).exists() and read_picked(again) == []


# ---------------------------------------------------------------- the browser

class DevTools:
    """A minimal DevTools-protocol client of one page target: ``call`` a method, keep the events."""

    def __init__(self, ws):
        self.ws = ws  # a websockets.sync connection
        self.next_id = 0
        self.events: list[dict] = []

    def call(self, method: str, timeout: float = 30.0, **params) -> dict:
        self.next_id += 1
        my = self.next_id
        self.ws.send(json.dumps({"id": my, "method": method, "params": params}))
        end = time.monotonic() + timeout
        while True:
            msg = json.loads(self.ws.recv(timeout=max(0.1, end - time.monotonic())))
            if msg.get("id") == my:
                if "error" in msg:
                    raise RuntimeError(f"{method}: {msg['error']}")
                return msg["result"]
            self.events.append(msg)

    def wait(self, event: str, timeout: float = 30.0) -> dict:
        end = time.monotonic() + timeout
        while True:
            for m in self.events:
                if m.get("method") == event:
                    return m
            self.events.append(json.loads(self.ws.recv(timeout=max(0.1, end - time.monotonic()))))

    def evaluate(self, expression: str, timeout: float = 30.0):
        r = self.call("Runtime.evaluate", timeout=timeout, expression=expression, awaitPromise=True,
                      returnByValue=True)
        if "exceptionDetails" in r:
            raise RuntimeError(f"page script failed: {r['exceptionDetails']}")
        return r["result"]["value"]


@pytest.fixture(scope="module")
def chromium():
    exe = next((p for p in map(shutil.which, BROWSERS) if p), None)
    if exe is None:
        pytest.skip("chromium not found (install the Debian package: apt-get install chromium; .ci/run does)")
    pytest.importorskip("websockets", reason="the DevTools client needs websockets (the dev extra)")
    return exe


@pytest.fixture
def browser(chromium, tmp_path):
    """A headless Chromium with a fresh profile; yields the DevTools client of its page."""
    profile = tmp_path / "profile"
    log = open(tmp_path / "chromium.log", "wb")
    proc = subprocess.Popen([chromium, *FLAGS, f"--user-data-dir={profile}", "about:blank"],
                            stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    try:
        port_file, end = profile / "DevToolsActivePort", time.monotonic() + 30
        while not (port_file.is_file() and port_file.read_text().count("\n") >= 1):
            if proc.poll() is not None or time.monotonic() > end:
                pytest.fail(f"chromium did not start: {(tmp_path / 'chromium.log').read_text()[-2000:]}")
            time.sleep(0.1)
        port = int(port_file.read_text().split()[0])
        with urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list", timeout=10) as r:
            page = next(t for t in json.load(r) if t["type"] == "page")
        from websockets.sync.client import connect

        with connect(page["webSocketDebuggerUrl"], max_size=None, open_timeout=20) as ws:
            yield DevTools(ws)
    finally:
        proc.terminate()
        try:
            proc.wait(10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
        log.close()


VIDEO_CHECK = """
Promise.all([...document.querySelectorAll('video')].map(v => new Promise(resolve => {
  let t0 = null;
  const done = extra => resolve(Object.assign({src: v.getAttribute('src'), duration: v.duration, t0: t0,
      t: v.currentTime, error: v.error ? v.error.code : null}, extra));
  const start = () => {
    v.muted = true; t0 = v.currentTime;
    v.play().then(() => {
      const check = () => (v.currentTime > t0 || v.ended) ? done({}) : setTimeout(check, 20);
      check();
    }, e => done({playError: String(e)}));
  };
  setTimeout(() => done({timeout: true}), 15000);
  v.addEventListener('error', () => done({}), {once: true});
  if (v.readyState >= 1) start(); else v.addEventListener('loadedmetadata', start, {once: true});
  if (v.readyState < 1) v.load();
})))
"""


def test_report_html_in_chromium(chromium, rendered, browser, repo_root, tmp_path):
    out, row, entries = rendered
    rows = paperlike(np.random.default_rng(11)) + [row]
    report.write_report(out, rows)
    assert (out / VIDEOS_DIR / PICKED_NAME).is_file()
    dt = browser
    for domain in ("Page", "Runtime", "Log"):
        dt.call(f"{domain}.enable")
    dt.call("Page.navigate", url=(out / "report.html").as_uri())
    dt.wait("Page.loadEventFired")
    images = dt.evaluate("[...document.images].map(i => ({name: i.dataset.name, w: i.naturalWidth, ok: i.complete}))")
    assert len(images) == 6 and all(i["ok"] and i["w"] > 0 for i in images), images
    videos = dt.evaluate(VIDEO_CHECK)
    assert [v["src"] for v in videos] == [e["video"] for e in entries]
    for v in videos:
        assert v["error"] is None and "playError" not in v and "timeout" not in v, v
        assert v["duration"] > 0 and v["t"] > v["t0"], v  # it has a length and it plays
    # a full-page screenshot, kept as the test's artefact
    size = dt.call("Page.getLayoutMetrics")["cssContentSize"]
    shot = dt.call("Page.captureScreenshot", format="png", captureBeyondViewport=True,
                   clip={"x": 0, "y": 0, "width": size["width"], "height": min(size["height"], 12000), "scale": 1})
    import base64

    png = base64.b64decode(shot["data"])
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    (tmp_path / "report.png").write_bytes(png)
    artefacts = repo_root / "out" / "test-artefacts"
    artefacts.mkdir(parents=True, exist_ok=True)
    (artefacts / "report.png").write_bytes(png)
    time.sleep(0.2)  # let late console messages arrive
    dt.call("Runtime.evaluate", expression="1")
    errors = [m for m in dt.events
              if (m.get("method") == "Runtime.consoleAPICalled" and m["params"]["type"] in ("error", "assert"))
              or m.get("method") == "Runtime.exceptionThrown"
              or (m.get("method") == "Log.entryAdded" and m["params"]["entry"]["level"] == "error")]
    assert not errors, errors
