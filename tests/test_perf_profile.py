"""benchmarks/perf_profile.py: numba symbols named by their Python names, perf's report summed per kernel,
and a clear refusal where perf is missing."""

from __future__ import annotations

import pytest

from doc_figures import benchmark_script

perf_profile = benchmark_script("perf_profile")

REPORT = """\
# Samples: 4K of event 'cpu-clock:ppp'
#
    47.90%  [.] _ZN7wisardq3sim8geometry14cast_fan_bruteB3v52B44c8tJTIeFIjxB2IKSgI4CrvQCk0Z4yRYcWsBAK4JIag
    10.60%  [.] _ZN7wisardq3sim7rollout10_sense_for12_3clocals_3e8rays_fanB3v40B50c8tJTIe
     1.20%  [.] NRT_incref
     0.50%  [.] _ZN7cpython7wisardq3sim7rollout9run_batchB2v1
     0.40%  [.] 0x00007f54c57ba059
     0.30%  [k] clear_page_erms
     0.20%  [.] _PyEval_EvalFrameDefault
"""


def test_numba_symbols_are_named_by_their_python_names() -> None:
    assert perf_profile.kernel_name("_ZN7wisardq3sim8geometry14cast_fan_bruteB3v52B44c8tJTIe") == (
        "wisardq.sim.geometry.cast_fan_brute"
    )
    assert perf_profile.kernel_name("_ZN7wisardq3sim7rollout10_sense_for12_3clocals_3e8rays_fanB3v40") == (
        "wisardq.sim.rollout._sense_for.<locals>.rays_fan"
    )
    assert perf_profile.kernel_name("cfunc._ZN7wisardq3sim7rollout10body_cycleB4v1") == "wisardq.sim.rollout.body_cycle"
    assert perf_profile.kernel_name("NRT_incref") == "NRT_incref"


def test_the_report_is_summed_per_kernel_and_the_rest_is_one_row() -> None:
    shares = perf_profile.parse_report(REPORT)
    assert shares["wisardq.sim.geometry.cast_fan_brute"] == pytest.approx(47.9)
    assert shares["NRT_incref"] == pytest.approx(1.2)
    assert shares["wisardq.sim.rollout.run_batch.(Python wrapper)"] == pytest.approx(0.5)
    assert shares[perf_profile.OTHER] == pytest.approx(0.4 + 0.3 + 0.2)
    assert next(iter(shares)) == "wisardq.sim.geometry.cast_fan_brute"  # largest first


def test_without_perf_it_refuses_with_exit_2_and_writes_nothing(tmp_path, monkeypatch, capsys) -> None:
    monkeypatch.setattr(perf_profile.shutil, "which", lambda name: None)
    assert perf_profile.main(["--out", str(tmp_path / "out")]) == 2
    assert "no `perf` on PATH" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()
