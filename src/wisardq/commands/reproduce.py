"""``wisardq reproduce``: the paper's experiments over many seeds, with ``REPORT.md``.

env1 for 500 cycles; env2 for 500 cycles from each env1 knowledge file; the EV3 in ev3-arena for
250 cycles; and a 2,000-cycle learning check on every built-in world. All robots of an experiment
run together in the batched kernel on every local core.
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
from wisardq.cliargs import positive_int
from wisardq.experiments.reproduce import report, run_all
from wisardq.runfolder import run_folder


def add_parser(sub: Any) -> None:
    p = sub.add_parser("reproduce", help="run every paper experiment over many seeds and write REPORT.md",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)  # fmt: skip
    p.add_argument("--seeds", type=positive_int, default=10, help="seeds per experiment (default 10)")
    p.add_argument("--learning-seeds", type=int, default=20, help="seeds of the learning check (default 20; 0 skips)")
    p.add_argument("--out", default="runs/reproduce", metavar="DIR", help="output folder (default runs/reproduce)")
    p.add_argument("--overwrite", action="store_true", help="replace an existing output folder")
    p.add_argument("--quiet", action="store_true", help="print nothing but errors")
    p.add_argument("--json", action="store_true", help="print the report table as JSON")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    out = Path(args.out)
    start = time.perf_counter()
    verbose = not (args.quiet or args.json)
    with run_folder(out, args.overwrite) as folder:
        results = run_all(folder, args.seeds, max(0, args.learning_seeds),
                          (lambda m: echo(f"running {m} ...", file=sys.stderr)) if verbose else None)  # fmt: skip
        command = (
            "wisardq reproduce " + " ".join(sys.argv[2:]) if sys.argv[1:2] == ["reproduce"] else "wisardq reproduce"
        )
        (folder / "REPORT.md").write_text(report(results, command.strip(), time.perf_counter() - start))
    rows = [asdict(row) for r in results for row in r.rows]
    if args.json:
        echo(json.dumps({"out": str(out), "rows": rows}, indent=1))
    elif not args.quiet:
        for row in rows:
            echo(f"{'ok ' if row['ok'] else 'NO '} {row['experiment']}: {row['quantity']}: ours {row['ours']} "
                  f"(paper {row['paper']})")  # fmt: skip
        echo(f"report: {out}/REPORT.md")
    return 0
