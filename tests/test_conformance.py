"""wisardq replays every conformance vector exactly (the contract the brick controllers share)."""

import json
from pathlib import Path

import numpy as np
import pytest

from wisardq import knowledge
from wisardq.agent import SelfLearningAgent
from wisardq.config.presets import AgentConfig, EncoderConfig
from wisardq.encoding import encode_ev3, encode_sonar13
from wisardq.rl.qlearning import QConfig
from wisardq.rl.rewards import RewardTable
from wisardq.rng import SplitMix64, derive_seed, state_to_hex
from wisardq.wnn.autowisard import AutoWiSARDConfig
from wisardq.wnn.mapping import make_mapping

DIR = Path(__file__).resolve().parents[1] / "conformance"
AGENT_VECTORS = sorted(DIR.glob("agent-*.json"))


def load(name):
    return json.loads((DIR / name).read_text())


def test_there_are_vectors():
    assert len(AGENT_VECTORS) >= 4


@pytest.mark.parametrize("case", load("rng.json")["cases"], ids=lambda c: str(c["seed"]))
def test_rng(case):
    g = SplitMix64(case["seed"])
    assert [state_to_hex(g.next_u64()) for _ in range(8)] == case["next_u64"]
    assert [g.random() for _ in range(8)] == case["then_random"]
    for k, values in case["then_below"].items():
        assert [g.below(int(k)) for _ in range(8)] == values
    assert g.permutation(30).tolist() == case["then_permutation_30"]
    assert state_to_hex(g.get_state()) == case["final_state"]
    assert {s: state_to_hex(derive_seed(case["seed"], int(s))) for s in case["derive_seed"]} == case["derive_seed"]


@pytest.mark.parametrize("case", load("mapping.json")["cases"], ids=lambda c: f"{c['input_bits']}-{c['tuple_size']}")
def test_mapping(case):
    g = SplitMix64(derive_seed(case["seed"], 1))
    assert make_mapping(case["input_bits"], case["tuple_size"], g).tolist() == case["mapping"]


def test_encoding():
    data = load("encoding.json")
    for c in data["sonar13"]:
        assert "".join(map(str, encode_sonar13(np.array(c["ranges"]), c["threshold"]))) == c["bits"]
    for c in data["ev3"]:
        assert "".join(map(str, encode_ev3(c["distance_cm"], c["touch_left"], c["touch_right"]))) == c["bits"]


def config_from(d):
    aw = {k: v for k, v in d["autowisard"].items() if k not in ("rams", "w_min_count", "w_max_count")}
    return AgentConfig(
        robot=d["robot"],
        encoder=EncoderConfig(**d["encoder"]),
        autowisard=AutoWiSARDConfig(**aw),
        qlearning=QConfig(**d["qlearning"]),
        rewards=RewardTable(**d["rewards"]),
    )


@pytest.mark.parametrize("path", AGENT_VECTORS, ids=lambda p: p.stem)
def test_agent(path):
    v = json.loads(path.read_text())
    cfg = config_from(v["config"]).with_seed(v["seed"])
    agent = SelfLearningAgent(cfg)
    if "patterns" in v["input"]:
        patterns = [np.array([int(ch) for ch in p], dtype=np.uint8) for p in v["input"]["patterns"]]
    else:
        patterns = [encode_ev3(d, left, right, cfg.encoder.threshold) for d, left, right in v["input"]["readings"]]
    assert list(agent.start(patterns[0])) == v["expected"]["start"]
    epsilons = v["expected"].get("epsilon")  # vectors with an epsilon schedule (README §5)
    assert (epsilons is not None) == cfg.qlearning.scheduled
    for i, expected in enumerate(v["expected"]["cycles"]):
        s = agent.state
        if epsilons is not None:
            assert agent.q.epsilon == epsilons[i], f"cycle {i} epsilon"
        a = agent.act()
        r, s1, ev = agent.feedback(a, bool(v["hits"][i]), patterns[i + 1])
        assert [s, a, r, s1, ev] == expected, f"cycle {i}"
    k = knowledge.to_dict(agent)
    for section in ("autowisard", "qlearning", "rng"):
        assert k[section] == v["expected"]["knowledge"][section], section


def test_a_vector_crosses_the_end_of_an_epsilon_schedule():
    v = load("agent-nav-ev3-readings.json")
    q = v["config"]["qlearning"]
    eps = v["expected"]["epsilon"]
    n = q["epsilon_cycles"]
    assert 0 < n < len(eps)
    assert eps[0] == q["epsilon"] and eps[n - 1] > q["epsilon_end"] and set(eps[n:]) == {q["epsilon_end"]}
    assert v["expected"]["knowledge"]["qlearning"]["steps"] == len(eps)
