"""``wisardq view``: watch the robot learn in a live pygame window.

Shows the world, the robot and its rays, the current 6x5 pattern, the state it was classified
into, the action taken and the state's Q-values, and the hits so far. Keys: space pause/resume,
n or right arrow one cycle while paused, + / - faster / slower, q or Esc quit. With
``--screenshot FILE`` it renders the last frame to a PNG without opening a window.
"""

from __future__ import annotations

import argparse
from typing import Any

from wisardq.cli import echo
from wisardq.cli.argtypes import positive_int, seed
from wisardq.config.presets import FILE_ROBOT, PRESETS
from wisardq.errors import UsageError
from wisardq.loop.session import DEFAULT_WORLD, resolve_world
from wisardq.sim.robot_file import builtin_robots, load_robot


def add_parser(sub: Any) -> None:
    p = sub.add_parser("view", help="live pygame window of a learning run", description=__doc__,
                       formatter_class=argparse.RawDescriptionHelpFormatter)  # fmt: skip
    p.add_argument("--world", help="built-in world name or YAML path (default: env1 for sonar13, ev3-arena for ev3)")
    p.add_argument("--robot", default="sonar13", metavar="NAME|FILE.yaml",
                   help=f"a built-in robot ({', '.join(builtin_robots())}) or a robot file (docs/robots.md)")
    p.add_argument("--preset", choices=sorted(PRESETS))
    p.add_argument("--cycles", type=positive_int, help="cycles to run (default 500 for sonar13, 250 for ev3)")
    p.add_argument("--seed", type=seed, default=0)
    p.add_argument("--knowledge", metavar="FILE", help="start from a knowledge file")
    p.add_argument("--speed", type=positive_int, default=1, help="cycles per drawn frame (default 1)")
    p.add_argument("--fps", type=positive_int, default=30, help="frames per second at most (default 30)")
    p.add_argument("--size", type=positive_int, default=800, help="window size in pixels (default 800)")
    p.add_argument("--screenshot", metavar="PNG", help="run headless and save the last frame to PNG")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from wisardq.loop.live import LiveRun
    from wisardq.sim.render import Viewer, render_rgb

    robot_def = load_robot(args.robot)
    kind = robot_def.builtin_kind or FILE_ROBOT
    world = resolve_world(args.world or DEFAULT_WORLD[kind])
    live = LiveRun(world, kind, args.seed, preset_name=args.preset, knowledge_in=args.knowledge,
                   cycles=args.cycles, robot_def=robot_def)  # fmt: skip
    if args.screenshot:
        import pygame

        while live.step() is not None:
            pass
        f = live.frame()
        rgb = render_rgb(world, f.pose, radius=f.radius, rays=f.rays, trail=f.trail, hits=f.hits,
                         overlay=f.overlay, pattern_bits=f.pattern_bits, size_px=args.size)  # fmt: skip
        try:
            pygame.image.save(pygame.surfarray.make_surface(rgb.swapaxes(0, 1)), args.screenshot)
        except pygame.error as e:
            raise UsageError(f"--screenshot {args.screenshot}: {e}") from None
        echo(f"cycles {live.done}, states {live.agent.n_states}, hits {live.hits}; frame: {args.screenshot}")
        return 0
    viewer = Viewer(world, live.step, size_px=args.size, fps=args.fps, cycles_per_frame=args.speed,
                    title=f"wisardq view - {world.name}, {robot_def.name}, seed {args.seed}")  # fmt: skip
    cycles = viewer.run()
    echo(f"cycles {cycles}, states {live.agent.n_states}, hits {live.hits}")
    return 0
