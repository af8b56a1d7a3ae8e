"""``wisardq compare``: the paper's agent next to a random policy, reactive rules, tabular Q-learning and DQN.

Every method runs on the paper's tasks (env1 and env2 with the 13-sonar robot for 500 cycles, the
EV3 in ev3-arena for 250 cycles) for every seed, learning online from nothing; writes a Markdown
table (mean ± std over seeds) and a plot, into runs/compare/ unless --out names another file
(the docs regenerate theirs with --out docs/COMPARISON.md). DQN needs the optional extra
(``pip install 'wisardq[baselines]'``) and is skipped with a note when it is missing.

``--presets paper-sim,nav`` compares presets instead: learning curves (hit rate and forward share
per block of ``--block`` cycles over ``--cycles`` cycles, mean and the middle 95 % of seeds) of the
paper's agent configured by each preset (and ``--set KEY=VALUE`` changes), in each preset's default
world or in ``--worlds``. It writes ``learning-curves.png`` with ``.json`` and ``.csv`` of every seed
and block next to ``--out`` and a "Learning curves" section into ``--out``. Each mode rewrites only
its own generated section of ``--out`` (``baselines`` or ``learning-curves``, appended when the file
has none); the other sections and hand-written text stay.

``--robot sonar13|ev3`` keeps the tasks (or, with --presets, requires the presets) of that paper robot.
compare runs the paper robots only: the baselines read their bodies' ranges and Table 1 / Table 4
patterns (reactive rules on the sonar ranges, tabular Q on the free pattern bits, DQN on
SonarRobot-v0's 13 ranges), so another robot file is refused (exit 2); sweep a robot file against the
paper robots with a spec's ``robots:`` (docs/sweeps.md) or run it with ``wisardq run --robot``.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from wisardq.cli import echo
from wisardq.cli.argtypes import positive_int, seed
from wisardq.errors import UsageError
from wisardq.files import manifest
from wisardq.rl.intrinsic import REWARD_MODES

CURVE_CYCLES = 2000
# under runs/, as every other output: the tracked docs/COMPARISON.md is written only when --out names it
DEFAULT_OUT = Path("runs") / "compare" / "COMPARISON.md"


def add_parser(sub: Any) -> None:
    p = sub.add_parser("compare", help="compare the agent with baselines on the paper's tasks (COMPARISON.md)",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)  # fmt: skip
    p.add_argument("--seeds", type=positive_int, default=10, help="seeds per method and task (default 10)")
    p.add_argument("--seed", type=seed, default=0, help="first seed (default 0)")
    p.add_argument("--out", default=str(DEFAULT_OUT), metavar="MD",
                   help=f"Markdown file (default {DEFAULT_OUT}; the docs regenerate theirs with --out "
                   "docs/COMPARISON.md)")  # fmt: skip
    p.add_argument("--plot", metavar="PNG", help="plot file (default: next to --out, comparison.png)")
    p.add_argument(
        "--methods", default=None, help="comma-separated subset of: autowisard-q, tabular-q, reactive, random, dqn"
    )
    p.add_argument("--worlds", default=None, help="comma-separated subset of: env1, env2, ev3-arena")
    p.add_argument("--no-dqn", action="store_true", help="skip DQN even if Stable-Baselines3 is installed")
    p.add_argument("--presets", metavar="P,Q", help="compare these presets' learning curves instead of the baselines")
    p.add_argument("--cycles", type=positive_int, help=f"with --presets: cycles per run (default {CURVE_CYCLES})")
    p.add_argument("--block", type=positive_int, help="with --presets: cycles per block (default cycles/20)")
    p.add_argument("--set", action="append", dest="settings", metavar="KEY=VALUE",
                   help="with --presets: change a parameter of every preset (as wisardq run --set)")  # fmt: skip
    p.add_argument("--reward", choices=REWARD_MODES,
                   help="with --presets: every preset learns from this reward (as wisardq run --reward)")  # fmt: skip
    p.add_argument("--robot", metavar="sonar13|ev3",
                   help="only this paper robot's tasks (with --presets: its presets); robot files are refused, "
                   "the baselines read the paper bodies' ranges and Table 1/4 patterns")  # fmt: skip
    p.add_argument("--json", action="store_true", help="print the per-run figures as JSON")
    p.set_defaults(func=run)


def paper_robot(text: str | None) -> str | None:
    """``--robot``: sonar13 or ev3 (by name, or an unchanged copy of its robot file); None if not given.

    Any other robot is exit 2 in one line saying which robots compare runs and why; a robot file that does
    not load is exit 2 naming its file, line and key, as on ``wisardq run --robot``.
    """
    from wisardq.config.presets import ROBOTS
    from wisardq.sim.robot_file import load_robot

    if text is None or text in ROBOTS:
        return text
    robot = load_robot(text)
    if robot.paper and robot.builtin_kind is not None:
        return robot.builtin_kind
    raise UsageError(f"--robot {text}: wisardq compare runs the paper robots only ({', '.join(ROBOTS)}): its "
                     "baselines read their bodies' ranges and Table 1 / Table 4 patterns; compare robot "
                     f"{robot.name!r} with a sweep spec's robots: (docs/sweeps.md) or run it with wisardq run "
                     "--robot")  # fmt: skip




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
    from wisardq.files import atomic
    from wisardq.output import docsection

    if args.presets is not None:
        return run_curves(args)
    for given, flag in ((args.cycles, "--cycles"), (args.block, "--block"), (args.settings, "--set"),
                        (args.reward, "--reward")):
        if given:
            raise UsageError(f"{flag} applies to --presets (learning curves); the baselines run the paper's tasks")
    methods = _subset(args.methods, C.METHODS, "methods")
    robot = paper_robot(args.robot)
    worlds = _subset(args.worlds, tuple(w for w, _, _ in C.PAPER_TASKS), "worlds")
    tasks = tuple(t for t in C.PAPER_TASKS if t[0] in worlds and robot in (None, t[1]))
    if not tasks:
        mine = ", ".join(w for w, k, _ in C.PAPER_TASKS if k == robot)
        raise UsageError(f"--robot {args.robot} --worlds {args.worlds}: no paper task of robot {robot} in those "
                         f"worlds (its tasks: {mine})")  # fmt: skip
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
    out = Path(args.out)
    plot = Path(args.plot) if args.plot else out.with_name("comparison.png")
    if args.plot:
        from wisardq.output.plots import check_figure_file

        check_figure_file("--plot", plot)
    claim_outputs(out, [plot])  # before the work, not after it
    rows = C.run_all(seeds, tasks, methods, (lambda m: echo(f"running {m} ...", file=sys.stderr)) if verbose else None)
    summary = C.summarise(rows)
    record_outputs(out, [plot])
    C.plot(plot, summary)
    command = "wisardq compare " + " ".join(sys.argv[2:]) if sys.argv[1:2] == ["compare"] else "wisardq compare"
    try:
        rel = str(plot.resolve().relative_to(out.resolve().parent))
    except ValueError:
        rel = str(plot.resolve())
    out.parent.mkdir(parents=True, exist_ok=True)
    text = C.markdown(summary, seeds, command.strip(), notes, rel)
    old = out.read_text(encoding="utf-8") if out.is_file() else ""
    # Only the baselines' own section is rewritten: learning curves and hand-written text stay.
    atomic.write_text(out, docsection.upsert(old, C.SECTION, text, command.strip()))
    if args.json:
        echo(json.dumps({"out": str(out), "plot": str(plot), "runs": C.as_dicts(rows), "summary": summary}, indent=1))
    else:
        echo(f"wrote {out} and {plot}")
    return 0


def claim_outputs(md: Path, files: list[Path]) -> None:
    """Refuse, before the work, to write where compare would replace what wisardq did not write.

    The files beside the Markdown (plots, raw data) are replaced only when their folder's manifest
    lists them. The Markdown file may be anyone's: compare rewrites only its own generated section
    of it and keeps every other byte, as ``reproduce --into`` does.
    """
    for f in files:
        if f.parent.is_dir():
            manifest.check_claim(f.parent, [f.name], overwrite=True, what=str(f))
    if md.is_symlink() or (md.exists() and not md.is_file()):
        raise UsageError(f"--out {md}: is a link or not a regular file; expected a Markdown file to write")


def record_outputs(md: Path, files: list[Path]) -> None:
    """List the files compare writes in their folders' manifests (one call a folder), before it writes them."""
    ours = [f for f in [md, *files] if f != md or not md.exists()]  # a Markdown file of the user's own stays theirs
    for folder in dict.fromkeys(f.parent for f in [md, *files]):
        folder.mkdir(parents=True, exist_ok=True)
        manifest.record(folder, [f.name for f in ours if f.parent == folder])


def _relative(path: Path, doc: Path) -> str:
    try:
        return str(path.resolve().relative_to(doc.resolve().parent))
    except ValueError:
        return str(path.resolve())


def run_curves(args: argparse.Namespace) -> int:
    """``--presets``: learning curves of presets over seeds (wisardq.baselines.curves)."""
    from wisardq.baselines import curves as LC
    from wisardq.config import settings as S
    from wisardq.config.presets import PRESETS
    from wisardq.files import atomic
    from wisardq.loop.session import DEFAULT_WORLD, resolve_world
    from wisardq.output import docsection

    names = [t.strip() for t in args.presets.split(",") if t.strip()]
    bad = [n for n in names if n not in PRESETS]
    if bad or not names:
        hint = S.suggest(bad[0], list(PRESETS)) if bad else ""
        raise UsageError(f"--presets {args.presets!r}: unknown preset {bad[0] if bad else ''!r}{hint}; expected a "
                         f"comma-separated list of: {', '.join(PRESETS)}")  # fmt: skip
    if len(set(names)) != len(names):
        raise UsageError(f"--presets {args.presets!r}: a preset is named twice")
    if args.methods is not None or args.no_dqn:
        raise UsageError("--methods and --no-dqn choose baselines; with --presets only the presets run")
    robot = paper_robot(args.robot)
    if robot is not None:
        from wisardq.config.presets import robot_mismatch

        for n in names:
            if why := robot_mismatch(n, robot):
                raise UsageError(f"--robot {args.robot} --presets {args.presets}: {why}")
    setting: S.Setting = {}
    for robot in dict.fromkeys(PRESETS[n].robot for n in names):
        try:
            setting = S.parse_assignments(S.with_reward(args.settings, args.reward), robot)
        except ValueError as e:
            raise UsageError(f"{e} (for the {robot} presets)") from None
    worlds = None if args.worlds is None else [w.strip() for w in args.worlds.split(",") if w.strip()]
    if worlds is not None and not worlds:
        raise UsageError(f"--worlds {args.worlds!r}: expected a comma-separated list of world names or paths")
    for n in names:
        for w in worlds or [DEFAULT_WORLD[PRESETS[n].robot]]:
            problem = S.check_setting(PRESETS[n].robot, n, resolve_world(w), setting)
            if problem is not None:
                raise UsageError(f"--set {S.describe(setting)}: refused for preset {n}: {problem}")
    cycles = args.cycles or CURVE_CYCLES
    block = args.block or max(1, cycles // 20)
    if block > cycles:
        raise UsageError(f"--block {block}: longer than the run ({cycles} cycles)")
    seeds = list(range(args.seed, args.seed + args.seeds))
    command = "wisardq compare " + " ".join(sys.argv[2:]) if sys.argv[1:2] == ["compare"] else "wisardq compare"
    command = command.strip()
    if not args.json:
        echo(f"learning curves: {', '.join(names)} x {len(seeds)} seeds x {cycles} cycles ...", file=sys.stderr)
    out = Path(args.out)
    plot = Path(args.plot) if args.plot else out.with_name("learning-curves.png")
    raw_json, raw_csv = plot.with_suffix(".json"), plot.with_suffix(".csv")
    claim_outputs(out, [plot, raw_json, raw_csv])  # before the work, not after it
    curves = LC.run_presets(names, seeds, cycles, block, worlds, setting)
    record_outputs(out, [plot, raw_json, raw_csv])
    # the title names what ran: the pairing and the reward every preset runs with (--set and --reward)
    ran = dict.fromkeys(f"{c.pairing}, {c.reward} reward" for c in (S.agent_config(PRESETS[n], setting) for n in names))
    title = f"Learning curves: {', '.join(names)} ({'; '.join(ran)}), {len(seeds)} seeds, blocks of {block} cycles"
    with atomic.atomic_output(plot) as tmp:
        LC.plot(tmp, curves, title)
    LC.write_raw(raw_json, raw_csv, curves, command, setting)
    section = LC.markdown(curves, command, setting, _relative(plot, out),
                          [_relative(raw_json, out), _relative(raw_csv, out)])  # fmt: skip
    old = out.read_text(encoding="utf-8") if out.is_file() else ""
    atomic.write_text(out, docsection.upsert(old, LC.SECTION, section, command))
    if args.json:
        echo(json.dumps({"out": str(out), "plot": str(plot), "json": str(raw_json), "csv": str(raw_csv),
                         **LC.as_dict(curves, command, setting)}, indent=1))  # fmt: skip
    else:
        echo(f"wrote {out} (learning curves section), {plot}, {raw_json} and {raw_csv}")
    return 0
