"""Where a batch cycle goes, by Linux perf: the share of each compiled kernel in a timed batch rollout (issue 17).

    .venv/bin/python benchmarks/perf_profile.py                     # docs/bench/perf.json and perf.md
    .venv/bin/python benchmarks/perf_profile.py --cycles 2000 --out /tmp/x

``harness.stages`` times each stage alone; this samples the fused rollout as it runs, so it
also sees what no stage owns: calls between kernels and numba's reference counting (``NRT_incref``
and ``NRT_decref``). It needs ``perf`` (Debian: linux-perf) and exits 2 without it.

perf cannot name code that numba compiled at run time, so the profiled process compiles its
kernels into an empty numba cache (cached code keeps no symbols), asks numba's code libraries for
the address of each compiled function and writes them to ``/tmp/perf-PID.map``, the file perf reads
for JIT code. Sampling is switched on (``perf record --control``) only around the timed rollout,
after compiling and a warm-up. Kernels are named by their Python qualified names, read from numba's
mangled symbols; the numba internals this uses (a library's final module and its engine) are
private, so a numba upgrade may need this script changed, never the package.
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import re
import shlex
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

COMMAND = ["python", "benchmarks/perf_profile.py"]
OTHER = "(not compiled by numba: Python, the kernel, libraries)"
_PART = re.compile(r"(\d+)")


def kernel_name(symbol: str) -> str:
    """The Python name of a numba-compiled symbol (``_ZN7wisardq3sim8geometry14cast_fan_bruteB3v52...``)."""
    if symbol.startswith("cfunc."):
        symbol = symbol[len("cfunc.") :]
    if not symbol.startswith("_ZN"):
        return symbol
    parts, i = [], 3
    while i < len(symbol) and symbol[i].isdigit():
        n = int(_PART.match(symbol, i).group(1))  # type: ignore[union-attr]
        i += len(str(n))
        parts.append(symbol[i : i + n])
        i += n
    if parts and parts[0] == "cpython":
        parts = [*parts[1:], "(Python wrapper)"]
    return ".".join(p.replace("_3clocals_3e", "<locals>") for p in parts) or symbol


def write_perf_map(path: Path) -> int:
    """Every function of every compiled numba library, as ``start size name`` lines; returns how many."""
    import gc

    from numba.core.dispatcher import Dispatcher

    entries: dict[int, str] = {}
    for obj in gc.get_objects():
        if not isinstance(obj, Dispatcher):
            continue
        for cres in list(obj.overloads.values()):
            library = cres.library
            module = getattr(library, "_final_module", None)
            if module is None:
                continue  # loaded from a cache: no symbols (the child runs on an empty one)
            for fn in module.functions:
                if not fn.is_declaration:
                    address = library._codegen._engine.get_function_address(fn.name)
                    if address:
                        entries[address] = fn.name
    starts = sorted(entries)
    with path.open("w") as f:
        for k, start in enumerate(starts):
            size = min((starts[k + 1] - start) if k + 1 < len(starts) else 1 << 16, 1 << 20)
            f.write(f"{start:x} {size:x} {entries[start]}\n")
    return len(starts)


def child(args: argparse.Namespace) -> None:
    """Compile, warm up, write the perf map, then run the timed batch with sampling switched on."""
    import numba
    from harness import bench

    from wisardq.loop.rollout import run_batch

    numba.set_num_threads(1)
    world = bench.peer_world()
    arrays = bench.make_arrays(world, args.batch)
    run_batch(world.index, arrays, 200, record=False)
    symbols = write_perf_map(Path(f"/tmp/perf-{os.getpid()}.map"))
    with open(args.ctl, "w") as ctl, open(args.ack) as ack:
        ctl.write("enable\n")
        ctl.flush()
        ack.readline()
        t0 = time.perf_counter()
        run_batch(world.index, arrays, args.cycles, record=False)
        seconds = time.perf_counter() - t0
        ctl.write("disable\n")
        ctl.flush()
        ack.readline()
    print(json.dumps({"symbols": symbols, "ns_per_robot_cycle": seconds / (args.batch * args.cycles) * 1e9}))


def parse_report(text: str) -> dict[str, float]:
    """``perf report --stdio --sort=sym`` lines (``  8.79%  [.] name``) summed per kernel name, in %."""
    shares: dict[str, float] = {}
    for line in text.splitlines():
        m = re.match(r"\s*([\d.]+)%\s+\[[.k]\]\s+(\S+)", line)
        if not m:
            continue
        name = m.group(2)
        kind = kernel_name(name) if name.startswith(("_ZN", "cfunc.")) else name
        if name.startswith("0x") or not (name.startswith(("_ZN", "cfunc.")) or name.startswith("NRT_")):
            kind = OTHER
        shares[kind] = shares.get(kind, 0.0) + float(m.group(1))
    return dict(sorted(shares.items(), key=lambda kv: -kv[1]))


def render(result: dict[str, Any]) -> str:
    lines = ["| compiled kernel (or other) | share of the samples | ns per robot-cycle |", "|---|---|---|"]
    ns = result["ns_per_robot_cycle"]
    for name, share in result["shares"].items():
        lines.append(f"| `{name}` | {share:.1f} % | {share / 100 * ns:.1f} |")
    lines.append("")
    lines.append(f"One thread, {result['batch']:,} paper-sim robots x {result['cycles']:,} cycles in the peer world, "
                 f"{ns:.1f} ns per robot-cycle under perf; sampled at {result['frequency_hz']} Hz only during the "
                 f"timed rollout. Run on {result['date']} by `{result['command']}`.")  # fmt: skip
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", default="docs/bench", help="directory for perf.json and perf.md (default docs/bench)")
    p.add_argument("--batch", type=int, default=256)
    p.add_argument("--cycles", type=int, default=20_000)
    p.add_argument("--frequency", type=int, default=999, help="samples per second (perf record -F)")
    p.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    p.add_argument("--ctl", help=argparse.SUPPRESS)
    p.add_argument("--ack", help=argparse.SUPPRESS)
    args = p.parse_args(argv)
    if args.child:
        child(args)
        return 0
    perf = shutil.which("perf")
    if perf is None:
        print("perf_profile: no `perf` on PATH (Debian: apt install linux-perf); nothing was written", file=sys.stderr)
        return 2
    out = Path(args.out)
    with tempfile.TemporaryDirectory() as tmp:
        ctl, ack, data = Path(tmp, "ctl"), Path(tmp, "ack"), Path(tmp, "perf.data")
        os.mkfifo(ctl)
        os.mkfifo(ack)
        env = {**os.environ, "NUMBA_CACHE_DIR": str(Path(tmp, "numba-cache"))}
        cmd = [perf, "record", "-q", "-D", "-1", f"--control=fifo:{ctl},{ack}", "-F", str(args.frequency),
               "-o", str(data), "--", sys.executable, __file__, "--child", "--ctl", str(ctl), "--ack", str(ack),
               "--batch", str(args.batch), "--cycles", str(args.cycles)]  # fmt: skip
        run = subprocess.run(cmd, env=env, capture_output=True, text=True, check=False)
        if run.returncode != 0:
            print(f"perf_profile: `{shlex.join(cmd)}` failed ({run.returncode}):\n{run.stderr}", file=sys.stderr)
            return 2
        measured = json.loads(run.stdout.strip().splitlines()[-1])
        report = subprocess.run([perf, "report", "-i", str(data), "--stdio", "--sort=sym"], capture_output=True,
                                text=True, check=True).stdout  # fmt: skip
    result = {
        "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%MZ"),
        "command": shlex.join([*COMMAND, *(argv if argv is not None else sys.argv[1:])]),
        "machine": {"cpu": platform.processor() or platform.machine(), "python": platform.python_version()},
        "batch": args.batch,
        "cycles": args.cycles,
        "frequency_hz": args.frequency,
        "symbols": measured["symbols"],
        "ns_per_robot_cycle": measured["ns_per_robot_cycle"],
        "shares": parse_report(report),
    }
    out.mkdir(parents=True, exist_ok=True)
    (out / "perf.json").write_text(json.dumps(result, indent=1) + "\n")
    (out / "perf.md").write_text(render(result))
    print(render(result))
    return 0


if __name__ == "__main__":
    sys.exit(main())
