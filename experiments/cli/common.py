"""Options shared by the ``firenav`` subcommands: config files, ``--set`` overrides, ``--range``."""
from __future__ import annotations

from experiments.config import RunConfig, parse_value


def add_config_options(p) -> None:
    """``--config FILE``, ``--set section.key=value`` (repeatable) and ``--controller FILE``."""
    p.add_argument("--config", metavar="FILE", help="TOML config file (see `firenav config --show`)")
    p.add_argument("--set", metavar="SECTION.KEY=VALUE", action="append", default=[],
                   help="override one config field, e.g. --set network.loss=0.3 (repeatable)")
    p.add_argument("--controller", metavar="FILE", help="TOML file of tracking gains (from `firenav tune`)")


def query_range(text: str) -> float:
    """``--range`` value: metres or ``global``."""
    v = parse_value(text)
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise ValueError(f"--range: expected metres or 'global', got {text!r}")
    if not v > 0:
        raise ValueError(f"--range: must be > 0 m or 'global', got {text}")
    return float(v)


def build_config(args, base: RunConfig | None = None, **run_fields) -> RunConfig:
    """Defaults <- --config file <- explicit flags (``run_fields``) <- --controller <- --set."""
    cfg = base if base is not None else RunConfig.default()
    if getattr(args, "config", None):
        cfg = RunConfig.from_toml(args.config)
    fields = {k: v for k, v in run_fields.items() if v is not None}
    if fields:
        cfg = cfg.replace("run", **fields)
    if getattr(args, "controller", None):
        from experiments.config import read_toml

        gains = read_toml(args.controller)
        gains = gains.get("controller", gains)
        d = cfg.to_dict()
        d["controller"] = gains
        cfg = RunConfig.from_dict(d, where=args.controller)
    if getattr(args, "set", None):
        cfg = cfg.with_overrides(args.set)
    return cfg
