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

``--robot NAME|FILE.yaml`` (docs/robots.md): ``sonar13`` or ``ev3`` (or an unchanged copy of their files)
keeps the tasks (with --presets: requires the presets) of that paper robot. Another robot file:

- with ``--presets``, every preset runs on it as ``wisardq run --robot FILE --preset P --set ...`` runs it
  (a robot file on the general sensor model gets the preset's agent on its pattern and refuses
  ``robot.*`` keys), in ``--worlds`` or the robot's default world (env1 for a robot file);
- without, a Table 1 / Table 4 file runs its paper body's tasks with every method. A file on the general
  sensor model (e.g. ``sonar13-fine``) runs in ``--worlds`` (default env1) for 500 cycles, as the sonar13
  task, through ``wisardq/RobotFile-v0``, every method rewarded by the table of its default preset (nav):
  autowisard-q (nav on the file's pattern, the agent ``wisardq run --robot FILE`` builds), tabular-q (one
  state per distinct pattern) and random. The reactive rules (on the paper bodies' ranges) and DQN (on
  SonarRobot-v0's 13 ranges) cannot read such a robot: left out with a note, and exit 2 when named in
  ``--methods``.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

from wisardq.cli import echo
from wisardq.cli.argtypes import positive_int, seed
from wisardq.errors import UsageError
from wisardq.files import manifest
from wisardq.rl.intrinsic import REWARD_MODES

if TYPE_CHECKING:
    from wisardq.sim.robot_file import RobotDef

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
    p.add_argument("--worlds", default=None, help="comma-separated subset of: env1, env2, ev3-arena (a robot file on "
                   "the general sensor model, or --presets: any worlds)")  # fmt: skip
    p.add_argument("--no-dqn", action="store_true", help="skip DQN even if Stable-Baselines3 is installed")
    p.add_argument("--presets", metavar="P,Q", help="compare these presets' learning curves instead of the baselines")
    p.add_argument("--cycles", type=positive_int, help=f"with --presets: cycles per run (default {CURVE_CYCLES})")
    p.add_argument("--block", type=positive_int, help="with --presets: cycles per block (default cycles/20)")
    p.add_argument("--set", action="append", dest="settings", metavar="KEY=VALUE",
                   help="with --presets: change a parameter of every preset (as wisardq run --set)")  # fmt: skip
    p.add_argument("--reward", choices=REWARD_MODES,
                   help="with --presets: every preset learns from this reward (as wisardq run --reward)")  # fmt: skip
    p.add_argument("--robot", metavar="NAME|FILE.yaml",
                   help="sonar13 or ev3: only this paper robot's tasks (with --presets: its presets); a robot file "
                   "(docs/robots.md): every preset runs on it (with --presets), or the methods that can read it do "
                   "(a file on the general sensor model: in --worlds, default env1, for 500 cycles; one on a paper "
                   "body: that body's tasks)")  # fmt: skip
    p.add_argument("--json", action="store_true", help="print the per-run figures as JSON")
    p.set_defaults(func=run)


def chosen_robot(text: str | None) -> tuple[str | None, RobotDef | None]:
    """``--robot``: (the kind its tasks run as, its robot file); (None, None) if not given. A paper robot, by name
    or an unchanged copy of its file, is its kind with no file: its runs are today's to the byte.

    A robot file that does not load is exit 2 naming its file, line and key, as on ``wisardq run --robot``.
    """
    from wisardq.config.presets import ROBOTS
    from wisardq.output.single_run import robot_kind
    from wisardq.sim.robot_file import load_robot

    if text is None or text in ROBOTS:
        return text, None
    robot = load_robot(text)
    if robot.paper:
        return robot.builtin_kind, None
    return robot_kind(robot), robot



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
    from wisardq.baselines.episode import robot_record
    from wisardq.files import atomic
    from wisardq.output import docsection

    if args.presets is not None:
        return run_curves(args)
    for given, flag in ((args.cycles, "--cycles"), (args.block, "--block"), (args.settings, "--set"),
                        (args.reward, "--reward")):
        if given:
            raise UsageError(f"{flag} applies to --presets (learning curves); the baselines run the paper's tasks")
    methods = _subset(args.methods, C.METHODS, "methods")
    robot, robot_def = chosen_robot(args.robot)
    extra: dict[str, Any] = {}  # the JSON's record of a robot file: what ran it and which methods did not
    if robot_def is not None and robot_def.builtin_kind is None:
        tasks, methods, notes, skipped = file_tasks(args, robot_def, methods)
        extra = {"robot_file": robot_record(robot_def), "skipped": skipped}
    else:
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
        if robot_def is not None:  # a Table 1 / Table 4 file on its paper body: every method, the file's body
            extra = {"robot_file": robot_record(robot_def)}
        if "dqn" in methods and (args.no_dqn or not C.dqn_available()):
            why = ("--no-dqn" if args.no_dqn
                   else "Stable-Baselines3/torch not installed (pip install 'wisardq[baselines]')")  # fmt: skip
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
    rows = C.run_all(seeds, tasks, methods, (lambda m: echo(f"running {m} ...", file=sys.stderr)) if verbose else None,
                     robot_def)  # fmt: skip
    summary = C.summarise(rows)
    record_outputs(out, [plot])
    C.plot(plot, summary, "the paper's tasks" if robot_def is None else f"robot {robot_def.name}")
    command = "wisardq compare " + " ".join(sys.argv[2:]) if sys.argv[1:2] == ["compare"] else "wisardq compare"
    try:
        rel = str(plot.resolve().relative_to(out.resolve().parent))
    except ValueError:
        rel = str(plot.resolve())
    out.parent.mkdir(parents=True, exist_ok=True)
    setup = C.PAPER_SETUP if robot_def is None else C.setup_text(robot_def, tasks[0][2])
    text = C.markdown(summary, seeds, command.strip(), notes, rel, setup)
    old = out.read_text(encoding="utf-8") if out.is_file() else ""
    # Only the baselines' own section is rewritten: learning curves and hand-written text stay.
    atomic.write_text(out, docsection.upsert(old, C.SECTION, text, command.strip()))
    if args.json:
        echo(json.dumps({"out": str(out), "plot": str(plot), "runs": C.as_dicts(rows), "summary": summary, **extra},
                        indent=1))  # fmt: skip
    else:
        echo(f"wrote {out} and {plot}")
    return 0


def file_tasks(args: argparse.Namespace, robot: RobotDef,
               methods: tuple[str, ...]) -> tuple[tuple[tuple[str, str, int], ...], tuple[str, ...], list[str],
                                                  dict[str, str]]:  # fmt: skip
    """The tasks, methods, notes and skipped methods (method -> why) of a robot file on the general sensor model.

    Its tasks are ``--worlds`` (default env1) for :data:`~wisardq.baselines.compare.FILE_CYCLES` cycles; a method
    that cannot read the robot is left out with a note, or exit 2 when ``--methods`` names it.
    """
    from wisardq.baselines import compare as C
    from wisardq.config.presets import DEFAULT_PRESET, FILE_ROBOT
    from wisardq.loop.session import DEFAULT_WORLD, resolve_world

    worlds = [DEFAULT_WORLD[FILE_ROBOT]] if args.worlds is None else [w.strip() for w in args.worlds.split(",")
                                                                        if w.strip()]  # fmt: skip
    if not worlds:
        raise UsageError(f"--worlds {args.worlds!r}: expected a comma-separated list of world names or paths")
    for w in worlds:
        resolve_world(w)  # an unknown world is exit 2 before any work
    where = f"robot {robot.name!r} ({robot.source}) is a robot file on the general sensor model"
    skipped = {m: why for m in methods if (why := C.cannot_run(m, FILE_ROBOT)) is not None}
    if args.methods is not None and skipped:
        m, why = next(iter(skipped.items()))
        raise UsageError(f"--methods {args.methods}: {m} cannot run --robot {args.robot}: {where}, and {why}")
    preset = DEFAULT_PRESET[FILE_ROBOT]
    notes = [
        f"Robot `{robot.name}`: every method reads its {robot.pattern_bits}-bit pattern and is rewarded by the "
        f"table of its default preset `{preset}`. autowisard-q is `{preset}` on that pattern, the agent `wisardq run "
        f"--robot {args.robot} --preset {preset}` builds (from the world's start pose it runs as that run does "
        f"with the same seed, cycle for cycle); tabular-q is `{preset}`'s Q-learning with one state per distinct "
        "pattern.",
        "The random policy learns nothing (no states, 0 model bytes).",
        *(f"{m} skipped: it cannot read this robot: {why}." for m, why in skipped.items()),
    ]
    ran = tuple(m for m in methods if m not in skipped)
    return tuple((w, FILE_ROBOT, C.FILE_CYCLES) for w in worlds), ran, notes, skipped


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
    worlds = None if args.worlds is None else [w.strip() for w in args.worlds.split(",") if w.strip()]
    if worlds is not None and not worlds:
        raise UsageError(f"--worlds {args.worlds!r}: expected a comma-separated list of world names or paths")
    try:  # each preset on the robot as wisardq run --robot R --preset P --set ... --reward ... resolves it
        plans, setting = LC.plan(names, worlds, args.robot, args.settings, args.reward)
    except UsageError as e:
        robot = f"--robot {args.robot} " if args.robot is not None else ""
        raise UsageError(f"{robot}--presets {args.presets}: {e}") from None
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
    curves = LC.run_presets(plans, seeds, cycles, block)
    record_outputs(out, [plot, raw_json, raw_csv])
    # the title names what ran: the pairing and the reward every preset runs with (--set and --reward), and the
    # robot file it ran on
    ran = dict.fromkeys(f"{p.config.pairing}, {p.config.reward} reward" for p in plans)
    on = "".join(dict.fromkeys(f" on {p.robot.name}" for p in plans if not p.robot.paper))
    title = (f"Learning curves: {', '.join(names)} ({'; '.join(ran)}){on}, {len(seeds)} seeds, blocks of {block} "
             "cycles")  # fmt: skip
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
