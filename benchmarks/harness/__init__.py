"""The benchmark harness: repository tooling that times wisardq beside its peers and renders the figures
into the docs. It imports the library; the library never imports it. ``wisardq bench`` runs it from a
source checkout (``benchmarks/`` on the path), and the scripts beside this folder import it directly.

- :mod:`harness.bench`: the timed tasks, ours and the peers' (from ``benchmarks/.venv-*``);
- :mod:`harness.stages`: the per-stage profile of one cycle;
- :mod:`harness.report`: the raw JSON's tables and the generated sections of README and docs;
- :mod:`harness.scale_report`: the scaling figures' tables;
- :mod:`harness.numbers`: how every figure is printed.
"""
