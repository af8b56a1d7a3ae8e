"""The ``wisardq`` command line (DESIGN §8).

Exit codes: 0 success, 2 bad input (the message names the file, key or value and what was
expected; no traceback), 74 a full or read-only disk (``ENOSPC``, ``EFBIG``, ``EDQUOT``, ``EROFS``:
one line naming the path and what was kept; :mod:`wisardq.files.disk`), 130/143 stopped by
SIGINT/SIGTERM, 141 a closed output pipe (``wisardq worlds generate ... | head``: quietly, as a
program killed by SIGPIPE), 1 a bug. Each subcommand lives in :mod:`wisardq.cli.commands` as a module
with ``add_parser(subparsers)`` and ``run(args) -> int``.
"""

from __future__ import annotations

import argparse
import gc
import importlib
import os
import sys
from collections.abc import Sequence
from typing import TextIO

from wisardq import __version__
from wisardq.cli.plain_help import plain_text

# Subcommands in the order ``wisardq --help`` lists them, with their one-line help. Only the module of
# the command being run is imported, so ``wisardq run`` does not pay for Gymnasium, Ray or torch.
COMMANDS = {
    "run": "run the self-learning robot in a world and write its figures (the main job)",
    "view": "live pygame window of a learning run",
    "eval": "run learned knowledge greedily with learning frozen and report how it does",
    "reproduce": "run every paper experiment over many seeds and write REPORT.md",
    "worlds": "list the built-in worlds (or describe world files)",
    "robots": "list the built-in robot files (or print one as YAML)",
    "bench": "benchmark the simulator, the learners and the peers; print a table",
    "sweep": "sweep parameters over seeds and worlds (locally or on Ray); report a sweep table",
    "serve": "serve a simulated robot over TCP (JSON lines) for brick controllers",
    "export": "write a brick controller and a knowledge file to copy to an EV3",
    "gym": "train and evaluate the AutoWiSARD + Q-learning agent on a Gymnasium env",
    "compare": "compare the agent with baselines on the paper's tasks (COMPARISON.md)",
    "replay": "play back a run's --trace in a window, or into a GIF, MP4 or MCAP file",
}
EXIT_PIPE = 128 + 13  # the shell's code for a program SIGPIPE ended: its reader went away


def echo(*values: object, file: TextIO | None = None, flush: bool = False) -> None:
    """The one place the commands write to the console (stdout, or ``file`` such as stderr)."""
    out = file if file is not None else sys.stdout
    out.write(" ".join(str(v) for v in values) + "\n")
    if flush:
        out.flush()


class _Parser(argparse.ArgumentParser):
    def format_help(self) -> str:
        return plain_text(super().format_help())

    def error(self, message: str) -> None:  # type: ignore[override]
        self.print_usage(sys.stderr)
        echo(f"{self.prog}: error: {message}", file=sys.stderr)
        raise SystemExit(2)


def build_parser(argv: Sequence[str] = ()) -> argparse.ArgumentParser:
    """The parser; the full subparser is built only for the command named in ``argv``."""
    chosen = next((a for a in argv if not a.startswith("-")), None)
    parser = _Parser(prog="wisardq", description="Self-learning robot navigation with AutoWiSARD and Q-learning.")
    parser.add_argument("--version", action="version", version=f"wisardq {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser, metavar="COMMAND")
    for name, help_text in COMMANDS.items():
        if name == chosen:
            importlib.import_module(f"wisardq.cli.commands.{name}").add_parser(sub)
        else:
            sub.add_parser(name, help=help_text)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    from wisardq.errors import EXIT_DISK, WisardqError
    from wisardq.files.disk import describe, is_disk_error

    argv = list(sys.argv[1:] if argv is None else argv)
    try:
        args = build_parser(argv).parse_args(argv)
    except BrokenPipeError:  # e.g. ``wisardq run --help | head -1``
        return closed_pipe()
    try:
        code = int(args.func(args) or 0)
        sys.stdout.flush()  # a closed pipe is found here, not in the interpreter's shutdown
        return code
    except BrokenPipeError:
        return closed_pipe()
    except WisardqError as e:  # every error wisardq reports (wisardq.errors), with its exit code
        echo(f"wisardq {args.command}: error: {e}", file=sys.stderr)
        return e.exit_code
    except OSError as e:
        if not is_disk_error(e):
            raise
        echo(f"wisardq {args.command}: error: {describe(e)}; what was there before is unchanged", file=sys.stderr)
        return EXIT_DISK
    except KeyboardInterrupt:
        echo(f"wisardq {args.command}: interrupted", file=sys.stderr)
        return 130


def closed_pipe() -> int:
    """The reader of our output went away (``| head``): stop quietly, as the Python docs advise.

    Python ignores SIGPIPE, so a write to a closed pipe raises BrokenPipeError; once it is caught,
    whatever is still buffered for stdout would raise again when the interpreter flushes it at exit.
    So the program's stdout is pointed at ``os.devnull`` (only the process's own: a caller that
    replaced ``sys.stdout``, such as a test, keeps it).
    """
    if sys.stdout is sys.__stdout__ and sys.stdout is not None:
        try:
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno())
            os.close(devnull)
        except (OSError, ValueError):
            pass
    return EXIT_PIPE


def entry() -> int:
    """The ``wisardq`` program: :func:`main`, then a quick exit.

    ``gc.freeze()`` puts every live object out of the collector's reach, so the interpreter's
    shutdown skips its final collections over some 180,000 numba and matplotlib objects: 0.3-0.4 s
    of a 2 s ``wisardq run`` (docs/benchmarks.md). Exit handlers still run, and every file has been
    closed by then. Only the program does this; tests and library code call :func:`main`. It also
    starts numba without its SciPy BLAS probe (:mod:`wisardq.loop.numba_start`), and runs :func:`main`
    with room on CPython's frame stack (:mod:`wisardq.loop.roomy_stack`: numba's compiler recursing
    back and forth across a stack chunk's end slowed a cold start).
    """
    from wisardq.loop.numba_start import skip_blas_probe
    from wisardq.loop.roomy_stack import call_with_room

    skip_blas_probe()
    code = call_with_room(main)
    gc.freeze()
    return code


if __name__ == "__main__":
    sys.exit(entry())
