#!/usr/bin/env python3
"""wisardq on the EV3 brick (ev3dev-stretch, Python 3.5, python-ev3dev2 2.1).

A stand-alone copy of the wisardq self-learning loop: AutoWiSARD invents the robot's states from
30-bit sensor patterns, Q-learning learns what to do in each (seed paper, Figure 7). It decides
bit for bit as wisardq does (conformance/README.md is the specification; the tests in
tests/brick_ev3dev replay every vector in conformance/), and it reads and writes the same
knowledge file as wisardq.knowledge, so knowledge moves from the simulator to the brick and back.

    python3 wisardq_brick.py --preset paper-ev3 --cycles 250 --seed 7 --knowledge-out k.json
    python3 wisardq_brick.py --knowledge-in k.json --cycles 250 --knowledge-out k2.json
    python3 wisardq_brick.py --sim 127.0.0.1:8765 --preset paper-ev3 --cycles 250 --seed 7 \
        --knowledge-out k.json          # drive a robot served by `wisardq serve` instead
    WISARDQ_TOKEN=... python3 wisardq_brick.py --sim 192.168.0.10:8765 ...   # a server with a token

Python 3.5 syntax, stdlib only; python-ev3dev2 is imported by the hardware adapter alone, so the
learners run (and are tested) anywhere. Integers are Python ints masked to 64 bits; every float
operation is written in the specification's order.

Exit codes (docs/ev3dev.md): 0 done; 1 the simulator or its protocol failed; 2 bad input
(arguments, knowledge file, simulator address or token); 3 a hardware fault (a device missing
at start or unplugged mid-run, a stall that persists); 4 the battery is low; 128 + the signal
when stopped by one: 129 SIGHUP (the ssh session dropped), 130 SIGINT (Ctrl-C), 143 SIGTERM;
74 (EX_IOERR) the knowledge file could not be written because the disk is full, the file is
larger than `ulimit -f` allows, a quota is exceeded or the file system is read-only (ENOSPC,
EFBIG, EDQUOT, EROFS): one line says so, and an old file at that path is left as it was.
After a start, on every one of them the motors brake and then coast, and the knowledge of the
last whole cycle is written (atomically) - unless nothing was learned yet (the failure came
before the first reading) or a second Ctrl-C gave up at once. Output errors (a closed terminal)
never stop a run or its saving: the lines are lost, nothing else.
"""

import argparse
import errno
import json
import math
import os
import re
import signal
import socket
import sys
import tempfile
import time

VERSION = "0.1.0"

# -- 1. SplitMix64 and its recipes (conformance/README.md §1) ------------------------------------
MASK64 = 0xFFFFFFFFFFFFFFFF
GOLDEN = 0x9E3779B97F4A7C15
MIX1 = 0xBF58476D1CE4E5B9
MIX2 = 0x94D049BB133111EB
STREAM = 0xD1B54A32D192ED03
TWO_POW_63 = 1 << 63
TWO_POW_M53 = 1.0 / 9007199254740992.0  # 2^-53, exact

AUTOWISARD_STREAM = 1
QLEARNING_STREAM = 2


def mix64(z):
    z = ((z ^ (z >> 30)) * MIX1) & MASK64
    z = ((z ^ (z >> 27)) * MIX2) & MASK64
    return z ^ (z >> 31)


def derive_seed(seed, stream):
    return mix64((seed + stream * STREAM) & MASK64)


def state_to_hex(state):
    return "0x%016x" % (state & MASK64)


_HEX_STATE = re.compile(r"^0x[0-9a-f]{16}\Z")  # lower-case only, as written (conformance/README.md)


def state_from_hex(text):
    if not isinstance(text, str) or not _HEX_STATE.match(text):
        raise ValueError("expected a generator state like '0x0123456789abcdef', got %s" % _shown(text))
    return int(text[2:], 16)


class SplitMix64(object):
    """The portable generator; ``state`` is the u64 ``x`` of the specification."""

    __slots__ = ("state",)

    def __init__(self, state):
        self.state = state & MASK64

    def next_u64(self):
        x = (self.state + GOLDEN) & MASK64
        self.state = x
        z = ((x ^ (x >> 30)) * MIX1) & MASK64
        z = ((z ^ (z >> 27)) * MIX2) & MASK64
        return z ^ (z >> 31)

    def random(self):
        # the top 53 bits times 2^-53: the int converts to a double exactly, the product is exact
        return (self.next_u64() >> 11) * TWO_POW_M53

    def below(self, k):
        if k < 1:
            raise ValueError("below(k) needs k >= 1, got %r" % (k,))
        limit = TWO_POW_63 - (TWO_POW_63 % k)
        while True:
            r = self.next_u64() >> 1
            if r < limit:
                return r % k

    def shuffle(self, a):
        for i in range(len(a) - 1, 0, -1):
            j = self.below(i + 1)
            a[i], a[j] = a[j], a[i]

    def permutation(self, n):
        a = list(range(n))
        self.shuffle(a)
        return a


# -- 2. Patterns: Table 1 (sonar13) and Table 4 (ev3) ------------------------------------------
PATTERN_BITS = 30

# Table 1 as (sensor, is_le) per cell, row-major; None = fixed 0.
TABLE1 = (
    (5, True), (0, False), (6, True), (7, True), (12, False),
    (4, True), (1, False), None, (8, True), (11, False),
    (3, True), (2, False), None, (9, True), (10, False),
    (2, True), (3, False), None, (10, True), (9, False),
    (1, True), (4, False), None, (11, True), (8, False),
    (0, True), (5, False), (6, False), (12, True), (7, False),
)

# Table 4, verbatim: L/R touch, X = ultrasonic under 30 cm, Y = not X, 0 = fixed 0.
TABLE4 = "LLL00" "L00XX" "LX0XR" "XX00R" "0YRRR" "YYYYY"
EV3_OBSTACLE_CM = 30.0
NO_ECHO_CM = 255.0  # EV3 US-DIST-CM without an echo


def encode_sonar13(ranges, threshold):
    """Table 1: 13 ranges S0 (+90°, left) .. S12 (-90°, right); NaN/negative/None = no echo."""
    if len(ranges) != 13:
        raise ValueError("sonar13 needs 13 ranges S0..S12, got %d" % len(ranges))
    near = []
    for d in ranges:
        near.append(d is not None and d <= threshold and d >= 0.0)  # NaN compares False
    out = []
    for cell in TABLE1:
        if cell is None:
            out.append(0)
        else:
            out.append(1 if near[cell[0]] == cell[1] else 0)
    return out


def ev3_obstacle(distance_cm, obstacle_cm):
    """Strictly under the threshold; NaN and negative never are."""
    return distance_cm >= 0.0 and distance_cm < obstacle_cm


def encode_ev3(distance_cm, touch_left, touch_right, obstacle_cm=EV3_OBSTACLE_CM):
    """Table 4: ultrasonic distance (cm), front-left and front-right touch -> 30 bits."""
    x = ev3_obstacle(distance_cm, obstacle_cm)
    values = {"L": bool(touch_left), "R": bool(touch_right), "X": x, "Y": not x, "0": False}
    return [1 if values[ch] else 0 for ch in TABLE4]


# -- 3. The tuple mapping ---------------------------------------------------------------------
def n_rams(input_bits, tuple_size):
    return -(-input_bits // tuple_size)


def make_mapping(input_bits, tuple_size, rng):
    n = n_rams(input_bits, tuple_size)
    flat = rng.permutation(input_bits)
    while len(flat) < n * tuple_size:  # complete addressing when n does not divide L
        flat.append(rng.below(input_bits))
    return [flat[j * tuple_size:(j + 1) * tuple_size] for j in range(n)]


def window_count(fraction, rams):
    return int(math.floor(fraction * rams + 0.5))


# -- 4. AutoWiSARD (seed paper Figure 6) ------------------------------------------------------
CREATED, TRAINED, RECOGNIZED = "created", "trained", "recognized"


class AutoWiSARD(object):
    """Unsupervised online WiSARD. Class c is one flat list of N * 2^n counters (RAM j at j * 2^n).

    Counters saturate, as wisardq's do, at the bounds the knowledge readers accept (section 8): a
    cell at MAX_COUNTER, a class count and the cap events at MAX_COUNT.

    :param config: the validated ``autowisard.config`` dict (see :func:`check_agent_config`).
    :param mapping, rng_state: given when continuing from a knowledge file; else drawn from the seed.
    """

    def __init__(self, config, mapping=None, rng_state=None):
        self.config = config
        self.n = config["tuple_size"]
        self.rams_n = config["rams"]
        self.cells = 1 << self.n
        self.w_min = config["w_min_count"]
        self.w_max = config["w_max_count"]
        self.theta = config["theta"]  # None = infinity
        self.partial = config["partial"]
        self.max_classes = config["max_classes"]
        if rng_state is None:
            self.rng = SplitMix64(derive_seed(config["seed"], AUTOWISARD_STREAM))
            self.mapping = make_mapping(config["input_bits"], self.n, self.rng)
        else:
            self.rng = SplitMix64(rng_state)
            self.mapping = mapping
        self.classes = []  # flat counter lists
        self.counts = []
        self.cap_events = 0

    @property
    def n_classes(self):
        return len(self.classes)

    def _index(self, bits):
        """The flat counter index each RAM reads for a pattern: j * 2^n + addr_j(x)."""
        out = []
        base = 0
        for row in self.mapping:
            a = 0
            k = 1
            for i in row:
                if bits[i]:
                    a += k
                k <<= 1
            out.append(base + a)
            base += self.cells
        return out

    def _best(self, idx):
        best, best_r = -1, -1
        for c, ram in enumerate(self.classes):
            r = 0
            for i in idx:
                if ram[i]:
                    r += 1
            if r > best_r:  # ties -> lowest index
                best, best_r = c, r
        return best, best_r

    def classify(self, bits):
        if not self.classes:
            return -1
        return self._best(self._index(bits))[0]

    def learn(self, bits):
        """(state, "created" | "trained" | "recognized")."""
        idx = self._index(bits)
        if not self.classes:
            return self._create(idx), CREATED
        b, r = self._best(idx)
        if r >= self.w_max:
            return b, RECOGNIZED
        n = self.rams_n
        if self.theta is None:
            need = self.w_min
        else:
            need = self.w_min + (n * float(self.counts[b])) / self.theta  # doubles, as wisardq (up to 2^62)
            if need > n:
                need = n
        if r <= self.w_min or r < need:
            if len(self.classes) < self.max_classes:
                return self._create(idx), CREATED
            if self.cap_events < MAX_COUNT:  # cap reached: train the best instead
                self.cap_events += 1
        self._train(b, idx, r)
        return b, TRAINED

    def _create(self, idx):
        ram = [0] * (self.rams_n * self.cells)
        for i in idx:
            ram[i] += 1
        self.classes.append(ram)
        self.counts.append(1)
        return len(self.classes) - 1

    def _train(self, b, idx, r):
        ram = self.classes[b]
        if not self.partial:
            for i in idx:
                if ram[i] < MAX_COUNTER:  # saturate like wisardq's uint32 cells (a wrap would forget)
                    ram[i] += 1
        else:
            idle = [j for j in range(len(idx)) if ram[idx[j]] == 0]
            m = len(idle)
            k = min(self.w_max - r, m)
            for i in range(k):
                p = i + self.rng.below(m - i)
                idle[i], idle[p] = idle[p], idle[i]
                ram[idx[idle[i]]] += 1  # an idle cell is 0: far from MAX_COUNTER
        if self.counts[b] < MAX_COUNT:
            self.counts[b] += 1

    def cells_of(self, c):
        """[[ram, address, value], ...] of the non-zero cells, ascending (ram, address)."""
        out = []
        cells = self.cells
        for i, v in enumerate(self.classes[c]):
            if v:
                out.append([i // cells, i % cells, v])
        return out


# -- 5. Q-learning and rewards (Tables 2, 3, 5, 6) ----------------------------------------------
FORWARD, SPIN_LEFT, SPIN_RIGHT = 0, 1, 2
ACTIONS = ["forward", "spin_left", "spin_right"]
NO_SPIN = -1


def epsilon_at(epsilon, epsilon_end, epsilon_cycles, steps):
    """The exploration rate of action number ``steps`` (0-based): constant when epsilon_cycles <= 0,
    else annealed linearly to epsilon_end over epsilon_cycles actions (conformance/README.md §5)."""
    if epsilon_cycles <= 0:
        return epsilon
    if steps >= epsilon_cycles:
        return epsilon_end
    return epsilon_end + (epsilon - epsilon_end) * (1.0 - float(steps) / float(epsilon_cycles))


class QLearner(object):
    def __init__(self, config, rng_state=None):
        self.config = config
        self.alpha = config["alpha"]
        self.gamma = config["gamma"]
        self.epsilon = config["epsilon"]
        # the optional schedule (absent = the paper's constant epsilon)
        self.epsilon_end = config.get("epsilon_end", self.epsilon)
        self.epsilon_cycles = config.get("epsilon_cycles", 0)
        self.scheduled = "epsilon_end" in config
        self.n_actions = config["n_actions"]
        if rng_state is None:
            rng_state = derive_seed(config["seed"], QLEARNING_STREAM)
        self.rng = SplitMix64(rng_state)
        self.table = []
        self.steps = 0  # actions chosen so far in the learner's life (the schedule's clock)

    def ensure_state(self, s):
        while len(self.table) <= s:
            self.table.append([0.0] * self.n_actions)

    def current_epsilon(self):
        """The exploration rate of the next action."""
        return epsilon_at(self.epsilon, self.epsilon_end, self.epsilon_cycles, self.steps)

    def act(self, s):
        epsilon = self.current_epsilon()
        self.steps += 1
        if self.rng.random() < epsilon:
            return self.rng.below(self.n_actions)
        row = self.table[s]
        best = 0
        for a in range(1, self.n_actions):
            if row[a] > row[best]:
                best = a
        return best

    def update(self, s, a, r, s_next):
        nxt = self.table[s_next]
        m = nxt[0]
        for b in range(1, self.n_actions):
            if nxt[b] > m:
                m = nxt[b]
        target = r + self.gamma * m
        delta = target - self.table[s][a]
        self.table[s][a] = self.table[s][a] + self.alpha * delta


def reward(rewards, action, last_spin, hit):
    """Table 2 / Table 5: forward hit or free; a spin the same way as the last one or the opposite."""
    if action == FORWARD:
        return rewards["hit"] if hit else rewards["forward"]
    if last_spin == NO_SPIN or last_spin == action:
        return rewards["spin_same"]
    return rewards["spin_opposite"]


# -- presets (wisardq.config.presets, calibrated in docs/calibration.md; a test checks they equal wisardq's) --
def _preset(robot, threshold, epsilon, rewards, w_min=0.7, w_max=0.87, max_classes=128, schedule=None):
    """``schedule`` = (epsilon_end, epsilon_cycles) for an annealed epsilon, None for the paper's constant."""
    q = {"alpha": 0.1, "gamma": 0.9, "epsilon": epsilon, "n_actions": 3, "max_states": max_classes, "seed": 0}
    if schedule is not None:
        q["epsilon_end"], q["epsilon_cycles"] = schedule
    return {
        "robot": robot,
        "encoder": {"kind": robot, "threshold": threshold},
        "autowisard": {"input_bits": 30, "tuple_size": 2, "w_min": w_min, "w_max": w_max, "theta": None,
                       "partial": False, "max_classes": max_classes, "seed": 0},
        "qlearning": q,
        "rewards": rewards,
    }


PRESETS = {
    # §IV: Table 1 encoding (0.08 m), Table 2 rewards, Table 3 parameters.
    "paper-sim": _preset("sonar13", 0.08, 0.1,
                         {"hit": -0.7, "forward": 1.0, "spin_same": -0.1, "spin_opposite": -0.3}),
    # §V: Table 4 encoding (30 cm), Table 5 rewards (Table 2's row order), Table 6 parameters.
    "paper-ev3": _preset("ev3", EV3_OBSTACLE_CM, 0.2,
                         {"hit": -3.0, "forward": 3.0, "spin_same": 0.5, "spin_opposite": 0.05}),
    # Beyond the paper (docs/calibration.md): epsilon annealed over 10,000 actions.
    # nav: a finer window (14, 15 of 15 RAMs), 512 classes, nav rewards, epsilon to 0.005 (a sonar13 robot: --sim).
    "nav": _preset("sonar13", 0.08, 0.1,
                   {"hit": -5.0, "forward": 1.0, "spin_same": -0.3, "spin_opposite": -0.5},
                   w_min=0.9, w_max=1.0, max_classes=512, schedule=(0.005, 10000)),
    # nav-ev3: the paper's window, ultrasonic under 25 cm, spins that cost, epsilon to 0.02.
    "nav-ev3": _preset("ev3", 25.0, 0.2,
                       {"hit": -10.0, "forward": 3.0, "spin_same": -0.3, "spin_opposite": -0.9},
                       schedule=(0.02, 10000)),
}


def preset_config(name, seed):
    """The preset's AgentConfig dict with both learners seeded from ``seed`` (validated)."""
    if name not in PRESETS:
        raise KnowledgeError("unknown preset %r; expected one of: %s" % (name, ", ".join(sorted(PRESETS))))
    base = PRESETS[name]
    cfg = json.loads(json.dumps(base))  # a deep copy
    cfg["autowisard"]["seed"] = seed
    cfg["qlearning"]["seed"] = seed
    aw = cfg["autowisard"]
    rams = n_rams(aw["input_bits"], aw["tuple_size"])
    aw["rams"] = rams
    aw["w_min_count"] = window_count(aw["w_min"], rams)
    aw["w_max_count"] = window_count(aw["w_max"], rams)
    return check_agent_config(cfg, "preset " + name)


# -- 6. The agent: the Figure 7 loop on bit patterns -------------------------------------------
class Agent(object):
    """AutoWiSARD + Q-learning, as wisardq.agent.SelfLearningAgent.

    :param config: a validated AgentConfig dict (robot, encoder, autowisard, qlearning, rewards).
    """

    def __init__(self, config, _restore=None):
        self.config = config
        self.rewards = config["rewards"]
        if _restore is None:
            self.autowisard = AutoWiSARD(config["autowisard"])
            self.q = QLearner(config["qlearning"])
        else:
            self.autowisard = AutoWiSARD(config["autowisard"], _restore["mapping"], _restore["aw_rng"])
            self.q = QLearner(config["qlearning"], _restore["q_rng"])
        self.last_spin = NO_SPIN
        self.state = -1
        self.events = {CREATED: 0, TRAINED: 0, RECOGNIZED: 0}
        self.origin = {}  # the file's "preset" and "settings", written back unchanged (not used here)

    def encode(self, reading):
        """A reading -> 30 bits: (distance_cm, touch_left, touch_right) for ev3, 13 ranges for sonar13."""
        enc = self.config["encoder"]
        if enc["kind"] == "ev3":
            return encode_ev3(reading[0], reading[1], reading[2], enc["threshold"])
        return encode_sonar13(reading, enc["threshold"])

    def start(self, bits):
        return self._learn(bits)

    def act(self):
        if self.state < 0:
            raise RuntimeError("start() with a first reading before act()")
        return self.q.act(self.state)

    def feedback(self, action, hit, next_bits):
        """Reward the action, learn the new pattern, update Q: (reward, next state, event)."""
        r = reward(self.rewards, action, self.last_spin, bool(hit and action == FORWARD))
        if action == SPIN_LEFT or action == SPIN_RIGHT:
            self.last_spin = action
        s = self.state
        s_next, event = self._learn(next_bits)
        self.q.update(s, action, r, s_next)
        return r, s_next, event

    def _learn(self, bits):
        s, event = self.autowisard.learn(bits)
        self.q.ensure_state(s)
        self.events[event] += 1
        self.state = s
        return s, event

    @property
    def n_states(self):
        return self.autowisard.n_classes


# -- 8. The knowledge file (src/wisardq/knowledge.py) -------------------------------------------
FORMAT = "wisardq-knowledge"
FORMAT_VERSION = 1
MAX_FILE_BYTES = 64 * 1024 * 1024
MAX_COUNTER = 2 ** 32 - 1  # a RAM cell (wisardq's uint32)
MAX_COUNT = 2 ** 62  # class counts, cap events and steps (wisardq's int64, with room to spare)
# Q-values and rewards: finite and at most this large, as wisardq.knowledge (MAX_Q_VALUE, MAX_REWARD)
MAX_Q_VALUE = 1e12
MAX_REWARD = 1e6
ROBOTS = ("sonar13", "ev3")


class KnowledgeError(ValueError):
    """Bad input: the message names the file, the key and what was expected."""


def _shown(v):
    s = repr(v)
    return s if len(s) <= 60 else s[:57] + "..."


class _Checker(object):
    def __init__(self, source):
        self.source = source

    def fail(self, key, expected, got=None):
        tail = ", got %s" % _shown(got) if got is not None else ""
        return KnowledgeError("%s: %s: expected %s%s" % (self.source, key, expected, tail))

    def obj(self, d, key, keys, optional=()):
        if not isinstance(d, dict):
            raise self.fail(key, "an object", type(d).__name__)
        missing = sorted(set(keys) - set(optional) - set(d))
        if missing:
            raise self.fail(key, "the key(s) " + ", ".join(missing))
        unknown = sorted(set(d) - set(keys))
        if unknown:
            raise self.fail(key, "only the keys %s; unknown: %s" % (", ".join(sorted(keys)), ", ".join(unknown)))
        return d

    def int_(self, v, key, lo, hi):
        if isinstance(v, bool) or not isinstance(v, int) or not lo <= v <= hi:
            raise self.fail(key, "an integer in [%d, %d]" % (lo, hi), v)
        return v

    def num(self, v, key, lo=-float("inf"), hi=float("inf")):
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not _finite(v) or not lo <= v <= hi:
            raise self.fail(key, "a finite number in [%s, %s]" % (lo, hi), v)
        if isinstance(v, int) and float(v) != v:  # 2**62 + 1 would load as 2**62: refuse, never round
            raise self.fail(key, "a number a double holds exactly", v)
        return float(v)

    def list_(self, v, key, length=None, max_len=1 << 24):
        if not isinstance(v, list):
            raise self.fail(key, "a list", type(v).__name__)
        if length is not None and len(v) != length:
            raise self.fail(key, "a list of %d items" % length, "%d items" % len(v))
        if len(v) > max_len:
            raise self.fail(key, "at most %d items" % max_len, "%d items" % len(v))
        return v

    def str_(self, v, key, choices):
        if not isinstance(v, str) or v not in choices:
            raise self.fail(key, "one of " + ", ".join(choices), v)
        return v

    def bool_(self, v, key):
        if not isinstance(v, bool):
            raise self.fail(key, "true or false", v)
        return v


def _is_int(v):
    """A JSON integer: not a bool (True == 1) and not a float (1.0 == 1)."""
    return isinstance(v, int) and not isinstance(v, bool)


def _finite(v):
    return not (isinstance(v, float) and (math.isnan(v) or math.isinf(v)))


def check_agent_config(d, source):
    """Validate an AgentConfig dict (the ``config`` of a vector, or the parts of a knowledge file)."""
    ck = _Checker(source)
    top = ck.obj(d, "config", ("robot", "encoder", "autowisard", "qlearning", "rewards"))
    robot = ck.str_(top["robot"], "robot", ROBOTS)
    enc = ck.obj(top["encoder"], "encoder", ("kind", "threshold"))
    encoder = {"kind": ck.str_(enc["kind"], "encoder.kind", ROBOTS),
               "threshold": ck.num(enc["threshold"], "encoder.threshold", 0)}
    if encoder["kind"] != robot:
        raise ck.fail("encoder.kind", "%r to match robot" % robot, encoder["kind"])
    if not encoder["threshold"] > 0:
        raise ck.fail("encoder.threshold", "a positive number", enc["threshold"])
    aw = _check_autowisard_config(ck, top["autowisard"])
    if aw["input_bits"] != PATTERN_BITS:
        raise ck.fail("autowisard.config.input_bits", "%d for the %s encoder" % (PATTERN_BITS, robot),
                      aw["input_bits"])
    q = _check_q_config(ck, top["qlearning"])
    if q["max_states"] != aw["max_classes"]:
        raise ck.fail("qlearning.config.max_states",
                      "%d, the autowisard.config.max_classes (one Q row per state)" % aw["max_classes"],
                      q["max_states"])
    rw = ck.obj(top["rewards"], "qlearning.rewards", ("hit", "forward", "spin_same", "spin_opposite"))
    rewards = {}
    for k in ("hit", "forward", "spin_same", "spin_opposite"):
        rewards[k] = ck.num(rw[k], "qlearning.rewards." + k, -MAX_REWARD, MAX_REWARD)
    return {"robot": robot, "encoder": encoder, "autowisard": aw, "qlearning": q, "rewards": rewards}


def _check_autowisard_config(ck, d):
    c = ck.obj(d, "autowisard.config", ("input_bits", "tuple_size", "w_min", "w_max", "theta", "partial",
                                        "max_classes", "seed", "rams", "w_min_count", "w_max_count"))
    key = "autowisard.config."
    out = {
        "input_bits": ck.int_(c["input_bits"], key + "input_bits", 1, 1 << 20),
        "tuple_size": ck.int_(c["tuple_size"], key + "tuple_size", 1, 16),
        "w_min": ck.num(c["w_min"], key + "w_min", 0, 1),
        "w_max": ck.num(c["w_max"], key + "w_max", 0, 1),
        "theta": None if c["theta"] is None else ck.num(c["theta"], key + "theta", 0),
        "partial": ck.bool_(c["partial"], key + "partial"),
        "max_classes": ck.int_(c["max_classes"], key + "max_classes", 1, 1 << 16),
        "seed": ck.int_(c["seed"], key + "seed", 0, MASK64),
    }
    if out["theta"] is not None and not out["theta"] > 0:
        raise ck.fail(key + "theta", "a positive number or null (always train)", c["theta"])
    rams = n_rams(out["input_bits"], out["tuple_size"])
    derived = {"rams": rams, "w_min_count": window_count(out["w_min"], rams),
               "w_max_count": window_count(out["w_max"], rams)}
    for name in ("rams", "w_min_count", "w_max_count"):
        if not _is_int(c[name]) or c[name] != derived[name]:  # 15.0 is not a RAM count
            raise ck.fail(key + name, "%d (derived from the config)" % derived[name], c[name])
        out[name] = derived[name]
    if not out["w_min_count"] < out["w_max_count"]:
        raise ck.fail(key + "w_min", "W_min < W_max as RAM counts (%d, %d of %d RAMs)"
                      % (out["w_min_count"], out["w_max_count"], rams))
    if out["w_max_count"] < 1:
        raise ck.fail(key + "w_max", "W_max >= 1 RAM", c["w_max"])
    return out


SCHEDULE_KEYS = ("epsilon_end", "epsilon_cycles")  # optional: absent = the paper's constant epsilon


def _check_q_config(ck, d):
    c = ck.obj(d, "qlearning.config", ("alpha", "gamma", "epsilon", "n_actions", "max_states", "seed")
               + SCHEDULE_KEYS, optional=SCHEDULE_KEYS)
    if ("epsilon_end" in c) != ("epsilon_cycles" in c):
        raise ck.fail("qlearning.config", "both epsilon_end and epsilon_cycles, or neither")
    key = "qlearning.config."
    out = {
        "alpha": ck.num(c["alpha"], key + "alpha", 0, 1),
        "gamma": ck.num(c["gamma"], key + "gamma", 0, 1),
        "epsilon": ck.num(c["epsilon"], key + "epsilon", 0, 1),
        "n_actions": ck.int_(c["n_actions"], key + "n_actions", 3, 3),
        "max_states": ck.int_(c["max_states"], key + "max_states", 1, 1 << 16),
        "seed": ck.int_(c["seed"], key + "seed", 0, MASK64),
    }
    if "epsilon_end" in c:
        out["epsilon_end"] = ck.num(c["epsilon_end"], key + "epsilon_end", 0, 1)
        out["epsilon_cycles"] = ck.int_(c["epsilon_cycles"], key + "epsilon_cycles", 1, 2 ** 62)
    return out


def to_dict(agent):
    """The knowledge dict, the same layout (and, written by :func:`dumps`, the same bytes) as wisardq's."""
    aw, q, cfg = agent.autowisard, agent.q, agent.config
    d = {
        "format": FORMAT,
        "version": FORMAT_VERSION,
        "robot": cfg["robot"],
        "encoder": {"kind": cfg["encoder"]["kind"], "threshold": cfg["encoder"]["threshold"]},
        "autowisard": {
            "config": dict(aw.config),
            "mapping": [list(row) for row in aw.mapping],
            "classes": [aw.cells_of(c) for c in range(aw.n_classes)],
            "counts": list(aw.counts),
            "cap_events": aw.cap_events,
        },
        "qlearning": {
            "config": dict(q.config),
            "actions": list(ACTIONS),
            "rewards": dict(cfg["rewards"]),
            "table": [list(row) for row in q.table],
            "last_spin": agent.last_spin,
        },
        "rng": {"autowisard": state_to_hex(aw.rng.state), "qlearning": state_to_hex(q.rng.state)},
    }
    if q.scheduled:  # the schedule's clock, only with a schedule (as wisardq writes it)
        d["qlearning"]["steps"] = q.steps
    d.update(agent.origin)
    return d


def dumps(data):
    return json.dumps(data, indent=1, sort_keys=True, allow_nan=False) + "\n"


def write_atomic(path, text):
    """Readers see the old file or the new one, never half: temp file, fsync, os.replace."""
    directory = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(prefix="." + os.path.basename(path) + ".", suffix=".tmp", dir=directory)
    try:
        umask = os.umask(0)
        os.umask(umask)
        os.fchmod(fd, 0o666 & ~umask)  # mkstemp makes 0600; give what open() would
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise
    try:
        dir_fd = os.open(directory, os.O_RDONLY)
        try:
            os.fsync(dir_fd)
        finally:
            os.close(dir_fd)
    except OSError as e:
        e.replaced = True  # the new file is in place already; only its folder entry may not be on the disk
        raise


def save(path, agent):
    write_atomic(path, dumps(to_dict(agent)))


def _reject_constant(name):
    raise ValueError("%s is not a number JSON allows" % name)


def parse(text, source):
    try:
        data = json.loads(text, parse_constant=_reject_constant)
    except RecursionError:
        raise KnowledgeError("%s: nested too deeply to be a knowledge file" % source)
    except ValueError as e:
        raise KnowledgeError("%s: not valid JSON (%s)" % (source, e))
    if not isinstance(data, dict):
        raise KnowledgeError("%s: expected a JSON object at the top level" % source)
    return data


def read(path):
    try:
        if os.path.isdir(path):
            raise KnowledgeError("%s: is a directory, expected a knowledge file" % path)
        size = os.path.getsize(path)
        if size > MAX_FILE_BYTES:
            raise KnowledgeError("%s: %d bytes is larger than the %d-byte limit for knowledge"
                                 % (path, size, MAX_FILE_BYTES))
        with open(path, "rb") as f:
            raw = f.read()
    except KnowledgeError:
        raise
    except (IOError, OSError) as e:
        if getattr(e, "errno", None) == 2:
            raise KnowledgeError("%s: no such knowledge file" % path)
        raise KnowledgeError("%s: cannot read (%s)" % (path, e.strerror or e))
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise KnowledgeError("%s: not UTF-8 text" % path)
    return parse(text, path)


def from_dict(data, source="<knowledge>"):
    """Validate a knowledge dict and rebuild the agent that wrote it."""
    ck = _Checker(source)
    _refuse_other_pairings(data, source)
    keys = TOP_KEYS + tuple(k for k in ORIGIN_KEYS if isinstance(data, dict) and k in data)
    top = ck.obj(data, "(top level)", keys)
    origin = _check_origin(ck, top)
    if top["format"] != FORMAT:
        raise ck.fail("format", repr(FORMAT), top["format"])
    if not _is_int(top["version"]) or top["version"] != FORMAT_VERSION:  # not true, not 1.0
        raise ck.fail("version", "%d (this controller reads version %d)" % (FORMAT_VERSION, FORMAT_VERSION),
                      top["version"])
    awd = ck.obj(top["autowisard"], "autowisard", ("config", "mapping", "classes", "counts", "cap_events"))
    qd = ck.obj(top["qlearning"], "qlearning", ("config", "actions", "rewards", "table", "last_spin", "steps"),
                optional=("steps",))
    config = check_agent_config({"robot": top["robot"], "encoder": top["encoder"], "autowisard": awd["config"],
                                 "qlearning": qd["config"], "rewards": qd["rewards"]}, source)
    awc, qc = config["autowisard"], config["qlearning"]
    if ("epsilon_end" in qc) != ("steps" in qd):
        raise ck.fail("qlearning.steps", "present exactly when qlearning.config has an epsilon schedule")
    actions = ck.list_(qd["actions"], "qlearning.actions", qc["n_actions"])
    if actions != ACTIONS:
        raise ck.fail("qlearning.actions", json.dumps(ACTIONS), actions)

    rng = ck.obj(top["rng"], "rng", ("autowisard", "qlearning"))
    states = {}
    for name in ("autowisard", "qlearning"):
        try:
            states[name] = state_from_hex(rng[name])
        except ValueError as e:
            raise KnowledgeError("%s: rng.%s: %s" % (source, name, e))

    mapping = _check_mapping(ck, awd["mapping"], awc)
    agent = Agent(config, {"mapping": mapping, "aw_rng": states["autowisard"], "q_rng": states["qlearning"]})
    aw = agent.autowisard
    classes = ck.list_(awd["classes"], "autowisard.classes", max_len=awc["max_classes"])
    counts = ck.list_(awd["counts"], "autowisard.counts", len(classes))
    cells = 1 << awc["tuple_size"]
    for c, cl in enumerate(classes):
        key = "autowisard.classes[%d]" % c
        ram = [0] * (awc["rams"] * cells)
        for i, cell in enumerate(ck.list_(cl, key, max_len=awc["rams"] * cells)):
            ck.list_(cell, "%s[%d]" % (key, i), 3)
            j = ck.int_(cell[0], "%s[%d][0] (ram)" % (key, i), 0, awc["rams"] - 1)
            a = ck.int_(cell[1], "%s[%d][1] (address)" % (key, i), 0, cells - 1)
            v = ck.int_(cell[2], "%s[%d][2] (value)" % (key, i), 1, MAX_COUNTER)
            if ram[j * cells + a]:
                raise ck.fail("%s[%d]" % (key, i), "each (ram, address) cell once", [j, a])
            ram[j * cells + a] = v
        aw.classes.append(ram)
        aw.counts.append(ck.int_(counts[c], "autowisard.counts[%d]" % c, 1, MAX_COUNT))
    aw.cap_events = ck.int_(awd["cap_events"], "autowisard.cap_events", 0, MAX_COUNT)

    table = ck.list_(qd["table"], "qlearning.table", len(classes))
    for s, row in enumerate(table):
        vals = ck.list_(row, "qlearning.table[%d]" % s, qc["n_actions"])
        agent.q.table.append([ck.num(v, "qlearning.table[%d][%d]" % (s, a), -MAX_Q_VALUE, MAX_Q_VALUE)
                              for a, v in enumerate(vals)])
    last = qd["last_spin"]
    if not _is_int(last) or last not in (NO_SPIN, SPIN_LEFT, SPIN_RIGHT):  # 1.0 and true are not actions
        raise ck.fail("qlearning.last_spin", "-1 (none), 1 (left) or 2 (right)", last)
    agent.last_spin = last
    if "steps" in qd:
        agent.q.steps = ck.int_(qd["steps"], "qlearning.steps", 0, MAX_COUNT)
    agent.origin = origin
    return agent


TOP_KEYS = ("format", "version", "robot", "encoder", "autowisard", "qlearning", "rng")
# wisardq writes these keys only for pairings beyond the paper's (issue 16); this brick runs the paper's
# alone, so it names the key and what it runs (before the generic unknown-key refusal, which is vaguer)
OTHER_PAIRINGS = (
    ("reward", "the reward table of Tables 2 and 5; learn it with wisardq run --reward table"),
    ("state_maker", "AutoWiSARD, the paper's state maker; learn it with wisardq run --set state_maker=autowisard"),
    ("learner", "one-step Q-learning, the paper's learner; learn it with wisardq run --set learner=q"),
)


def _refuse_other_pairings(data, source):
    if not isinstance(data, dict):
        return
    for key, runs in OTHER_PAIRINGS:
        if key in data:
            raise KnowledgeError("%s: %s: %s is not run on this brick (it runs %s)"
                                 % (source, key, _json_shown(data[key]), runs))


def _json_shown(v):
    s = json.dumps(v, sort_keys=True)  # as the file spells it: "intrinsic", not 'intrinsic'
    return s if len(s) <= 60 else s[:57] + "..."
# Optional keys: the preset and the settings (`wisardq run --set`) the agent was learned with, and the robot
# file it learned on (wisardq run --robot FILE: an EV3 robot file of Table 4, whose pattern the brick reads;
# one on the general sensor model has robot "file", which the brick refuses). The brick does not use them;
# it checks their types and writes them back, so they survive the trip.
ORIGIN_KEYS = ("preset", "settings", "robot_file")
MAX_SETTINGS = 1000
# settings keys without a section (wisardq run --reward, --set state_maker=..., --set learner=...)
SETTINGS_TOP_LEVEL = ("reward", "state_maker", "learner")


def _check_origin(ck, top):
    origin = {}
    if "preset" in top:
        preset = top["preset"]
        if not (isinstance(preset, str) and 0 < len(preset) <= 100):
            raise ck.fail("preset", "a preset name (a non-empty string)", "null" if preset is None else preset)
        origin["preset"] = preset
    if "settings" in top:
        raw = top["settings"]
        if not isinstance(raw, dict):
            raise ck.fail("settings", "an object of SECTION.FIELD: value", type(raw).__name__)
        if len(raw) > MAX_SETTINGS:
            raise ck.fail("settings", "at most %d keys" % MAX_SETTINGS, "%d keys" % len(raw))
        for k, v in raw.items():
            section, dot, field = k.partition(".")
            if not (dot and section and field) and k not in SETTINGS_TOP_LEVEL:
                raise ck.fail("settings", "SECTION.FIELD keys such as qlearning.alpha", k)
            ok = v is None or isinstance(v, (bool, str)) or (isinstance(v, (int, float)) and _finite(v))
            if not ok:
                raise ck.fail("settings." + k, "null, true, false, a finite number or a string", v)
        origin["settings"] = dict(raw)
    if "robot_file" in top:
        rf = ck.obj(top["robot_file"], "robot_file", ("name", "digest"))
        for key in ("name", "digest"):
            if not (isinstance(rf[key], str) and 0 < len(rf[key]) <= 200):
                raise ck.fail("robot_file." + key, "a non-empty string", rf[key])
        origin["robot_file"] = {"name": rf["name"], "digest": rf["digest"]}
    return origin


def _check_mapping(ck, d, awc):
    rows = ck.list_(d, "autowisard.mapping", awc["rams"])
    flat = []
    out = []
    for j, row in enumerate(rows):
        vals = ck.list_(row, "autowisard.mapping[%d]" % j, awc["tuple_size"])
        out.append([ck.int_(v, "autowisard.mapping[%d][%d]" % (j, k), 0, awc["input_bits"] - 1)
                    for k, v in enumerate(vals)])
        flat.extend(out[-1])
    if sorted(flat[:awc["input_bits"]]) != list(range(awc["input_bits"])):
        raise ck.fail("autowisard.mapping",
                      "its first %d positions to be a permutation of the input bits" % awc["input_bits"])
    return out


def load(path, robot=None):
    agent = from_dict(read(path), path)
    if robot is not None and agent.config["robot"] != robot:
        raise KnowledgeError("%s: robot: expected %r (the robot of this run), got %r"
                             % (path, robot, agent.config["robot"]))
    return agent


def check_room_to_run(agent, cycles, source="the agent"):
    """Refuse, before it starts, a run of ``cycles`` that could write what the readers refuse (wisardq's
    knowledge.check_room_to_run, the same rule and numbers).

    RAM cells, class counts and cap events saturate (AutoWiSARD). Each cycle adds 1 to the steps.
    With gamma < 1 Watkins' update never takes a value past M = max(the largest |Q| now,
    R / (1 - gamma)) for rewards within R; only the roundings (at most 2^-50 of the value per
    update) creep past it. With gamma = 1 each cycle may move a value by R.
    """
    q = agent.q
    if q.steps + cycles > MAX_COUNT:
        raise KnowledgeError("%s: qlearning.steps is at %d, and %d cycles could take it past its limit %d;"
                             " at most %d cycles" % (source, q.steps, cycles, MAX_COUNT, max(MAX_COUNT - q.steps, 0)))
    q_now = max([abs(v) for row in q.table for v in row] + [0.0])
    reward = max(abs(v) for v in agent.config["rewards"].values())
    rounding = 2.0 ** -50
    if q.gamma < 1.0:
        ceiling = max(q_now, reward / (1.0 - q.gamma))
        worst = ceiling * (1.0 + cycles * rounding)
        room = max(int((MAX_Q_VALUE / ceiling - 1.0) / rounding), 0) if worst > MAX_Q_VALUE else cycles
    else:
        per_cycle = reward + MAX_Q_VALUE * rounding
        worst, room = q_now + cycles * per_cycle, max(int((MAX_Q_VALUE - q_now) / per_cycle), 0)
    if worst > MAX_Q_VALUE:
        raise KnowledgeError("%s: the largest |Q-value| is %r and rewards reach %r; %d cycles could take a Q-value"
                             " past the limit %g; at most %d cycles" % (source, q_now, reward, cycles, MAX_Q_VALUE,
                                                                       room))


# -- bodies: the EV3 over python-ev3dev2, or a robot served by `wisardq serve` -----------------------
class RobotError(Exception):
    """The body failed (simulator gone, protocol broken); exit code 1 (EXIT_FAILURE)."""


class HardwareFault(RobotError):
    """The EV3 itself: a device missing or unplugged (exit 3), a stall that persists (3), a low battery (4)."""

    def __init__(self, message, code=3):
        RobotError.__init__(self, message)
        self.code = code


# Exit codes (docs/ev3dev.md "Exit codes"; the leJOS controller uses the same numbers).
EXIT_FAILURE = 1
EXIT_USAGE = 2
EXIT_HARDWARE = 3
EXIT_LOW_BATTERY = 4
EXIT_SIGNAL_BASE = 128  # + the signal: 129 SIGHUP, 130 SIGINT (Ctrl-C), 143 SIGTERM
EXIT_DISK = 74  # sysexits EX_IOERR: the knowledge file could not be written for one of DISK_ERRNOS (as wisardq's CLI)

# A full disk, a file past `ulimit -f` (CPython ignores SIGXFSZ, so the write gets EFBIG), a quota, a
# read-only file system (an SD card the kernel remounted read-only after errors).
DISK_ERRNOS = tuple(getattr(errno, n) for n in ("ENOSPC", "EFBIG", "EDQUOT", "EROFS") if hasattr(errno, n))

# The EV3 body, conformance/ev3-body.json (a test checks that these are its numbers): the
# simulator's ev3 moves 3 cm and spins 45°; on 56 mm wheels 120 mm apart that is 61° of both wheels
# forward, 96° of each wheel opposite ways.
EV3_BODY = {
    "wheel_diameter_mm": 56.0,
    "axle_track_mm": 120.0,
    "step_m": 0.03,
    "spin_deg": 45.0,
    "forward_wheel_deg": 61,
    "spin_wheel_deg": 96,
    "speed_deg_per_s": 360,
    "stall_timeout_ms": {"base": 1500, "per_move_time": 3},
    "persistent_stall_moves": 10,
    "low_battery_v": 6.5,
    "low_battery_readings": 3,
}


def forward_wheel_deg(step_m, wheel_mm):
    """Both wheels' angle for a straight move of step_m (round to whole degrees: the motors count degrees)."""
    return int(math.floor(step_m * 1000.0 / (math.pi * wheel_mm) * 360.0 + 0.5))


def spin_wheel_deg(spin_deg, track_mm, wheel_mm):
    """Each wheel's angle, opposite ways, for a spin of spin_deg on the spot."""
    return int(math.floor(track_mm * spin_deg / wheel_mm + 0.5))


def stall_timeout_s(wheel_deg, speed_deg_per_s, rule=None):
    """How long a move may take before the wheels count as stalled: base + 3 x the move's own time."""
    rule = rule or EV3_BODY["stall_timeout_ms"]
    return (rule["base"] + rule["per_move_time"] * 1000.0 * abs(wheel_deg) / speed_deg_per_s) / 1000.0


class EV3Robot(object):
    """The paper's EV3 (§V) over python-ev3dev2: the only place that imports ev3dev2.

    Wiring (conformance/ev3-body.json): touch sensors on INPUT_1 (front-left) and INPUT_2
    (front-right), ultrasonic on INPUT_4 (US-DIST-CM; 255 cm = no echo), large motors on OUTPUT_A
    (left wheel) and OUTPUT_D (right wheel).

    Moves are by wheel angle (``run-to-rel-pos`` through ``MoveTank.on_for_degrees``): forward turns
    both wheels ``forward_deg``; a spin turns them ``spin_deg`` opposite ways (spin left: left wheel
    back). The hit rule is the body file's: a forward move is blocked when a bumper is pressed
    before, during or at the end of it, or when a wheel stalls (the motor reports ``stalled``, or it
    is still running at the stall timeout); the wheels brake at once then. A spin never hits.

    Faults (:class:`HardwareFault`, naming the port): at start, each port must hold the device of
    the paper's wiring, found by ev3dev2's own device discovery (``list_device_names`` on the
    port's address and the expected driver); during the run the same discovery runs every cycle
    (ev3dev removes an unplugged device's folder), ``persistent_stall_moves`` stalled moves in a
    row are a fault, and so are ``low_battery_readings`` battery readings in a row under
    ``min_battery_v`` (``PowerSupply.measured_voltage``, read after each move).

    :meth:`stop` brakes both wheels; :meth:`close` brakes, waits for them to stand, then coasts
    them so no motor is left holding (energised) after the program ends.

    :param speed_deg_per_s: wheel speed in degrees per second (the body file's 360 by default).
    :param forward_deg, spin_deg: wheel angles of one forward move / one spin.
    :param poll_s: how often the bumpers and motors are read during a move.
    """

    SENSORS = (("ev3-ports:in1", "lego-ev3-touch", "S1", "the front-left touch sensor"),
               ("ev3-ports:in2", "lego-ev3-touch", "S2", "the front-right touch sensor"),
               ("ev3-ports:in4", "lego-ev3-us", "S4", "the ultrasonic sensor"))
    MOTORS = (("ev3-ports:outA", "lego-ev3-l-motor", "A", "the left wheel's large motor"),
              ("ev3-ports:outD", "lego-ev3-l-motor", "D", "the right wheel's large motor"))

    def __init__(self, speed_deg_per_s=EV3_BODY["speed_deg_per_s"], forward_deg=EV3_BODY["forward_wheel_deg"],
                 spin_deg=EV3_BODY["spin_wheel_deg"], poll_s=0.01, min_battery_v=EV3_BODY["low_battery_v"]):
        try:
            import ev3dev2
            from ev3dev2.motor import MoveTank, SpeedDPS
            from ev3dev2.power import PowerSupply
            from ev3dev2.sensor.lego import TouchSensor, UltrasonicSensor
        except ImportError as e:
            raise RobotError("python-ev3dev2 is not installed (%s); on a PC use --sim HOST:PORT" % e)
        self._ev3dev2 = ev3dev2
        self._speed = SpeedDPS(speed_deg_per_s)
        self.speed_deg_per_s = speed_deg_per_s
        self.forward_deg = forward_deg
        self.spin_deg = spin_deg
        self.poll_s = poll_s
        self.min_battery_v = min_battery_v
        self.tank = None
        self.interrupted = False  # set by a signal: the current move ends at once
        self.stalls = 0  # stalled moves in a row
        self.low_readings = 0  # battery readings under min_battery_v in a row
        self.check_ports()  # before any device is opened: a clear message naming the port
        try:
            self.touch_left = TouchSensor(self.SENSORS[0][0])
            self.touch_right = TouchSensor(self.SENSORS[1][0])
            self.sonar = UltrasonicSensor(self.SENSORS[2][0])
            self.tank = MoveTank(self.MOTORS[0][0], self.MOTORS[1][0])
            self.battery = PowerSupply()  # ev3dev2's default: the brick's own battery
            volts = self.battery_v()
        except ev3dev2.DeviceNotFound as e:
            self.close()
            raise HardwareFault("%s (wiring: touch S1 front-left, S2 front-right, ultrasonic S4, motors A and D)" % e)
        if volts < min_battery_v:  # at rest: a low reading now will only get lower under load
            self.close()
            raise HardwareFault("the battery is low: %.2f V at start, under %.2f V; charge it" % (volts, min_battery_v),
                                EXIT_LOW_BATTERY)

    # -- devices ----------------------------------------------------------------------------------
    def _found(self, klass, address, driver):
        """ev3dev2's public discovery: is a device of this driver on this port now?"""
        root = self._ev3dev2.Device.DEVICE_ROOT_PATH + "/" + klass
        return any(True for _ in self._ev3dev2.list_device_names(root, "*", address=address, driver_name=driver))

    def _what_is_on(self, klass, address):
        root = self._ev3dev2.Device.DEVICE_ROOT_PATH + "/" + klass
        names = list(self._ev3dev2.list_device_names(root, "*", address=address))
        if not names:
            return "nothing"
        try:
            with open(root + "/" + names[0] + "/driver_name") as f:
                return "a " + f.read().strip()
        except (IOError, OSError):
            return "a device"

    def check_ports(self):
        """HardwareFault naming the first port that does not hold its device (wiring of §V)."""
        for klass, table in (("lego-sensor", self.SENSORS), ("tacho-motor", self.MOTORS)):
            for address, driver, port, what in table:
                if not self._found(klass, address, driver):
                    raise HardwareFault("port %s: expected %s (%s), found %s"
                                        % (port, what, driver, self._what_is_on(klass, address)))

    def battery_v(self):
        return self.battery.measured_voltage / 1e6  # microvolts

    def _check_battery(self):
        try:
            v = self.battery_v()
        except Exception as e:
            raise HardwareFault("reading the battery voltage failed: %s" % e)
        self.low_readings = self.low_readings + 1 if v < self.min_battery_v else 0
        if self.low_readings >= EV3_BODY["low_battery_readings"]:
            raise HardwareFault("the battery is low: %.2f V, under %.2f V %d times in a row; charge it"
                                % (v, self.min_battery_v, self.low_readings), EXIT_LOW_BATTERY)

    # -- the Robot protocol -------------------------------------------------------------------------
    def sense(self):
        """(distance_cm, touch_left, touch_right)."""
        self.check_ports()
        try:
            return (float(self.sonar.distance_centimeters), bool(self.touch_left.is_pressed),
                    bool(self.touch_right.is_pressed))
        except self._ev3dev2.DeviceNotFound as e:  # a cable came loose: ev3dev reports ENODEV
            raise HardwareFault("reading the sensors failed: %s" % e)
        except Exception as e:  # OSError, bad sysfs text
            raise RobotError("reading the sensors failed: %s" % e)

    def _pressed(self):
        return bool(self.touch_left.is_pressed) or bool(self.touch_right.is_pressed)

    def act(self, action):
        """Run one action; returns (hit, moved_m). moved_m is not measured on the brick (0.0)."""
        try:
            return self._act(action)
        except (RobotError, ValueError):
            raise
        except self._ev3dev2.DeviceNotFound as e:
            self.stop()
            raise HardwareFault("moving failed: %s" % e)
        except Exception as e:
            self.stop()
            raise RobotError("moving failed: %s" % e)

    def _act(self, action):
        s = self._speed
        if action == FORWARD:
            left, right, deg = s, s, self.forward_deg
        elif action == SPIN_LEFT:
            left, right, deg = s * -1, s, self.spin_deg  # SpeedDPS has no unary minus
        elif action == SPIN_RIGHT:
            left, right, deg = s, s * -1, self.spin_deg
        else:
            raise ValueError("action must be 0, 1 or 2, got %r" % (action,))
        self.check_ports()
        if action == FORWARD and self._pressed():
            return True, 0.0  # pressed against something: the move is blocked before it starts
        # run-to-rel-pos, holding the angle reached (between moves only: close() coasts)
        self.tank.on_for_degrees(left, right, deg, brake=True, block=False)
        deadline = time.monotonic() + stall_timeout_s(deg, self.speed_deg_per_s)  # not time.time(): NTP
        hit = stalled = False
        while not self.interrupted:
            if action == FORWARD and self._pressed():
                hit = True
                break
            states = [m.state for m in (self.tank.left_motor, self.tank.right_motor)]
            if any("stalled" in st for st in states):
                stalled = True
                break
            if not any("running" in st for st in states):
                break  # both wheels reached their angle
            if time.monotonic() > deadline:
                stalled = True  # not there in time: something holds the robot
                break
            time.sleep(self.poll_s)
        if hit or stalled or self.interrupted:
            self.stop()  # pushing on into the obstacle helps nobody
        if action == FORWARD and not hit:
            hit = stalled or self._pressed()
        self.stalls = self.stalls + 1 if stalled else 0
        if self.stalls >= EV3_BODY["persistent_stall_moves"]:
            raise HardwareFault("the wheels stalled in %d moves in a row: the robot is stuck or a motor is "
                                "blocked (motors A and D)" % self.stalls)
        self._check_battery()
        return hit, 0.0

    def stop(self):
        """Brake both wheels now (stop_action brake). Safe to call any time, twice.

        Never raises: a motor that cannot be stopped (unplugged) must not keep the other running.
        """
        if self.tank is None:
            return
        for motor in (self.tank.left_motor, self.tank.right_motor):
            try:
                motor.stop(stop_action="brake")
            except Exception:
                pass

    def close(self):
        """Brake, let the wheels stand (at most 0.5 s), then coast: no motor stays energised after the run."""
        if self.tank is None:
            return
        self.stop()
        deadline = time.monotonic() + 0.5
        for motor in (self.tank.left_motor, self.tank.right_motor):
            try:
                while "running" in motor.state and time.monotonic() < deadline:
                    time.sleep(0.01)
            except Exception:
                pass
        for motor in (self.tank.left_motor, self.tank.right_motor):
            try:
                motor.stop(stop_action="coast")
            except Exception:
                pass


MAX_LINE = 64 * 1024


def _is_num(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _parse_reading(rd):
    """A reading of the bridge protocol -> (kind, reading), or None when it is not one."""
    if not isinstance(rd, dict):
        return None
    if set(rd) == {"distance_cm", "touch_left", "touch_right"}:
        d, left, right = rd["distance_cm"], rd["touch_left"], rd["touch_right"]
        if (d is None or _is_num(d)) and isinstance(left, bool) and isinstance(right, bool):
            # null: no echo (the server sends non-finite numbers as null)
            return "ev3", (NO_ECHO_CM if d is None else float(d), left, right)
        return None
    if set(rd) == {"ranges"} and isinstance(rd["ranges"], list) and len(rd["ranges"]) == 13:
        if all(v is None or _is_num(v) for v in rd["ranges"]):
            return "sonar13", [None if v is None else float(v) for v in rd["ranges"]]
    return None


class SimRobot(object):
    """A robot served over TCP by ``wisardq serve`` (docs/bridge.md): JSON lines, one reply per request."""

    def __init__(self, host, port, kind, timeout=30.0, token=None):
        self.interrupted = False
        self.kind = kind  # the agent's robot: the served robot must be the same kind
        try:
            self.sock = socket.create_connection((host, port), timeout=timeout)
        except (OSError, socket.error) as e:
            raise UsageError("--sim %s:%s: cannot connect (%s); is `wisardq serve` running?" % (host, port, e))
        self.f = self.sock.makefile("rwb")
        if token is not None:
            # the server's first request must be the hello; a wrong token closes the connection
            try:
                self.request({"op": "hello", "token": token})
            except RobotError as e:
                self._hang_up()
                raise UsageError("--sim %s:%s: the server refused the token (%s)" % (host, port, e))

    def request(self, msg):
        try:
            self.f.write(json.dumps(msg).encode("utf-8") + b"\n")
            self.f.flush()
            line = self.f.readline(MAX_LINE + 1)
        except (OSError, socket.error) as e:
            raise RobotError("simulator connection failed: %s" % e)
        if not line:
            raise RobotError("the simulator closed the connection")
        try:
            reply = json.loads(line.decode("utf-8"))
        except ValueError:
            raise RobotError("the simulator sent a reply that is not JSON: %s" % _shown(line))
        if not isinstance(reply, dict) or reply.get("ok") is not True:
            err = reply.get("error") if isinstance(reply, dict) else reply
            raise RobotError("the simulator refused %s: %s" % (msg.get("op"), err))
        return reply

    def sense(self):
        """(distance_cm, touch_left, touch_right) for ev3; 13 ranges (None = no echo) for sonar13."""
        rd = self.request({"op": "sense"}).get("reading")
        got = _parse_reading(rd)
        if got is None:
            raise RobotError("the simulator sent a reading this controller does not know: %s" % _shown(rd))
        if got[0] != self.kind:
            raise RobotError("the simulator serves a %s robot but the agent is %s (serve --robot %s)"
                             % (got[0], self.kind, self.kind))
        return got[1]

    def act(self, action):
        reply = self.request({"op": "act", "action": action})
        hit = reply.get("hit")
        if not isinstance(hit, bool):
            raise RobotError("the simulator's act reply has no boolean 'hit': %s" % _shown(reply))
        moved = reply.get("moved_m", 0.0)
        return hit, float(moved) if isinstance(moved, (int, float)) else 0.0

    def reset(self, seed):
        self.request({"op": "reset", "seed": seed})

    def stop(self):
        pass  # a simulated robot stops between requests

    def close(self):
        """Say goodbye and hang up; a second call does nothing."""
        if self.f.closed:
            return
        try:
            self.request({"op": "close"})
        except RobotError:
            pass
        self._hang_up()

    def _hang_up(self):
        try:
            self.f.close()
            self.sock.close()
        except (OSError, socket.error):
            pass


# -- the loop on a body, and the command line ---------------------------------------------------
class UsageError(ValueError):
    """Bad command-line input; exit code 2."""


def run_loop(agent, robot, cycles, on_cycle=None):
    """Figure 7 on a body: sense -> learn -> act -> reward -> sense -> learn -> update.

    Returns the number of cycles completed; stops early (after a whole cycle) when
    ``robot.interrupted`` is set. The motors are stopped however this returns or raises.
    When the body fails mid-cycle (:class:`RobotError`), the agent is left as the last whole cycle
    left it (the exploration draw and clock tick of the unfinished cycle are taken back), so it can be saved.
    """
    done = 0
    try:
        if agent.state < 0:
            agent.start(agent.encode(robot.sense()))
        for i in range(cycles):
            if robot.interrupted:
                break
            s = agent.state
            q_rng, q_steps = agent.q.rng.state, agent.q.steps
            a = agent.act()  # draws and ticks the Q-learner's clock: the only changes before feedback
            try:
                hit, _moved = robot.act(a)
                bits = agent.encode(robot.sense())
            except RobotError:
                agent.q.rng.state, agent.q.steps = q_rng, q_steps
                raise
            r, s_next, event = agent.feedback(a, hit, bits)
            done = i + 1
            if on_cycle is not None:
                on_cycle(i, s, a, hit, r, s_next, event)
    finally:
        robot.stop()
    return done


def _seed(text):
    try:
        v = int(text, 0)
    except ValueError:
        raise argparse.ArgumentTypeError("expected an integer in [0, 2**64), got %r" % text)
    if not 0 <= v <= MASK64:
        raise argparse.ArgumentTypeError("expected an integer in [0, 2**64), got %s" % text)
    return v


def _cycles(text):
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError("expected a whole number of cycles, got %r" % text)
    if v < 0:
        raise argparse.ArgumentTypeError("expected cycles >= 0, got %d" % v)
    return v


def _positive(text, hi=3600.0):
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError("expected a number, got %r" % text)
    if not (v > 0 and v <= hi):
        raise argparse.ArgumentTypeError("expected a number in (0, %s], got %s" % (hi, text))
    return v


def _hostport(text):
    host, sep, port = text.rpartition(":")
    if not sep or not host or not port.isdigit() or not 0 < int(port) < 65536:
        raise argparse.ArgumentTypeError("expected HOST:PORT, e.g. 127.0.0.1:8765, got %r" % text)
    return host.strip("[]"), int(port)


TOKEN_ENV = "WISARDQ_TOKEN"


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        raise UsageError(message)


def build_parser():
    p = _Parser(prog="wisardq_brick.py",
                description="wisardq's self-learning loop (AutoWiSARD + Q-learning) on an EV3 brick.")
    p.add_argument("--version", action="version", version="wisardq_brick " + VERSION)
    p.add_argument("--sim", type=_hostport, metavar="HOST:PORT",
                   help="drive a robot served by `wisardq serve` instead of the EV3 hardware")
    p.add_argument("--sim-reset", action="store_true",
                   help="with --sim: reset the served robot with --seed before the run")
    p.add_argument("--token", help="with --sim: the server's shared token, sent in a first hello "
                                   "(default: $%s)" % TOKEN_ENV)
    p.add_argument("--preset", choices=sorted(PRESETS),
                   help="configuration of a fresh run (default paper-ev3); not needed with --knowledge-in")
    p.add_argument("--cycles", type=_cycles, default=250, help="cycles to run (default 250)")
    p.add_argument("--seed", type=_seed, help="seed of a fresh run, an integer in [0, 2**64)")
    p.add_argument("--knowledge-in", metavar="K.json", help="continue from this knowledge file")
    p.add_argument("--knowledge-out", metavar="K.json", required=True, help="write the knowledge here")
    # the body (conformance/ev3-body.json): the simulator's 3 cm steps and 45-degree spins
    body = EV3_BODY
    p.add_argument("--step-cm", type=_positive, default=body["step_m"] * 100.0,
                   help="forward step, cm (default %g)" % (body["step_m"] * 100.0))
    p.add_argument("--spin-deg", type=_positive, default=body["spin_deg"],
                   help="spin, degrees of the robot's heading (default %g)" % body["spin_deg"])
    p.add_argument("--wheel-mm", type=_positive, default=body["wheel_diameter_mm"],
                   help="wheel diameter, mm (default %g, the EV3 wheel)" % body["wheel_diameter_mm"])
    p.add_argument("--track-mm", type=_positive, default=body["axle_track_mm"],
                   help="distance between the wheels' contact points, mm (default %g)" % body["axle_track_mm"])
    p.add_argument("--speed", type=_speed, default=body["speed_deg_per_s"],
                   help="wheel speed, degrees per second (default %d)" % body["speed_deg_per_s"])
    p.add_argument("--min-battery-v", type=_positive, default=body["low_battery_v"],
                   help="stop and save when the battery reads under this %d times in a row (default %g V)"
                   % (body["low_battery_readings"], body["low_battery_v"]))
    p.add_argument("--quiet", action="store_true", help="no per-cycle lines, only the summary")
    return p


def _speed(text):
    return _positive(text, 1000.0)


def make_agent(args):
    if args.knowledge_in is not None:
        agent = load(args.knowledge_in)
        if args.preset is not None and PRESETS[args.preset]["robot"] != agent.config["robot"]:
            raise KnowledgeError("%s: robot: expected %r for --preset %s, got %r"
                                 % (args.knowledge_in, PRESETS[args.preset]["robot"], args.preset,
                                    agent.config["robot"]))
        return agent
    if args.seed is None:
        raise UsageError("--seed is required for a fresh run (or give --knowledge-in)")
    return Agent(preset_config(args.preset or "paper-ev3", args.seed))


def _out_dir_ok(path):
    directory = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(directory):
        raise UsageError("--knowledge-out %s: the folder %s does not exist" % (path, directory))
    if os.path.isdir(path):
        raise UsageError("--knowledge-out %s: is a directory" % path)


class Console(object):
    """stdout / stderr that never fail the run: a closed terminal (EIO), a broken pipe or a full disk
    on a redirect only makes the lines go missing (``lost``); the learning and its saving go on."""

    def __init__(self, stream):
        self.stream = stream
        self.lost = False

    def say(self, text):
        if self.lost:
            return
        try:
            self.stream.write(text)
            self.stream.flush()
        except (IOError, OSError, ValueError):  # ValueError: the stream was closed
            self.lost = True


def _mute_lost_streams(*consoles):
    """Point the file descriptors of lost streams at /dev/null, so the interpreter's own flush at exit
    cannot fail either (it would print 'Exception ignored' and exit 120)."""
    for c in consoles:
        if not c.lost:
            continue
        try:
            fd = c.stream.fileno()
            null = os.open(os.devnull, os.O_WRONLY)
            os.dup2(null, fd)
            os.close(null)
        except (IOError, OSError, ValueError, AttributeError):
            pass


def write_failure(path, e):
    """(exit code, words) for a knowledge file ``save`` could not write: EXIT_DISK for DISK_ERRNOS.

    The write is atomic, so what is at ``path`` now is the old file (or nothing), never half a new one.
    """
    if getattr(e, "errno", None) not in DISK_ERRNOS:
        return EXIT_FAILURE, "cannot write %s: %s" % (path, e)
    if getattr(e, "replaced", False):
        then = "%s is written but its folder may not have reached the disk" % path
    elif os.path.lexists(path):
        then = "the old %s is unchanged" % path
    else:
        then = "nothing was written"
    # errno and text, not str(e): that would name the hidden temp file (mkstemp's EROFS)
    return EXIT_DISK, "cannot write %s: [Errno %d] %s; %s" % (path, e.errno, e.strerror or os.strerror(e.errno), then)


def save_after_failure(path, agent):
    """Write what was learned before the body failed: (None, or EXIT_DISK when the disk refused it; the
    tail of the one-line message)."""
    if agent.state < 0:
        return None, "nothing learned, %s not written" % path
    n = sum(agent.events.values()) - 1  # one learn per reading: the first reading, then one per cycle
    try:
        save(path, agent)
    except (IOError, OSError) as e:
        code, words = write_failure(path, e)
        return (code if code == EXIT_DISK else None), words
    return None, "knowledge after %d cycles -> %s" % (n, path)


SIGNAL_NAMES = ("SIGHUP", "SIGINT", "SIGTERM")


def main(argv=None):
    out, err = Console(sys.stdout), Console(sys.stderr)
    try:
        return _main(argv, out, err)
    except KeyboardInterrupt:  # before the loop started (nothing moved, nothing to write) or a second Ctrl-C
        err.say("wisardq_brick: interrupted\n")
        return EXIT_SIGNAL_BASE + signal.SIGINT
    finally:
        _mute_lost_streams(out, err)


def _open_robot(args, kind):
    token = args.token if args.token is not None else (os.environ.get(TOKEN_ENV) or None)
    if args.token is not None and args.sim is None:
        raise UsageError("--token is for a served robot (--sim HOST:PORT)")
    if args.sim is not None:
        robot = SimRobot(args.sim[0], args.sim[1], kind, token=token)
        if args.sim_reset:
            if args.seed is None:
                robot.close()
                raise UsageError("--sim-reset needs --seed")
            robot.reset(args.seed)
        return robot
    if kind != "ev3":
        raise UsageError("the EV3 hardware is an ev3 robot; a %s agent needs --sim" % kind)
    forward = forward_wheel_deg(args.step_cm / 100.0, args.wheel_mm)
    spin = spin_wheel_deg(args.spin_deg, args.track_mm, args.wheel_mm)
    if forward < 1 or spin < 1:
        raise UsageError("--step-cm %g / --spin-deg %g turn the wheels less than 1 degree" % (args.step_cm, args.spin_deg))
    return EV3Robot(speed_deg_per_s=args.speed, forward_deg=forward, spin_deg=spin, min_battery_v=args.min_battery_v)


def _main(argv, out, err):
    robot = None
    try:
        args = build_parser().parse_args(argv)
        _out_dir_ok(args.knowledge_out)
        agent = make_agent(args)
        check_room_to_run(agent, args.cycles, args.knowledge_in or "--cycles")  # nothing can pass a bound
        robot = _open_robot(args, agent.config["robot"])
    except (UsageError, KnowledgeError, RobotError) as e:
        err.say("wisardq_brick: error: %s\n" % e)
        if isinstance(e, HardwareFault):
            return e.code
        return EXIT_FAILURE if isinstance(e, RobotError) else EXIT_USAGE

    got = []  # the signals received, in order

    def on_signal(signum, frame):
        got.append(signum)
        robot.interrupted = True
        robot.stop()
        # a second Ctrl-C gives up at once (motors stopped, nothing written); a hang-up or a TERM
        # (the ssh session dropping, the system shutting down) never does: the cycle ends and is saved
        if signum == signal.SIGINT and got.count(signal.SIGINT) > 1:
            raise KeyboardInterrupt

    old = {}
    # SIGHUP too: an ssh session to the brick that drops must not leave the wheels turning.
    for name in SIGNAL_NAMES:
        if hasattr(signal, name):
            sig = getattr(signal, name)
            old[sig] = signal.signal(sig, on_signal)

    def on_cycle(i, s, a, hit, r, s_next, event):
        if not args.quiet:
            out.say("cycle %d state %d action %s%s reward %r -> state %d (%s)\n"
                    % (i + 1, s, ACTIONS[a], " HIT" if hit else "", r, s_next, event))

    done = 0
    try:
        try:
            done = run_loop(agent, robot, args.cycles, on_cycle)
        except RobotError as e:
            # run_loop stopped the motors and left the agent as its last whole cycle did
            robot.close()
            disk, words = save_after_failure(args.knowledge_out, agent)
            err.say("wisardq_brick: error: %s; motors stopped; %s\n" % (e, words))
            if disk is not None:  # the knowledge is lost: that is what the exit code says, as after a whole run
                return disk
            return e.code if isinstance(e, HardwareFault) else EXIT_FAILURE
        robot.close()  # brake, then coast, before the (slow) save
        try:
            save(args.knowledge_out, agent)
        except (IOError, OSError) as e:
            code, words = write_failure(args.knowledge_out, e)
            err.say("wisardq_brick: error: %s\n" % words)
            return code
    except KeyboardInterrupt:
        # a second Ctrl-C, possibly mid-update: the motors are stopped, nothing is written
        err.say("wisardq_brick: interrupted; %s not written\n" % args.knowledge_out)
        return EXIT_SIGNAL_BASE + signal.SIGINT
    finally:
        robot.close()
        for sig, handler in old.items():
            signal.signal(sig, handler)
    ev = agent.events
    stopped = ""
    code = 0
    if got:
        code = EXIT_SIGNAL_BASE + got[0]
        stopped = "stopped by %s after " % _signal_name(got[0])
    out.say("%s%d cycles, %d states, %d created / %d trained / %d recognized; knowledge -> %s\n"
            % (stopped, done, agent.n_states, ev[CREATED], ev[TRAINED], ev[RECOGNIZED], args.knowledge_out))
    return code


def _signal_name(signum):
    for name in SIGNAL_NAMES:
        if getattr(signal, name, None) == signum:
            return name
    return "signal %d" % signum


if __name__ == "__main__":
    sys.exit(main())
