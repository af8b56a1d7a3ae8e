"""The knowledge contract's bad files: ``knowledge-refusals.json`` (conformance/README.md §9).

One valid knowledge file (a nav-ev3 agent after a few cycles, written by wisardq) and, for each
case, that file with one change: a wrong type, a bool or float where an integer belongs, a value
out of range (among them just past each of the loader's bounds: Q-values beyond +-1e12, rewards
beyond +-1e6, counts and steps above 2^62, RAM cells above 2^32 - 1), a missing or an unknown key.
(Numbers that overflow a double, such as 1e400, are refused by wisardq's JSON parser before any key
is read - wisardq.files.safe_read - so they are not cases here.) Every reader (wisardq, brick/ev3dev,
brick/lejos) must refuse every case with exit code 2 and a message that names ``key``.

``accepted`` holds the other side of each bound: the valid file with one value exactly at it, which
every reader must load (and wisardq and the ev3dev controller write back byte for byte), and the
valid file with the settings keys that have no section (``reward``, ``state_maker``, ``learner``).
Written by generate.py.
"""

from __future__ import annotations

import copy
import json
from collections.abc import Callable
from typing import Any

import numpy as np

from wisardq import knowledge
from wisardq.agent import SelfLearningAgent
from wisardq.config.presets import preset
from wisardq.encoding import encode_ev3
from wisardq.knowledge import MAX_COUNT, MAX_COUNTER, MAX_Q_VALUE, MAX_REWARD

Doc = dict[str, Any]


def base_agent() -> SelfLearningAgent:
    """nav-ev3 (an epsilon schedule, so qlearning.steps is there), seed 3, five cycles of readings."""
    agent = SelfLearningAgent(preset("nav-ev3").with_seed(3))
    readings = [(255.0, False, False), (12.0, False, False), (40.0, True, False), (8.0, False, True),
                (255.0, False, False), (15.0, True, True)]  # fmt: skip
    agent.start(encode_ev3(*readings[0], agent.config.encoder.threshold))
    for i in range(1, len(readings)):
        a = agent.act()
        agent.feedback(a, i % 3 == 0, encode_ev3(*readings[i], agent.config.encoder.threshold))
    return agent


def _at(doc: Doc, path: str) -> tuple[Any, Any]:
    """(container, last key or index) of a dotted path such as ``qlearning.table.0.1``."""
    parts = path.split(".")
    node: Any = doc
    for p in parts[:-1]:
        node = node[int(p)] if isinstance(node, list) else node[p]
    last = parts[-1]
    return node, int(last) if isinstance(node, list) else last


def put(path: str, value: Any) -> Callable[[Doc], None]:
    def edit(doc: Doc) -> None:
        node, k = _at(doc, path)
        node[k] = value

    return edit


def drop(path: str) -> Callable[[Doc], None]:
    def edit(doc: Doc) -> None:
        node, k = _at(doc, path)
        del node[k]

    return edit


def both(*edits: Callable[[Doc], None]) -> Callable[[Doc], None]:
    def edit(doc: Doc) -> None:
        for e in edits:
            e(doc)

    return edit


def truncate(path: str, n: int) -> Callable[[Doc], None]:
    def edit(doc: Doc) -> None:
        node, k = _at(doc, path)
        node[k] = node[k][:n]

    return edit


# (name, change shown to a reader of the vector, the edit, the key the refusal must name)
# fmt: off
CASES: list[tuple[str, str, Callable[[Doc], None], str]] = [
    ("version-true", '"version": true', put("version", True), "version"),
    ("version-float", '"version": 1.0', put("version", 1.0), "version"),
    ("version-2", '"version": 2', put("version", 2), "version"),
    ("version-string", '"version": "1"', put("version", "1"), "version"),
    ("version-missing", "no version key", drop("version"), "version"),
    ("format-wrong", '"format": "wisardq"', put("format", "wisardq"), "format"),
    ("top-extra-key", 'an unknown top-level key "comment"', put("comment", "hello"), "comment"),
    ("robot-unknown", '"robot": "ev4"', put("robot", "ev4"), "robot"),
    ("encoder-kind-mismatch", '"encoder.kind": "sonar13" with robot ev3', put("encoder.kind", "sonar13"),
     "encoder.kind"),
    ("threshold-string", '"encoder.threshold": "20"', put("encoder.threshold", "20"), "encoder.threshold"),
    ("threshold-bool", '"encoder.threshold": true', put("encoder.threshold", True), "encoder.threshold"),
    ("threshold-zero", '"encoder.threshold": 0', put("encoder.threshold", 0), "encoder.threshold"),
    ("threshold-inexact-integer", '"encoder.threshold": 2^53 + 1 (a double would round it)',
     put("encoder.threshold", 2**53 + 1), "encoder.threshold"),
    ("tuple-size-float", '"autowisard.config.tuple_size": 2.0', put("autowisard.config.tuple_size", 2.0),
     "autowisard.config.tuple_size"),
    ("rams-float", '"autowisard.config.rams": 15.0', put("autowisard.config.rams", 15.0), "autowisard.config.rams"),
    ("w-max-count-float", '"autowisard.config.w_max_count": 13.0', put("autowisard.config.w_max_count", 13.0),
     "autowisard.config.w_max_count"),
    ("w-min-count-wrong", '"autowisard.config.w_min_count": 10 (derived: 11)', put("autowisard.config.w_min_count", 10),
     "autowisard.config.w_min_count"),
    ("w-min-above-one", '"autowisard.config.w_min": 1.5', put("autowisard.config.w_min", 1.5),
     "autowisard.config.w_min"),
    ("partial-int", '"autowisard.config.partial": 0', put("autowisard.config.partial", 0), "autowisard.config.partial"),
    ("theta-string", '"autowisard.config.theta": "none"', put("autowisard.config.theta", "none"),
     "autowisard.config.theta"),
    ("max-classes-zero", '"autowisard.config.max_classes": 0', put("autowisard.config.max_classes", 0),
     "autowisard.config.max_classes"),
    ("seed-negative", '"autowisard.config.seed": -1', put("autowisard.config.seed", -1), "autowisard.config.seed"),
    ("seed-2-64", '"autowisard.config.seed": 2^64', put("autowisard.config.seed", 2**64), "autowisard.config.seed"),
    ("seed-float", '"qlearning.config.seed": 3.0', put("qlearning.config.seed", 3.0), "qlearning.config.seed"),
    ("autowisard-config-extra-key", 'an unknown key "bias" in autowisard.config',
     put("autowisard.config.bias", True), "bias"),
    ("autowisard-config-missing-theta", "no autowisard.config.theta", drop("autowisard.config.theta"), "theta"),
    ("mapping-out-of-range", '"autowisard.mapping[0][0]": 30', put("autowisard.mapping.0.0", 30),
     "autowisard.mapping[0][0]"),
    ("mapping-float", '"autowisard.mapping[0][1]": 1.0', put("autowisard.mapping.0.1", 1.0),
     "autowisard.mapping[0][1]"),
    ("cell-value-zero", '"autowisard.classes[0][0][2]" (value): 0', put("autowisard.classes.0.0.2", 0),
     "autowisard.classes[0][0][2]"),
    ("cell-address-out-of-range", '"autowisard.classes[0][0][1]" (address): 4', put("autowisard.classes.0.0.1", 4),
     "autowisard.classes[0][0][1]"),
    ("cell-value-float", '"autowisard.classes[1][2][2]" (value): 1.0', put("autowisard.classes.1.2.2", 1.0),
     "autowisard.classes[1][2][2]"),
    ("count-float", '"autowisard.counts[0]": 1.0', put("autowisard.counts.0", 1.0), "autowisard.counts[0]"),
    ("counts-short", "autowisard.counts one item short", truncate("autowisard.counts", 1), "autowisard.counts"),
    ("cap-events-negative", '"autowisard.cap_events": -1', put("autowisard.cap_events", -1), "autowisard.cap_events"),
    ("cap-events-bool", '"autowisard.cap_events": false', put("autowisard.cap_events", False),
     "autowisard.cap_events"),
    ("last-spin-float", '"qlearning.last_spin": 1.0', put("qlearning.last_spin", 1.0), "qlearning.last_spin"),
    ("last-spin-true", '"qlearning.last_spin": true', put("qlearning.last_spin", True), "qlearning.last_spin"),
    ("last-spin-zero", '"qlearning.last_spin": 0', put("qlearning.last_spin", 0), "qlearning.last_spin"),
    ("alpha-above-one", '"qlearning.config.alpha": 1.5', put("qlearning.config.alpha", 1.5), "qlearning.config.alpha"),
    ("alpha-string", '"qlearning.config.alpha": "0.1"', put("qlearning.config.alpha", "0.1"),
     "qlearning.config.alpha"),
    ("gamma-negative", '"qlearning.config.gamma": -0.1', put("qlearning.config.gamma", -0.1), "qlearning.config.gamma"),
    ("n-actions-float", '"qlearning.config.n_actions": 3.0', put("qlearning.config.n_actions", 3.0),
     "qlearning.config.n_actions"),
    ("n-actions-4", '"qlearning.config.n_actions": 4', put("qlearning.config.n_actions", 4),
     "qlearning.config.n_actions"),
    ("epsilon-cycles-float", '"qlearning.config.epsilon_cycles": 10000.0',
     put("qlearning.config.epsilon_cycles", 10000.0), "qlearning.config.epsilon_cycles"),
    ("epsilon-end-alone", "qlearning.config.epsilon_end without epsilon_cycles",
     drop("qlearning.config.epsilon_cycles"), "epsilon_cycles"),
    ("steps-float", '"qlearning.steps": 5.0', put("qlearning.steps", 5.0), "qlearning.steps"),
    ("steps-negative", '"qlearning.steps": -1', put("qlearning.steps", -1), "qlearning.steps"),
    ("steps-missing", "no qlearning.steps with an epsilon schedule", drop("qlearning.steps"), "qlearning.steps"),
    ("q-value-string", '"qlearning.table[0][0]": "0.5"', put("qlearning.table.0.0", "0.5"), "qlearning.table[0][0]"),
    ("q-value-bool", '"qlearning.table[0][1]": true', put("qlearning.table.0.1", True), "qlearning.table[0][1]"),
    ("q-row-short", "qlearning.table[0] with 2 values", truncate("qlearning.table.0", 2), "qlearning.table[0]"),
    ("q-table-short", "qlearning.table one row short", truncate("qlearning.table", 1), "qlearning.table"),
    ("reward-null", '"qlearning.rewards.hit": null', put("qlearning.rewards.hit", None), "qlearning.rewards.hit"),
    ("rewards-extra-key", 'an unknown key "bonus" in qlearning.rewards', put("qlearning.rewards.bonus", 1.0), "bonus"),
    ("actions-reordered", "qlearning.actions spin_left, forward, spin_right",
     put("qlearning.actions", ["spin_left", "forward", "spin_right"]), "qlearning.actions"),
    ("rng-short-hex", '"rng.autowisard": "0x123"', put("rng.autowisard", "0x123"), "rng.autowisard"),
    ("rng-number", '"rng.qlearning": 12345', put("rng.qlearning", 12345), "rng.qlearning"),
    ("rng-signed", '"rng.qlearning": "0x-123456789abcde" (a sign int() would take)',
     put("rng.qlearning", "0x-123456789abcde"), "rng.qlearning"),
    ("rng-upper-case", '"rng.autowisard": "0x0123456789ABCDEF" (states are written in lower case)',
     put("rng.autowisard", "0x0123456789ABCDEF"), "rng.autowisard"),
    ("preset-empty", '"preset": ""', put("preset", ""), "preset"),
    ("preset-number", '"preset": 3', put("preset", 3), "preset"),
    ("settings-list", '"settings": []', put("settings", []), "settings"),
    ("settings-bad-key", '"settings": {"alpha": 0.5} (not SECTION.FIELD)', put("settings", {"alpha": 0.5}), "settings"),
    # just past each bound of wisardq.knowledge (MAX_Q_VALUE, MAX_REWARD, MAX_COUNT, MAX_COUNTER)
    ("q-value-above-max", '"qlearning.table[0][0]": 1.5e12', put("qlearning.table.0.0", 1.5 * MAX_Q_VALUE),
     "qlearning.table[0][0]"),
    ("q-value-below-min", '"qlearning.table[1][1]": -1.5e12', put("qlearning.table.1.1", -1.5 * MAX_Q_VALUE),
     "qlearning.table[1][1]"),
    ("q-value-1e308", '"qlearning.table[0][2]": 1e308', put("qlearning.table.0.2", 1e308), "qlearning.table[0][2]"),
    ("q-value-integer-above-max", '"qlearning.table[2][0]": 10^13 (an integer)', put("qlearning.table.2.0", 10**13),
     "qlearning.table[2][0]"),
    ("reward-above-max", '"qlearning.rewards.forward": 2e6', put("qlearning.rewards.forward", 2 * MAX_REWARD),
     "qlearning.rewards.forward"),
    ("reward-below-min", '"qlearning.rewards.hit": -2e6', put("qlearning.rewards.hit", -2 * MAX_REWARD),
     "qlearning.rewards.hit"),
    ("steps-above-max", '"qlearning.steps": 2^62 + 1', put("qlearning.steps", MAX_COUNT + 1), "qlearning.steps"),
    ("count-above-max", '"autowisard.counts[1]": 2^62 + 1', put("autowisard.counts.1", MAX_COUNT + 1),
     "autowisard.counts[1]"),
    ("cap-events-above-max", '"autowisard.cap_events": 2^62 + 1', put("autowisard.cap_events", MAX_COUNT + 1),
     "autowisard.cap_events"),
    ("cell-value-above-max", '"autowisard.classes[0][1][2]" (value): 2^32',
     put("autowisard.classes.0.1.2", MAX_COUNTER + 1), "autowisard.classes[0][1][2]"),
]

# (name, change): the valid file with one value exactly at a bound; every reader must load it
ACCEPTED: list[tuple[str, str, Callable[[Doc], None]]] = [
    ("q-value-at-max", '"qlearning.table[0][0]": 1e12', put("qlearning.table.0.0", MAX_Q_VALUE)),
    ("q-value-at-min", '"qlearning.table[1][1]": -1e12', put("qlearning.table.1.1", -MAX_Q_VALUE)),
    ("reward-at-max", '"qlearning.rewards.forward": 1e6', put("qlearning.rewards.forward", MAX_REWARD)),
    ("reward-at-min", '"qlearning.rewards.hit": -1e6', put("qlearning.rewards.hit", -MAX_REWARD)),
    ("steps-at-max", '"qlearning.steps": 2^62', put("qlearning.steps", MAX_COUNT)),
    ("count-at-max", '"autowisard.counts[1]": 2^62', put("autowisard.counts.1", MAX_COUNT)),
    ("cap-events-at-max", '"autowisard.cap_events": 2^62', put("autowisard.cap_events", MAX_COUNT)),
    ("cell-value-at-max", '"autowisard.classes[0][1][2]" (value): 2^32 - 1',
     put("autowisard.classes.0.1.2", MAX_COUNTER)),
    ("count-at-max-with-theta", '"autowisard.counts[1]": 2^62 with "autowisard.config.theta": 20',
     both(put("autowisard.counts.1", MAX_COUNT), put("autowisard.config.theta", 20.0))),
    ("reward-at-max-without-discount", '"qlearning.rewards.forward": 1e6 with "qlearning.config.gamma": 1',
     both(put("qlearning.rewards.forward", MAX_REWARD), put("qlearning.config.gamma", 1.0))),
    ("cap-events-at-max-and-the-class-cap", '"autowisard.cap_events": 2^62, with max_classes = max_states = 5 '
     "(the five classes there are)", both(put("autowisard.cap_events", MAX_COUNT),
                                          put("autowisard.config.max_classes", 5),
                                          put("qlearning.config.max_states", 5))),
    # the settings keys without a section, as `wisardq run --reward table --set state_maker=autowisard
    # --set learner=q` writes them: the paper's pairing spelled out, which every reader runs
    ("settings-keys-without-a-section", '"settings": {"learner": "q", "reward": "table", "state_maker": '
     '"autowisard"}', put("settings", {"learner": "q", "reward": "table", "state_maker": "autowisard"})),
]
# fmt: on


def _addresses(doc: Doc, bits: np.ndarray) -> list[int]:
    """The address each RAM reads (the first position of a tuple is the address's lowest bit)."""
    return [sum(int(bits[p]) << k for k, p in enumerate(row)) for row in doc["autowisard"]["mapping"]]


def _trains(c: int, cell: int) -> Callable[[Doc], np.ndarray]:
    """A pattern that trains class c through its cell number ``cell``: its W_max - 1 RAMs, that
    cell's among them, address class c's cells and the others none of them (so W_min < r < W_max,
    with theta null: the class is trained, not a new one created)."""

    def pattern(doc: Doc) -> np.ndarray:
        aw = doc["autowisard"]
        ram, address, _ = aw["classes"][c][cell]
        cells: dict[int, set[int]] = {}
        for j, a, _v in aw["classes"][c]:
            cells.setdefault(j, set()).add(a)
        others = [j for j in range(aw["config"]["rams"]) if j != ram]
        hits = {ram, *others[: aw["config"]["w_max_count"] - 2]}
        bits = np.zeros(aw["config"]["input_bits"], dtype=np.uint8)
        for j, row in enumerate(aw["mapping"]):
            a = address if j == ram else min(cells[j] if j in hits else set(range(1 << len(row))) - cells[j])
            for k, p in enumerate(row):
                bits[p] = (a >> k) & 1
        return bits

    return pattern


def _new_to_every_class(doc: Doc) -> np.ndarray:
    """A pattern no class responds to with more than W_min: it would create a class (a cap event at the cap)."""
    aw = doc["autowisard"]
    r = np.random.default_rng(0)
    while True:
        bits = r.integers(0, 2, aw["config"]["input_bits"]).astype(np.uint8)
        addr = _addresses(doc, bits)
        if all(sum(addr[j] == a for j, a, _ in cl) <= aw["config"]["w_min_count"] for cl in aw["classes"]):
            return bits


# run lengths each accepted file is checked with: a reader runs (or refuses, exit 2) as wisardq does
RUNS = [0, 1, 250, 10**6, 10**8, 2**62 + 1]


def _refused(agent: SelfLearningAgent, cycles: int) -> bool:
    try:
        knowledge.check_room_to_run(agent, cycles)
    except knowledge.KnowledgeError:
        return True
    return False


# accepted files whose counter would pass its bound on the next pattern learned: each reader learns
# ``learn`` and must keep the counter at its bound (saturate, as wisardq's kernels do), then write ``after``.
# With theta, a count of 2^62 makes need = min(N, W_min + N * count / theta) = N: the pattern that trains
# class 1 without theta creates a class (N * count must not wrap in int64 / long, conformance/README.md §4)
SATURATES: dict[str, Callable[[Doc], np.ndarray]] = {
    "cell-value-at-max": _trains(0, 1),
    "count-at-max": _trains(1, 0),
    "count-at-max-with-theta": _trains(1, 0),
    "cap-events-at-max-and-the-class-cap": _new_to_every_class,
}


def render(doc: Doc) -> str:
    """Compact JSON on one line: the whole bad file, exactly."""
    return json.dumps(doc, sort_keys=True, separators=(",", ":")) + "\n"


def refusal_vectors() -> dict[str, Any]:
    valid = knowledge.to_dict(base_agent(), preset="nav-ev3", settings={})
    cases = []
    for name, change, edit, key in CASES:
        doc = copy.deepcopy(valid)
        edit(doc)
        cases.append({"name": name, "change": change, "key": key, "text": render(doc)})
    accepted = []
    for name, change, edit in ACCEPTED:
        doc = copy.deepcopy(valid)
        edit(doc)
        entry: dict[str, Any] = {"name": name, "change": change, "text": render(doc)}
        loaded = knowledge.from_dict(copy.deepcopy(doc), name)
        entry["runs"] = [{"cycles": n, "refused": _refused(loaded, n)} for n in RUNS]
        if name in SATURATES:
            bits = SATURATES[name](doc)
            agent = knowledge.from_dict(copy.deepcopy(doc), name)
            state, event = agent.start(bits)
            after = knowledge.to_dict(agent, doc["preset"], doc["settings"])
            entry |= {"learn": "".join(str(int(b)) for b in bits), "learned": [state, event], "after": render(after)}
        accepted.append(entry)
    return {
        "description": "knowledge files every reader must refuse: exit code 2 and a message naming key "
        "(conformance/README.md §9); valid is the file each case changes in one place; accepted are files "
        "at the bounds that every reader must load (and, given learn, learn that pattern as learned says and "
        "write after: the counter at its bound stays there); runs: the run lengths a reader refuses before "
        "starting (exit 2), as wisardq does, since they could take a value past its bound",
        "valid": render(valid),
        "cases": cases,
        "accepted": accepted,
    }
