"""The ``wisardq`` command line (DESIGN §8).

Exit codes: 0 success, 2 bad input (the message names the file, key or value and what was
expected; no traceback), 1 a bug. Each subcommand lives in :mod:`wisardq.commands` as a module
with ``add_parser(subparsers)`` and ``run(args) -> int``.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

from wisardq import __version__

# Subcommand modules, in the order ``wisardq --help`` lists them.
COMMANDS = ("run", "view", "reproduce", "worlds", "bench", "sweep", "serve", "export", "gym", "compare")


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # type: ignore[override]
        self.print_usage(sys.stderr)
        print(f"{self.prog}: error: {message}", file=sys.stderr)
        raise SystemExit(2)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="wisardq", description="Self-learning robot navigation with AutoWiSARD and Q-learning.")
    parser.add_argument("--version", action="version", version=f"wisardq {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for name in COMMANDS:
        try:
            module = importlib.import_module(f"wisardq.commands.{name}")
        except ModuleNotFoundError as e:
            if e.name == f"wisardq.commands.{name}":
                continue  # a command not built yet in this checkout
            raise
        module.add_parser(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    from wisardq.errors import UsageError
    from wisardq.knowledge import KnowledgeError
    from wisardq.sim.world import WorldError

    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except (UsageError, KnowledgeError, WorldError) as e:
        print(f"wisardq {args.command}: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"wisardq {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
