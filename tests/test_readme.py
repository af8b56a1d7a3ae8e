"""The README's examples run as written, each on its own, and say what they claim (issue 26).

The ``sh`` blocks set up the machine (``make run``, ``make test``, ``pip install``): CI runs ``make test``
itself. The summary excerpt under Quick start is what ``make run``'s command prints."""

import re
import subprocess
import sys
from pathlib import Path

import numpy as np

README = Path(__file__).resolve().parents[1] / "README.md"


def _blocks(language: str) -> list[str]:
    return re.findall(rf"```{language}\n(.*?)```", README.read_text(), flags=re.S)


def test_smoke_readme_python_examples_each_run_on_their_own(capsys):
    blocks = _blocks("python")
    assert len(blocks) >= 2
    spaces = []
    for code in blocks:  # a fresh namespace each: no block leans on another's imports
        ns: dict = {}
        exec(compile(code, str(README), "exec"), ns)
        spaces.append(ns)
    library, digits = spaces[0], spaces[1]
    assert (library["state"], library["event"]) == (0, "created")
    assert digits["clusters"].n_classes == 10
    y, labels = digits["y"], digits["labels"]
    purity = sum(np.bincount(y[labels == c]).max() for c in np.unique(labels)) / len(y)
    assert purity > 0.6  # "purity about 0.66"
    accuracy = float(capsys.readouterr().out.split()[-1])
    assert accuracy > 0.8  # "about 0.84"


def test_the_quick_start_summary_is_what_make_runs_command_prints(tmp_path):
    makefile = (README.parent / "Makefile").read_text()
    command = re.search(r"^run: .*\n\t\$\(VENV\)/bin/wisardq (.*)$", makefile, flags=re.M).group(1).split()
    out_at = command.index("--out")
    command[out_at + 1] = str(tmp_path / "env1")
    shown = subprocess.run([sys.executable, "-m", "wisardq", *command], capture_output=True, text=True, check=True)
    excerpt = re.search(r"A\s+fresh\s+run\s+on\s+seed\s+0:\s*```\n(.*?)```", README.read_text(), flags=re.S).group(1)
    printed = {" ".join(line.split()) for line in shown.stdout.splitlines()}
    for line in excerpt.strip().splitlines():
        assert " ".join(line.split()) in printed, line
