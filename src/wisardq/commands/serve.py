"""``wisardq serve``: the simulator as a robot over TCP, for brick controllers (docs/bridge.md).

::

    wisardq serve --robot ev3 --world ev3-arena --seed 7 --port 0
    listening on 127.0.0.1:40123

The robot is the one ``wisardq run --robot R --world W --seed S`` drives (same start pose: the
simulator draws from sub-stream 3 of the seed), so a controller that connects and runs the same
agent learns exactly what ``wisardq run`` learns. ``reset`` with a seed rebuilds it as
``--seed`` would. The first stdout line is always ``listening on HOST:PORT``.
"""

from __future__ import annotations

import argparse
import sys

from wisardq.bridge import DEFAULT_HOST, RobotServer
from wisardq.errors import UsageError
from wisardq.presets import ROBOTS
from wisardq.rng import derive_seed

DEFAULT_WORLD = {"ev3": "ev3-arena", "sonar13": "env1"}
DEFAULT_PORT = 8765


def _seed(text: str) -> int:
    try:
        v = int(text, 0)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer in [0, 2**64), got {text!r}") from None
    if not 0 <= v < 2**64:
        raise argparse.ArgumentTypeError(f"expected an integer in [0, 2**64), got {text}")
    return v


def _port(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a TCP port number, got {text!r}") from None
    if not 0 <= v <= 65535:
        raise argparse.ArgumentTypeError(f"expected a port in [0, 65535] (0 = any free port), got {v}")
    return v


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "serve",
        help="serve a simulated robot over TCP (JSON lines) for brick controllers",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--robot", choices=ROBOTS, default="ev3", help="robot to serve (default ev3)")
    p.add_argument("--world", help="built-in world name or YAML path (default: ev3-arena for ev3, env1 for sonar13)")
    p.add_argument("--seed", type=_seed, default=0, help="seed of the start pose, as for wisardq run (default 0)")
    p.add_argument("--host", default=DEFAULT_HOST, help=f"interface to listen on (default {DEFAULT_HOST})")
    p.add_argument(
        "--port", type=_port, default=DEFAULT_PORT, help=f"TCP port; 0 picks a free one (default {DEFAULT_PORT})"
    )
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from wisardq.runner import SIM_STREAM, resolve_world
    from wisardq.sim.robot import SimRobot

    world = resolve_world(args.world or DEFAULT_WORLD[args.robot])
    kind = args.robot

    def factory(seed: int) -> SimRobot:
        return SimRobot(world, kind, seed=derive_seed(seed, SIM_STREAM))

    try:
        robot = factory(args.seed)
    except ValueError as e:
        raise UsageError(f"--world {world.name}: {e}") from None
    try:
        server = RobotServer(robot, host=args.host, port=args.port, factory=factory)
    except OSError as e:
        raise UsageError(f"cannot listen on {args.host}:{args.port}: {e.strerror or e}") from None
    host, port = server.address
    print(f"listening on {host}:{port}", flush=True)
    if host not in ("127.0.0.1", "::1", "localhost"):
        print(f"wisardq serve: warning: {host} is not loopback and the protocol has no authentication",
              file=sys.stderr)  # fmt: skip
    try:
        server.serve_forever()
    except KeyboardInterrupt:
        pass
    finally:
        server.close()
    return 0
