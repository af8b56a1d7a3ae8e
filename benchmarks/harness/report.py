"""Figures generated, never typed: ``wisardq bench``'s JSON as Markdown, and the docs rewritten from it.

``wisardq bench --json --out docs/bench/`` keeps each run's raw JSON (``bench.json``) beside its
Markdown table (``bench.md``); the run it replaces moves to ``history/<date>.json`` and ``.md``.
``wisardq bench --render docs/bench/ --into README.md docs/benchmarks.md`` rewrites the marked
sections of those files from the raw JSON alone, so every speed figure in them has its raw data
in the repository (issue 17, item 3). A marked section is a :mod:`wisardq.output.docsection` section
named ``bench-NAME``::

    <!-- generated:bench-NAME by `wisardq bench --render docs/bench --into ...`; do not edit -->
    ...
    <!-- /generated:bench-NAME -->

Sections: ``speed`` (README's paragraph), ``table`` (the current table), ``profile`` (where a
batch cycle goes), ``scale-world``, ``scale-robots`` and ``scale-ray`` (from ``scale.json``, written
by ``benchmarks/bench_scale.py``), ``perf`` (``perf.md``, by ``benchmarks/perf_profile.py``),
``wheel-start`` (``wheel_start.json``, by ``benchmarks/bench_wheel_start.py``) and ``stack-chunks``
(``stack_chunks.json``, by ``benchmarks/stack_chunks.py``). Only the standard library: this runs in
the docs' tests.
"""

from __future__ import annotations

import json
import shutil
from collections.abc import Callable
from pathlib import Path
from typing import Any

from harness import scale_report
from harness.numbers import fmt, ratio
from wisardq.errors import UsageError
from wisardq.output import docsection

RAW = "bench.json"
TABLE = "bench.md"
SCALE = "scale.json"
PERF = "perf.md"  # written by benchmarks/perf_profile.py (with perf.json, its raw data)
WHEEL_START = "wheel_start.json"
WHEEL_START_WRITER = "python benchmarks/bench_wheel_start.py --out"
STACK_CHUNKS = "stack_chunks.json"
STACK_CHUNKS_WRITER = "python benchmarks/stack_chunks.py --out"
HISTORY = "history"

PREFIX = "bench-"  # the docsection names of the bench's sections
COMMAND = "wisardq bench --render docs/bench --into README.md docs/benchmarks.md"


def _stat(d: dict[str, Any]) -> str:
    return f"{fmt(d['median'])} ({fmt(d['min'])}-{fmt(d['max'])})"


def _count(d: dict[str, Any]) -> str:
    return f"{d['median']:,.0f} ({d['min']:,.0f}-{d['max']:,.0f})"


def _peer(res: dict[str, Any], name: str, *path: str) -> float | None:
    v: Any = res.get("peers", {}).get(name, {})
    for p in path:
        v = v.get(p) if isinstance(v, dict) else None
    return float(v) if isinstance(v, int | float) else None


def _met(ours: float, goal: list[Any] | tuple[str, float] | None) -> str:
    if not goal:
        return ""
    op, g = goal
    ok = ours >= g if op == ">=" else ours <= g
    return f"{op} {fmt(g)}: {'yes' if ok else '**no**'}"


def table(res: dict[str, Any]) -> str:
    """The run as a Markdown table: ours, the peer in the same run, the ratio, the goal."""
    fig, b = res["figures"], res["budget"]
    goals = res.get("goals", {})
    ratio_goals = res.get("ratio_goals", {})
    ratios = res.get("ratios", {})
    rows = []

    def add(label: str, key: str, peer_label: str = "", peer_v: float | None = None, ratio_key: str = "") -> None:
        if key not in fig:
            return
        r = ratios.get(ratio_key) if ratio_key else None
        goal = _met(fig[key]["median"], goals.get(key))
        if r is not None and ratio_key in ratio_goals:
            goal = "ratio " + _met(r, ratio_goals[ratio_key])
        peer = f"{peer_label}: {fmt(peer_v)}" if peer_v else ""
        rows.append((label, f"{_stat(fig[key])} {fig[key]['unit']}", peer, ratio(r) if r else "", goal))

    add("single robot, whole loop, recorded", "single_cycles_per_s", "irsim-x steps/s",
        _peer(res, "irsim-x", "steps_per_s"), "single_vs_irsimx")  # fmt: skip
    add("same, against IR-SIM", "single_cycles_per_s", "IR-SIM steps/s", _peer(res, "ir-sim", "steps_per_s"),
        "single_vs_irsim")  # fmt: skip
    add("same, not recorded", "single_cycles_per_s_unrecorded")
    for size in (b["batch"], b["big_batch"]):
        key = "batch_robot_cycles_per_s" if size == b["batch"] else f"batch_{size}_robot_cycles_per_s"
        add(f"batch of {size:,}, whole loop", key, f"irsim-x batch {size:,} robot-steps/s",
            _peer(res, "irsim-x", "batch", str(size), "batch_robot_steps_per_s"),
            f"batch{size}_vs_irsimx_batch{size}")  # fmt: skip
    for size in (b["batch"], b["big_batch"]):
        add(f"batch of {size:,}, one thread each", f"batch_{size}_robot_cycles_per_s_1thread",
            f"irsim-x batch {size:,}, OMP_NUM_THREADS=1",
            _peer(res, "irsim-x-1thread", "batch", str(size), "batch_robot_steps_per_s"),
            f"batch{size}_vs_irsimx_batch{size}_1thread")  # fmt: skip
    if "segments_10000_world" in res:
        add(f"world of {res['segments_10000_world']:,} segments, one robot", "cycles_per_s_10000_segments")
    add("AutoWiSARD learn step, compiled loop", "autowisard_step_us", "ClusWisard train([x]) µs",
        _peer(res, "wisardpkg", "cluswisard_online", "train_one_us_median"),
        "autowisard_step_vs_cluswisard_train_one")  # fmt: skip
    add("`wisardq run` process, empty numba cache", "cold_start_s")
    add("`wisardq run` process, warm numba cache", "warm_start_s")
    head = ("figure", "wisardq: median (min-max)", "peer, same run", "ours / peer", "goal")
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines) + "\n\n" + notes(res)


def notes(res: dict[str, Any]) -> str:
    """The lines under the table: the machine and its load, the command, the peers' versions."""
    m = res["machine"]
    out = []
    when = f"Run on {res['date']}" if "date" in res else "Run"
    out.append(
        f"{when} by `{res.get('command', 'wisardq bench')}` on {m['cpu']}, {m['cores']} cores, Python {m['python']}, "
        f"numba {m['numba']} ({m['numba_threads']} threads, {m['numba_threading_layer']} layer), numpy {m['numpy']}. "
        f"The machine is shared: 1-minute load average {fmt(m['loadavg_1min'])} at the start, "
        f"{fmt(m['loadavg_1min_end'])} at the end."
    )
    if res.get("pairs"):
        out.append("The batch figures ran in pairs, each repeat of ours right beside one of irsim-x's (which "
                   "first alternating); a batch ratio is the median of the pairs' ratios.")  # fmt: skip
    versions = [f"{n} {p['version']}" for n, p in res.get("peers", {}).items() if "version" in p]
    skipped = [f"{n} ({p['skipped']})" for n, p in res.get("peers", {}).items() if "skipped" in p]
    if versions:
        out.append("Peers: " + ", ".join(versions) + ".")
    if skipped:
        out.append("Skipped peers: " + "; ".join(skipped) + ".")
    aw = res.get("autowisard")
    if aw:
        out.append(
            f"AutoWiSARD stream: {aw['patterns']:,} patterns the robot sensed, {aw['classes']} classes; "
            f"`learn()` called from Python {fmt(aw['python_call_us_median'])} µs median."
        )
    if "start_error" in res:
        out.append(f"The `wisardq run` timing failed: {res['start_error']}")
    return "\n".join(out) + "\n"


def profile(res: dict[str, Any]) -> str:
    """Where a batch cycle goes: each stage timed alone on the data the batch produced."""
    prof = res.get("profile")
    if not prof:
        return "(this run has no profile)\n"
    head = "| stage | ns per robot-cycle, batch of {b} | share of the stages |".format(b=f"{prof['batch']:,}")
    lines = [head, "|---|---|---|"]
    total = sum(s["ns"] for s in prof["stages"].values())
    for name, s in prof["stages"].items():
        lines.append(f"| {name} | {fmt(s['ns'])} | {100 * s['ns'] / total:.0f} % |")
    lines.append(f"| sum of the stages | {fmt(total)} | |")
    lines.append(f"| the whole fused cycle, same robots | {fmt(prof['whole_ns'])} | |")
    return "\n".join(lines) + "\n\n" + prof.get("note", "") + "\n"


def startup(res: dict[str, Any]) -> str:
    """Where a warm ``wisardq run`` process spends its time (parts overlap: the run command contains the rest)."""
    parts = res.get("startup_parts")
    if not parts:
        return "(this run has no start-up parts)\n"
    lines = ["| part of a warm `wisardq run --world env1 --preset paper-sim` | seconds |", "|---|---|"]
    lines += [f"| {name} | {v:.3f} |" for name, v in parts.items()]
    return "\n".join(lines) + "\n"


def wheel_start(res: dict[str, Any]) -> str:
    """A ``pip install wisardq`` user's first and second run (``benchmarks/bench_wheel_start.py``)."""
    lines = [f"| `{res['run']}` from the installed wheel | seconds: median (min-max) | repeats |", "|---|---|---|"]
    for key, label in (("cold_s", "first run (empty numba cache)"), ("warm_s", "second run"),
                       ("checkout_cold_s", "beside it: this checkout's cold run, as `wisardq bench` times it"),
                       ("install_s", "`pip install` of the wheel (not start-up)")):  # fmt: skip
        lines.append(f"| {label} | {_stat(res[key])} | {res[key]['repeats']} |")
    lines.append(f"| first run / the checkout's cold run (medians) | {ratio(res['cold_vs_checkout_cold'])} | |")
    m = res["machine"]
    pip = "; ".join(", ".join(f"{k} {v}" for k, v in sorted(venv.items())) for venv in res["venvs"])
    return "\n".join(lines) + (f"\n\n{res['wheel']}, each repeat a fresh venv ({pip}) and HOME; run on {res['date']} "
                               f"by `{res['command']}` ({m['cores']} cores, Python {m['python']}, numba {m['numba']}, "
                               f"1-minute load average {m['loadavg_1min']:.2f} at the start, "
                               f"{m['loadavg_1min_end']:.2f} at the end).\n")  # fmt: skip


def stack_chunks(res: dict[str, Any]) -> str:
    """A cold run with :mod:`wisardq.loop.roomy_stack` on and off (``benchmarks/stack_chunks.py``)."""
    lines = [f"| `{res['run']}`, empty numba cache | roomy stack on | off (`WISARDQ_ROOMY_STACK=0`) |", "|---|---|---|"]
    for key, label in (("wall_s", "wall seconds"), ("user_s", "user CPU seconds, with the compile-ahead child"),
                       ("sys_s", "system CPU seconds, with the child"),
                       ("chunk_maps", "16 KiB anonymous mmaps (strace -f), with the child")):  # fmt: skip
        cell = _count if key == "chunk_maps" else _stat
        lines.append(f"| {label} | {cell(res['on'][key])} | {cell(res['off'][key])} |")
    m = res["machine"]
    return "\n".join(lines) + (f"\n\nMedians (min-max) of {res['on']['wall_s']['repeats']} repeats, on and off "
                               f"alternating; run on {res['date']} by `{res['command']}` ({m['cores']} cores, "
                               f"Python {m['python']}, numba {m['numba']}).\n")  # fmt: skip


def speed_paragraph(res: dict[str, Any]) -> str:
    """README's speed paragraph: every number in it is a value of the raw JSON (tested)."""
    fig, b, r, m = res["figures"], res["budget"], res.get("ratios", {}), res["machine"]
    big = b["big_batch"]
    parts = [f"On this {m['cores']}-core machine (`{res.get('command', 'wisardq bench')}`, raw JSON and table in "
             f"[docs/bench/](docs/bench/bench.md)), one robot runs the whole self-learning loop at "
             f"{fmt(fig['single_cycles_per_s']['median'])} cycles/s"]  # fmt: skip
    if "single_vs_irsim" in r and "single_vs_irsimx" in r:
        parts[-1] += (f" ({ratio(r['single_vs_irsim'])} IR-SIM's and {ratio(r['single_vs_irsimx'])} irsim-x's "
                      "physics steps on the same task)")  # fmt: skip
    for size, key in ((b["batch"], "batch_robot_cycles_per_s"), (big, f"batch_{big}_robot_cycles_per_s")):
        if key in fig:
            text = f"a batch of {size:,} robots at {fmt(fig[key]['median'])} robot-cycles/s"
            rk = f"batch{size}_vs_irsimx_batch{size}"
            if rk in r:
                text += f" ({ratio(r[rk])} irsim-x's batch"
                if f"{rk}_1thread" in r:
                    text += f"; {ratio(r[rk + '_1thread'])} with one thread each"
                text += ")"
            parts.append(text)
    if "cycles_per_s_10000_segments" in fig:
        parts.append(f"{fmt(fig['cycles_per_s_10000_segments']['median'])} cycles/s in a world of "
                     f"{res['segments_10000_world']:,} segments")  # fmt: skip
    parts.append(f"one AutoWiSARD learn step takes {fmt(fig['autowisard_step_us']['median'])} µs in the compiled loop")
    text = "; ".join(parts) + "."
    if any(k.endswith("_1thread") for k in r):
        text += (" With two threads each the ratio also measures how the other sessions' load hits each side's "
                 "OpenMP threads; one thread each is the steadier pair.")  # fmt: skip
    if "warm_start_s" in fig and "cold_start_s" in fig:
        text += (f" A `wisardq run` process takes {fmt(fig['warm_start_s']['median'])} s with a warm numba cache "
                 f"and {fmt(fig['cold_start_s']['median'])} s with an empty one.")  # fmt: skip
    text += (f" The machine was shared (load average {fmt(m['loadavg_1min'])}-{fmt(m['loadavg_1min_end'])}); "
             "[docs/benchmarks.md](docs/benchmarks.md) has the table, the profile and the scaling.")  # fmt: skip
    return _wrap(text) + "\n"


def _wrap(text: str, width: int = 100) -> str:
    lines, line = [], ""
    for word in text.split(" "):
        if line and len(line) + 1 + len(word) > width:
            lines.append(line)
            line = word
        else:
            line = f"{line} {word}" if line else word
    return "\n".join([*lines, line])


# ------------------------------------------------------------------------------------------ files


def read_json(path: Path, writer: str = "wisardq bench --json --out") -> dict[str, Any]:
    """A raw JSON file, or a :class:`UsageError` that names it (and the ``writer`` command that makes it)."""
    try:
        data = json.loads(path.read_text())
    except FileNotFoundError:
        raise UsageError(f"{path}: no such file (write it with: {writer} {path.parent}/)") from None
    except (OSError, ValueError) as e:
        raise UsageError(f"{path}: not a readable JSON file ({e})") from None
    if not isinstance(data, dict):
        raise UsageError(f"{path}: expected a JSON object, got {type(data).__name__}")
    return data


def write_run(res: dict[str, Any], out: Path) -> list[Path]:
    """Write ``bench.json`` and ``bench.md`` into ``out``; a run already there moves to ``history/``.

    Nothing is overwritten: the history name is the old run's date, with a counter if it is taken.
    """
    from wisardq.files import atomic

    out.mkdir(parents=True, exist_ok=True)
    old = out / RAW
    if old.exists():
        stamp = str(read_json(old).get("date", "undated")).replace(":", "")
        hist = out / HISTORY
        hist.mkdir(exist_ok=True)
        base, k = stamp, 1
        while (hist / f"{base}.json").exists():
            k += 1
            base = f"{stamp}-{k}"
        shutil.move(str(old), hist / f"{base}.json")
        if (out / TABLE).exists():
            shutil.move(str(out / TABLE), hist / f"{base}.md")
    atomic.write_text(out / RAW, json.dumps(res, indent=1) + "\n")
    atomic.write_text(out / TABLE, f"# wisardq bench\n\n{table(res)}\n## Where a batch cycle goes\n\n{profile(res)}\n"
                                   f"## Where a warm start goes\n\n{startup(res)}")  # fmt: skip
    return [out / RAW, out / TABLE]


def perf_table(folder: Path) -> str:
    """The perf profile's table (``benchmarks/perf_profile.py`` writes it beside its raw JSON)."""
    path = folder / PERF
    try:
        return path.read_text()
    except FileNotFoundError:
        raise UsageError(f"{path}: no such file (write it with: python benchmarks/perf_profile.py --out {folder})"
                         ) from None  # fmt: skip
    except OSError as e:
        raise UsageError(f"{path}: cannot read ({e.strerror})") from None


def sections(folder: Path) -> dict[str, Callable[[], str]]:
    """Every section name and how to draw it from the raw JSON in ``folder``."""

    def bench() -> dict[str, Any]:
        return read_json(folder / RAW)

    def scale(part: str) -> Callable[[], str]:
        def draw() -> str:
            return str(getattr(scale_report, part)(read_json(folder / SCALE, "python benchmarks/bench_scale.py --out")))

        return draw

    return {
        "speed": lambda: speed_paragraph(bench()),
        "table": lambda: table(bench()),
        "profile": lambda: profile(bench()),
        "startup": lambda: startup(bench()),
        "scale-world": scale("world_table"),
        "scale-robots": scale("robots_table"),
        "scale-ray": scale("ray_estimate"),
        "perf": lambda: perf_table(folder),
        "wheel-start": lambda: wheel_start(read_json(folder / WHEEL_START, WHEEL_START_WRITER)),
        "stack-chunks": lambda: stack_chunks(read_json(folder / STACK_CHUNKS, STACK_CHUNKS_WRITER)),
    }


def render(text: str, draw: dict[str, Callable[[], str]], source: str = "<text>") -> str:
    """``text`` with every bench section redrawn; a bench section name that is not known is an error."""
    for name in marked(text):
        if name not in draw:
            raise UsageError(f"{source}: unknown generated section {name!r} (expected one of {', '.join(draw)})")
        text = docsection.replace(text, PREFIX + name, draw[name](), COMMAND, source)
    return text


def marked(text: str) -> dict[str, str]:
    """The bodies of the bench sections of ``text``, by name (without the prefix)."""
    return {n[len(PREFIX) :]: body for n, body in docsection.sections(text).items() if n.startswith(PREFIX)}


def render_files(folder: Path, files: list[Path]) -> list[Path]:
    """Rewrite the marked sections of ``files`` from the raw JSON in ``folder``; the files that changed.

    Every file is rendered before any is written, so a bad section or a missing JSON changes nothing.
    """
    from wisardq.files import atomic

    draw = sections(folder)
    new = {}
    for f in files:
        try:
            text = f.read_text()
        except OSError as e:
            raise UsageError(f"{f}: cannot read ({e.strerror})") from None
        if not marked(text):
            raise UsageError(f"{f}: no generated section (expected '<!-- generated:{PREFIX}NAME ...-->' ... "
                             f"'<!-- /generated:{PREFIX}NAME -->')")  # fmt: skip
        new[f] = (text, render(text, draw, str(f)))
    changed = []
    for f, (old_text, new_text) in new.items():
        if new_text != old_text:
            atomic.write_text(f, new_text)
            changed.append(f)
    return changed
