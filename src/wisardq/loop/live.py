"""A run that advances one cycle at a time and says what to draw: the model of ``wisardq view``."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from wisardq.loop.session import DEFAULT_CYCLES, begin_run, load_learned, make_agent, make_body
from wisardq.robot import ACTIONS, EV3Reading, PatternReading, Reading
from wisardq.sim.render import Frame
from wisardq.sim.robot_file import RobotDef
from wisardq.sim.world import World
from wisardq.wnn.autowisard import AutoWiSARD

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
        other_robot: bool = False,
    ) -> None:
        """``robot_def``: the robot file (None: the paper's built-in ``robot_kind``); ``other_robot``: the knowledge
        may be of another robot that the agent can read (:func:`wisardq.knowledge.check_learned_on`)."""
        self.world = world
        self.robot_def = robot_def
        on_file_model = robot_def is not None and robot_def.builtin_kind is None  # the general sensor model
        if knowledge_in is None or on_file_model:
            self.agent, self.preset = make_agent(robot_kind, preset_name, seed, knowledge_in, None, robot_def,
                                                 other_robot)  # fmt: skip
            # the file's body under the preset's (nav: beams), or a robot file's own on the general sensor model
            self.robot = make_body(world, robot_kind, seed, None, self.preset, robot_def)
        else:  # the body the knowledge was learned with, as wisardq run --knowledge gives it
            make_agent(robot_kind, preset_name, seed, None, None, robot_def)  # the same refusals of a wrong --preset
            learned = load_learned(knowledge_in, robot_kind, preset_name, robot_def, other_robot)
            self.agent, self.preset = learned.agent, learned.preset
            self.robot = make_body(world, robot_kind, seed, learned.robot_params, None, robot_def)
        self.cycles = cycles if cycles is not None else DEFAULT_CYCLES[robot_kind]
        begin_run(self.agent)  # e.g. a SARSA agent from a knowledge file drops the action it had chosen
        self.reading: Reading = self.robot.sense()
        self.bits = self.agent.encode(self.reading)
        self.agent.start(self.bits)
        self.done = 0
        self.hits = 0
        self.trail = [self.robot.pose[:2]]
        self.hit_points: list[tuple[float, float]] = []
        self.last_action: int | None = None
        self.last_event = "created"
        self.last_hit = False
        self.last_reward = 0.0

    def step(self) -> Frame | None:
        """One cycle, then the frame to draw; None once ``cycles`` cycles are done."""
        if self.done >= self.cycles:
            return None
        c = self.agent.cycle(self.robot)
        self.reading = self.robot.sense()
        self.bits = self.agent.encode(self.reading)
        self.done += 1
        self.last_action = c.action
        self.last_event = c.event
        self.last_hit, self.last_reward = c.hit, c.reward
        if c.hit:
            self.hits += 1
            self.hit_points.append(self.robot.pose[:2])
        self.trail.append(self.robot.pose[:2])
        del self.trail[:-TRAIL]
        return self.frame()

    @property
    def readings(self) -> np.ndarray:
        """The last reading's raw values: 13 ranges (m), the ev3's [distance_cm, touch_left, touch_right], or a
        robot file's sensor values."""
        r = self.reading
        if isinstance(r, EV3Reading):
            return np.array([r.distance_cm, float(r.touch_left), float(r.touch_right)])
        if isinstance(r, PatternReading):  # a robot file's sensors, in its order
            return np.asarray(r.values, dtype=np.float64)
        return np.asarray(r.ranges, dtype=np.float64)

    def autowisard_line(self) -> str:
        if not isinstance(self.agent.states, AutoWiSARD):  # another state maker: its score in matched bits
            return self.maker_line()
        aw = self.agent.autowisard
        c = aw.config
        score = "-" if aw.last_score < 0 else f"{aw.last_score}/{c.rams}"
        return (f"score {score} (window {c.w_min_count}/{c.w_max_count}) {self.last_event}, "
                f"class holds {aw.class_count(self.agent.state)}")  # fmt: skip

    def maker_line(self) -> str:
        """How a state maker other than AutoWiSARD answered the last reading: bits matched, what it did, its count."""
        m = self.agent.states
        score = "-" if m.last_score < 0 else f"{m.last_score}/{self.agent.max_score} bits"
        return f"score {score} {self.last_event}, state holds {m.class_count(self.agent.state)}"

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
            # what it did, and how many patterns the state's class holds (another state maker: under its name).
            ("AutoWiSARD" if isinstance(self.agent.states, AutoWiSARD) else self.agent.config.state_maker):
                self.autowisard_line(),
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
