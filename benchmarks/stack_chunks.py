"""What :mod:`wisardq.loop.roomy_stack` saves a cold start: frame-stack chunks mapped and unmapped, and seconds.

    .venv/bin/python benchmarks/stack_chunks.py                          # docs/bench/stack_chunks.json
    .venv/bin/python benchmarks/stack_chunks.py --repeats 1 --out /tmp/x
    .venv/bin/wisardq bench --render docs/bench --into docs/benchmarks.md  # its table in the docs

The README's default run (:data:`harness.bench.DEFAULT_RUN`) through the ``wisardq`` console script,
each time with an empty ``NUMBA_CACHE_DIR``, with the roomy stack on and off
(``WISARDQ_ROOMY_STACK=0``), the two alternating within each repeat:

* timed as it is: wall seconds, and the user and system CPU seconds of the process and its
  compile-ahead child (``os.wait4``);
* once more under ``strace -f -e trace=mmap``: how many 16 KiB anonymous mappings it made, the size
  of CPython's frame-stack chunks (the thrash of CPython issue gh-142183).

Exits 2 with a message when ``strace`` is missing.
"""

from __future__ import annotations

import argparse
import os
import shlex
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from harness.bench import DEFAULT_RUN, ProcessFailed, Stat, program
from raw_json import run_script, script_raw, timed, write_script_raw

ROOT = Path(__file__).resolve().parent.parent
OUT_NAME = "stack_chunks.json"
CHUNK_MAP = "16384, PROT_READ|PROT_WRITE, MAP_PRIVATE|MAP_ANONYMOUS"  # how strace prints a chunk's mmap
MODES = {"on": "1", "off": "0"}


def chunk_maps(cmd: list[str], env: dict[str, str], trace: Path) -> int:
    """16 KiB anonymous mmaps made by ``cmd`` and its children, counted by strace."""
    p = subprocess.run(["strace", "-f", "-qq", "-e", "trace=mmap", "-o", str(trace), *cmd], env=env, check=False,
                       stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)  # fmt: skip
    if p.returncode != 0:
        raise ProcessFailed(f"strace of {shlex.join(cmd)} exited {p.returncode}: {p.stderr.strip()[-600:]}")
    with trace.open() as f:
        return sum(1 for line in f if CHUNK_MAP in line)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeats", type=int, choices=range(1, 21), default=3, metavar="1..20")
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "bench", help="folder (default docs/bench/)")
    args = ap.parse_args()
    if shutil.which("strace") is None:
        raise ProcessFailed("strace is not installed (Debian: apt-get install strace)")
    res = script_raw("benchmarks/stack_chunks.py", sys.argv[1:])
    res["run"] = shlex.join(["wisardq", *DEFAULT_RUN])
    runs: dict[str, list[dict[str, float]]] = {m: [] for m in MODES}
    with tempfile.TemporaryDirectory(prefix="wisardq-chunks-") as tmp_s:
        tmp = Path(tmp_s)
        for r in range(args.repeats):
            order = list(MODES) if r % 2 == 0 else list(reversed(MODES))
            for mode in order:
                base = tmp / f"{mode}{r}"

                def env(cache: str, mode: str = mode, base: Path = base) -> dict[str, str]:
                    return {**os.environ, "WISARDQ_ROOMY_STACK": MODES[mode], "NUMBA_CACHE_DIR": str(base / cache)}

                def cmd(out: str, base: Path = base) -> list[str]:
                    return [*program(), *DEFAULT_RUN, "--out", str(base / out), "--quiet"]

                one = timed(cmd("run"), env("cache"))
                one["chunk_maps"] = chunk_maps(cmd("traced"), env("traced-cache"), base / "trace.txt")
                runs[mode].append(one)
                print(f"roomy stack {mode}: {one['wall_s']:.2f} s wall, {one['user_s']:.2f} s user, "
                      f"{one['sys_s']:.2f} s system, {one['chunk_maps']:,} chunk maps", flush=True)  # fmt: skip
                shutil.rmtree(base)
    for mode, rows in runs.items():
        res[mode] = {key: Stat([row[key] for row in rows], "s" if key.endswith("_s") else "maps").to_dict()
                     for key in ("wall_s", "user_s", "sys_s", "chunk_maps")}  # fmt: skip
    write_script_raw(res, args.out, OUT_NAME)


if __name__ == "__main__":
    run_script(main, "stack_chunks")
