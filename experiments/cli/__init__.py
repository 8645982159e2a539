"""The ``firenav`` command line: one entry point, one module per subcommand.

Each subcommand is a module of this package (``experiments/cli/<name>.py``, listed in
``COMMANDS``) providing ``add_parser(subparsers)`` (registering its parser with ``set_defaults(func=...)``) and the
function it registers, which takes the parsed ``args`` and returns an exit status.

Errors a user can cause (bad ids, bad files, unwritable folders) are raised as ``ValueError``
or ``OSError`` and printed here as one line on stderr with exit status 2, never a traceback.
"""
from __future__ import annotations

import argparse
import importlib
import sys

#: Subcommands in the order ``firenav --help`` lists them.
COMMANDS = ("demo", "run", "arena", "sweep", "report", "reproduce", "fire", "fds", "tune", "config", "bench")


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # one line, exit status 2 (argparse's own convention)
        self.exit(2, f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="firenav", description="Robots navigating through fires with sensor networks.")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for name in COMMANDS:  # a missing or mistyped module is an ImportError here, not a lost command
        importlib.import_module(f"experiments.cli.{name}").add_parser(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except (ValueError, OSError) as exc:
        print(f"firenav {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"firenav {args.command}: interrupted", file=sys.stderr)
        return 130
