"""The robot bridge: any :class:`~wisardq.robot.Robot` served over TCP as JSON lines (docs/bridge.md).

Controllers in any language (the ev3dev brick controller's ``--sim`` mode, the leJOS one, a test)
drive a simulated robot through four requests, one JSON object per line, one reply per request::

    {"op": "sense"}                -> {"ok": true, "reading": {"distance_cm": 42.0, "touch_left": false,
                                                               "touch_right": false}}      (ev3)
                                      {"ok": true, "reading": {"ranges": [13 numbers or null]}} (sonar13)
    {"op": "act", "action": 0|1|2} -> {"ok": true, "hit": false, "moved_m": 0.03}
    {"op": "reset", "seed": S}     -> {"ok": true}       (a fresh robot from the server's factory)
    {"op": "close"}                -> {"ok": true}       then the server closes this connection
    {"op": "hello", "token": T}    -> {"ok": true}       (the first request, on a server with a token)

Anything wrong gets ``{"ok": false, "error": "..."}`` and the connection stays usable: a line that
is not JSON, an unknown op, a bad action, and a line longer than ``max_line`` bytes (default
:data:`MAX_LINE`; refused unread, the server skips to the next newline). Blank lines are ignored;
they extend no time limit. Non-finite numbers are sent as ``null`` (JSON has no NaN or Infinity):
a sonar range or ultrasonic distance of ``null`` means "no echo".

Faults that end a connection (``{"ok": false, "error": ...}`` first, then the server hangs up):

- no accepted first request within ``hello_timeout`` seconds of connecting (default
  :data:`DEFAULT_HELLO_TIMEOUT_S`): on a server with a token, the ``hello`` with the right token; on
  one without, any request answered ``"ok": true``. Blank lines, junk and refused requests do not
  extend it, so unauthenticated clients cannot hold the server's slots for longer than this;
- no complete request within ``timeout`` seconds of the previous reply (idle time; a stalled or
  trickling client cannot hold its thread);
- more than ``max_clients`` connections at once, or more than ``max_per_host`` from one address
  (the extra one is told the server is busy);
- on a server with a token, a first request that is not a ``hello`` with the right token.

A client that vanishes, even mid-line, only ends its own connection.

The server listens on loopback unless told otherwise; anything else needs ``allow_remote=True``
and a token (:func:`check_bind`). One thread per connection; requests on the one robot are
serialised with a lock.
"""

from __future__ import annotations

import hmac
import ipaddress
import json
import math
import socket
import socketserver
import threading
import time
from collections.abc import Callable
from typing import Any

from wisardq.errors import BindError, LineTimeout, ProtocolError
from wisardq.robot import ACTIONS, EV3Reading, Outcome, Reading, Robot, SonarReading

MAX_LINE = 64 * 1024  # bytes per request line, newline included
DEFAULT_HOST = "127.0.0.1"
DEFAULT_TIMEOUT_S = 60.0  # a whole request line must arrive within this of the previous reply
DEFAULT_HELLO_TIMEOUT_S = 10.0  # from connecting until the first request is accepted (issue 15)
DEFAULT_MAX_CLIENTS = 8
DEFAULT_MAX_PER_HOST = 6  # one address may take 6 of the 8 slots: two stay free for other machines
MIN_TOKEN_CHARS = 16
TOKEN_ENV = "WISARDQ_TOKEN"
_REFUSE_LINGER_S = 1.0  # how long a refused connection is drained so its client reads the reason

RobotFactory = Callable[[int], Robot]
Log = Callable[[str], None]


def is_loopback(host: str) -> bool:
    """True when every address ``host`` names is a loopback one (127.0.0.0/8, ::1).

    ``""`` and ``0.0.0.0`` (all interfaces) are not; a name is resolved (``localhost`` is).
    """
    if host in ("", "0.0.0.0", "::"):
        return False
    try:
        return ipaddress.ip_address(host.strip("[]")).is_loopback
    except ValueError:
        pass
    try:
        infos = socket.getaddrinfo(host, None, proto=socket.IPPROTO_TCP)
    except OSError:
        return False
    addresses = {str(info[4][0]) for info in infos}
    return bool(addresses) and all(ipaddress.ip_address(a.split("%")[0]).is_loopback for a in addresses)


def check_token(token: str) -> str:
    """A shared token as the server accepts it: at least :data:`MIN_TOKEN_CHARS` printable ASCII, no spaces."""
    if len(token) < MIN_TOKEN_CHARS:
        raise BindError(f"the token must have at least {MIN_TOKEN_CHARS} characters, got {len(token)} "
                        "(make one with: python -c 'import secrets; print(secrets.token_urlsafe())')")  # fmt: skip
    if not all(33 <= ord(ch) <= 126 for ch in token):
        raise BindError("the token must be printable ASCII without spaces")
    return token


def check_bind(host: str, token: str | None, allow_remote: bool) -> None:
    """Refuse (:class:`BindError`) to listen beyond loopback without ``allow_remote`` and a token."""
    if token is not None:
        check_token(token)
    if is_loopback(host):
        return
    shown = host or "(all interfaces)"
    if not allow_remote:
        raise BindError(f"--host {shown} is not a loopback address; serving beyond this machine needs "
                        f"--allow-remote and a shared token (--token or {TOKEN_ENV})")  # fmt: skip
    if token is None:
        raise BindError(f"--host {shown} with --allow-remote needs a shared token (--token or {TOKEN_ENV}); "
                        "clients send it in a first {\"op\": \"hello\", \"token\": ...} request")  # fmt: skip


def _number(v: float) -> float | None:
    f = float(v)
    return f if math.isfinite(f) else None


def reading_to_json(reading: Reading) -> dict[str, Any]:
    """A reading as the protocol sends it (non-finite numbers as null)."""
    if isinstance(reading, EV3Reading):
        return {
            "distance_cm": _number(reading.distance_cm),
            "touch_left": bool(reading.touch_left),
            "touch_right": bool(reading.touch_right),
        }
    if isinstance(reading, SonarReading):
        return {"ranges": [_number(v) for v in reading.ranges]}
    raise TypeError(f"unknown reading type {type(reading).__name__}")


def _is_int(v: object) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


class RobotService:
    """The protocol without the sockets: one request dict in, one reply dict out.

    :param robot: the robot to serve (anything with ``sense()`` and ``act(action)``).
    :param factory: ``factory(seed) -> Robot`` for the ``reset`` op; without one, reset is refused.
    """

    def __init__(self, robot: Robot, factory: RobotFactory | None = None) -> None:
        self.robot = robot
        self.factory = factory
        self.lock = threading.Lock()

    def handle(self, request: object) -> dict[str, Any]:
        try:
            return self._dispatch(request)
        except ProtocolError as e:
            return {"ok": False, "error": str(e)}
        except Exception as e:  # the robot itself failed: tell the client, keep serving
            return {"ok": False, "error": f"the robot failed: {type(e).__name__}: {e}"}

    def _dispatch(self, req: object) -> dict[str, Any]:
        if not isinstance(req, dict):
            raise ProtocolError("a request must be a JSON object with an 'op'")
        op = req.get("op")
        expected = {"sense": {"op"}, "act": {"op", "action"}, "reset": {"op", "seed"}, "close": {"op"}}
        if not isinstance(op, str) or op not in expected:
            raise ProtocolError(f"unknown op {op!r}; expected one of: {', '.join(expected)}")
        if set(req) != expected[op]:
            raise ProtocolError(f"{op} takes the keys {', '.join(sorted(expected[op]))}, got {', '.join(sorted(req))}")
        if op == "sense":
            with self.lock:
                reading = self.robot.sense()
            return {"ok": True, "reading": reading_to_json(reading)}
        if op == "act":
            action = req["action"]
            if not _is_int(action) or not 0 <= action < len(ACTIONS):
                raise ProtocolError(f"action must be 0 (forward), 1 (spin left) or 2 (spin right), got {action!r}")
            with self.lock:
                outcome: Outcome = self.robot.act(action)
            return {"ok": True, "hit": bool(outcome.hit), "moved_m": _number(outcome.moved_m)}
        if op == "reset":
            seed = req["seed"]
            if not _is_int(seed) or not 0 <= seed < 2**64:
                raise ProtocolError(f"seed must be an integer in [0, 2**64), got {seed!r}")
            if self.factory is None:
                raise ProtocolError("this server cannot reset its robot")
            with self.lock:
                self.robot = self.factory(seed)
            return {"ok": True}
        return {"ok": True}  # close: the connection handler hangs up after replying


class _TooLong:
    """The marker :meth:`_LineReader.readline` returns for a line over the limit."""


TOO_LONG = _TooLong()


class _LineReader:
    """Lines from a socket, each bounded in bytes and in time (``socket.makefile`` bounds neither well).

    A line longer than ``limit`` (newline included) is reported as :data:`TOO_LONG` as soon as the
    limit is passed; its remainder, up to the next newline, is discarded by the following reads.
    """

    def __init__(self, sock: socket.socket, limit: int = MAX_LINE) -> None:
        self.sock = sock
        self.limit = limit
        self.buf = bytearray()
        self.skipping = False  # inside the rest of a line already reported TOO_LONG

    def readline(self, deadline: float) -> bytes | _TooLong | None:
        """The next line (with its newline), TOO_LONG, or None at end of stream (a partial line is dropped).

        :raises LineTimeout: no complete line by ``deadline`` (``time.monotonic()``).
        :raises OSError: the connection failed (reset by the peer, ...).
        """
        while True:
            i = self.buf.find(b"\n")
            if self.skipping:
                if i < 0:
                    self.buf.clear()
                else:
                    del self.buf[: i + 1]
                    self.skipping = False
                    continue
            elif i >= 0:
                if i + 1 > self.limit:
                    del self.buf[: i + 1]
                    return TOO_LONG
                line = bytes(self.buf[: i + 1])
                del self.buf[: i + 1]
                return line
            elif len(self.buf) >= self.limit:  # no newline in limit bytes: the line is longer than that
                self.buf.clear()
                self.skipping = True
                return TOO_LONG
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                raise LineTimeout
            self.sock.settimeout(remaining)
            try:
                chunk = self.sock.recv(65536)
            except TimeoutError:  # socket.timeout
                raise LineTimeout from None
            if not chunk:
                return None
            self.buf += chunk


def _encode(reply: dict[str, Any]) -> bytes:
    return json.dumps(reply, allow_nan=False).encode("utf-8") + b"\n"


class _Handler(socketserver.BaseRequestHandler):
    server: _TCPServer
    request: socket.socket

    def handle(self) -> None:
        srv = self.server
        reader = _LineReader(self.request, srv.max_line)
        authenticated = srv.token is None
        # Until a first request is accepted, one deadline counts from the connection: blank lines,
        # junk and refusals do not move it (issue 15). Afterwards each reply restarts the idle time.
        greeted = False
        hello_by = time.monotonic() + srv.hello_timeout
        deadline = min(hello_by, time.monotonic() + srv.line_timeout)
        while True:
            try:
                line = reader.readline(deadline)
            except LineTimeout:
                self._time_out(greeted, hello_by)
                return
            except OSError as e:  # reset by the peer, ...
                srv.note(self.client_address, f"connection lost: {e}")
                return
            if line is None:
                return  # the client hung up (if mid-line, the partial request is dropped)
            if isinstance(line, _TooLong):
                if not self._send({"ok": False, "error": f"request longer than {srv.max_line} bytes refused"}):
                    return
                deadline = self._next_deadline(greeted, hello_by)
                continue
            text = line.strip()
            if not text:
                continue  # blank lines are ignored, and extend no deadline
            try:
                request = json.loads(text.decode("utf-8"), parse_constant=_reject_constant)
            except (UnicodeDecodeError, ValueError, RecursionError) as e:
                if not authenticated:
                    return self._refuse_unauthenticated()
                if not self._send({"ok": False, "error": f"not a JSON request: {e}"}):
                    return
                deadline = self._next_deadline(greeted, hello_by)
                continue
            if isinstance(request, dict) and request.get("op") == "hello":
                reply, ok = self._hello(request)
                if not self._send(reply):
                    return
                if srv.token is not None and not ok:
                    srv.note(self.client_address, f"closed: {reply['error']}")
                    return
                authenticated = authenticated or ok
                greeted = greeted or ok
                deadline = self._next_deadline(greeted, hello_by)
                continue
            if not authenticated:
                return self._refuse_unauthenticated()
            reply = srv.service.handle(request)
            if not self._send(reply):
                return
            greeted = greeted or reply.get("ok") is True
            deadline = self._next_deadline(greeted, hello_by)
            if reply.get("ok") and isinstance(request, dict) and request.get("op") == "close":
                return

    def _next_deadline(self, greeted: bool, hello_by: float) -> float:
        """After a reply: the idle time restarts, but never past the hello deadline of an ungreeted client."""
        idle = time.monotonic() + self.server.line_timeout
        return idle if greeted else min(idle, hello_by)

    def _time_out(self, greeted: bool, hello_by: float) -> None:
        srv = self.server
        if not greeted and time.monotonic() >= hello_by:
            first = "hello with the right token" if srv.token is not None else "accepted request"
            what = f"no {first} within {srv.hello_timeout:g} s of connecting"
        else:
            what = f"no complete request within {srv.line_timeout:g} s"
        srv.note(self.client_address, f"closed: {what}")
        self._send({"ok": False, "error": f"{what}; closing the connection"})

    def _hello(self, req: dict[str, Any]) -> tuple[dict[str, Any], bool]:
        token = self.server.token
        keys = set(req)
        if keys not in ({"op"}, {"op", "token"}) or not isinstance(req.get("token", ""), str):
            return {"ok": False, "error": "hello takes the keys op and token (a string)"}, False
        if token is None:
            return {"ok": True}, True  # a server without a token accepts any hello
        given = req.get("token")
        if given is None:
            return {"ok": False, "error": "this server needs a token: hello takes the key token"}, False
        if not hmac.compare_digest(given.encode("utf-8"), token.encode("utf-8")):
            return {"ok": False, "error": "wrong token"}, False
        return {"ok": True}, True

    def _refuse_unauthenticated(self) -> None:
        self.server.note(self.client_address, "closed: a request before hello")
        self._send({"ok": False, "error": 'this server needs a token: send {"op": "hello", "token": ...} '
                                          "as the first request"})  # fmt: skip

    def _send(self, reply: dict[str, Any]) -> bool:
        """Send one reply; False when the client is gone or does not read it within the timeout."""
        try:
            self.request.settimeout(self.server.line_timeout)
            self.request.sendall(_encode(reply))
        except TimeoutError:
            self.server.note(self.client_address, f"closed: a reply not taken within {self.server.line_timeout:g} s")
            return False
        except OSError:  # the client is gone
            return False
        return True


def _reject_constant(name: str) -> float:
    raise ValueError(f"{name} is not a number JSON allows")


class _TCPServer(socketserver.ThreadingTCPServer):
    daemon_threads = True
    allow_reuse_address = True
    request_queue_size = 16

    def __init__(self, address: tuple[str, int], service: RobotService, token: str | None, timeout: float,
                 max_clients: int, log: Log | None, *, hello_timeout: float = DEFAULT_HELLO_TIMEOUT_S,
                 max_per_host: int = DEFAULT_MAX_PER_HOST, max_line: int = MAX_LINE) -> None:  # fmt: skip
        self.service = service
        self.token = token
        self.line_timeout = timeout
        self.hello_timeout = hello_timeout
        self.max_clients = max_clients
        self.max_per_host = max_per_host
        self.max_line = max_line
        self.log = log
        self.active = 0
        self.per_host: dict[str, int] = {}
        self.refusing = 0
        self.counter_lock = threading.Lock()
        super().__init__(address, _Handler)

    def note(self, client: Any, message: str) -> None:
        if self.log is not None:
            host, port = client[:2]
            self.log(f"{host}:{port}: {message}")

    def process_request(self, request: Any, client_address: Any) -> None:
        host = str(client_address[0])
        with self.counter_lock:
            from_host = self.per_host.get(host, 0)
            if self.active >= self.max_clients:
                why = f"{self.max_clients} clients already connected"
            elif from_host >= self.max_per_host:
                why = f"{self.max_per_host} clients already connected from {host}"
            else:
                why = ""
                self.active += 1
                self.per_host[host] = from_host + 1
            drain = bool(why) and self.refusing < self.max_clients
            if drain:
                self.refusing += 1
        if not why:
            try:
                super().process_request(request, client_address)  # starts the connection's thread
            except BaseException:
                self._leave(host)
                raise
            return
        self.note(client_address, f"refused: {why}")
        if drain:  # tell it why in a short-lived thread, so this one goes back to accepting
            threading.Thread(target=self._refuse, args=(request, why), daemon=True, name="wisardq-busy").start()
        else:  # a flood: hang up at once
            self.shutdown_request(request)

    def _refuse(self, request: socket.socket, why: str) -> None:
        try:
            reply = {"ok": False, "error": f"server busy: {why}; try again later"}
            request.settimeout(_REFUSE_LINGER_S)
            request.sendall(_encode(reply))
            request.shutdown(socket.SHUT_WR)
            # read what the client sent meanwhile: closing with unread data would reset the connection
            # and could discard the reply before the client reads it
            deadline = time.monotonic() + _REFUSE_LINGER_S
            while time.monotonic() < deadline and request.recv(4096):
                pass
        except OSError:
            pass
        finally:
            request.close()
            with self.counter_lock:
                self.refusing -= 1

    def process_request_thread(self, request: Any, client_address: Any) -> None:
        # socketserver's own loop, with the slot freed *before* the socket closes: a client that has
        # seen its connection end may connect again at once and must not be told the server is busy
        try:
            self.finish_request(request, client_address)
        except Exception:
            self.handle_error(request, client_address)
        finally:
            self._leave(str(client_address[0]))
            self.shutdown_request(request)

    def _leave(self, host: str) -> None:
        with self.counter_lock:
            self.active -= 1
            left = self.per_host[host] - 1
            if left:
                self.per_host[host] = left
            else:
                del self.per_host[host]

    def handle_error(self, request: Any, client_address: Any) -> None:
        import sys
        import traceback

        exc = sys.exc_info()[1]
        self.note(client_address, f"connection failed: {type(exc).__name__}: {exc}")
        if self.log is None:
            traceback.print_exc()


class RobotServer:
    """Serve one robot over TCP, one thread per connection (see the module docstring).

    >>> server = RobotServer(robot, port=0).start()     # doctest: +SKIP
    >>> server.address                                   # doctest: +SKIP
    ('127.0.0.1', 40123)

    :param robot: the robot to serve.
    :param host: interface to listen on; loopback by default. Any other needs ``allow_remote`` and
        ``token`` (:class:`BindError` otherwise).
    :param port: TCP port; 0 picks a free one (read it from :attr:`address`).
    :param factory: ``factory(seed) -> Robot`` used by the ``reset`` op.
    :param token: a shared secret; when given, each connection must open with
        ``{"op": "hello", "token": ...}`` (compared with :func:`hmac.compare_digest`).
    :param allow_remote: permit a non-loopback ``host`` (with a token).
    :param timeout: seconds a client has to deliver each complete request line after the previous
        reply (idle time), and to read a reply.
    :param hello_timeout: seconds from connecting until the first request is accepted (the right
        ``hello`` on a server with a token); blank lines and refused requests do not extend it.
    :param max_clients: connections served at once; more are told the server is busy and closed.
    :param max_per_host: connections served at once from one address (the same refusal).
    :param max_line: bytes per request line, newline included; longer lines are refused unread.
    :param log: called with one line per connection fault (timeouts, refusals, bad tokens).
    """

    def __init__(self, robot: Robot, host: str = DEFAULT_HOST, port: int = 0,
                 factory: RobotFactory | None = None, *, token: str | None = None, allow_remote: bool = False,
                 timeout: float = DEFAULT_TIMEOUT_S, max_clients: int = DEFAULT_MAX_CLIENTS,
                 log: Log | None = None, hello_timeout: float = DEFAULT_HELLO_TIMEOUT_S,
                 max_per_host: int = DEFAULT_MAX_PER_HOST, max_line: int = MAX_LINE) -> None:  # fmt: skip
        check_bind(host, token, allow_remote)
        for name, t in (("timeout", timeout), ("hello_timeout", hello_timeout)):
            if not (t > 0 and math.isfinite(t)):
                raise BindError(f"{name} must be a positive number of seconds, got {t!r}")
        for name, n, lo in (("max_clients", max_clients, 1), ("max_per_host", max_per_host, 1),
                            ("max_line", max_line, 64)):  # fmt: skip
            if isinstance(n, bool) or not isinstance(n, int) or n < lo:
                raise BindError(f"{name} must be an integer of at least {lo}, got {n!r}")
        self.service = RobotService(robot, factory)
        self._server = _TCPServer((host, port), self.service, token, float(timeout), max_clients, log,
                                  hello_timeout=float(hello_timeout), max_per_host=max_per_host,
                                  max_line=max_line)  # fmt: skip
        self._thread: threading.Thread | None = None

    @property
    def address(self) -> tuple[str, int]:
        host, port = self._server.server_address[:2]
        return str(host), int(port)

    @property
    def active_clients(self) -> int:
        """Connections being served right now."""
        with self._server.counter_lock:
            return self._server.active

    def start(self) -> RobotServer:
        """Serve in a background thread; returns self."""
        self._thread = threading.Thread(target=self._server.serve_forever, name="wisardq-bridge", daemon=True)
        self._thread.start()
        return self

    def serve_forever(self) -> None:
        """Serve in this thread until :meth:`close` is called from another (or Ctrl-C)."""
        self._server.serve_forever()

    def close(self) -> None:
        if self._thread is not None:
            self._server.shutdown()
            self._thread.join()
            self._thread = None
        self._server.server_close()

    def __enter__(self) -> RobotServer:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.close()


def request(sock_file: Any, message: dict[str, Any]) -> dict[str, Any]:
    """Send one request on a ``socket.makefile('rwb')`` and read its reply (for tests and tools)."""
    sock_file.write(json.dumps(message).encode("utf-8") + b"\n")
    sock_file.flush()
    reply = json.loads(sock_file.readline(MAX_LINE + 1))
    if not isinstance(reply, dict):
        raise ProtocolError(f"a reply must be a JSON object, got {reply!r}")
    return reply


def connect(host: str, port: int, timeout: float = 10.0, token: str | None = None) -> tuple[socket.socket, Any]:
    """A client connection: (socket, its 'rwb' file); with ``token``, the hello is sent (and must succeed)."""
    sock = socket.create_connection((host, port), timeout=timeout)
    f = sock.makefile("rwb")
    if token is not None:
        reply = request(f, {"op": "hello", "token": token})
        if reply.get("ok") is not True:
            f.close()
            sock.close()
            raise ProtocolError(f"the server refused the hello: {reply.get('error')}")
    return sock, f
