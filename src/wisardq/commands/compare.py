"""``wisardq compare``: the paper's agent next to a random policy, reactive rules, tabular Q-learning and DQN.

Every method runs on the paper's tasks (env1 and env2 with the 13-sonar robot for 500 cycles, the
EV3 in ev3-arena for 250 cycles) for every seed, learning online from nothing; writes a Markdown
table (mean ± std over seeds) and a plot. DQN needs the optional extra (``pip install
'wisardq[baselines]'``) and is skipped with a note when it is missing.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from wisardq.cli import echo
from wisardq.cliargs import positive_int, seed
from wisardq.errors import UsageError


def add_parser(sub: Any) -> None:
    p = sub.add_parser("compare", help="compare the agent with baselines on the paper's tasks (COMPARISON.md)",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)  # fmt: skip
    p.add_argument("--seeds", type=positive_int, default=10, help="seeds per method and task (default 10)")
    p.add_argument("--seed", type=seed, default=0, help="first seed (default 0)")
    p.add_argument(
        "--out", default="docs/COMPARISON.md", metavar="MD", help="Markdown file (default docs/COMPARISON.md)"
    )
    p.add_argument("--plot", metavar="PNG", help="plot file (default: next to --out, comparison.png)")
    p.add_argument(
        "--methods", default=None, help="comma-separated subset of: autowisard-q, tabular-q, reactive, random, dqn"
    )
    p.add_argument("--worlds", default=None, help="comma-separated subset of: env1, env2, ev3-arena")
    p.add_argument("--no-dqn", action="store_true", help="skip DQN even if Stable-Baselines3 is installed")
    p.add_argument("--json", action="store_true", help="print the per-run figures as JSON")
    p.set_defaults(func=run)


def _subset(text: str | None, allowed: tuple[str, ...], what: str) -> tuple[str, ...]:
    if text is None:
        return allowed
    items = tuple(t.strip() for t in text.split(",") if t.strip())
    bad = [t for t in items if t not in allowed]
    if bad or not items:
        raise UsageError(f"--{what} {text!r}: expected a comma-separated subset of {', '.join(allowed)}")
    return items


def run(args: argparse.Namespace) -> int:
    from wisardq.baselines import compare as C

    methods = _subset(args.methods, C.METHODS, "methods")
    worlds = _subset(args.worlds, tuple(w for w, _, _ in C.PAPER_TASKS), "worlds")
    tasks = tuple(t for t in C.PAPER_TASKS if t[0] in worlds)
    notes = [
        "env2 starts from nothing here (the paper continued from env1's knowledge), so every method faces "
        "the same task.",
        "DQN runs on SonarRobot-v0 (13 ranges) only, with the same 500-cycle budget, learning online; its "
        "figures are those of the cycles it learns in, like everyone else's. Model bytes: the Q-network "
        "(training also keeps a target network of the same size and a replay buffer).",
        "The reactive rules and the random policy learn nothing (no states, 0 model bytes).",
    ]
    if "dqn" in methods and (args.no_dqn or not C.dqn_available()):
        why = "--no-dqn" if args.no_dqn else "Stable-Baselines3/torch not installed (pip install 'wisardq[baselines]')"
        notes.append(f"DQN skipped: {why}.")
        methods = tuple(m for m in methods if m != "dqn")
    seeds = list(range(args.seed, args.seed + args.seeds))
    verbose = not args.json
    rows = C.run_all(seeds, tasks, methods, (lambda m: echo(f"running {m} ...", file=sys.stderr)) if verbose else None)
    summary = C.summarise(rows)
    out = Path(args.out)
    plot = Path(args.plot) if args.plot else out.with_name("comparison.png")
    C.plot(plot, summary)
    command = "wisardq compare " + " ".join(sys.argv[2:]) if sys.argv[1:2] == ["compare"] else "wisardq compare"
    try:
        rel = str(plot.resolve().relative_to(out.resolve().parent))
    except ValueError:
        rel = str(plot.resolve())
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(C.markdown(summary, seeds, command.strip(), notes, rel))
    if args.json:
        echo(json.dumps({"out": str(out), "plot": str(plot), "runs": C.as_dicts(rows), "summary": summary}, indent=1))
    else:
        echo(f"wrote {out} and {plot}")
    return 0
