"""``wisardq bench``: our speed and, where their venvs exist, the peers' on the same task, with ratios.

The harness lives in the source checkout (``benchmarks/harness/``), not in the installed library:
this command finds it beside the package and says so when there is none.

The task (``benchmarks/harness/bench.py``): one 13-beam differential-drive robot in a 10 x 10 m world with
4 walls and 10 obstacles, headless. Ours runs the whole self-learning loop per cycle; IR-SIM and
irsim-x step physics and read the lidar; wisardpkg's ClusWisard is timed against one AutoWiSARD
step. Peers run from ``benchmarks/.venv-*`` (``bash benchmarks/peers.sh``) when run from the
repository. Figures are medians (min-max) of repeated fresh runs; ``--json`` prints all of them.
"""

from __future__ import annotations

import argparse
import importlib
import json
import shlex
import sys
from pathlib import Path
from types import ModuleType
from typing import Any

from wisardq.cli import echo
from wisardq.cli.argtypes import positive_int
from wisardq.errors import UsageError


def add_parser(sub: Any) -> None:
    p = sub.add_parser("bench", help="benchmark the simulator, the learners and the peers; print a table",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)  # fmt: skip
    p.add_argument("--json", action="store_true", help="print every figure as JSON (stdout) instead of the table")
    p.add_argument("--quick", action="store_true", help="tiny budgets: a smoke test, not a measurement")
    p.add_argument("--repeats", type=positive_int, help="repeats per figure (default 5)")
    p.add_argument("--batch", type=positive_int, help="robots in the batch figure (default 256)")
    p.add_argument("--no-peers", action="store_true", help="skip the peers")
    p.add_argument("--no-start", action="store_true", help="skip the cold/warm `wisardq run` process timings")
    p.add_argument("--out", metavar="DIR", type=Path,
                   help="also write the raw JSON (DIR/bench.json) and its Markdown table (DIR/bench.md); "
                   "a run already there moves to DIR/history/")  # fmt: skip
    p.add_argument("--render", metavar="DIR", type=Path,
                   help="run nothing: rewrite the generated sections of the --into files from DIR's raw JSON")
    p.add_argument("--into", metavar="FILE", type=Path, nargs="+", default=[],
                   help="files whose '<!-- bench:NAME -->' sections --render rewrites, e.g. README.md "
                   "docs/benchmarks.md")  # fmt: skip
    p.set_defaults(func=run)


CHECKOUT = Path(__file__).resolve().parents[4]  # src/wisardq/cli/commands/bench.py -> the checkout


def load_harness() -> ModuleType:
    """The benchmark harness package of the source checkout (``benchmarks/harness``), imported."""
    folder = CHECKOUT / "benchmarks"
    if not (folder / "harness" / "__init__.py").is_file():
        raise UsageError("wisardq bench runs the benchmark harness of a source checkout (benchmarks/harness/), and "
                         f"this installation has none (looked in {folder}); clone the repository, `pip install -e .` "
                         "it and run `make bench`")  # fmt: skip
    if str(folder) not in sys.path:
        sys.path.insert(0, str(folder))
    harness = importlib.import_module("harness")
    for part in ("bench", "report"):
        importlib.import_module(f"harness.{part}")
    return harness


def command_line(args: argparse.Namespace) -> str:
    """The ``wisardq bench`` command that reproduces this run."""
    parts = ["wisardq", "bench"]
    for flag in ("json", "quick", "no_peers", "no_start"):
        if getattr(args, flag):
            parts.append("--" + flag.replace("_", "-"))
    for opt in ("repeats", "batch", "out"):
        if getattr(args, opt):
            parts += [f"--{opt}", str(getattr(args, opt))]
    return shlex.join(parts)


def run(args: argparse.Namespace) -> int:
    harness = load_harness()
    benchreport = harness.report

    if args.render:
        if not args.into:
            raise UsageError("--render needs --into FILE... (the files whose generated sections to rewrite)")
        changed = benchreport.render_files(args.render, args.into)
        echo(f"rewrote {', '.join(map(str, changed))}" if changed else "every generated section is up to date")
        return 0
    if args.into:
        raise UsageError("--into goes with --render DIR")
    bench = harness.bench

    budget = bench.Budget.quick() if args.quick else bench.Budget()
    if args.repeats:
        budget.repeats = args.repeats
    if args.batch:
        budget.batch = args.batch

    def log(msg: str) -> None:
        if not args.json:
            echo(f"[bench] {msg}", file=sys.stderr, flush=True)

    res = bench.run_all(budget, peers=not args.no_peers, starts=not args.no_start, log=log)
    res["command"] = command_line(args)
    if args.out:
        written = benchreport.write_run(res, args.out)
        log(f"wrote {', '.join(map(str, written))}")
    if args.json:
        echo(json.dumps(res, indent=1))
    else:
        echo(benchreport.table(res))
    return 0
