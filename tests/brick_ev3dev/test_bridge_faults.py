"""The robot server under faults (issue 8, item 6): malformed, oversized and slow messages, clients
that vanish, too many clients, and the token that binding beyond loopback requires.

Everything listens on and connects to 127.0.0.1 only. The one test that binds 0.0.0.0 checks that
the server refuses without --allow-remote and a token, and with them demands the token over
127.0.0.1. Timeouts here are safety bounds (a broken server fails the test instead of hanging it);
no test asserts how long anything took.
"""

from __future__ import annotations

import contextlib
import json
import os
import socket
import struct
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest

from wisardq import knowledge
from wisardq.bridge import MAX_LINE, BindError, RobotServer, check_bind, connect, is_loopback, request

from .conftest import ROOT, run_brick_cli
from .test_bridge import Client, TinyRobot, _serve, _stop

TOKEN = "s3cret-token-for-tests-0123456789"
SAFETY_S = 30.0  # the longest any single wait may take before the test fails


def wait_until(cond: Callable[[], bool], what: str) -> None:
    """Poll ``cond`` until true; fail (not hang) after SAFETY_S. A safety bound, not a timing assertion."""
    deadline = time.monotonic() + SAFETY_S
    while not cond():
        if time.monotonic() > deadline:
            raise AssertionError(f"still not {what} after {SAFETY_S} s")
        time.sleep(0.01)


def raw_connect(server: RobotServer) -> socket.socket:
    s = socket.create_connection(server.address, timeout=SAFETY_S)
    return s


def read_line(s: socket.socket) -> bytes:
    """One line from a raw socket (b'' at EOF)."""
    buf = b""
    while not buf.endswith(b"\n"):
        chunk = s.recv(1)
        if not chunk:
            return buf
        buf += chunk
    return buf


def read_reply(s: socket.socket) -> dict[str, Any]:
    line = read_line(s)
    assert line, "the server closed the connection without a reply"
    reply = json.loads(line)
    assert isinstance(reply, dict)
    return reply


def at_eof(s: socket.socket) -> bool:
    try:
        return s.recv(1) == b""
    except ConnectionResetError:
        return True


class Log:
    def __init__(self) -> None:
        self.lines: list[str] = []
        self.lock = threading.Lock()

    def __call__(self, line: str) -> None:
        with self.lock:
            self.lines.append(line)

    def has(self, words: str) -> bool:
        with self.lock:
            return any(words in ln for ln in self.lines)


@pytest.fixture
def log() -> Log:
    return Log()


def make_server(log: Log | None = None, **kw: Any) -> RobotServer:
    return RobotServer(TinyRobot(), factory=TinyRobot, log=log, **kw)


@pytest.fixture
def fast(log: Log) -> Iterator[RobotServer]:
    """A server whose clients have 0.5 s per request line."""
    with make_server(log, timeout=0.5) as server:
        yield server


# -- slow messages -------------------------------------------------------------------------------------------
def test_half_a_line_then_silence_is_cut_off_and_others_are_served(fast: RobotServer, log: Log):
    stalled = raw_connect(fast)
    stalled.sendall(b'{"op": "se')  # and nothing more
    other = Client(fast.address)
    assert other(op="sense")["ok"] is True  # answered while the other connection is stalled
    other.close()
    reply = read_reply(stalled)
    assert reply == {"ok": False, "error": "no complete request within 0.5 s; closing the connection"}
    assert at_eof(stalled)
    stalled.close()
    after = Client(fast.address)
    assert after(op="sense")["ok"] is True
    after.close()
    assert log.has("closed: no complete request within 0.5 s")
    wait_until(lambda: fast.active_clients == 0, "back to no connections")


def test_a_trickling_client_cannot_hold_its_thread(fast: RobotServer):
    """One byte every 20 ms never completes a line in time: the whole line has a deadline, not each byte."""
    s = raw_connect(fast)
    stop = threading.Event()

    def trickle() -> None:
        try:
            while not stop.is_set():
                s.sendall(b" ")
                time.sleep(0.02)
        except OSError:
            pass  # the server hung up

    t = threading.Thread(target=trickle, daemon=True)
    t.start()
    try:
        assert "no complete request within" in read_reply(s)["error"]
        assert at_eof(s)
    finally:
        stop.set()
        t.join(SAFETY_S)
        s.close()
    wait_until(lambda: fast.active_clients == 0, "back to no connections")


def test_the_deadline_is_per_request_not_per_connection(log: Log):
    """A client that keeps asking outlives the timeout many times over (its requests take ~1/100 of it)."""
    with make_server(log, timeout=1.0) as server:
        c = Client(server.address)
        start = time.monotonic()
        n = 0
        while time.monotonic() - start < 2.5:  # longer than the timeout: the duration of the test, not a check
            assert c(op="sense")["ok"] is True
            n += 1
            time.sleep(0.01)
        assert c(op="act", action=1)["ok"] is True
        c.close()
        assert n > 1 and not log.has("closed")


def test_a_client_that_never_reads_its_replies_is_dropped(fast: RobotServer, log: Log):
    """Requests piped in without reading a reply: once the socket buffers fill, the connection is dropped.

    Usually the server's send of a reply times out ("a reply not taken"); sometimes TCP flow control
    stalls the client's own sends first, and the server sees no complete request in time instead.
    Either way the connection ends within the timeout and the server goes on.
    """
    s = raw_connect(fast)
    s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
    s.sendall(b'{"op": "sense"}\n')
    assert read_reply(s)["ok"] is True  # admitted: its handler runs
    assert fast.active_clients == 1
    stop = threading.Event()
    sent = [0]

    def flood() -> None:
        try:
            while not stop.is_set():
                s.sendall(b'{"op": "sense"}\n' * 64)
                sent[0] += 64
        except OSError:
            pass  # reset: the server gave up on us

    t = threading.Thread(target=flood, daemon=True)
    t.start()
    wait_until(lambda: fast.active_clients == 0, "dropped")
    stop.set()
    with contextlib.suppress(OSError):
        s.shutdown(socket.SHUT_RDWR)  # wakes the flood thread if it is blocked in sendall
    s.close()
    t.join(SAFETY_S)
    assert not t.is_alive()
    assert sent[0] > 0
    assert log.has("closed: a reply not taken within 0.5 s") or log.has("closed: no complete request"), log.lines
    c = Client(fast.address)
    assert c(op="sense")["ok"] is True
    c.close()


# -- malformed and oversized ---------------------------------------------------------------------------------
def test_oversize_line_without_newline_is_refused_at_once(fast: RobotServer):
    s = raw_connect(fast)
    s.sendall(b"x" * (MAX_LINE + 1))  # over the limit, no newline yet
    assert read_reply(s) == {"ok": False, "error": f"request longer than {MAX_LINE} bytes refused"}
    s.sendall(b"y" * 100_000 + b'\n{"op": "sense"}\n')  # the rest of that line is skipped
    assert read_reply(s)["ok"] is True
    s.close()


def test_megabytes_of_garbage_then_a_request(served_default: RobotServer):
    s = raw_connect(served_default)
    blob = os.urandom(3 * MAX_LINE).replace(b"\n", b"x")  # binary, no newline: one oversize line
    s.sendall(blob + b"\n" + b'{"op": "sense"}\n')
    assert "longer than" in read_reply(s)["error"]
    assert read_reply(s)["ok"] is True
    s.close()


@pytest.fixture
def served_default() -> Iterator[RobotServer]:
    with make_server() as server:
        yield server


def test_pipelined_and_split_requests(served_default: RobotServer):
    s = raw_connect(served_default)
    s.sendall(b'{"op": "sense"}\n{"op": "act", "action": 1}\n{"op"')
    assert read_reply(s)["ok"] is True
    assert read_reply(s)["ok"] is True
    s.sendall(b': "sense"}\n')  # the rest of the third, in a second packet
    assert read_reply(s)["ok"] is True
    s.close()


def test_deeply_nested_json_is_an_error_reply(served_default: RobotServer):
    c = Client(served_default.address)
    reply = c.send_raw(b"[" * 30_000 + b"]" * 30_000 + b"\n")
    assert reply["ok"] is False
    assert c(op="sense")["ok"] is True
    c.close()


# -- clients that vanish ---------------------------------------------------------------------------------
@pytest.mark.parametrize("how", ["close", "reset"])
def test_a_client_that_vanishes_mid_message(served_default: RobotServer, log: Log, how: str):
    for _ in range(5):
        s = raw_connect(served_default)
        s.sendall(b'{"op": "act", "act')
        if how == "reset":  # RST instead of FIN: SO_LINGER with a zero timeout
            s.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, struct.pack("ii", 1, 0))
        s.close()
    c = Client(served_default.address)
    assert c(op="sense")["ok"] is True
    c.close()
    wait_until(lambda: served_default.active_clients == 0, "back to no connections")
    assert served_default.service.robot.actions == []  # no half request was acted on


def test_a_client_that_vanishes_with_replies_unread(served_default: RobotServer):
    s = raw_connect(served_default)
    s.sendall(b'{"op": "act", "action": 1}\n' * 200)
    s.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, struct.pack("ii", 1, 0))
    s.close()
    wait_until(lambda: served_default.active_clients == 0, "back to no connections")
    c = Client(served_default.address)
    assert c(op="sense")["ok"] is True
    c.close()


# -- several clients, and too many ---------------------------------------------------------------------------
def test_too_many_clients_get_a_clear_error_and_the_others_are_served(log: Log):
    with make_server(log, max_clients=2) as server:
        a, b = Client(server.address), Client(server.address)
        assert a(op="sense")["ok"] is True and b(op="sense")["ok"] is True
        extra = raw_connect(server)
        assert read_reply(extra) == {"ok": False, "error": "server busy: 2 clients already connected; "
                                                           "try again later"}  # fmt: skip
        assert at_eof(extra)
        extra.close()
        # an extra client that sends its request before reading still gets the reason, not a reset
        eager = raw_connect(server)
        eager.sendall(b'{"op": "sense"}\n')
        assert "server busy" in read_reply(eager)["error"]
        eager.close()
        assert a(op="act", action=1)["ok"] is True and b(op="sense")["ok"] is True
        a.close()
        wait_until(lambda: server.active_clients == 1, "down to one connection")
        c = Client(server.address)  # a slot is free again
        assert c(op="sense")["ok"] is True
        c.close()
        b.close()
        assert log.has("refused: 2 clients already connected")


def test_a_flood_of_connections_leaves_the_server_serving(log: Log):
    with make_server(log, max_clients=3) as server:
        keep = Client(server.address)
        assert keep(op="sense")["ok"] is True
        socks = [raw_connect(server) for _ in range(40)]
        for s in socks:
            s.close()
        assert keep(op="sense")["ok"] is True
        keep.close()
        wait_until(lambda: server.active_clients == 0, "back to no connections")
        c = Client(server.address)
        assert c(op="sense")["ok"] is True
        c.close()


def test_good_and_bad_clients_at_once():
    """Six clients at the same time: three well-behaved, three sending every kind of junk."""
    with make_server(max_clients=8, timeout=5.0) as server:
        errors: list[BaseException] = []

        def good() -> None:
            try:
                c = Client(server.address)
                for _ in range(100):
                    assert c(op="act", action=2)["ok"] is True
                    assert c(op="sense")["ok"] is True
                c.close()
            except BaseException as e:
                errors.append(e)

        def bad(k: int) -> None:
            try:
                c = Client(server.address)
                junk = [b"{nope\n", b"\xff\n", b"[]\n", b'{"op": "act", "action": 9}\n', b"x" * (MAX_LINE + 5) + b"\n",
                        b'{"op": "hello", "token": 5}\n']  # fmt: skip
                for _ in range(20):
                    for j in junk:
                        assert c.send_raw(j)["ok"] is False
                if k == 0:
                    c.sock.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, struct.pack("ii", 1, 0))
                    c.f.write(b'{"op": "se')
                    c.f.flush()
                c.close()
            except BaseException as e:
                errors.append(e)

        threads = [threading.Thread(target=good) for _ in range(3)] + [
            threading.Thread(target=bad, args=(k,)) for k in range(3)
        ]
        for t in threads:
            t.start()
        for t in threads:
            t.join(SAFETY_S * 4)
        assert not any(t.is_alive() for t in threads)
        assert not errors, errors
        assert server.service.robot.actions == [2] * 300  # every good act arrived, no bad one did
        wait_until(lambda: server.active_clients == 0, "back to no connections")


# -- the token -------------------------------------------------------------------------------------------
@pytest.fixture
def guarded(log: Log) -> Iterator[RobotServer]:
    with make_server(log, token=TOKEN) as server:
        yield server


def test_token_server_demands_hello_first(guarded: RobotServer, log: Log):
    s = raw_connect(guarded)
    s.sendall(b'{"op": "act", "action": 0}\n')
    assert "needs a token" in read_reply(s)["error"]
    assert at_eof(s)
    s.close()
    assert guarded.service.robot.actions == []  # refused, not performed
    assert log.has("closed: a request before hello")


@pytest.mark.parametrize(
    "hello",
    [{"op": "hello", "token": "wrong-token-wrong-token-wrong"}, {"op": "hello", "token": TOKEN[:-1]},
     {"op": "hello", "token": TOKEN + "x"}, {"op": "hello", "token": ""}, {"op": "hello"},
     {"op": "hello", "token": 123}, {"op": "hello", "token": TOKEN, "x": 1}],
    ids=["wrong", "prefix", "longer", "empty", "missing", "not-a-string", "extra-key"],
)  # fmt: skip
def test_wrong_token_refused_and_connection_closed(guarded: RobotServer, hello: dict[str, Any]):
    s = raw_connect(guarded)
    s.sendall(json.dumps(hello).encode() + b"\n")
    assert read_reply(s)["ok"] is False
    assert at_eof(s)
    s.close()


def test_garbage_before_hello_closes(guarded: RobotServer):
    s = raw_connect(guarded)
    s.sendall(b"{garbage\n")
    assert "needs a token" in read_reply(s)["error"]
    assert at_eof(s)
    s.close()


def test_right_token_then_the_protocol_as_usual(guarded: RobotServer):
    sock, f = connect(*guarded.address, token=TOKEN)
    assert request(f, {"op": "sense"})["ok"] is True
    assert request(f, {"op": "act", "action": 0})["ok"] is True
    assert request(f, {"op": "bogus"})["ok"] is False  # errors after hello keep the connection
    assert request(f, {"op": "sense"})["ok"] is True
    f.close()
    sock.close()


def test_tokenless_loopback_is_unchanged_and_accepts_any_hello(served_default: RobotServer):
    c = Client(served_default.address)
    assert c(op="sense")["ok"] is True  # no hello needed (the leJOS client sends none)
    assert c(op="hello") == {"ok": True}
    assert c(op="hello", token="anything") == {"ok": True}
    assert c(op="hello", token=1)["ok"] is False  # still a malformed request, connection usable
    assert c(op="sense")["ok"] is True
    c.close()


# -- binding beyond loopback -------------------------------------------------------------------------------
@pytest.mark.parametrize("host", ["127.0.0.1", "127.1.2.3", "localhost", "::1"])
def test_loopback_names(host: str):
    assert is_loopback(host)
    check_bind(host, None, False)


@pytest.mark.parametrize("host", ["0.0.0.0", "", "::", "192.168.1.10", "10.0.0.1"])
def test_not_loopback(host: str):
    assert not is_loopback(host)
    with pytest.raises(BindError, match="--allow-remote"):
        check_bind(host, None, False)
    with pytest.raises(BindError, match="--allow-remote"):
        check_bind(host, TOKEN, False)
    with pytest.raises(BindError, match="needs a shared token"):
        check_bind(host, None, True)
    check_bind(host, TOKEN, True)  # only checked here; nothing is bound


@pytest.mark.parametrize("token", ["short", "x" * 15, "has a space in it ok", "tab\there-0123456789", "é" * 20])
def test_weak_or_odd_tokens_refused(token: str):
    with pytest.raises(BindError, match="token"):
        check_bind("127.0.0.1", token, False)


def test_robot_server_refuses_remote_without_flag_and_token():
    for kw in ({}, {"allow_remote": True}, {"token": TOKEN}):
        with pytest.raises(BindError):
            RobotServer(TinyRobot(), host="0.0.0.0", **kw)  # refused before any socket is made


def _serve_exit(*args: str, env: dict[str, str] | None = None) -> subprocess.CompletedProcess[str]:
    full_env = None if env is None else {**os.environ, **env}
    return subprocess.run([sys.executable, "-m", "wisardq", "serve", "--port", "0", *args], capture_output=True,
                          text=True, timeout=120, cwd=ROOT, env=full_env)  # fmt: skip


@pytest.mark.parametrize(
    ("args", "env", "words"),
    [(["--host", "0.0.0.0"], None, "needs --allow-remote and a shared token"),
     (["--host", "0.0.0.0", "--allow-remote"], None, "needs a shared token"),
     (["--host", "0.0.0.0", "--token", TOKEN], None, "needs --allow-remote"),
     (["--host", "0.0.0.0"], {"WISARDQ_TOKEN": TOKEN}, "needs --allow-remote"),
     (["--host", "0.0.0.0", "--allow-remote"], {"WISARDQ_TOKEN": ""}, "needs a shared token"),
     (["--host", "0.0.0.0", "--allow-remote", "--token", "short"], None, "at least 16 characters"),
     (["--token", "short"], None, "at least 16 characters"),
     (["--timeout", "0"], None, "seconds"), (["--timeout", "nan"], None, "seconds"),
     (["--max-clients", "0"], None, "clients")],
    ids=["bare", "no-token", "no-flag", "env-no-flag", "empty-env", "weak-remote", "weak-local", "timeout-0",
         "timeout-nan", "clients-0"],
)  # fmt: skip
def test_serve_refuses_to_start_exit_2(args: list[str], env: dict[str, str] | None, words: str):
    p = _serve_exit(*args, env=env)
    assert p.returncode == 2, p.stderr
    assert words in p.stderr and "Traceback" not in p.stderr
    assert p.stdout == ""  # never said it was listening
    last = p.stderr.strip().splitlines()[-1]  # argparse prints its usage above; ours is one line
    assert words in last


@pytest.mark.parametrize("via", ["flag", "env"])
def test_serve_beyond_loopback_with_flag_and_token_demands_it(via: str, monkeypatch: pytest.MonkeyPatch):
    args = ["--host", "0.0.0.0", "--allow-remote"]
    if via == "flag":
        args += ["--token", TOKEN]
    else:
        monkeypatch.setenv("WISARDQ_TOKEN", TOKEN)
    proc, host, port = _serve(*args)
    try:
        assert host == "0.0.0.0"
        s = socket.create_connection(("127.0.0.1", port), timeout=SAFETY_S)  # loopback only, as everywhere here
        s.sendall(b'{"op": "sense"}\n')
        assert "needs a token" in read_reply(s)["error"]
        s.close()
        sock, f = connect("127.0.0.1", port, token=TOKEN)
        assert request(f, {"op": "sense"})["ok"] is True
        f.close()
        sock.close()
    finally:
        assert _stop(proc) == 0


def _sense_once(address: tuple[str, int]) -> dict[str, Any]:
    """One connection, one sense. While a slot is still taken the server either says it is busy or, when
    its refusal threads are all busy too, hangs up at once: both read as a refusal here."""
    b = Client(address)
    try:
        return b(op="sense")
    except (json.JSONDecodeError, ConnectionError):
        return {"ok": False, "error": "hung up"}
    finally:
        b.close()


def test_serve_timeout_and_max_clients_options():
    # 5 s, not 2: the busy check below must come before a's idle limit even on a loaded machine
    proc, host, port = _serve("--timeout", "5", "--max-clients", "1")
    try:
        a = Client((host, port))
        assert a(op="sense")["ok"] is True
        extra = socket.create_connection((host, port), timeout=SAFETY_S)
        assert read_reply(extra) == {"ok": False, "error": "server busy: 1 clients already connected; "
                                                           "try again later"}  # fmt: skip
        extra.close()
        # a stalls past its 5 s: cut off, and the server goes on
        assert "no complete request within 5 s" in json.loads(a.f.readline())["error"]
        a.close()
        deadline = time.monotonic() + SAFETY_S
        while True:  # until a's slot is free (a safety-bounded retry, not a timing assertion)
            reply = _sense_once((host, port))
            if reply.get("ok") or time.monotonic() > deadline:
                break
        assert reply["ok"] is True
    finally:
        proc.send_signal(2)
        _out, err = proc.communicate(timeout=SAFETY_S)
    assert "refused: 1 clients already connected" in err and "closed: no complete request" in err


# -- the brick's --sim client with a token --------------------------------------------------------------------
def _brick_args(address: tuple[str, int], out: Path, *extra: str) -> list[str]:
    return ["--sim", f"{address[0]}:{address[1]}", "--preset", "paper-ev3", "--cycles", "8", "--seed", "3",
            "--knowledge-out", str(out), "--quiet", *extra]  # fmt: skip


def test_brick_sim_with_token_flag(guarded: RobotServer, tmp_path: Path):
    out = tmp_path / "k.json"
    code, stdout, err = run_brick_cli(*_brick_args(guarded.address, out, "--token", TOKEN))
    assert code == 0, err
    assert "8 cycles" in stdout and knowledge.load(out).config.robot == "ev3"
    assert len(guarded.service.robot.actions) == 8


def test_brick_sim_with_token_from_the_environment(guarded: RobotServer, tmp_path: Path):
    out = tmp_path / "k.json"
    code, _stdout, err = run_brick_cli(*_brick_args(guarded.address, out), env={"WISARDQ_TOKEN": TOKEN})
    assert code == 0, err


def test_brick_sim_wrong_token_exit_2(guarded: RobotServer, tmp_path: Path):
    out = tmp_path / "k.json"
    code, _stdout, err = run_brick_cli(*_brick_args(guarded.address, out, "--token", "x" * 20))
    assert code == 2
    assert "refused the token" in err and "wrong token" in err and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1 and not out.exists()


def test_brick_sim_without_token_on_a_token_server(guarded: RobotServer, tmp_path: Path):
    out = tmp_path / "k.json"
    code, _stdout, err = run_brick_cli(*_brick_args(guarded.address, out))
    assert code == 1
    assert "needs a token" in err and "nothing learned" in err and "Traceback" not in err
    assert not out.exists()


def test_brick_token_against_a_tokenless_server(served_default: RobotServer, tmp_path: Path):
    code, _stdout, err = run_brick_cli(*_brick_args(served_default.address, tmp_path / "k.json", "--token", TOKEN))
    assert code == 0, err


def test_brick_token_without_sim_exit_2(tmp_path: Path):
    code, _stdout, err = run_brick_cli("--seed", "1", "--token", TOKEN, "--knowledge-out", str(tmp_path / "k.json"))
    assert code == 2 and "--token is for a served robot" in err


def test_brick_saves_what_it_learned_when_the_server_goes_away(tmp_path: Path):
    """The simulator dies mid-run: the brick exits 1 with one line and keeps the knowledge of its whole cycles."""
    from wisardq.bridge import RobotService

    service = RobotService(TinyRobot())
    listener = socket.create_server(("127.0.0.1", 0))
    listener.settimeout(SAFETY_S)

    def serve_one() -> None:  # a server that answers until the 6th act, then vanishes without a reply
        conn, _ = listener.accept()
        with conn, conn.makefile("rwb") as f:
            for line in f:
                req = json.loads(line)
                if req.get("op") == "act" and len(service.robot.actions) == 5:
                    return
                f.write(json.dumps(service.handle(req)).encode() + b"\n")
                f.flush()

    t = threading.Thread(target=serve_one, daemon=True)
    t.start()
    try:
        out = tmp_path / "k.json"
        code, _stdout, err = run_brick_cli(*_brick_args(listener.getsockname()[:2], out))
    finally:
        t.join(SAFETY_S)
        listener.close()
    assert code == 1, err
    assert "the simulator closed the connection" in err and "knowledge after 5 cycles" in err
    assert len(err.strip().splitlines()) == 1
    assert knowledge.load(out).config.robot == "ev3"
