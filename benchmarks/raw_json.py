"""What the benchmark scripts share: the head and tail of their raw JSON, and their exit on a failed process.

Imported by the scripts beside it (``python benchmarks/NAME.py`` puts this folder first on the path);
it prints, so it lives here and not in the library.
"""

from __future__ import annotations

import datetime
import json
import os
import shlex
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

from wisardq.bench import ProcessFailed, machine


def script_raw(script: str, argv: list[str]) -> dict[str, Any]:
    """The start of a benchmark script's raw JSON: its command, the date and the machine."""
    date = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%MZ")
    return {"command": shlex.join(["python", script, *argv]), "date": date, "machine": machine()}


def write_script_raw(res: dict[str, Any], out: Path, name: str) -> None:
    """Write a benchmark script's raw JSON ``out/name`` (the load average at its end added)."""
    res["machine"]["loadavg_1min_end"] = os.getloadavg()[0]
    out.mkdir(parents=True, exist_ok=True)
    (out / name).write_text(json.dumps(res, indent=1) + "\n")
    print(f"wrote {out / name}")


def run_script(main: Callable[[], None], name: str) -> None:
    """A benchmark script's ``main``: a process that fails is one line naming it, and exit 2."""
    try:
        main()
    except ProcessFailed as e:
        print(f"{name}: error: {e}", file=sys.stderr)
        sys.exit(2)
