"""``wisardq robots``: the built-in robot files, or one robot file as YAML (docs/robots.md).

  wisardq robots [--json]              list the built-in robots
  wisardq robots show NAME_OR_PATH     print a robot (built-in name or YAML file) as YAML, once it loads
"""

from __future__ import annotations

import argparse
import json
from typing import Any

from wisardq.cli import echo
from wisardq.errors import UsageError
from wisardq.sim.robot_file import RobotDef, builtin_robots, load_robot, robot_text

SHOW = "show"


def add_parser(sub: Any) -> None:
    p = sub.add_parser(
        "robots",
        help="list the built-in robot files (or print one as YAML)",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
        usage="wisardq robots [--json]\n       wisardq robots show NAME_OR_PATH",
    )
    p.add_argument("words", nargs="*", help="'show NAME_OR_PATH' prints one robot as YAML")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=run)


def _row(r: RobotDef) -> dict[str, Any]:
    kinds: dict[str, int] = {}
    for s in r.sensors:
        kinds[s.kind] = kinds.get(s.kind, 0) + 1
    return {"name": r.name, "sensors": kinds, "encoding": r.encoding, "pattern_bits": r.pattern_bits,
            "noise": not (r.noise.sigma_m == r.noise.sigma_rel == r.noise.dropout == r.noise.stale == 0.0),
            "digest": r.digest, "source": r.source}  # fmt: skip


def _line(row: dict[str, Any]) -> str:
    sensors = ", ".join(f"{n} {k}" for k, n in row["sensors"].items())
    noise = ", noisy" if row["noise"] else ""
    return f"{row['name']:<14} {sensors:<26} {row['encoding']:<12} {row['pattern_bits']:>4} bits{noise}"


def run(args: argparse.Namespace) -> int:
    words = list(args.words)
    if words[:1] == [SHOW]:
        if len(words) != 2:
            raise UsageError("robots show takes one robot: wisardq robots show NAME_OR_PATH")
        if args.json:
            echo(json.dumps(_row(load_robot(words[1])), indent=1))
        else:
            echo(robot_text(words[1]).removesuffix("\n"))
        return 0
    if words:
        raise UsageError(f"unexpected argument {words[0]!r}: expected 'wisardq robots' or 'wisardq robots show NAME'")
    rows = [_row(load_robot(name)) for name in builtin_robots()]
    if args.json:
        echo(json.dumps(rows, indent=1))
    else:
        for row in rows:
            echo(_line(row))
    return 0
