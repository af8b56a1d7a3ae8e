"""Every pairing, cycle by cycle: :class:`~wisardq.agent.SelfLearningAgent.cycle` on simulated robots (issue 16).

The fused rollout (:mod:`wisardq.loop.rollout`) compiles the paper's pairing - AutoWiSARD (or
ClusWiSARD) with Q-learning - into one loop. The other state makers and learners run here, through
the step-by-step agent, and give the same records (:class:`~wisardq.loop.rollout.BatchTrace`), so
the runner, the tallies, checkpoints and sweeps do not care which path ran. For a fused pairing
both paths give the same run bit for bit (tests/sim/test_stepwise.py).
"""

from __future__ import annotations

from wisardq.agent import EVENT_CODES, SelfLearningAgent
from wisardq.loop.rollout import BatchTrace
from wisardq.sim.file_robot import FileRobot
from wisardq.sim.robot import SimRobot


def run_stepwise(agents: list[SelfLearningAgent], robots: list[SimRobot | FileRobot], cycles: int) -> BatchTrace:
    """Advance each robot ``cycles`` cycles with its agent; the records :func:`~wisardq.loop.rollout.run_batch`
    keeps."""
    out = BatchTrace.empty(len(agents), cycles)
    for b, (agent, robot) in enumerate(zip(agents, robots, strict=True)):
        event = -1
        if agent.state < 0:
            _, name = agent.start(agent.encode(robot.sense()))
            event = EVENT_CODES[name]
        _record(out, b, 0, agent, robot, event, event >= 0)
        for i in range(cycles):
            c = agent.cycle(robot)
            out.actions[b, i] = c.action
            out.hits[b, i] = c.hit
            out.rewards[b, i] = c.reward
            _record(out, b, i + 1, agent, robot, EVENT_CODES[c.event], True)
    return out


def _record(out: BatchTrace, b: int, row: int, agent: SelfLearningAgent, robot: SimRobot | FileRobot, event: int,
            learned: bool) -> None:  # fmt: skip
    out.states[b, row] = agent.state
    out.events[b, row] = event
    out.n_classes[b, row] = agent.n_states
    out.poses[b, row] = robot.pose_array
    out.scores[b, row] = agent.states.last_score if learned else -1
