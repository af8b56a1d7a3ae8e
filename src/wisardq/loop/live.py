"""A run that advances one cycle at a time and says what to draw: the model of ``wisardq view``."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from wisardq.loop.session import DEFAULT_CYCLES, make_agent, make_body
from wisardq.robot import ACTIONS
from wisardq.sim.render import Frame
from wisardq.sim.robot_file import RobotDef
from wisardq.sim.world import World

TRAIL = 2_000  # poses kept for the drawn trail


class LiveRun:
    """The step-by-step Figure 7 loop with everything a viewer shows about it."""

    def __init__(
        self,
        world: World,
        robot_kind: str,
        seed: int,
        *,
        preset_name: str | None = None,
        knowledge_in: str | Path | None = None,
        cycles: int | None = None,
        robot_def: RobotDef | None = None,
    ) -> None:
        """``robot_def``: the robot file (None: the paper's built-in ``robot_kind``)."""
        self.world = world
        self.robot_def = robot_def
        self.agent, self.preset = make_agent(robot_kind, preset_name, seed, knowledge_in, None, robot_def)
        # the file's body under the preset's (nav: beams), or a robot file's own on the general sensor model
        self.robot = make_body(world, robot_kind, seed, None, self.preset, robot_def)
        self.cycles = cycles if cycles is not None else DEFAULT_CYCLES[robot_kind]
        self.agent.state = -1
        self.bits = self.agent.encode(self.robot.sense())
        self.agent.start(self.bits)
        self.done = 0
        self.hits = 0
        self.trail = [self.robot.pose[:2]]
        self.hit_points: list[tuple[float, float]] = []
        self.last_action: int | None = None
        self.last_event = "created"

    def step(self) -> Frame | None:
        """One cycle, then the frame to draw; None once ``cycles`` cycles are done."""
        if self.done >= self.cycles:
            return None
        c = self.agent.cycle(self.robot)
        self.bits = self.agent.encode(self.robot.sense())
        self.done += 1
        self.last_action = c.action
        self.last_event = c.event
        if c.hit:
            self.hits += 1
            self.hit_points.append(self.robot.pose[:2])
        self.trail.append(self.robot.pose[:2])
        del self.trail[:-TRAIL]
        return self.frame()

    def autowisard_line(self) -> str:
        aw = self.agent.autowisard
        c = aw.config
        score = "-" if aw.last_score < 0 else f"{aw.last_score}/{c.rams}"
        return (f"score {score} (window {c.w_min_count}/{c.w_max_count}) {self.last_event}, "
                f"class holds {aw.class_count(self.agent.state)}")  # fmt: skip

    def frame(self) -> Frame:
        s = self.agent.state
        q = self.agent.q.table[s]
        overlay = {
            "cycle": f"{self.done} / {self.cycles}",
            "state": f"{s} of {self.agent.n_states}",
            "action": ACTIONS[self.last_action] if self.last_action is not None else "-",
            "Q": "  ".join(f"{name} {v:+.2f}" for name, v in zip(ACTIONS, q, strict=True)),
            "hits": str(self.hits),
            # How AutoWiSARD answered the last reading (issue 13): the winning score against the window,
            # what it did, and how many patterns the state's class holds.
            "AutoWiSARD": self.autowisard_line(),
        }
        return Frame(
            pose=self.robot.pose,
            radius=self.robot.radius_m,
            rays=self.robot.ray_segments(),
            trail=np.array(self.trail),
            hits=np.array(self.hit_points).reshape(-1, 2),
            overlay=overlay,
            pattern_bits=self.bits if self.robot_def is None else self.robot_def.pattern_grid(self.bits),
        )
