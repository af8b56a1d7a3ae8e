"""The cold start a `pip install` user meets (issue 26, item 4): raw output into docs/raw/cold-start.txt.

    .venv/bin/python benchmarks/cold_start.py                    # 3 repeats, docs/raw/cold-start.txt, README
    .venv/bin/python benchmarks/cold_start.py --repeats 1 --out /tmp/cold.txt --into ''

The checkout is built into a wheel (``pip wheel --no-deps``) and installed with ``pip install --no-deps
--target`` into a fresh folder, so the package runs from an installed copy, as a user's does, on this
interpreter's dependencies. Each repeat runs the README's first command, ``wisardq run --world env1
--preset paper-sim``, with an empty ``NUMBA_CACHE_DIR`` (the cold start: every kernel compiled), then
the same command again on the cache it left (warm). Everything the runs print is kept verbatim in the
raw file, with the exact command, the environment given, the load average before and after each run
and its wall, user and system seconds. :func:`summary` turns the raw file into the README's sentence
(the ``cold-start`` section), and tests/test_cold_start_doc.py checks that the two agree.
"""

from __future__ import annotations

import argparse
import datetime
import os
import re
import shlex
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
COMMAND = ("wisardq", "run", "--world", "env1", "--preset", "paper-sim")
SECTION = "cold-start"
RAW = Path("docs/raw/cold-start.txt")
WALL = re.compile(r"^(cold|warm) wall (?P<wall>[0-9.]+) s, user (?P<user>[0-9.]+) s, sys (?P<sys>[0-9.]+) s", re.M)
LOAD = re.compile(r"^load average (?:before|after): (?P<one>[0-9.]+) ", re.M)
VERSIONS = ("import sys, numba, numpy, llvmlite, wisardq; print(sys.version.split()[0], numba.__version__, "
            "numpy.__version__, llvmlite.__version__, wisardq.__file__)")  # fmt: skip


def load() -> str:
    return " ".join(f"{v:.2f}" for v in os.getloadavg())


def timed(cmd: list[str], env: dict[str, str], cwd: Path) -> tuple[float, float, float, str]:
    """(wall, user, sys) seconds of ``cmd`` and its children, and all it printed (its stdout, then its stderr,
    each under a line naming it)."""
    with tempfile.TemporaryFile() as out, tempfile.TemporaryFile() as err:
        t0 = time.perf_counter()
        proc = subprocess.Popen(cmd, env=env, cwd=cwd, stdout=out, stderr=err, stdin=subprocess.DEVNULL)
        _, status, usage = os.wait4(proc.pid, 0)
        wall = time.perf_counter() - t0
        out.seek(0)
        err.seek(0)
        text = ("--- stdout\n" + out.read().decode(errors="replace").rstrip("\n") + "\n--- stderr\n"
                + err.read().decode(errors="replace").rstrip("\n") + "\n---")
    code = os.waitstatus_to_exitcode(status)
    if code != 0:
        raise SystemExit(f"cold_start: {shlex.join(cmd)} exited {code}:\n{text}")
    return wall, usage.ru_utime, usage.ru_stime, text


def measure(repeats: int) -> str:
    lines: list[str] = []
    commit = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"], capture_output=True,
                            text=True).stdout.strip()  # fmt: skip
    date = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%MZ")
    with tempfile.TemporaryDirectory(prefix="wisardq-cold-") as tmp_s:
        tmp = Path(tmp_s)
        subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--quiet", "-w", str(tmp / "dist"),
                        str(ROOT)], check=True)  # fmt: skip
        (wheel,) = (tmp / "dist").glob("wisardq-*.whl")
        site = tmp / "site"
        subprocess.run([sys.executable, "-m", "pip", "install", "--no-deps", "--quiet", "--target", str(site),
                        str(wheel)], check=True)  # fmt: skip
        home, work = tmp / "home", tmp / "work"
        home.mkdir()
        work.mkdir()
        base = {"PATH": f"{site / 'bin'}:{Path(sys.executable).parent}:/usr/bin:/bin", "HOME": str(home),
                "PYTHONPATH": str(site)}  # fmt: skip
        versions = subprocess.run([sys.executable, "-c", VERSIONS], env=base, cwd=work, check=True,
                                  capture_output=True, text=True).stdout.split()  # fmt: skip
        lines += [
            "# wisardq: the cold start a `pip install` user meets (issue 26, item 4)",
            f"# written by: python benchmarks/cold_start.py {shlex.join(sys.argv[1:])}".rstrip(),
            f"# date: {date}; checkout {commit}; {os.cpu_count()} cores, shared with other sessions",
            f"# python {versions[0]}, numba {versions[1]}, numpy {versions[2]}, llvmlite {versions[3]}",
            f"# package: {wheel.name} built from the checkout, pip install --no-deps --target SITE;",
            f"#   wisardq imported from SITE/{Path(versions[4]).relative_to(site)}",
            "# each repeat: the command with an empty NUMBA_CACHE_DIR (cold), then again on that cache (warm)",
            "# environment of each run: PATH=SITE/bin:..., HOME=<empty folder>, PYTHONPATH=SITE, NUMBA_CACHE_DIR",
            "",
        ]
        for r in range(1, repeats + 1):
            cache = tmp / f"numba-cache-{r}"
            cache.mkdir()
            for kind in ("cold", "warm"):
                out = work / f"{kind}{r}"
                cmd = [*COMMAND, "--out", str(out)]
                lines.append(f"## repeat {r}, {kind}")
                lines.append(f"$ NUMBA_CACHE_DIR={cache.name} {shlex.join(COMMAND)} --out {out.name}")
                lines.append(f"load average before: {load()}")
                wall, user, sys_s, text = timed(cmd, {**base, "NUMBA_CACHE_DIR": str(cache)}, work)
                lines += [text.rstrip("\n").replace(str(work), "WORK"), f"load average after: {load()}",
                          f"{kind} wall {wall:.2f} s, user {user:.2f} s, sys {sys_s:.2f} s", ""]  # fmt: skip
                print(f"repeat {r} {kind}: {wall:.2f} s (load {load()})", flush=True)
    return "\n".join(lines) + "\n"


def walls(raw: str) -> dict[str, list[float]]:
    """The wall seconds of each cold and warm run in a raw file (``cold_cpu``, ``warm_cpu``: user + sys)."""
    got: dict[str, list[float]] = {"cold": [], "warm": [], "cold_cpu": [], "warm_cpu": []}
    for m in WALL.finditer(raw):
        got[m.group(1)].append(float(m.group("wall")))
        got[f"{m.group(1)}_cpu"].append(float(m.group("user")) + float(m.group("sys")))
    return got


def summary(raw: str) -> str:
    """The README's sentence on the cold start, from the raw file."""
    w = walls(raw)
    cold, warm = w["cold"], w["warm"]
    loads = [float(m.group("one")) for m in LOAD.finditer(raw)]
    date = re.search(r"^# date: (\S+);", raw, re.M)
    cpu = w["cold_cpu"]
    return (f"The first run compiles numba's kernels, once. `wisardq run --world env1 --preset paper-sim`, run from\n"
            f"the installed wheel as after `pip install`, took {statistics.median(cold):.1f} s with an empty numba "
            f"cache (median of {len(cold)},\n{min(cold):.1f}-{max(cold):.1f} s; {statistics.median(cpu):.1f} s of CPU) "
            f"and {statistics.median(warm):.1f} s once the cache was filled, on this 2-core machine shared\n"
            f"with other work (load average {min(loads):.2f}-{max(loads):.2f}, "
            f"{date.group(1) if date else '?'}). The run says so on one line\n"
            f"(`compiling kernels, first run only`), with the seconds passing on a terminal. Raw output:\n"
            f"[docs/raw/cold-start.txt](docs/raw/cold-start.txt).\n")  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeats", type=int, choices=range(1, 11), default=3, metavar="1..10")
    ap.add_argument("--out", type=Path, default=ROOT / RAW, help=f"the raw file (default {RAW})")
    ap.add_argument("--into", default="README.md", help="the document whose cold-start section to rewrite ('' none)")
    ap.add_argument("--render", action="store_true", help="measure nothing: rewrite the section from --out")
    args = ap.parse_args()
    if not args.render:
        raw = measure(args.repeats)
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(raw)
        print(f"wrote {args.out}")
    raw = args.out.read_text()
    if args.into:
        from wisardq.output import docsection

        docsection.write_into([ROOT / args.into], SECTION, summary(raw),
                              f"python benchmarks/cold_start.py --render --out {RAW}")  # fmt: skip
        print(f"rewrote the {SECTION} section of {args.into}")


if __name__ == "__main__":
    main()
