"""The options that record a run (``run``, ``view``, ``replay``) and the notice of a cold start."""

from __future__ import annotations

import argparse
import sys
import threading
import time
from pathlib import Path
from typing import Any, TextIO

from wisardq.cli.argtypes import positive_int
from wisardq.cli.program import echo
from wisardq.errors import UsageError
from wisardq.output.record import FORMATS, MAX_AUTO_FRAMES, RecordSpec

RECORD_OPTIONS = ("record_stride", "record_size", "record_fps")
DEFAULT = RecordSpec(Path("run.gif"))  # the defaults of the options


def add_record_arguments(p: Any, what: str = "the run") -> None:
    """--record FILE and the options of the recording."""
    kinds = ", ".join(FORMATS)
    p.add_argument("--record", metavar="FILE",
                   help=f"also record {what} into FILE: {kinds} (an animation of the world, the path, the rays, the "
                   "pattern, the state and the Q-values; or an MCAP log for Foxglove); drawn off screen")  # fmt: skip
    p.add_argument("--record-stride", type=positive_int, metavar="K",
                   help=f"a frame every K cycles (default: every cycle, or fewer so that at most {MAX_AUTO_FRAMES:,} "
                   "frames are drawn)")  # fmt: skip
    p.add_argument("--record-size", type=positive_int, metavar="PX",
                   help=f"the longer side of the world in a drawn frame, in pixels (default {DEFAULT.size}); a "
                   "panel with the text and the pattern is added under it")  # fmt: skip
    p.add_argument("--record-fps", type=positive_int, metavar="F",
                   help=f"frames per second of a GIF or MP4 (default {DEFAULT.fps})")


def record_spec(args: argparse.Namespace) -> RecordSpec | None:
    """The recording asked for, or None; a --record-* option without --record is refused."""
    if args.record is None:
        given = [f"--{o.replace('_', '-')}" for o in RECORD_OPTIONS if getattr(args, o) is not None]
        if given:
            raise UsageError(f"{', '.join(given)} without --record: there is no recording to apply it to")
        return None
    return RecordSpec(Path(args.record), args.record_stride, args.record_size or DEFAULT.size,
                      args.record_fps or DEFAULT.fps)  # fmt: skip


class CompileNotice:
    """What a command says on a cold start: one line on stderr, then (on a terminal) the seconds passing.

    ``begin`` prints ``wisardq CMD: compiling kernels, first run only ...``; on a terminal a thread
    rewrites a second line with the time so far until ``end``, which clears it. Off a terminal (a log,
    a pipe) only the one line is written.
    """

    def __init__(self, command: str, stream: TextIO | None = None) -> None:
        self.command = command
        self.stream = stream
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._began = 0.0

    @property
    def out(self) -> TextIO:
        return self.stream if self.stream is not None else sys.stderr

    def begin(self) -> None:
        self._began = time.monotonic()
        echo(f"wisardq {self.command}: compiling kernels, first run only (numba caches them for the next runs)",
             file=self.out, flush=True)  # fmt: skip
        isatty = getattr(self.out, "isatty", None)
        if isatty is not None and isatty():
            self._thread = threading.Thread(target=self._tick, name="compile-notice", daemon=True)
            self._thread.start()

    def _tick(self) -> None:
        while not self._stop.wait(1.0):
            self.out.write(f"\r  compiling ... {time.monotonic() - self._began:.0f} s")
            self.out.flush()

    def end(self) -> None:
        if self._thread is None:
            return
        self._stop.set()
        self._thread.join()
        self._thread = None
        self.out.write("\r\033[K")  # clear the ticking line: the progress bar takes its place
        self.out.flush()
