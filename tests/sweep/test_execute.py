"""Chunks of mixed settings give the same rows as single-setting simulate_batch runs, whatever the chunking."""

from __future__ import annotations

from wisardq.config.presets import PRESETS
from wisardq.loop.session import simulate_batch
from wisardq.output import metrics
from wisardq.sweep.execute import TIMING_COLUMNS, make_jobs, row_of, run_job
from wisardq.sweep.spec import agent_config, load_spec, robot_params

GRID = {
    "robot": "sonar13",
    "worlds": ["env1", "env2"],
    "cycles": 120,
    "seeds": [4, 9],
    "grid": {"autowisard.tuple_size": [2, 3], "qlearning.epsilon": [0.05, 0.3], "robot.spin_deg": [15, 30]},
}


def test_mixed_chunks_equal_simulate_batch_per_setting(write_spec):
    spec = load_spec(write_spec(GRID))
    rows = [row for job in make_jobs(spec, spec.runs(), chunk=64) for row in run_job(job)]
    assert len(rows) == 8 * 2 * 2
    by_id = {r["run_id"]: r for r in rows}
    checked = 0
    for i, setting in enumerate(spec.settings):
        cfg = agent_config(PRESETS["paper-sim"], setting)
        for world_name, world in spec.worlds.items():
            runs = simulate_batch(world, "sonar13", 120, spec.seeds, config=cfg, robot_params=robot_params(setting))
            for run in runs:
                want = row_of(metrics.compute(run, world_name=world_name))
                got = next(
                    r for r in by_id.values() if (r["setting"], r["world"], r["seed"]) == (i, world_name, run.seed)
                )
                assert {k: got[k] for k in want} == want
                assert got["qlearning.epsilon"] == setting["qlearning.epsilon"]
                checked += 1
    assert checked == len(rows)
    # the settings really differ: not every run gives the same figures
    assert len({(r["hits"], r["states"]) for r in rows}) > 4


def test_chunks_never_mix_shapes_or_worlds_and_chunking_does_not_change_rows(write_spec):
    spec = load_spec(write_spec(GRID))
    small = make_jobs(spec, spec.runs(), chunk=3)
    big = make_jobs(spec, spec.runs(), chunk=1000)
    assert len(big) == 4  # 2 worlds x 2 tuple sizes
    for job in small + big:
        assert len({s["autowisard.tuple_size"] for s in job.settings}) == 1
        assert {r.world for r in job.runs} == {job.world_name}
    assert max(len(j.runs) for j in small) == 3
    rows_small = sorted((r for j in small for r in run_job(j)), key=lambda r: r["run_id"])
    rows_big = sorted((r for j in big for r in run_job(j)), key=lambda r: r["run_id"])
    assert all(r["robot_cycles_per_s"] > 0 for r in rows_small + rows_big)  # the wall clock: differs run to run
    assert [without_timing(r) for r in rows_small] == [without_timing(r) for r in rows_big]


def without_timing(row: dict) -> dict:
    return {k: v for k, v in row.items() if k not in TIMING_COLUMNS}
