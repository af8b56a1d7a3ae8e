"""``wisardq worlds``: the built-in worlds, or the summary of a world file."""

from __future__ import annotations

import argparse
import json
from typing import Any

from wisardq.cli import echo
from wisardq.runner import resolve_world
from wisardq.sim.world import builtin_worlds


def add_parser(sub: Any) -> None:
    p = sub.add_parser("worlds", help="list the built-in worlds (or describe world files)", description=__doc__)
    p.add_argument("paths", nargs="*", help="world names or YAML paths to describe (default: all built-in)")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    rows: list[dict[str, Any]] = []
    for name in args.paths or builtin_worlds():
        w = resolve_world(name)
        rows.append({
            "name": w.name,
            "size_m": list(w.size),
            "segments": int(w.segments.shape[0]),
            "circles": int(w.circles.shape[0]),
            "start": list(w.start) if w.start is not None else None,
            "source": str(w.source) if w.source else None,
        })  # fmt: skip
    if args.json:
        echo(json.dumps(rows, indent=1))
        return 0
    for r in rows:
        start = "random free pose" if r["start"] is None else "start ({:.2f}, {:.2f}, {:.0f} deg)".format(*r["start"])
        size = "{:g} x {:g} m".format(*r["size_m"])
        echo(f"{r['name']:<12} {size:<12} {r['segments']:>4} segments {r['circles']:>3} circles  {start}")
    return 0
