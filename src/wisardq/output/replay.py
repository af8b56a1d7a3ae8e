"""A run's ``--trace`` played back: ``wisardq replay DIR`` (a live window) or ``--record FILE``.

The run folder's ``metrics.json`` says which world, robot body and encoder the run had; the trace
files (:mod:`wisardq.output.trace_stream`) give every cycle's pose, action, hit, reward, state and
readings (older traces without readings get them from the poses: sensing depends on the pose alone).
The trace holds no Q-values: for a run of the plain Q-learner from scratch they are rebuilt exactly
by applying its update (:func:`wisardq.rl.qlearning.update`, the one the run used) to the trace's
states, actions and rewards; otherwise they are not shown. Files are read one at a time, so memory
stays bounded whatever the length of the trace.
"""

from __future__ import annotations

import json
from collections import deque
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from wisardq.errors import UsageError
from wisardq.loop.session import resolve_world
from wisardq.output import trace_stream
from wisardq.output.record import Recorder, RecordSpec, pattern_of
from wisardq.rl import qlearning as Q
from wisardq.robot import ACTIONS
from wisardq.sim.render import Frame
from wisardq.sim.robot import SimRobot
from wisardq.sim.world import World

TRAIL = 2_000


@dataclass
class Row:
    """One replayed cycle."""

    cycle: int
    pose: np.ndarray
    readings: np.ndarray
    state: int
    states: int
    action: int
    reward: float
    hit: bool
    hits: int
    event: int
    q: np.ndarray | None


class Replay:
    """A run folder with a trace, ready to play back."""

    def __init__(self, folder: str | Path) -> None:
        self.folder = Path(folder)
        if self.folder.name == trace_stream.FOLDER and not (self.folder / "metrics.json").exists():
            self.folder = self.folder.parent  # DIR/trace given: the run folder is its parent
        mpath = self.folder / "metrics.json"
        if not self.folder.is_dir():
            raise UsageError(f"{folder}: no such run folder")
        if not mpath.is_file():
            raise UsageError(f"{folder}: no metrics.json (expected the folder of a finished `wisardq run --trace`)")
        try:
            m: dict[str, Any] = json.loads(mpath.read_text(encoding="utf-8"))
            self.world_name, self.kind = str(m["world"]), str(m["robot"])
            config, self.cycles, self.seed = m["config"], int(m["cycles"]), int(m["seed"])
            self.preset, settings = str(m.get("preset", "-")), dict(m.get("settings", {}))
        except (ValueError, KeyError, TypeError) as e:
            raise UsageError(f"{mpath}: not the metrics.json of a wisardq run ({e})") from None
        self.files = trace_stream.files(self.folder)
        if not self.files:
            raise UsageError(f"{self.folder / trace_stream.FOLDER}: no trace files (run with --trace to replay a run)")
        if self.files[-1][1] != self.cycles:
            raise UsageError(f"{self.folder / trace_stream.FOLDER}: the trace ends at cycle {self.files[-1][1]:,}, "
                             f"the run at {self.cycles:,}")  # fmt: skip
        self.world: World = resolve_world(self.world_name)
        with np.load(self.files[0][2], allow_pickle=False) as z:
            start = z["poses"][0]
        self.start = np.array(start, dtype=np.float64)  # the pose before cycle 1
        try:
            self.robot = SimRobot(self.world, self.kind, pose=(float(start[0]), float(start[1]), float(start[2])),
                                  **config["sim"])  # fmt: skip
            self.threshold = float(config["encoder"]["threshold"])
            q = config["qlearning"]
            self.alpha, self.gamma, self.max_states = float(q["alpha"]), float(q["gamma"]), int(q["max_states"])
        except (ValueError, KeyError, TypeError) as e:
            raise UsageError(f"{mpath}: config: {e}") from None
        fresh = int(m.get("new_states", -1)) == int(m.get("states", -2))  # no state came from a knowledge file
        self.rebuilds_q = fresh and settings.get("learner", "q") == "q"
        self.title = f"{self.world_name}, {self.kind}, {self.preset}, seed {self.seed} (replay)"

    def rows(self) -> Iterator[tuple[Row, np.ndarray | None]]:
        """Every cycle in order, with the hit position (x, y) when the cycle was a hit."""
        table = np.zeros((self.max_states, len(ACTIONS))) if self.rebuilds_q else None
        hits, last_state = 0, -1
        for first, end, path in self.files:
            with np.load(path, allow_pickle=False) as z:
                rec = {k: z[k] for k in z.files}
            lead = 1 if first == 0 else 0  # the first file starts with the reading before cycle 1
            readings = rec.get(trace_stream.READINGS)
            if readings is None:
                readings = self.robot.sense_at(rec["poses"])
            states_before = int(rec["states"][0]) if first == 0 else last_state
            for i in range(end - first):
                r = i + lead
                s_before = states_before if i == 0 else int(rec["states"][r - 1])
                s1 = int(rec["states"][r])
                a, reward, hit = int(rec["actions"][i]), float(rec["rewards"][i]), bool(rec["hits"][i])
                if table is not None:
                    Q.update(table, s_before, a, reward, s1, self.alpha, self.gamma)
                hits += hit
                pose = rec["poses"][r]
                yield (Row(first + i + 1, pose, readings[r], s1, int(rec["n_classes"][r]), a, reward, hit, hits,
                           int(rec["events"][r]), None if table is None else table[s1].copy()),
                       pose[:2] if hit else None)  # fmt: skip
            last_state = int(rec["states"][-1])

    def record(self, spec: RecordSpec) -> int:
        """Write the replay into ``spec.path``; the frames written."""
        spec.check()
        recorder = Recorder(spec, self.world, self.robot, self.threshold, self.cycles, self.title)
        with recorder:
            recorder.add_path(self.start[None, :])  # the path starts where the run's did, before cycle 1
            for row, hit_xy in self.rows():
                recorder.add_path(row.pose[None, :], None if hit_xy is None else hit_xy[None, :])
                recorder.hits = row.hits
                if recorder.due(row.cycle):
                    recorder.frame(recorder.moment(row.cycle, row.pose, state=row.state, states=row.states,
                                                   action=row.action, reward=row.reward, hit=row.hit, hits=row.hits,
                                                   event=row.event, q=row.q, readings=row.readings))  # fmt: skip
        return recorder.frames

    def frames(self) -> Iterator[Frame]:
        """A :class:`~wisardq.sim.render.Frame` per cycle, for the live window."""
        trail: deque[tuple[float, float]] = deque([(float(self.start[0]), float(self.start[1]))], maxlen=TRAIL)
        marks: deque[tuple[float, float]] = deque(maxlen=TRAIL)
        for row, hit_xy in self.rows():
            trail.append((float(row.pose[0]), float(row.pose[1])))
            if hit_xy is not None:
                marks.append((float(hit_xy[0]), float(hit_xy[1])))
            q = "-" if row.q is None else "  ".join(f"{n} {v:+.2f}" for n, v in zip(ACTIONS, row.q, strict=True))
            overlay = {"cycle": f"{row.cycle} / {self.cycles} (replay)", "state": f"{row.state} of {row.states}",
                       "action": ACTIONS[row.action], "Q": q, "hits": str(row.hits)}  # fmt: skip
            yield Frame(pose=(float(row.pose[0]), float(row.pose[1]), float(row.pose[2])), radius=self.robot.radius_m,
                        rays=self.robot.ray_segments(row.pose), trail=np.array(trail),
                        hits=np.array(marks).reshape(-1, 2), overlay=overlay,
                        pattern_bits=pattern_of(self.kind, self.threshold, row.readings))  # fmt: skip
