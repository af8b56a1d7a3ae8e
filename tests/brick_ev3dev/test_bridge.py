"""The robot bridge (wisardq.bridge, ``wisardq serve``) and the brick's ``--sim`` mode over it."""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import threading
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from wisardq import knowledge
from wisardq.bridge import MAX_LINE, RobotServer, connect, request
from wisardq.robot import EV3Reading, Outcome, SonarReading

from .conftest import ROOT, run_brick_cli


class TinyRobot:
    """A robot of our own: a wall 3 forward moves ahead; spins press nothing."""

    kind = "ev3"

    def __init__(self, seed: int = 0) -> None:
        self.seed = seed
        self.steps = 0
        self.actions: list[int] = []

    def sense(self) -> EV3Reading:
        d = 90.0 - 30.0 * self.steps
        return EV3Reading(distance_cm=d if d > 0 else float("nan"), touch_left=self.steps >= 3, touch_right=False)

    def act(self, action: int) -> Outcome:
        self.actions.append(action)
        if action == 0 and self.steps < 3:
            self.steps += 1
            return Outcome(hit=False, moved_m=0.03)
        return Outcome(hit=action == 0, moved_m=0.0)


class Client:
    def __init__(self, address: tuple[str, int]) -> None:
        self.sock, self.f = connect(*address)

    def send_raw(self, data: bytes) -> dict[str, Any]:
        self.f.write(data)
        self.f.flush()
        return json.loads(self.f.readline(MAX_LINE + 1))

    def __call__(self, **msg: Any) -> dict[str, Any]:
        return request(self.f, msg)

    def close(self) -> None:
        self.f.close()
        self.sock.close()


@pytest.fixture
def served() -> Iterator[tuple[RobotServer, list[TinyRobot]]]:
    made: list[TinyRobot] = []

    def factory(seed: int) -> TinyRobot:
        made.append(TinyRobot(seed))
        return made[-1]

    with RobotServer(factory(0), factory=factory) as server:
        yield server, made


@pytest.fixture
def client(served: tuple[RobotServer, list[TinyRobot]]) -> Iterator[Client]:
    c = Client(served[0].address)
    yield c
    c.close()


def test_listens_on_loopback_by_default(served):
    host, port = served[0].address
    assert host == "127.0.0.1" and port > 0


def test_sense_and_act(client: Client, served):
    assert client(op="sense") == {"ok": True, "reading": {"distance_cm": 90.0, "touch_left": False,
                                                          "touch_right": False}}  # fmt: skip
    assert client(op="act", action=0) == {"ok": True, "hit": False, "moved_m": 0.03}
    assert client(op="act", action=1) == {"ok": True, "hit": False, "moved_m": 0.0}
    assert served[1][0].actions == [0, 1]
    for _ in range(2):
        client(op="act", action=0)
    # NaN (here: the robot's "no echo") travels as null; JSON has no NaN
    assert client(op="sense")["reading"] == {"distance_cm": None, "touch_left": True, "touch_right": False}
    assert client(op="act", action=0)["hit"] is True


def test_sonar_reading_non_finite_as_null():
    class Sonar:
        kind = "sonar13"

        def sense(self) -> SonarReading:
            r = np.full(13, 0.5)
            r[0], r[12] = np.inf, np.nan
            return SonarReading(ranges=r)

        def act(self, action: int) -> Outcome:
            return Outcome(hit=False)

    with RobotServer(Sonar()) as server:
        c = Client(server.address)
        ranges = c(op="sense")["reading"]["ranges"]
        c.close()
    assert ranges == [None] + [0.5] * 11 + [None]


@pytest.mark.parametrize(
    ("raw", "words"),
    [
        (b"{not json\n", "not a JSON request"),
        (b'{"op": "sense"\n', "not a JSON request"),
        (b"\xff\xfe\n", "not a JSON request"),
        (b'{"op": "act", "action": NaN}\n', "not a JSON request"),
        (b"[1, 2]\n", "JSON object"),
        (b'{"op": "fly"}\n', "unknown op"),
        (b'{"cmd": "sense"}\n', "unknown op"),
        (b'{"op": "act"}\n', "act takes the keys action, op"),
        (b'{"op": "sense", "x": 1}\n', "sense takes the keys op"),
        (b'{"op": "act", "action": 3}\n', "action must be 0"),
        (b'{"op": "act", "action": true}\n', "action must be 0"),
        (b'{"op": "act", "action": "0"}\n', "action must be 0"),
        (b'{"op": "reset", "seed": -1}\n', "seed must be"),
    ],
    ids=["garbage", "truncated", "binary", "nan", "list", "unknown-op", "no-op", "no-action", "extra-key",
         "action-range", "action-bool", "action-str", "seed"],
)  # fmt: skip
def test_malformed_request_gets_an_error_and_the_connection_stays_usable(client: Client, raw: bytes, words: str):
    reply = client.send_raw(raw)
    assert reply["ok"] is False and words in reply["error"]
    assert client(op="sense")["ok"] is True  # the next request still works


def test_oversize_line_refused_and_connection_usable(client: Client):
    big = b'{"op": "sense", "pad": "' + b"x" * (MAX_LINE + 10) + b'"}\n'
    reply = client.send_raw(big)
    assert reply == {"ok": False, "error": f"request longer than {MAX_LINE} bytes refused"}
    assert client(op="sense")["ok"] is True
    # exactly at the limit (newline included) is still a request
    pad = MAX_LINE - len(b'{"op": "sense"}\n')
    assert client.send_raw(b" " * pad + b'{"op": "sense"}\n')["ok"] is True
    assert client.send_raw(b" " * (pad + 1) + b'{"op": "sense"}\n')["ok"] is False
    assert client(op="sense")["ok"] is True


def test_blank_lines_are_ignored(client: Client):
    assert client.send_raw(b"\n\r\n" + b'{"op": "sense"}\n')["ok"] is True


def test_reset_makes_a_fresh_robot_from_the_factory(client: Client, served):
    client(op="act", action=0)
    assert client(op="reset", seed=42) == {"ok": True}
    assert served[1][-1].seed == 42 and len(served[1]) == 2
    assert client(op="sense")["reading"]["distance_cm"] == 90.0  # the new robot


def test_reset_without_factory_refused():
    with RobotServer(TinyRobot()) as server:
        c = Client(server.address)
        assert c(op="reset", seed=1) == {"ok": False, "error": "this server cannot reset its robot"}
        assert c(op="sense")["ok"] is True
        c.close()


def test_close_replies_then_hangs_up(client: Client, served):
    assert client(op="close") == {"ok": True}
    assert client.f.readline() == b""  # EOF: the server closed this connection
    other = Client(served[0].address)  # the server still serves others
    assert other(op="sense")["ok"] is True
    other.close()


def test_a_failing_robot_is_an_error_reply():
    class Broken(TinyRobot):
        def act(self, action: int) -> Outcome:
            raise RuntimeError("motor on fire")

    with RobotServer(Broken()) as server:
        c = Client(server.address)
        reply = c(op="act", action=0)
        assert reply["ok"] is False and "motor on fire" in reply["error"]
        assert c(op="sense")["ok"] is True
        c.close()


def test_connections_in_parallel(served):
    errors: list[BaseException] = []

    def worker() -> None:
        try:
            c = Client(served[0].address)
            for _ in range(50):
                assert c(op="act", action=1)["ok"] is True
                assert c(op="sense")["ok"] is True
            c.close()
        except BaseException as e:
            errors.append(e)

    threads = [threading.Thread(target=worker) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(30)
    assert not errors
    assert len(served[1][0].actions) == 200  # every request reached the one robot, none lost


def test_brick_sim_mode_drives_the_served_robot(served, tmp_path: Path):
    host, port = served[0].address
    out = tmp_path / "k.json"
    code, stdout, err = run_brick_cli("--sim", f"{host}:{port}", "--preset", "paper-ev3", "--cycles", "12",
                                      "--seed", "3", "--knowledge-out", str(out), "--quiet")  # fmt: skip
    assert code == 0, err
    assert "12 cycles" in stdout and stdout.count("\n") == 1  # --quiet: the summary only
    assert len(served[1][0].actions) == 12
    assert knowledge.load(out).config.robot == "ev3"


def test_brick_refuses_a_robot_of_the_wrong_kind(tmp_path: Path):
    class Sonar(TinyRobot):
        def sense(self) -> SonarReading:  # type: ignore[override]
            return SonarReading(ranges=np.full(13, 1.0))

    with RobotServer(Sonar()) as server:
        host, port = server.address
        code, _out, err = run_brick_cli("--sim", f"{host}:{port}", "--seed", "1", "--knowledge-out",
                                        str(tmp_path / "k.json"))  # fmt: skip
    assert code == 1
    assert "serves a sonar13 robot but the agent is ev3" in err and "Traceback" not in err


# -- wisardq serve ----------------------------------------------------------------------------------------
def _serve(*args: str) -> tuple[subprocess.Popen[str], str, int]:
    proc = subprocess.Popen([sys.executable, "-m", "wisardq", "serve", "--port", "0", *args],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT)  # fmt: skip
    assert proc.stdout is not None
    first = proc.stdout.readline()
    if not first.startswith("listening on "):
        proc.kill()
        _out, err = proc.communicate()
        raise AssertionError(first + err)
    host, _, port = first.split()[-1].rpartition(":")
    return proc, host, int(port)


def _stop(proc: subprocess.Popen[str]) -> int:
    """Ctrl-C the server; collect its output (closing the pipes) and its exit code."""
    proc.send_signal(signal.SIGINT)
    try:
        _out, err = proc.communicate(timeout=30)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.communicate()
        raise
    assert "Traceback" not in err, err
    return proc.returncode


def test_serve_command_prints_the_port_and_serves_the_ev3():
    proc, host, port = _serve("--robot", "ev3", "--world", "ev3-arena", "--seed", "5")
    try:
        assert host == "127.0.0.1"
        c = Client((host, port))
        reading = c(op="sense")["reading"]
        assert set(reading) == {"distance_cm", "touch_left", "touch_right"}
        assert isinstance(reading["distance_cm"], float) and 0 <= reading["distance_cm"] <= 255
        act = c(op="act", action=0)
        assert act["ok"] is True and isinstance(act["hit"], bool)
        assert c(op="reset", seed=5) == {"ok": True}
        assert c(op="sense")["reading"] == reading  # reset with the same seed: the same start pose
        c.close()
    finally:
        assert _stop(proc) == 0


def test_a_cold_serve_compiles_the_body_before_it_listens(tmp_path: Path):
    """On an empty numba cache the body's kernels are compiled, and cached, before the port is printed: a
    client's first sense no longer waits on a compile longer than its socket timeout (a server stopped
    mid-compile wrote no cache, so every later cold start failed the same way)."""
    cache = tmp_path / "numba"
    proc = subprocess.Popen([sys.executable, "-m", "wisardq", "serve", "--port", "0", "--robot", "ev3"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT,
                            env={**os.environ, "NUMBA_CACHE_DIR": str(cache)})  # fmt: skip
    try:
        assert proc.stdout is not None
        first = proc.stdout.readline()
        assert first.startswith("listening on "), first
        cached = {f.name.split("-")[0] for f in cache.rglob("*.nbi")}
        assert {"robot.move_kernel", "robot.ev3_sense_kernel"} <= cached, sorted(cached)
    finally:
        proc.send_signal(signal.SIGINT)
        _out, err = proc.communicate(timeout=60)
    assert proc.returncode == 0 and "serve: compiling kernels, first run only" in err, err


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_serve_stops_cleanly_on_sigint_or_sigterm_even_started_with_sigint_ignored(signum: int):
    """A server started in the background of a script inherits SIGINT ignored; it stops on it all the same."""
    proc = subprocess.Popen([sys.executable, "-m", "wisardq", "serve", "--port", "0", "--robot", "ev3"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_IGN))  # fmt: skip
    assert proc.stdout is not None
    assert proc.stdout.readline().startswith("listening on ")
    proc.send_signal(signum)
    _out, err = proc.communicate(timeout=60)
    assert proc.returncode == 0 and "Traceback" not in err, err


def test_serve_sonar13():
    proc, host, port = _serve("--robot", "sonar13")
    try:
        c = Client((host, port))
        ranges = c(op="sense")["reading"]["ranges"]
        assert len(ranges) == 13
        c.close()
    finally:
        _stop(proc)


@pytest.mark.parametrize(
    ("args", "words"),
    [(["--port", "70000"], "port"), (["--world", "no-such-world"], "no-such-world"), (["--seed", "-1"], "seed"),
     (["--robot", "mars"], "robot")],
    ids=["port", "world", "seed", "robot"],
)  # fmt: skip
def test_serve_bad_input_exit_2(args: list[str], words: str):
    p = subprocess.run([sys.executable, "-m", "wisardq", "serve", *args], capture_output=True, text=True,
                       timeout=120, cwd=ROOT)  # fmt: skip
    assert p.returncode == 2, p.stderr
    assert words in p.stderr and "Traceback" not in p.stderr


def test_serve_port_in_use_exit_2():
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    s.listen()
    try:
        p = subprocess.run([sys.executable, "-m", "wisardq", "serve", "--port", str(s.getsockname()[1])],
                           capture_output=True, text=True, timeout=120, cwd=ROOT)  # fmt: skip
    finally:
        s.close()
    assert p.returncode == 2 and "cannot listen" in p.stderr


# -- the closed loop (issue 6, "Show"): served simulator + brick controller == wisardq alone ---------------
@pytest.mark.slow
@pytest.mark.parametrize(
    ("robot", "world", "preset", "seed"),
    [("ev3", "ev3-arena", "paper-ev3", 1), ("ev3", "ev3-arena", "paper-ev3", 7),
     ("ev3", "ev3-arena", "paper-ev3", 2**63 + 3), ("sonar13", "env1", "paper-sim", 5)],
    ids=["ev3-1", "ev3-7", "ev3-big", "sonar13-5"],
)  # fmt: skip
def test_closed_loop_bit_for_bit(tmp_path: Path, robot: str, world: str, preset: str, seed: int):
    from wisardq.loop.session import simulate
    from wisardq.sim.world import load_world

    run = simulate(load_world(world), robot, 250, seed, preset_name=preset)
    expected = json.loads(knowledge.dumps(knowledge.to_dict(run.agent)))

    proc, host, port = _serve("--robot", robot, "--world", world, "--seed", str(seed))
    try:
        out = tmp_path / "k.json"
        code, _stdout, err = run_brick_cli("--sim", f"{host}:{port}", "--preset", preset, "--cycles", "250",
                                           "--seed", str(seed), "--knowledge-out", str(out), "--quiet")  # fmt: skip
        assert code == 0, err
    finally:
        _stop(proc)
    got = json.loads(out.read_text())
    assert got["autowisard"] == expected["autowisard"]
    assert got["qlearning"] == expected["qlearning"]
    assert got["rng"] == expected["rng"]
    # the run actually explored: several states, hits and free moves
    assert len(got["autowisard"]["classes"]) >= 3
    assert 0 < int(run.trace.hits.sum()) < 250
