"""One run into its run folder, the job behind ``wisardq run``: :func:`run_to_folder` and :func:`resume_folder`.

A :class:`RunRequest` names the world, the robot, the preset and its settings, the seed and the
cycles; the run writes ``knowledge.json``, ``metrics.json`` and the paper's four figures
(:data:`RESULTS`) into a folder that appears whole or not at all (:mod:`wisardq.output.runfolder`).
It keeps no per-cycle trace in memory: a :class:`~wisardq.loop.tally.RunTally` counts what the
results need as the run goes. Asked to, it checkpoints (:mod:`wisardq.output.checkpoint`) and
streams the trace to disk (:mod:`wisardq.output.trace_stream`).

A stop (:class:`StopFlag`, e.g. the CLI's signal handler) is honoured between two chunks: the run
saves a resumable checkpoint and returns; :func:`resume_folder` finishes it exactly as if it had
never stopped. A disk that fills up keeps the learned knowledge where it can (:func:`room_ran_out`).
The library prints nothing; the caller reports the :class:`RunResult`.
"""

from __future__ import annotations

import json
import os
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from types import TracebackType
from typing import Any, Literal, Protocol

import numpy as np
from tqdm import tqdm

from wisardq import knowledge
from wisardq.config import settings as S
from wisardq.config.presets import DEFAULT_PRESET, FILE_ROBOT, PRESETS, AgentConfig, for_pattern, robot_mismatch
from wisardq.errors import UsageError
from wisardq.files import atomic, manifest, target_lock
from wisardq.files.disk import DiskError, describe, is_disk_error
from wisardq.knowledge import KnowledgeError
from wisardq.loop import compile_ahead
from wisardq.loop.session import DEFAULT_CYCLES, DEFAULT_WORLD, Session, resolve_world
from wisardq.output import checkpoint, figures, metrics, trace_stream
from wisardq.output.checkpoint import RunArgs
from wisardq.output.record import Recorder, RecordSpec, paper_body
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
from wisardq.sim.robot_file import RobotDef, load_robot
from wisardq.sim.world import World

CHUNK = 5_000  # cycles per compiled call between progress-bar updates
KNOWLEDGE = "knowledge.json"
FIGURES = ("trace.png", "states.png", "hits.png", "patterns.png")
RESULTS = (KNOWLEDGE, "metrics.json", *FIGURES)  # in the order they are written: the knowledge first


@dataclass(frozen=True)
class RunRequest:
    """What one run is: the options of ``wisardq run`` (a ``None`` is that option left out)."""

    world: str | None = None  # a built-in world's name or a YAML path (None: env1 for sonar13, ev3-arena for ev3)
    robot: str = "sonar13"  # a built-in robot's name (wisardq robots) or a robot file (docs/robots.md)
    preset: str | None = None  # None: the robot's paper preset (or a knowledge file's own)
    cycles: int | None = None  # None: 500 for sonar13, 250 for ev3
    seed: int = 0
    settings: tuple[str, ...] = ()  # "KEY=VALUE" items, as --set (the keys of a sweep spec, docs/sweeps.md)
    reward: str | None = None  # "table" or "intrinsic", as --reward (the same as the setting reward=MODE)
    knowledge: str | Path | None = None  # start from this knowledge file
    out: str | Path | None = None  # the run folder (None: runs/WORLD-ROBOT-PRESET[-REWARD][-PAIRING]-seedS)
    overwrite: bool = False  # replace an existing run folder, once the new one is complete
    checkpoint_every: int | None = None  # save a checkpoint every N cycles into the run folder
    trace: bool = False  # also write the per-cycle trace into OUT/trace/, streamed in chunks
    progress: bool = False  # a progress bar on stderr while the cycles run (shown on a terminal only)
    record: RecordSpec | None = None  # also record the run into a GIF, MP4 or MCAP file (wisardq.output.record)


Status = Literal["finished", "stopped", "stopped-at-end", "cleared"]


@dataclass(frozen=True)
class RunResult:
    """How a run ended.

    ``status`` is ``"finished"``; ``"stopped"`` (a stop between two chunks: a checkpoint is saved in
    or beside ``out``, :func:`resume_folder` finishes it); ``"stopped-at-end"`` (a stop that came while
    the results were written: they are complete); or ``"cleared"`` (a resume found a finished run
    that had been stopped while it cleared its checkpoint, and cleared it: ``done`` and ``cycles``
    are 0 and there are no ``metrics``).
    """

    status: Status
    out: Path
    done: int = 0  # cycles run, of ``cycles``
    cycles: int = 0
    metrics: dict[str, Any] | None = field(default=None, repr=False)  # metrics.json, once it is written
    recording: Path | None = None  # the --record file, once it is written
    frames: int = 0  # frames in it


class ColdStart(Protocol):
    """Told when a run is about to compile its kernels (an empty numba cache): the CLI says so and shows
    time passing. ``begin`` is called only on a cold start, ``end`` once the first cycles have run (or
    the run failed before); ``end`` without ``begin`` does nothing."""

    def begin(self) -> None: ...

    def end(self) -> None: ...


class WarmStart:
    """A :class:`ColdStart` that says nothing."""

    def begin(self) -> None:
        return None

    def end(self) -> None:
        return None


class StopFlag(Protocol):
    """What asks a run to stop: entered (``with``) around the cycles and the writing of the results, and
    asked after each chunk. :class:`wisardq.cli.stopping.StopRequests` is one (SIGINT, SIGTERM)."""

    def __enter__(self) -> object: ...

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> object: ...

    @property
    def requested(self) -> bool: ...


class NeverStop:
    """A :class:`StopFlag` that never asks: the run goes to its end."""

    requested = False

    def __enter__(self) -> NeverStop:
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        return None


def write_run_folder(folder: Path, session: Session, m: dict[str, Any], staging: Path | None = None) -> None:
    """knowledge.json, metrics.json and the four figures of a streamed session, each written atomically.

    The knowledge goes first: it is small and it is what a run exists for, so a disk that fills up
    part of the way keeps it (:func:`room_ran_out`).
    """
    world, run = session.world, session.robot_runs[0]
    robot, agent, tally = run.robot, run.agent, run.tally
    assert tally is not None  # a streamed session
    knowledge.save(folder / KNOWLEDGE, agent, staging, preset=run.preset, settings=m.get("settings", {}),
                   robot_file=session.robot_identity)  # fmt: skip
    atomic.write_text(folder / "metrics.json", json.dumps(m, indent=1) + "\n", staging)
    label = figure_label(m)
    x = metrics.curve_points(m["cycles"])
    aw = agent.states
    shape = pattern_shape(session.robot_def)
    no_hits = np.zeros(tally.path.shape[0] - 1, dtype=bool)  # the marks are hit_at: the path may be a sample
    pngs: list[tuple[str, Callable[[Path], object]]] = [  # FIGURES
        ("trace.png", lambda p: figures.trace(p, world, tally.path, no_hits, robot.radius_m, f"Traced path: {label}",
                                              hit_at=tally.hit_points, n_hits=int(tally.hits[0]), cycles=m["cycles"])),
        ("states.png", lambda p: figures.curves(p, [("states", m["states_curve"])], "states",
                                              f"States vs run cycles: {label}", x)),
        ("hits.png", lambda p: figures.hits(p, x, m["hits_curve"], f"Hits vs run cycles: {label}")),
        ("patterns.png", lambda p: figures.patterns(p, [pattern_grid(aw.mental_image(s), session.robot_def)
                                                        for s in range(aw.n_classes)],
                                                  f"The {aw.n_classes} states the robot invented ({label})",
                                                  robot.kind, shape)),
    ]  # fmt: skip
    for name, draw in pngs:
        with atomic.atomic_output(folder / name, staging) as tmp:
            draw(tmp)


def figure_label(m: dict[str, Any]) -> str:
    """What ran, as the run's figure titles name it: world, robot, preset, pairing, reward and seed (issue 26)."""
    return f"{m['world']}, {m['robot']}, {m['preset']}, {m['pairing']}, {m['reward']} reward, seed {m['seed']}"


def pattern_shape(robot_def: RobotDef | None) -> tuple[int, int]:
    """The grid patterns.png draws a state in (:attr:`~wisardq.sim.robot_file.RobotDef.pattern_shape`)."""
    return (figures.ROWS, figures.COLS) if robot_def is None else robot_def.pattern_shape


def pattern_grid(image: np.ndarray, robot_def: RobotDef | None) -> np.ndarray:
    """A state's mental image laid out in :func:`pattern_shape`, flat."""
    return image if robot_def is None else robot_def.pattern_grid(image).ravel()


def with_settings(m: dict[str, Any], setting: S.Setting) -> dict[str, Any]:
    """metrics.json with the run's settings after its preset."""
    out: dict[str, Any] = {}
    for k, v in m.items():
        out[k] = v
        if k == "preset":
            out["settings"] = dict(setting)
    return out


def robot_of(request: RunRequest) -> RobotDef:
    """The run's robot file (a built-in by name, or a YAML path); RobotFileError (exit 2) naming file, line and key."""
    return load_robot(request.robot)


def robot_kind(robot_def: RobotDef) -> str:
    """The body and encoder kind the run builds for the robot file: a paper body's, or the general model's."""
    return robot_def.builtin_kind or FILE_ROBOT


def given_settings(request: RunRequest, kind: str) -> S.Setting:
    """The run's ``settings`` and ``reward`` as one setting (ValueError naming a wrong key or value), its
    permissions included (:func:`~wisardq.config.settings.permissions`)."""
    return S.parse_assignments(S.with_reward(list(request.settings), request.reward), kind)


def other_robot(request: RunRequest, kind: str) -> bool:
    """``--set knowledge.other_robot=true``: the knowledge file may run on another robot that it can read."""
    return bool(S.permissions(given_settings(request, kind))[1].get(knowledge.OTHER_ROBOT, False))


def preset_name(request: RunRequest, kind: str) -> str:
    """The preset the run names, or its robot's paper preset."""
    return str(request.preset or DEFAULT_PRESET[kind])


def resolve_settings(request: RunRequest, world: World,
                     robot_def: RobotDef) -> tuple[str, S.Setting, AgentConfig | None, dict[str, Any]]:  # fmt: skip
    """(preset recorded, settings recorded, agent config or None from knowledge, robot parameters) of a run.

    Raises UsageError (or KnowledgeError) naming the key and what was expected, before any work.
    """
    kind = robot_kind(robot_def)
    try:
        given, permits = S.permissions(given_settings(request, kind))  # permits load the knowledge, never recorded
    except ValueError as e:
        raise UsageError(str(e)) from None
    name, robot, source = preset_name(request, kind), kind, request.knowledge
    if source is None and (why := S.permission_unused(permits)):
        raise UsageError(f"--set {S.describe(permits)}: refused: {why}")
    carry = bool(permits.get(knowledge.OTHER_ROBOT, False))
    if robot == FILE_ROBOT:
        return file_settings(request, robot_def, name, given, carry)
    if why := robot_mismatch(name, robot):
        raise UsageError(why)
    if source is None:
        problem = S.check_setting(robot, name, world, given)
        if problem is not None:
            raise UsageError(f"--set {S.describe(given)}: refused: {problem}")
        return name, given, S.agent_config(PRESETS[name], given), S.robot_params(given)
    agent, file_preset, raw = knowledge.load_with_origin(source, robot=robot, robot_file=robot_def.identity,
                                                         run_bits=robot_def.pattern_bits,
                                                         other_robot=carry)  # fmt: skip
    try:
        learned = S.check_mapping(raw, robot)
    except ValueError as e:
        raise KnowledgeError(f"{source}: settings: {e}") from None
    if request.preset and file_preset and request.preset != file_preset:
        raise UsageError(
            f"--preset {request.preset} contradicts {source}, which was learned with preset {file_preset!r}: "
            "a run from a knowledge file keeps its agent (leave --preset out)"
        )
    for key, value in S.split(given)[0].items():
        have = S.current(agent.config, key)
        if have != value:
            greedy = (f"; to run its policy greedily with learning frozen: wisardq eval --knowledge {source}"
                      if key.startswith("qlearning.epsilon") else "")  # fmt: skip
            raise UsageError(
                f"--set {S.describe({key: value})} contradicts {source}, which holds "
                f"{S.describe({key: have})}: a run from a knowledge file keeps the agent's configuration; "
                f"only robot.* keys can change{greedy}"
            )
    setting = {**learned, **given}
    label = file_preset or name
    base = label if label in PRESETS and PRESETS[label].robot == robot else name
    problem = S.check_setting(robot, base, world, S.split(setting)[1])
    if problem is not None:
        raise UsageError(f"--set {S.describe(setting)}: refused: {problem}")
    return label, setting, None, S.robot_params(setting, base)  # the body of the preset it was learned with


def run_folder_for(request: RunRequest, world: World, resolved: tuple[str, S.Setting, AgentConfig | None, Any],
                   robot_def: RobotDef) -> Path:  # fmt: skip
    """The default run folder: it names the world, the robot, the preset and (when not the paper's) the reward
    and the pairing. A run from knowledge names those it was learned with: the file's preset and settings."""
    label, setting, config, _ = resolved
    kind = robot_kind(robot_def)
    if config is None:  # from a knowledge file: its agent is its preset with its recorded settings
        fits = label in PRESETS and (PRESETS[label].robot == kind or kind == FILE_ROBOT)  # any preset drives a file
        config = S.agent_config(PRESETS[label if fits else DEFAULT_PRESET[kind]], S.split(setting)[0])
    return default_run_folder(world.name, robot_def.name, request.seed, label, config.reward,
                              (config.state_maker, config.learner))  # fmt: skip


def file_settings(request: RunRequest, robot_def: RobotDef, name: str, given: S.Setting,
                  carry: bool = False) -> tuple[str, S.Setting, AgentConfig | None, dict[str, Any]]:  # fmt: skip
    """:func:`resolve_settings` for a robot file on the general sensor model: any preset's agent on the file's
    pattern (issue 27: presets are agent settings); its body is the file's, so ``robot.*`` keys are refused.
    ``carry``: knowledge of another robot file may run on it (``--set knowledge.other_robot=true``)."""
    agent_keys, robot_keys = S.split(given)
    if robot_keys:
        raise UsageError(f"--set {S.describe(robot_keys)}: refused: robot {robot_def.name!r} ({robot_def.source}) is "
                         "a robot file on the general sensor model: change its file instead")  # fmt: skip
    source = request.knowledge
    if source is None:
        try:
            config = for_pattern(PRESETS[name], robot_def.pattern_bits)
        except ValueError as e:
            raise UsageError(f"preset {name!r} cannot run robot {robot_def.name!r} ({robot_def.pattern_bits} pattern "
                             f"bits): {e}") from None  # fmt: skip
        try:
            config = S.agent_config(config, agent_keys)
            config.with_seed(0)
        except ValueError as e:
            raise UsageError(f"--set {S.describe(given)}: refused: {e}") from None
        return name, given, config, {}
    agent, file_preset, raw = knowledge.load_with_origin(source, robot=FILE_ROBOT, robot_file=robot_def.identity,
                                                         run_bits=robot_def.pattern_bits,
                                                         other_robot=carry)  # fmt: skip
    try:
        learned = S.check_mapping(raw, FILE_ROBOT)
    except ValueError as e:
        raise KnowledgeError(f"{source}: settings: {e}") from None
    if request.preset and file_preset and request.preset != file_preset:
        raise UsageError(f"--preset {request.preset} contradicts {source}, which was learned with preset "
                         f"{file_preset!r}: a run from a knowledge file keeps its agent")  # fmt: skip
    for key, value in agent_keys.items():
        if S.current(agent.config, key) != value:
            raise UsageError(f"--set {S.describe({key: value})} contradicts {source}: a run from a knowledge file "
                             "keeps the agent's configuration")  # fmt: skip
    return file_preset or name, {**learned, **given}, None, {}


def compile_ahead_for(request: RunRequest, kind: str) -> compile_ahead.LearnAhead:
    """Start compiling the run's learn step in a second process (loop/compile_ahead.py, on a cold cache).

    Before the world is loaded, so the two overlap. A run from a knowledge file, or with settings
    that do not parse (resolve_settings reports them), starts nothing.
    """
    if request.knowledge is not None or kind == FILE_ROBOT:  # a robot file's agent is sized by its pattern
        return compile_ahead.LearnAhead()
    try:
        config = S.agent_config(PRESETS[preset_name(request, kind)], given_settings(request, kind))
    except (ValueError, KeyError):
        return compile_ahead.LearnAhead()
    return compile_ahead.start_for(config)


def run_to_folder(request: RunRequest, stop: StopFlag | None = None, cold: ColdStart | None = None) -> RunResult:
    """Run ``request`` into its run folder and say how it ended; what ``wisardq run`` does.

    From Python::

        from wisardq.output.single_run import RunRequest, run_to_folder

        result = run_to_folder(RunRequest(world="env1", cycles=3000, seed=4, settings=("qlearning.epsilon=0",),
                                          out="runs/greedy", checkpoint_every=1000))
        result.status, result.metrics["hits"]  # "finished", and metrics.json as a dict

    Bad input raises :class:`~wisardq.errors.UsageError` (or ``KnowledgeError``, ``WorldError``)
    before any work; a full disk raises :class:`~wisardq.errors.DiskError` naming what was kept.
    ``stop`` (e.g. :class:`wisardq.cli.stopping.StopRequests`) may end the run early, with a
    checkpoint: status ``"stopped"``. ``cold`` is told when the run starts on an empty numba cache.
    """
    cold = cold or WarmStart()
    if request.record is not None:
        request.record.check(request.overwrite)
    robot_def = robot_of(request)
    kind = robot_kind(robot_def)
    if kind == FILE_ROBOT and (request.trace or request.record is not None):
        # the trace and the recordings keep readings rebuilt from the poses; a noisy robot file's are not
        raise UsageError(f"--{'trace' if request.trace else 'record'}: robot {robot_def.name!r} is a robot file on "
                         "the general sensor model, whose readings are not recorded yet; run it without")  # fmt: skip
    ahead = compile_ahead_for(request, kind)
    world_name = request.world or DEFAULT_WORLD[kind]
    world = resolve_world(world_name)
    cycles = request.cycles or DEFAULT_CYCLES[kind]
    if request.record is not None:
        request.record.check(request.overwrite, cycles)
    resolved = resolve_settings(request, world, robot_def)
    out = Path(request.out) if request.out else run_folder_for(request, world, resolved, robot_def)
    check_target(out, request.overwrite)  # fail before the work, not after
    if compile_ahead.cold_start(None if request.knowledge else agent_config_of(request, resolved, kind), kind):
        cold.begin()
    try:
        with held(out, request.overwrite):  # one writer per folder, from here to the final rename
            return start(request, robot_def, world_name, world, cycles, out, ahead, resolved, stop or NeverStop(),
                         cold)  # fmt: skip
    finally:
        cold.end()


def agent_config_of(request: RunRequest, resolved: tuple[str, S.Setting, AgentConfig | None, dict[str, Any]],
                    kind: str) -> AgentConfig | None:  # fmt: skip
    """The agent configuration a fresh run learns with (None when it cannot be told yet)."""
    if resolved[2] is not None:
        return resolved[2]
    try:
        return S.agent_config(PRESETS[preset_name(request, kind)], given_settings(request, kind))
    except (ValueError, KeyError):
        return None


def start(request: RunRequest, robot_def: RobotDef, world_name: str, world: World, cycles: int, out: Path,
          ahead: compile_ahead.LearnAhead, resolved: tuple[str, S.Setting, AgentConfig | None, dict[str, Any]],
          stop: StopFlag, cold: ColdStart | None = None) -> RunResult:  # fmt: skip
    """Start a fresh run into ``out`` (whose lock the caller holds) and drive it to the end."""
    label, setting, config, robot_params = resolved
    kind = robot_kind(robot_def)
    session = Session.start(world, kind, cycles, [request.seed], preset_name=request.preset,
                            knowledge_in=[request.knowledge], config=config, robot_params=robot_params,
                            streamed=True, robot_def=robot_def, other_robot=other_robot(request, kind))  # fmt: skip
    ahead.finish(session.world.index, session.arrays)
    session.robot_runs[0].preset = label  # from a knowledge file: the preset it was learned with
    source = None if request.knowledge is None else str(request.knowledge)
    saved = RunArgs(world=world_name, robot=request.robot, preset=request.preset, cycles=cycles, seed=request.seed,
                    knowledge=source, checkpoint_every=request.checkpoint_every, settings=setting,
                    trace=bool(request.trace))  # fmt: skip
    if request.trace:
        trace_stream.check_room(next(p for p in out.absolute().parents if p.exists()), cycles,
                                trace_stream.READING_WIDTH[kind])
    figures.font(12)  # the figures' font is loaded now: a broken Pillow fails before the run, not after it
    recorder = None
    if request.record is not None:
        run = session.robot_runs[0]
        recorder = Recorder(request.record, session.world, paper_body(run.robot, "--record"),
                            run.agent.config.encoder.threshold, cycles,
                            f"{world_name}, {robot_def.name}, {label}, seed {request.seed}")  # fmt: skip
    place = Place.fresh(out, request.overwrite)

    def first_checkpoint_then_drive() -> RunResult:
        if request.checkpoint_every:  # the results are written where the checkpoints are
            place.discard_tmp()
            place.begin_checkpoints()
            checkpoint.save(place.work, session, saved, place.staging)  # resumable from the very first cycle
        return advance_and_finish(session, place, saved, request.progress, stop, cold, recorder)

    return guarded(session, place, saved, first_checkpoint_then_drive)


def guarded(session: Session, place: Place, saved: RunArgs, work: Callable[[], RunResult]) -> RunResult:
    """``work()``, with a disk that fills up turned into :func:`room_ran_out`'s error (exit 74)."""
    try:
        return work()
    except OSError as e:
        if not is_disk_error(e):
            raise
        raise room_ran_out(session, place, saved, e) from None


def advance_and_finish(session: Session, place: Place, saved: RunArgs, progress: bool, stop: StopFlag,
                       cold: ColdStart | None = None, recorder: Recorder | None = None) -> RunResult:  # fmt: skip
    """Advance to the end, checkpointing every ``checkpoint_every`` cycles if asked, then write the results.

    ``stop`` is asked between two chunks: a stop saves a resumable checkpoint and returns
    ``"stopped"``; one that comes while the results are written waits for them (``"stopped-at-end"``).
    ``cold`` hears when the first chunk has run; ``recorder`` takes a frame where a chunk ends on one
    (chunks are cut there) and its file is finished once the cycles are done (or stopped).
    """
    if recorder is None:
        return advance_recorded(session, place, saved, progress, stop, cold or WarmStart(), None)
    with recorder:  # an error drops the file; otherwise it is finished, also for a run stopped early
        result = advance_recorded(session, place, saved, progress, stop, cold or WarmStart(), recorder)
    return RunResult(result.status, result.out, result.done, result.cycles, result.metrics, recorder.spec.path,
                     recorder.frames)  # fmt: skip


def advance_recorded(session: Session, place: Place, saved: RunArgs, progress: bool, stop: StopFlag,
                     cold: ColdStart, recorder: Recorder | None) -> RunResult:  # fmt: skip
    every = saved.checkpoint_every or 0  # 0: no checkpoints but on a stop
    next_save = (session.done // every + 1) * every if every else None
    writer = trace_writer(session, place, saved)
    if recorder is not None:
        listen(session, recorder)
    bar: tqdm | None = None
    start = time.perf_counter()
    with stop:
        while not session.finished and not stop.requested:
            n = CHUNK if next_save is None else min(CHUNK, next_save - session.done)
            if recorder is not None:
                n = min(n, recorder.until_next(session.done))
            done = session.advance(n)
            if bar is None:  # after the first chunk: a cold start's notice has ended by then
                cold.end()
                bar = progress_bar(progress, session.cycles)
            bar.update(done - bar.n)
            if next_save is not None and session.done == next_save:
                if not session.finished:
                    if writer is not None:
                        writer.flush()  # trace files end where the checkpoint is
                    checkpoint.save(place.work, session, saved, place.staging)
                next_save += every
        if bar is not None:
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
            return RunResult("stopped", place.out, session.done, session.cycles)
        session.sync()
        elapsed = time.perf_counter() - start
        run = session.robot_runs[0]
        assert run.tally is not None  # a streamed session
        m = with_settings(metrics.from_tally(run.tally, run.robot, run.agent, preset=run.preset, seed=run.seed,
                                             states_before=run.states_before, world_name=saved.world,
                                             elapsed_s=elapsed, robot_name=session.robot_name),
                          saved.settings)  # fmt: skip
        finish(session, place, m)
    return RunResult("stopped-at-end" if stop.requested else "finished", place.out, session.done, session.cycles, m)


def progress_bar(progress: bool, cycles: int) -> tqdm:
    # disable=None: tqdm shows the bar only on a terminal, so logs and pipes stay clean
    return tqdm(total=cycles, unit="cycle", disable=None if progress else True, file=sys.stderr, leave=False)


def listen(session: Session, recorder: Recorder) -> None:
    """Give each chunk to ``recorder`` too (after any trace writer), with the learner's Q-table after it."""
    before = session.on_chunk

    def both(out: Any, done: int, n: int) -> None:
        if before is not None:
            before(out, done, n)
        table = session.arrays.tables[0] if session.arrays is not None else session.agents[0].q.table
        recorder.on_chunk(out, done, n, table)

    session.on_chunk = both


def trace_writer(session: Session, place: Place, saved: RunArgs) -> TraceWriter | None:
    """The trace's writer (``--trace``): into the temporary folder, or beside the checkpoints (resumed there)."""
    if not saved.trace:
        return None
    sense = paper_body(session.robots[0], "--trace").sense_at  # the readings at the chunk's poses: what it sensed
    if place.tmp is not None:
        writer = TraceWriter(place.tmp, None, sense=sense)
    else:
        writer = TraceWriter.resume(place.work, place.staging, session.done, sense=sense)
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
                               settings=saved.settings, robot_file=session.robot_identity)  # fmt: skip
            return target
        except FileExistsError:
            continue
        except OSError:
            if written is not None:
                written = None  # could not be linked (another file system?): try to write it afresh
                continue
            return None
    return None


def resume_folder(out: str | Path, *, progress: bool = False, stop: StopFlag | None = None) -> RunResult:
    """Continue the run stopped after a checkpoint in ``out``; it finishes exactly as if never interrupted.

    From Python: ``resume_folder("runs/greedy")`` (what ``wisardq run --resume runs/greedy`` does).
    """
    out = Path(out)
    target_lock.refuse_link(out, f"--resume {out}")
    if not out.absolute().parent.is_dir():
        raise UsageError(f"--resume {out}: no such run folder")
    with target_lock.exclusive(out):
        return resume_held(out, progress, stop or NeverStop())


def resume_held(out: Path, progress: bool, stop: StopFlag) -> RunResult:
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
    return guarded(session, place, saved, lambda: advance_and_finish(session, place, saved, progress, stop))


def finish_clearing(out: Path, work: Path) -> RunResult:
    """Complete a run killed while it cleared its checkpoint: its results were whole before that began."""
    clean_stale(out)
    checkpoint.clear(work)
    if work != out:
        commit(work, out)
    return RunResult("cleared", out)
