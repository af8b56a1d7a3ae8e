"""One module per ``wisardq`` subcommand: ``add_parser(subparsers)`` and ``run(args) -> int``."""
