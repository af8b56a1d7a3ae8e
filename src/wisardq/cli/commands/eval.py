"""wisardq eval --knowledge K: judge what a robot learned - its policy run greedily, learning frozen.

The robot of the knowledge file (its preset's body and robot.* settings) starts from the world's
start pose and from --random-starts free poses drawn with --seed, and runs --cycles cycles from
each, always taking the greedy action (epsilon 0). Nothing is learned: no state is created or
trained, no Q-value changes, and the knowledge file is not written. A reading the state maker
would have made a new state for is counted as unseen; the robot then acts on the state it
matches best (forward when the knowledge holds no state at all).

Knowledge learned on a robot file (wisardq run --robot NAME|FILE.yaml) is judged on that robot
file's body, its sensor noise seeded from --seed: a built-in robot file is found by the name the
knowledge records; a user's robot file is given with --robot FILE.yaml, and one that is not the
robot the knowledge learned on (another name or digest) is refused. --set knowledge.other_robot=true
judges it on another robot all the same, when the agent can read that robot: the same kind (both on
the general sensor model, or one paper body) and as many pattern bits (docs/robots.md).

With --learning on, the robot still always takes the greedy action, but keeps learning as it goes
(as a robot running its knowledge does): each start begins from the knowledge as the file holds it,
and the file is still not written.

Prints the hit rate, the forward share, the coverage (the mean share of the world's free 0.25 m
cells each start visited) and the unseen share; --json prints them with every start's own
(wisardq.loop.evaluate, docs/eval.md).
"""

from __future__ import annotations

import argparse
import json
from typing import Any

from wisardq.cli import echo
from wisardq.cli.argtypes import int_in, positive_int, seed
from wisardq.config import settings as S
from wisardq.errors import UsageError
from wisardq.knowledge import OTHER_ROBOT
from wisardq.loop.evaluate import DEFAULT_RANDOM_STARTS, LEARNING, MAX_STARTS, POLICY, Evaluation, evaluate
from wisardq.sim.robot_file import builtin_robots


def add_parser(sub: Any) -> None:
    p = sub.add_parser("eval", help="run learned knowledge greedily with learning frozen and report how it does",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)  # fmt: skip
    p.add_argument("--knowledge", metavar="FILE", required=True, help="the knowledge file to judge (wisardq run's)")
    p.add_argument("--robot", metavar="NAME|FILE.yaml",
                   help="the robot file the knowledge learned on, as wisardq run --robot took it: a built-in robot "
                   f"({', '.join(builtin_robots())}) or a robot file (docs/robots.md); needed for a user's robot "
                   "file (default: the knowledge's own robot)")  # fmt: skip
    p.add_argument("--world", help="built-in world name or YAML path (default: env1 for sonar13 and robot files, "
                   "ev3-arena for ev3)")  # fmt: skip
    p.add_argument(
        "--cycles",
        type=positive_int,
        help="cycles from each start (default 500 for sonar13 and robot files, 250 for ev3)",
    )
    p.add_argument(
        "--random-starts",
        type=int_in(0, MAX_STARTS, "a number of starts"),
        default=DEFAULT_RANDOM_STARTS,
        metavar="M",
        help=f"random free start poses besides the world's start (default {DEFAULT_RANDOM_STARTS})",
    )
    p.add_argument("--seed", type=seed, default=0, help="seed of the random start poses (default 0)")
    p.add_argument("--learning", choices=LEARNING, default="frozen",
                   help="frozen (default): nothing is learned; on: the greedy policy keeps learning from each start, "
                   "the file is not written")  # fmt: skip
    p.add_argument("--set", action="append", dest="settings", metavar="KEY=VALUE",
                   help=f"a permission to load the knowledge, only {OTHER_ROBOT}=true: judge it on another robot "
                   "(--robot) of its kind and pattern length")  # fmt: skip
    p.add_argument("--json", action="store_true", help="print the evaluation as JSON")
    p.set_defaults(func=run)


def summary(ev: Evaluation) -> str:
    first = ev.starts[0].kind == "world"
    random = len(ev.starts) - first
    where = " and ".join((["its start"] if first else []) + ([f"{random} random free poses"] if random else []))
    rows = [
        ("knowledge", ev.knowledge),
        ("robot / preset", f"{ev.robot} / {ev.preset}"),
        ("pairing / reward", f"{ev.pairing} / {ev.reward}"),
        ("states", str(ev.states)),
        ("world, starts", f"{ev.world}: {where}, {ev.cycles:,} cycles each (seed {ev.seed})"),
        ("policy", POLICY[ev.learning]),
        ("hits (rate)", f"{ev.hits:,} ({ev.hit_rate:.1%})"),
        ("forward moves (share)", f"{ev.forward_moves:,} ({ev.forward_share:.1%})"),
        ("coverage", f"{ev.coverage:.1%} of free cells (mean per start)"),
        ("unseen readings", f"{ev.unseen:,} ({ev.unseen_share:.1%}), "
         + ("acted on the best-matching state" if ev.learning == "frozen" else "each learned as a new state")),
    ]
    width = max(len(k) for k, _ in rows)
    return "\n".join(f"{k:<{width}}  {v}" for k, v in rows)


def run(args: argparse.Namespace) -> int:
    try:
        permits = S.parse_permissions(args.settings, "wisardq eval")
    except ValueError as e:
        raise UsageError(str(e)) from None
    ev = evaluate(args.knowledge, world=args.world, cycles=args.cycles, random_starts=args.random_starts,
                  seed=args.seed, robot=args.robot, learning=args.learning,
                  other_robot=bool(permits.get(OTHER_ROBOT, False)))  # fmt: skip
    echo(json.dumps(ev.to_dict(), indent=1) if args.json else summary(ev))
    return 0
