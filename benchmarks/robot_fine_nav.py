"""What sonar13-fine does under nav (docs/robots.md): the first and last 2,000 of 20,000 cycles, beside the
exact table on the same robot and the paper's sonar13 (issue 27; the study of issue 25 takes it further).

Each row is one ``wisardq run --robot R --preset nav --cycles 20000 --seed S [--set ...] --json``, run through
``wisardq.output.single_run.run_to_folder``; the raw metrics of the two windows go to
docs/robots/sonar13-fine-nav.json and the table into docs/robots.md's generated section. Seeds 0 and 1 are the
seeds the issue's first look used; nothing was tuned on them or on anything here.

    python benchmarks/robot_fine_nav.py --out docs/robots --into docs/robots.md
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path
from typing import Any

from raw_json import script_command

from wisardq.output import docsection
from wisardq.output.single_run import RunRequest, run_to_folder

SECTION = "sonar13-fine-nav"
CYCLES, WINDOW = 20_000, 2_000
RUNS = (  # (label, robot, seed, settings)
    ("sonar13-fine, seed 0", "sonar13-fine", 0, ()),
    ("sonar13-fine, seed 1", "sonar13-fine", 1, ()),
    ("sonar13-fine, seed 0, `state_maker=exact`", "sonar13-fine", 0, ("state_maker=exact",)),
    ("sonar13 (Table 1), seed 0", "sonar13", 0, ()),
)


def windows(m: dict[str, Any]) -> dict[str, int]:
    """Hits and forward moves in the first and last WINDOW cycles, from metrics.json's cumulative curves."""
    at = m["curve_cycles"] or list(range(1, m["cycles"] + 1))  # the cycles each curve entry counts up to
    hits, fwd = dict(zip(at, m["hits_curve"], strict=True)), dict(zip(at, m["forward_curve"], strict=True))
    n, end = WINDOW, m["cycles"]
    return {"hits_first": hits[n], "hits_last": hits[end] - hits[end - n],
            "forward_first": fwd[n], "forward_last": fwd[end] - fwd[end - n], "states": m["states"]}  # fmt: skip


def measure() -> list[dict[str, Any]]:
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for k, (label, robot, seed, settings) in enumerate(RUNS):
            res = run_to_folder(RunRequest(robot=robot, preset="nav", cycles=CYCLES, seed=seed, settings=settings,
                                           out=Path(tmp) / f"run{k}"))  # fmt: skip
            assert res.metrics is not None
            rows.append({"label": label, "robot": robot, "seed": seed, "settings": list(settings),
                         **windows(res.metrics)})  # fmt: skip
    return rows


def render(raw: dict[str, Any]) -> str:
    n = raw["window"]
    lines = [f"The first and last {n:,} of {raw['cycles']:,} cycles under `--preset nav` (raw: "
             "[robots/sonar13-fine-nav.json](robots/sonar13-fine-nav.json)).", "",
             "| run | hits, first → last | forward moves, first → last | states |", "|---|---|---|---|"]  # fmt: skip
    for r in raw["rows"]:
        lines.append(f"| {r['label']} | {r['hits_first']:,} → {r['hits_last']:,} | "
                     f"{r['forward_first']:,} → {r['forward_last']:,} | {r['states']:,} |")  # fmt: skip
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", type=Path, help="write sonar13-fine-nav.json into this folder")
    ap.add_argument("--from-json", type=Path, metavar="DIR", help="render DIR/sonar13-fine-nav.json instead of running")
    ap.add_argument("--into", type=Path, nargs="*", default=[], help="rewrite the generated section of these files")
    args = ap.parse_args(argv)
    command = script_command("benchmarks/robot_fine_nav.py", argv)
    if args.from_json:
        raw = json.loads((args.from_json / "sonar13-fine-nav.json").read_text())
    else:
        raw = {"command": command, "cycles": CYCLES, "window": WINDOW, "preset": "nav", "rows": measure()}
        if args.out:
            args.out.mkdir(parents=True, exist_ok=True)
            (args.out / "sonar13-fine-nav.json").write_text(json.dumps(raw, indent=1) + "\n")
    table = render(raw)
    print(table)
    docsection.write_into(args.into, SECTION, table, raw["command"])
    return 0


if __name__ == "__main__":
    sys.exit(main())
