"""Every experiment of the seed paper, over many seeds, into one folder with ``REPORT.md``."""

from __future__ import annotations

import platform
from collections.abc import Callable
from pathlib import Path

from wisardq import __version__
from wisardq.experiments import env1, env2, ev3, learning
from wisardq.experiments.common import Result


def run_all(out: Path, seeds: int, learning_seeds: int, progress: Callable[[str], None] | None = None) -> list[Result]:
    note = progress or (lambda _msg: None)
    ids = list(range(seeds))
    note("env1")
    env1_runs = env1.simulate(ids)
    results = [env1.run(ids, out, env1_runs)]
    note("env2 (from env1 knowledge)")
    results.append(env2.run(ids, out, env1_runs))
    note("ev3")
    results.append(ev3.run(ids, out))
    if learning_seeds > 0:
        note("learning")
        results.append(learning.run(list(range(learning_seeds)), out))
    return results


def report(results: list[Result], command: str, elapsed_s: float) -> str:
    lines = [
        "# wisardq reproduces the seed paper",
        "",
        f"`{command}` — wisardq {__version__}, Python {platform.python_version()}, {platform.machine()}, "
        f"{elapsed_s:.1f} s.",
        "",
        "Each figure is over seeds 0..N-1; 'median (min, max)' is across seeds. The paper reports one run.",
        "",
        "| experiment | quantity | paper | ours | target | met |",
        "|---|---|---|---|---|---|",
    ]
    for r in results:
        for row in r.rows:
            lines.append(f"| {row.experiment} | {row.quantity} | {row.paper} | {row.ours} | {row.target} | "
                         f"{'yes' if row.ok else '**no**'} |")  # fmt: skip
    for r in results:
        lines += ["", f"## {r.title}", ""]
        lines += [f"![{f}]({f})" for f in r.figures]
        lines += [f"- {n}" for n in r.notes]
    return "\n".join(lines) + "\n"
