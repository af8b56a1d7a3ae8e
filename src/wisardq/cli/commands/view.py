"""``wisardq view``: watch the robot learn in a live pygame window.

Shows the world, the robot and its rays, the current 6x5 pattern, the state it was classified
into, the action taken and the state's Q-values, and the hits so far. Keys: space pause/resume,
n or right arrow one cycle while paused, + / - faster / slower, q or Esc quit.

Without a display (no DISPLAY or WAYLAND_DISPLAY, or SDL_VIDEODRIVER=dummy) there is no window to
show: it exits 2 and says so. Headless, ``--screenshot FILE`` renders the last frame to an image
(.png, .jpg, .jpeg, .bmp or .tga), and ``--record FILE`` records the whole run (.gif, .mp4, .mcap;
docs/recording.md) without opening a window.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from wisardq.cli import echo
from wisardq.cli.argtypes import positive_int, seed
from wisardq.cli.recording import CompileNotice, add_record_arguments, record_spec
from wisardq.config import settings as S
from wisardq.config.presets import FILE_ROBOT, PRESETS
from wisardq.errors import UsageError
from wisardq.knowledge import OTHER_ROBOT
from wisardq.loop.session import DEFAULT_WORLD, resolve_world
from wisardq.sim.robot_file import builtin_robots, load_robot

SCREENSHOT_KINDS = (".png", ".jpg", ".jpeg", ".bmp", ".tga")  # what pygame.image.save writes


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
    p.add_argument("--set", action="append", dest="settings", metavar="KEY=VALUE",
                   help=f"a permission to load the knowledge, only {OTHER_ROBOT}=true: run it on another robot of its "
                   "kind and pattern length (docs/robots.md)")  # fmt: skip
    p.add_argument("--speed", type=positive_int, default=1, help="cycles per drawn frame (default 1)")
    p.add_argument("--fps", type=positive_int, default=30, help="frames per second at most (default 30)")
    p.add_argument("--size", type=positive_int, default=800, help="window size in pixels (default 800)")
    p.add_argument("--screenshot", metavar="FILE",
                   help=f"run headless and save the last frame to FILE ({', '.join(SCREENSHOT_KINDS)})")
    add_record_arguments(p, "the run, headless,")
    p.set_defaults(func=run)


def check_screenshot(path: str) -> None:
    if Path(path).suffix.lower() not in SCREENSHOT_KINDS:
        raise UsageError(f"--screenshot {path}: expected a file name ending in {', '.join(SCREENSHOT_KINDS)}")
    parent = Path(path).parent
    if str(parent) and not parent.is_dir():
        raise UsageError(f"--screenshot {path}: no such folder {parent}")


def no_window(command: str, screenshot: bool = True) -> None:
    """Refuse a live window where none can be seen (exit 2), suggesting the headless options."""
    from wisardq.sim.render import display_problem

    problem = display_problem()
    if problem is not None:
        shot = "--screenshot FILE for the last frame or " if screenshot else ""
        raise UsageError(f"{problem}: a live window would run unseen; use {shot}--record FILE (.gif, .mp4, .mcap) "
                         f"for the whole run, e.g. wisardq {command} --record run.gif")  # fmt: skip


def run(args: argparse.Namespace) -> int:
    from wisardq.loop import compile_ahead
    from wisardq.loop.live import LiveRun

    spec = record_spec(args)
    if args.screenshot:
        check_screenshot(args.screenshot)
    if spec is not None:
        spec.check()
    if not args.screenshot and spec is None:
        no_window("view")
    try:
        permits = S.parse_permissions(args.settings, "wisardq view")
    except ValueError as e:
        raise UsageError(str(e)) from None
    if args.knowledge is None and (why := S.permission_unused(permits)):
        raise UsageError(f"--set {S.describe(permits)}: refused: {why}")
    robot_def = load_robot(args.robot)
    kind = robot_def.builtin_kind or FILE_ROBOT
    world = resolve_world(args.world or DEFAULT_WORLD[kind])
    notice = CompileNotice("view")
    if compile_ahead.stepwise_cold(kind):
        notice.begin()
    try:
        live = LiveRun(world, kind, args.seed, preset_name=args.preset, knowledge_in=args.knowledge,
                       cycles=args.cycles, robot_def=robot_def,
                       other_robot=bool(permits.get(OTHER_ROBOT, False)))  # fmt: skip
        if spec is None and not args.screenshot:
            notice.end()
            return window(args, world, live, robot_def.name)
        if spec is not None:
            from wisardq.output.record import record_live

            title = f"{world.name}, {robot_def.name}, {live.preset}, seed {args.seed}"
            frames = record_live(live, spec, title)
        else:
            while live.step() is not None:
                pass
    finally:
        notice.end()
    if args.screenshot:
        screenshot(args, world, live)
    echo(f"cycles {live.done}, states {live.agent.n_states}, hits {live.hits}"
         + (f"; frame: {args.screenshot}" if args.screenshot else "")
         + (f"; recording: {spec.path} ({frames:,} frames)" if spec is not None else ""))  # fmt: skip
    return 0


def screenshot(args: argparse.Namespace, world: Any, live: Any) -> None:
    import pygame

    from wisardq.sim.render import render_rgb

    f = live.frame()
    rgb = render_rgb(world, f.pose, radius=f.radius, rays=f.rays, trail=f.trail, hits=f.hits,
                     overlay=f.overlay, pattern_bits=f.pattern_bits, size_px=args.size)  # fmt: skip
    try:
        pygame.image.save(pygame.surfarray.make_surface(rgb.swapaxes(0, 1)), args.screenshot)
    except pygame.error as e:
        raise UsageError(f"--screenshot {args.screenshot}: {e}") from None


def window(args: argparse.Namespace, world: Any, live: Any, robot_name: str) -> int:
    from wisardq.sim.render import Viewer

    viewer = Viewer(world, live.step, size_px=args.size, fps=args.fps, cycles_per_frame=args.speed,
                    title=f"wisardq view - {world.name}, {robot_name}, seed {args.seed}")  # fmt: skip
    cycles = viewer.run()
    echo(f"cycles {cycles}, states {live.agent.n_states}, hits {live.hits}")
    return 0
