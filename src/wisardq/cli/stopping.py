"""Stop requests: SIGINT (Ctrl-C) and SIGTERM (``kill``) ask a long job to stop at a safe point.

Inside :class:`StopRequests` the two signals only record that a stop was asked for; the job checks
:attr:`StopRequests.signum` between chunks of compiled work, saves what it has (a resumable
checkpoint, or its finished results) and exits with the shell's code for that signal: 128 + the
signal number, so 130 for SIGINT and 143 for SIGTERM (docs/reliability.md). A signal that arrives
while results are being written waits until they are written: it never loses them.
"""

from __future__ import annotations

import signal
import threading
from types import FrameType, TracebackType
from typing import Any

SIGNALS = (signal.SIGINT, signal.SIGTERM)


def exit_code(signum: int) -> int:
    """The exit code of a job stopped by ``signum``, as a shell reports a process killed by it."""
    return 128 + signum


class StopRequests:
    """Context manager: while inside, SIGINT/SIGTERM set :attr:`signum` instead of stopping the process.

    Off the main thread (where Python cannot install handlers) it does nothing and signals act as usual.
    """

    def __init__(self) -> None:
        self.signum: int | None = None
        self._old: dict[int, Any] = {}

    def _record(self, signum: int, frame: FrameType | None) -> None:
        if self.signum is None:
            self.signum = signum

    def __enter__(self) -> StopRequests:
        if threading.current_thread() is threading.main_thread():
            for s in SIGNALS:
                self._old[s] = signal.signal(s, self._record)
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        for s, old in self._old.items():
            signal.signal(s, old)
        self._old.clear()

    @property
    def requested(self) -> bool:
        """Whether a stop was asked for (what :func:`wisardq.output.single_run.run_to_folder` asks)."""
        return self.signum is not None

    @property
    def name(self) -> str:
        return signal.Signals(self.signum).name if self.signum is not None else ""
