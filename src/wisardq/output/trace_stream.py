"""The per-cycle trace of a run, streamed to disk in chunks (``wisardq run --trace``).

A run folder's ``trace/`` holds ``trace-<first>-<end>.npz``: the record of cycles ``first + 1`` to
``end`` - ``actions``, ``hits``, ``rewards`` and, after each of those cycles, ``states``, ``events``,
``n_classes``, ``poses``, ``scores`` and ``readings`` (the file that starts at cycle 0 has one more row of
these first: the reading before the first cycle, as in :class:`wisardq.loop.session.Trace`).
``readings`` holds the raw sensor readings the robot took at each pose: 13 sonar ranges in metres
(sonar13), or [distance_cm, touch_left, touch_right] (ev3); they are the readings the run learned from
(sensing depends on the pose alone: :meth:`~wisardq.sim.robot.SimRobot.sense_at`). Files written before
readings were recorded lack that array; :func:`read` then leaves ``Trace.readings`` None. At most
:data:`FLUSH_CYCLES` cycles are held in memory; each file is written atomically, and a checkpoint
writes out what is held, so a resumed run continues the files exactly where its checkpoint was and
removes any written after it. :func:`read` puts the files back together.
"""

from __future__ import annotations

import re
import shutil
from collections.abc import Callable
from pathlib import Path

import numpy as np

from wisardq.errors import UsageError
from wisardq.files import atomic, manifest
from wisardq.loop.rollout import CYCLE_FIELDS, ROW_FIELDS, BatchTrace
from wisardq.loop.session import Trace

FOLDER = "trace"
FLUSH_CYCLES = 100_000  # ~7 MB held at most
BYTES_PER_CYCLE = 8 + 1 + 8 + 8 + 8 + 8 + 24 + 8  # what one cycle's rows take in the files, readings aside
READINGS = "readings"  # the array of raw sensor readings, one row per pose
READING_WIDTH = {"sonar13": 13, "ev3": 3}  # values in one reading
Sense = Callable[[np.ndarray], np.ndarray]  # poses (N, 3) -> readings (N, K): SimRobot.sense_at
_NAME = re.compile(r"^trace-(\d{12,})-(\d{12,})\.npz$")


def needed_bytes(cycles: int, readings: int = 13) -> int:
    """Bytes of a trace of ``cycles`` cycles with ``readings`` sensor values a reading (13 sonars, 3 for the ev3)."""
    per_cycle = BYTES_PER_CYCLE + 8 * readings
    return cycles * per_cycle + (cycles // FLUSH_CYCLES + 1) * 4096  # rows, and each file's headers


def check_room(parent: Path, cycles: int, readings: int = 13) -> None:
    """Refuse, before the run, a trace the disk cannot hold."""
    need, free = needed_bytes(cycles, readings), shutil.disk_usage(parent).free
    if need > free:
        raise UsageError(f"--trace: {cycles:,} cycles need {need / 1e9:,.1f} GB for the trace, but {parent} has "
                         f"{free / 1e9:,.1f} GB free; run fewer cycles or leave --trace out")  # fmt: skip


def files(run_folder: Path) -> list[tuple[int, int, Path]]:
    """(first, end, path) of each trace file, in cycle order."""
    found = []
    for p in (run_folder / FOLDER).glob("trace-*.npz"):
        m = _NAME.match(p.name)
        if m:
            found.append((int(m.group(1)), int(m.group(2)), p))
    return sorted(found)


class TraceWriter:
    """Collects a robot's chunks (row ``b`` of each :class:`BatchTrace`) and writes them out in files."""

    def __init__(self, run_folder: Path, staging: Path | None, done: int = 0, b: int = 0,
                 sense: Sense | None = None) -> None:  # fmt: skip
        """``sense`` gives the readings at a chunk's poses (the robot's ``sense_at``); None records none."""
        self.folder, self.staging, self.b, self.sense = run_folder / FOLDER, staging, b, sense
        self.folder.mkdir(parents=True, exist_ok=True)
        self.first = done  # the first cycle held (0-based count of cycles before it)
        fields = CYCLE_FIELDS + ROW_FIELDS + ((READINGS,) if sense is not None else ())
        self.held: dict[str, list[np.ndarray]] = {f: [] for f in fields}
        self.n = 0

    @classmethod
    def resume(cls, run_folder: Path, staging: Path | None, done: int, sense: Sense | None = None) -> TraceWriter:
        """Continue after a checkpoint at ``done`` cycles: files written after it are removed."""
        end = 0
        for first, last, p in files(run_folder):
            if first >= done:
                p.unlink()
            elif first != end or last > done:
                raise UsageError(f"{p}: expected a trace file that starts at cycle {end} and ends by {done}")
            else:
                end = last
        if end != done:
            raise UsageError(f"{run_folder / FOLDER}: the trace files end at cycle {end}, the checkpoint at {done}")
        return cls(run_folder, staging, done, sense=sense)

    def add(self, out: BatchTrace, done: int, n: int) -> None:
        """Take the next ``n`` cycles (those after ``done``) of a chunk."""
        b, start = self.b, 0 if done == 0 else 1  # row 0 of a later chunk repeats the previous chunk's last row
        for f in CYCLE_FIELDS:
            self.held[f].append(getattr(out, f)[b, :n].copy())
        for f in ROW_FIELDS:
            self.held[f].append(getattr(out, f)[b, start : n + 1].copy())
        if self.sense is not None:
            self.held[READINGS].append(self.sense(out.poses[b, start : n + 1]))
        self.n += n
        if self.n >= FLUSH_CYCLES:
            self.flush()

    def flush(self) -> None:
        """Write what is held as one file (a checkpoint calls this, so files end where checkpoints are)."""
        if self.n == 0:
            return
        end = self.first + self.n
        arrays = {f: np.concatenate(self.held[f]) for f in self.held}
        target = self.folder / f"trace-{self.first:012d}-{end:012d}.npz"
        manifest.record(self.folder.parent, [f"{FOLDER}/", f"{FOLDER}/{target.name}"], self.staging)
        with atomic.atomic_output(target, self.staging) as tmp, open(tmp, "wb") as fh:
            np.savez(fh, **arrays)  # type: ignore[arg-type]
        self.first, self.n = end, 0
        self.held = {f: [] for f in self.held}


def read(run_folder: Path) -> Trace:
    """The whole trace of a run folder's files (for analysis: this is as large as the run)."""
    parts = files(run_folder)
    if not parts:
        raise UsageError(f"{run_folder / FOLDER}: no trace files (was the run started with --trace?)")
    cycles = parts[-1][1]
    t = Trace.empty(cycles)
    for first, end, p in parts:
        with np.load(p, allow_pickle=False) as z:
            for f in CYCLE_FIELDS:
                getattr(t, f)[first:end] = z[f]
            lo = 0 if first == 0 else first + 1
            for f in ROW_FIELDS:
                getattr(t, f)[lo : end + 1] = z[f]
            if READINGS in z.files:
                if t.readings is None:
                    t.readings = np.zeros((cycles + 1, z[READINGS].shape[1]))
                t.readings[lo : end + 1] = z[READINGS]
    return t
