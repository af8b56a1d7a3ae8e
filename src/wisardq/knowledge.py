"""The knowledge file: everything an agent has learned, as versioned JSON (DESIGN §7).

Layout (``format`` = "wisardq-knowledge", ``version`` = 1)::

    robot       "sonar13" | "ev3" | "file" (a robot file on the general sensor model, issue 27)
    encoder     {kind, threshold}
    autowisard  {config, mapping (N lists of n input positions), classes, counts, cap_events}
                classes[c] = [[ram, address, value], ...] for every non-zero cell of class c
    qlearning   {config, actions, rewards, table (one row per state), last_spin[, steps]}
                steps (actions chosen so far) only with an epsilon schedule, whose clock it is;
                no rewards with the intrinsic reward (there is no table)
    reward      (optional) "intrinsic" (issue 16); absent for the reward table (the paper)
    intrinsic   (with reward) the intrinsic reward's weights {block, place, cell_m, novelty, decay, slots}
    rng         {autowisard: "0x<16 hex>", qlearning: "0x<16 hex>"}
    preset      (optional) name of the preset the agent was first configured from, e.g. "paper-sim"
    robot_file  (optional, issue 27) {name, digest} of the robot file the agent learned on (docs/robots.md);
                absent for the paper's built-in sonar13 and ev3, whose files are today's byte for byte.
                Another robot is refused (check_learned_on) unless OTHER_ROBOT permits one the agent can read
    settings    (optional) the ``SECTION.FIELD: value`` changes to that preset (``--set``), {} for none;
                ``reward``, ``state_maker`` and ``learner`` are keys without a section

Readable with nothing but a JSON parser (Python 3.5's ``json``, a few lines of Java). Loading
validates every field and raises :class:`KnowledgeError` naming the file, the key and what was
expected; it never executes anything. Saving is atomic: temp file, fsync, rename, so a crash never
leaves a half-written file and a good file is never replaced by a bad one.
"""

from __future__ import annotations

import functools
import importlib.util
import json
import math
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np

from wisardq.agent import SelfLearningAgent
from wisardq.config.presets import AGENT_ROBOTS, FILE_ROBOT, AgentConfig, EncoderConfig
from wisardq.encoding import PATTERN_BITS
from wisardq.errors import KnowledgeError
from wisardq.files import atomic, safe_read
from wisardq.files.strict import StrictReader
from wisardq.rl.intrinsic import IntrinsicConfig
from wisardq.rl.learners import LEARNERS, LearnerOptions
from wisardq.rl.qlearning import QConfig
from wisardq.rl.rewards import NO_SPIN, REWARD_KEYS, RewardTable
from wisardq.rng import state_from_hex, state_to_hex
from wisardq.robot import ACTIONS
from wisardq.wnn.autowisard import AT_CAP_RULES, SCORES, AutoWiSARD, AutoWiSARDConfig
from wisardq.wnn.state_makers import AUTOWISARD_MAKERS, STATE_MAKERS, StateMakerOptions, restore_state_maker

FORMAT = "wisardq-knowledge"
VERSION = 1
MAX_FILE_BYTES = safe_read.MAX_KNOWLEDGE_BYTES  # a 1,000-class model is well under 1 MiB; refuse absurd files
MAX_COUNTER = 2**32 - 1  # a RAM cell (uint32)
MAX_COUNT = 2**62  # class counts, cap events and steps (int64, with room for 2^62 more cycles)
# Q-values and rewards: finite and at most this large. A Q-learning update moves a value by at most
# the largest reward, so from a loaded table a run stays far from float overflow; check_room_to_run
# refuses, before a run, any run that could take a value past MAX_Q_VALUE (which the loader would
# then refuse).
MAX_Q_VALUE = 1e12
MAX_REWARD = 1e6


TOP_KEYS = frozenset({"format", "version", "robot", "encoder", "autowisard", "qlearning", "rng"})
ORIGIN_KEYS = frozenset({"preset", "settings"})  # optional: what the agent was learned with
ROBOT_FILE_KEYS = frozenset({"robot_file"})  # optional: the robot file it learned on (absent: the paper's)
RobotIdentity = tuple[str, str] | None  # (name, digest) of a robot file; None: the paper's built-in robot
# optional: beyond the paper's pairing (absent for it, so the brick controllers read the file)
PAIRING_KEYS = frozenset({"reward", "intrinsic", "state_maker", "state_options", "learner", "learner_options",
                          "states"})  # fmt: skip
# settings keys without a section: AgentConfig's own fields (wisardq.config.settings.TOP_LEVEL), which
# ``wisardq run --set state_maker=...``, ``--set learner=...`` and ``--reward`` record as they are given
SETTINGS_TOP_LEVEL = ("reward", "state_maker", "learner")
# the ``--set`` key (wisardq.config.settings.PARAMS) that lets knowledge run on another robot it can read
# (check_learned_on; issue 27): a permission given to load the file, never recorded in one
OTHER_ROBOT = "knowledge.other_robot"
KIND_TEXT = {"sonar13": "the sonar13 body", "ev3": "the ev3 body", FILE_ROBOT: "the general sensor model"}


# -- writing ------------------------------------------------------------------------------------
def to_dict(
    agent: SelfLearningAgent,
    preset: str | None = None,
    settings: dict[str, Any] | None = None,
    robot_file: RobotIdentity = None,
) -> dict[str, Any]:
    """The knowledge dict; with ``preset`` (or ``settings``) it records what the agent was learned with,
    with ``robot_file`` the robot it learned on."""
    q, cfg = agent.q, agent.config
    if isinstance(agent.states, AutoWiSARD):
        aw = agent.states
        k = aw.n_classes
        classes = []
        for c in range(k):
            ram, addr = np.nonzero(aw.rams[:, :, c])
            classes.append([[int(j), int(a), int(aw.rams[j, a, c])] for j, a in zip(ram, addr, strict=True)])
        states: dict[str, Any] = {"autowisard": {
            "config": aw.config.to_dict(),
            "mapping": aw.mapping.tolist(),
            "classes": classes,
            "counts": [int(v) for v in aw.counts[:k]],
            "cap_events": aw.cap_events,
        }}  # fmt: skip
        rng = {"autowisard": state_to_hex(aw.rng.get_state()), "qlearning": state_to_hex(q.rng.get_state())}
    else:  # another state maker: its own state; the autowisard config only sizes it (input bits, cap)
        states = {"autowisard": {"config": cfg.autowisard.to_dict()}, "states": agent.states.to_dict()}
        rng = {"qlearning": state_to_hex(q.rng.get_state())}
    return {
        "format": FORMAT,
        "version": VERSION,
        "robot": cfg.robot,
        "encoder": {"kind": cfg.encoder.kind, "threshold": cfg.encoder.threshold},
        **states,
        "qlearning": {
            "config": q.config.to_dict(),
            "actions": list(q.actions),
            **({"rewards": cfg.rewards.to_dict()} if cfg.reward == "table" else {}),
            "table": [[float(v) for v in row] for row in q.table[: q.n_states]],
            "last_spin": agent.last_spin,
            **({"steps": q.steps} if q.config.scheduled else {}),
            **({"learner_state": q.extra_state()} if cfg.learner != "q" else {}),
        },
        "rng": rng,
    } | _pairing_keys(cfg) | _origin_keys(preset, settings) | _robot_file_keys(robot_file)


def _robot_file_keys(robot_file: RobotIdentity) -> dict[str, Any]:
    return {} if robot_file is None else {"robot_file": {"name": robot_file[0], "digest": robot_file[1]}}


def _pairing_keys(cfg: AgentConfig) -> dict[str, Any]:
    """What is beyond the paper's pairing: the reward mode, state maker, learner and their options."""
    keys = ("reward", "intrinsic", "state_maker", "state_options", "learner", "learner_options")
    d = cfg.to_dict()
    return {k: d[k] for k in keys if k in d}


def _origin_keys(preset: str | None, settings: dict[str, Any] | None) -> dict[str, Any]:
    out: dict[str, Any] = {}
    if preset is not None:
        out["preset"] = preset
    if preset is not None or settings is not None:
        out["settings"] = dict(settings or {})
    return out


def dumps(data: dict[str, Any]) -> str:
    # allow_nan=False: NaN/Infinity are not JSON and the bricks' parsers would refuse them.
    return json.dumps(data, indent=1, sort_keys=True, allow_nan=False) + "\n"


def write_atomic(path: str | Path, text: str, staging: Path | None = None) -> None:
    """Write ``text`` so that readers see the old file or the new one, never half (wisardq.files.atomic)."""
    atomic.write_text(path, text, staging)


def save(
    path: str | Path,
    agent: SelfLearningAgent,
    staging: Path | None = None,
    *,
    preset: str | None = None,
    settings: dict[str, Any] | None = None,
    robot_file: RobotIdentity = None,
) -> None:
    """Write the agent's knowledge atomically; ``preset``, ``settings`` and ``robot_file`` are recorded when given."""
    write_atomic(path, dumps(to_dict(agent, preset, settings, robot_file)), staging)


# -- reading ------------------------------------------------------------------------------------
class _Checker(StrictReader):
    """:class:`~wisardq.files.strict.StrictReader` raising KnowledgeError with the file and key path."""

    error = KnowledgeError


def parse(text: str | bytes, source: str = "<knowledge>") -> dict[str, Any]:
    """Strict JSON (wisardq.files.safe_read: no duplicate keys, only finite numbers, bounded depth)."""
    try:
        data = safe_read.parse_json(text, source)
    except safe_read.FileRefused as e:
        raise KnowledgeError(str(e)) from None
    if not isinstance(data, dict):
        raise KnowledgeError(f"{source}: expected a JSON object at the top level")
    return data


def read(path: str | Path) -> dict[str, Any]:
    """The knowledge file's JSON, read through wisardq.files.safe_read (special files, size, strict JSON)."""
    try:
        text = safe_read.read_text(path, limit=MAX_FILE_BYTES, kind="knowledge")
    except safe_read.FileRefused as e:
        raise KnowledgeError(str(e)) from None
    return parse(text, str(path))


def from_dict(data: dict[str, Any], source: str = "<knowledge>") -> SelfLearningAgent:
    """Validate a knowledge dict and rebuild the agent that wrote it."""
    ck = _Checker(source)
    optional = ORIGIN_KEYS | PAIRING_KEYS | ROBOT_FILE_KEYS
    top = ck.obj(data, "(top level)", TOP_KEYS | optional, optional=optional)
    origin(top, source)
    robot_identity(top, source)
    if top["format"] != FORMAT:
        raise ck.fail("format", repr(FORMAT), top["format"])
    if isinstance(top["version"], bool) or not isinstance(top["version"], int) or top["version"] != VERSION:
        raise ck.fail("version", f"{VERSION} (this wisardq reads version {VERSION})", top["version"])
    robot = ck.str_(top["robot"], "robot", AGENT_ROBOTS)
    if robot == FILE_ROBOT and "robot_file" not in top:
        raise ck.fail("robot_file", f'{{name, digest}} with robot "{FILE_ROBOT}" (the robot file of its pattern)')
    enc = ck.obj(top["encoder"], "encoder", {"kind", "threshold"})
    kind = ck.str_(enc["kind"], "encoder.kind", AGENT_ROBOTS)
    threshold = ck.num(enc["threshold"], "encoder.threshold", 0)
    if not threshold > 0:
        raise ck.fail("encoder.threshold", "a number > 0", threshold)
    encoder = EncoderConfig(kind, threshold)
    if encoder.kind != robot:
        raise ck.fail("encoder.kind", f"{robot!r} to match robot", encoder.kind)

    maker, maker_options, learner, learner_options = _pairing(ck, top)
    own_maker = maker not in AUTOWISARD_MAKERS  # its state is in "states"; autowisard holds the sizing config
    if own_maker != ("states" in top):
        raise ck.fail("states", f"present exactly when state_maker is not an AutoWiSARD (it is {maker!r})")
    aw_keys = {"config"} if own_maker else {"config", "mapping", "classes", "counts", "cap_events"}
    awd = ck.obj(top["autowisard"], "autowisard", aw_keys)
    awc = _autowisard_config(ck, awd["config"])
    if awc.input_bits != PATTERN_BITS and robot != FILE_ROBOT:  # a robot file's pattern: its digest says which
        raise ck.fail("autowisard.config.input_bits", f"{PATTERN_BITS} for the {robot} encoder", awc.input_bits)
    reward_mode, intrinsic = _reward_mode(ck, top)
    q_keys = {"config", "actions", "rewards", "table", "last_spin", "steps", "learner_state"}
    q_optional = {"steps", "learner_state"} | ({"rewards"} if reward_mode == "intrinsic" else set())
    qd = ck.obj(top["qlearning"], "qlearning", q_keys, optional=frozenset(q_optional))
    if (learner != "q") != ("learner_state" in qd):
        raise ck.fail("qlearning.learner_state", f"present exactly when learner is not q (it is {learner!r})")
    if reward_mode == "intrinsic" and "rewards" in qd:
        raise ck.fail("qlearning.rewards", 'no reward table with "reward": "intrinsic"')
    qc = _q_config(ck, qd["config"])
    if qc.scheduled != ("steps" in qd):
        raise ck.fail("qlearning.steps", "present exactly when qlearning.config has an epsilon schedule")
    actions = ck.list_(qd["actions"], "qlearning.actions", qc.n_actions)
    if tuple(actions) != ACTIONS:
        raise ck.fail("qlearning.actions", f"{list(ACTIONS)}", actions)
    rewards = _reward_table(ck, qd["rewards"]) if "rewards" in qd else AgentConfig().rewards
    try:
        config = AgentConfig(robot=robot, encoder=encoder, autowisard=awc, qlearning=qc, rewards=rewards,
                             reward=reward_mode, intrinsic=intrinsic, state_maker=maker, learner=learner,
                             state_options=maker_options, learner_options=learner_options)  # fmt: skip
    except ValueError as e:
        raise KnowledgeError(f"{source}: {e}") from None

    agent = SelfLearningAgent(config)
    if own_maker:
        try:
            agent.states = restore_state_maker(maker, top["states"], awc, maker_options, f"{source}: states")
        except ValueError as e:
            raise KnowledgeError(str(e) if str(e).startswith(source) else f"{source}: states: {e}") from None
        _load_learner(ck, agent, qd, top["rng"], frozenset({"qlearning"}))
        return agent
    aw = agent.autowisard
    _load_mapping(ck, awd["mapping"], aw.mapping, awc.input_bits)
    classes = ck.list_(awd["classes"], "autowisard.classes", max_len=awc.max_classes)
    counts = ck.list_(awd["counts"], "autowisard.counts", len(classes))
    cells = 1 << awc.tuple_size
    for c, cl in enumerate(classes):
        key = f"autowisard.classes[{c}]"
        for i, cell in enumerate(ck.list_(cl, key, max_len=awc.rams * cells)):
            ck.list_(cell, f"{key}[{i}]", 3)
            j = ck.int_(cell[0], f"{key}[{i}][0] (ram)", 0, awc.rams - 1)
            a = ck.int_(cell[1], f"{key}[{i}][1] (address)", 0, cells - 1)
            if aw.rams[j, a, c]:  # a second value for one cell would silently replace the first
                raise ck.fail(f"{key}[{i}]", f"each (ram, address) once in a class; ({j}, {a}) is there twice")
            aw.rams[j, a, c] = ck.int_(cell[2], f"{key}[{i}][2] (value)", 1, MAX_COUNTER)
        aw.counts[c] = ck.int_(counts[c], f"autowisard.counts[{c}]", 1, MAX_COUNT)
    aw.meta[0] = len(classes)
    aw.meta[1] = ck.int_(awd["cap_events"], "autowisard.cap_events", 0, MAX_COUNT)

    _load_learner(ck, agent, qd, top["rng"], frozenset({"autowisard", "qlearning"}))
    try:
        aw.rng.state[0] = np.uint64(state_from_hex(top["rng"]["autowisard"]))
    except ValueError as e:
        raise KnowledgeError(f"{source}: rng.autowisard: {e}") from None
    return agent


def _load_learner(ck: _Checker, agent: SelfLearningAgent, qd: dict[str, Any], rng_raw: object,
                  rng_keys: frozenset[str]) -> None:  # fmt: skip
    """The Q-table (one row per state the state maker holds), last spin, steps, learner state and generator."""
    qc = agent.q.config
    table = ck.list_(qd["table"], "qlearning.table", agent.n_states)
    for s, row in enumerate(table):
        for a, v in enumerate(ck.list_(row, f"qlearning.table[{s}]", qc.n_actions)):
            agent.q.table[s, a] = ck.num(v, f"qlearning.table[{s}][{a}]", -MAX_Q_VALUE, MAX_Q_VALUE)
    agent.q.n_states = len(table)
    last = qd["last_spin"]
    if isinstance(last, bool) or not isinstance(last, int) or last not in (NO_SPIN, 1, 2):  # not true, not 1.0
        raise ck.fail("qlearning.last_spin", "-1 (none), 1 (left) or 2 (right)", last)
    agent.last_spin = last
    if "steps" in qd:
        agent.q.steps = ck.int_(qd["steps"], "qlearning.steps", 0, MAX_COUNT)
    if "learner_state" in qd:
        if not isinstance(qd["learner_state"], dict):
            raise ck.fail("qlearning.learner_state", "an object", type(qd["learner_state"]).__name__)
        try:
            agent.q.load_extra_state(qd["learner_state"], f"{ck.source}: qlearning.learner_state")
        except ValueError as e:
            raise KnowledgeError(str(e)) from None
    rng = ck.obj(rng_raw, "rng", rng_keys)
    try:
        agent.q.rng.state[0] = np.uint64(state_from_hex(rng["qlearning"]))
    except ValueError as e:
        raise KnowledgeError(f"{ck.source}: rng.qlearning: {e}") from None


def _pairing(ck: _Checker, top: dict[str, Any]) -> tuple[str, StateMakerOptions, str, LearnerOptions]:
    """The state maker and learner with their options; the paper's pairing is written without the keys."""
    maker = ck.str_(top.get("state_maker", "autowisard"), "state_maker", STATE_MAKERS)
    learner = ck.str_(top.get("learner", "q"), "learner", LEARNERS)
    for key, name, default in (("state_maker", maker, "autowisard"), ("learner", learner, "q")):
        if key in top and name == default:
            raise ck.fail(key, f"absent for {default!r} (the paper's pairing is written without it)", name)
    so = ck.obj(top.get("state_options", {}), "state_options", {"radius"}, optional=frozenset({"radius"}))
    if ("state_options" in top) != (maker == "leader") or (maker == "leader" and "radius" not in so):
        raise ck.fail("state_options", "{radius} exactly when state_maker is leader")
    lo_used = set(LearnerOptions().to_dict(learner))
    if bool(lo_used) != ("learner_options" in top):
        used = ", ".join(sorted(lo_used))
        raise ck.fail("learner_options", f"{{{used}}} exactly when learner {learner!r} has options")
    lo = ck.obj(top.get("learner_options", {}), "learner_options", lo_used)
    radius = ck.int_(so["radius"], "state_options.radius", 0, 1 << 20) if "radius" in so else None
    lam = ck.num(lo["lambda_"], "learner_options.lambda_", 0, 1) if "lambda_" in lo else None
    steps = ck.int_(lo["planning_steps"], "learner_options.planning_steps", 0, 1000) if "planning_steps" in lo else None
    default_lo = LearnerOptions()
    try:
        maker_options = StateMakerOptions() if radius is None else StateMakerOptions(radius=radius)
        learner_options = LearnerOptions(lambda_=default_lo.lambda_ if lam is None else lam,
                                         planning_steps=default_lo.planning_steps if steps is None else steps)
    except ValueError as e:
        raise KnowledgeError(f"{ck.source}: {e}") from None
    return maker, maker_options, learner, learner_options


def _reward_table(ck: _Checker, raw: object) -> RewardTable:
    rw = ck.obj(raw, "qlearning.rewards", set(REWARD_KEYS))
    return RewardTable(*(ck.num(rw[k], f"qlearning.rewards.{k}", -MAX_REWARD, MAX_REWARD) for k in REWARD_KEYS))


def _reward_mode(ck: _Checker, top: dict[str, Any]) -> tuple[str, IntrinsicConfig]:
    """("table", defaults) for the paper's files; ("intrinsic", its weights) with "reward": "intrinsic"."""
    if "reward" not in top and "intrinsic" not in top:
        return "table", IntrinsicConfig()
    mode = ck.str_(top.get("reward"), "reward", ("intrinsic",))  # the table is written without the key
    fields = {"block", "place", "cell_m", "novelty", "decay", "slots"}
    raw = ck.obj(top.get("intrinsic"), "intrinsic", fields)
    weights = {k: ck.num(raw[k], f"intrinsic.{k}", 0, 1e6) for k in sorted(fields - {"slots"})}
    slots = ck.int_(raw["slots"], "intrinsic.slots", 16, 1 << 20)
    try:
        return mode, IntrinsicConfig(slots=slots, **weights)
    except ValueError as e:
        raise KnowledgeError(f"{ck.source}: {e}") from None


MAX_SETTINGS = 1000


def origin(data: dict[str, Any], source: str = "<knowledge>") -> tuple[str | None, dict[str, Any]]:
    """(preset, settings) the knowledge was learned with: (None, {}) for files that do not record them.

    ``settings`` maps ``SECTION.FIELD`` keys, or the keys without a section (:data:`SETTINGS_TOP_LEVEL`:
    ``reward``, ``state_maker``, ``learner``), to null, true/false, finite numbers or strings; whether
    a key exists and fits its value is :mod:`wisardq.config.settings`' to say (``wisardq run`` checks it).
    """
    ck = _Checker(source)
    preset = data.get("preset")
    if preset is not None and not (isinstance(preset, str) and 0 < len(preset) <= 100):
        raise ck.fail("preset", "a preset name (a non-empty string)", preset)
    if "preset" in data and preset is None:
        raise ck.fail("preset", "a preset name (a non-empty string)", "null")
    raw = data.get("settings", {})
    if not isinstance(raw, dict):
        raise ck.fail("settings", "an object of SECTION.FIELD: value", type(raw).__name__)
    if len(raw) > MAX_SETTINGS:
        raise ck.fail("settings", f"at most {MAX_SETTINGS} keys", f"{len(raw)} keys")
    for k, v in raw.items():
        section, dot, field = k.partition(".")
        if not (dot and section and field) and k not in SETTINGS_TOP_LEVEL:
            raise ck.fail("settings", "SECTION.FIELD keys such as qlearning.alpha", k)
        ok = v is None or isinstance(v, bool | str) or (isinstance(v, int | float) and math.isfinite(v))
        if not ok:
            raise ck.fail(f"settings.{k}", "null, true, false, a finite number or a string", v)
    return preset, dict(raw)


MAX_NAME = 200


def robot_identity(data: dict[str, Any], source: str = "<knowledge>") -> RobotIdentity:
    """The robot file the knowledge was learned on, (name, digest), or None (the paper's built-in robot)."""
    if "robot_file" not in data:
        return None
    ck = _Checker(source)
    raw = ck.obj(data["robot_file"], "robot_file", {"name", "digest"})
    name, digest = raw["name"], raw["digest"]
    if not (isinstance(name, str) and 0 < len(name) <= MAX_NAME):
        raise ck.fail("robot_file.name", "the robot's name (a non-empty string)", name)
    if not (isinstance(digest, str) and digest.startswith("sha256:") and len(digest) == 71):
        raise ck.fail("robot_file.digest", '"sha256:" and 64 hex digits', digest)
    return name, digest


def check_robot(path: str | Path, learned: RobotIdentity, learned_kind: str, run: RobotIdentity,
                run_kind: str) -> None:  # fmt: skip
    """Refuse knowledge learned on another robot than the run's, by name (a paper robot is named by its
    kind; the same name with another definition is another robot too: its digest differs)."""
    was, now = _robot_name(learned, learned_kind), _robot_name(run, run_kind)
    if was != now:
        raise KnowledgeError(f"{path}: robot_file: learned on robot {was!r}, not on {now!r} (the robot of this run): "
                             "a knowledge file runs on the robot it was learned on")  # fmt: skip
    if learned != run:
        assert learned is not None and run is not None
        raise KnowledgeError(f"{path}: robot_file.digest: learned on robot {was!r} defined as {learned[1]}, but this "
                             f"run's {now!r} is {run[1]}: the robot file has changed")  # fmt: skip


def _robot_name(identity: RobotIdentity, kind: str) -> str:
    return kind if identity is None else identity[0]


def _autowisard_config(ck: _Checker, d: object) -> AutoWiSARDConfig:
    keys = {"input_bits", "tuple_size", "w_min", "w_max", "theta", "partial", "max_classes", "seed",
            "rams", "w_min_count", "w_max_count", "score", "at_cap", "bleaching"}  # fmt: skip
    # absent: the paper's "fired" score, "train" at the cap and ties to the lowest index
    c = ck.obj(d, "autowisard.config", keys, optional=frozenset({"score", "at_cap", "bleaching"}))
    theta = c["theta"]
    if not isinstance(c["partial"], bool):
        raise ck.fail("autowisard.config.partial", "true or false", c["partial"])
    score = c.get("score", "fired")
    if score not in SCORES:
        raise ck.fail("autowisard.config.score", " or ".join(f'"{s}"' for s in SCORES), score)
    bleaching = c.get("bleaching", False)
    if not isinstance(bleaching, bool):
        raise ck.fail("autowisard.config.bleaching", "true or false", bleaching)
    at_cap = c.get("at_cap", "train")
    if at_cap not in AT_CAP_RULES:
        raise ck.fail("autowisard.config.at_cap", " or ".join(f'"{s}"' for s in AT_CAP_RULES), at_cap)
    fields: dict[str, Any] = {
        "input_bits": ck.int_(c["input_bits"], "autowisard.config.input_bits", 1, 1 << 20),
        "tuple_size": ck.int_(c["tuple_size"], "autowisard.config.tuple_size", 1, 16),
        "w_min": ck.num(c["w_min"], "autowisard.config.w_min", 0, 1),
        "w_max": ck.num(c["w_max"], "autowisard.config.w_max", 0, 1),
        "theta": None if theta is None else ck.num(theta, "autowisard.config.theta", 0),
        "partial": c["partial"],
        "max_classes": ck.int_(c["max_classes"], "autowisard.config.max_classes", 1, 1 << 16),
        "seed": ck.int_(c["seed"], "autowisard.config.seed", 0, 2**64 - 1),
        "score": score,
        "at_cap": at_cap,
        "bleaching": bleaching,
    }
    try:
        cfg = AutoWiSARDConfig(**fields)
    except ValueError as e:
        raise KnowledgeError(f"{ck.source}: autowisard.config: {e}") from None
    for derived in ("rams", "w_min_count", "w_max_count"):
        if isinstance(c[derived], bool) or not isinstance(c[derived], int) or c[derived] != getattr(cfg, derived):
            raise ck.fail(
                f"autowisard.config.{derived}", f"{getattr(cfg, derived)} (derived from the config)", c[derived]
            )
    return cfg


def _q_config(ck: _Checker, d: object) -> QConfig:
    schedule = frozenset({"epsilon_end", "epsilon_cycles"})  # absent = the paper's constant epsilon
    c = ck.obj(d, "qlearning.config", {"alpha", "gamma", "epsilon", "n_actions", "max_states", "seed"} | schedule,
               optional=schedule)  # fmt: skip
    if ("epsilon_end" in c) != ("epsilon_cycles" in c):
        raise ck.fail("qlearning.config", "both epsilon_end and epsilon_cycles, or neither")
    scheduled = "epsilon_end" in c
    return QConfig(
        alpha=ck.num(c["alpha"], "qlearning.config.alpha", 0, 1),
        gamma=ck.num(c["gamma"], "qlearning.config.gamma", 0, 1),
        epsilon=ck.num(c["epsilon"], "qlearning.config.epsilon", 0, 1),
        n_actions=ck.int_(c["n_actions"], "qlearning.config.n_actions", len(ACTIONS), len(ACTIONS)),
        max_states=ck.int_(c["max_states"], "qlearning.config.max_states", 1, 1 << 16),
        seed=ck.int_(c["seed"], "qlearning.config.seed", 0, 2**64 - 1),
        epsilon_end=ck.num(c["epsilon_end"], "qlearning.config.epsilon_end", 0, 1) if scheduled else None,
        epsilon_cycles=ck.int_(c["epsilon_cycles"], "qlearning.config.epsilon_cycles", 1, 2**62) if scheduled else 0,
    )


def _load_mapping(ck: _Checker, d: object, out: np.ndarray, input_bits: int) -> None:
    rows = ck.list_(d, "autowisard.mapping", out.shape[0])
    flat = []
    for j, row in enumerate(rows):
        for k, v in enumerate(ck.list_(row, f"autowisard.mapping[{j}]", out.shape[1])):
            flat.append(ck.int_(v, f"autowisard.mapping[{j}][{k}]", 0, input_bits - 1))
    if sorted(flat[:input_bits]) != list(range(input_bits)):
        raise ck.fail("autowisard.mapping", f"its first {input_bits} positions to be a permutation of the input bits")
    out[:] = np.array(flat, dtype=np.int64).reshape(out.shape)


def load(path: str | Path, robot: str | None = None, robot_file: RobotIdentity = None, *, run_bits: int | None = None,
         other_robot: bool = False) -> SelfLearningAgent:  # fmt: skip
    """Load and validate a knowledge file; ``robot`` (if given) must match the file's robot kind, and the
    robot file it was learned on must be ``robot_file`` (:func:`check_learned_on`: ``run_bits`` is that
    robot's pattern length, None for a paper robot's 30 bits; ``other_robot`` lets another robot of the
    same kind and pattern length run it)."""
    return load_with_origin(path, robot, robot_file, run_bits=run_bits, other_robot=other_robot)[0]


def load_with_origin(
    path: str | Path, robot: str | None = None, robot_file: RobotIdentity = None, *, run_bits: int | None = None,
    other_robot: bool = False,
) -> tuple[SelfLearningAgent, str | None, dict[str, Any]]:
    """:func:`load`, and the preset and settings the file records (:func:`origin`)."""
    agent, preset, settings, _ = load_with_identity(path, robot, robot_file, run_bits=run_bits,
                                                    other_robot=other_robot)  # fmt: skip
    return agent, preset, settings


def load_with_identity(
    path: str | Path, robot: str | None = None, robot_file: RobotIdentity = None, *, run_bits: int | None = None,
    other_robot: bool = False,
) -> tuple[SelfLearningAgent, str | None, dict[str, Any], RobotIdentity]:
    """:func:`load_with_origin`, and the robot file the knowledge records it learned on (:func:`robot_identity`)."""
    data = read(path)
    agent = from_dict(data, str(path))
    learned = robot_identity(data, str(path))
    if robot is not None:
        if run_bits is None and robot != FILE_ROBOT:
            run_bits = PATTERN_BITS  # Tables 1 and 4: every paper robot's pattern
        check_learned_on(path, learned, agent.config.robot, robot_file, robot,
                         bits=(agent.config.autowisard.input_bits, run_bits), other_robot=other_robot)  # fmt: skip
    return (agent, *origin(data, str(path)), learned)


def check_learned_on(path: str | Path, learned: RobotIdentity, learned_kind: str, run: RobotIdentity, run_kind: str,
                     *, bits: tuple[int, int | None], other_robot: bool = False,
                     context: str = "") -> None:  # fmt: skip
    """Refuse knowledge learned on another robot (:func:`check_robot`) or another robot kind than the run's.

    ``bits`` are the agent's input bits and the run robot's pattern bits (None: not known). The agent can
    read the run's robot when both are of one kind (the general sensor model, or one paper body) and the
    bits agree; then the refusal says so, and ``other_robot`` (``--set knowledge.other_robot=true``) lets it
    run there. Any other robot is refused even with it, naming both robots and their bits. ``context``
    follows the refusal's own words, e.g. `` (--robot bot.yaml)``.
    """
    if learned == run and learned_kind == run_kind:
        return
    fits = learned_kind == run_kind and bits[0] == bits[1]
    if other_robot and fits:
        return  # the run records its own robot in the knowledge it writes
    was, now = _robot_name(learned, learned_kind), _robot_name(run, run_kind)
    if other_robot:
        key = "robot" if learned_kind != run_kind else "autowisard.config.input_bits"
        theirs = "unknown" if bits[1] is None else bits[1]
        raise KnowledgeError(f"{path}: {key}: learned on robot {was!r} ({KIND_TEXT[learned_kind]}, {bits[0]} pattern "
                             f"bits), not on {now!r} ({KIND_TEXT[run_kind]}, {theirs} pattern bits){context}: "
                             f"{OTHER_ROBOT}=true cannot help: it runs knowledge only on a robot of the kind it "
                             "learned on whose patterns have as many bits")  # fmt: skip
    try:
        if learned is not None or run is not None:  # a robot file on either side: told apart by name
            check_robot(path, learned, learned_kind, run, run_kind)
        if learned_kind != run_kind:
            raise KnowledgeError(f"{path}: robot: expected {run_kind!r} (the robot of this run), got "
                                 f"{learned_kind!r}")  # fmt: skip
    except KnowledgeError as e:
        hint = (f"; --set {OTHER_ROBOT}=true runs it on {now!r} all the same (its {bits[0]}-bit patterns are the "
                "ones the agent reads)") if fits else ""  # fmt: skip
        raise KnowledgeError(f"{e}{context}{hint}") from None


def brick_refusal(path: str | Path) -> str | None:
    """What the brick controllers say of the knowledge file at ``path``: None if they run it, else their refusal.

    It is the ev3dev controller's own loader (``wisardq/bricks/wisardq_brick.py``, the file
    ``wisardq export`` copies to the brick), run here on the file; the leJOS controller refuses the
    same files (conformance/README.md §9 and §11). A pairing beyond the paper's is refused naming its
    key, e.g. ``k.json: reward: "intrinsic" is not run on this brick (it runs the reward table of
    Tables 2 and 5; learn it with wisardq run --reward table)``.
    """
    brick = _brick_controller()
    try:
        brick.load(str(path), robot="ev3")
    except brick.KnowledgeError as e:
        return str(e)
    return None


@functools.cache
def _brick_controller() -> ModuleType:
    """The ev3dev controller module, loaded from its file as the brick runs it (it is not a package)."""
    from importlib import resources

    with resources.as_file(resources.files("wisardq").joinpath("bricks/wisardq_brick.py")) as file:
        spec = importlib.util.spec_from_file_location("wisardq_brick", file)
        assert spec is not None and spec.loader is not None
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
    return module


def check_room_to_run(agent: SelfLearningAgent, cycles: int, source: str = "the agent") -> None:
    """Refuse, before it starts, a run of ``cycles`` cycles that could write what :func:`from_dict` refuses.

    RAM cells, class counts and cap events saturate at the loader's bounds (autowisard_kernels), so
    they need no check. Each cycle adds 1 to the steps of an epsilon schedule. Q-values cannot grow
    without bound: with alpha in [0, 1] and gamma < 1, Watkins' update is a contraction, so no value
    ever passes M = max(the largest |Q| now, R / (1 - gamma)) for rewards within R (|new| <=
    (1 - alpha) M + alpha (R + gamma M) <= M). Only the roundings of each update can creep past M,
    by at most a few ulps per cycle. With gamma = 1 there is no such bound, and each cycle may move a
    value by R.
    """
    q = agent.q
    if q.steps + cycles > MAX_COUNT:
        raise KnowledgeError(
            f"{source}: qlearning.steps is at {q.steps}, and {cycles} cycles could take it past its limit"
            f" {MAX_COUNT}; at most {max(MAX_COUNT - q.steps, 0)} cycles"
        )
    q_now = float(np.abs(q.table[: q.n_states]).max(initial=0.0))
    cfg = agent.config
    if cfg.reward == "intrinsic":  # |r| <= block + place / sqrt(1) + novelty
        reward = cfg.intrinsic.block + cfg.intrinsic.place + cfg.intrinsic.novelty
    else:
        reward = max(abs(v) for v in cfg.rewards.to_dict().values())
    rounding = 2.0**-50  # relative growth one update's roundings can add, at most
    if q.config.gamma < 1.0:
        ceiling = max(q_now, reward / (1.0 - q.config.gamma))
        worst = ceiling * (1.0 + cycles * rounding)
        # the room only when refusing: then ceiling is near the limit (with no rewards and no values it is 0)
        room = max(int((MAX_Q_VALUE / ceiling - 1.0) / rounding), 0) if worst > MAX_Q_VALUE else cycles
    else:
        per_cycle = reward + MAX_Q_VALUE * rounding
        worst, room = q_now + cycles * per_cycle, max(int((MAX_Q_VALUE - q_now) / per_cycle), 0)
    if worst > MAX_Q_VALUE:
        raise KnowledgeError(
            f"{source}: the largest |Q-value| is {q_now!r} and rewards reach {reward!r}; {cycles} cycles could take"
            f" a Q-value past the limit {MAX_Q_VALUE:g}; at most {room} cycles"
        )
