"""A replay worker: reads cases (JSON lines) on stdin, runs each in this process, writes one result per line.

Run by :mod:`replay` as ``python worker.py``; after one warm-up run (numba compiles there), with an
address-space limit (``RLIMIT_AS``) and a time limit per case (``SIGALRM``). A case runs
``wisardq.cli.main(argv)`` or ``load_spec(path)`` here, in-process. Afterwards the worker checks
that nothing was lost: every input file is byte-identical, and a refused run left its ``--out``
folder (a stand-in for an earlier good run, holding a sentinel) exactly as it was.
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import json
import os
import resource
import signal
import sys
import time
import traceback
from pathlib import Path
from typing import Any

MANIFEST = ".wisardq-manifest.json"  # wisardq.files.manifest.NAME: what makes the folder a wisardq output
SENTINEL = "earlier-run.txt"
SENTINEL_TEXT = "an earlier good run: a refusal must leave this folder as it was\n"


class CaseTimeout(Exception):
    pass


def _alarm(_signum: int, _frame: Any) -> None:
    raise CaseTimeout


def _digest(path: str) -> str | None:
    try:
        return hashlib.sha256(Path(path).read_bytes()).hexdigest()
    except OSError:
        return None


def run_case(case: dict[str, Any], time_limit: int) -> dict[str, Any]:
    from wisardq.cli import main
    from wisardq.errors import UsageError
    from wisardq.output.runfolder import seal
    from wisardq.sweep.spec import load_spec

    before = {p: _digest(p) for p in case["inputs"]}
    out = case.get("out")
    if out:
        Path(out).mkdir(parents=True, exist_ok=True)
        (Path(out) / SENTINEL).write_text(SENTINEL_TEXT)
        seal(Path(out))  # an earlier run folder, which --overwrite may replace once the new run is whole
    err, std = io.StringIO(), io.StringIO()
    result: dict[str, Any] = {"kind": case["kind"], "name": case["name"], "must_refuse": case["must_refuse"]}
    started = time.perf_counter()
    signal.alarm(time_limit)
    try:
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(std):
            if case["how"] == "spec":
                try:
                    load_spec(case["argv"][0])
                    code = 0
                except UsageError as e:
                    print(f"wisardq sweep: error: {e}", file=sys.stderr)
                    code = 2
            else:
                try:
                    code = main(case["argv"])
                except SystemExit as e:
                    code = int(e.code or 0)
        outcome = {0: "accepted", 2: "refused"}.get(code, "crash")
    except CaseTimeout:
        code, outcome = None, "timeout"
    except MemoryError:
        code, outcome = None, "memory"
    except BaseException:
        code, outcome = None, "crash"
        err.write(traceback.format_exc())
    finally:
        signal.alarm(0)
    result["seconds"] = round(time.perf_counter() - started, 4)
    text = err.getvalue()
    result.update(code=code, outcome=outcome, traceback="Traceback" in text, message=text.strip()[:300])
    named = case["inputs"] + case["named"] + [a for a in case["argv"] if "/" in a and a != out]
    result["names_input"] = any(a in text for a in named)
    lost = [f"{p} changed" for p in case["inputs"] if _digest(p) != before[p]]
    if out and outcome != "accepted":
        folder = Path(out)
        if not folder.is_dir() or (folder / SENTINEL).read_text() != SENTINEL_TEXT:
            lost.append(f"{out}: the earlier run folder was replaced or damaged")
        elif sorted(p.name for p in folder.iterdir()) != sorted([SENTINEL, MANIFEST]):
            lost.append(f"{out}: files were written into the earlier run folder")
    result["lost"] = lost
    return result


def warm_up() -> None:
    """One tiny run before any case, outside the limits: from a clean clone numba compiles the kernels
    here (tens of seconds), which must not count against a case's time or memory."""
    import tempfile

    from wisardq.cli import main as wisardq

    with tempfile.TemporaryDirectory() as tmp, contextlib.redirect_stderr(io.StringIO()):
        code = wisardq(["run", "--cycles", "3", "--out", str(Path(tmp) / "warm"), "--quiet"])
    if code != 0:
        raise SystemExit(f"the warm-up run failed with exit code {code}")


def main() -> None:
    memory = int(os.environ.get("FUZZ_MEMORY_BYTES", str(2 << 30)))
    time_limit = int(os.environ.get("FUZZ_TIME_LIMIT_S", "20"))
    reply = os.fdopen(os.dup(1), "w")
    os.dup2(2, 1)  # anything printed below the CLI goes to stderr, never into the replies
    warm_up()
    resource.setrlimit(resource.RLIMIT_AS, (memory, memory))
    signal.signal(signal.SIGALRM, _alarm)
    reply.write("ready\n")
    reply.flush()
    for line in sys.stdin:
        case = json.loads(line)
        reply.write(json.dumps(run_case(case, time_limit)) + "\n")
        reply.flush()


if __name__ == "__main__":
    main()
