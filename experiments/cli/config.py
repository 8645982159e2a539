"""``firenav config --show``: the full default config (or a checked file) as TOML, headed by the
folders a run reads and writes as TOML comments (so the output still loads with ``--config``)."""
from __future__ import annotations

from experiments.cli.common import add_config_options, build_config


def add_parser(sub) -> None:
    p = sub.add_parser("config", help="print the full config as TOML (and the cache and model folders)")
    p.add_argument("--show", action="store_true", help="print the config (the default action)")
    add_config_options(p)
    p.set_defaults(func=main)


def paths_header() -> str:
    """Comment lines naming the user cache folder, how many fires it keeps, and the robot models."""
    from simulation import cache
    from simulation.assets import model_dir

    return (f"# cache: {cache.cache_root()} (fire fields and route bounds; set by FIRENAV_CACHE, "
            f"else XDG_CACHE_HOME/firenav)\n"
            f"# cache keeps the {cache.keep_count()} most recently used fire fields (FIRENAV_CACHE_KEEP)\n"
            f"# robot model: {model_dir('pioneer3dx')}\n")


def main(args) -> int:
    cfg = build_config(args)
    print(paths_header() + cfg.to_toml(), end="")
    return 0
