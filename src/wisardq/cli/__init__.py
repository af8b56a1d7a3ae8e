"""The ``wisardq`` command line: :mod:`~wisardq.cli.program` (parsing, dispatch, exit codes) and one
module per subcommand in :mod:`wisardq.cli.commands`."""

from wisardq.cli.program import build_parser, echo, entry, main

__all__ = ["build_parser", "echo", "entry", "main"]
