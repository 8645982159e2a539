"""Videos of a sweep's picked runs (``experiments.study.picks``), rendered on Dask after the sweep.

Each picked run is run again from its row's config with a video recorder (overview view,
640 x 480, H.264 where available) into ``DIR/videos/<key>.mp4``; runs are deterministic, so the
re-run is the run of the row, which each entry checks (``reproduced``: same end, travel time and
peak temperature). ``DIR/videos/picked.json`` lists the videos written, in pick order, each with
its caption (``picks.pick_runs``) and ``codec`` and ``bytes``. A video already listed there with
its file present is kept, not rendered again; videos listed before but no longer picked are
deleted.
"""
from __future__ import annotations

import sys
import time
from pathlib import Path

from experiments.config import RunConfig
from experiments.jsonio import dumps, loads
from experiments.study.picks import PICKED_NAME, VIDEOS_DIR, pick_runs
from simulation.files import writable_dir, write_atomic

#: The result fields a re-run must match for its video to be the row's run.
SAME = ("end_reason", "travel_time_s", "max_temperature_c")


def render_one(config: dict, path: str) -> dict:
    """Task: run ``config`` again recording the overview video to ``path``; its result's ``SAME``
    fields, ``video_codec`` and the video's size in bytes."""
    from experiments.episode import run_episode
    from experiments.study.runner import worker_fire

    cfg = RunConfig.from_dict(config)
    res = run_episode(cfg, fire=worker_fire(cfg), video=path, video_views="overview", bound=False)
    return {**{k: res.get(k) for k in SAME}, "codec": res["video_codec"], "bytes": Path(path).stat().st_size}


def read_picked(out_dir: str | Path) -> list[dict]:
    """The entries of ``DIR/videos/picked.json`` (none if it is missing)."""
    path = Path(out_dir) / VIDEOS_DIR / PICKED_NAME
    if not path.is_file():
        return []
    try:
        data = loads(path.read_text())
    except ValueError as exc:
        raise ValueError(f"{path}: not a picked-videos file ({exc})") from None
    if not isinstance(data, dict) or not isinstance(data.get("videos"), list):
        raise ValueError(f"{path}: not a picked-videos file (no 'videos' list)")
    return data["videos"]


def _reproduced(row_result: dict, got: dict) -> bool:
    return all(row_result.get(k) == got.get(k) for k in SAME)


def render_videos(rows: list[dict], out_dir: str | Path, k: int, *, client=None, workers: int | None = None,
                  scheduler: str | None = None, progress: bool = True) -> list[dict]:
    """Pick ``k`` runs of ``rows``, render their videos in parallel on Dask and write
    ``DIR/videos/picked.json``; returns its entries.

    client: an existing ``distributed.Client`` (else one is made from ``workers``/``scheduler``
    and closed at the end). A run whose re-run raises is left out (reported on stderr).
    """
    from tqdm import tqdm

    picks = pick_runs(rows, k)
    out = Path(out_dir)
    vdir = writable_dir(out / VIDEOS_DIR)
    by_key = {r["key"]: r for r in rows}
    old = {e["key"]: e for e in read_picked(out) if isinstance(e, dict) and "key" in e}
    done: dict[str, dict] = {}
    todo = []
    for p in picks:
        prev = old.get(p["key"])
        if prev and prev.get("codec") and (out / p["video"]).is_file():
            done[p["key"]] = {**p, **{k: prev[k] for k in ("codec", "bytes", "reproduced") if k in prev}}
        else:
            todo.append(p)
    if todo:
        own = client is None
        if own:
            from experiments.study.runner import make_client

            client = make_client(workers, scheduler)
        try:
            from distributed import as_completed

            futures = {client.submit(render_one, by_key[p["key"]]["config"], str(out / p["video"]), pure=False,
                                     key=f"video-{p['key']}-{time.time_ns()}"): p for p in todo}
            with tqdm(total=len(picks), initial=len(done), desc="videos", unit="video", file=sys.stderr,
                      disable=not progress, dynamic_ncols=True) as bar:
                for f in as_completed(list(futures)):
                    p = futures.pop(f)
                    try:
                        got = f.result()
                    except Exception as exc:
                        print(f"videos: {p['key']}: not rendered ({type(exc).__name__}: {exc})", file=sys.stderr)
                    else:
                        done[p["key"]] = {**p, "codec": got["codec"], "bytes": got["bytes"],
                                          "reproduced": _reproduced(by_key[p["key"]]["result"], got)}
                    f.release()
                    bar.update(1)
        finally:
            if own:
                from experiments.study.runner import close_client

                close_client(client)
    entries = [done[p["key"]] for p in picks if p["key"] in done]
    keep = {e["video"] for e in entries}
    for e in old.values():  # videos of earlier picks that are no longer picked
        v = e.get("video")
        if isinstance(v, str) and v not in keep and Path(v).parts[:1] == (VIDEOS_DIR,) and len(Path(v).parts) == 2 \
                and Path(v).suffix == ".mp4":
            (out / v).unlink(missing_ok=True)
    write_atomic(vdir / PICKED_NAME, dumps({"videos": entries}, indent=2) + "\n")
    return entries


def summary(entries: list[dict]) -> str:
    """One line about the videos written: how many, total MB, codecs, any that did not reproduce."""
    if not entries:
        return "videos: none written"
    mb = sum(e.get("bytes", 0) for e in entries) / 1e6
    codecs = ", ".join(sorted({str(e.get("codec")) for e in entries}))
    off = [e["key"] for e in entries if e.get("reproduced") is False]
    return (f"videos: {len(entries)} in {VIDEOS_DIR}/ ({mb:.1f} MB, {codecs})"
            + (f"; re-run differed from the row for {', '.join(off)}" if off else ""))
