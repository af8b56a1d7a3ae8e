"""The hostile-input corpus replayed in CI (issue 15, item 5): every input is refused with exit 2 (or,
for a mutation that stayed valid, simply runs), in worker processes with a memory and a time limit;
nothing crashes, hangs or is lost. The table in docs/reliability.md comes from the same replay
(``benchmarks/fuzz_corpus.py``)."""

from __future__ import annotations

import json
import socket
from pathlib import Path
from typing import Any

import pytest

from wisardq.bridge import RobotServer
from wisardq.loop.session import make_robot, resolve_world

from . import corpus, replay

TOKEN = "fuzz-token-0123456789abcdef"


@pytest.fixture(scope="module")
def results(tmp_path_factory) -> list[dict[str, Any]]:
    cases = corpus.build(tmp_path_factory.mktemp("fuzz"))
    assert len(cases) >= 300 and sum(c.must_refuse for c in cases) >= 150
    return replay.replay(cases)


def test_nothing_crashes_hangs_or_runs_out_of_memory(results):
    bad = [(r["kind"], r["name"], r["outcome"], r["message"][:200]) for r in results
           if r["outcome"] not in ("refused", "accepted") or r["traceback"]]  # fmt: skip
    assert not bad


def test_every_hand_written_input_is_refused_with_exit_2_naming_the_file(results):
    hand = [r for r in results if r["must_refuse"]]
    assert {r["kind"] for r in hand} == {"world", "robot", "knowledge", "checkpoint", "sweep spec", "special file"}
    not_refused = [(r["kind"], r["name"], r["outcome"]) for r in hand if r["outcome"] != "refused"]
    assert not not_refused
    unnamed = [(r["kind"], r["name"], r["message"][:120]) for r in hand if not r["names_input"]]
    assert not unnamed


def test_mutations_are_refused_or_valid_and_refusals_name_the_file(results):
    mutated = [r for r in results if not r["must_refuse"]]
    assert len(mutated) >= 200
    assert sum(r["outcome"] == "refused" for r in mutated) > len(mutated) // 2  # most mutations break the file
    assert all(r["names_input"] for r in mutated if r["outcome"] == "refused")


def test_nothing_is_lost_or_overwritten(results):
    assert not [(r["kind"], r["name"], r["lost"]) for r in results if r["lost"]]


def test_no_yaml_tag_ran_anything():
    assert not Path("/tmp/wisardq-fuzz-pwned").exists()


def _exchange(address: tuple[str, int], message: bytes) -> bytes:
    with socket.create_connection(address, timeout=30) as s:
        s.sendall(message)
        s.shutdown(socket.SHUT_WR)
        data = b""
        while chunk := s.recv(65536):
            data += chunk
        return data


@pytest.mark.parametrize("token", [None, TOKEN])
def test_server_messages_get_clean_replies_and_the_server_goes_on(token: str | None):
    world = resolve_world("ev3-arena")
    with RobotServer(make_robot(world, "ev3", 0), factory=lambda s: make_robot(world, "ev3", s), token=token,
                     timeout=5.0, hello_timeout=5.0) as server:  # fmt: skip
        messages = corpus.server_messages()
        assert len(messages) >= 60
        for name, message in messages:
            replies = [json.loads(line) for line in _exchange(server.address, message).splitlines() if line.strip()]
            assert replies, name
            assert all(isinstance(r, dict) and isinstance(r.get("ok"), bool) for r in replies), name
            if token is not None:  # nothing before the right hello is served
                assert replies[0]["ok"] is False, name
        hello = json.dumps({"op": "hello", "token": token}).encode() + b"\n" if token else b""
        answer = _exchange(server.address, hello + b'{"op": "sense"}\n').splitlines()[-1]
        assert json.loads(answer)["ok"] is True  # still serving after all of it
