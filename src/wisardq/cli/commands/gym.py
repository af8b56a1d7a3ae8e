"""``wisardq gym ENV_ID``: train the AutoWiSARD + Q-learning agent on a Gymnasium environment, then evaluate it.

Any environment with a Discrete action space; the encoder follows the observation space
(thermometer for Box, one-hot for Discrete, bits for MultiBinary). Tuned defaults for FrozenLake-v1
and CartPole-v1 live in ``wisardq.hybrid.config.GYM_PRESETS``; ``--set key=value`` overrides any of them.
Training episodes explore (epsilon schedule); evaluation episodes are greedy and do not learn.

Examples::

    wisardq gym FrozenLake-v1 --seeds 5          # 10,000 training, 1,000 greedy episodes per seed
    wisardq gym CartPole-v1 --seed 3 --json
    wisardq gym wisardq/SonarRobot-v0 --episodes 20 --set resolution=4
    wisardq gym FrozenLake-v1 --set state_maker=leader --set learner=sarsa   # another pairing
    wisardq gym wisardq/SonarRobot-v0 --reward intrinsic --set intrinsic.block=10   # the robot's own reward
    wisardq gym wisardq/RobotFile-v0 --robot sonar13-fine --steps 20000           # a robot file, one life

``--reward intrinsic`` learns from the robot agent's intrinsic reward (body signals, odometry from
the poses, the state maker's novelty) instead of the environment's; it needs an environment whose
step info has "hit" and "pose" (wisardq/SonarRobot-v0, wisardq/EV3Robot-v0) and exits 2 on others.
The returns reported stay the environment's own.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable
from dataclasses import dataclass, fields, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from wisardq.cli import echo
from wisardq.cli.argtypes import positive_int, seed
from wisardq.errors import UsageError
from wisardq.rl.intrinsic import REWARD_MODES

if TYPE_CHECKING:
    from wisardq.hybrid import HybridConfig

CURVE_WINDOW = 100  # training returns are averaged over this many episodes for "episodes needed"


def add_parser(sub: Any) -> None:
    p = sub.add_parser("gym", help="train and evaluate the AutoWiSARD + Q-learning agent on a Gymnasium env",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)  # fmt: skip
    p.add_argument(
        "env_id", metavar="ENV_ID", help="a Gymnasium id, e.g. FrozenLake-v1, CartPole-v1, wisardq/SonarRobot-v0"
    )
    p.add_argument("--episodes", type=positive_int, help="training episodes (default: the preset's)")
    p.add_argument("--steps", type=positive_int, metavar="N",
                   help="learn in one continuing episode of N steps instead of episodes (a task with no end, as "
                   "the robot's): epsilon anneals per step; reports the first and last --window steps")  # fmt: skip
    p.add_argument("--decay-steps", type=positive_int, metavar="D",
                   help="with --steps: anneal epsilon (and alpha) over the first D steps (default: all N)")
    p.add_argument("--window", type=positive_int, default=2000, metavar="W",
                   help="with --steps: the first and last W steps reported, as wisardq run's (default 2000)")
    p.add_argument("--eval-episodes", type=positive_int, help="greedy evaluation episodes (default: the preset's)")
    p.add_argument("--seed", type=seed, default=0, help="first seed (default 0)")
    p.add_argument("--seeds", type=positive_int, default=1, help="how many seeds from --seed on (default 1)")
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a HybridConfig field (JSON value, or a bare word for a string), e.g. --set gamma=0.95 "
        "--set resolution=[0,0,8,8] --set state_maker=leader --set learner=sarsa",
    )
    p.add_argument(
        "--reward", choices=REWARD_MODES,
        help="table (default): learn from the environment's own reward; intrinsic: from the robot's own "
        "(needs info keys hit and pose: wisardq/SonarRobot-v0, wisardq/EV3Robot-v0); weights by --set "
        "intrinsic.block=... (default the body's preset)",
    )  # fmt: skip
    p.add_argument(
        "--env-arg",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="keyword for gymnasium.make (JSON value), e.g. --env-arg is_slippery=false",
    )
    p.add_argument("--robot", metavar="NAME|FILE.yaml",
                   help="a robot file (docs/robots.md) for wisardq/RobotFile-v0, or one of the paper env's own kind "
                   "(the same as --env-arg robot=...)")  # fmt: skip
    p.add_argument("--plot", metavar="PNG", help="write the learning curves (training returns) to this file")
    p.add_argument("--json", action="store_true", help="print the figures as JSON")
    p.set_defaults(func=run)


def _pairs(items: list[str], what: str) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for item in items:
        key, sep, text = item.partition("=")
        if not sep or not key:
            raise UsageError(f"{what} {item!r}: expected KEY=VALUE")
        try:
            out[key] = json.loads(text)
        except json.JSONDecodeError:
            out[key] = text  # a bare word is a string
    return out


def _config(env_id: str, overrides: dict[str, Any]) -> Any:
    from wisardq.hybrid import HybridConfig, config_for
    from wisardq.rl.intrinsic import IntrinsicConfig

    names = {f.name for f in fields(HybridConfig)}
    dotted = {f"intrinsic.{f.name}" for f in fields(IntrinsicConfig)}  # as wisardq run --set takes them
    unknown = sorted(set(overrides) - names - dotted)
    if unknown:
        raise UsageError(f"--set {', '.join(unknown)}: unknown; expected one of {', '.join(sorted(names | dotted))}")
    base = config_for(env_id)
    weights = {k.partition(".")[2]: v for k, v in overrides.items() if k in dotted}
    fixed: dict[str, Any] = {}
    if weights:
        try:
            fixed["intrinsic"] = replace(base.intrinsic, **weights)
        except (TypeError, ValueError) as e:
            raise UsageError(f"--set: {e}") from None
    for k, v in overrides.items():
        if k in dotted:
            continue
        if k == "bounds" and v is not None:
            v = tuple(tuple(b) if b is not None else None for b in v)
        elif isinstance(v, list):
            v = tuple(v)
        fixed[k] = v
    try:
        return replace(base, **fixed)
    except (TypeError, ValueError) as e:
        raise UsageError(f"--set: {e}") from None


def _make(env_id: str, env_args: dict[str, Any]) -> Any:
    import gymnasium as gym

    import wisardq.envs  # noqa: F401 - registers wisardq/SonarRobot-v0 and wisardq/EV3Robot-v0

    try:
        return gym.make(env_id, **env_args)
    except gym.error.Error as e:
        raise UsageError(f"environment {env_id!r}: {e}") from None
    except (TypeError, ValueError, KeyError) as e:  # an unknown keyword, or a value the env refuses
        detail = f"no such value {e.args[0]!r}" if isinstance(e, KeyError) else str(e)  # a KeyError says only the key
        raise UsageError(f"environment {env_id!r}: bad --env-arg: {detail}") from None


def episodes_needed(returns: list[float], target: float | None, window: int = CURVE_WINDOW) -> int | None:
    """The first episode at which the mean of the last ``window`` training returns reached ``target``."""
    if target is None or len(returns) < window:
        return None
    avg = np.convolve(np.asarray(returns, dtype=float), np.ones(window) / window, mode="valid")
    hit = np.flatnonzero(avg >= target)
    return int(hit[0] + window) if hit.size else None


def check_body_signals(env_id: str, env: Any, cfg: Any, seed_value: int) -> None:
    """``--reward intrinsic`` before anything is trained: the reset's info must carry "hit" and "pose"."""
    from wisardq.hybrid import missing_body_signals

    if cfg.reward != "intrinsic":
        return
    _, info = env.reset(seed=seed_value)
    missing = missing_body_signals(info)
    if missing:
        raise UsageError(
            f"--reward intrinsic: {env_id} has no body signals (its info lacks the key"
            f"{'s' if len(missing) > 1 else ''} {' and '.join(repr(k) for k in missing)}); the intrinsic reward "
            "runs on wisardq/SonarRobot-v0 and wisardq/EV3Robot-v0"
        )


@dataclass(frozen=True)
class Continuing:
    """``--steps``: one continuing episode of ``steps`` steps, epsilon annealed over ``decay_steps``."""

    steps: int
    decay_steps: int | None
    window: int


def _agent(env_id: str, env: Any, cfg: Any, seed_value: int) -> Any:
    from wisardq.hybrid import AutoWiSARDQAgent

    check_body_signals(env_id, env, cfg, seed_value)
    try:
        return AutoWiSARDQAgent(env.observation_space, env.action_space, cfg, seed=seed_value)
    except ValueError as e:
        raise UsageError(f"{env_id}: {e}") from None


def train_continuing(env_id: str, cfg: Any, seed_value: int, run: Continuing, eval_episodes: int,
                     env_args: dict[str, Any]) -> dict[str, Any]:  # fmt: skip
    """``--steps``: learn in one episode of ``run.steps`` steps (no time limit cuts it), then evaluate greedily."""
    env = _make(env_id, {**env_args, "max_episode_steps": run.steps})
    agent = _agent(env_id, env, cfg, seed_value)
    tr = agent.train_steps(env, run.steps, decay_steps=run.decay_steps, seed=seed_value)
    ev = agent.evaluate(_make(env_id, env_args), eval_episodes, seed=seed_value)
    w = min(run.window, run.steps)
    return {
        "seed": seed_value,
        "train_steps": run.steps,
        "decay_steps": run.decay_steps or run.steps,
        "train_wall_s": tr.wall_s,
        "resets": tr.resets,
        "first": tr.window(slice(0, w)),
        "last": tr.window(slice(run.steps - w, run.steps)),
        "eval_episodes": eval_episodes,
        "eval_mean_return": ev.mean_return,
        "eval_std_return": float(np.std(ev.returns)),
        **({"eval_hit_rate": ev.hit_rate} if ev.hits else {}),
        "states": agent.n_states,
        "model_bytes": agent.memory_bytes(),
    }


def train_and_evaluate(env_id: str, cfg: Any, seed_value: int, episodes: int, eval_episodes: int,
                       env_args: dict[str, Any]) -> dict[str, Any]:  # fmt: skip
    env = _make(env_id, env_args)
    agent = _agent(env_id, env, cfg, seed_value)
    tr = agent.train(env, episodes, seed=seed_value)
    ev = agent.evaluate(_make(env_id, env_args), eval_episodes, seed=seed_value)
    success = env_id.startswith("FrozenLake")
    figure = ev.success_rate if success else ev.mean_return
    return {
        "seed": seed_value,
        "train_episodes": episodes,
        "train_steps": int(sum(tr.lengths)),
        "train_wall_s": tr.wall_s,
        "episodes_needed": episodes_needed(tr.returns, cfg.target),
        "eval_episodes": eval_episodes,
        "eval_mean_return": ev.mean_return,
        "eval_std_return": float(np.std(ev.returns)),
        "eval_success_rate": ev.success_rate,
        "eval_figure": "success_rate" if success else "mean_return",
        "solved": None if cfg.target is None else bool(figure >= cfg.target),
        "states": agent.n_states,
        "model_bytes": agent.memory_bytes(),
        **({"train_hits": int(sum(tr.hits))} if tr.hits else {}),
        **({"eval_hit_rate": ev.hit_rate} if ev.hits else {}),  # hits per greedy step, where the env reports hits
        **({"train_mean_intrinsic_return": float(np.mean(tr.intrinsic_returns))} if tr.intrinsic_returns else {}),
        "train_returns": tr.returns,  # the environment's own (in both reward modes)
        **({"train_hits_per_episode": tr.hits} if tr.hits else {}),
        **({"train_intrinsic_returns": tr.intrinsic_returns} if tr.intrinsic_returns else {}),
    }


PER_EPISODE = ("train_returns", "train_hits_per_episode", "train_intrinsic_returns")  # not in the JSON summary


def run(args: argparse.Namespace) -> int:
    cfg = _config(args.env_id, _pairs(args.set, "--set"))
    if args.reward is not None:
        cfg = replace(cfg, reward=args.reward)
    env_args = _pairs(args.env_arg, "--env-arg")
    if args.robot is not None:
        if "robot" in env_args:
            raise UsageError(f"--robot {args.robot} and --env-arg robot=...: give the robot once")
        env_args["robot"] = args.robot
    if args.plot:
        from wisardq.output.plots import check_figure_file

        check_figure_file("--plot", Path(args.plot))  # before the training, not after it
    episodes = args.episodes or cfg.episodes
    eval_episodes = args.eval_episodes or cfg.eval_episodes
    check_body_signals(args.env_id, _make(args.env_id, env_args), cfg, args.seed)
    if args.steps is None and args.decay_steps is not None:
        raise UsageError("--decay-steps anneals over the steps of --steps; give --steps N too")
    if args.steps is not None:
        if args.episodes is not None:
            raise UsageError("--steps N learns in one continuing episode; it does not take --episodes")
        continuing = Continuing(args.steps, args.decay_steps, args.window)
        return _run_continuing(args, cfg, env_args, continuing, eval_episodes)
    results = _each_seed(args, f"{episodes} episodes",
                         lambda s: train_and_evaluate(args.env_id, cfg, s, episodes, eval_episodes, env_args))
    solved = [r["solved"] for r in results if r["solved"] is not None]
    summary = {
        "env_id": args.env_id,
        "reward": cfg.reward,
        "config": cfg.to_dict(),
        "env_args": env_args,
        "target": cfg.target,
        "seeds_solved": sum(solved) if solved else None,
        "seeds": [{k: v for k, v in r.items() if k not in PER_EPISODE} for r in results],
    }
    if args.plot:
        _plot(Path(args.plot), plot_title(cfg, args.env_id), results)
    if args.json:
        echo(json.dumps(summary, indent=1))
        return 0
    figure = results[0]["eval_figure"]
    echo(f"{args.env_id}, {cfg.state_maker} + {cfg.learner}: {episodes} training episodes, {eval_episodes} greedy "
         "evaluation episodes per seed")
    success = figure == "success_rate"
    hits = "eval_hit_rate" in results[0]
    if cfg.reward == "intrinsic":
        echo("learned from the intrinsic reward; returns below are the environment's own")
    echo(f"{'seed':>6} {'states':>6} {'bytes':>7} {'train s':>8} {'needed':>7} {'eval mean':>10} {'std':>8}"
          + (f" {'success':>8}" if success else "") + (f" {'hits/step':>9}" if hits else ""))  # fmt: skip
    for r in results:
        needed = "-" if r["episodes_needed"] is None else str(r["episodes_needed"])
        echo(f"{r['seed']:>6} {r['states']:>6} {r['model_bytes']:>7} {r['train_wall_s']:>8.1f} {needed:>7} "
              f"{r['eval_mean_return']:>10.3f} {r['eval_std_return']:>8.3f}"
              + (f" {r['eval_success_rate']:>8.3f}" if success else "")
              + (f" {r['eval_hit_rate']:>9.4f}" if hits else ""))  # fmt: skip
    if cfg.target is not None:
        echo(f"solved ({figure} >= {cfg.target}): {summary['seeds_solved']} of {len(results)} seeds")
    if args.plot:
        echo(f"learning curves: {args.plot}")
    return 0


def _each_seed(args: argparse.Namespace, what: str, train: Callable[[int], dict[str, Any]]) -> list[dict[str, Any]]:
    """``train(seed)`` for each of ``--seeds`` seeds from ``--seed``, saying which (off --json) on stderr."""
    results = []
    for s in range(args.seed, args.seed + args.seeds):
        if not args.json:
            echo(f"seed {s}: training {what} ...", file=sys.stderr, flush=True)
        results.append(train(s))
    return results


def _run_continuing(args: argparse.Namespace, cfg: Any, env_args: dict[str, Any], run_: Continuing,
                    eval_episodes: int) -> int:  # fmt: skip
    if args.plot:
        raise UsageError("--plot draws per-episode training returns; --steps has one episode (use --json)")
    results = _each_seed(args, f"{run_.steps} steps in one episode",
                         lambda s: train_continuing(args.env_id, cfg, s, run_, eval_episodes, env_args))
    if args.json:
        echo(json.dumps({"env_id": args.env_id, "reward": cfg.reward, "config": cfg.to_dict(), "env_args": env_args,
                         "steps": run_.steps, "window": run_.window, "seeds": results}, indent=1))  # fmt: skip
        return 0
    w = min(run_.window, run_.steps)
    echo(f"{args.env_id}, {cfg.state_maker} + {cfg.learner}: {run_.steps} steps in one episode, epsilon "
         f"{cfg.epsilon_start:g} -> {cfg.epsilon_end:g} over {run_.decay_steps or run_.steps} steps ({cfg.schedule})")
    robot = results[0]["first"]["hits"] is not None  # hits and forward moves: the robot environments
    echo(f"first, last: the first and last {w} steps" + ("; hits per step, forward share" if robot else
                                                          "; the environment's reward summed over them"))  # fmt: skip
    cols = ("first hits", "first fwd", "last hits", "last fwd") if robot else ("first reward", "last reward")
    echo(f"{'seed':>6} {'states':>6} {'train s':>8} {'resets':>6} " + " ".join(f"{c:>12}" for c in cols)
         + f" {'eval mean':>10}")  # fmt: skip
    for r in results:
        first, last = r["first"], r["last"]
        values = ([f"{first['hit_rate']:.2%}", f"{first['forward_share']:.1%}", f"{last['hit_rate']:.2%}",
                   f"{last['forward_share']:.1%}"] if robot else [f"{first['reward']:.1f}", f"{last['reward']:.1f}"])
        echo(f"{r['seed']:>6} {r['states']:>6} {r['train_wall_s']:>8.1f} {r['resets']:>6} "
             + " ".join(f"{v:>12}" for v in values) + f" {r['eval_mean_return']:>10.3f}")  # fmt: skip
    return 0


def plot_title(cfg: HybridConfig, env_id: str) -> str:
    """The --plot title: the pairing, the env and the reward that ran (it said "AutoWiSARD + Q-learning" always)."""
    reward = "its own reward" if cfg.reward == "table" else "the intrinsic reward"  # table: the env's reward
    return f"{cfg.state_maker} + {cfg.learner} on {env_id}, {reward} (training, with exploration)"


def _plot(path: Path, what: str, results: list[dict[str, Any]]) -> None:
    """The training curves of every seed; ``what`` names the pairing, the reward and the env (the title)."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7, 4))
    ax = fig.subplots()
    for r in results:
        y = np.asarray(r["train_returns"], dtype=float)
        w = min(CURVE_WINDOW, y.size)
        avg = np.convolve(y, np.ones(w) / w, mode="valid")
        ax.plot(np.arange(w, y.size + 1), avg, label=f"seed {r['seed']}", lw=1)
    ax.set_xlabel("training episode")
    ax.set_ylabel(f"return, mean of the last {CURVE_WINDOW}")
    ax.set_title(what, fontsize=10)
    ax.legend(fontsize=7)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
