"""Crash-safe runs: a single-robot :class:`~wisardq.loop.session.Session` saved and resumed exactly.

A checkpoint is two files in the run folder, each written atomically (temp file, fsync, rename):

* ``tally-<done>.npz`` - the run's :class:`~wisardq.loop.tally.RunTally` after ``done`` cycles (counts,
  curves, coverage, path sample: plain arrays of a size fixed by the run, not by ``done``; loaded
  with ``allow_pickle=False``);
* ``checkpoint.json`` - the run's arguments, ``done``, the robot's pose, the loop's current state,
  the states known before the run, and the full knowledge (:mod:`wisardq.knowledge`), naming the
  tally file it belongs to.

The tally file is written before the checkpoint that names it and the previous one is removed
only after, so a kill at any moment leaves a consistent pair. Resuming rebuilds the session and
continues; since chunking never changes a rollout or a tally, the finished run is identical to an
uninterrupted one. A checkpoint costs the same at cycle 1,000 and at cycle 10,000,000.

Loading treats the files as untrusted input: a schema (pydantic), then every index the compiled
kernels will use checked against the knowledge the checkpoint carries, before any of them runs.
"""

from __future__ import annotations

import dataclasses
import json
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, Strict, ValidationError

from wisardq import knowledge
from wisardq.config.presets import FILE_ROBOT
from wisardq.config.settings import check_mapping, robot_params
from wisardq.errors import UsageError
from wisardq.files import atomic, manifest, safe_read
from wisardq.loop.session import MAX_CYCLES, RobotRun, Session, resolve_world
from wisardq.loop.tally import MAX_HIT_POINTS, RunTally
from wisardq.sim.file_robot import FileRobot
from wisardq.sim.robot import SimRobot
from wisardq.sim.robot_file import load_robot

CHECKPOINT = "checkpoint.json"
FORMAT = "wisardq-checkpoint"
VERSION = 2  # 1 held the whole per-cycle trace; 2 holds the run's tally


@dataclass(frozen=True)
class RunArgs:
    """The arguments of a ``wisardq run`` that its checkpoints keep: what ``--resume`` runs again.

    ``checkpoint.json`` holds them as its ``args``, in this order (validated by ``_Args`` when read).
    """

    world: str  # the world's name or YAML path, as given
    robot: str
    preset: str | None  # as given (None: the robot's paper preset)
    cycles: int
    seed: int
    knowledge: str | None  # the knowledge file the run started from
    checkpoint_every: int | None  # None: a checkpoint is saved on a stop only
    settings: dict[str, Any] = field(default_factory=dict)  # --set and --reward, and a knowledge file's own
    trace: bool = False  # --trace: the per-cycle trace streams into trace/ (wisardq.output.trace_stream)

    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)


def save(folder: Path, session: Session, args: RunArgs, staging: Path | None = None) -> None:
    """Write a checkpoint of a single-robot session (its compiled state is synced first).

    ``staging`` is where temporary files are written (same filesystem, outside ``folder``).
    """
    run = session.robot_runs[0] if len(session.robot_runs) == 1 else None
    if run is None or run.tally is None:
        raise ValueError("checkpoints hold single-robot sessions that keep a tally")
    session.sync()
    done = session.done
    tally_name = f"tally-{done}.npz"
    manifest.record(folder, [tally_name, CHECKPOINT], staging)  # before the files: a kill between leaves them listed
    with atomic.atomic_output(folder / tally_name, staging) as tmp, open(tmp, "wb") as f:
        arrays: dict[str, Any] = run.tally.arrays()
        np.savez(f, **arrays)
    robot, agent = run.robot, run.agent
    doc = {
        "format": FORMAT,
        "version": VERSION,
        "args": args.to_dict(),
        "done": done,
        "cycles": session.cycles,
        "tally": tally_name,
        "pose": list(robot.pose),
        "state": agent.state,
        "states_before": run.states_before,
        "preset": run.preset,
        "knowledge": knowledge.to_dict(agent, robot_file=session.robot_identity),
        **({"intrinsic": agent.intrinsic.to_dict()} if agent.intrinsic is not None else {}),
        **({"sensors": robot.sensor_state()} if isinstance(robot, FileRobot) else {}),
    }
    atomic.write_text(folder / CHECKPOINT, json.dumps(doc, allow_nan=False) + "\n", staging)
    for old in folder.glob("tally-*.npz"):
        if old.name != tally_name:
            old.unlink(missing_ok=True)


def exists(folder: Path) -> bool:
    return (folder / CHECKPOINT).exists()


# -- the schema: a checkpoint is a document of its own, validated before anything runs ---------
_Int = Annotated[int, Strict()]
_Num = Annotated[float, Strict(), Field(allow_inf_nan=False)]
_Seed = Annotated[int, Strict(), Field(ge=0, le=2**64 - 1)]
_Cycles = Annotated[int, Strict(), Field(ge=1, le=MAX_CYCLES)]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, frozen=True)


class _Args(_Strict):
    """The arguments of the ``wisardq run`` that wrote the checkpoint (what ``--resume`` reruns)."""

    world: Annotated[str, Field(min_length=1, max_length=4096)]
    robot: Annotated[str, Field(min_length=1, max_length=4096)]  # a built-in robot's name or a robot file, as given
    preset: str | None
    cycles: _Cycles
    seed: _Seed
    knowledge: str | None
    checkpoint_every: Annotated[int, Strict(), Field(ge=1, le=MAX_CYCLES)] | None  # None: saved on a signal only
    settings: dict[str, Any] = {}
    trace: bool = False  # --trace: the per-cycle trace streams into trace/ (wisardq.output.trace_stream)


class _Checkpoint(_Strict):
    format: Literal["wisardq-checkpoint"]
    version: Literal[2]
    args: _Args
    done: Annotated[int, Strict(), Field(ge=0, le=MAX_CYCLES)]
    cycles: _Cycles
    tally: Annotated[str, Field(pattern=r"^tally-[0-9]{1,20}\.npz$")]  # a file beside it, nothing else
    pose: Annotated[list[_Num], Field(min_length=3, max_length=3)]
    state: _Int
    states_before: Annotated[int, Strict(), Field(ge=0)]
    preset: Annotated[str, Field(min_length=1, max_length=100)]
    knowledge: dict[str, Any]
    intrinsic: dict[str, Any] | None = None  # the intrinsic reward's odometry and place memory (rl.intrinsic)
    sensors: dict[str, Any] | None = None  # a robot file's noise generator and last reading (sim.file_robot)


def _schema_error(path: Path, exc: ValidationError) -> UsageError:
    err = exc.errors()[0]
    key = ".".join(str(p) for p in err["loc"]) or "(top level)"
    if err["type"] == "missing":
        return UsageError(f"{path}: {key}: missing (a damaged checkpoint?)")
    if err["type"] == "extra_forbidden":
        return UsageError(f"{path}: {key}: unknown key in a version-{VERSION} checkpoint")
    shown = repr(err.get("input"))
    shown = shown if len(shown) <= 60 else shown[:57] + "..."
    return UsageError(f"{path}: {key}: {err['msg'][0].lower()}{err['msg'][1:]}, got {shown}")


def _tally(folder: Path, doc: _Checkpoint, empty: RunTally, path: Path) -> RunTally:
    """The saved tally, every array's shape and type checked against this run's, and its counts against ``done``."""
    file = folder / doc.tally
    if not file.is_file():  # missing, or a FIFO, device or folder in its place
        raise UsageError(f"{path}: tally: {doc.tally} beside it is missing or not a regular file")
    limit = max(a.nbytes for a in empty.arrays().values()) + 4096  # the largest array of this run, and its header
    with open(file, "rb") as fh:
        try:
            z = np.load(fh, allow_pickle=False)
        except (OSError, ValueError, EOFError, zipfile.BadZipFile) as e:
            raise UsageError(f"{file}: not a tally file ({type(e).__name__}: {e})") from None
        if not isinstance(z, np.lib.npyio.NpzFile) or z.zip is None or set(z.files) != set(RunTally.ARRAYS):
            raise UsageError(f"{file}: expected an .npz of the arrays {', '.join(RunTally.ARRAYS)}")
        with z:
            for info in z.zip.infolist():  # declared sizes, checked before anything is decompressed
                if info.file_size > limit:
                    raise UsageError(f"{file}: {info.filename}: {info.file_size} bytes, over the {limit} bytes "
                                     "this run's arrays can need")  # fmt: skip
            try:
                saved = {f: z[f] for f in RunTally.ARRAYS}
            except (OSError, ValueError, zipfile.BadZipFile) as e:
                raise UsageError(f"{file}: damaged ({type(e).__name__}: {e})") from None
    try:
        empty.restore(saved)
    except ValueError as e:
        raise UsageError(f"{file}: {e}") from None
    t, done = empty, doc.done
    learned = done + 1 if done else 0  # learn steps so far: the first reading and one per cycle
    problems = [
        ("done", int(t.done[0]) == done, f"{done} (checkpoint.json's done)"),
        ("hits", 0 <= int(t.hits[0]) <= done, f"in [0, {done}]"),
        ("forward", 0 <= int(t.forward[0]) <= done - int(t.hits[0]), "at most the cycles that were not hits"),
        ("events", (t.events >= 0).all() and int(t.events.sum()) == learned, f"counts adding up to {learned}"),
        ("scores", (t.scores >= 0).all() and int(t.scores.sum()) <= learned, f"counts adding up to <= {learned}"),
        ("hit_meta", 0 <= int(t.hit_meta[0]) <= MAX_HIT_POINTS and int(t.hit_meta[1]) >= 1,
         f"[kept in [0, {MAX_HIT_POINTS}], stride >= 1]"),
        ("path", bool(np.isfinite(t.path).all() and np.isfinite(t.hit_xy).all()), "finite numbers"),
    ]  # fmt: skip
    for name, ok, expected in problems:
        if not ok:
            raise UsageError(f"{file}: {name}: expected {expected}, got {saved[name].tolist()!r:.60}")
    return t


def _document(folder: Path) -> tuple[Path, _Checkpoint]:
    """``checkpoint.json`` read as untrusted input: its schema and its own consistency."""
    path = folder / CHECKPOINT
    if not path.exists():
        raise UsageError(f"--resume {folder}: no {CHECKPOINT} there (was the run started with --checkpoint-every?)")
    raw = safe_read.load_json(path, limit=safe_read.MAX_CHECKPOINT_BYTES, kind="checkpoint")
    if not isinstance(raw, dict):
        raise UsageError(f"{path}: expected a JSON object at the top level")
    version = raw.get("version")
    if raw.get("format") != FORMAT or type(version) is not int or version != VERSION:  # not true, not 2.0
        if raw.get("format") == FORMAT and type(version) is int and version == 1:
            raise UsageError(f"{path}: a version-1 checkpoint (it holds the whole trace); this wisardq resumes "
                             f"version {VERSION}: finish the run with the wisardq that started it")
        raise UsageError(f"{path}: not a version-{VERSION} wisardq checkpoint (format/version)")
    try:
        doc = _Checkpoint.model_validate(raw)
    except ValidationError as e:
        raise _schema_error(path, e) from None
    if doc.done > doc.cycles:
        raise UsageError(f"{path}: done: expected at most cycles ({doc.cycles}), got {doc.done}")
    if doc.cycles != doc.args.cycles:
        raise UsageError(f"{path}: cycles: {doc.cycles} differs from args.cycles {doc.args.cycles}")
    if doc.tally != f"tally-{doc.done}.npz":
        raise UsageError(f"{path}: tally: expected 'tally-{doc.done}.npz' (the tally of the {doc.done} cycles done)")
    return path, doc


def load(folder: Path) -> tuple[Session, RunArgs]:
    """Rebuild the session saved in ``folder``; returns it with the run's arguments.

    Everything is validated before any compiled code sees it: the schema, then every index the
    kernels use (the loop's state, the start-of-run state count, the pose) against the knowledge
    the checkpoint carries and the world it names. Any problem: :class:`UsageError` naming the file
    and the key.
    """
    path, doc = _document(folder)
    agent = knowledge.from_dict(doc.knowledge, f"{path}: knowledge")
    robot_def = load_robot(doc.args.robot)  # a robot file that no longer loads: RobotFileError, naming it
    kind = robot_def.builtin_kind or FILE_ROBOT
    if agent.config.robot != kind:
        raise UsageError(f"{path}: knowledge.robot: {agent.config.robot!r}, but args.robot is {doc.args.robot!r}")
    knowledge.check_robot(f"{path}: knowledge", knowledge.robot_identity(doc.knowledge, f"{path}: knowledge"),
                          agent.config.robot, robot_def.identity, kind)  # fmt: skip
    k = agent.n_states
    # the loop's state indexes the Q-table and AutoWiSARD's classes in the kernels: -1 (no reading yet)
    # only before the first cycle, else one of the carried knowledge's states
    lowest = -1 if doc.done == 0 else 0
    if not lowest <= doc.state < k:
        raise UsageError(f"{path}: state: expected an integer in [{lowest}, {k - 1}] (the carried knowledge has "
                         f"{k} states), got {doc.state}")  # fmt: skip
    if doc.states_before > k:
        raise UsageError(f"{path}: states_before: expected at most {k} (the states of the carried knowledge), "
                         f"got {doc.states_before}")  # fmt: skip
    world = resolve_world(doc.args.world)
    x, y, heading = doc.pose
    if not (0.0 <= x <= world.width and 0.0 <= y <= world.height):
        raise UsageError(f"{path}: pose: expected a point inside world {world.name} "
                         f"({world.width} x {world.height} m), got {doc.pose}")  # fmt: skip
    robot: SimRobot | FileRobot
    try:
        setting = check_mapping(doc.args.settings, kind)  # wisardq run --set
        if kind == FILE_ROBOT:
            robot = FileRobot(world, robot_def, pose=(x, y, heading))
        else:
            robot = SimRobot(world, kind, pose=(x, y, heading),
                             **{**robot_def.body(), **robot_params(setting, doc.preset)})  # fmt: skip
    except (ValueError, TypeError) as e:
        raise UsageError(f"{path}: args.settings / pose: {e}") from None
    if isinstance(robot, FileRobot) != (doc.sensors is not None):
        raise UsageError(f"{path}: sensors: expected exactly for a robot file on the general sensor model")
    if isinstance(robot, FileRobot) and doc.sensors is not None:
        try:
            robot.load_sensor_state(doc.sensors, f"{path}: sensors")
        except ValueError as e:
            raise UsageError(str(e)) from None
    tally = _tally(folder, doc, RunTally.for_run(doc.cycles, world, robot.radius_m, agent.max_score),
                   path)  # fmt: skip
    if (doc.intrinsic is None) != (agent.intrinsic is None):
        raise UsageError(f"{path}: intrinsic: expected exactly when the knowledge has \"reward\": \"intrinsic\"")
    if agent.intrinsic is not None:
        try:
            agent.intrinsic.load(doc.intrinsic, str(path))
        except ValueError as e:
            raise UsageError(str(e)) from None
    agent.state = doc.state
    session = Session(world, [RobotRun(robot, agent, doc.preset, doc.args.seed, doc.states_before, tally=tally)],
                      doc.cycles, doc.done, robot_def)  # fmt: skip
    return session, RunArgs(**doc.args.model_dump())


def clear(folder: Path) -> None:
    """Remove the checkpoint files once the run's results are written.

    The tally goes first and ``checkpoint.json`` last: a kill in between leaves a checkpoint without
    its tally (:func:`cleared_in_part`), never a finished folder with a stray tally nothing removes.
    """
    for f in folder.glob("tally-*.npz"):
        f.unlink(missing_ok=True)
    (folder / CHECKPOINT).unlink(missing_ok=True)


def cleared_in_part(folder: Path) -> bool:
    """Whether :func:`clear` began in ``folder`` and was cut short: a sound checkpoint is there, no tally is.

    A damaged ``checkpoint.json`` is a :class:`UsageError`, as :func:`load` would raise.
    """
    if not exists(folder) or any(folder.glob("tally-*.npz")):
        return False
    _document(folder)
    return True
