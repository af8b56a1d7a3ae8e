"""``wisardq serve``: the simulator as a robot over TCP, for brick controllers (docs/bridge.md).

::

    wisardq serve --robot ev3 --world ev3-arena --seed 7 --port 0
    listening on 127.0.0.1:40123

Loopback only unless ``--allow-remote`` and a shared token (``--token`` or the WISARDQ_TOKEN
environment variable) are both given; with a token, every connection must open with
``{"op": "hello", "token": ...}``. A client has ``--hello-timeout`` seconds from connecting until
its first request is accepted (the hello, with a token) and ``--timeout`` seconds to deliver each
request after that; at most ``--max-clients`` are served at once, ``--max-per-host`` from one
address; a request line is at most ``--max-line`` bytes (docs/bridge.md).

The robot is the one ``wisardq run --robot R --world W --seed S`` drives (same start pose: the
simulator draws from sub-stream 3 of the seed), so a controller that connects and runs the same
agent learns exactly what ``wisardq run`` learns. ``reset`` with a seed rebuilds it as
``--seed`` would. The first stdout line is always ``listening on HOST:PORT``; on an empty numba cache
the body's kernels are compiled before it (:func:`compile_body`).
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
from collections.abc import Callable
from types import FrameType
from typing import TYPE_CHECKING

from wisardq.bridge import (
    DEFAULT_HELLO_TIMEOUT_S,
    DEFAULT_HOST,
    DEFAULT_MAX_CLIENTS,
    DEFAULT_MAX_PER_HOST,
    DEFAULT_TIMEOUT_S,
    MAX_LINE,
    TOKEN_ENV,
    BindError,
    RobotServer,
    check_bind,
)
from wisardq.cli import echo
from wisardq.cli.argtypes import int_in, seconds, seed
from wisardq.cli.stopping import SIGNALS
from wisardq.config.presets import ROBOTS
from wisardq.errors import UsageError

if TYPE_CHECKING:  # the simulator is imported only when a server starts
    from wisardq.sim.robot import SimRobot
    from wisardq.sim.robot_file import RobotDef
    from wisardq.sim.world import World

DEFAULT_PORT = 8765


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "serve",
        help="serve a simulated robot over TCP (JSON lines) for brick controllers",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--robot", default="ev3", metavar="NAME|FILE.yaml",
                   help="robot to serve: sonar13, ev3 (default) or a robot file of either body and encoder "
                   "(docs/robots.md)")  # fmt: skip
    p.add_argument("--world", help="built-in world name or YAML path (default: ev3-arena for ev3, env1 for sonar13)")
    p.add_argument("--seed", type=seed, default=0, help="seed of the start pose, as for wisardq run (default 0)")
    p.add_argument(
        "--host",
        default=DEFAULT_HOST,
        help=f"interface to listen on (default {DEFAULT_HOST}); not loopback needs --allow-remote and a token",
    )
    p.add_argument(
        "--port",
        type=int_in(0, 65535, "a TCP port (0 = any free port)"),
        default=DEFAULT_PORT,
        help=f"TCP port; 0 picks a free one (default {DEFAULT_PORT})",
    )
    p.add_argument("--allow-remote", action="store_true", help="permit a --host other than loopback (needs a token)")
    p.add_argument(
        "--token",
        help=f"shared secret clients send in a first hello (default: ${TOKEN_ENV}); at least 16 characters",
    )
    p.add_argument(
        "--timeout",
        type=seconds,
        default=DEFAULT_TIMEOUT_S,
        help=f"seconds a client has for each complete request; then it is disconnected (default {DEFAULT_TIMEOUT_S:g})",
    )
    p.add_argument(
        "--max-clients",
        type=int_in(1, 1024, "a number of clients"),
        default=DEFAULT_MAX_CLIENTS,
        help=f"connections served at once; more are told the server is busy (default {DEFAULT_MAX_CLIENTS})",
    )
    p.add_argument(
        "--hello-timeout",
        type=seconds,
        default=DEFAULT_HELLO_TIMEOUT_S,
        help="seconds from connecting until the first request is accepted (with a token: the hello); "
        f"blank lines do not extend it (default {DEFAULT_HELLO_TIMEOUT_S:g})",
    )
    p.add_argument(
        "--max-per-host",
        type=int_in(1, 1024, "a number of clients"),
        default=DEFAULT_MAX_PER_HOST,
        help=f"connections served at once from one address (default {DEFAULT_MAX_PER_HOST})",
    )
    p.add_argument(
        "--max-line",
        type=int_in(64, 64 * 1024 * 1024, "a number of bytes"),
        default=MAX_LINE,
        help=f"bytes per request line, newline included; longer ones are refused (default {MAX_LINE})",
    )
    p.set_defaults(func=run)


def robot_factory(world: World, kind: str, robot_def: RobotDef) -> Callable[[int], SimRobot]:
    """The robot `wisardq run --robot FILE --seed S` drives in ``world`` (its start pose from the seed), by seed."""
    from wisardq.loop.session import make_robot

    return lambda seed: make_robot(world, kind, seed, None, None, robot_def)


def run(args: argparse.Namespace) -> int:
    from wisardq.loop.session import DEFAULT_WORLD, resolve_world
    from wisardq.sim.robot_file import load_robot

    token = args.token if args.token is not None else (os.environ.get(TOKEN_ENV) or None)
    try:
        check_bind(args.host, token, args.allow_remote)
    except BindError as e:
        raise UsageError(f"refusing to start: {e}") from None

    robot_def = load_robot(args.robot)
    kind = robot_def.builtin_kind
    if kind is None:
        raise UsageError(f"--robot {args.robot}: a robot file on the general sensor model; the bridge's protocol "
                         f"carries the paper robots' readings ({' or '.join(ROBOTS)} bodies and encoders)")  # fmt: skip
    world = resolve_world(args.world or DEFAULT_WORLD[kind])
    factory = robot_factory(world, kind, robot_def)
    try:
        robot = factory(args.seed)
    except ValueError as e:
        raise UsageError(f"--world {world.name}: {e}") from None
    compile_body(factory, args.seed, kind)
    try:
        server = RobotServer(robot, host=args.host, port=args.port, factory=factory, token=token,
                             allow_remote=args.allow_remote, timeout=args.timeout, max_clients=args.max_clients,
                             log=_log, hello_timeout=args.hello_timeout, max_per_host=args.max_per_host,
                             max_line=args.max_line)  # fmt: skip
    except BindError as e:
        raise UsageError(f"refusing to start: {e}") from None
    except OSError as e:
        raise UsageError(f"cannot listen on {args.host}:{args.port}: {e.strerror or e}") from None
    host, port = server.address
    previous = {s: signal.signal(s, _stop) for s in SIGNALS}
    try:  # from the port line on, Ctrl-C or SIGTERM is a clean stop (exit 0)
        echo(f"listening on {host}:{port}", flush=True)
        if token is not None:
            echo('wisardq serve: clients must open with {"op": "hello", "token": ...}', file=sys.stderr, flush=True)
        server.serve_forever()
    except KeyboardInterrupt:
        pass
    finally:
        server.close()
        for s, handler in previous.items():
            signal.signal(s, handler)
    return 0


def _stop(signum: int, frame: FrameType | None) -> None:
    """SIGINT or SIGTERM: stop serving. Installed whatever the signal's disposition was, as ``wisardq run``
    installs its own: a server started in the background of a script inherits SIGINT ignored, and would
    otherwise never stop on it."""
    raise KeyboardInterrupt


def compile_body(factory: Callable[[int], SimRobot], seed: int, kind: str) -> None:
    """Compile the body's kernels before listening, on a cold numba cache (saying so on stderr).

    Otherwise the first ``sense`` compiles them: about 20 s on this project's 2-core machine, longer
    than a client's 10 s socket timeout, and a server stopped in the middle writes no cache, so the
    next start is cold again. A throwaway robot of the same seed senses and takes every action; the
    served robot is untouched (each robot draws from its own generator).
    """
    from wisardq.cli.recording import CompileNotice
    from wisardq.loop.compile_ahead import stepwise_cold
    from wisardq.robot import ACTIONS

    if not stepwise_cold(kind):
        return
    notice = CompileNotice("serve")
    notice.begin()
    try:
        warm = factory(seed)
        warm.sense()
        for action in range(len(ACTIONS)):
            warm.act(action)
    finally:
        notice.end()


def _log(message: str) -> None:
    echo(f"wisardq serve: {message}", file=sys.stderr, flush=True)
