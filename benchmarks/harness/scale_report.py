"""``benchmarks/bench_scale.py``'s raw JSON (``docs/bench/scale.json``) as the Markdown of docs/benchmarks.md.

Three sections (:mod:`harness.report` draws them into the marked parts of the docs): cost per
cycle against world size, against robot count (with the state each robot holds), and what a Ray
cluster of N machines would do for a sweep, estimated from what was measured on this machine.
Only the standard library.
"""

from __future__ import annotations

from typing import Any

from harness.numbers import fmt

CLUSTER_SIZES = (1, 2, 4, 8, 16, 32, 64, 128)


def _range(p: dict[str, Any]) -> str:
    return f"{fmt(p['median'])} ({fmt(p['min'])}-{fmt(p['max'])})"


def _footer(res: dict[str, Any]) -> str:
    m = res["machine"]
    return (f"Run on {res['date']} by `{res['command']}`; {m['cores']} cores, numba {m['numba_threads']} threads; "
            f"1-minute load average {fmt(m['loadavg_1min'])} at the start, {fmt(m['loadavg_1min_end'])} at "
            "the end.\n")  # fmt: skip


def world_table(res: dict[str, Any]) -> str:
    pts = res["world_size"]
    lines = ["| segments | grid cells | ns per cycle: median (min-max) | cycles/s |", "|---|---|---|---|"]
    for p in pts:
        lines.append(f"| {p['segments']:,} | {p['grid'][0]}x{p['grid'][1]} | {_range(p)} | {fmt(p['rate_median'])} |")
    first, last = pts[0], pts[-1]
    growth = last["median"] / first["median"]
    lines.append("")
    lines.append(f"{fmt(last['segments'] / first['segments'])} times more segments cost {growth:.1f} times as much "
                 "per cycle: the grid keeps the items a ray tests few, and what grows is the number of cells "
                 "a 5 m ray walks through.\n")  # fmt: skip
    lines.append("![cost per cycle vs world size](bench/scale_world.png)\n")
    return "\n".join(lines) + "\n" + _footer(res)


def robots_table(res: dict[str, Any]) -> str:
    pts = res["robots"]
    lines = ["| robots | cycles | ns per robot-cycle: median (min-max) | robot-cycles/s | state per robot (bytes) | "
             "peak RSS (MiB) |", "|---|---|---|---|---|---|"]  # fmt: skip
    for p in pts:
        lines.append(f"| {p['robots']:,} | {p['cycles']:,} | {_range(p)} | {fmt(p['rate_median'])} | "
                     f"{p['bytes_per_robot']:,} | {fmt(p['peak_rss_mib'])} |")  # fmt: skip
    big = pts[-1]
    lines.append("")
    lines.append(f"A robot's learner and body are {big['bytes_per_robot']:,} bytes (AutoWiSARD's RAMs are most of "
                 f"it), so {big['robots']:,} robots hold {fmt(big['bytes_per_robot'] * big['robots'] / 2**20)} MiB. "
                 "Robots past 4,096 are copies of the first 4,096 learners (their own arrays, the same "
                 "seeds). Every point is timed after the same untimed warm-up, so the learners are at the "
                 "same stage.\n")  # fmt: skip
    lines.append("![cost per robot-cycle vs robot count](bench/scale_robots.png)\n")
    return "\n".join(lines) + "\n" + _footer(res)


def cluster(res: dict[str, Any]) -> dict[str, Any]:
    """The estimate's inputs and its runs/s for each cluster size (machines like this one)."""
    sw = res["sweep"]
    per_machine = max([sw["local"]["runs_per_s"]] + [r["runs_per_s"] for r in sw["ray"]
                                                      if r["workers"] <= res["machine"]["cores"]])  # fmt: skip
    tasks = min(r["noop_tasks_per_s"] for r in sw["ray"])
    chunk = sw["writer"]["chunk_rows"]
    limits = {"driver (Ray tasks/s x runs per task)": tasks * chunk,
              "table writer (rows/s)": sw["writer"]["rows_per_s"]}  # fmt: skip
    rows = []
    for n in CLUSTER_SIZES:
        compute = n * per_machine
        bound, limit = min(limits.items(), key=lambda kv: kv[1])
        rows.append({"machines": n, "runs_per_s": min(compute, limit),
                     "limit": "the machines" if compute <= limit else bound})  # fmt: skip
    return {"per_machine": per_machine, "limits": limits, "rows": rows, "chunk": chunk, "tasks_per_s": tasks}


def ray_estimate(res: dict[str, Any]) -> str:
    if "sweep" not in res:
        return "(this run has no sweep part)\n"
    sw, est = res["sweep"], cluster(res)
    lines = ["Measured on this machine, the sweep of docs/sweeps.md "
             f"(`{sw['spec']}`: {sw['runs']:,} runs of {sw['cycles']} cycles):", "",
             "| how | runs/s | wall (s) | chunks |", "|---|---|---|---|",
             f"| local backend | {fmt(sw['local']['runs_per_s'])} | {fmt(sw['local']['wall_s'])} | "
             f"{sw['local']['chunks']} |"]  # fmt: skip
    for r in sw["ray"]:
        lines.append(f"| local Ray cluster, {r['workers']} worker processes | {fmt(r['runs_per_s'])} | "
                     f"{fmt(r['wall_s'])} | {r['chunks']} |")  # fmt: skip
    lines += ["", f"The driver pushed {fmt(est['tasks_per_s'])} empty Ray tasks/s; the Parquet table writer took "
              f"{fmt(sw['writer']['rows_per_s'])} rows/s in chunks of {est['chunk']} rows. A cluster of N machines "
              f"like this one (each {fmt(est['per_machine'])} runs/s, the best above) would then do, if nothing "
              "else (the network, a slower head node) limits it first:", "",
              "| machines | runs/s | limited by |", "|---|---|---|"]  # fmt: skip
    for row in est["rows"]:
        lines.append(f"| {row['machines']} | {fmt(row['runs_per_s'])} | {row['limit']} |")
    bound, limit = min(est["limits"].items(), key=lambda kv: kv[1])
    lines += ["", f"Past about {fmt(limit / est['per_machine'])} machines the {bound.split(' (')[0]} is the limit "
              f"({fmt(limit)} runs/s): more machines then need bigger chunks (fewer tasks, fewer table parts) or "
              "more than one table writer. These are estimates from one machine's measurements; the local Ray "
              "runs check the per-machine figure and the driver's task rate, not a network.\n"]  # fmt: skip
    return "\n".join(lines) + "\n" + _footer(res)
