"""What a child process is doing, read from Linux's /proc: for tests that signal a running program."""

from __future__ import annotations

import signal
import subprocess
import time
from pathlib import Path


def catches(pid: int, signum: int) -> bool:
    """Whether process ``pid`` has a handler installed for ``signum`` (its SigCgt mask in /proc)."""
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("SigCgt:"):
            return bool(int(line.split()[1], 16) >> (signum - 1) & 1)
    return False


def wait_until_it_catches(proc: subprocess.Popen[str], signum: int = signal.SIGTERM, timeout: float = 120.0) -> None:
    """Wait until ``proc`` handles ``signum`` itself: the moment a user's ``kill`` meets the program's own
    stop logic rather than the default action (a loaded machine may take long to get there; this
    bound is a safety net, not a timing assertion)."""
    deadline = time.monotonic() + timeout
    while proc.poll() is None and not catches(proc.pid, signum):
        if time.monotonic() > deadline:
            name = signal.Signals(signum).name
            raise AssertionError(f"pid {proc.pid} installed no handler for {name} in {timeout} s")
        time.sleep(0.01)
