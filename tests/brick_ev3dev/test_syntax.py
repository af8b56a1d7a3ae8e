"""The controller must run on ev3dev-stretch's Python 3.5: vermin checks the syntax level (issue 6)."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

from .conftest import BRICK, BRICK_DIR

VERMIN = Path(sys.executable).with_name("vermin")


def test_vermin_python_35():
    p = subprocess.run(
        [str(VERMIN), "-t=3.5-", "--no-tips", "--violations", str(BRICK_DIR)],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert p.returncode == 0, p.stdout + p.stderr


def test_vermin_catches_a_36_feature(tmp_path: Path):
    # the check above is only worth something if vermin fails on what 3.5 cannot parse
    bad = tmp_path / "bad.py"
    bad.write_text('x = 1\nprint(f"{x}")\n')
    p = subprocess.run([str(VERMIN), "-t=3.5-", "--no-tips", "--violations", str(tmp_path)],
                       capture_output=True, text=True, timeout=120)  # fmt: skip
    assert p.returncode != 0


def test_only_stdlib_at_module_level():
    # python-ev3dev2 may be imported only inside the hardware adapter, so the learners run anywhere
    tree = ast.parse(BRICK.read_text())
    top = set()
    for node in tree.body:
        if isinstance(node, ast.Import):
            top |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            top.add((node.module or "").split(".")[0])
    assert top <= set(sys.stdlib_module_names), top - set(sys.stdlib_module_names)
    assert "ev3dev2" not in top
