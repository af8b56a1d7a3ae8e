"""Pairings the bricks do not run: ``brick-pairing-refusals.json`` (conformance/README.md §11).

wisardq writes knowledge files for pairings beyond the paper's (issue 16): the intrinsic reward
(``reward``), another state maker (``state_maker``) or another learner (``learner``). The brick
controllers (brick/ev3dev, brick/lejos) run the paper's pairing alone, AutoWiSARD with one-step
Q-learning and the reward table, so each must refuse such a file at load: exit code 2 and a message
naming ``key`` and what the brick runs. wisardq itself loads every one of these files. Written by
generate.py.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

from knowledge_refusals import render  # beside this file (conformance/ is not a package)

from wisardq import knowledge
from wisardq.agent import SelfLearningAgent
from wisardq.config.presets import AgentConfig, preset
from wisardq.encoding import encode_ev3

# (name, the pairing, the key a brick must name): each a nav-ev3 agent changed in one setting
CASES: list[tuple[str, str, dict[str, Any], str]] = [
    ("reward-intrinsic", '"reward": "intrinsic"', {"reward": "intrinsic"}, "reward"),
    ("state-maker-cluswisard", '"state_maker": "cluswisard"', {"state_maker": "cluswisard"}, "state_maker"),
    ("state-maker-leader", '"state_maker": "leader"', {"state_maker": "leader"}, "state_maker"),
    ("state-maker-kmeans", '"state_maker": "kmeans"', {"state_maker": "kmeans"}, "state_maker"),
    ("learner-sarsa", '"learner": "sarsa"', {"learner": "sarsa"}, "learner"),
    ("learner-dyna-q", '"learner": "dyna-q"', {"learner": "dyna-q"}, "learner"),
]


def learned(cfg: AgentConfig) -> SelfLearningAgent:
    """The agent after five cycles of EV3 readings (those of knowledge_refusals.base_agent), with odometry."""
    agent = SelfLearningAgent(cfg.with_seed(3))
    readings = [(255.0, False, False), (12.0, False, False), (40.0, True, False), (8.0, False, True),
                (255.0, False, False), (15.0, True, True)]  # fmt: skip
    agent.start(encode_ev3(*readings[0], agent.config.encoder.threshold))
    for i in range(1, len(readings)):
        a = agent.act()
        hit = i % 3 == 0
        moved = 0.0 if hit or a != 0 else 0.1
        agent.feedback(a, hit, encode_ev3(*readings[i], agent.config.encoder.threshold), moved, 0.0 if a == 0 else 45.0)
    return agent


def pairing_vectors() -> dict[str, Any]:
    cases = []
    for name, pairing, change, key in CASES:
        agent = learned(replace(preset("nav-ev3"), **change))
        doc = knowledge.to_dict(agent, preset="nav-ev3", settings={})
        assert key in doc, (name, key)  # the key is what wisardq writes for this pairing
        cases.append({"name": name, "pairing": pairing, "key": key, "text": render(doc)})
    return {
        "description": "knowledge files wisardq writes (and loads) for pairings beyond the paper's; the brick "
        "controllers run the paper's pairing alone (AutoWiSARD, one-step Q-learning, the reward table) and must "
        "refuse each with exit code 2 and a message naming key (conformance/README.md §11)",
        "cases": cases,
    }
