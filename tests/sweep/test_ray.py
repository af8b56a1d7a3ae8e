"""The Ray backend gives the same table as the local one (order aside), with Ray started inside the test.

Skipped when Ray is not installed (it is the optional extra ``wisardq[ray]``).
"""

from __future__ import annotations

import pytest

ray = pytest.importorskip("ray")

from wisardq.sweep import load_spec, read_table, run_sweep  # noqa: E402

SPEC = {
    "robot": "sonar13",
    "worlds": ["env1", "env2"],
    "cycles": 100,
    "seeds": 3,
    "grid": {"autowisard.tuple_size": [2, 3], "qlearning.epsilon": [0.1, 0.3]},
}


@pytest.fixture(scope="module")
def local_ray():
    # address="local": a Ray of its own, even when a cluster started with `ray start` runs on this machine
    ray.init(address="local", num_cpus=2, include_dashboard=False, log_to_driver=False, configure_logging=False)
    yield
    ray.shutdown()


def test_ray_and_local_tables_are_equal(local_ray, write_spec, tmp_path):
    spec = load_spec(write_spec(SPEC))
    local = run_sweep(spec, out=tmp_path / "local.parquet", progress=False)
    remote = run_sweep(spec, out=tmp_path / "ray.parquet", backend="ray", chunk=5, progress=False)
    assert remote.ran == local.ran == 24
    assert remote.chunks > local.chunks  # the runs really went out as several tasks
    a = read_table(tmp_path / "local.parquet").sort_by("run_id")
    b = read_table(tmp_path / "ray.parquet").sort_by("run_id")
    assert a.num_rows == 24 and a.column("run_id").to_pylist() == b.column("run_id").to_pylist()
    assert a.equals(b)
    assert ray.is_initialized()  # a Ray the caller started is left running for the caller


def test_ray_resumes_a_table_the_local_backend_started(local_ray, write_spec, tmp_path):
    spec = load_spec(write_spec(SPEC))
    out = tmp_path / "t.csv"
    first = run_sweep(spec, out=out, fmt="csv", progress=False)
    lines = out.read_text().splitlines(keepends=True)
    out.write_text("".join(lines[:-7]))  # the last 7 runs are lost
    res = run_sweep(spec, out=out, fmt="csv", backend="ray", chunk=3, progress=False)
    assert (res.already, res.ran) == (first.ran - 7, 7)
    assert out.read_text().splitlines(keepends=True)[:-7] == lines[:-7]
    assert sorted(out.read_text().splitlines()) == sorted(line.rstrip("\n") for line in lines)
