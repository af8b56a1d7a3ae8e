"""The pairing study's summary (docs/pairings.md, README): the best state maker x learner per task.

    .venv/bin/python benchmarks/pairings_summary.py --gym --jobs 2   # the gym runs -> docs/pairings/gym.json
    .venv/bin/python benchmarks/pairings_summary.py --into README.md docs/pairings.md

Robot tasks: the sweep tables ``docs/pairings/*.csv`` (written by ``wisardq sweep`` from the specs in
``src/wisardq/sweep/examples/pairings-*.yaml``). A pairing's figure on a task is the mean over the
task's worlds of its mean over the seeds. The rule for the best: among the pairings whose forward
share is within :data:`FORWARD_MARGIN` (2 points) of the task's best forward share, the lowest hit
rate; ties go to fewer model bytes. (Fewest hits alone would crown a robot that hardly moves.)

Gymnasium tasks (FrozenLake-v1, CartPole-v1): each pairing runs ``wisardq gym ENV --seed 3000
--seeds 2 --json --set state_maker=X --set learner=Y`` with the environment's tuned preset
(``wisardq.hybrid.config.GYM_PRESETS``); the outputs are collected in ``docs/pairings/gym.json`` (a pairing
already there is not run again, so a killed collection carries on). The best: the highest mean
evaluation figure (FrozenLake's success rate, CartPole's mean return), then the fewest training
episodes to the target (an unsolved seed counts its whole budget), then the fewest model bytes.
"""

from __future__ import annotations

import argparse
import csv
import json
import shlex
import statistics
import subprocess
import sys
from collections import defaultdict
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
TABLES = ROOT / "docs" / "pairings"
GYM_JSON = TABLES / "gym.json"
FORWARD_MARGIN = 0.02
STATE_MAKERS = ("autowisard", "cluswisard", "kmeans", "leader", "exact")
LEARNERS = ("q", "sarsa", "expected-sarsa", "q-lambda", "dyna-q")
GYM_ENVS = ("FrozenLake-v1", "CartPole-v1")
GYM_SEED, GYM_SEEDS = 3000, 2  # held out (NAV_REPORT_SEEDS' first two); the presets were tuned on others
COMMAND = "python benchmarks/pairings_summary.py --into README.md docs/pairings.md"


@dataclass(frozen=True)
class Task:
    """A robot task: one sweep spec (src/wisardq/sweep/examples/) and the table it wrote (docs/pairings/)."""

    name: str
    table: str  # file name in docs/pairings/; the spec has the same stem

    @property
    def sweep(self) -> str:
        """The command that measured every pairing on every seed of this task (docs/pairings.md)."""
        stem = Path(self.table).stem
        return f"wisardq sweep src/wisardq/sweep/examples/{stem}.yaml --out docs/pairings/{self.table}"


TASKS = (
    Task("nav (sonar13; env1, env2, 2 generated worlds; 3,000 cycles)", "pairings-nav.csv"),
    Task("nav, at most 64 states (env1, env2; 3,000 cycles)", "pairings-nav-cap64.csv"),
    Task("paper-sim (env1; 2,000 cycles)", "pairings-paper-sim.csv"),
    Task("nav-ev3 (ev3-arena, env1; 3,000 cycles)", "pairings-nav-ev3.csv"),
)
FIGURES = ("hit_rate", "forward_share", "coverage", "states", "model_bytes")


def pairing_figures(path: Path) -> dict[tuple[str, str], dict[str, float]]:
    """(state maker, learner) -> figure -> mean over worlds of the mean over seeds; ``FIGURE_sd``: the
    spread over the seeds (sample sd) of a seed's figure averaged over the worlds."""
    acc: dict[tuple[str, str], dict[str, dict[str, dict[str, float]]]] = defaultdict(lambda: defaultdict(dict))
    with path.open(newline="", encoding="utf-8") as f:
        for row in csv.DictReader(f):
            acc[(row["state_maker"], row["learner"])][row["seed"]][row["world"]] = {k: float(row[k]) for k in FIGURES}
    out = {}
    for pairing, seeds in acc.items():
        worlds = {w for by_world in seeds.values() for w in by_world}
        assert all(set(by_world) == worlds for by_world in seeds.values()), f"{path}: {pairing} misses runs"
        fig: dict[str, float] = {}
        for k in FIGURES:
            per_seed = [statistics.fmean(by_world[w][k] for w in worlds) for by_world in seeds.values()]
            fig[k] = statistics.fmean(per_seed)
            fig[f"{k}_sd"] = statistics.stdev(per_seed) if len(per_seed) > 1 else 0.0
        out[pairing] = {**fig, "seeds": len(seeds), "worlds": len(worlds)}
    return out


def best_robot(figs: dict[tuple[str, str], dict[str, float]]) -> tuple[str, str]:
    top = max(f["forward_share"] for f in figs.values())
    near = [p for p, f in figs.items() if f["forward_share"] >= top - FORWARD_MARGIN - 1e-12]
    return min(near, key=lambda p: (figs[p]["hit_rate"], figs[p]["model_bytes"], p))


def gym_figures(raw: dict[str, Any], env: str) -> dict[tuple[str, str], dict[str, float]]:
    out = {}
    for item in raw["runs"]:
        if item["env"] != env:
            continue
        seeds = item["output"]["seeds"]
        budget = item["output"]["config"]["episodes"]
        out[(item["state_maker"], item["learner"])] = {
            "eval": sum(
                s["eval_mean_return"] if s["eval_figure"] == "mean_return" else s["eval_success_rate"] for s in seeds
            )
            / len(seeds),
            "solved": sum(bool(s["solved"]) for s in seeds),
            "episodes": sum(s["episodes_needed"] if s["episodes_needed"] is not None else budget for s in seeds)
            / len(seeds),
            "states": sum(s["states"] for s in seeds) / len(seeds),
            "model_bytes": sum(s["model_bytes"] for s in seeds) / len(seeds),
            "train_steps_per_s": sum(s["train_steps"] / s["train_wall_s"] for s in seeds) / len(seeds),
            "seeds": len(seeds),
            "figure": seeds[0]["eval_figure"],
        }
    return out


def best_gym(figs: dict[tuple[str, str], dict[str, float]]) -> tuple[str, str]:
    return min(figs, key=lambda p: (-figs[p]["eval"], figs[p]["episodes"], figs[p]["model_bytes"], p))


def gym_command(env: str, sm: str, learner: str) -> list[str]:
    return [
        "wisardq",
        "gym",
        env,
        "--seed",
        str(GYM_SEED),
        "--seeds",
        str(GYM_SEEDS),
        "--json",
        "--set",
        f"state_maker={sm}",
        "--set",
        f"learner={learner}",
    ]


def collect_gym(jobs: int) -> None:
    """Run every gym pairing not yet in gym.json (each run saved as soon as it ends)."""
    raw: dict[str, Any] = json.loads(GYM_JSON.read_text()) if GYM_JSON.exists() else {"runs": []}
    done = {(r["env"], r["state_maker"], r["learner"]) for r in raw["runs"]}
    todo = [(e, s, lr) for e in GYM_ENVS for s in STATE_MAKERS for lr in LEARNERS if (e, s, lr) not in done]
    exe = str(Path(sys.executable).with_name("wisardq"))

    def one(item: tuple[str, str, str]) -> dict[str, Any]:
        cmd = gym_command(*item)
        proc = subprocess.run([exe, *cmd[1:]], capture_output=True, text=True, check=True)
        return {
            "env": item[0],
            "state_maker": item[1],
            "learner": item[2],
            "command": shlex.join(cmd),
            "output": json.loads(proc.stdout),
        }

    with ThreadPoolExecutor(max_workers=jobs) as pool:
        for res in pool.map(one, todo):
            raw["runs"].append(res)
            raw["runs"].sort(
                key=lambda r: (
                    GYM_ENVS.index(r["env"]),
                    STATE_MAKERS.index(r["state_maker"]),
                    LEARNERS.index(r["learner"]),
                )
            )
            GYM_JSON.write_text(json.dumps(raw, indent=1) + "\n")
            print(f"{res['command']}: done", file=sys.stderr)


def _pct(v: float) -> str:
    return f"{v:.2%}"


def _spread(f: dict[str, float], k: str) -> str:
    return f"{f[k]:.2%} ± {f[k + '_sd']:.2%}"


def _gym_value(f: dict[str, float]) -> str:
    return f"{f['eval']:.1f} mean return" if f["figure"] == "mean_return" else f"{f['eval']:.1%} success"


def robot_rows() -> list[tuple[Task, tuple[str, str], dict[str, float], dict[str, float]]]:
    rows = []
    for task in TASKS:
        figs = pairing_figures(TABLES / task.table)
        b = best_robot(figs)
        rows.append((task, b, figs[b], figs[("autowisard", "q")]))
    return rows


def load_gym(*, complete: bool = True) -> dict[str, dict[tuple[str, str], dict[str, float]]]:
    """Environment -> pairing -> figures; with ``complete`` only environments with every pairing (a best needs all)."""
    if not GYM_JSON.exists():
        return {}
    raw = json.loads(GYM_JSON.read_text())
    every = len(STATE_MAKERS) * len(LEARNERS)
    return {env: f for env in GYM_ENVS if (f := gym_figures(raw, env)) and (len(f) == every or not complete)}


def summary() -> list[str]:
    """The table of docs/pairings.md: the best pairing per task, beside the paper's (AutoWiSARD + Q)."""
    lines = [
        "| task | best pairing | hit rate (± sd over seeds) | forward share | coverage | states | model bytes "
        "| the paper's (autowisard + q): hit rate, forward share |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for task, (sm, lr), f, paper in robot_rows():
        lines.append(
            f"| {task.name} ([table](pairings/{task.table}), [report](pairings/{task.table[:-4]}/SWEEP.md)) "
            f"| **{sm} + {lr}** | {_spread(f, 'hit_rate')} | {_spread(f, 'forward_share')} | {_spread(f, 'coverage')} "
            f"| {f['states']:.1f} | {f['model_bytes']:,.0f} "
            f"| {_pct(paper['hit_rate'])}, {_pct(paper['forward_share'])} |"
        )
    gym = load_gym()
    if gym:
        lines += [
            "",
            "| task | best pairing | evaluation | seeds solved | episodes to the target | states | model bytes "
            "| the paper's (autowisard + q): evaluation |",
            "|---|---|---|---|---|---|---|---|",
        ]
        for env, figs in gym.items():
            sm, lr = best_gym(figs)
            f, paper = figs[(sm, lr)], figs[("autowisard", "q")]
            lines.append(
                f"| {env} ([raw](pairings/gym.json)) | **{sm} + {lr}** | {_gym_value(f)} | {f['solved']:.0f} of "
                f"{f['seeds']:.0f} | {f['episodes']:,.0f} | {f['states']:.1f} | {f['model_bytes']:,.0f} "
                f"| {_gym_value(paper)} |"
            )
    return lines


def gym_tables() -> list[str]:
    """Every gym pairing, per environment (mean over the seeds)."""
    lines: list[str] = []
    every = len(STATE_MAKERS) * len(LEARNERS)
    for env in GYM_ENVS:
        got = len(load_gym(complete=False).get(env, {}))
        if got < every:
            lines += [f"**{env}**: {got} of {every} pairings collected so far (`--gym` runs the rest).", ""]
    for env, figs in load_gym().items():
        lines += [
            f"**{env}** (seeds {GYM_SEED}-{GYM_SEED + GYM_SEEDS - 1}; best first):",
            "",
            "| state maker | learner | evaluation | seeds solved | episodes to the target | states | model bytes "
            "| training steps/s (wall clock) |",
            "|---|---|---|---|---|---|---|---|",
        ]
        for p in sorted(figs, key=lambda p: (-figs[p]["eval"], figs[p]["episodes"], figs[p]["model_bytes"], p)):
            f = figs[p]
            lines.append(
                f"| {p[0]} | {p[1]} | {_gym_value(f)} | {f['solved']:.0f} of {f['seeds']:.0f} "
                f"| {f['episodes']:,.0f} | {f['states']:.1f} | {f['model_bytes']:,.0f} "
                f"| {f['train_steps_per_s']:,.0f} |"
            )
        lines.append("")
    return lines


def readme() -> list[str]:
    """README's short form: the best pairing per task and the command that measured it, on all its seeds
    (one seed of a single ``wisardq run`` can disagree a lot with the mean over 20)."""
    lines = ["| task | best pairing (docs/pairings.md) | measured by (every pairing, every seed) |", "|---|---|---|"]
    for task, (sm, lr), f, _ in robot_rows():
        lines.append(
            f"| {task.name} | {sm} + {lr}: {_pct(f['hit_rate'])} hits, {_pct(f['forward_share'])} forward "
            f"| `{task.sweep}` |"
        )
    for env, figs in load_gym().items():
        sm, lr = best_gym(figs)
        lines.append(
            f"| {env} | {sm} + {lr}: {_gym_value(figs[(sm, lr)])} "
            f"| `wisardq gym {env} --seed {GYM_SEED} --seeds {GYM_SEEDS} --set state_maker={sm} --set learner={lr}` |"
        )
    return lines


SECTIONS = {"pairings-summary": summary, "pairings-gym": gym_tables, "pairings-best": readme}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--gym", action="store_true", help="run the gym pairings missing from docs/pairings/gym.json")
    ap.add_argument("--jobs", type=int, default=1, help="gym runs at a time")
    ap.add_argument("--into", type=Path, nargs="*", default=[], help="rewrite the generated sections of these files")
    args = ap.parse_args()
    if args.gym:
        collect_gym(args.jobs)
    from wisardq.output import docsection

    for f in args.into:
        text = f.read_text()
        for name, make in SECTIONS.items():
            if docsection.body_of(text, name) is not None:
                docsection.write_into([f], name, "\n".join(make()) + "\n", COMMAND)
                text = f.read_text()
    for name, make in SECTIONS.items():
        print(f"## {name}")
        print("\n".join(make()))


if __name__ == "__main__":
    main()
