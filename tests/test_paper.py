"""The paper's figures, reproduced over seeds, and proof that the robot learns (issue 3, "Show")."""

import numpy as np
import pytest

from wisardq.experiments import env1, env2, ev3, learning
from wisardq.runner import resolve_world, simulate_batch

SEEDS = list(range(10))


@pytest.fixture(scope="module")
def env1_runs():
    return env1.simulate(SEEDS)


def test_env1_states_like_figure_11(env1_runs):
    states = [r.agent.n_states for r in env1_runs]
    assert 12 <= np.median(states) <= 25  # paper: 17 states in the first 500 cycles


def test_env2_new_states_like_figure_13(env1_runs, tmp_path):
    result = env2.run(SEEDS, tmp_path, env1_runs)
    new = result.rows[0]
    assert new.ok, new.ours  # paper: 3 new states; median must be in [1, 8]


def test_ev3_states_and_hits_like_figures_17_18(tmp_path):
    rows = {r.quantity: r for r in ev3.run(SEEDS, tmp_path).rows}
    assert rows["states classified"].ok, rows["states classified"].ours  # paper: 6, median in [4, 10]
    assert rows["hits"].ok, rows["hits"].ours  # paper: 16 hits in 250 cycles (6.4 %)


@pytest.mark.parametrize(("world", "kind"), learning.WORLDS)
def test_the_robot_learns(world, kind):
    runs = simulate_batch(resolve_world(world), kind, learning.CYCLES, list(range(20)))
    first, last, forward = learning.rates(runs)
    assert last < first  # fewer hits at the end than at the start
    assert forward >= 0.5  # and it travels: half the late cycles are successful forward moves
