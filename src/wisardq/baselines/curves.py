"""Learning curves of presets: hit rate and forward share per block of cycles, over many seeds.

``wisardq compare --presets paper-sim,nav --cycles N`` runs every preset (with any ``--set``
settings) for N cycles on every seed, all seeds of a preset in one compiled call
(:func:`wisardq.loop.session.simulate_batch`), and cuts each run into consecutive blocks of ``block``
cycles (the last one shorter when ``block`` does not divide N). Each preset runs on its own paper robot,
or on the robot ``--robot`` names (a robot file too), with the agent and body ``wisardq run --robot R
--preset P --set ...`` gives it (:func:`plan`). Per block and seed:

- **hit rate**: blocked forward moves per cycle of the block;
- **forward share**: cycles of the block that were a free forward move (as in metrics.json).

Over seeds, per block: the mean and a band holding the middle 95 % of seeds (the 2.5 % and 97.5 %
quantiles, numpy's linear rule). The raw per-seed figures go to JSON and CSV next to the figure.
"""

from __future__ import annotations

import csv
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from wisardq.baselines.episode import robot_record
from wisardq.config.presets import FILE_ROBOT, PRESETS, AgentConfig
from wisardq.config.settings import Setting
from wisardq.errors import UsageError
from wisardq.loop.session import DEFAULT_WORLD, resolve_world, simulate_batch
from wisardq.output.single_run import RunRequest, resolve_settings, robot_kind
from wisardq.robot import FORWARD
from wisardq.sim.robot_file import RobotDef, load_robot
from wisardq.sim.world import World

BAND = (2.5, 97.5)  # percent: the band holds the middle 95 % of seeds
FIGURES = (("hit_rate", "hit rate"), ("forward_share", "forward share"))
SECTION = "learning-curves"  # its generated section in --out (wisardq.output.docsection)


@dataclass
class Curves:
    """One preset in one world: per-seed block figures, (seeds, blocks) arrays."""

    preset: str
    robot: str
    world: str
    cycles: int
    blocks: list[tuple[int, int]]  # (first cycle, last cycle), 1-based inclusive
    seeds: list[int]
    hit_rate: np.ndarray
    forward_share: np.ndarray
    states: list[int] = field(default_factory=list)  # states at the end, per seed
    robot_file: dict[str, Any] | None = None  # a robot file's record (episode.robot_record); None: a paper robot

    def stats(self, name: str) -> dict[str, list[float]]:
        v = getattr(self, name)
        return {
            "mean": v.mean(axis=0).tolist(),
            "lo": np.percentile(v, BAND[0], axis=0).tolist(),
            "hi": np.percentile(v, BAND[1], axis=0).tolist(),
        }

    def whole(self, name: str) -> np.ndarray:
        """The figure over the whole run per seed (cycle-weighted over blocks)."""
        sizes = np.array([b - a + 1 for a, b in self.blocks], dtype=float)
        return (getattr(self, name) * sizes).sum(axis=1) / sizes.sum()

    @property
    def label(self) -> str:
        return f"{self.preset} ({self.world})"


def blocks_of(cycles: int, block: int) -> list[tuple[int, int]]:
    return [(a + 1, min(a + block, cycles)) for a in range(0, cycles, block)]


def block_figures(
    actions: np.ndarray, hits: np.ndarray, blocks: list[tuple[int, int]]
) -> tuple[np.ndarray, np.ndarray]:
    """(hit rate, forward share) of each block of one run."""
    forward_ok = (actions == FORWARD) & ~hits
    hr = np.array([hits[a - 1 : b].mean() for a, b in blocks])
    fs = np.array([forward_ok[a - 1 : b].mean() for a, b in blocks])
    return hr, fs


@dataclass(frozen=True)
class Plan:
    """One preset in one world on one robot: the agent and the body parameters ``wisardq run`` gives it."""

    preset: str
    world: World
    robot: RobotDef
    config: AgentConfig
    robot_params: dict[str, Any]


def plan(presets: list[str], worlds: list[str] | None, robot: str | None, settings: list[str] | None,
         reward: str | None) -> tuple[list[Plan], Setting]:  # fmt: skip
    """Every preset in every world (default: the robot's default world) on ``robot`` (a built-in robot's name or a
    robot file; None: each preset's paper robot), resolved by :func:`wisardq.output.single_run.resolve_settings`
    as ``wisardq run --robot R --preset P --set ... --reward ...`` resolves it: a robot file on the general sensor
    model gets the preset's agent on its pattern and refuses ``robot.*`` keys. Returns the plans and the settings.

    :raises UsageError: a preset that cannot run the robot, a refused setting or an unknown world, before any work.
    """
    out: list[Plan] = []
    setting: Setting = {}
    loaded: dict[str, RobotDef] = {}
    for name in presets:
        text = robot or PRESETS[name].robot
        if text == FILE_ROBOT:
            raise UsageError(f"preset {name!r} is for robot files on the general sensor model: name one with --robot "
                             "(e.g. --robot sonar13-fine)")  # fmt: skip
        if text not in loaded:
            loaded[text] = load_robot(text)
        robot_def = loaded[text]
        for wname in worlds or [DEFAULT_WORLD[robot_kind(robot_def)]]:
            world = resolve_world(wname)
            request = RunRequest(world=wname, robot=text, preset=name, settings=tuple(settings or ()), reward=reward)
            _, setting, config, params = resolve_settings(request, world, robot_def)
            assert config is not None  # a fresh run (no knowledge file) always has its configuration
            out.append(Plan(name, world, robot_def, config, params))
    return out, setting


def run_presets(plans: list[Plan], seeds: list[int], cycles: int, block: int) -> list[Curves]:
    """Every plan (:func:`plan`) for every seed."""
    out = []
    blocks = blocks_of(cycles, block)
    for p in plans:
        runs = simulate_batch(p.world, robot_kind(p.robot), cycles, seeds, preset_name=p.preset, config=p.config,
                              robot_params=p.robot_params, robot_def=p.robot)  # fmt: skip
        figs = [block_figures(r.trace.actions, r.trace.hits, blocks) for r in runs]
        d = p.robot
        out.append(Curves(
            preset=p.preset, robot=d.name, world=p.world.name, cycles=cycles, blocks=blocks, seeds=list(seeds),
            hit_rate=np.array([h for h, _ in figs]), forward_share=np.array([f for _, f in figs]),
            states=[int(r.agent.n_states) for r in runs],
            robot_file=None if d.paper else robot_record(d),
        ))  # fmt: skip
    return out


# -- output ---------------------------------------------------------------------------------------------
def _cell(mean: float, lo: float, hi: float) -> str:
    return f"{mean:.3f} [{lo:.3f}, {hi:.3f}]"


def _stat(v: np.ndarray) -> str:
    return _cell(float(v.mean()), float(np.percentile(v, BAND[0])), float(np.percentile(v, BAND[1])))


def markdown(curves: list[Curves], command: str, setting: Setting, plot: str | None, raw: list[str]) -> str:
    """The body of the learning-curves section (:data:`SECTION`; wisardq.output.docsection adds the marks)."""
    c0 = curves[0]
    seeds = c0.seeds
    changed = ", ".join(f"`{k}={v}`" for k, v in setting.items()) if setting else "none"
    lines = [
        "## Learning curves of the presets",
        "",
        f"Generated by `{command}`: every preset learns online from nothing for {c0.cycles} cycles, seeds "
        f"{seeds[0]}..{seeds[-1]} ({len(seeds)} runs per preset), from the world's start pose; settings changed: "
        f"{changed}. Each run is cut into blocks of {c0.blocks[0][1]} cycles. A cell is the mean over seeds and, in "
        f"brackets, the band that holds the middle 95 % of seeds (the {BAND[0]} % and {BAND[1]} % quantiles). "
        "**Hit rate**: blocked forward moves per cycle (lower is better); **forward share**: cycles that were a "
        "free forward move (higher is better). See `wisardq.baselines.curves` for the rules.",
        "",
        "Options: `--presets P,Q` (any of: " + ", ".join(f"`{n}`" for n in PRESETS) + "), `--cycles N` (default "
        "2000), `--block B` (cycles per block; default N/20), `--seeds S` and `--seed FIRST`, `--worlds W,V` (default: "
        "each preset's robot's default world), `--set KEY=VALUE` (applied to every preset; the keys of `wisardq run "
        "--set` and sweep specs, docs/sweeps.md). Only this section is rewritten; `wisardq compare` without "
        "`--presets` rewrites the baselines above and keeps it.",
        "",
        *robot_files_text(curves),
        "| preset | robot | world | hit rate, first block | hit rate, last block | hit rate, whole run "
        "| forward share, first block | forward share, last block | forward share, whole run | states at the end |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for c in curves:
        st = np.asarray(c.states, dtype=float)
        lines.append(
            f"| {c.preset} | {c.robot} | {c.world} | {_stat(c.hit_rate[:, 0])} | {_stat(c.hit_rate[:, -1])} | "
            f"{_stat(c.whole('hit_rate'))} | {_stat(c.forward_share[:, 0])} | {_stat(c.forward_share[:, -1])} | "
            f"{_stat(c.whole('forward_share'))} | {st.mean():.1f} [{np.percentile(st, BAND[0]):.1f}, "
            f"{np.percentile(st, BAND[1]):.1f}] |"
        )
    lines += ["", "Per block:", ""]
    head = "| cycles | " + " | ".join(f"{c.label}: {label}" for c in curves for _, label in FIGURES) + " |"
    lines += [head, "|---|" + "---|" * (len(curves) * len(FIGURES))]
    stats = [{k: c.stats(k) for k, _ in FIGURES} for c in curves]
    for i, (a, b) in enumerate(c0.blocks):
        cells = [_cell(s[k]["mean"][i], s[k]["lo"][i], s[k]["hi"][i]) for s in stats for k, _ in FIGURES]
        lines.append(f"| {a}-{b} | " + " | ".join(cells) + " |")
    lines.append("")
    if plot:
        lines += [f"![learning curves]({plot})", ""]
    if raw:
        lines += ["Raw figures (every seed and block): " + ", ".join(f"[{Path(r).name}]({r})" for r in raw) + "."]
    return "\n".join(lines) + "\n"


def robot_files_text(curves: list[Curves]) -> list[str]:
    """A paragraph (and its blank line) naming the robot files the presets ran on; none for the paper robots."""
    files = list({c.robot_file["digest"]: c.robot_file for c in curves if c.robot_file is not None}.values())
    if not files:
        return []
    lines = []
    for f in files:
        how = ("on the general sensor model: the preset's agent reads the file's pattern, its AutoWiSARD sized to the "
               "pattern bits, and `robot.*` keys are refused (change the file instead)" if f["encoding"] not in
               ("table1", "table4") else f"the file's body under the preset's, with the preset's "
               f"{f['encoding'].replace('table', 'Table ')} encoder")  # fmt: skip
        lines += [f"Robot `{f['name']}` ({f['pattern_bits']} pattern bits, {f['digest']}; the command line names its "
                  f"file): every preset runs it as `wisardq run --robot FILE --preset P --set ...` does, {how}.", ""]
    return lines


def as_dict(curves: list[Curves], command: str, setting: Setting) -> dict[str, Any]:
    return {
        "command": command,
        "settings": dict(setting),
        "band_percentiles": list(BAND),
        "curves": [
            {
                "preset": c.preset,
                "robot": c.robot,
                "world": c.world,
                "cycles": c.cycles,
                "seeds": c.seeds,
                "blocks": [list(b) for b in c.blocks],
                "states": c.states,
                **({"robot_file": c.robot_file} if c.robot_file is not None else {}),
                **{k: {**c.stats(k), "per_seed": getattr(c, k).tolist()} for k, _ in FIGURES},
            }
            for c in curves
        ],
    }


def write_raw(json_path: Path, csv_path: Path, curves: list[Curves], command: str, setting: Setting) -> None:
    from wisardq.files import atomic

    atomic.write_text(json_path, json.dumps(as_dict(curves, command, setting), indent=1) + "\n")
    with atomic.atomic_output(csv_path) as tmp, open(tmp, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["preset", "robot", "world", "seed", "first_cycle", "last_cycle", "hit_rate", "forward_share"])
        for c in curves:
            for s, seed in enumerate(c.seeds):
                for i, (a, b) in enumerate(c.blocks):
                    w.writerow([c.preset, c.robot, c.world, seed, a, b, f"{c.hit_rate[s, i]:.6g}",
                                f"{c.forward_share[s, i]:.6g}"])  # fmt: skip


def plot(path: Path, curves: list[Curves], title: str) -> None:
    from wisardq.output import plots

    x = [b for _, b in curves[0].blocks]
    panels = []
    for key, label in FIGURES:
        series = []
        for c in curves:
            s = c.stats(key)
            series.append((c.label, np.array(s["mean"]), np.array(s["lo"]), np.array(s["hi"])))
        panels.append((f"{label} per block", series))
    plots.banded_curves(path, x, panels, title, band_label="middle 95 % of seeds")
