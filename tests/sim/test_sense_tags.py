"""A fused rollout compiled for one sensor model (rollout.SENSE_*) runs exactly as the one that picks
the model at run time, for every model; and run_batch picks the model its robots use."""

import numpy as np
import pytest
from harness.bench import poly_world

from wisardq.agent import SelfLearningAgent
from wisardq.config.presets import preset, preset_body
from wisardq.loop import rollout as R
from wisardq.sim.robot import SimRobot
from wisardq.sim.world import load_world

CASES = {
    "rays, small world": ("env1", "sonar13", "paper-sim", R.SENSE_RAYS_FAN),
    "rays, large world": ("poly1000", "sonar13", "paper-sim", R.SENSE_RAYS_GRID),
    "cones": ("env1", "sonar13", "nav", R.SENSE_CONES),
    "ev3": ("ev3-arena", "ev3", "paper-ev3", R.SENSE_EV3),
}


def batch(world_name: str, kind: str, preset_name: str, n: int = 3) -> tuple:
    world = poly_world(1000) if world_name == "poly1000" else load_world(world_name)
    agents = [SelfLearningAgent(preset(preset_name).with_seed(s)) for s in range(n)]
    robots = [SimRobot(world, kind, seed=s, **preset_body(preset_name)) for s in range(n)]
    return world, R.AgentArrays.stack(agents, robots)


@pytest.mark.parametrize("case", list(CASES))
def test_a_model_tag_runs_as_the_run_time_choice(case, monkeypatch):
    world_name, kind, preset_name, tag = CASES[case]
    world, arrays = batch(world_name, kind, preset_name)
    assert R.sense_tag(world.index, arrays.rows) is tag
    tagged = R.run_batch(world.index, arrays, 300)
    world, arrays_any = batch(world_name, kind, preset_name)
    monkeypatch.setattr(R, "sense_tag", lambda *a: R.SENSE_ANY)
    generic = R.run_batch(world.index, arrays_any, 300)
    for field in ("states", "events", "actions", "hits", "rewards", "poses", "scores"):
        assert np.array_equal(getattr(tagged, field), getattr(generic, field)), field
    assert np.array_equal(arrays.tables, arrays_any.tables)
    assert tagged.hits.any() or tagged.states.max() > 0  # the runs did something


def test_a_mixed_batch_chooses_at_run_time():
    world, rays = batch("env1", "sonar13", "paper-sim", 2)
    _, cones = batch("env1", "sonar13", "nav", 2)
    rows = np.concatenate([rays.rows, cones.rows])
    assert R.sense_tag(world.index, rows) is R.SENSE_ANY
