"""Every controller on the paper's tasks over many seeds: the figures of ``COMPARISON.md``.

Tasks (:data:`PAPER_TASKS`): env1 and env2 with the 13-sonar robot for 500 cycles (§IV-B), the EV3
in ev3-arena for 250 cycles (§VI); every run starts at the world's start pose and learns online
from nothing, as in the paper (env2 here starts fresh, not from env1's knowledge, so that every
method faces the same task). Seed s seeds the learners exactly as ``wisardq run --seed s`` does.

A robot file runs instead of the paper's robot when ``run_all`` is given one (``wisardq compare --robot``):
a Table 1 / Table 4 file on its paper body runs that body's tasks with every method; a file on the general
sensor model runs in the worlds given for :data:`FILE_CYCLES` cycles (the 13-sonar task's length) through
``wisardq/RobotFile-v0``, every method rewarded by the table of the robot's default preset (nav), which its
agent learns with; the methods that read the paper bodies' readings do not run there (:func:`cannot_run`).

Per run: hit rate (blocked forward moves per cycle), share of cycles that were free forward moves,
coverage (free 0.25 m cells the centre entered, :func:`wisardq.output.metrics.coverage`'s rule), states,
bytes of the learned model, and wall time of the run.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np

from wisardq.baselines.episode import RunFigures, run_policy
from wisardq.baselines.policies import POLICIES
from wisardq.config.presets import DEFAULT_PRESET, FILE_ROBOT
from wisardq.loop.session import DEFAULT_CYCLES
from wisardq.sim.robot_file import RobotDef
from wisardq.sim.world import World, load_world

PAPER_TASKS: tuple[tuple[str, str, int], ...] = (("env1", "sonar13", 500), ("env2", "sonar13", 500),
                                                 ("ev3-arena", "ev3", 250))  # fmt: skip
METHODS = ("autowisard-q", "tabular-q", "reactive", "random", "dqn")
FILE_CYCLES = DEFAULT_CYCLES[FILE_ROBOT]  # a robot file's task on the general sensor model: 500 cycles, as sonar13's
# Why a method cannot run a robot file on the general sensor model (it reads what only the paper bodies have).
FILE_SKIPS = {
    "reactive": "its rules read the paper bodies' ranges (13 sonars, or the EV3's ultrasonic and bumpers)",
    "dqn": "it runs on SonarRobot-v0's 13 sonar ranges (a Table 1 body; wisardq.baselines.dqn)",
}
# The paper's tasks, as the table's introduction says them.
PAPER_SETUP = ("each run learns online from nothing for the paper's cycles (env1, env2: 13-sonar robot, 500 cycles; "
               "ev3-arena: EV3, 250 cycles), from the world's start pose, with the paper's rewards (Tables 2 and 5)")
SECTION = "baselines"  # the generated section of --out (wisardq.output.docsection)
METRICS = (
    ("hit_rate", "hit rate", "{:.3f}"),
    ("forward_share", "forward share", "{:.3f}"),
    ("coverage", "coverage", "{:.3f}"),
    ("states", "states", "{:.1f}"),
    ("model_bytes", "model bytes", "{:.0f}"),
    ("wall_s", "wall time (s)", "{:.3f}"),
)


def dqn_available() -> bool:
    try:
        import stable_baselines3  # noqa: F401
        import torch  # noqa: F401
    except ImportError:
        return False
    return True


def cannot_run(method: str, kind: str) -> str | None:
    """Why ``method`` does not run a robot of ``kind`` (None: it does): DQN runs the sonar robot only, and on a
    robot file on the general sensor model (kind ``"file"``) neither DQN nor the reactive rules run."""
    if kind == FILE_ROBOT:
        return FILE_SKIPS.get(method)
    if method == "dqn" and kind != "sonar13":
        return FILE_SKIPS["dqn"]
    return None


def setup_text(robot: RobotDef, cycles: int) -> str:
    """What a robot file's runs are, for the table's introduction (as :data:`PAPER_SETUP` for the paper's)."""
    where = f"robot `{robot.name}` ({robot.digest})"  # the command line above names its file
    if robot.builtin_kind is None:
        return (f"each run learns online from nothing for {cycles} cycles (the 13-sonar task's length) on {where}, "
                f"on the general sensor model: its {robot.pattern_bits}-bit pattern through `wisardq/RobotFile-v0`, "
                "its noise seeded as `wisardq run --seed S` seeds it, from the world's start pose, with the reward "
                f"table of its default preset `{DEFAULT_PRESET[FILE_ROBOT]}`")  # fmt: skip
    table = "Table 2" if robot.builtin_kind == "sonar13" else "Table 5"
    return (f"each run learns online from nothing for the paper's {cycles} cycles on {where}: the paper's "
            f"{robot.builtin_kind} encoder on the file's body, from the world's start pose, with the paper's "
            f"rewards ({table})")  # fmt: skip


def run_all(
    seeds: list[int],
    tasks: tuple[tuple[str, str, int], ...] = PAPER_TASKS,
    methods: tuple[str, ...] = METHODS,
    progress: Callable[[str], None] | None = None,
    robot: RobotDef | None = None,
) -> list[RunFigures]:
    """Every method on every task for every seed, on the paper's robot of each task's kind or on ``robot``'s
    body (a task's kind is then the file's, :func:`wisardq.output.single_run.robot_kind`). A method that cannot
    run a task's robot (:func:`cannot_run`: DQN but on the sonar robot) is left out of that task."""
    out: list[RunFigures] = []
    for world_name, kind, cycles in tasks:
        world = load_world(world_name)
        for m in methods:
            if cannot_run(m, kind) is not None:
                continue
            if progress is not None:
                progress(f"{m} on {world_name} ({kind if robot is None else robot.name}, {cycles} cycles) x "
                         f"{len(seeds)} seeds")  # fmt: skip
            out.extend(_runs(m, world, kind, cycles, seeds, robot))
    return out


def _runs(method: str, world: World, kind: str, cycles: int, seeds: list[int],
          robot: RobotDef | None) -> list[RunFigures]:  # fmt: skip
    if method == "dqn":
        from wisardq.baselines.dqn import run_dqn

        run_dqn(world, cycles, 0, timesteps=cycles // 10, robot=robot)  # warm up torch before timing
        return [run_dqn(world, cycles, s, robot=robot) for s in seeds]
    cls = POLICIES[method]
    run_policy(cls, world, kind, 5, 0, robot=robot)  # compile / load the kernels before timing
    return [run_policy(cls, world, kind, cycles, s, robot=robot) for s in seeds]


def summarise(rows: list[RunFigures]) -> list[dict[str, Any]]:
    """Mean and standard deviation (over seeds) per (world, method)."""
    groups: dict[tuple[str, str], list[RunFigures]] = {}
    for r in rows:
        groups.setdefault((r.world, r.method), []).append(r)
    out = []
    for (world, method), rs in groups.items():
        d: dict[str, Any] = {"world": world, "robot": rs[0].robot, "method": method, "seeds": len(rs),
                             "cycles": rs[0].cycles}  # fmt: skip
        for key, _, _ in METRICS:
            vals = [getattr(r, key) for r in rs]
            if any(v is None for v in vals):
                d[key] = None
                continue
            v = np.asarray(vals, dtype=float)
            d[key] = {"mean": float(v.mean()), "std": float(v.std(ddof=1)) if v.size > 1 else 0.0,
                      "min": float(v.min()), "max": float(v.max())}  # fmt: skip
        out.append(d)
    return out


def _cell(stat: dict[str, float] | None, fmt: str) -> str:
    if stat is None:
        return "-"
    return f"{fmt.format(stat['mean'])} ± {fmt.format(stat['std'])}"


def markdown(summary: list[dict[str, Any]], seeds: list[int], command: str, notes: list[str], plot: str | None,
             setup: str = PAPER_SETUP) -> str:  # fmt: skip
    """The baselines section; ``setup`` says what the runs are (:func:`setup_text` for a robot file's)."""
    lines = [
        "# How AutoWiSARD + Q-learning compares with other controllers",
        "",
        f"Generated by `{command}`. Every figure is the mean ± standard deviation over seeds "
        f"{seeds[0]}..{seeds[-1]} ({len(seeds)} runs); {setup}. See `wisardq.baselines.compare` for the rules.",
        "",
        "- **hit rate**: blocked forward moves per cycle (lower is better);",
        "- **forward share**: cycles that were a free forward move (higher: more wandering, less spinning);",
        "- **coverage**: share of the free 0.25 m cells the robot's centre entered;",
        "- **states**: discrete states the learner distinguished (AutoWiSARD classes or distinct patterns);",
        "- **model bytes**: the learned model (AutoWiSARD RAMs + mapping + Q rows; Q rows + pattern keys; "
        "DQN's Q-network parameters);",
        "- **wall time**: seconds per run on this machine, learning included (kernels compiled beforehand).",
        "",
    ]
    worlds = list(dict.fromkeys(d["world"] for d in summary))
    header = "| method | " + " | ".join(label for _, label, _ in METRICS) + " |"
    rule = "|---|" + "---|" * len(METRICS)
    for w in worlds:
        rows = [d for d in summary if d["world"] == w]
        lines += [f"## {w} ({rows[0]['robot']}, {rows[0]['cycles']} cycles)", "", header, rule]
        for d in rows:
            lines.append(f"| {d['method']} | " + " | ".join(_cell(d[k], f) for k, _, f in METRICS) + " |")
        lines.append("")
    if plot:
        lines += [f"![comparison]({plot})", ""]
    if notes:
        lines += ["## Notes", ""] + [f"- {n}" for n in notes] + [""]
    return "\n".join(lines)


def plot(path: Path, summary: list[dict[str, Any]], on: str = "the paper's tasks") -> None:
    """The bar charts of the summary, titled "Controllers on ``on``"."""
    from matplotlib.figure import Figure

    worlds = list(dict.fromkeys(d["world"] for d in summary))
    methods = list(dict.fromkeys(d["method"] for d in summary))
    fig = Figure(figsize=(13, 7))
    axes = fig.subplots(2, 3)
    width = 0.8 / max(len(methods), 1)
    for ax, (key, label, _) in zip(axes.ravel(), METRICS, strict=True):
        for k, m in enumerate(methods):
            xs, ys, es = [], [], []
            for i, w in enumerate(worlds):
                d = next((d for d in summary if d["world"] == w and d["method"] == m), None)
                if d is None or d[key] is None:
                    continue
                xs.append(i + (k - (len(methods) - 1) / 2) * width)
                ys.append(d[key]["mean"])
                es.append(d[key]["std"])
            ax.bar(xs, ys, width, yerr=es, capsize=2, label=m)
        ax.set_xticks(range(len(worlds)), worlds)
        ax.set_title(label)
        if key == "model_bytes":
            ax.set_yscale("log")
    axes[0, 0].legend(fontsize=8)
    fig.suptitle(f"Controllers on {on}: mean ± std over seeds")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100)


def as_dicts(rows: list[RunFigures]) -> list[dict[str, Any]]:
    return [asdict(r) for r in rows]
