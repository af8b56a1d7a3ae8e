"""``wisardq bench``: our speed and, where their venvs exist, the peers' on the same task, with ratios.

The task (:mod:`wisardq.bench`): one 13-beam differential-drive robot in a 10 x 10 m world with
4 walls and 10 obstacles, headless. Ours runs the whole self-learning loop per cycle; IR-SIM and
irsim-x step physics and read the lidar; wisardpkg's ClusWisard is timed against one AutoWiSARD
step. Peers run from ``benchmarks/.venv-*`` (``bash benchmarks/peers.sh``) when run from the
repository. Figures are medians (min-max) of repeated fresh runs; ``--json`` prints all of them.
"""

from __future__ import annotations

import argparse
import json
import shlex
import sys
from typing import Any

from wisardq.cli import echo
from wisardq.cliargs import positive_int


def add_parser(sub: Any) -> None:
    p = sub.add_parser("bench", help="benchmark the simulator, the learners and the peers; print a table",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)  # fmt: skip
    p.add_argument("--json", action="store_true", help="print every figure as JSON (stdout) instead of the table")
    p.add_argument("--quick", action="store_true", help="tiny budgets: a smoke test, not a measurement")
    p.add_argument("--repeats", type=positive_int, help="repeats per figure (default 5)")
    p.add_argument("--batch", type=positive_int, help="robots in the batch figure (default 256)")
    p.add_argument("--no-peers", action="store_true", help="skip the peers")
    p.add_argument("--no-start", action="store_true", help="skip the cold/warm `wisardq run` process timings")
    p.set_defaults(func=run)


def _fmt(v: float) -> str:
    if v >= 1000:
        return f"{v:,.0f}"
    if v >= 10:
        return f"{v:.1f}"
    return f"{v:.3g}"


def _stat(d: dict[str, Any]) -> str:
    return f"{_fmt(d['median'])} ({_fmt(d['min'])}-{_fmt(d['max'])})"


def table(res: dict[str, Any]) -> str:
    fig, peers, b = res["figures"], res["peers"], res["budget"]
    rows: list[tuple[str, str, str, str, str]] = []

    def peer(name: str, *path: str) -> float | None:
        v: Any = peers.get(name, {})
        for p in path:
            v = v.get(p) if isinstance(v, dict) else None
        return float(v) if isinstance(v, int | float) else None

    def add(label: str, key: str, peer_label: str = "", peer_v: float | None = None, invert: bool = False) -> None:
        if key not in fig:
            return
        ours = fig[key]["median"]
        ratio = ""
        if peer_v:
            ratio = f"{(peer_v / ours if invert else ours / peer_v):,.1f}x"
        goal = res["goals"].get(key)
        met = ""
        if goal:
            op, g = goal
            ok = ours >= g if op == ">=" else ours <= g
            met = f"{op} {_fmt(g)} {'yes' if ok else 'NO'}"
        rows.append((label, _stat(fig[key]) + f" {fig[key]['unit']}", f"{peer_label} {_fmt(peer_v)}" if peer_v else "",
                     ratio, met))  # fmt: skip

    add("single robot, full loop", "single_cycles_per_s", "irsim-x", peer("irsim-x", "steps_per_s"))
    add("  (same vs IR-SIM)", "single_cycles_per_s", "ir-sim", peer("ir-sim", "steps_per_s"))
    add("  (not recorded)", "single_cycles_per_s_unrecorded")
    bb = str(b["batch"])
    add(f"batch {bb}, full loop", "batch_robot_cycles_per_s", f"irsim-x b{bb}",
        peer("irsim-x", "batch", bb, "batch_robot_steps_per_s"))  # fmt: skip
    bk = str(b["big_batch"])
    add(f"batch {bk}, full loop", f"batch_{bk}_robot_cycles_per_s", f"irsim-x b{bk}",
        peer("irsim-x", "batch", bk, "batch_robot_steps_per_s"))  # fmt: skip
    add(f"{res['segments_10000_world']:,} segments, single", "cycles_per_s_10000_segments")
    add("AutoWiSARD step, compiled loop", "autowisard_step_us", "ClusWisard train",
        peer("wisardpkg", "cluswisard_online", "train_one_us_median"), invert=True)  # fmt: skip
    add("wisardq run process, cold cache", "cold_start_s")
    add("wisardq run process, warm cache", "warm_start_s")
    head = ("figure", "ours: median (min-max)", "peer", "ours/peer", "goal")
    widths = [max(len(r[i]) for r in [head, *rows]) for i in range(5)]
    lines = ["  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)).rstrip() for r in [head, *rows]]
    lines.insert(1, "  ".join("-" * w for w in widths))
    aw = res["autowisard"]
    cw = peers.get("wisardpkg", {}).get("cluswisard_online", {})
    extra = [
        "",
        f"AutoWiSARD learn() called from Python: {aw['python_call_us_median']:.2f} us median, "
        f"p90 {aw['python_call_us_p90']:.2f} us"
        + (f"; ClusWisard train([x]) + classify([x]) from Python: {cw['step_us_median']:.1f} us "
           f"(train {cw['train_one_us_median']:.2f} us)" if cw else ""),
        f"AutoWiSARD stream: {aw['patterns']:,} patterns the robot sensed, {aw['classes']} classes, "
        f"events {aw['events']}",
    ]  # fmt: skip
    if "start_error" in res:
        extra.append(f"wisardq run process timing failed: {res['start_error']}")
    for name, p in peers.items():
        if "skipped" in p:
            extra.append(f"peer {name}: skipped: {p['skipped']}")
    m = res["machine"]
    extra.append(
        f"machine: {m['cpu']}, {m['cores']} cores, Python {m['python']}, numba {m['numba']} "
        f"({m['numba_threads']} threads, {m['numba_threading_layer']} layer); load average "
        f"{m['loadavg_1min']:.2f} at start, {m['loadavg_1min_end']:.2f} at end"
    )
    extra.append(f"command: {res['command']}")
    return "\n".join(lines + extra)


def command_line(args: argparse.Namespace) -> str:
    """The ``wisardq bench`` command that reproduces this run."""
    parts = ["wisardq", "bench"]
    for flag in ("json", "quick", "no_peers", "no_start"):
        if getattr(args, flag):
            parts.append("--" + flag.replace("_", "-"))
    for opt in ("repeats", "batch"):
        if getattr(args, opt):
            parts += [f"--{opt}", str(getattr(args, opt))]
    return shlex.join(parts)


def run(args: argparse.Namespace) -> int:
    from wisardq import bench

    budget = bench.Budget.quick() if args.quick else bench.Budget()
    if args.repeats:
        budget.repeats = args.repeats
    if args.batch:
        budget.batch = args.batch

    def log(msg: str) -> None:
        if not args.json:
            echo(f"[bench] {msg}", file=sys.stderr, flush=True)

    res = bench.run_all(budget, peers=not args.no_peers, starts=not args.no_start, log=log)
    res["command"] = command_line(args)
    if args.json:
        echo(json.dumps(res, indent=1))
    else:
        echo(table(res))
    return 0
