"""``wisardq replay DIR``: play back the trace of a run folder written with ``wisardq run --trace``.

With a display it opens the live view's window (the same keys as ``wisardq view``: space pause,
n one cycle, + / - faster / slower, q quit); ``--record FILE`` writes the replay into a GIF, an MP4
or an MCAP file instead, without a window (docs/recording.md). The trace holds every cycle's pose,
action, hit, reward, state and sensor readings; the Q-values of a run of the plain Q-learner from
scratch are rebuilt from them exactly, other runs show none.
"""

from __future__ import annotations

import argparse
from typing import Any

from wisardq.cli import echo
from wisardq.cli.argtypes import positive_int
from wisardq.cli.recording import add_record_arguments, record_spec


def add_parser(sub: Any) -> None:
    p = sub.add_parser("replay", help="play back a run's --trace in a window, or into a GIF, MP4 or MCAP file",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)  # fmt: skip
    p.add_argument("folder", metavar="DIR", help="a run folder written by `wisardq run --trace` (or its trace/)")
    p.add_argument("--speed", type=positive_int, default=1, help="cycles per drawn frame in the window (default 1)")
    p.add_argument("--fps", type=positive_int, default=30, help="frames per second at most (default 30)")
    p.add_argument("--size", type=positive_int, default=800, help="window size in pixels (default 800)")
    add_record_arguments(p, "the replay, headless,")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from wisardq.output.replay import Replay

    spec = record_spec(args)
    if spec is not None:
        spec.check()
    replay = Replay(args.folder)
    if spec is not None:
        frames = replay.record(spec)
        echo(f"cycles {replay.cycles:,}; recording: {spec.path} ({frames:,} frames)")
        return 0
    from wisardq.cli.commands.view import no_window
    from wisardq.sim.render import Viewer

    no_window(f"replay {args.folder}", screenshot=False)
    frames_of = replay.frames()
    viewer = Viewer(replay.world, lambda: next(frames_of, None), size_px=args.size, fps=args.fps,
                    cycles_per_frame=args.speed, title=f"wisardq replay - {replay.title}")  # fmt: skip
    echo(f"cycles {viewer.run():,} of {replay.cycles:,}")
    return 0
