"""``wisardq reproduce``: the paper's experiments over many seeds, with ``REPORT.md``.

env1 for 500 cycles; env2 for 500 cycles from each env1 knowledge file; the EV3 in ev3-arena for
250 cycles; and a 2,000-cycle learning check on every built-in world. All robots of an experiment
run together in the batched kernel on every local core.

Every figure is over held-out report seeds (1000-1199; the constants were calibrated on seeds
0-9 and 0-19), given as a median or mean with its 95 % interval, and each row says whether the
paper's figure holds. ``--seeds N`` takes the first N report seeds.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from dataclasses import asdict
from pathlib import Path
from typing import Any

from wisardq.cli import echo
from wisardq.cli.argtypes import int_in
from wisardq.errors import UsageError
from wisardq.experiments.reproduce import PAPER_SUMMARY, paper_summary, report, run_all
from wisardq.experiments.seeds import REPORT_SEEDS
from wisardq.output import docsection
from wisardq.output.runfolder import run_folder


def add_parser(sub: Any) -> None:
    p = sub.add_parser("reproduce", help="run every paper experiment over many seeds and write REPORT.md",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)  # fmt: skip
    n = len(REPORT_SEEDS)
    p.add_argument(
        "--seeds",
        type=int_in(1, n, "a number of seeds"),
        default=n,
        help=f"first N held-out report seeds per experiment (default all {n}: {REPORT_SEEDS.start}-"
        f"{REPORT_SEEDS.stop - 1})",
    )
    p.add_argument(
        "--learning-seeds",
        type=int_in(0, n, "a number of seeds"),
        default=n,
        help=f"first N report seeds of the learning check (default {n}; 0 skips)",
    )
    p.add_argument("--out", default="runs/reproduce", metavar="DIR", help="output folder (default runs/reproduce)")
    p.add_argument("--overwrite", action="store_true", help="replace an existing output folder")
    p.add_argument("--quiet", action="store_true", help="print nothing but errors")
    p.add_argument("--json", action="store_true", help="print the report table as JSON")
    p.add_argument("--into", nargs="+", default=[], metavar="FILE",
                   help=f"rewrite the generated section '{PAPER_SUMMARY}' of these Markdown files (README.md)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    out = Path(args.out)
    for f in args.into:  # before the work, not after it
        if not Path(f).is_file() or docsection.body_of(Path(f).read_text(), PAPER_SUMMARY) is None:
            raise UsageError(f"--into {f}: no generated section '{PAPER_SUMMARY}' there")
    start = time.perf_counter()
    verbose = not (args.quiet or args.json)
    with run_folder(out, args.overwrite) as folder:
        results = run_all(folder, args.seeds, args.learning_seeds,
                          (lambda m: echo(f"running {m} ...", file=sys.stderr)) if verbose else None)  # fmt: skip
        command = (
            "wisardq reproduce " + " ".join(sys.argv[2:]) if sys.argv[1:2] == ["reproduce"] else "wisardq reproduce"
        )
        (folder / "REPORT.md").write_text(report(results, command.strip(), time.perf_counter() - start))
        rows = [asdict(row) for r in results for row in r.rows]
        # the raw rows, so README's summary is generated from data, not copied from REPORT.md
        (folder / "report.json").write_text(json.dumps({"command": command.strip(), "rows": rows}, indent=1) + "\n")
    docsection.write_into([Path(f) for f in args.into], PAPER_SUMMARY, paper_summary(rows), command.strip())
    if args.json:
        echo(json.dumps({"out": str(out), "rows": rows}, indent=1))
    elif not args.quiet:
        for row in rows:
            mark = {True: "ok ", False: "NO ", None: "-- "}[row["ok"]]
            echo(f"{mark} {row['experiment']}: {row['quantity']}: ours {row['ours']} (paper {row['paper']}): "
                 f"{row['reason']}")  # fmt: skip
        echo(f"report: {out}/REPORT.md")
    return 0
