"""The hostile-input corpus (issue 15, item 5): world files, robot files (issue 27), knowledge files,
checkpoints, sweep specs and special files, written to a folder, each with the command line (or loader) that reads it.

Deterministic: :func:`build` writes the same files and cases for the same seed. Hand-written cases
(``must_refuse``) are inputs wisardq must refuse with exit 2; generated mutations of valid documents
(``must_refuse`` false) may also turn out valid, and then must simply run. Either way nothing may
crash, hang, blow up memory, or lose or overwrite anything (:mod:`worker` checks all of it).
Server messages are in :data:`SERVER_MESSAGES`, replayed against a live server by the test.

This file is also run by ``benchmarks/fuzz_corpus.py``, which writes the table in docs/reliability.md.
"""

from __future__ import annotations

import json
import os
import random
import socket
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

SEED = 15
CYCLES = "5"  # a valid input runs a few cycles only


@dataclass
class Case:
    """One input and how to read it: ``cli`` runs ``wisardq ARGV`` in-process, ``spec`` calls load_spec."""

    kind: str  # world | robot | knowledge | checkpoint | sweep spec | special file
    name: str
    how: str  # "cli" or "spec"
    argv: list[str]
    inputs: list[str]  # files that must be byte-identical afterwards
    out: str | None = None  # the run folder: holds a sentinel that a refusal must leave untouched
    must_refuse: bool = True
    allow_ok: bool = False  # checkpoints (part B's): exit 0 is also clean
    named: list[str] = field(default_factory=list)  # other paths a refusal may name (a checkpoint's world)
    extra: dict[str, Any] = field(default_factory=dict)

    def to_json(self) -> dict[str, Any]:
        return asdict(self)


# -- base documents -----------------------------------------------------------------------------------
def base_world() -> str:
    from wisardq.sim.world import WORLDS_DIR

    return (WORLDS_DIR / "env1.yaml").read_text(encoding="utf-8")


def base_knowledge() -> dict[str, Any]:
    from wisardq import knowledge
    from wisardq.agent import SelfLearningAgent
    from wisardq.config.presets import preset

    agent = SelfLearningAgent(preset("paper-sim").with_seed(3))
    rng = np.random.default_rng(0)
    agent.start(rng.integers(0, 2, 30).astype(np.uint8))
    for _ in range(150):
        agent.feedback(agent.act(), bool(rng.random() < 0.3), rng.integers(0, 2, 30).astype(np.uint8))
    return knowledge.to_dict(agent)


def save_checkpoint(folder: Path, cycles: int = 300, done: int = 100, seed: int = 4) -> None:
    """The checkpoint ``wisardq run --checkpoint-every`` leaves after ``done`` of ``cycles`` cycles."""
    import inspect

    from wisardq.loop.session import Session, resolve_world
    from wisardq.output import checkpoint

    streamed = {"streamed": True} if "streamed" in inspect.signature(Session.start).parameters else {}
    session = Session.start(resolve_world("env1"), "sonar13", cycles, [seed], **streamed)
    session.advance(done)
    folder.mkdir(parents=True)
    args = {"world": "env1", "robot": "sonar13", "preset": None, "cycles": cycles, "seed": seed,
            "knowledge": None, "checkpoint_every": done, "settings": {}}  # fmt: skip
    checkpoint.save(folder, session, checkpoint.RunArgs(**args))


BASE_SPEC = "robot: sonar13\nworlds: [env1]\ncycles: 5\nseeds: 2\ngrid:\n  qlearning.alpha: [0.1, 0.2]\n"


# -- hand-written hostile documents ---------------------------------------------------------------------
def _bomb(levels: int = 9) -> str:
    lines = ['a0: &a0 ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]']
    for i in range(1, levels):
        lines.append(f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 9) + "]")
    return "\n".join(lines) + "\n"


def hostile_worlds() -> dict[str, str]:
    from wisardq.files.safe_read import MAX_WORLD_BYTES
    from wisardq.sim.world import MAX_OBJECTS, MAX_POINTS, MAX_POLYGON_POINTS

    circle = "  - {center: [50, 50], radius: 0.1}\n"
    turn = [2 * np.pi * k / (MAX_POLYGON_POINTS + 100) for k in range(MAX_POLYGON_POINTS + 100)]
    ring = [f"[{5 + 4 * np.cos(t):.6f}, {5 + 4 * np.sin(t):.6f}]" for t in turn]
    out = {
        "billion laughs": _bomb(),
        "alias in size": "s: &s [4, 4]\nsize: *s\n",
        "merge key alias": "base: &b {center: [1, 1], radius: 0.2}\nsize: [4, 4]\ncircles:\n  - {<<: *b}\n",
        "nested 5000 flow": "size: " + "[" * 5000 + "]" * 5000 + "\n",
        "nested 5000 mapping": "size: " + "{a: " * 5000 + "}" * 5000 + "\n",
        "nested 300 block": "size:\n" + "".join(" " * i + "-\n" for i in range(1, 300)),
        "nested 65": "size: " + "[" * 65 + "]" * 65 + "\n",
        "comment over the size limit": "size: [4, 4]\n#" + "x" * MAX_WORLD_BYTES + "\n",
        "100000 circles": "size: [100, 100]\ncircles:\n" + circle * 100_000,
        f"{MAX_OBJECTS + 1} circles": "size: [100, 100]\ncircles:\n" + circle * (MAX_OBJECTS + 1),
        "too many wall points": "size: [100, 100]\nwalls:\n"
        + "".join("  - [" + ", ".join(f"[{1 + k * 0.001:.3f}, 5]" for k in range(1000)) + "]\n" for _ in range(21)),
        "polygon too long": "size: [10, 10]\npolygons:\n  - [" + ", ".join(ring) + "]\n",
        "size 1e6": "size: [1000000, 1000000]\n",
        "size 1e12": "size: [1.0e+12, 1.0e+12]\n",
        "size 1e308": "size: [1.0e+308, 1.0e+308]\n",
        "size 5 km": "size: [5000, 5000]\n",
        "size inf": "size: [.inf, 4]\n",
        "size nan": "size: [.nan, 4]\n",
        "size negative": "size: [-4, 4]\n",
        "size zero": "size: [0, 4]\n",
        "size one number": "size: [4]\n",
        "size a string": "size: big\n",
        "size bool": "size: [true, 4]\n",
        "size huge int": "size: [" + "9" * 5000 + ", 4]\n",
        "coordinate outside": "size: [4, 4]\ncircles:\n  - {center: [1.0e+300, 1], radius: 0.1}\n",
        "radius huge": "size: [4, 4]\ncircles:\n  - {center: [2, 2], radius: 1.0e+308}\n",
        "angle nan": "size: [4, 4]\nboxes:\n  - {center: [2, 2], size: [1, 1], angle: .nan}\n",
        "start nan": "size: [4, 4]\nstart: [.nan, 1, 0]\n",
        "start inside a box": "size: [4, 4]\nboxes:\n  - {center: [2, 2], size: [1, 1]}\nstart: [2, 2, 0]\n",
        "duplicate key": "size: [4, 4]\nsize: [5, 5]\n",
        "unknown key": "size: [4, 4]\nteleporters: []\n",
        "python tag": "size: [4, 4]\nname: !!python/object/apply:os.system ['touch /tmp/wisardq-fuzz-pwned']\n",
        "binary tag": "size: [4, 4]\nname: !!binary aGVsbG8=\n",
        "two documents": "size: [4, 4]\n---\nsize: [5, 5]\n",
        "a list": "- 1\n- 2\n",
        "a scalar": "42\n",
        "empty": "",
        "only a comment": "# nothing\n",
        "NUL byte": "size: [4, 4]\x00\n",
        "not UTF-8": "size: [4, 4]\nname: \udcff\n",
        "tab indentation": "size:\n\t- 4\n\t- 4\n",
        "self-intersecting polygon": "size: [4, 4]\npolygons:\n  - [[1, 1], [3, 3], [3, 1], [1, 3]]\n",
        "zero-length wall": "size: [4, 4]\nwalls:\n  - [[1, 1], [1, 1]]\n",
        "unterminated flow": "size: [4, 4\n",
        "key is a list": "[1, 2]: 3\nsize: [4, 4]\n",
        "huge key": "k" * 100_000 + ": 1\nsize: [4, 4]\n",
        "100k nodes of ints": "size: [4, 4]\nname: [" + ", ".join(["1"] * 150_000) + "]\n",
        "walls a number": f"size: [100, 100]\nwalls: {MAX_POINTS}\n",
    }
    return out


def base_robot() -> str:
    """The issue's minimal robot file (issue 27): a thermometer-coded, noisy two-sonar robot."""
    return (
        "robot: my-bot\nradius_m: 0.12\nstep_m: 0.05\nspin_deg: 30\nsensors:\n"
        "  - {kind: sonar, angle_deg: -90, range_m: 1.2, beam_deg: 10}\n"
        "  - {kind: sonar, angle_deg: 0, range_m: 1.2, beam_deg: 10}\n"
        "encoding: {kind: thermometer, levels: 4}\nnoise: {sigma_m: 0.02, dropout: 0.01}\n"
    )


def hostile_robots() -> dict[str, str]:
    """Robot files wisardq must refuse (issue 27's list first, then YAML-level hostility)."""
    from wisardq.sim.robot_file import MAX_SENSORS, ROBOTS_DIR

    good = base_robot()
    sonar = "  - {kind: sonar, angle_deg: 0, range_m: 1.0}\n"
    head = good.split("sensors:")[0]
    sonar13 = (ROBOTS_DIR / "sonar13.yaml").read_text(encoding="utf-8")
    return {
        "unknown key": good + "colour: red\n",
        "unknown sensor key": good.replace("beam_deg: 10}", "beam_deg: 10, port: 3}", 1),
        "negative range": good.replace("range_m: 1.2", "range_m: -1.2", 1),
        "no sensors": head + "sensors: []\nencoding: {kind: thermometer, levels: 4}\n",
        "10000 sensors": head + "sensors:\n" + sonar * 10_000 + "encoding: {kind: thermometer, levels: 4}\n",
        f"{MAX_SENSORS + 1} sensors": head + "sensors:\n" + sonar * (MAX_SENSORS + 1)
        + "encoding: {kind: thermometer, levels: 1}\n",
        "0 levels": good.replace("levels: 4", "levels: 0"),
        "too many bits for the kernel": head + "sensors:\n" + sonar * 20
        + "encoding: {kind: thermometer, levels: 64}\n",
        "touch on table1": sonar13.replace("  - {kind: sonar, angle_deg: 0,", "  - {kind: touch, angle_deg: 0,"),
        "table1 on two sonars": good.replace("kind: thermometer, levels: 4", "kind: table1"),
        "unknown encoding": good.replace("kind: thermometer", "kind: fourier"),
        "unknown sensor kind": good.replace("kind: sonar", "kind: lidar", 1),
        "range nan": good.replace("range_m: 1.2", "range_m: .nan", 1),
        "range inf": good.replace("range_m: 1.2", "range_m: .inf", 1),
        "range a string": good.replace("range_m: 1.2", "range_m: far", 1),
        "levels a float": good.replace("levels: 4", "levels: 4.5"),
        "levels 10^9": good.replace("levels: 4", "levels: 1000000000"),
        "beam 360": good.replace("beam_deg: 10", "beam_deg: 360", 1),
        "dropout 2": good.replace("dropout: 0.01", "dropout: 2"),
        "sigma negative": good.replace("sigma_m: 0.02", "sigma_m: -0.02"),
        "step over the diameter": good.replace("step_m: 0.05", "step_m: 0.3"),
        "radius zero": good.replace("radius_m: 0.12", "radius_m: 0"),
        "no encoding": good.replace("encoding: {kind: thermometer, levels: 4}\n", ""),
        "hit teleport": good + "hit: teleport\n",
        "cuts not increasing": good.replace("levels: 4", "cuts_m: [0.5, 0.2]"),
        "billion laughs": good + _bomb(),
        "duplicate key": good + "radius_m: 0.2\n",
        "python tag": good + "description: !!python/object/apply:os.system ['touch /tmp/wisardq-fuzz-pwned']\n",
        "nested 5000 flow": good + "description: " + "[" * 5000 + "]" * 5000 + "\n",
        "two documents": good + "---\n" + good,
        "a list": "- robot\n",
        "empty": "",
        "NUL byte": good + "\x00\n",
        "not UTF-8": good + "description: \udcff\n",
        "huge integer": good.replace("levels: 4", "levels: " + "9" * 5000),
        "over the size limit": good + "#" + "x" * 1_000_001 + "\n",
    }


def hostile_knowledge(base: dict[str, Any]) -> dict[str, str]:
    from wisardq import knowledge

    good = knowledge.dumps(base)

    def edit(path: list[Any], value: Any) -> str:
        doc = json.loads(good)
        node = doc
        for k in path[:-1]:
            node = node[k]
        node[path[-1]] = value
        return json.dumps(doc)

    q = ["qlearning"]
    a = ["autowisard"]
    out = {
        "Q-value 1e308": edit([*q, "table", 0, 0], 1e308),
        "Q-value -1e13": edit([*q, "table", 0, 1], -1e13),
        "reward 1e308": edit([*q, "rewards", "hit"], 1e308),
        "reward 1e7": edit([*q, "rewards", "forward"], 1e7),
        "RAM cell 2^32": edit([*a, "classes", 0, 0, 2], 2**32),
        "RAM cell 0": edit([*a, "classes", 0, 0, 2], 0),
        "RAM index 10^6": edit([*a, "classes", 0, 0, 0], 10**6),
        "address -1": edit([*a, "classes", 0, 0, 1], -1),
        "count 2^62+1": edit([*a, "counts", 0], 2**62 + 1),
        "count 2^64": edit([*a, "counts", 0], 2**64),
        "count a float": edit([*a, "counts", 0], 1.0),
        "cap events -1": edit([*a, "cap_events"], -1),
        "last_spin 1.0": edit([*q, "last_spin"], 1.0),
        "last_spin true": edit([*q, "last_spin"], True),
        "version true": edit(["version"], True),
        "version 2": edit(["version"], 2),
        "max_classes 10^9": edit([*a, "config", "max_classes"], 10**9),
        "tuple_size 64": edit([*a, "config", "tuple_size"], 64),
        "mapping not a permutation": edit([*a, "mapping", 0, 0], 0)
        if base[a[0]]["mapping"][0][0] != 0
        else edit([*a, "mapping", 0, 0], 1),
        "robot ev3": edit(["robot"], "ev3"),
        "rng not hex": edit(["rng", "qlearning"], "0xZZ"),
        "settings 10^4 keys": edit(["settings"], {f"a.b{i}": 1 for i in range(10_000)}),
        "table row short": edit([*q, "table", 0], [0.0]),
        "alpha 2": edit([*q, "config", "alpha"], 2),
        "NaN token": good.replace('"alpha": ', '"alpha": NaN, "x": ', 1),
        "Infinity in table": good.replace("[\n", "[Infinity, ", 1),
        "1e400": good.replace('"alpha": ', '"alpha": 1e400, "x": ', 1),
        "-1e400 reward": good.replace('"hit": ', '"hit": -1e400, "y": ', 1),
        "duplicate top key": good.replace('"format": ', '"format": "x", "format": ', 1),
        "duplicate nested key": good.replace('"alpha": ', '"alpha": 0.5, "alpha": ', 1),
        "nested 100000": "[" * 100_000 + "]" * 100_000,
        "nested 65": "[" * 65 + "]" * 65,
        "truncated": good[: len(good) // 2],
        "empty": "",
        "a list": "[]",
        "a string": '"knowledge"',
        "huge integer literal": good.replace('"cap_events": ', '"cap_events": ' + "9" * 5000 + ', "z": ', 1),
        "not UTF-8": good[:100] + "\udcff" + good[100:],
        "trailing garbage": good + "}}}",
        "string of 10 MB": edit(["preset"], "x" * 10_000_000),
    }
    return out


def hostile_specs() -> dict[str, str]:
    from wisardq.files.safe_read import MAX_SPEC_BYTES

    head = "robot: sonar13\nworlds: [env1]\ncycles: 5\n"
    return {
        "billion laughs": head + "seeds: 1\n" + _bomb(),
        "seeds 10^12": head + "seeds: 1000000000000\n",
        "seeds from/count 2^63": head + "seeds: {from: 0, count: 9223372036854775808}\n",
        "seeds 10^6 listed": head + "seeds: [" + ", ".join(str(i) for i in range(200_000)) + "]\n",
        "linspace 10^9": head + "seeds: 1\ngrid:\n  qlearning.alpha: {linspace: [0, 1, 1000000000]}\n",
        "step 1e-12": head + "seeds: 1\ngrid:\n  qlearning.alpha: {from: 0, to: 1, step: 1.0e-12}\n",
        "grid 10^6 settings": head + "seeds: 1\ngrid:\n  qlearning.alpha: {linspace: [0, 1, 1000]}\n"
        "  qlearning.gamma: {linspace: [0, 1, 1000]}\n",
        "random 10^7 samples": head + "seeds: 1\nrandom:\n  samples: 10000000\n  params:\n"
        "    qlearning.alpha: {uniform: [0, 1]}\n",
        "1000 worlds": "robot: sonar13\ncycles: 5\nseeds: 1\nworlds: [" + ", ".join(["env1"] * 1000) + "]\n",
        "world path is a FIFO": head.replace("[env1]", "[pipe.yaml]") + "seeds: 1\n",
        "world escapes upward": head.replace("[env1]", "[../../../../etc/passwd]") + "seeds: 1\n",
        "world /dev/zero": head.replace("[env1]", "[/dev/zero]") + "seeds: 1\n",
        "nested 5000": head + "seeds: 1\nfixed: " + "{a: " * 5000 + "}" * 5000 + "\n",
        "over the size limit": head + "seeds: 1\n#" + "x" * MAX_SPEC_BYTES + "\n",
        "duplicate key": head + "seeds: 1\nseeds: 2\n",
        "unknown key": head + "seeds: 1\nlaunch: now\n",
        "python tag": head + "seeds: !!python/object/apply:os.system ['true']\n",
        "seed nan": head + "seeds: [.nan]\n",
        "alpha inf": head + "seeds: 1\nfixed:\n  qlearning.alpha: .inf\n",
        "alpha string": head + "seeds: 1\nfixed:\n  qlearning.alpha: lots\n",
        "huge integer": head + "seeds: " + "9" * 5000 + "\n",
        "empty": "",
        "a list": "- robot\n",
        "not UTF-8": head + "seeds: 1\n# \udcff\n",
        "cycles 10^20": head.replace("cycles: 5", "cycles: 100000000000000000000") + "seeds: 1\n",
    }


# -- mutations of valid documents -----------------------------------------------------------------------
HOSTILE_VALUES: list[Any] = [None, True, -1, 0, 2**31, 2**64, 1e308, -1e308, 0.5, "", "x" * 1000, [], {}, [[[[]]]],
                             {"a": {"b": {}}}, [1e308] * 3]  # fmt: skip


def _paths(doc: Any, prefix: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    out = [prefix] if prefix else []
    if isinstance(doc, dict):
        for k, v in doc.items():
            out += _paths(v, (*prefix, k))
    elif isinstance(doc, list):
        for i, v in enumerate(doc[:2]):
            out += _paths(v, (*prefix, i))
    return out


def mutate_json(rng: random.Random, doc: Any) -> str:
    """One structural change (replace, delete, add a key, nest deeper) or one text change."""
    text = json.dumps(doc)
    op = rng.randrange(6)
    if op <= 2:
        d = json.loads(text)
        path = rng.choice(_paths(d))
        node = d
        for k in path[:-1]:
            node = node[k]
        if op == 0:
            node[path[-1]] = rng.choice(HOSTILE_VALUES)
        elif op == 1 and isinstance(node, dict):
            del node[path[-1]]
        else:
            node[path[-1]] = [node[path[-1]]] if rng.random() < 0.5 else {"x": node[path[-1]]}
        return json.dumps(d)
    if op == 3:
        return text[: rng.randrange(len(text))]
    if op == 4:
        i = rng.randrange(len(text))
        return (
            text[:i] + rng.choice(["\x00", "}", "]", ",", '"', "NaN", "-", "9" * 400, "\\u0000", "[" * 80]) + text[i:]
        )
    return text.replace(": ", ": " + rng.choice(["-", "1e999", "[", "true, "]), 1)


def mutate_text(rng: random.Random, text: str) -> str:
    """A YAML-level change: truncate, flip a byte, insert a hostile token, repeat or drop a line."""
    lines = text.splitlines(keepends=True)
    op = rng.randrange(6)
    if op == 0:
        return text[: rng.randrange(len(text))]
    if op == 1:
        i = rng.randrange(len(text))
        return text[:i] + chr(rng.randrange(1, 128)) + text[i + 1 :]
    if op == 2:
        i = rng.randrange(len(text))
        token = rng.choice(["*a", "&a ", "!!python/name:os.system ", "[[[[[[", "{", ": :", ".nan", "1e999", "- ",
                            "\t", "9" * 300, "-1.0e+308", "<<: *x", "? ", "|", ">"])  # fmt: skip
        return text[:i] + token + text[i:]
    if op == 3:
        j = rng.randrange(len(lines))
        return "".join(lines[: j + 1] + [lines[j]] * rng.randrange(1, 4) + lines[j + 1 :])
    if op == 4:
        j = rng.randrange(len(lines))
        return "".join(lines[:j] + lines[j + 1 :])
    return text.replace("[", "[" + rng.choice(["-", "1.0e+300, ", ".inf, ", "'x', ", "[", ""]), 1)


# -- special files --------------------------------------------------------------------------------------
def special_files(root: Path) -> dict[str, str]:
    """Paths that are not regular files (or not readable ones): each kind of file is tried with each."""
    root.mkdir(parents=True, exist_ok=True)
    fifo = root / "fifo"
    if not fifo.exists():
        os.mkfifo(fifo)
    sock_path = root / "sock"
    if not sock_path.exists():
        s = socket.socket(socket.AF_UNIX)
        s.bind(str(sock_path))
        s.close()  # the socket file stays
    loop = root / "loop"
    if not os.path.lexists(loop):
        os.symlink(loop, loop)
    dangling = root / "dangling"
    if not os.path.lexists(dangling):
        os.symlink(root / "nothing-here", dangling)
    to_fifo = root / "to-fifo"
    if not os.path.lexists(to_fifo):
        os.symlink(fifo, to_fifo)
    return {
        "a FIFO": str(fifo),
        "a symlink to a FIFO": str(to_fifo),
        "/dev/zero": "/dev/zero",
        "/dev/urandom": "/dev/urandom",
        "/dev/null": "/dev/null",
        "a directory": str(root),
        "a unix socket": str(sock_path),
        "a symlink loop": str(loop),
        "a dangling symlink": str(dangling),
        "/proc/self/mem": "/proc/self/mem",
    }


# -- the corpus -------------------------------------------------------------------------------------------
def _write(path: Path, text: str) -> str:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(text.encode("utf-8", "surrogateescape"))
    return str(path)


def _slug(name: str) -> str:
    return "".join(ch if ch.isalnum() else "-" for ch in name.lower()).strip("-")[:60]


def build(root: Path, seed: int = SEED, mutations: int = 60) -> list[Case]:
    """Write every input under ``root`` and return the cases (hand-written first, then mutations)."""
    rng = random.Random(seed)
    cases: list[Case] = []
    outs = root / "out"

    def run_case(kind: str, name: str, flag: str, path: str, must_refuse: bool = True) -> None:
        out = str(outs / f"{_slug(kind)}-{len(cases)}")
        argv = ["run", flag, path, "--cycles", CYCLES, "--out", out, "--overwrite", "--quiet"]
        inputs = [path] if Path(path).is_file() and not Path(path).is_symlink() else []
        cases.append(Case(kind, name, "cli", argv, inputs, out, must_refuse))

    def robot_case(name: str, path: str, must_refuse: bool = True) -> None:
        """A robot file is read by ``wisardq robots show`` (it prints the file once it loads)."""
        inputs = [path] if Path(path).is_file() and not Path(path).is_symlink() else []
        cases.append(Case("robot", name, "cli", ["robots", "show", path], inputs, None, must_refuse))

    worlds = root / "worlds"
    for name, text in hostile_worlds().items():
        run_case("world", name, "--world", _write(worlds / f"{_slug(name)}.yaml", text))
    world_text = base_world()
    for i in range(mutations * 2):
        text = mutate_text(rng, world_text)
        run_case("world", f"mutation {i}", "--world", _write(worlds / f"mutation-{i}.yaml", text), False)

    robots = root / "robots"
    for name, text in hostile_robots().items():
        path = _write(robots / f"{_slug(name)}.yaml", text)
        robot_case(name, path)
        run_case("robot", f"{name}, run", "--robot", path)  # refused before any work: no run folder appears
    robot_base, robot_rng = base_robot(), random.Random(seed + 27)  # its own stream: the other mutations stay
    for i in range(mutations):
        text = mutate_text(robot_rng, robot_base)
        robot_case(f"mutation {i}", _write(robots / f"mutation-{i}.yaml", text), False)

    base = base_knowledge()
    kdir = root / "knowledge"
    for name, text in hostile_knowledge(base).items():
        run_case("knowledge", name, "--knowledge", _write(kdir / f"{_slug(name)}.json", text))
    for i in range(mutations * 2):
        text = mutate_json(rng, base)
        run_case("knowledge", f"mutation {i}", "--knowledge", _write(kdir / f"mutation-{i}.json", text), False)

    cdir = root / "checkpoints"
    template = cdir / "template"
    save_checkpoint(template)
    good_doc = json.loads((template / "checkpoint.json").read_text())
    tally = next(template.glob("tally-*.npz"))
    tally_bytes = tally.read_bytes()

    def checkpoint_case(name: str, text: str | None, tally_data: bytes | None = None, must_refuse: bool = True,
                        named: tuple[str, ...] = ()) -> None:  # fmt: skip
        folder = cdir / f"c{len(cases)}"
        folder.mkdir(parents=True)
        (folder / tally.name).write_bytes(tally_bytes if tally_data is None else tally_data)
        if text is not None:
            _write(folder / "checkpoint.json", text)
        inputs = [str(p) for p in sorted(folder.iterdir())]
        cases.append(Case("checkpoint", name, "cli", ["run", "--resume", str(folder), "--quiet"], inputs, None,
                          must_refuse, allow_ok=not must_refuse, named=list(named)))  # fmt: skip

    def cp_edit(change: Any) -> str:
        d = json.loads(json.dumps(good_doc))
        change(d)
        return json.dumps(d)

    for name, change in [
        ("state 10^6", lambda d: d.update(state=1_000_000)),
        ("state a string", lambda d: d.update(state="x")),
        ("checkpoint_every 0", lambda d: d["args"].update(checkpoint_every=0)),
        ("checkpoint_every -5", lambda d: d["args"].update(checkpoint_every=-5)),
        ("done past cycles", lambda d: d.update(done=10**6)),
        ("done negative", lambda d: d.update(done=-1)),
        ("no seed", lambda d: d["args"].pop("seed")),
        ("short pose", lambda d: d.update(pose=[1.0])),
        ("pose NaN as a huge number", lambda d: d.update(pose=[1e308, 1e308, 0.0])),
        ("tally path escape", lambda d: d.update(tally="../../../../etc/passwd")),
        ("cycles 10^18", lambda d: d.update(cycles=10**18)),
        ("knowledge Q 1e308", lambda d: d["knowledge"]["qlearning"]["table"][0].__setitem__(0, 1e308)),
        ("knowledge RAM index 10^6", lambda d: d["knowledge"]["autowisard"]["classes"][0][0].__setitem__(0, 10**6)),
    ]:
        checkpoint_case(name, cp_edit(change))
    fifo = str(root / "special" / "fifo")
    checkpoint_case("world a FIFO", cp_edit(lambda d: d["args"].update(world=fifo)), named=(fifo,))
    good_text = json.dumps(good_doc)
    checkpoint_case("duplicate key", good_text.replace('"done": ', '"done": 1, "done": ', 1))
    checkpoint_case("nested 100000", "[" * 100_000 + "]" * 100_000)
    checkpoint_case("truncated", good_text[: len(good_text) // 3])
    checkpoint_case("no checkpoint.json", None)
    checkpoint_case("tally truncated", good_text, tally_bytes[: len(tally_bytes) // 2])
    checkpoint_case("tally random bytes", good_text, bytes(rng.randrange(256) for _ in range(len(tally_bytes))))
    checkpoint_case("tally empty", good_text, b"")
    for i in range(mutations):
        checkpoint_case(f"mutation {i}", mutate_json(rng, good_doc), must_refuse=False)

    sdir = root / "specs"
    sdir.mkdir(parents=True)
    special = special_files(root / "special")
    os.symlink(special["a FIFO"], sdir / "pipe.yaml")  # the world of the spec "world path is a FIFO"
    for name, text in hostile_specs().items():
        path = _write(sdir / f"{_slug(name)}.yaml", text)
        cases.append(Case("sweep spec", name, "spec", [path], [path]))
    for i in range(mutations):
        path = _write(sdir / f"mutation-{i}.yaml", mutate_text(rng, BASE_SPEC))
        cases.append(Case("sweep spec", f"mutation {i}", "spec", [path], [path], must_refuse=False))

    for name, path in special.items():
        run_case("special file", f"{name} as a world", "--world", path)
        run_case("special file", f"{name} as knowledge", "--knowledge", path)
        cases.append(Case("special file", f"{name} as a robot", "cli", ["robots", "show", path], [], None))
        cases.append(Case("special file", f"{name} as a sweep spec", "spec", [path], []))
        folder = cdir / f"special-{_slug(name)}"
        folder.mkdir(parents=True)
        os.symlink(path, folder / "checkpoint.json")
        cases.append(Case("special file", f"{name} as a checkpoint", "cli", ["run", "--resume", str(folder), "--quiet"],
                          [], None))  # fmt: skip
    return cases


# -- server messages ---------------------------------------------------------------------------------------
def server_messages(seed: int = SEED) -> list[tuple[str, bytes]]:
    """(name, bytes) sent as one request each to a live server; each must get an error reply or be
    answered, and the server must go on serving."""
    rng = random.Random(seed)
    fixed = [
        ("not JSON", b"{nope\n"),
        ("not UTF-8", b"\xff\xfe\n"),
        ("NaN", b'{"op": "act", "action": NaN}\n'),
        ("Infinity", b'{"op": "reset", "seed": Infinity}\n'),
        ("1e400", b'{"op": "reset", "seed": 1e400}\n'),
        ("a list", b"[]\n"),
        ("a number", b"42\n"),
        ("null", b"null\n"),
        ("unknown op", b'{"op": "shutdown"}\n'),
        ("op not a string", b'{"op": 1}\n'),
        ("no op", b'{"action": 0}\n'),
        ("extra key", b'{"op": "sense", "x": 1}\n'),
        ("action 3", b'{"op": "act", "action": 3}\n'),
        ("action -1", b'{"op": "act", "action": -1}\n'),
        ("action 1.0", b'{"op": "act", "action": 1.0}\n'),
        ("action true", b'{"op": "act", "action": true}\n'),
        ("action 2^64", b'{"op": "act", "action": 18446744073709551616}\n'),
        ("action huge literal", b'{"op": "act", "action": ' + b"9" * 5000 + b"}\n"),
        ("seed -1", b'{"op": "reset", "seed": -1}\n'),
        ("seed 2^64", b'{"op": "reset", "seed": 18446744073709551616}\n'),
        ("seed a string", b'{"op": "reset", "seed": "0"}\n'),
        ("hello with a number", b'{"op": "hello", "token": 5}\n'),
        ("hello with extra", b'{"op": "hello", "token": "x", "y": 1}\n'),
        ("nested 30000", b"[" * 30000 + b"]" * 30000 + b"\n"),
        ("nested objects 30000", b'{"a":' * 30000 + b"1" + b"}" * 30000 + b"\n"),
        ("a line over the limit", b"x" * (64 * 1024 + 10) + b"\n"),
        ("binary", bytes(rng.randrange(256) for _ in range(4096)).replace(b"\n", b" ") + b"\n"),
        ("NUL bytes", b"\x00" * 100 + b"\n"),
        ("duplicate op", b'{"op": "sense", "op": "close"}\n'),
        ("lone surrogate", b'{"op": "\\ud800"}\n'),
        ("CRLF", b'{"op": "nope"}\r\n'),
        ("very long string", b'{"op": "' + b"s" * 60000 + b'"}\n'),
    ]
    ops = [b'"sense"', b'"act"', b'"reset"', b'"close"', b'"hello"', b"1", b"null", b"[]"]
    vals = [b"0", b"-1", b"1e308", b"true", b'"x"', b"[]", b"{}", b"null", b"2.5", b"99999999999999999999"]
    for i in range(40):
        body = b'{"op": ' + rng.choice(ops) + b", " + rng.choice([b'"action"', b'"seed"', b'"token"', b'"x"']) + b": "
        body += rng.choice(vals) + b"}"
        if rng.random() < 0.3:
            cut = rng.randrange(1, len(body))
            body = body[:cut] + bytes([rng.randrange(32, 127)]) + body[cut + 1 :]
        fixed.append((f"mutated request {i}", body + b"\n"))
    return fixed
