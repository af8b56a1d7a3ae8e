"""``wisardq sweep``: seeds x worlds x parameter settings (x robots), one table row per run (docs/sweeps.md).

  wisardq sweep SPEC.yaml [--out TABLE] [--format parquet|csv] [--backend local|ray [--address A]]
  wisardq sweep report TABLE [--out DIR] [--x PARAM --y PARAM] [--target WORLD=STATES ...]

The spec's robot: is sonar13, ev3, a built-in robot file (wisardq robots) or a robot-file path;
robots: [A, B.yaml] sweeps several, each row naming its robot in the robot column.
A sweep streams one row per run (parameters, seed, world, the figures of metrics.json without the
curves) to TABLE (default runs/sweeps/SPEC.parquet, a folder of Parquet parts; or .csv). Run the same
command again after a kill or Ctrl-C and it carries on: finished runs are skipped, none is repeated.
The report writes heat maps (states and hit rate over two parameters, mean and spread over seeds)
and SWEEP.md naming the best settings.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import replace
from pathlib import Path
from typing import Any

from wisardq.cli import echo
from wisardq.cli.argtypes import positive_int
from wisardq.errors import UsageError
from wisardq.rl.intrinsic import REWARD_MODES

RUN_ONLY = ("format", "backend", "address", "chunk", "overwrite", "reward")
REPORT_ONLY = ("x", "y", "target", "tolerance")


def add_parser(sub: Any) -> None:
    p = sub.add_parser(
        "sweep",
        help="sweep parameters over seeds and worlds (locally or on Ray); report a sweep table",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
        usage="wisardq sweep SPEC.yaml [options]\n       wisardq sweep report TABLE [options]",
    )
    p.add_argument("spec", metavar="SPEC.yaml", help="the sweep spec (or the word 'report')")
    p.add_argument("table", nargs="?", metavar="TABLE", help="with 'report': the sweep table to report on")
    p.add_argument("--out", metavar="PATH", help="table to write (sweep) or report folder (report)")
    p.add_argument("--quiet", action="store_true", help="no progress bar and no summary")
    g = p.add_argument_group("sweep")
    g.add_argument("--format", choices=("parquet", "csv"), help="table format (default parquet)")
    g.add_argument("--backend", choices=("local", "ray"), help="where runs go (default local: all cores here)")
    g.add_argument(
        "--address",
        metavar="auto|HOST:PORT",
        help="Ray cluster to join: auto (started here by ray start) or HOST:PORT (default: a new local Ray)",
    )
    g.add_argument("--chunk", type=positive_int, help="runs per batched call / Ray task (default: automatic)")
    g.add_argument("--overwrite", action="store_true", help="discard an existing table instead of resuming it")
    g.add_argument("--reward", choices=REWARD_MODES,
                   help="every run learns from this reward, as if the spec's fixed held reward: MODE")  # fmt: skip
    g = p.add_argument_group("report")
    g.add_argument("--x", metavar="PARAM", help="parameter across the heat maps (default: the first swept)")
    g.add_argument("--y", metavar="PARAM", help="parameter down the heat maps (default: the second swept)")
    g.add_argument(
        "--target", action="append", metavar="WORLD=STATES", help="state count to aim for in a world (repeatable)"
    )
    g.add_argument("--tolerance", type=float, help="how far from a target mean states may be (default 1.0)")
    p.set_defaults(func=run)


def _misplaced(args: argparse.Namespace, names: tuple[str, ...], what: str) -> None:
    for n in names:
        if getattr(args, n) not in (None, False):
            raise UsageError(f"--{n} is for {what}")


def _targets(items: list[str] | None) -> dict[str, float]:
    out: dict[str, float] = {}
    for item in items or []:
        world, sep, value = item.partition("=")
        try:
            if not sep or not world:
                raise ValueError
            out[world] = float(value)
        except ValueError:
            raise UsageError(f"--target {item!r}: expected WORLD=STATES, e.g. env1=17") from None
    return out


def run(args: argparse.Namespace) -> int:
    if args.spec == "report":
        _misplaced(args, RUN_ONLY, "a sweep, not for 'wisardq sweep report'")
        if args.table is None:
            raise UsageError("report needs the sweep table: wisardq sweep report TABLE")
        from wisardq.sweep.report import report

        table = Path(args.table)
        out = Path(args.out) if args.out else table.with_name(f"{table.stem}-report")
        tol = 1.0 if args.tolerance is None else args.tolerance
        if not tol >= 0:
            raise UsageError(f"--tolerance must be >= 0, got {tol}")
        md = report(table, out, x=args.x, y=args.y, targets=_targets(args.target), tolerance=tol)
        if not args.quiet:
            echo(f"report: {md} and heat maps in {out}")
        return 0

    _misplaced(args, REPORT_ONLY, "'wisardq sweep report'")
    if args.table is not None:
        raise UsageError(f"unexpected argument {args.table!r} (a sweep takes one spec; did you mean --out?)")
    from wisardq.sweep.driver import run_sweep
    from wisardq.sweep.spec import load_spec

    spec = load_spec(args.spec)
    if args.reward is not None:
        if spec.fixed.get("reward", args.reward) != args.reward or "reward" in spec.swept:
            raise UsageError(f"--reward {args.reward}: {args.spec} sets reward itself (fixed or swept)")
        spec = replace(spec, fixed={**spec.fixed, "reward": args.reward},
                       settings=[{**st, "reward": args.reward} for st in spec.settings])  # fmt: skip
    fmt = args.format or ("csv" if args.out and args.out.endswith(".csv") else "parquet")
    if not args.quiet and spec.skipped:
        echo(f"sweep: {len(spec.skipped)} settings refused and skipped (invalid: skip), e.g. "
              f"{spec.skipped[0][0]}: {spec.skipped[0][1]}", file=sys.stderr)  # fmt: skip
    res = run_sweep(
        spec,
        out=Path(args.out) if args.out else None,
        fmt=fmt,
        backend=args.backend or "local",
        address=args.address,
        chunk=args.chunk,
        overwrite=args.overwrite,
        progress=not args.quiet,
    )
    if not args.quiet:
        resumed = f", {res.already} already in the table" if res.already else ""
        rate = f" ({res.ran / res.wall_s:.0f} runs/s)" if res.ran and res.wall_s > 0 else ""
        robots = f" x {len(spec.robots)} robots" if spec.robot_axis else ""
        echo(f"{res.total} runs ({len(spec.settings)} settings x {len(spec.worlds)} worlds x {len(spec.seeds)} "
              f"seeds{robots}){resumed}; ran {res.ran} in {res.wall_s:.1f} s{rate} on the {res.backend} "
              "backend")  # fmt: skip
        echo(f"table: {res.table}   report: wisardq sweep report {res.table}")
    return 0
