"""Issue 26, item 4: the cold start the README states is the one measured, raw, in docs/raw/cold-start.txt
(``benchmarks/cold_start.py``), and that measurement is of what a user meets: an installed wheel, an empty
numba cache, the README's first command, the compile notice on the cold runs only."""

import re
from pathlib import Path

from doc_figures import benchmark_script
from wisardq.output import docsection

ROOT = Path(__file__).parents[1]
RAW = (ROOT / "docs/raw/cold-start.txt").read_text()
NOTICE = "wisardq run: compiling kernels, first run only"


def runs():
    """(kind, command, stderr) of every run in the raw file."""
    found = re.findall(r"^## repeat \d+, (cold|warm)\n\$ ([^\n]*)\n.*?\n--- stderr\n(.*?)\n---\n", RAW, re.M | re.S)
    assert found
    return found


def test_the_readme_figure_is_the_raw_files():
    script = benchmark_script("cold_start")
    body = docsection.body_of((ROOT / "README.md").read_text(), script.SECTION)
    assert body is not None and body == script.summary(RAW)


def test_the_raw_file_is_the_readme_command_cold_then_warm():
    script = benchmark_script("cold_start")
    found = runs()
    kinds = [k for k, _, _ in found]
    assert kinds == ["cold", "warm"] * (len(kinds) // 2) and len(kinds) >= 6
    for k, (kind, command, stderr) in enumerate(found):
        cache = re.match(r"NUMBA_CACHE_DIR=(\S+) (.*) --out \S+$", command)
        assert cache and cache.group(2) == " ".join(script.COMMAND)
        if kind == "warm":
            assert cache.group(1) == re.match(r"NUMBA_CACHE_DIR=(\S+)", found[k - 1][1]).group(1)  # the cold run's
        assert (NOTICE in stderr) == (kind == "cold"), (kind, stderr)  # the one line, and only when it compiles
    walls = script.walls(RAW)
    assert len(walls["cold"]) == len(walls["warm"]) == len(kinds) // 2
    assert min(walls["cold"]) > max(walls["warm"])  # the cold ones compiled
    assert "pip install --no-deps --target SITE" in RAW and "wisardq imported from SITE/" in RAW


def test_summary_reads_the_numbers_of_the_file():
    script = benchmark_script("cold_start")
    raw = RAW.replace("cold wall ", "cold wall 1")  # every cold run ten times longer (or more)
    assert script.summary(raw) != script.summary(RAW)
    assert script.walls(raw)["cold"] == [float("1" + f"{v:.2f}") for v in script.walls(RAW)["cold"]]
