"""``firenav fds``: FDS input for an environment (``export``), FDS output as a fire field (``import``)."""
from __future__ import annotations

import sys
from pathlib import Path

from experiments.cli.common import add_config_options, build_config


def add_parser(sub) -> None:
    p = sub.add_parser("fds", help="FDS files: write an environment's FDS input, read FDS output as a fire")
    fsub = p.add_subparsers(dest="fds_command", required=True, parser_class=type(p))

    e = fsub.add_parser("export", help="write DIR/<chid>.fds for an environment")
    e.add_argument("--env", default="0", help="environment id (0..9 the paper's) or scenario name (default 0)")
    e.add_argument("--out", type=Path, required=True, metavar="DIR", help="folder for the .fds file")
    e.add_argument("--cell", type=float, default=0.5, help="FDS cell size (m), default 0.5")
    e.add_argument("--meshes", type=int, default=4, help="number of meshes (one MPI process each), default 4")
    e.add_argument("--devc-spacing", type=float, default=5.0, help="grid thermocouple spacing (m), default 5")
    e.add_argument("--height", type=float, help="domain height (m), default 4 x fire.bed_flame_height")
    add_config_options(e)
    e.set_defaults(func=export)

    i = fsub.add_parser("import", help="turn FDS output (a folder or its _devc.csv) into a fire field file")
    i.add_argument("source", type=Path, help="FDS output folder, or its CHID_devc.csv")
    i.add_argument("--out", type=Path, required=True, metavar="FILE", help="fire field file to write (.npz)")
    i.add_argument("--env", help="environment whose arena is the grid (default: the bounds the .fds records)")
    i.add_argument("--bounds", type=float, nargs=4, metavar=("X0", "Y0", "X1", "Y1"), help="grid bounds (m)")
    i.add_argument("--cell", type=float, default=0.5, help="grid cell (m), default 0.5 (fire.cell)")
    i.add_argument("--frame-interval", type=float, default=2.0, help="frame spacing (s), default 2 (fire.frame_interval)")
    i.add_argument("--devices", default="*", help="glob over device ids to use (default all)")
    i.add_argument("--slice", action="store_true", help="use the temperature slice (needs fdsreader) instead of devices")
    i.set_defaults(func=import_)


def export(args) -> int:
    from simulation.fire.fds import export_fds

    cfg = build_config(args, env=args.env)
    try:
        path = export_fds(cfg.run.environment(), args.out, cfg.fire, cell=args.cell, meshes=args.meshes,
                          devc_spacing=args.devc_spacing, height=args.height)
    except OSError as exc:  # checked after the input, so bad input writes nothing
        raise ValueError(f"{args.out}: cannot write the FDS input ({exc.strerror})") from None
    print(path)
    sys.stdout.flush()
    return 0


def import_(args) -> int:
    from simulation.environment import by_name
    from simulation.fire.fds import import_devc, import_slice
    from simulation.fire.fds.importer import check_environment

    bounds = tuple(args.bounds) if args.bounds else None
    if args.env is not None:
        env = by_name(args.env)
        if not args.slice:
            check_environment(args.source, env)
        bounds = bounds or env.bounds
    if args.slice:
        field = import_slice(args.source, bounds=bounds, cell=args.cell, frame_interval=args.frame_interval)
    else:
        field = import_devc(args.source, bounds=bounds, cell=args.cell, frame_interval=args.frame_interval,
                            devices=args.devices)
    field.save(args.out)
    print(f"{args.out}: {len(field.times)} frames to {field.t_end:g} s on {field.ny} x {field.nx} cells of "
          f"{field.cell:g} m, max {field.max_temp():.1f} degC")
    sys.stdout.flush()
    return 0
