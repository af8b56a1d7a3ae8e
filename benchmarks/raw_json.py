"""What the benchmark scripts share: the head and tail of their raw JSON, timing a process, and their exit
on a failed one.

Imported by the scripts beside it (``python benchmarks/NAME.py`` puts this folder first on the path);
it prints, so it lives here and not in the library.
"""

from __future__ import annotations

import datetime
import json
import os
import shlex
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from harness.bench import ProcessFailed, machine


def script_command(script: str, argv: list[str] | None) -> str:
    """The command line that ran ``script`` (``benchmarks/NAME.py``) with ``argv`` (None: this process's)."""
    return shlex.join(["python", script, *(sys.argv[1:] if argv is None else argv)])


def script_raw(script: str, argv: list[str]) -> dict[str, Any]:
    """The start of a benchmark script's raw JSON: its command, the date and the machine."""
    date = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%MZ")
    return {"command": script_command(script, argv), "date": date, "machine": machine()}


def write_script_raw(res: dict[str, Any], out: Path, name: str) -> None:
    """Write a benchmark script's raw JSON ``out/name`` (the load average at its end added)."""
    res["machine"]["loadavg_1min_end"] = os.getloadavg()[0]
    out.mkdir(parents=True, exist_ok=True)
    (out / name).write_text(json.dumps(res, indent=1) + "\n")
    print(f"wrote {out / name}")


def timed(cmd: list[str], env: dict[str, str] | None = None, cwd: Path | None = None) -> dict[str, float]:
    """Wall, user and system seconds of ``cmd`` and its children; :class:`ProcessFailed` with its stderr
    if it fails (stderr goes to a file, so a chatty process cannot fill a pipe and stall)."""
    with tempfile.TemporaryFile() as err:
        t0 = time.perf_counter()
        proc = subprocess.Popen(cmd, env=env, cwd=cwd, stdout=subprocess.DEVNULL, stderr=err)
        _, status, usage = os.wait4(proc.pid, 0)
        wall = time.perf_counter() - t0
        if os.waitstatus_to_exitcode(status) != 0:
            err.seek(0)
            raise ProcessFailed(f"{shlex.join(cmd)} failed: {err.read().decode(errors='replace').strip()[-600:]}")
    return {"wall_s": wall, "user_s": usage.ru_utime, "sys_s": usage.ru_stime}


def run_script(main: Callable[[], None], name: str) -> None:
    """A benchmark script's ``main``: a process that fails is one line naming it, and exit 2."""
    try:
        main()
    except ProcessFailed as e:
        print(f"{name}: error: {e}", file=sys.stderr)
        sys.exit(2)
