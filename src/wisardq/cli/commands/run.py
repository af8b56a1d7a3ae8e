"""``wisardq run``: the main job - a robot that knows nothing learns to wander without hitting.

Writes a run folder with ``metrics.json``, ``knowledge.json`` and the paper's figures:
``trace.png`` (Figures 10, 12), ``states.png`` (11, 13, 17), ``hits.png`` (18), ``patterns.png`` (9).

``--set KEY=VALUE`` (repeatable) changes one parameter of the preset, with the keys of a sweep
spec (docs/sweeps.md), e.g. ``--set qlearning.epsilon=0 --set robot.spin_deg=45``. The preset and
the settings are recorded in metrics.json and knowledge.json. A run from ``--knowledge FILE``
keeps the agent the file holds: its preset and settings carry over (robot.* ones apply to the
robot again), ``--set`` may change robot.* keys only, and an agent key or a ``--preset`` that
contradicts the file is refused. It runs on the robot it was learned on; ``--set
knowledge.other_robot=true`` (a permission, never recorded) lets it run on another robot of its kind
and pattern length (docs/robots.md). ``--resume`` keeps the settings the run was started with.

Ctrl-C (SIGINT) or SIGTERM stops a run between two chunks: it saves a checkpoint into the run
folder (or ``.DIR.replacing`` when it replaces one) and exits 130 or 143; ``--resume DIR`` finishes
it. Memory does not grow with ``--cycles``: metrics and figures are tallied as the run goes.

``--record run.gif`` (or ``.mp4``, ``.mcap``) also records the run: a frame every ``--record-stride``
cycles of the world, the path, the rays, the pattern, the state and its Q-values, streamed to the
file as the run goes (docs/recording.md). ``--trace`` keeps every cycle, sensor readings included,
for ``wisardq replay DIR``. On an empty numba cache the first run says that it compiles its kernels.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections import Counter
from pathlib import Path
from typing import Any

from wisardq.cli import echo
from wisardq.cli.argtypes import positive_int, seed
from wisardq.cli.recording import CompileNotice, add_record_arguments, record_spec
from wisardq.cli.stopping import StopRequests, exit_code
from wisardq.config.presets import PRESETS
from wisardq.errors import UsageError
from wisardq.output.single_run import RunRequest, RunResult, resume_folder, run_to_folder
from wisardq.rl.intrinsic import REWARD_MODES
from wisardq.sim.robot_file import builtin_robots


def add_parser(sub: Any) -> None:
    p = sub.add_parser(
        "run",
        help="run the self-learning robot in a world and write its figures",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--world", help="built-in world name or YAML path (default: env1 for sonar13, ev3-arena for ev3)")
    p.add_argument("--robot", default="sonar13", metavar="NAME|FILE.yaml",
                   help="robot body, sensors and encoding: a built-in robot (wisardq robots: "
                   f"{', '.join(builtin_robots())}) or a robot file (docs/robots.md); default sonar13")  # fmt: skip
    p.add_argument("--preset", choices=sorted(PRESETS), help="learning preset (default: the robot's paper preset)")
    p.add_argument("--cycles", type=positive_int, help="cycles to run (default 500 for sonar13, 250 for ev3)")
    p.add_argument("--seed", type=seed, default=0, help="seed of the whole run (default 0)")
    p.add_argument(
        "--set",
        action="append",
        dest="settings",
        metavar="KEY=VALUE",
        help="change one parameter of the preset, e.g. qlearning.epsilon=0 (repeatable; the keys of a sweep spec, "
        "docs/sweeps.md)",
    )
    p.add_argument("--reward", choices=REWARD_MODES,
                   help="table: the preset's reward table (Tables 2 and 5, default); intrinsic: the robot's own "
                   "signals, no table (docs/rewards.md; the same as --set reward=intrinsic)")  # fmt: skip
    p.add_argument("--knowledge", metavar="FILE", help="start from a knowledge file learned before")
    p.add_argument("--out", metavar="DIR",
                   help="run folder (default runs/WORLD-ROBOT-PRESET-seedS, with the reward and the pairing when "
                   "they are not the paper's, e.g. runs/env1-sonar13-nav-intrinsic-leader+q-lambda-seed0)")  # fmt: skip
    p.add_argument("--overwrite", action="store_true",
                   help="replace an existing run folder (only once the new one is complete)")
    p.add_argument(
        "--checkpoint-every",
        type=positive_int,
        metavar="N",
        help="save a checkpoint every N cycles into the run folder (crash-safe; see --resume)",
    )
    p.add_argument("--resume", metavar="DIR", help="continue a checkpointed run that was interrupted")
    p.add_argument("--trace", action="store_true",
                   help="also write the per-cycle trace, with the sensor readings, into DIR/trace/, streamed in chunks "
                   "(177 bytes a cycle for sonar13, 97 for ev3); `wisardq replay DIR` plays it back")
    add_record_arguments(p)
    p.add_argument("--quiet", action="store_true", help="no progress bar and no summary")
    p.add_argument("--json", action="store_true", help="print metrics.json to stdout")
    p.set_defaults(func=run)


def score_line(m: dict[str, Any]) -> str:
    """'r=15: 480, r=13: 12, ...': the non-empty bins of the score histogram, best score first."""
    hist = m["score_histogram"]
    return ", ".join(f"r={r}: {n}" for r, n in reversed(list(enumerate(hist))) if n) or "-"


def sizes_line(sizes: list[int]) -> str:
    """How many classes hold 1, 2, ... patterns."""
    counts = Counter(sizes)
    return ", ".join(f"{n} of {k} pattern{'s' if k != 1 else ''}" for k, n in sorted(counts.items())) or "-"


def summary(m: dict[str, Any], out: Path) -> str:
    rows = [
        ("world / robot / preset", f"{m['world']} / {m['robot']} / {m['preset']}"),
        ("pairing / reward", f"{m['pairing']} / {m['reward']}"),
        ("cycles, seed", f"{m['cycles']}, {m['seed']}"),
        ("states (new this run)", f"{m['states']} ({m['new_states']})"),
        ("hits (rate)", f"{m['hits']} ({m['hit_rate']:.1%})"),
        ("forward moves (share)", f"{m['forward_moves']} ({m['forward_share']:.1%})"),
        ("distance, coverage", f"{m['distance_m']:.2f} m, {m['coverage']:.1%} of free cells"),
        ("events", ", ".join(f"{k} {v}" for k, v in m["events"].items())),
        ("winning scores", score_line(m)),
        ("class sizes", sizes_line(m["class_sizes"])),
        ("run folder", str(out)),
    ]
    width = max(len(k) for k, _ in rows)
    return "\n".join(f"{k:<{width}}  {v}" for k, v in rows)


def request(args: argparse.Namespace) -> RunRequest:
    """The run the command line asks for."""
    return RunRequest(world=args.world, robot=args.robot, preset=args.preset, cycles=args.cycles, seed=args.seed,
                      settings=tuple(args.settings or ()), reward=args.reward, knowledge=args.knowledge, out=args.out,
                      overwrite=args.overwrite, checkpoint_every=args.checkpoint_every, trace=bool(args.trace),
                      progress=not (args.quiet or args.json), record=record_spec(args))  # fmt: skip


def run(args: argparse.Namespace) -> int:
    stop = StopRequests()  # SIGINT and SIGTERM stop the run between two chunks (wisardq.cli.stopping)
    if args.resume:
        if args.settings or args.reward:
            raise UsageError("--set or --reward with --resume: a resumed run keeps the settings it was started with")
        if record_spec(args) is not None:
            raise UsageError("--record with --resume: a recording starts with the run (record a new run)")
        result = resume_folder(args.resume, progress=not (args.quiet or args.json), stop=stop)
    else:
        result = run_to_folder(request(args), stop, CompileNotice("run"))
    return report(args, result, stop)


def report(args: argparse.Namespace, result: RunResult, stop: StopRequests) -> int:
    """What the run says when it ends, and its exit code: 130 or 143 for a run a signal stopped."""
    out = result.out
    if result.status == "cleared":
        echo(f"wisardq run --resume {out}: the run had finished and was stopped while it cleared its checkpoint; "
             "cleared it", file=sys.stderr)  # fmt: skip
        return 0
    recording = "" if result.recording is None else f"recording: {result.recording} ({result.frames:,} frames)"
    if recording and result.status != "finished" and not args.quiet:
        echo(f"wisardq run: {recording}", file=sys.stderr)
    if result.status == "stopped":
        echo(f"wisardq run: {stop.name}: stopped after {result.done:,} of {result.cycles:,} cycles; checkpoint "
             f"saved, continue with: wisardq run --resume {out}", file=sys.stderr)  # fmt: skip
        return exit_code(stop.signum or 0)
    if result.status == "stopped-at-end":
        echo(f"wisardq run: {stop.name} while the results were written: they are complete in {out}", file=sys.stderr)
        return exit_code(stop.signum or 0)
    m: dict[str, Any] = result.metrics or {}
    if args.json:
        echo(json.dumps(m, indent=1))
    elif not args.quiet:
        echo(summary(m, out))
        echo(f"figures: {out}/trace.png, states.png, hits.png, patterns.png")
        if recording:
            echo(recording)
    return 0
