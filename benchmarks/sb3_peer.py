"""Stable-Baselines3 beside wisardq on the nav task: what a user would pick instead (issue 27, item 4).

The task is ``wisardq run --preset nav``'s: the 13-sonar robot in env1 from its start pose, nav's
body (15° sonar beams) and rewards, one continuing life of ``--steps`` steps. SB3 learns it through
``gymnasium.make("wisardq/SonarRobot-v0", preset="nav")``, which steps as that run does cycle for
cycle (tests/envs/test_env_presets.py), with the 13 sonar ranges as its observation (richer than the
30 bits wisardq's agent sees). Four SB3 settings:

- ``dqn-default``, ``ppo-default``: SB3's defaults (``MlpPolicy``);
- ``dqn-zoo``, ``ppo-zoo``: the RL Baselines3 Zoo's CartPole-v1 hyperparameters (a small discrete task
  like this one), the one documented tuned setting of each. Nothing was tuned on the report seeds;
  PPO's 8 environments x 32 steps become this one robot's 256 steps per rollout.

For each, and for ``wisardq run --preset nav`` on the same seeds:

- the samples and the wall time until the first window of ``--window`` steps with at most 1 % hits
  and at least 85 % forward moves (the nav target of docs/calibration.md);
- the last window's hit rate and forward share;
- a greedy evaluation (no exploration, no learning) from the world's start and 4 random free starts,
  2,000 cycles each, in env1 and in a generated world no constant was tuned on: SB3's
  ``predict(deterministic=True)``, wisardq's ``wisardq eval`` (wisardq.loop.evaluate), from the same
  poses (``evaluate.start_poses``);
- the model bytes a robot needs to act: wisardq's knowledge (metrics.json's ``model_bytes``), DQN's
  Q-network, PPO's actor (policy MLP and action head); float32 parameters.

Seeds: 3000-3004 (``NAV_REPORT_SEEDS``' first five; held out). SB3 and torch are the optional
``baselines`` extra; without them the SB3 rows are skipped and say so. CI tests this script's logic
(tests/test_sb3_peer.py) without them.

    python benchmarks/sb3_peer.py --out docs/sb3 --jobs 2           # the study (about 40 min of CPU)
    python benchmarks/sb3_peer.py --from-json docs/sb3 --into docs/COMPARISON.md
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from raw_json import script_command

from wisardq.experiments.seeds import NAV_REPORT_SEEDS, NAV_WORLD_SEEDS
from wisardq.robot import FORWARD

PRESET = "nav"
WORLD = "env1"
HELD_OUT_WORLD = (NAV_WORLD_SEEDS[0], "rooms")  # a generated world: no constant was tuned on it
SEEDS = tuple(NAV_REPORT_SEEDS[:5])
STEPS = 100_000
WINDOW = 2_000
TARGET_HITS, TARGET_FORWARD = 0.01, 0.85
EVAL_STARTS, EVAL_CYCLES = 4, 2_000
SECTION = "sb3"

# SB3's defaults, and the RL Baselines3 Zoo's CartPole-v1 hyperparameters (hyperparams/dqn.yml, ppo.yml).
SETTINGS: dict[str, tuple[str, dict[str, Any]]] = {
    "dqn-default": ("DQN", {}),
    "dqn-zoo": ("DQN", {"learning_rate": 2.3e-3, "batch_size": 64, "buffer_size": 100_000, "learning_starts": 1_000,
                        "gamma": 0.99, "target_update_interval": 10, "train_freq": 256, "gradient_steps": 128,
                        "exploration_fraction": 0.16, "exploration_final_eps": 0.04,
                        "policy_kwargs": {"net_arch": [256, 256]}}),
    "ppo-default": ("PPO", {}),
    "ppo-zoo": ("PPO", {"n_steps": 256, "batch_size": 256, "gae_lambda": 0.8, "gamma": 0.98, "n_epochs": 20,
                        "ent_coef": 0.0, "learning_rate": 1e-3, "clip_range": 0.2}),
}  # fmt: skip
METHODS = ("wisardq-nav", *SETTINGS)


@dataclass(frozen=True)
class Budget:
    steps: int = STEPS
    window: int = WINDOW
    eval_cycles: int = EVAL_CYCLES
    eval_starts: int = EVAL_STARTS


def first_reach(hits: np.ndarray, forward: np.ndarray, window: int) -> int | None:
    """The first step count t (1-based) at which the ``window`` steps ending at t had at most
    TARGET_HITS hits per step and at least TARGET_FORWARD forward moves per step; None if never."""
    if hits.size < window:
        return None
    h = np.convolve(hits.astype(np.int64), np.ones(window, dtype=np.int64), mode="valid")
    f = np.convolve(forward.astype(np.int64), np.ones(window, dtype=np.int64), mode="valid")
    ok = np.flatnonzero((h <= TARGET_HITS * window) & (f >= TARGET_FORWARD * window))
    return int(ok[0] + window) if ok.size else None


def window_figures(hits: np.ndarray, forward: np.ndarray) -> dict[str, float]:
    n = max(int(hits.size), 1)
    return {"hit_rate": float(hits.sum() / n), "forward_share": float(forward.sum() / n)}


def learning_figures(hits: np.ndarray, forward: np.ndarray, clock: np.ndarray, window: int) -> dict[str, Any]:
    """What one learning life shows: samples and wall time to the target, the last window's figures.
    ``clock[t]`` is the wall time (s) when step t+1 was done."""
    reach = first_reach(hits, forward, window)
    return {
        "samples_to_target": reach,
        "wall_to_target_s": None if reach is None else float(clock[reach - 1]),
        "wall_s": float(clock[-1]) if clock.size else 0.0,
        "last": window_figures(hits[-window:], forward[-window:]),
    }


def eval_worlds(tmp: Path) -> dict[str, str]:
    """The evaluation worlds as ``wisardq eval --world`` takes them: name -> built-in name or YAML path."""
    from wisardq.sim.worldgen import world_yaml

    seed, kind = HELD_OUT_WORLD
    path = tmp / f"gen-{kind}-{seed}.yaml"
    path.write_text(world_yaml(seed, kind))
    return {WORLD: WORLD, f"gen-{kind}-{seed} (held out)": str(path)}


def run_wisardq(seed: int, budget: Budget) -> dict[str, Any]:
    """``wisardq run --preset nav --cycles STEPS --seed SEED`` as a library call, then ``wisardq eval`` of its
    knowledge."""
    from wisardq import knowledge
    from wisardq.loop.evaluate import evaluate
    from wisardq.loop.session import resolve_world, simulate_batch

    marks: list[tuple[int, float]] = []
    start = time.perf_counter()
    run = simulate_batch(resolve_world(WORLD), "sonar13", budget.steps, [seed], preset_name=PRESET, chunk=1_000,
                         on_cycle=lambda done: marks.append((done, time.perf_counter() - start)))[0]  # fmt: skip
    hits = run.trace.hits.astype(bool)
    forward = (run.trace.actions == FORWARD) & ~hits
    done, at = np.array([0] + [m[0] for m in marks]), np.array([0.0] + [m[1] for m in marks])
    clock = np.interp(np.arange(1, budget.steps + 1), done, at)  # the rollout runs in chunks: interpolated within one
    out = {"method": "wisardq-nav", "seed": seed, **learning_figures(hits, forward, clock, budget.window)}
    agent = run.agent
    out["model_bytes"] = int(agent.states.memory_bytes()) + int(agent.q.table[: agent.n_states].nbytes)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "knowledge.json"
        knowledge.save(path, agent, preset=PRESET)
        out["eval"] = {}
        for name, world in eval_worlds(Path(tmp)).items():
            ev = evaluate(path, world=world, cycles=budget.eval_cycles, random_starts=budget.eval_starts, seed=seed)
            out["eval"][name] = {"hit_rate": ev.hit_rate, "forward_share": ev.forward_share}
    return out


def _sb3_env(world: Any, steps: int | None) -> Any:
    import gymnasium as gym

    import wisardq.envs  # noqa: F401 - registers the ids

    return gym.make("wisardq/SonarRobot-v0", world=world, preset=PRESET, max_episode_steps=steps)


def run_sb3(method: str, seed: int, budget: Budget) -> dict[str, Any]:
    """One SB3 learning life of ``budget.steps`` steps on the nav task, then its greedy evaluation."""
    try:
        import stable_baselines3 as sb3
        import torch
    except ImportError as e:
        return {"method": method, "seed": seed, "skipped": f"needs the baselines extra ({e.name} is missing)"}
    import gymnasium as gym

    torch.set_num_threads(1)  # one core per run: --jobs runs them side by side

    class StepLog(gym.Wrapper):  # type: ignore[type-arg]
        """Each step's hit, forward move and wall time, as wisardq's trace holds them."""

        def __init__(self, env: Any) -> None:
            super().__init__(env)
            self.hits: list[bool] = []
            self.forward: list[bool] = []
            self.clock: list[float] = []
            self.start = time.perf_counter()

        def step(self, action: Any) -> Any:
            obs, r, term, trunc, info = self.env.step(action)
            self.hits.append(bool(info["hit"]))
            self.forward.append(int(action) == FORWARD and not info["hit"])
            self.clock.append(time.perf_counter() - self.start)
            return obs, r, term, trunc, info

    algo, kwargs = SETTINGS[method]
    env = StepLog(_sb3_env(WORLD, budget.steps))
    env.reset(seed=seed)
    model = getattr(sb3, algo)("MlpPolicy", env, seed=seed, verbose=0, device="cpu", **kwargs)
    env.start = time.perf_counter()
    model.learn(total_timesteps=budget.steps)
    n = budget.steps
    hits, forward, clock = (np.array(x[:n]) for x in (env.hits, env.forward, env.clock))
    out = {"method": method, "seed": seed, **learning_figures(hits, forward, clock, budget.window)}
    acting = [model.q_net] if algo == "DQN" else [model.policy.mlp_extractor.policy_net, model.policy.action_net]
    out["model_bytes"] = int(sum(p.numel() * p.element_size() for net in acting for p in net.parameters()))
    out["eval"] = sb3_greedy(model, seed, budget)
    return out


def sb3_greedy(model: Any, seed: int, budget: Budget) -> dict[str, dict[str, float]]:
    """The SB3 policy acted on deterministically from the poses ``wisardq eval`` starts from."""
    from wisardq.loop.evaluate import start_poses
    from wisardq.loop.session import resolve_world
    from wisardq.sim.params import SONAR13_RADIUS_M

    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        for name, where in eval_worlds(Path(tmp)).items():
            world = resolve_world(where)
            env = _sb3_env(world, None).unwrapped
            hits = forward = total = 0
            for pose, _ in start_poses(world, SONAR13_RADIUS_M, budget.eval_starts, seed):
                obs, _ = env.reset(seed=seed, options={"pose": pose})
                for _ in range(budget.eval_cycles):
                    action, _ = model.predict(obs, deterministic=True)
                    obs, _r, _term, _trunc, info = env.step(int(action))
                    hits += bool(info["hit"])
                    forward += int(action) == FORWARD and not info["hit"]
                    total += 1
            out[name] = {"hit_rate": hits / total, "forward_share": forward / total}
    return out


def run_one(task: tuple[str, int, Budget]) -> dict[str, Any]:
    method, seed, budget = task
    return run_wisardq(seed, budget) if method == "wisardq-nav" else run_sb3(method, seed, budget)


def study(budget: Budget, seeds: tuple[int, ...], methods: tuple[str, ...], jobs: int) -> list[dict[str, Any]]:
    tasks = [(m, s, budget) for m in methods for s in seeds]
    if jobs <= 1:
        return [run_one(t) for t in tasks]
    with ProcessPoolExecutor(max_workers=jobs) as pool:
        return list(pool.map(run_one, tasks))


# -- the table ------------------------------------------------------------------------------------
def _mean(values: list[float]) -> float:
    return float(statistics.fmean(values)) if values else float("nan")


def _median_or_dash(values: list[float | int], fmt: str) -> str:
    return format(statistics.median(values), fmt) if values else "-"


def summary(raw: dict[str, Any]) -> list[dict[str, Any]]:
    """One row per method: means over its seeds (medians for the times to the target)."""
    rows = []
    for method in raw["methods"]:
        runs = [r for r in raw["runs"] if r["method"] == method]
        done = [r for r in runs if "skipped" not in r]
        if not done:
            rows.append({"method": method, "skipped": runs[0]["skipped"] if runs else "not run"})
            continue
        reached = [r for r in done if r["samples_to_target"] is not None]
        rows.append({
            "method": method,
            "seeds": len(done),
            "reached": len(reached),
            "samples_to_target": [r["samples_to_target"] for r in reached],
            "wall_to_target_s": [r["wall_to_target_s"] for r in reached],
            "last_hit_rate": _mean([r["last"]["hit_rate"] for r in done]),
            "last_forward_share": _mean([r["last"]["forward_share"] for r in done]),
            "eval": {w: {k: _mean([r["eval"][w][k] for r in done]) for k in ("hit_rate", "forward_share")}
                     for w in done[0]["eval"]},
            "wall_s": _mean([r["wall_s"] for r in done]),
            "model_bytes": _mean([r["model_bytes"] for r in done]),
        })  # fmt: skip
    return rows


def render(raw: dict[str, Any]) -> str:
    b = raw["budget"]
    worlds = list(next((r["eval"] for r in summary(raw) if "eval" in r), {}))
    head = ["method", "seeds reaching the target", "samples to it (median)", "wall time to it (median)",
            f"last {b['window']:,}: hits, forward", *(f"greedy in {w}: hits, forward" for w in worlds),
            "learning wall time", "model bytes"]  # fmt: skip
    lines = [
        f"The nav task ({raw['world']}, {b['steps']:,} steps, seeds {raw['seeds'][0]}-{raw['seeds'][-1]}, held out). "
        f"The target: a {b['window']:,}-step window with at most {TARGET_HITS:.0%} hits and at least "
        f"{TARGET_FORWARD:.0%} forward moves. Greedy: {b['eval_starts']} random starts and the world's, "
        f"{b['eval_cycles']:,} cycles each. Means over seeds; raw JSON in [sb3/](sb3/sb3.json).",
        "",
        "| " + " | ".join(head) + " |",
        "|" + "---|" * len(head),
    ]
    for row in summary(raw):
        if "skipped" in row:
            lines.append(f"| {row['method']} | skipped: {row['skipped']} |" + " |" * (len(head) - 2))
            continue
        cells = [
            row["method"], f"{row['reached']} of {row['seeds']}",
            _median_or_dash(row["samples_to_target"], ",.0f"), _median_or_dash(row["wall_to_target_s"], ".1f") + " s"
            if row["wall_to_target_s"] else "-",
            f"{row['last_hit_rate']:.2%}, {row['last_forward_share']:.1%}",
            *(f"{row['eval'][w]['hit_rate']:.2%}, {row['eval'][w]['forward_share']:.1%}" for w in worlds),
            f"{row['wall_s']:.1f} s", f"{row['model_bytes']:,.0f}",
        ]  # fmt: skip
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", type=Path, help="write sb3.json (the raw runs) into this folder")
    ap.add_argument("--from-json", type=Path, metavar="DIR", help="render the table of DIR/sb3.json instead of running")
    ap.add_argument("--into", type=Path, nargs="*", default=[], help="rewrite the 'sb3' section of these files")
    ap.add_argument("--jobs", type=int, default=1, help="runs at a time (one core each)")
    ap.add_argument("--quick", action="store_true", help="3,000 steps, 2 seeds, short evaluations (a smoke run)")
    ap.add_argument("--methods", default=",".join(METHODS), help=f"comma-separated subset of {', '.join(METHODS)}")
    args = ap.parse_args(argv)
    if args.from_json:
        raw = json.loads((args.from_json / "sb3.json").read_text())
    else:
        methods = tuple(m for m in args.methods.split(",") if m)
        unknown = sorted(set(methods) - set(METHODS))
        if unknown:
            print(f"sb3_peer: unknown methods {', '.join(unknown)}; expected {', '.join(METHODS)}", file=sys.stderr)
            return 2
        budget = Budget(3_000, 1_000, 300, 1) if args.quick else Budget()
        seeds = SEEDS[:2] if args.quick else SEEDS
        command = script_command("benchmarks/sb3_peer.py", argv)
        raw = {"command": command, "world": WORLD, "preset": PRESET, "seeds": list(seeds),
               "methods": list(methods), "settings": {m: SETTINGS[m][1] for m in methods if m in SETTINGS},
               "budget": budget.__dict__, "runs": study(budget, seeds, methods, args.jobs)}  # fmt: skip
        if args.out:
            args.out.mkdir(parents=True, exist_ok=True)
            (args.out / "sb3.json").write_text(json.dumps(raw, indent=1) + "\n")
    table = render(raw)
    print(table)
    if args.into:
        from wisardq.output import docsection

        docsection.write_into(args.into, SECTION, table, raw["command"])
    return 0


if __name__ == "__main__":
    sys.exit(main())
