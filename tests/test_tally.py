"""RunTally: a run's metrics counted chunk by chunk equal those of its whole trace (bounded memory, issue 15)."""

import numpy as np
import pytest

from wisardq.loop import tally as T
from wisardq.loop.session import resolve_world, simulate
from wisardq.loop.tally import RunTally


def synthetic_trace(cycles: int, seed: int) -> dict[str, np.ndarray]:
    """A per-cycle record with the shapes of a run: n rows of actions/hits, n + 1 of the rest."""
    rng = np.random.default_rng(seed)
    n = cycles + 1
    poses = np.column_stack([rng.uniform(0, 6, n), rng.uniform(0, 4, n), rng.uniform(-180, 180, n)])
    return {
        "events": rng.integers(0, 3, cycles + 1),
        "n_classes": np.maximum.accumulate(rng.integers(1, 40, cycles + 1)),
        "actions": rng.integers(0, 3, cycles),
        "hits": rng.random(cycles) < 0.3,
        "poses": poses,
        "scores": rng.integers(-1, 11, cycles + 1),
    }


def tallied(trace: dict[str, np.ndarray], cycles: int, cuts: list[int]) -> RunTally:
    t = RunTally.empty(cycles, np.ones((16, 24), dtype=bool), 0.25, 10)
    done = 0
    for end in [*cuts, cycles]:
        # a chunk's rows as the rollout gives them: row 0 repeats the last row of the chunk before
        t.add(trace["events"][done : end + 1], trace["n_classes"][done : end + 1], trace["actions"][done:end],
              trace["hits"][done:end], trace["poses"][done : end + 1], trace["scores"][done : end + 1])  # fmt: skip
        done = end
    return t


@pytest.mark.parametrize("seed", range(4))
def test_any_chunking_gives_the_same_tally(monkeypatch, seed):
    # small limits, so that curves and the path are downsampled and the hit marks overflow and thin out
    monkeypatch.setattr(T, "MAX_CURVE_POINTS", 700)
    monkeypatch.setattr(T, "MAX_PATH_POINTS", 501)
    monkeypatch.setattr(T, "MAX_HIT_POINTS", 64)
    cycles = 5000 + seed * 777
    trace = synthetic_trace(cycles, seed)
    whole = tallied(trace, cycles, [])
    rng = np.random.default_rng(seed + 10)
    pieces = tallied(trace, cycles, sorted(rng.choice(np.arange(1, cycles), size=40, replace=False).tolist()))
    for f in RunTally.ARRAYS:
        assert np.array_equal(getattr(whole, f), getattr(pieces, f)), f
    # and the tally says what the trace says
    fwd = (trace["actions"] == 0) & ~trace["hits"]
    at = T.curve_points(cycles)
    assert at.size == 700 and at[-1] == cycles
    assert int(whole.hits[0]) == trace["hits"].sum() and int(whole.forward[0]) == fwd.sum()
    assert whole.hits_curve.tolist() == np.cumsum(trace["hits"])[at - 1].tolist()
    assert whole.states_curve.tolist() == trace["n_classes"][at].tolist()
    assert np.array_equal(whole.path, trace["poses"][T.path_rows(cycles)])
    kept, k = whole.hit_meta.tolist()
    hit_xy = trace["poses"][1:][trace["hits"]][:, :2]
    assert kept <= 64 and k > 1 and np.array_equal(whole.hit_points, hit_xy[::k])


def test_a_tally_never_takes_more_cycles_than_the_run():
    t = RunTally.empty(10, np.ones((2, 2), dtype=bool), 0.25, 10)
    trace = synthetic_trace(11, 0)
    with pytest.raises(ValueError, match="more than the run's 10"):
        t.add(trace["events"], trace["n_classes"], trace["actions"], trace["hits"], trace["poses"], trace["scores"])


def test_the_memory_of_a_tally_does_not_grow_with_the_run():
    world = resolve_world("env1")
    sizes = [sum(a.nbytes for a in RunTally.for_run(c, world, 0.1, 10).arrays().values()) for c in (10**6, 10**12)]
    assert sizes[0] == sizes[1] < 8 * 2**20


def test_a_streamed_run_has_the_metrics_of_its_whole_trace():
    from wisardq.output import metrics

    world = resolve_world("env1")
    run = simulate(world, "sonar13", 3000, 5)
    from wisardq.loop.session import Session

    session = Session.start(world, "sonar13", 3000, [5], streamed=True)
    while not session.finished:
        session.advance(700)
    session.sync()
    streamed = metrics.from_tally(session.robot_runs[0].tally, session.robots[0], session.agents[0], preset=run.preset,
                                  seed=5, states_before=0, world_name="env1")  # fmt: skip
    assert streamed == metrics.compute(run, world_name="env1")
