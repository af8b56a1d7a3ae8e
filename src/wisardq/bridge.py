"""The robot bridge: any :class:`~wisardq.robot.Robot` served over TCP as JSON lines (docs/bridge.md).

Controllers in any language (the ev3dev brick controller's ``--sim`` mode, the leJOS one, a test)
drive a simulated robot through four requests, one JSON object per line, one reply per request::

    {"op": "sense"}                -> {"ok": true, "reading": {"distance_cm": 42.0, "touch_left": false,
                                                               "touch_right": false}}      (ev3)
                                      {"ok": true, "reading": {"ranges": [13 numbers or null]}} (sonar13)
    {"op": "act", "action": 0|1|2} -> {"ok": true, "hit": false, "moved_m": 0.03}
    {"op": "reset", "seed": S}     -> {"ok": true}       (a fresh robot from the server's factory)
    {"op": "close"}                -> {"ok": true}       then the server closes this connection

Anything wrong gets ``{"ok": false, "error": "..."}`` and the connection stays usable: a line that
is not JSON, an unknown op, a bad action, and a line longer than :data:`MAX_LINE` bytes (refused
unread; the server skips to the next newline). Non-finite numbers are sent as ``null`` (JSON has
no NaN or Infinity): a sonar range or ultrasonic distance of ``null`` means "no echo".

The server listens on 127.0.0.1 unless told otherwise, runs one thread per connection and
serialises requests on the one robot it serves with a lock.
"""

from __future__ import annotations

import json
import math
import socket
import socketserver
import threading
from collections.abc import Callable
from typing import Any

from wisardq.robot import ACTIONS, EV3Reading, Outcome, Reading, Robot, SonarReading

MAX_LINE = 64 * 1024  # bytes per request line, newline included
DEFAULT_HOST = "127.0.0.1"

RobotFactory = Callable[[int], Robot]


class ProtocolError(ValueError):
    """A request the server refuses; the message becomes the ``error`` of the reply."""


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


class _Handler(socketserver.StreamRequestHandler):
    server: _TCPServer

    def handle(self) -> None:
        service = self.server.service
        while True:
            line = self.rfile.readline(MAX_LINE + 1)
            if not line:
                return
            if len(line) > MAX_LINE:
                self._send({"ok": False, "error": f"request longer than {MAX_LINE} bytes refused"})
                if not line.endswith(b"\n") and not self._skip_line():
                    return
                continue
            text = line.strip()
            if not text:
                continue  # blank lines are keep-alives
            try:
                request = json.loads(text.decode("utf-8"), parse_constant=_reject_constant)
            except (UnicodeDecodeError, ValueError, RecursionError) as e:
                self._send({"ok": False, "error": f"not a JSON request: {e}"})
                continue
            reply = service.handle(request)
            if not self._send(reply):
                return
            if reply.get("ok") and isinstance(request, dict) and request.get("op") == "close":
                return

    def _skip_line(self) -> bool:
        """Discard the rest of an oversize line; False when the peer closed meanwhile."""
        while True:
            chunk = self.rfile.readline(MAX_LINE)
            if not chunk:
                return False
            if chunk.endswith(b"\n"):
                return True

    def _send(self, reply: dict[str, Any]) -> bool:
        try:
            self.wfile.write(json.dumps(reply, allow_nan=False).encode("utf-8") + b"\n")
            self.wfile.flush()
        except OSError:
            return False
        return True


def _reject_constant(name: str) -> float:
    raise ValueError(f"{name} is not a number JSON allows")


class _TCPServer(socketserver.ThreadingTCPServer):
    daemon_threads = True
    allow_reuse_address = True

    def __init__(self, address: tuple[str, int], service: RobotService) -> None:
        self.service = service
        super().__init__(address, _Handler)


class RobotServer:
    """Serve one robot over TCP, one thread per connection (see the module docstring).

    >>> server = RobotServer(robot, port=0).start()     # doctest: +SKIP
    >>> server.address                                   # doctest: +SKIP
    ('127.0.0.1', 40123)

    :param robot: the robot to serve.
    :param host: interface to listen on; loopback by default (the protocol has no authentication).
    :param port: TCP port; 0 picks a free one (read it from :attr:`address`).
    :param factory: ``factory(seed) -> Robot`` used by the ``reset`` op.
    """

    def __init__(self, robot: Robot, host: str = DEFAULT_HOST, port: int = 0,
                 factory: RobotFactory | None = None) -> None:  # fmt: skip
        self.service = RobotService(robot, factory)
        self._server = _TCPServer((host, port), self.service)
        self._thread: threading.Thread | None = None

    @property
    def address(self) -> tuple[str, int]:
        host, port = self._server.server_address[:2]
        return str(host), int(port)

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


def connect(host: str, port: int, timeout: float = 10.0) -> tuple[socket.socket, Any]:
    """A client connection: (socket, its 'rwb' file)."""
    sock = socket.create_connection((host, port), timeout=timeout)
    return sock, sock.makefile("rwb")
