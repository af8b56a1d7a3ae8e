"""Crash-safe runs: a single-robot :class:`~wisardq.runner.Session` saved and resumed exactly.

A checkpoint is two files in the run folder, each written atomically (temp file, fsync, rename):

* ``trace-<done>.npz`` - the per-cycle record of the first ``done`` cycles (plain arrays,
  loaded with ``allow_pickle=False``);
* ``checkpoint.json`` - the run's arguments, ``done``, the robot's pose, the loop's current state,
  the states known before the run, and the full knowledge (:mod:`wisardq.knowledge`), naming the
  trace file it belongs to.

The trace file is written before the checkpoint that names it and the previous one is removed
only after, so a kill at any moment leaves a consistent pair. Resuming rebuilds the session and
continues; since chunking never changes a rollout, the finished run is identical to an
uninterrupted one.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from wisardq import atomic, knowledge
from wisardq.errors import UsageError
from wisardq.knowledge import KnowledgeError
from wisardq.runner import Session, Trace, resolve_world
from wisardq.settings import check_mapping, robot_params
from wisardq.sim.robot import SimRobot

CHECKPOINT = "checkpoint.json"
FORMAT = "wisardq-checkpoint"
VERSION = 1
TRACE_FIELDS = ("states", "events", "n_classes", "actions", "hits", "rewards", "poses", "scores")


def save(folder: Path, session: Session, args: dict[str, Any], staging: Path | None = None) -> None:
    """Write a checkpoint of a single-robot session (its compiled state is synced first).

    ``staging`` is where temporary files are written (same filesystem, outside ``folder``).
    """
    if len(session.agents) != 1:
        raise ValueError("checkpoints hold single-robot sessions")
    session.sync()
    done, t = session.done, session.traces[0]
    trace_name = f"trace-{done}.npz"
    arrays = {f: getattr(t, f)[: done + 1 if f in ("states", "events", "n_classes", "poses", "scores") else done]
              for f in TRACE_FIELDS}  # fmt: skip
    with atomic.atomic_output(folder / trace_name, staging) as tmp, open(tmp, "wb") as f:
        np.savez(f, **arrays)
    robot, agent = session.robots[0], session.agents[0]
    doc = {
        "format": FORMAT,
        "version": VERSION,
        "args": args,
        "done": done,
        "cycles": session.cycles,
        "trace": trace_name,
        "pose": list(robot.pose),
        "state": agent.state,
        "states_before": session.states_before[0],
        "preset": session.presets[0],
        "knowledge": knowledge.to_dict(agent),
    }
    atomic.write_text(folder / CHECKPOINT, json.dumps(doc, allow_nan=False) + "\n", staging)
    for old in folder.glob("trace-*.npz"):
        if old.name != trace_name:
            old.unlink(missing_ok=True)


def exists(folder: Path) -> bool:
    return (folder / CHECKPOINT).exists()


def load(folder: Path) -> tuple[Session, dict[str, Any]]:
    """Rebuild the session saved in ``folder``; returns it with the run's arguments."""
    path = folder / CHECKPOINT
    if not path.exists():
        raise UsageError(f"--resume {folder}: no {CHECKPOINT} there (was the run started with --checkpoint-every?)")
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
        if doc.get("format") != FORMAT or doc.get("version") != VERSION:
            raise UsageError(f"{path}: not a version-{VERSION} wisardq checkpoint")
        args, done, cycles = doc["args"], int(doc["done"]), int(doc["cycles"])
        agent = knowledge.from_dict(doc["knowledge"], f"{path}: knowledge")
        world = resolve_world(args["world"])
        setting = check_mapping(args.get("settings") or {}, args["robot"])  # wisardq run --set
        robot = SimRobot(world, args["robot"], pose=tuple(doc["pose"]), **robot_params(setting, doc.get("preset")))
        with np.load(folder / doc["trace"], allow_pickle=False) as z:
            saved = {f: z[f] for f in TRACE_FIELDS}
    except (KeyError, TypeError, ValueError, OSError) as e:
        if isinstance(e, UsageError | KnowledgeError):
            raise
        raise UsageError(f"{path}: damaged checkpoint ({type(e).__name__}: {e})") from None
    agent.state = int(doc["state"])
    trace = Trace.empty(cycles)
    for f in TRACE_FIELDS:
        getattr(trace, f)[: saved[f].shape[0]] = saved[f]
    session = Session(world, [robot], [agent], [doc["preset"]], [int(args["seed"])], [int(doc["states_before"])],
                      [trace], cycles, done)  # fmt: skip
    return session, args


def clear(folder: Path) -> None:
    """Remove the checkpoint files once the run's results are written."""
    (folder / CHECKPOINT).unlink(missing_ok=True)
    for f in folder.glob("trace-*.npz"):
        f.unlink(missing_ok=True)
