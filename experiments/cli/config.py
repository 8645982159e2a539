"""``firenav config --show``: the full default config (or a checked file) as TOML."""
from __future__ import annotations

from experiments.cli.common import add_config_options, build_config


def add_parser(sub) -> None:
    p = sub.add_parser("config", help="print the full config as TOML")
    p.add_argument("--show", action="store_true", help="print the config (the default action)")
    add_config_options(p)
    p.set_defaults(func=main)


def main(args) -> int:
    print(build_config(args).to_toml(), end="")
    return 0
