"""Does a preset converge? Long runs on built-in and generated worlds, judged on the last cycles (issue 13).

For every preset and world, all seeds run together in the batched kernel from nothing; what counts
is the **last** ``window`` cycles: their hit rate and their forward share (successful forward
moves), averaged over seeds with a 95 % interval (:func:`~wisardq.experiments.common.mean_ci`).
The target of the ``nav`` presets is a hit rate <= 1 % and a forward share >= 85 % over the last
2,000 of 20,000 cycles (``benchmarks/learning.py`` runs it; tests run short versions).

The seeds and generated worlds here chose no constant: ``nav`` was calibrated on
:data:`~wisardq.experiments.seeds.NAV_CALIBRATION_SEEDS` in env1 and env2 only.
"""

from __future__ import annotations

import argparse
from dataclasses import asdict, dataclass

import numpy as np

from wisardq.baselines.episode import run_policy
from wisardq.baselines.policies import ReactivePolicy
from wisardq.config.presets import PRESETS, AgentConfig
from wisardq.experiments.common import Estimate, mean_ci
from wisardq.experiments.seeds import NAV_REPORT_SEEDS, NAV_WORLD_SEEDS
from wisardq.loop.session import Run, resolve_world, simulate_batch
from wisardq.output.metrics import coverage
from wisardq.robot import FORWARD
from wisardq.sim.world import World
from wisardq.sim.worldgen import generated_world

HIT_TARGET = 0.01
FORWARD_TARGET = 0.85

# The built-in worlds each robot can drive in (ev3-arena's passages are too narrow for sonar13).
BUILT_IN = {"sonar13": ("env1", "env2"), "ev3": ("ev3-arena", "env1", "env2")}
GENERATED_KINDS = ("rooms", "clutter", "corridors", "mixed")


@dataclass(frozen=True)
class Cell:
    """One preset in one world: per-seed figures of the last ``window`` cycles and their means."""

    preset: str
    world: str
    seeds: list[int]
    hit_rate: list[float]
    forward_share: list[float]
    coverage: list[float]
    states: list[int]

    def estimate(self, what: str) -> Estimate:
        return mean_ci(getattr(self, what))

    @property
    def meets_target(self) -> bool:
        return bool(np.mean(self.hit_rate) <= HIT_TARGET and np.mean(self.forward_share) >= FORWARD_TARGET)

    def to_dict(self) -> dict[str, object]:
        return asdict(self)


def add_held_out_arguments(ap: argparse.ArgumentParser) -> None:
    """The options every held-out learning benchmark takes: run length, judged window, how many of the
    held-out seeds (NAV_REPORT_SEEDS) and generated worlds (NAV_WORLD_SEEDS) to use."""
    ap.add_argument("--cycles", type=int, default=20_000)
    ap.add_argument("--window", type=int, default=2_000)
    ap.add_argument("--seeds", type=int, default=len(NAV_REPORT_SEEDS), help="first N held-out seeds")
    ap.add_argument("--worlds", type=int, default=len(NAV_WORLD_SEEDS), help="first N generated worlds")


def held_out_sets(args: argparse.Namespace) -> tuple[list[int], list[int]]:
    """(seeds, generated world seeds) the options of :func:`add_held_out_arguments` chose."""
    return list(NAV_REPORT_SEEDS)[: args.seeds], list(NAV_WORLD_SEEDS)[: args.worlds]


def generated_worlds(seeds: list[int] | range) -> list[World]:
    """Generated worlds, kinds in turn: world seed s gets kind ``GENERATED_KINDS[i % 4]``."""
    return [generated_world(s, GENERATED_KINDS[i % len(GENERATED_KINDS)]) for i, s in enumerate(seeds)]


def last_window(runs: list[Run], window: int) -> tuple[list[float], list[float]]:
    """Per run: hit rate and forward share of the last ``window`` cycles."""
    hits = [float(r.trace.hits[-window:].mean()) for r in runs]
    fwd = [float(((r.trace.actions[-window:] == FORWARD) & ~r.trace.hits[-window:]).mean()) for r in runs]
    return hits, fwd


def evaluate(
    preset: str, world: World, seeds: list[int], cycles: int, window: int, config: AgentConfig | None = None,
    label: str | None = None,
) -> Cell:
    """Run ``preset`` (or ``config``, with the preset's body) from nothing for ``cycles`` cycles on every
    seed; judge the last ``window``. ``label`` names the cell's row (default: the preset)."""
    if not 0 < window <= cycles:
        raise ValueError(f"window must be in [1, cycles={cycles}], got {window}")
    runs = simulate_batch(world, PRESETS[preset].robot, cycles, list(seeds), preset_name=preset, config=config)
    hits, fwd = last_window(runs, window)
    return Cell(
        preset=label or preset,
        world=world.name,
        seeds=list(seeds),
        hit_rate=hits,
        forward_share=fwd,
        coverage=[coverage(r) for r in runs],
        states=[r.agent.n_states for r in runs],
    )


def reactive_reference(robot: str, world: World, cycles: int, window: int) -> tuple[float, float]:
    """Hit rate and forward share of the reactive rule (docs/COMPARISON.md) in the last ``window`` cycles.

    A yardstick of how hard a world is with these sensors and actions: the rule has no randomness and
    the worlds a fixed start pose, so one run is every run.
    """
    fig = run_policy(ReactivePolicy, world, robot, cycles, seed=0, window=window)
    return fig.hit_rate, fig.forward_share


def worlds_for(robot: str, generated: list[World]) -> list[World]:
    return [resolve_world(name) for name in BUILT_IN[robot]] + generated
