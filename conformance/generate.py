"""Write the conformance vectors in this folder from wisardq's reference implementation.

    .venv/bin/python conformance/generate.py          # rewrite the vectors
    .venv/bin/python conformance/generate.py --check  # exit 1 if a vector would change

The vectors are the contract every implementation (wisardq, brick/ev3dev, brick/lejos) must
reproduce bit for bit; see README.md beside this file. Regenerate them only on a deliberate,
versioned change of the algorithm, never to make a failing test pass.
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from wisardq import knowledge
from wisardq.agent import SelfLearningAgent
from wisardq.config.presets import AgentConfig, preset
from wisardq.encoding import encode_ev3, encode_sonar13
from wisardq.rl.qlearning import QConfig
from wisardq.rng import SplitMix64, derive_seed, state_to_hex
from wisardq.wnn.autowisard import AutoWiSARDConfig
from wisardq.wnn.mapping import make_mapping

sys.path.insert(0, str(Path(__file__).resolve().parent))
from brick_pairings import pairing_vectors  # beside this file (conformance/ is not a package)
from knowledge_refusals import refusal_vectors

HERE = Path(__file__).resolve().parent
SEEDS = [0, 1, 42, 2**63 + 5, 2**64 - 1]


def bits_str(bits: np.ndarray) -> str:
    return "".join(str(int(b)) for b in bits)


def rng_vectors() -> dict[str, Any]:
    cases = []
    for seed in SEEDS:
        g = SplitMix64(seed)
        u64 = [state_to_hex(g.next_u64()) for _ in range(8)]
        floats = [g.random() for _ in range(8)]
        below = {str(k): [g.below(k) for _ in range(8)] for k in (1, 2, 3, 10, 1000, 2**40 + 7)}
        perm = g.permutation(30).tolist()
        cases.append(
            {
                "seed": seed,
                "next_u64": u64,
                "then_random": floats,
                "then_below": below,
                "then_permutation_30": perm,
                "final_state": state_to_hex(g.get_state()),
                "derive_seed": {str(s): state_to_hex(derive_seed(seed, s)) for s in (1, 2, 3, 4)},
            }
        )
    return {"description": "SplitMix64 outputs, float/below/shuffle recipes and derive_seed", "cases": cases}


def mapping_vectors() -> dict[str, Any]:
    cases = []
    for bits, n, seed in ((30, 3, 0), (30, 4, 7), (30, 7, 2**64 - 1), (64, 8, 11), (30, 1, 3)):
        g = SplitMix64(derive_seed(seed, 1))
        cases.append({"input_bits": bits, "tuple_size": n, "seed": seed, "mapping": make_mapping(bits, n, g).tolist()})
    return {"description": "make_mapping(L, n, SplitMix64(derive_seed(seed, 1)))", "cases": cases}


def encoding_vectors() -> dict[str, Any]:
    r = np.random.default_rng(5)
    sonar = []
    for _ in range(12):
        ranges = np.round(r.uniform(0.0, 1.5, 13), 3)
        sonar.append({"ranges": ranges.tolist(), "threshold": 0.45, "bits": bits_str(encode_sonar13(ranges, 0.45))})
    ev3 = []
    for d in (3.0, 29.9, 30.0, 30.1, 120.0, 255.0):
        for left in (False, True):
            for right in (False, True):
                ev3.append(
                    {
                        "distance_cm": d,
                        "touch_left": left,
                        "touch_right": right,
                        "bits": bits_str(encode_ev3(d, left, right)),
                    }
                )
    return {"description": "Table 1 (sonar13) and Table 4 (ev3) encodings, row-major 6x5", "sonar13": sonar, "ev3": ev3}


def walk_patterns(r: np.random.Generator, cycles: int, flips: int) -> list[np.ndarray]:
    """A random walk over 30-bit patterns: similar consecutive patterns exercise the window."""
    x = r.integers(0, 2, 30).astype(np.uint8)
    out = [x.copy()]
    for _ in range(cycles):
        if r.random() < 0.15:
            x = r.integers(0, 2, 30).astype(np.uint8)
        else:
            for i in r.choice(30, size=int(r.integers(0, flips + 1)), replace=False):
                x[i] ^= 1
        out.append(x.copy())
    return out


def agent_vector(
    name: str, description: str, config: AgentConfig, seed: int, cycles: int, data_seed: int, use_readings: bool = False
) -> dict[str, Any]:
    r = np.random.default_rng(data_seed)
    cfg = config.with_seed(seed)
    agent = SelfLearningAgent(cfg)
    hits = [int(v) for v in r.random(cycles) < 0.3]
    if use_readings:
        readings = [
            [float(np.round(r.choice([r.uniform(2, 60), 255.0]), 2)), bool(r.random() < 0.15), bool(r.random() < 0.15)]
            for _ in range(cycles + 1)
        ]
        patterns = [encode_ev3(d, left, right, cfg.encoder.threshold) for d, left, right in readings]
        inputs: dict[str, Any] = {"readings": readings}
    else:
        patterns = walk_patterns(r, cycles, 4)
        inputs = {"patterns": [bits_str(p) for p in patterns]}
    s0, e0 = agent.start(patterns[0])
    steps = []
    epsilons = []
    for i in range(cycles):
        s = agent.state
        epsilons.append(agent.q.epsilon)
        a = agent.act()
        rew, s1, ev = agent.feedback(a, bool(hits[i]), patterns[i + 1])
        steps.append([s, a, rew, s1, ev])
    k = knowledge.to_dict(agent)
    expected: dict[str, Any] = {"start": [s0, e0], "cycles": steps}
    if cfg.qlearning.scheduled:  # the schedule's values themselves, so a replay checks them bit for bit
        expected["epsilon"] = epsilons
    expected["knowledge"] = {"autowisard": k["autowisard"], "qlearning": k["qlearning"], "rng": k["rng"]}
    return {
        "name": name,
        "description": description,
        "seed": seed,
        "config": cfg.to_dict(),
        "input": inputs,
        "hits": hits,
        "expected": expected,
    }


def agent_vectors() -> list[dict[str, Any]]:
    sim, ev3 = preset("paper-sim"), preset("paper-ev3")
    nav_ev3 = preset("nav-ev3")
    # nav-ev3 with its anneal shortened from 10,000 to 150 actions: 200 cycles cross its end
    nav_ev3_short = replace(nav_ev3, qlearning=replace(nav_ev3.qlearning, epsilon_cycles=150))
    capped = replace(
        sim,
        autowisard=AutoWiSARDConfig(tuple_size=4, w_min=0.3, w_max=0.8, theta=5.0, partial=False, max_classes=6),
        qlearning=QConfig(alpha=0.25, gamma=0.8, epsilon=0.3, max_states=6),
    )
    control = replace(
        sim,
        autowisard=AutoWiSARDConfig(tuple_size=2, w_min=0.4, w_max=0.87, theta=20.0, partial=True, max_classes=40),
        qlearning=QConfig(alpha=0.5, gamma=0.95, epsilon=0.5, max_states=40),
    )
    return [
        agent_vector("agent-paper-sim", "paper-sim preset on a random walk of 30-bit patterns", sim, 1, 300, 101),
        agent_vector(
            "agent-paper-ev3-readings",
            "paper-ev3 preset from raw EV3 readings (Table 4 encoding)",
            ev3,
            2,
            250,
            102,
            use_readings=True,
        ),
        agent_vector(
            "agent-capped-full",
            "tuple 4 (padded mapping), full training, theta 5, class cap 6",
            capped,
            2**64 - 1,
            300,
            103,
        ),
        agent_vector(
            "agent-control-partial", "tuple 2, partial training, theta 20, epsilon 0.5", control, 12345, 400, 104
        ),
        agent_vector(
            "agent-nav-ev3-readings",
            "nav-ev3 preset (25 cm, nav-ev3 rewards) from raw EV3 readings, its epsilon schedule shortened to "
            "0.2 -> 0.02 over 150 actions: 200 cycles anneal, then hold epsilon_end",
            nav_ev3_short,
            3,
            200,
            105,
            use_readings=True,
        ),
    ]


def all_vectors() -> dict[str, Any]:
    out = {"rng.json": rng_vectors(), "mapping.json": mapping_vectors(), "encoding.json": encoding_vectors()}
    for v in agent_vectors():
        out[f"{v['name']}.json"] = v
    out["knowledge-refusals.json"] = refusal_vectors()
    out["brick-pairing-refusals.json"] = pairing_vectors()
    return out


def render(data: Any) -> str:
    return json.dumps(data, indent=1, allow_nan=False) + "\n"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--check", action="store_true", help="exit 1 if any vector would change")
    args = ap.parse_args()
    changed = []
    for name, data in all_vectors().items():
        path = HERE / name
        text = render(data)
        if not path.exists() or path.read_text() != text:
            changed.append(name)
            if not args.check:
                knowledge.write_atomic(path, text)
    if args.check and changed:
        print("vectors would change: " + ", ".join(changed), file=sys.stderr)
        return 1
    print(("checked" if args.check else "wrote") + f" {len(all_vectors())} vectors; changed: {changed or 'none'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
