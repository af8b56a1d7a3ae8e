"""``wisardq sweep report TABLE``: heat maps and ``SWEEP.md`` from a sweep table.

Runs are grouped by setting (the values of the parameter columns) within each world (and robot, for a table
of several robots: ``WORLD-ROBOT``); every group's
seeds give a mean and a standard deviation (sample, ddof=1) of the states invented and of the hit
rate, and - when the table has them - of the forward share, the coverage, the model's bytes and the
robot-cycles per second (a job's wall clock, so a timing, not a result of the run). Heat maps put one
parameter across (``x``), one down (``y``) and, when more parameters were swept, one panel per
combination of the others (up to :data:`MAX_PANELS`; beyond, they are averaged).

Best settings: the fewest hits (lowest mean hit rate). With targets (``--target env1=17``), the
settings whose mean state count is within ``tolerance`` of the target, and of those the fewest hits.
"""

from __future__ import annotations

import itertools
from collections import defaultdict
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from wisardq.errors import UsageError
from wisardq.files import manifest, target_lock
from wisardq.files.disk import cannot_write
from wisardq.knowledge import write_atomic
from wisardq.sweep.spec import PARAMS
from wisardq.sweep.table import read_table

MAX_PANELS = 8
PANELS_PER_ROW = 3
MAX_LISTED = 25
DPI = 110
# further figures of a run shown in SWEEP.md when the table has their column: (column, heading, format of a value)
FIGURES: tuple[tuple[str, str, str], ...] = (
    ("forward_share", "forward share", "{:.1%}"),
    ("coverage", "coverage", "{:.1%}"),
    ("model_bytes", "model bytes", "{:,.0f}"),
    ("robot_cycles_per_s", "robot-cycles/s (wall clock)", "{:,.0f}"),
)


@dataclass
class Group:
    """The runs of one setting in one world."""

    setting: tuple[Any, ...]  # values of the swept parameters, in column order
    states: np.ndarray
    hit_rate: np.ndarray
    hits: np.ndarray
    window: str = ""  # "W_min..W_max of N" in RAM counts, when the table has them
    figures: dict[str, np.ndarray] = field(default_factory=dict)  # FIGURES columns the table has, per seed

    @property
    def n(self) -> int:
        return int(self.states.size)

    @staticmethod
    def _sd(a: np.ndarray) -> float:
        return float(a.std(ddof=1)) if a.size > 1 else 0.0

    @property
    def states_mean(self) -> float:
        return float(self.states.mean())

    @property
    def states_sd(self) -> float:
        return self._sd(self.states)

    @property
    def hit_mean(self) -> float:
        return float(self.hit_rate.mean())

    @property
    def hit_sd(self) -> float:
        return self._sd(self.hit_rate)

    def mean(self, column: str) -> float:
        """Mean over the seeds of a FIGURES column."""
        return float(self.figures[column].mean())

    def sd(self, column: str) -> float:
        return self._sd(self.figures[column])


def _fmt(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:g}"
    return "null" if v is None else str(v)


def _label(names: Sequence[str], values: Sequence[Any]) -> str:
    return ", ".join(f"{n}={_fmt(v)}" for n, v in zip(names, values, strict=True)) or "(the one setting)"


def _sort_key(v: Any) -> tuple[int, Any]:
    return (0, v) if v is not None else (1, 0)


def _arrays(v: list[tuple[float, float, float]]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    a = np.array(v, dtype=np.float64).reshape(-1, 3)
    return a[:, 0], a[:, 1], a[:, 2]


def _figures(columns: list[str], per_seed: list[list[float]]) -> dict[str, np.ndarray]:
    a = np.array(per_seed, dtype=np.float64).reshape(-1, len(columns))
    return {c: a[:, i] for i, c in enumerate(columns)}


def load_groups(path: Path) -> tuple[dict[str, Any], list[str], dict[str, list[Group]]]:
    """(table facts, swept parameter names, world -> groups) from a sweep table (world-robot -> groups when the
    table holds several robots)."""
    t = read_table(path)
    need = {"world", "seed", "states", "hit_rate", "hits", "run_id"}
    missing = need - set(t.column_names)
    if missing:
        raise UsageError(f"{path}: not a sweep table (no column {', '.join(sorted(missing))})")
    if t.num_rows == 0:
        raise UsageError(f"{path}: the sweep table has no rows yet")
    cols = t.to_pydict()
    params = [c for c in t.column_names if c in PARAMS]
    swept = [p for p in params if len({repr(v) for v in cols[p]}) > 1]
    facts = {
        "rows": t.num_rows,
        "robot": sorted(set(cols.get("robot", ["?"]))),
        "cycles": sorted(set(cols.get("cycles", [0]))),
        "preset": sorted(set(cols.get("preset", ["?"]))),
        "fixed": {p: cols[p][0] for p in params if p not in swept},
        "values": {p: sorted(set(cols[p]), key=_sort_key) for p in swept},
        "columns": list(t.column_names),
    }
    acc: dict[str, dict[tuple[Any, ...], list[tuple[float, float, float]]]] = defaultdict(lambda: defaultdict(list))
    windows: dict[tuple[Any, ...], str] = {}
    has_window = {"rams", "w_min_count", "w_max_count"} <= set(t.column_names)
    shown = [c for c, _, _ in FIGURES if c in t.column_names]
    extra: dict[str, dict[tuple[Any, ...], list[list[float]]]] = defaultdict(lambda: defaultdict(list))
    # a table of several robots (a spec's robots: axis) is grouped by world and robot: WORLD-ROBOT
    by_robot = len(facts["robot"]) > 1
    for i in range(t.num_rows):
        key = tuple(cols[p][i] for p in swept)
        place = f"{cols['world'][i]}-{cols['robot'][i]}" if by_robot else cols["world"][i]
        acc[place][key].append((cols["states"][i], cols["hit_rate"][i], cols["hits"][i]))
        extra[place][key].append([float(cols[c][i]) for c in shown])
        if has_window:
            windows[key] = f"{cols['w_min_count'][i]}..{cols['w_max_count'][i]} of {cols['rams'][i]}"
    groups = {
        w: [
            Group(k, *_arrays(v), window=windows.get(k, ""), figures=_figures(shown, extra[w][k]))
            for k, v in sorted(by.items(), key=lambda kv: [_sort_key(x) for x in kv[0]])
        ]
        for w, by in acc.items()
    }
    return facts, swept, groups


def best(groups: list[Group], target: float | None, tolerance: float) -> tuple[list[Group], Group]:
    """(settings meeting the target - all when no target - by hit rate, and the best of them or the closest)."""
    ranked = sorted(groups, key=lambda g: (g.hit_mean, g.states_mean))
    if target is None:
        return ranked, ranked[0]
    ok = [g for g in ranked if abs(g.states_mean - target) <= tolerance + 1e-12]
    if ok:
        return ok, ok[0]
    return [], min(groups, key=lambda g: (abs(g.states_mean - target), g.hit_mean))


def heatmaps(
    out: Path, world: str, swept: list[str], groups: list[Group], values: dict[str, list[Any]], x: str, y: str | None
) -> Path:
    """One figure per world: states (top) and hit rate (bottom), a panel per combination of other parameters."""
    others = [p for p in swept if p not in (x, y)]
    facets: list[tuple[Any, ...]] = list(itertools.product(*(values[p] for p in others)))
    averaged = len(facets) > MAX_PANELS
    if averaged:
        facets = [()]
    xs = values[x]
    ys = values[y] if y else [None]
    ix, iy = swept.index(x), swept.index(y) if y else -1
    io = [swept.index(p) for p in others]
    cells: dict[tuple[Any, ...], dict[tuple[Any, Any], list[Group]]] = defaultdict(lambda: defaultdict(list))
    for g in groups:
        facet = () if averaged else tuple(g.setting[i] for i in io)
        cells[facet][(g.setting[ix], g.setting[iy] if y else None)].append(g)
    ncol = min(len(facets), PANELS_PER_ROW)
    block = -(-len(facets) // ncol)  # rows of panels per metric: states first, then hit rate
    # one colour scale per metric over all panels, so that panels compare at a glance
    scale = {
        "states": (min(g.states_mean for g in groups), max(g.states_mean for g in groups)),
        "hit": (min(g.hit_mean for g in groups), max(g.hit_mean for g in groups)),
    }
    fig = Figure(figsize=(1.2 + max(3.2, 0.9 * len(xs)) * ncol, 2 * block * (1.4 + max(2.2, 0.55 * len(ys)))))
    axes = fig.subplots(2 * block, ncol, squeeze=False)
    for r, k in itertools.product(range(2), range(len(facets), block * ncol)):  # empty slots of the last row
        axes[r * block + k // ncol][k % ncol].set_visible(False)
    for c, facet in enumerate(facets):
        for r, (metric, name, cmap, fmt) in enumerate(
            (("states", "states", "viridis", "{:.1f}\n±{:.1f}"), ("hit", "hit rate", "magma_r", "{:.1%}\n±{:.1%}"))
        ):
            mean = np.full((len(ys), len(xs)), np.nan)
            sd = np.full((len(ys), len(xs)), np.nan)
            for (vx, vy), gs in cells[facet].items():
                a = np.concatenate([g.states if metric == "states" else g.hit_rate for g in gs])
                j, i = ys.index(vy), xs.index(vx)
                mean[j, i] = a.mean()
                sd[j, i] = a.std(ddof=1) if a.size > 1 else 0.0
            ax = axes[r * block + c // ncol][c % ncol]
            lo, hi = scale[metric] if not averaged else (np.nanmin(mean), np.nanmax(mean))
            im = ax.imshow(np.ma.masked_invalid(mean), cmap=cmap, aspect="auto", origin="lower", vmin=lo, vmax=hi)
            fig.colorbar(im, ax=ax, fraction=0.046, pad=0.04, label=f"mean {name}")
            mid = (lo + hi) / 2
            for j, i in itertools.product(range(len(ys)), range(len(xs))):
                if np.isfinite(mean[j, i]):
                    dark = (mean[j, i] < mid) == (cmap == "viridis")
                    ax.text(i, j, fmt.format(mean[j, i], sd[j, i]), ha="center", va="center", fontsize=7,
                            color="white" if dark else "black")  # fmt: skip
                else:
                    ax.text(i, j, "-", ha="center", va="center", fontsize=8, color="0.5")
            ax.set_xticks(range(len(xs)), [_fmt(v) for v in xs], fontsize=8)
            ax.set_yticks(range(len(ys)), [_fmt(v) for v in ys] if y else [""], fontsize=8)
            ax.set_xlabel(x)
            if y:
                ax.set_ylabel(y)
            title = _label(others, facet) if facet else ("mean over " + ", ".join(others) if averaged else "")
            ax.set_title(f"{name}: {world}" + (f"\n{title}" if title else ""), fontsize=9)
    fig.suptitle(f"{world}: mean ± sd over seeds", fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 0.98))
    path = out / f"heatmap-{world}.png"
    fig.savefig(path, dpi=DPI)
    return path


def _row(names: list[str], g: Group) -> str:
    vals = " | ".join(_fmt(v) for v in g.setting)
    lead = f"| {vals} " if names else "| (one setting) "
    if g.window:
        lead += f"| {g.window} "
    figs = "".join(f"| {fmt.format(g.mean(c))} ± {fmt.format(g.sd(c))} " for c, _, fmt in FIGURES if c in g.figures)
    return (
        f"{lead}| {g.states_mean:.2f} ± {g.states_sd:.2f} | {g.hit_mean:.2%} ± {g.hit_sd:.2%} "
        f"{figs}| {g.hits.mean():.1f} | {g.n} |"
    )


def claim_report_folder(out: Path, names: list[str]) -> None:
    """Make ``out`` and list ``names`` in its manifest; refuse a link or files there that wisardq did not write."""
    target_lock.refuse_link(out, f"--out {out}")
    if out.is_dir():  # a report written before is replaced; a file of the user's own never is
        manifest.check_claim(out, names, overwrite=True, what=f"--out {out}")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise cannot_write(e, f"--out {out}") from None
    manifest.record(out, names)


def report(
    table: Path,
    out: Path,
    *,
    x: str | None = None,
    y: str | None = None,
    targets: dict[str, float] | None = None,
    tolerance: float = 1.0,
) -> Path:
    """Write heat maps and SWEEP.md for ``table`` into ``out``; returns the path of SWEEP.md."""
    facts, swept, groups = load_groups(table)
    targets = targets or {}
    for w in targets:
        if w not in groups:
            raise UsageError(f"--target {w}: no such world in {table} (worlds: {', '.join(groups)})")
    for flag, p in (("--x", x), ("--y", y)):
        if p is not None and p not in swept:
            raise UsageError(f"{flag} {p}: not a swept parameter of {table} (swept: {', '.join(swept) or 'none'})")
    if x is not None and x == y:
        raise UsageError("--x and --y must differ")
    rest = [p for p in swept if p not in (x, y)]
    x = x or (rest.pop(0) if rest else None)
    if y is None and rest and x is not None:
        y = rest.pop(0)
    claim_report_folder(out, ["SWEEP.md", *(f"heatmap-{w}.png" for w in groups)])

    lines = [f"# Sweep report: {table}", ""]
    lines += [
        f"{facts['rows']} runs; robot {', '.join(facts['robot'])}, preset {', '.join(facts['preset'])}, "
        f"cycles {', '.join(map(str, facts['cycles']))}; worlds {', '.join(groups)}.",
        "",
    ]
    if swept:
        lines += ["Swept: " + "; ".join(f"`{p}` ∈ {{{', '.join(map(_fmt, facts['values'][p]))}}}" for p in swept)]
    if facts["fixed"]:
        lines += ["Fixed: " + ", ".join(f"`{p}` = {_fmt(v)}" for p, v in facts["fixed"].items())]
    lines += [
        "",
        "Each figure is the mean ± the standard deviation over the seeds of a setting (sample sd). "
        "The window column is the learning window as the kernel applies it, W_min..W_max RAMs of N; "
        "settings with the same window (and the same other values) run identically.",
        "",
    ]
    if "model_bytes" in facts["columns"]:
        lines += ["Model bytes: the state maker's memory plus the Q-table rows of the states it made, at the "
                  "end of the run. Robot-cycles/s: a batch's robot-cycles over its wall time (one value per "
                  "batch, on a machine shared with other work), a timing, not a figure of the run.", ""]  # fmt: skip
    header = "| " + " | ".join(f"`{p}`" for p in swept) + " | states | hit rate | hits | seeds |" if swept else (
        "| setting | states | hit rate | hits | seeds |")  # fmt: skip
    window = any(g.window for gs in groups.values() for g in gs)
    if window:
        header = header.replace(" | states |", " | window (RAMs) | states |", 1)
    shown = [(c, h) for c, h, _ in FIGURES if all(c in g.figures for gs in groups.values() for g in gs)]
    if shown:
        header = header.replace(" | hits |", "".join(f" | {h}" for _, h in shown) + " | hits |", 1)
    rule = "|" + "---|" * (max(len(swept), 1) + 4 + window + len(shown))
    for world, gs in groups.items():
        target = targets.get(world)
        ok, top = best(gs, target, tolerance)
        lines += [f"## {world}", ""]
        if x is not None:
            fig = heatmaps(out, world, swept, gs, facts["values"], x, y)
            lines += [f"![{world}]({fig.name})", ""]
        low = best(gs, None, 0)[1]
        lines += [
            f"**Fewest hits:** {_label(swept, low.setting)} "
            f"({low.hit_mean:.2%} hit rate, {low.states_mean:.2f} states).",
            "",
        ]
        if target is not None:
            if ok:
                lines += [
                    f"**Best at the target of {target:g} states (±{tolerance:g}):** {_label(swept, top.setting)} — "
                    f"{top.states_mean:.2f} ± {top.states_sd:.2f} states, {top.hit_mean:.2%} ± {top.hit_sd:.2%} "
                    f"hit rate over {top.n} seeds ({len(ok)} of {len(gs)} settings meet the target)."
                ]
            else:
                lines += [
                    f"**No setting reaches {target:g} ± {tolerance:g} states;** the closest is "
                    f"{_label(swept, top.setting)} with {top.states_mean:.2f} states, {top.hit_mean:.2%} hit rate."
                ]
        listed = ok if target is not None and ok else sorted(gs, key=lambda g: (g.hit_mean, g.states_mean))
        title = (
            "Settings at the target, fewest hits first" if target is not None and ok else "Settings, fewest hits first"
        )
        more = f" (the first {MAX_LISTED} of {len(listed)})" if len(listed) > MAX_LISTED else ""
        lines += ["", f"{title}{more}:", "", header, rule]
        lines += [_row(swept, g) for g in listed[:MAX_LISTED]]
        lines += [""]
    if len(groups) > 1 and swept:
        lines += _across(groups, swept, targets, tolerance)
    md = out / "SWEEP.md"
    write_atomic(md, "\n".join(lines).rstrip() + "\n")
    return md


def _across(groups: dict[str, list[Group]], swept: list[str], targets: dict[str, float], tol: float) -> list[str]:
    """Settings ranked by their mean hit rate over all worlds (those meeting every target, when given)."""
    by: dict[tuple[Any, ...], dict[str, Group]] = defaultdict(dict)
    for w, gs in groups.items():
        for g in gs:
            by[g.setting][w] = g
    complete = {k: v for k, v in by.items() if len(v) == len(groups)}
    if targets:
        complete = {
            k: v for k, v in complete.items()
            if all(abs(v[w].states_mean - t) <= tol + 1e-12 for w, t in targets.items())
        }  # fmt: skip
    lines = ["## Across worlds", ""]
    if not complete:
        return [*lines, "No setting meets every target in every world.", ""]
    ranked = sorted(complete.items(), key=lambda kv: float(np.mean([g.hit_mean for g in kv[1].values()])))
    k, v = ranked[0]
    rate = float(np.mean([g.hit_mean for g in v.values()]))
    cond = " among those meeting every target" if targets else ""
    lines += [f"**Fewest hits over all worlds{cond}:** {_label(swept, k)} (mean hit rate {rate:.2%}).", ""]
    return lines


__all__ = ["Group", "best", "heatmaps", "load_groups", "report"]
