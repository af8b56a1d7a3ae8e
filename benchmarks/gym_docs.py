"""docs/gym.md's measured tables: ``wisardq gym`` over seeds 0-4 with the presets' defaults.

Each run in :data:`RUNS` is one ``wisardq gym ... --seeds 5 --json --plot`` command; its JSON output,
with the command, the date, the commit and the machine's load, is kept as ``docs/gym/NAME.json``
(learning curves ``docs/gym/NAME.png``), and its table is the generated section ``gym-NAME`` of
docs/gym.md. FrozenLake's raw file also holds the best success rate any policy has on its map within
the time limit (finite-horizon value iteration on the environment's own transition table), which
says how near the greedy policies come to it.

    .venv/bin/python benchmarks/gym_docs.py --out docs/gym --into docs/gym.md --jobs 2
        # runs every command (two at a time), writes the raw JSON and PNG, rewrites the sections
    .venv/bin/python benchmarks/gym_docs.py --from-json docs/gym --into docs/gym.md
        # rewrites the sections from the committed raw JSON without running
"""

from __future__ import annotations

import argparse
import contextlib
import datetime as dt
import json
import os
import platform
import shlex
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from wisardq.errors import UsageError
from wisardq.output import docsection

ROOT = Path(__file__).resolve().parents[1]
SEEDS = 5
CURVE_WINDOW = 100  # as wisardq.cli.commands.gym.CURVE_WINDOW: "episodes needed" averages this many returns


@dataclass(frozen=True)
class Run:
    """One ``wisardq gym`` command whose table is a generated section of docs/gym.md."""

    name: str  # docs/gym/NAME.json, section gym-NAME
    env_id: str
    sets: tuple[str, ...] = ()  # --set KEY=VALUE beyond the preset
    caption: str = ""

    def args(self, plot: Path) -> list[str]:
        sets = [a for s in self.sets for a in ("--set", s)]
        return ["gym", self.env_id, "--seeds", str(SEEDS), *sets, "--json", "--plot", _shown(plot)]


RUNS = (
    Run("frozenlake", "FrozenLake-v1", caption="the preset: one class per cell"),
    Run("cartpole", "CartPole-v1", caption="the preset: 6 x 3 thermometer cells"),
    Run(
        "cartpole-paper-window",
        "CartPole-v1",
        ("resolution=[0,0,8,8]", "w_min=0.7", "w_max=0.87", "max_classes=256"),
        caption="the paper's window with a finer thermometer: AutoWiSARD merges patterns into classes",
    ),
)
COMMAND = "python benchmarks/gym_docs.py --from-json docs/gym --into docs/gym.md"


def _shown(path: Path) -> str:
    """``path`` as the command line shows it: relative to the repository where it lies inside."""
    try:
        return str(path.resolve().relative_to(ROOT))
    except ValueError:
        return str(path)


def machine() -> dict[str, Any]:
    cpu = platform.processor()
    with contextlib.suppress(OSError, StopIteration):  # no /proc/cpuinfo, or no model name in it
        cpu = next(ln.split(":", 1)[1].strip() for ln in Path("/proc/cpuinfo").read_text().splitlines()
                   if ln.startswith("model name"))  # fmt: skip
    return {"cpu": cpu, "cores": os.cpu_count(), "python": platform.python_version(),
            "loadavg_1min": os.getloadavg()[0]}  # fmt: skip


def frozenlake_optimum(env_id: str = "FrozenLake-v1") -> dict[str, Any]:
    """The highest probability of reaching the goal within the time limit, over all policies.

    Finite-horizon value iteration on the environment's transition table ``P``: V_0 = 0,
    V_t(s) = max_a sum_{p, s'} p * (r + V_{t-1}(s') if s' is not terminal else r), rewards 1 at the goal only.
    """
    import gymnasium as gym

    env = gym.make(env_id)
    limit = gym.spec(env_id).max_episode_steps
    assert limit is not None, f"{env_id} has no time limit: the optimum would be over an unbounded horizon"
    horizon = int(limit)
    u: Any = env.unwrapped
    v = [0.0] * len(u.P)
    for _ in range(horizon):
        v = [max(sum(p * (r + (0.0 if done else v[s2])) for p, s2, r, done in u.P[s][a]) for a in u.P[s])
             for s in range(len(u.P))]  # fmt: skip
    start = int(env.reset(seed=0)[0])
    rows, cols = u.desc.shape
    return {"success": v[start], "horizon": horizon, "map": f"{rows}x{cols}", "slippery": bool(u.spec.kwargs.get(
        "is_slippery", True))}  # fmt: skip


def measure(run: Run, out: Path) -> dict[str, Any]:
    """Run ``run``'s command; its raw record (the JSON output and where and when it ran)."""
    argv = run.args(out / f"{run.name}.png")
    exe = str(Path(sys.executable).with_name("wisardq"))
    head = {"date": dt.datetime.now(dt.timezone.utc).strftime("%Y-%m-%dT%H:%MZ"), "machine": machine()}
    commit = subprocess.run(["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True, text=True).stdout.strip()
    t0 = time.perf_counter()
    proc = subprocess.run([exe, *argv], cwd=ROOT, capture_output=True, text=True, check=True)
    raw: dict[str, Any] = {
        "name": run.name,
        "command": "wisardq " + shlex.join(argv),
        "generated_by": "python benchmarks/gym_docs.py " + shlex.join(sys.argv[1:]),
        "commit": commit,
        **head,
        "wall_s": round(time.perf_counter() - t0, 1),
        "loadavg_1min_end": os.getloadavg()[0],
        "curve_window": CURVE_WINDOW,
        "output": json.loads(proc.stdout),
    }
    raw["encoder"] = encoder_of(run.env_id, raw["output"]["config"])
    if run.env_id.startswith("FrozenLake"):
        raw["optimum"] = frozenlake_optimum(run.env_id)
    return raw


def encoder_of(env_id: str, cfg: dict[str, Any]) -> dict[str, Any]:
    """The observation space and the agent's encoder for it under ``cfg`` (as AutoWiSARDQAgent makes it)."""
    import gymnasium as gym

    from wisardq.hybrid import make_encoder

    space = gym.make(env_id).observation_space
    bounds = None if cfg["bounds"] is None else [None if b is None else tuple(b) for b in cfg["bounds"]]
    enc = make_encoder(space, cfg["resolution"], bounds, cfg["copies"])
    return {"space": str(space), "kind": type(enc).__name__, "bits": enc.bits}


# ------------------------------------------------------------------------------------- render


def _num(v: float) -> str:
    return f"{v:,.0f}"


def _range(values: list[int]) -> str:
    lo, hi = min(values), max(values)
    return _num(lo) if lo == hi else f"{_num(lo)}-{_num(hi)}"


def render(raw: dict[str, Any]) -> str:
    """Section ``gym-NAME``: the command, where it ran, the per-seed table and the seeds that reached the target."""
    out, m = raw["output"], raw["machine"]
    cfg, seeds = out["config"], out["seeds"]
    success = seeds[0]["eval_figure"] == "success_rate"
    target = out["target"]
    shown_target = f"{target:.2f}" if success else f"{target:.0f}"
    shown = raw["command"].replace(" --json", "").split(" --plot ")[0]
    lines = [
        f"`{shown}`: {cfg['episodes']:,} training and {cfg['eval_episodes']:,} greedy evaluation episodes per seed. "
        f"Raw: [docs/gym/{raw['name']}.json](gym/{raw['name']}.json), learning curves "
        f"[{raw['name']}.png](gym/{raw['name']}.png); run {raw['date']} at commit {raw['commit'][:10]} on "
        f"{m['cores']} cores ({m['cpu']}) shared with other jobs (1-minute load average {m['loadavg_1min']:.2f} at "
        f"the start, {raw['loadavg_1min_end']:.2f} at the end), so the training seconds are upper bounds.",
        "",
    ]
    window = raw["curve_window"]
    needed = f"training episodes until the {window}-episode training average reached {shown_target}"
    if success:
        lines += [f"| seed | greedy success | {needed} | states | model bytes | training s |",
                  "|---|---|---|---|---|---|"]  # fmt: skip
    else:
        lines += [f"| seed | mean eval return (std) | {needed} | training steps | states | model bytes | training s |",
                  "|---|---|---|---|---|---|---|"]  # fmt: skip
    for s in seeds:
        reached = "not reached" if s["episodes_needed"] is None else _num(s["episodes_needed"])
        tail = f"{s['states']} | {s['model_bytes']:,} | {s['train_wall_s']:.1f} |"
        if success:
            lines.append(f"| {s['seed']} | {s['eval_success_rate']:.3f} | {reached} | {tail}")
        else:
            lines.append(f"| {s['seed']} | {s['eval_mean_return']:.1f} ({s['eval_std_return']:.1f}) | {reached} "
                         f"| {s['train_steps']:,} | {tail}")  # fmt: skip
    solved = out["seeds_solved"]
    figure = "greedy success" if success else "mean eval return"
    reached_at = [s["episodes_needed"] for s in seeds if s["episodes_needed"] is not None]
    summary = f"**{solved} of {len(seeds)} seeds: {figure} ≥ {shown_target}**"
    if reached_at:
        summary += (f"; the training average reached {shown_target} in {len(reached_at)} of {len(seeds)} seeds, "
                    f"after {_range(reached_at)} episodes")  # fmt: skip
    lines += ["", summary + f"; {_range([s['states'] for s in seeds])} states."]
    if "optimum" in raw:
        o = raw["optimum"]
        lines.append(f"The best policy on this map ({o['map']}, {'slippery' if o['slippery'] else 'not slippery'}) "
                     f"succeeds with probability {o['success']:.3f} within {o['horizon']} steps (finite-horizon value "
                     "iteration on the environment's transition table).")  # fmt: skip
    return "\n".join(lines) + "\n"


# Box dimensions' names and units, where known (Gymnasium's CartPole-v1 documentation).
DIMENSIONS = {"CartPole-v1": (("cart position", "m"), ("cart velocity", "m/s"), ("pole angle", "rad"),
                              ("pole angular velocity", "rad/s"))}  # fmt: skip
PRESETS_SECTION = "gym-presets"


def _encoder(env_id: str, cfg: dict[str, Any], enc: dict[str, Any]) -> str:
    if enc["kind"] == "DiscreteEncoder":
        return f"one-hot, {enc['bits']} bits"
    if enc["kind"] != "BoxEncoder":
        return f"{enc['space']}, {enc['bits']} bits"
    res = cfg["resolution"]
    names = DIMENSIONS.get(env_id, tuple((f"dimension {i}", "") for i in range(len(res))))
    bounds = cfg["bounds"] or [None] * len(res)
    dims = zip(names, res, bounds, strict=True)
    kept = [f"{n} {r} bits" + ("" if b is None else f" on ±{b[1]} {u}".rstrip()) for (n, u), r, b in dims if r]
    dropped = [n for (n, _), r in zip(names, res, strict=True) if not r]
    return "thermometer: " + ", ".join(kept + ([f"{', '.join(dropped)} 0 bits"] if dropped else []))


def _cells(cfg: dict[str, Any], enc: dict[str, Any]) -> str:
    """Why the preset's window makes the agent a table: the cells it can tell apart."""
    if enc["kind"] == "DiscreteEncoder":
        rams = -(-enc["bits"] // cfg["tuple_size"])
        return (f"{enc['bits']} one-hot bits in {rams} RAMs of {cfg['tuple_size']}: two cells differ in 2 bits, so at "
                f"most {rams - 1} of {rams} RAMs respond, below W_min = {cfg['w_min']} × {rams} = "
                f"{cfg['w_min'] * rams:.1f}, and every cell becomes its own class")  # fmt: skip
    levels = [r + 1 for r in cfg["resolution"] if r]  # a thermometer of r bits has r + 1 codes
    cells = 1
    for n in levels:
        cells *= n
    return f"{' × '.join(map(str, levels))} = {cells} thermometer cells"


def presets(raws: dict[str, dict[str, Any]]) -> str:
    """Section ``gym-presets``: the configurations the preset runs above used (their raw ``config``)."""
    lines = ["| env | encoder | window (w_min / w_max) | alpha | gamma | epsilon | training episodes | eval episodes |",
             "|---|---|---|---|---|---|---|---|"]  # fmt: skip
    why = []
    for run in RUNS:
        if run.sets:
            continue
        raw = raws[run.name]
        c, env = raw["output"]["config"], run.env_id
        alpha = f"{c['alpha']}" + ("" if c["alpha_end"] is None else f" → {c['alpha_end']}")
        eps = f"{c['epsilon_start']} → {c['epsilon_end']} {c['schedule']} over {c['decay_episodes']:,}"
        lines.append(f"| {env} | {_encoder(env, c, raw['encoder'])} | {c['w_min']} / {c['w_max']} | {alpha} "
                     f"| {c['gamma']} | {eps} | {c['episodes']:,} | {c['eval_episodes']:,} |")  # fmt: skip
        why.append(f"{env}: {_cells(c, raw['encoder'])}.")
    return "\n".join([*lines, "", *why]) + "\n"


def section(run: Run) -> str:
    return f"gym-{run.name}"


def write_sections(raws: dict[str, dict[str, Any]], files: list[Path]) -> int:
    """Rewrite every run's section in each of ``files``; exit 2 naming the file when one lacks a section."""
    try:
        for f in files:
            text = f.read_text()
            for run in RUNS:
                text = docsection.replace(text, section(run), render(raws[run.name]), COMMAND, source=str(f))
            text = docsection.replace(text, PRESETS_SECTION, presets(raws), COMMAND, source=str(f))
            f.write_text(text)  # only once every section was found: a refused file is left as it was
    except (OSError, UsageError) as e:
        print(f"--into: {e}", file=sys.stderr)
        return 2
    return 0


def load(folder: Path) -> dict[str, dict[str, Any]]:
    """The committed raw records, run name -> record."""
    return {run.name: json.loads((folder / f"{run.name}.json").read_text()) for run in RUNS}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", type=Path, help="run every command; write NAME.json and NAME.png here")
    ap.add_argument("--from-json", type=Path, metavar="DIR", help="do not run: take the raw NAME.json files in DIR")
    ap.add_argument("--jobs", type=int, default=1, choices=(1, 2), help="runs at a time (default 1)")
    ap.add_argument("--into", type=Path, nargs="+", default=[], help="rewrite the gym-NAME sections of these files")
    args = ap.parse_args(argv)
    if (args.out is None) == (args.from_json is None):
        print("expected one of --out DIR (run) or --from-json DIR (render only)", file=sys.stderr)
        return 2
    if args.from_json is not None:
        try:
            raws = load(args.from_json)
        except (OSError, json.JSONDecodeError) as e:
            print(f"--from-json {args.from_json}: {e}", file=sys.stderr)
            return 2
    else:
        args.out.mkdir(parents=True, exist_ok=True)
        raws = {}
        with ThreadPoolExecutor(max_workers=args.jobs) as pool:
            for raw in pool.map(lambda r: measure(r, args.out), RUNS):
                (args.out / f"{raw['name']}.json").write_text(json.dumps(raw, indent=1) + "\n")
                raws[raw["name"]] = raw
                print(f"{raw['command']}: {raw['wall_s']} s", file=sys.stderr, flush=True)
    for run in RUNS:
        print(f"## {section(run)}\n{render(raws[run.name])}")
    print(f"## {PRESETS_SECTION}\n{presets(raws)}")
    return write_sections(raws, args.into)


if __name__ == "__main__":
    sys.exit(main())
