"""``wisardq run``: the main job - a robot that knows nothing learns to wander without hitting.

Writes a run folder with ``metrics.json``, ``knowledge.json`` and the paper's figures:
``trace.png`` (Figures 10, 12), ``states.png`` (11, 13, 17), ``hits.png`` (18), ``patterns.png`` (9).

``--set KEY=VALUE`` (repeatable) changes one parameter of the preset, with the keys of a sweep
spec (docs/sweeps.md), e.g. ``--set qlearning.epsilon=0 --set robot.spin_deg=45``. The preset and
the settings are recorded in metrics.json and knowledge.json. A run from ``--knowledge FILE``
keeps the agent the file holds: its preset and settings carry over (robot.* ones apply to the
robot again), ``--set`` may change robot.* keys only, and an agent key or a ``--preset`` that
contradicts the file is refused. ``--resume`` keeps the settings the run was started with.

Ctrl-C (SIGINT) or SIGTERM stops a run between two chunks: it saves a checkpoint into the run
folder (or ``.DIR.replacing`` when it replaces one) and exits 130 or 143; ``--resume DIR`` finishes
it. Memory does not grow with ``--cycles``: metrics and figures are tallied as the run goes.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from collections import Counter
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

from wisardq import knowledge
from wisardq.cli import echo
from wisardq.cli.argtypes import positive_int, seed
from wisardq.cli.stopping import StopRequests, exit_code
from wisardq.config import settings as S
from wisardq.config.presets import DEFAULT_PRESET, PRESETS, ROBOTS, AgentConfig
from wisardq.errors import UsageError
from wisardq.files import atomic, manifest, target_lock
from wisardq.files.disk import DiskError, describe, is_disk_error
from wisardq.knowledge import KnowledgeError
from wisardq.loop import compile_ahead
from wisardq.loop.session import DEFAULT_CYCLES, DEFAULT_WORLD, Session, resolve_world
from wisardq.output import checkpoint, figures, metrics, trace_stream
from wisardq.output.checkpoint import RunArgs
from wisardq.output.runfolder import (
    Place,
    as_written,
    check_target,
    clean_stale,
    commit,
    default_run_folder,
    held,
    owned_folder,
    remove_old,
    remove_owned,
    replacing_folder,
)
from wisardq.output.trace_stream import TraceWriter
from wisardq.rl.intrinsic import REWARD_MODES
from wisardq.sim.world import World

CHUNK = 5_000  # cycles per compiled call between progress-bar updates
KNOWLEDGE = "knowledge.json"
FIGURES = ("trace.png", "states.png", "hits.png", "patterns.png")
RESULTS = (KNOWLEDGE, "metrics.json", *FIGURES)  # in the order they are written: the knowledge first


def add_parser(sub: Any) -> None:
    p = sub.add_parser(
        "run",
        help="run the self-learning robot in a world and write its figures",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--world", help="built-in world name or YAML path (default: env1 for sonar13, ev3-arena for ev3)")
    p.add_argument("--robot", choices=ROBOTS, default="sonar13", help="robot body and sensors (default sonar13)")
    p.add_argument("--preset", choices=sorted(PRESETS), help="learning preset (default: the robot's paper preset)")
    p.add_argument("--cycles", type=positive_int, help="cycles to run (default 500 for sonar13, 250 for ev3)")
    p.add_argument("--seed", type=seed, default=0, help="seed of the whole run (default 0)")
    p.add_argument(
        "--set",
        action="append",
        dest="settings",
        metavar="KEY=VALUE",
        help="change one parameter of the preset, e.g. qlearning.epsilon=0 (repeatable; the keys of a sweep spec, "
        "docs/sweeps.md)",
    )
    p.add_argument("--reward", choices=REWARD_MODES,
                   help="table: the preset's reward table (Tables 2 and 5, default); intrinsic: the robot's own "
                   "signals, no table (docs/rewards.md; the same as --set reward=intrinsic)")  # fmt: skip
    p.add_argument("--knowledge", metavar="FILE", help="start from a knowledge file learned before")
    p.add_argument("--out", metavar="DIR", help="run folder (default runs/WORLD-ROBOT-seedS)")
    p.add_argument("--overwrite", action="store_true",
                   help="replace an existing run folder (only once the new one is complete)")
    p.add_argument(
        "--checkpoint-every",
        type=positive_int,
        metavar="N",
        help="save a checkpoint every N cycles into the run folder (crash-safe; see --resume)",
    )
    p.add_argument("--resume", metavar="DIR", help="continue a checkpointed run that was interrupted")
    p.add_argument("--trace", action="store_true",
                   help="also write the per-cycle trace into DIR/trace/, streamed in chunks (73 bytes a cycle)")
    p.add_argument("--quiet", action="store_true", help="no progress bar and no summary")
    p.add_argument("--json", action="store_true", help="print metrics.json to stdout")
    p.set_defaults(func=run)


def write_run_folder(folder: Path, session: Session, m: dict[str, Any], staging: Path | None = None) -> None:
    """knowledge.json, metrics.json and the four figures of a streamed session, each written atomically.

    The knowledge goes first: it is small and it is what a run exists for, so a disk that fills up
    part of the way keeps it (:func:`room_ran_out`).
    """
    world, run = session.world, session.robot_runs[0]
    robot, agent, tally = run.robot, run.agent, run.tally
    assert tally is not None  # a streamed session
    knowledge.save(folder / KNOWLEDGE, agent, staging, preset=run.preset, settings=m.get("settings", {}))
    atomic.write_text(folder / "metrics.json", json.dumps(m, indent=1) + "\n", staging)
    label = f"{m['world']}, {m['robot']}, seed {m['seed']}"
    x = metrics.curve_points(m["cycles"])
    aw = agent.states
    no_hits = np.zeros(tally.path.shape[0] - 1, dtype=bool)  # the marks are hit_at: the path may be a sample
    pngs: list[tuple[str, Callable[[Path], None]]] = [  # FIGURES
        ("trace.png", lambda p: figures.trace(p, world, tally.path, no_hits, robot.radius_m, f"Traced path: {label}",
                                              hit_at=tally.hit_points, n_hits=int(tally.hits[0]))),
        ("states.png", lambda p: figures.curves(p, [("states", m["states_curve"])], "states",
                                              f"States vs run cycles: {label}", x)),
        ("hits.png", lambda p: figures.curves(p, [("hits", m["hits_curve"])], "cumulative hits",
                                            f"Hits vs run cycles: {label}", x)),
        ("patterns.png", lambda p: figures.patterns(p, [aw.mental_image(s) for s in range(aw.n_classes)],
                                                  f"The {aw.n_classes} states the robot invented ({label})")),
    ]  # fmt: skip
    for name, draw in pngs:
        with atomic.atomic_output(folder / name, staging) as tmp:
            draw(tmp)


def score_line(m: dict[str, Any]) -> str:
    """'r=15: 480, r=13: 12, ...': the non-empty bins of the score histogram, best score first."""
    hist = m["score_histogram"]
    return ", ".join(f"r={r}: {n}" for r, n in reversed(list(enumerate(hist))) if n) or "-"


def sizes_line(sizes: list[int]) -> str:
    """How many classes hold 1, 2, ... patterns."""
    counts = Counter(sizes)
    return ", ".join(f"{n} of {k} pattern{'s' if k != 1 else ''}" for k, n in sorted(counts.items())) or "-"


def summary(m: dict[str, Any], out: Path) -> str:
    rows = [
        ("world / robot / preset", f"{m['world']} / {m['robot']} / {m['preset']}"),
        ("cycles, seed", f"{m['cycles']}, {m['seed']}"),
        ("states (new this run)", f"{m['states']} ({m['new_states']})"),
        ("hits (rate)", f"{m['hits']} ({m['hit_rate']:.1%})"),
        ("forward moves (share)", f"{m['forward_moves']} ({m['forward_share']:.1%})"),
        ("distance, coverage", f"{m['distance_m']:.2f} m, {m['coverage']:.1%} of free cells"),
        ("events", ", ".join(f"{k} {v}" for k, v in m["events"].items())),
        ("winning scores", score_line(m)),
        ("class sizes", sizes_line(m["class_sizes"])),
        ("run folder", str(out)),
    ]
    width = max(len(k) for k, _ in rows)
    return "\n".join(f"{k:<{width}}  {v}" for k, v in rows)


def with_settings(m: dict[str, Any], setting: S.Setting) -> dict[str, Any]:
    """metrics.json with the run's settings after its preset."""
    out: dict[str, Any] = {}
    for k, v in m.items():
        out[k] = v
        if k == "preset":
            out["settings"] = dict(setting)
    return out


def given_settings(args: argparse.Namespace) -> S.Setting:
    """The run's ``--set`` and ``--reward`` as one setting (ValueError naming a wrong key or value)."""
    return S.parse_assignments(S.with_reward(args.settings, args.reward), args.robot)


def preset_name(args: argparse.Namespace) -> str:
    """The preset the run names, or its robot's paper preset."""
    return str(args.preset or DEFAULT_PRESET[args.robot])


def resolve_settings(
    args: argparse.Namespace, world: World
) -> tuple[str, S.Setting, AgentConfig | None, dict[str, Any]]:
    """(preset recorded, settings recorded, agent config or None from knowledge, robot parameters) of a run.

    Raises UsageError (or KnowledgeError) naming the key and what was expected, before any work.
    """
    try:
        given = given_settings(args)
    except ValueError as e:
        raise UsageError(str(e)) from None
    name = preset_name(args)
    if PRESETS[name].robot != args.robot:
        raise UsageError(f"preset {name!r} is for robot {PRESETS[name].robot!r}, not {args.robot!r}")
    if args.knowledge is None:
        problem = S.check_setting(args.robot, name, world, given)
        if problem is not None:
            raise UsageError(f"--set {S.describe(given)}: refused: {problem}")
        return name, given, S.agent_config(PRESETS[name], given), S.robot_params(given)
    agent, file_preset, raw = knowledge.load_with_origin(args.knowledge, robot=args.robot)
    try:
        learned = S.check_mapping(raw, args.robot)
    except ValueError as e:
        raise KnowledgeError(f"{args.knowledge}: settings: {e}") from None
    if args.preset and file_preset and args.preset != file_preset:
        raise UsageError(
            f"--preset {args.preset} contradicts {args.knowledge}, which was learned with preset {file_preset!r}: "
            "a run from a knowledge file keeps its agent (leave --preset out)"
        )
    for key, value in S.split(given)[0].items():
        have = S.current(agent.config, key)
        if have != value:
            raise UsageError(
                f"--set {S.describe({key: value})} contradicts {args.knowledge}, which holds "
                f"{S.describe({key: have})}: a run from a knowledge file keeps the agent's configuration; "
                "only robot.* keys can change"
            )
    setting = {**learned, **given}
    label = file_preset or name
    base = label if label in PRESETS and PRESETS[label].robot == args.robot else name
    problem = S.check_setting(args.robot, base, world, S.split(setting)[1])
    if problem is not None:
        raise UsageError(f"--set {S.describe(setting)}: refused: {problem}")
    return label, setting, None, S.robot_params(setting, base)  # the body of the preset it was learned with


def compile_ahead_for(args: argparse.Namespace) -> compile_ahead.LearnAhead:
    """Start compiling the run's learn step in a second process (loop/compile_ahead.py, on a cold cache).

    Before the world is loaded, so the two overlap. A run from a knowledge file, or with settings
    that do not parse (resolve_settings reports them), starts nothing.
    """
    if args.knowledge is not None:
        return compile_ahead.LearnAhead()
    try:
        config = S.agent_config(PRESETS[preset_name(args)], given_settings(args))
    except (ValueError, KeyError):
        return compile_ahead.LearnAhead()
    return compile_ahead.start_for(config)


def run(args: argparse.Namespace) -> int:
    if args.resume:
        if args.settings or args.reward:
            raise UsageError("--set or --reward with --resume: a resumed run keeps the settings it was started with")
        return resume(args)
    ahead = compile_ahead_for(args)
    world_name = args.world or DEFAULT_WORLD[args.robot]
    world = resolve_world(world_name)
    cycles = args.cycles or DEFAULT_CYCLES[args.robot]
    out = Path(args.out) if args.out else default_run_folder(world.name, args.robot, args.seed)
    check_target(out, args.overwrite)  # fail before the work, not after
    label, setting, config, robot_params = resolve_settings(args, world)
    with held(out, args.overwrite):  # one writer per folder, from here to the final rename
        return start(args, world_name, world, cycles, out, ahead, (label, setting, config, robot_params))


def start(args: argparse.Namespace, world_name: str, world: World, cycles: int, out: Path,
          ahead: compile_ahead.LearnAhead, resolved: tuple[str, S.Setting, AgentConfig | None, dict[str, Any]]) -> int:
    """Start a fresh run into ``out`` (whose lock the caller holds) and drive it to the end."""
    label, setting, config, robot_params = resolved
    session = Session.start(world, args.robot, cycles, [args.seed], preset_name=args.preset,
                            knowledge_in=[args.knowledge], config=config, robot_params=robot_params,
                            streamed=True)  # fmt: skip
    ahead.finish(session.world.index, session.arrays)
    session.robot_runs[0].preset = label  # from a knowledge file: the preset it was learned with
    saved = RunArgs(world=world_name, robot=args.robot, preset=args.preset, cycles=cycles, seed=args.seed,
                    knowledge=args.knowledge, checkpoint_every=args.checkpoint_every, settings=setting,
                    trace=bool(args.trace))  # fmt: skip
    if args.trace:
        trace_stream.check_room(next(p for p in out.absolute().parents if p.exists()), cycles)
    figures.font(12)  # the figures' font is loaded now: a broken Pillow fails before the run, not after it
    place = Place.fresh(out, args.overwrite)

    def first_checkpoint_then_drive() -> int:
        if args.checkpoint_every:  # the results are written where the checkpoints are
            place.discard_tmp()
            place.begin_checkpoints()
            checkpoint.save(place.work, session, saved, place.staging)  # resumable from the very first cycle
        return advance_and_finish(args, session, place, saved)

    return guarded(session, place, saved, first_checkpoint_then_drive)


def drive(args: argparse.Namespace, session: Session, place: Place, saved: RunArgs) -> int:
    """Advance to the end, checkpointing every ``checkpoint_every`` cycles if asked, then write the results.

    SIGINT and SIGTERM (:mod:`wisardq.cli.stopping`) stop the run between two chunks: it saves a resumable
    checkpoint and exits with 130 or 143; one that arrives while the results are written waits for them.
    """
    return guarded(session, place, saved, lambda: advance_and_finish(args, session, place, saved))


def guarded(session: Session, place: Place, saved: RunArgs, work: Callable[[], int]) -> int:
    """``work()``, with a disk that fills up turned into :func:`room_ran_out`'s error (exit 74)."""
    try:
        return work()
    except OSError as e:
        if not is_disk_error(e):
            raise
        raise room_ran_out(session, place, saved, e) from None


def advance_and_finish(args: argparse.Namespace, session: Session, place: Place, saved: RunArgs) -> int:
    every = saved.checkpoint_every or 0  # 0: no checkpoints but on a stop
    next_save = (session.done // every + 1) * every if every else None
    writer = trace_writer(session, place, saved)
    bar = progress_bar(args, session.cycles)
    bar.update(session.done)
    start = time.perf_counter()
    with StopRequests() as stop:
        while not session.finished and stop.signum is None:
            n = CHUNK if next_save is None else min(CHUNK, next_save - session.done)
            bar.update(session.advance(n) - bar.n)
            if next_save is not None and session.done == next_save:
                if not session.finished:
                    if writer is not None:
                        writer.flush()  # trace files end where the checkpoint is
                    checkpoint.save(place.work, session, saved, place.staging)
                next_save += every
        bar.close()
        if writer is not None:
            writer.flush()
        if not session.finished:
            place.begin_checkpoints()
            if writer is not None and place.tmp is not None:  # the trace so far joins the checkpoint
                os.replace(place.tmp / trace_stream.FOLDER, place.work / trace_stream.FOLDER)
            place.discard_tmp()
            checkpoint.save(place.work, session, saved, place.staging)
            remove_owned(place.staging)
            echo(f"wisardq run: {stop.name}: stopped after {session.done:,} of {session.cycles:,} cycles; checkpoint "
                 f"saved, continue with: wisardq run --resume {place.out}", file=sys.stderr)  # fmt: skip
            return exit_code(stop.signum or 0)
        session.sync()
        elapsed = time.perf_counter() - start
        run = session.robot_runs[0]
        assert run.tally is not None  # a streamed session
        m = with_settings(metrics.from_tally(run.tally, run.robot, run.agent, preset=run.preset, seed=run.seed,
                                             states_before=run.states_before, world_name=saved.world,
                                             elapsed_s=elapsed), saved.settings)  # fmt: skip
        finish(session, place, m)
    if stop.signum is not None:
        echo(f"wisardq run: {stop.name} while the results were written: they are complete in {place.out}",
             file=sys.stderr)
        return exit_code(stop.signum)
    return report(args, m, place.out)


def trace_writer(session: Session, place: Place, saved: RunArgs) -> TraceWriter | None:
    """The trace's writer (``--trace``): into the temporary folder, or beside the checkpoints (resumed there)."""
    if not saved.trace:
        return None
    if place.tmp is not None:
        writer = TraceWriter(place.tmp, None)
    else:
        writer = TraceWriter.resume(place.work, place.staging, session.done)
    session.on_chunk = writer.add
    return writer


def finish(session: Session, place: Place, m: dict[str, Any]) -> None:
    """Write the results and put them in place; the checkpoint goes only once they are whole."""
    if place.tmp is not None:  # no checkpoint was written: all results into the temporary folder
        write_run_folder(place.tmp, session, m)
        commit(place.tmp, place.out)
        place.tmp = None
        return
    owned_folder(place.staging)
    manifest.record(place.work, RESULTS, place.staging)  # listed before they are written
    write_run_folder(place.work, session, m, place.staging)
    remove_owned(place.staging)  # before the checkpoint goes: a run killed here is resumed, and that cleans up
    checkpoint.clear(place.work)
    if place.work != place.out:
        commit(place.work, place.out)  # the old folder is replaced only now


def room_ran_out(session: Session, place: Place, saved: RunArgs, e: OSError) -> DiskError:
    """A disk that filled up (or a file over ``ulimit -f``, a quota, a read-only disk) mid-run or at its end.

    The learned knowledge is kept where it can be: a whole ``knowledge.json`` of the results is
    moved beside the run folder, else the knowledge is written there afresh. The temporary folders
    go; a checkpoint stays (it is whole: each file is written atomically), and the message names
    every place that was kept. The run folder itself is as it was before the run.
    """
    kept: list[str] = []
    if place.tmp is not None:
        e = as_written(e, place.tmp, place.out)
    if session.done == 0:
        kept.append("no cycle had run, so nothing was learned")
    elif rescued := rescue_knowledge(session, place, saved):
        kept.append(f"the learned knowledge is saved in {rescued} (go on from it with `wisardq run --knowledge "
                    f"{rescued}`)")  # fmt: skip
    else:
        kept.append("the learned knowledge could not be written anywhere")
    if place.tmp is not None:
        remove_owned(place.tmp)
        place.tmp = None
    remove_owned(place.staging)
    if checkpoint.exists(place.work):
        kept.append(f"the last checkpoint is kept in {place.work} (free some space, then `wisardq run --resume "
                    f"{place.out}`)")  # fmt: skip
    elif place.work == place.out:  # no checkpoint got written: what this run began in the folder goes
        remove_old(place.out)
        if not place.created:
            place.out.mkdir(exist_ok=True)  # the empty folder the user had made stays
    return DiskError(f"{describe(e)}; {'; '.join(kept)}; nothing else was changed")


def rescue_knowledge(session: Session, place: Place, saved: RunArgs) -> Path | None:
    """Put the run's knowledge in a new file beside the run folder (``OUT.knowledge.json``); None if it cannot.

    A whole ``knowledge.json`` already written is moved (a hard link and an unlink: no space needed,
    and an existing file of that name is never replaced); otherwise the knowledge is saved afresh.
    """
    written = next((f / KNOWLEDGE for f in (place.tmp, place.work) if f is not None and (f / KNOWLEDGE).is_file()),
                   None)  # fmt: skip
    for k in range(1, 100):
        target = place.out.with_name(f"{place.out.name}.knowledge{'' if k == 1 else f'-{k}'}.json")
        if os.path.lexists(target):
            continue
        try:
            if written is not None:
                os.link(written, target)
                if written.parent != place.out:  # a copy in the run folder itself stays for --resume
                    written.unlink()
            else:
                session.sync()
                knowledge.save(target, session.agents[0], preset=session.robot_runs[0].preset,
                               settings=saved.settings)  # fmt: skip
            return target
        except FileExistsError:
            continue
        except OSError:
            if written is not None:
                written = None  # could not be linked (another file system?): try to write it afresh
                continue
            return None
    return None


def resume(args: argparse.Namespace) -> int:
    """Continue a run stopped after a checkpoint; it finishes exactly as if never interrupted."""
    out = Path(args.resume)
    target_lock.refuse_link(out, f"--resume {out}")
    if not out.absolute().parent.is_dir():
        raise UsageError(f"--resume {out}: no such run folder")
    with target_lock.exclusive(out):
        return resume_held(args, out)


def resume_held(args: argparse.Namespace, out: Path) -> int:
    replacing = replacing_folder(out)
    if checkpoint.exists(replacing) and not checkpoint.exists(out):
        work = replacing  # a run that replaces out (--overwrite): out is still the old, complete folder
    else:
        if not out.is_dir():
            raise UsageError(f"--resume {out}: no such run folder")
        if not checkpoint.exists(out):
            if (out / "metrics.json").exists():
                raise UsageError(f"--resume {out}: the run is already finished")
            raise UsageError(f"--resume {out}: no checkpoint there (start runs with --checkpoint-every N)")
        work = out
    if checkpoint.cleared_in_part(work) and (work / "metrics.json").exists():
        return finish_clearing(out, work)
    session, saved = checkpoint.load(work)
    clean_stale(out)  # e.g. the staging folder of the killed run
    place = Place(out, work, None)
    place.begin_checkpoints()
    return drive(args, session, place, saved)


def finish_clearing(out: Path, work: Path) -> int:
    """Complete a run killed while it cleared its checkpoint: its results were whole before that began."""
    clean_stale(out)
    checkpoint.clear(work)
    if work != out:
        commit(work, out)
    echo(f"wisardq run --resume {out}: the run had finished and was stopped while it cleared its checkpoint; "
         "cleared it", file=sys.stderr)  # fmt: skip
    return 0


def progress_bar(args: argparse.Namespace, cycles: int) -> tqdm:
    # disable=None: tqdm shows the bar only on a terminal, so logs and pipes stay clean
    return tqdm(total=cycles, unit="cycle", disable=True if args.quiet or args.json else None, file=sys.stderr,
                leave=False)  # fmt: skip


def report(args: argparse.Namespace, m: dict[str, Any], out: Path) -> int:
    if args.json:
        echo(json.dumps(m, indent=1))
    elif not args.quiet:
        echo(summary(m, out))
        echo(f"figures: {out}/trace.png, states.png, hits.png, patterns.png")
    return 0
