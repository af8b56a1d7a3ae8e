"""The paper's figures, reproduced over held-out seeds, and proof that the robot learns (issue 3, "Show").

The bands run on ``TEST_SEEDS`` (2000-2099), disjoint from the seeds that calibrated the constants
(0-9, 0-19) and from the report's (1000-1199). A row's ``ok`` is the report's verdict: the 95 %
interval of the figure lies inside the paper's target band (docs/calibration.md).
"""

import numpy as np
import pytest

from wisardq.experiments import env1, env2, ev3, learning
from wisardq.experiments.seeds import TEST_SEEDS
from wisardq.loop.session import resolve_world, simulate_batch

SEEDS = list(TEST_SEEDS)


@pytest.fixture(scope="module")
def env1_runs():
    return env1.simulate(SEEDS)


def test_env1_states_like_figure_11(env1_runs, tmp_path):
    states = [r.agent.n_states for r in env1_runs]
    assert 12 <= np.median(states) <= 25  # paper: 17 states in the first 500 cycles
    row = env1.run(SEEDS, tmp_path, env1_runs).rows[0]
    assert row.ok, row.reason  # and the median's 95 % interval is inside [12, 25]


def test_env2_new_states_like_figure_13(env1_runs, tmp_path):
    new = env2.run(SEEDS, tmp_path, env1_runs).rows[0]
    assert new.ok, new.reason  # paper: 3 new states; the median's interval must be inside [1, 8]


@pytest.fixture(scope="module")
def ev3_rows(tmp_path_factory):
    return {r.quantity: r for r in ev3.run(SEEDS, tmp_path_factory.mktemp("ev3")).rows}


def test_ev3_states_like_figure_17(ev3_rows):
    states = ev3_rows["states classified"]
    assert states.ok, states.reason  # paper: 6; the median's interval must be inside [4, 10]


def test_ev3_hit_rate_like_figure_18(ev3_rows):
    """The paper's target (mean hit rate <= 6.4 %) does NOT hold on held-out seeds; this asserts what does.

    Calibration seeds 0-9 gave a mean of 4.5 %, but held-out seeds give about 6.8 % (report seeds
    1000-1199: 6.8 % [6.2, 7.5]; test seeds: 6.8 %): the simulated EV3 hits about as often as the
    paper's robot (6.4 %), not less. The band is the held-out mean +- 1.7 points (about two
    interval half-widths at 100 seeds); REPORT.md compares it with the paper's 6.4 %.
    """
    rate = ev3_rows["hit rate"]
    assert rate.estimate is not None
    assert 5.0 <= rate.estimate.value <= 8.5, rate.ours
    assert not rate.ok  # documented finding: if the target starts holding, update README and REPORT


@pytest.mark.parametrize(("world", "kind"), learning.WORLDS)
def test_the_robot_learns(world, kind):
    runs = simulate_batch(resolve_world(world), kind, learning.CYCLES, SEEDS)
    first, last, forward = learning.rates(runs)
    assert last < first  # fewer hits at the end than at the start
    assert forward >= 0.5  # and it travels: half the late cycles are successful forward moves
