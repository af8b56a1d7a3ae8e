"""Bad input to the brick controller: exit code 2, one clear line, no traceback, nothing written."""

from __future__ import annotations

import copy
import json
from collections.abc import Callable
from pathlib import Path
from types import ModuleType
from typing import Any

import pytest

from wisardq import knowledge

from .conftest import run_brick_cli


@pytest.fixture(scope="module")
def good(brick: ModuleType) -> dict[str, Any]:
    """A valid knowledge dict with a few classes (paper-ev3, some readings)."""
    agent = brick.Agent(brick.preset_config("paper-ev3", 11))
    readings = [(10.0, False, False), (255.0, True, False), (255.0, False, True), (12.0, True, True)]
    agent.start(agent.encode(readings[0]))
    for i in range(40):
        a = agent.act()
        agent.feedback(a, i % 3 == 0, agent.encode(readings[i % 4]))
    d = json.loads(brick.dumps(brick.to_dict(agent)))
    assert len(d["autowisard"]["classes"]) >= 3
    return d


def _set(path: str, value: Any) -> Callable[[dict[str, Any]], None]:
    def edit(d: dict[str, Any]) -> None:
        *keys, last = path.split(".")
        for k in keys:
            d = d[int(k)] if isinstance(d, list) else d[k]
        if isinstance(d, list):
            d[int(last)] = value
        else:
            d[last] = value

    return edit


def _delete(path: str) -> Callable[[dict[str, Any]], None]:
    def edit(d: dict[str, Any]) -> None:
        *keys, last = path.split(".")
        for k in keys:
            d = d[k]
        del d[last]

    return edit


def _swap_mapping(d: dict[str, Any]) -> None:
    d["autowisard"]["mapping"][0][0] = d["autowisard"]["mapping"][0][1]  # a position twice


def _dup_cell(d: dict[str, Any]) -> None:
    d["autowisard"]["classes"][0].append(list(d["autowisard"]["classes"][0][0]))


def _ram_past_the_end(d: dict[str, Any]) -> None:
    d["autowisard"]["classes"][0][0] = [d["autowisard"]["config"]["rams"], 0, 1]


def _address_past_the_end(d: dict[str, Any]) -> None:
    d["autowisard"]["classes"][0][0] = [0, 1 << d["autowisard"]["config"]["tuple_size"], 1]


def _drop_row(d: dict[str, Any]) -> None:
    d["qlearning"]["table"].pop()


# (id, edit, words the message must contain)
CASES = [
    ("format", _set("format", "other"), ["format", "wisardq-knowledge"]),
    ("version", _set("version", 2), ["version", "2"]),
    ("unknown-key", _set("extra", 1), ["unknown: extra"]),
    ("missing-key", _delete("rng"), ["the key(s) rng"]),
    ("robot", _set("robot", "mars"), ["robot", "mars"]),
    ("encoder-kind", _set("encoder.kind", "sonar13"), ["encoder.kind"]),
    ("threshold-type", _set("encoder.threshold", "30"), ["encoder.threshold", "'30'"]),
    ("tuple-size", _set("autowisard.config.tuple_size", 0), ["autowisard.config.tuple_size"]),
    ("derived-count", _set("autowisard.config.w_min_count", 3), ["w_min_count", "derived"]),
    ("partial-type", _set("autowisard.config.partial", 1), ["autowisard.config.partial"]),
    ("theta-negative", _set("autowisard.config.theta", -1.0), ["autowisard.config.theta"]),
    ("seed-range", _set("autowisard.config.seed", 2**64), ["autowisard.config.seed"]),
    ("mapping-rows", _set("autowisard.mapping", [[0, 1]]), ["autowisard.mapping", "items, got '1 items'"]),
    ("mapping-perm", _swap_mapping, ["permutation"]),
    ("ram-range", _ram_past_the_end, ["(ram)"]),
    ("address-range", _address_past_the_end, ["(address)"]),
    ("zero-cell", _set("autowisard.classes.0.0", [0, 0, 0]), ["(value)"]),
    ("bool-cell", _set("autowisard.classes.0.0", [0, True, 1]), ["(address)"]),
    ("counts-length", _set("autowisard.counts", [1]), ["autowisard.counts"]),
    ("table-rows", _drop_row, ["qlearning.table"]),
    ("q-value", _set("qlearning.table.0.1", "x"), ["qlearning.table[0][1]"]),
    ("alpha", _set("qlearning.config.alpha", 2.0), ["qlearning.config.alpha"]),
    ("max-states", _set("qlearning.config.max_states", 64), ["max_states"]),
    ("actions", _set("qlearning.actions", ["forward", "left", "right"]), ["qlearning.actions"]),
    ("reward", _set("qlearning.rewards.hit", None), ["qlearning.rewards.hit"]),
    ("last-spin", _set("qlearning.last_spin", 0), ["last_spin"]),
    ("rng-hex", _set("rng.qlearning", "0x123"), ["rng.qlearning"]),
    ("rng-type", _set("rng.autowisard", 5), ["rng.autowisard"]),
    ("top-list", lambda d: d.clear() or None, ["the key(s)"]),
]
# only the brick refuses these; wisardq takes the last of two identical cells (harmless there), and
# the relative score, recognize-at-the-cap and bleaching are wisardq options (docs/autowisard.md #7, #5, #4)
# that the brick does not implement
BRICK_ONLY = {"dup-cell", "relative-score", "recognize-at-cap", "bleaching"}
CASES.append(("dup-cell", _dup_cell, ["once"]))
CASES.append(("relative-score", _set("autowisard.config.score", "relative"), ["unknown: score"]))
CASES.append(("recognize-at-cap", _set("autowisard.config.at_cap", "recognize"), ["unknown: at_cap"]))
CASES.append(("bleaching", _set("autowisard.config.bleaching", True), ["unknown: bleaching"]))


def _bad_file(tmp_path: Path, good: dict[str, Any], edit: Callable[[dict[str, Any]], None]) -> Path:
    d = copy.deepcopy(good)
    edit(d)
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(d))
    return path


def _main(brick: ModuleType, capsys: pytest.CaptureFixture[str], *args: str) -> tuple[int, str]:
    code = brick.main(list(args))
    captured = capsys.readouterr()
    return code, captured.err


@pytest.mark.parametrize(("edit", "words"), [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_bad_knowledge_exit_2(brick: ModuleType, tmp_path: Path, capsys: pytest.CaptureFixture[str],
                              good: dict[str, Any], edit: Callable[[dict[str, Any]], None],
                              words: list[str]):  # fmt: skip
    path = _bad_file(tmp_path, good, edit)
    out = tmp_path / "out.json"
    code, err = _main(brick, capsys, "--knowledge-in", str(path), "--knowledge-out", str(out), "--cycles", "1")
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("wisardq_brick: error: ")
    assert str(path) in lines[0]  # names the file
    for w in words:
        assert w in lines[0], lines[0]
    assert not out.exists()


@pytest.mark.parametrize(("name", "edit"), [(c[0], c[1]) for c in CASES if c[0] not in BRICK_ONLY],
                         ids=[c[0] for c in CASES if c[0] not in BRICK_ONLY])  # fmt: skip
def test_wisardq_refuses_the_same_files(tmp_path: Path, good: dict[str, Any], name: str,
                                        edit: Callable[[dict[str, Any]], None]):  # fmt: skip
    # the two readers agree on what a knowledge file is
    path = _bad_file(tmp_path, good, edit)
    with pytest.raises(knowledge.KnowledgeError):
        knowledge.load(path)


def test_the_good_file_loads(brick: ModuleType, tmp_path: Path, good: dict[str, Any]):
    path = tmp_path / "good.json"
    path.write_text(json.dumps(good))
    assert brick.load(str(path)).n_states == len(good["autowisard"]["classes"])
    assert knowledge.load(path).n_states == len(good["autowisard"]["classes"])


@pytest.mark.parametrize(
    ("content", "words"),
    [
        (b"{not json", ["not valid JSON"]),
        (b'{"format": NaN}', ["NaN"]),
        (b'{"a": Infinity}', ["Infinity"]),
        (b"[1, 2]", ["JSON object at the top level"]),
        (b"\xff\xfe", ["not UTF-8"]),
        (b"[" * 100000 + b"]" * 100000, ["nested too deeply"]),
    ],
    ids=["syntax", "nan", "infinity", "list", "binary", "deep"],
)
def test_unreadable_knowledge_exit_2(brick: ModuleType, tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                     content: bytes, words: list[str]):  # fmt: skip
    path = tmp_path / "k.json"
    path.write_bytes(content)
    code, err = _main(brick, capsys, "--knowledge-in", str(path), "--knowledge-out", str(tmp_path / "o.json"))
    assert code == 2
    for w in words:
        assert w in err
    assert len(err.strip().splitlines()) == 1


def test_missing_file_and_directory(brick: ModuleType, tmp_path: Path, capsys: pytest.CaptureFixture[str]):
    out = str(tmp_path / "o.json")
    code, err = _main(brick, capsys, "--knowledge-in", str(tmp_path / "nope.json"), "--knowledge-out", out)
    assert code == 2 and "no such knowledge file" in err
    code, err = _main(brick, capsys, "--knowledge-in", str(tmp_path), "--knowledge-out", out)
    assert code == 2 and "is a directory" in err


def test_wrong_robot_for_preset(brick: ModuleType, tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                good: dict[str, Any]):  # fmt: skip
    path = tmp_path / "k.json"
    path.write_text(json.dumps(good))
    code, err = _main(brick, capsys, "--knowledge-in", str(path), "--preset", "paper-sim",
                      "--knowledge-out", str(tmp_path / "o.json"))  # fmt: skip
    assert code == 2 and "robot" in err and "paper-sim" in err


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["--cycles", "10"], ["--knowledge-out"]),
        (["--cycles", "-1", "--seed", "1"], ["cycles"]),
        (["--seed", "2**64"], ["--seed"]),
        (["--seed", "18446744073709551616"], ["--seed"]),
        (["--preset", "paper-mars", "--seed", "1"], ["--preset"]),
        (["--sim", "localhost", "--seed", "1"], ["HOST:PORT"]),
        (["--sim", "127.0.0.1:99999", "--seed", "1"], ["HOST:PORT"]),
        (["--speed", "1500", "--seed", "1"], ["--speed"]),
        (["--step-cm", "0", "--seed", "1"], ["--step-cm"]),
        (["--min-battery-v", "x", "--seed", "1"], ["--min-battery-v"]),
        (["--bogus"], ["unrecognized"]),
        ([], ["--seed is required"]),
    ],
    ids=["no-out", "cycles", "seed-expr", "seed-range", "preset", "sim-port", "sim-range", "speed", "step", "battery",
         "unknown", "no-seed"],
)  # fmt: skip
def test_bad_arguments_exit_2(brick: ModuleType, tmp_path: Path, capsys: pytest.CaptureFixture[str],
                              args: list[str], words: list[str]):  # fmt: skip
    if "--knowledge-out" not in words:
        args = [*args, "--knowledge-out", str(tmp_path / "o.json")]
    code, err = _main(brick, capsys, *args)
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("wisardq_brick: error: "), err
    for w in words:
        assert w in lines[0]


def test_knowledge_out_in_a_missing_folder(brick: ModuleType, tmp_path: Path, capsys: pytest.CaptureFixture[str]):
    code, err = _main(brick, capsys, "--seed", "1", "--knowledge-out", str(tmp_path / "no" / "k.json"))
    assert code == 2 and "does not exist" in err


def test_nobody_listening_on_sim_port(brick: ModuleType, tmp_path: Path, capsys: pytest.CaptureFixture[str]):
    import socket

    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()  # a port nobody listens on
    code, err = _main(brick, capsys, "--sim", f"127.0.0.1:{port}", "--seed", "1", "--knowledge-out",
                      str(tmp_path / "k.json"))  # fmt: skip
    assert code == 2 and "cannot connect" in err and "wisardq serve" in err


def test_as_a_program_no_traceback(tmp_path: Path):
    bad = tmp_path / "k.json"
    bad.write_text('{"format": "wisardq-knowledge"}')
    code, _out, err = run_brick_cli("--knowledge-in", str(bad), "--knowledge-out", str(tmp_path / "o.json"))
    assert code == 2
    assert "Traceback" not in err
    assert err.strip().splitlines() == [f"wisardq_brick: error: {bad}: (top level): expected the key(s) "
                                        "autowisard, encoder, qlearning, rng, robot, version"]  # fmt: skip
