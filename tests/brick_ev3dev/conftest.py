"""Fixtures for the ev3dev brick controller: the module loaded by file path, as the brick runs it."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path
from types import ModuleType

import pytest

ROOT = Path(__file__).resolve().parents[2]
BRICK_DIR = ROOT / "brick" / "ev3dev"
BRICK = BRICK_DIR / "wisardq_brick.py"
CONFORMANCE = ROOT / "conformance"


def load_brick() -> ModuleType:
    """A fresh copy of the controller module, loaded from its file (it is not a package)."""
    spec = importlib.util.spec_from_file_location("wisardq_brick", BRICK)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="session")
def brick() -> ModuleType:
    return load_brick()


def run_brick_cli(*args: str, timeout: float = 300, env: dict[str, str] | None = None) -> tuple[int, str, str]:
    """Run the controller as a program, the way the brick does: (exit code, stdout, stderr).

    :param env: extra environment variables (added to this process's environment).
    """
    import os
    import subprocess

    full_env = None if env is None else {**os.environ, **env}
    p = subprocess.run(
        [sys.executable, str(BRICK), *args], capture_output=True, text=True, timeout=timeout, cwd=ROOT, env=full_env
    )
    return p.returncode, p.stdout, p.stderr


@pytest.fixture(autouse=True)
def _no_token_from_the_environment(monkeypatch: pytest.MonkeyPatch) -> None:
    """A WISARDQ_TOKEN in the developer's shell must not change what the tests see (servers and bricks read it)."""
    monkeypatch.delenv("WISARDQ_TOKEN", raising=False)


def assert_both_refuse(brick: ModuleType, path: Path, said: str) -> None:
    """The brick's reader and wisardq's refuse the knowledge file at ``path``, both saying ``said``."""
    from wisardq import knowledge

    with pytest.raises(brick.KnowledgeError) as e:
        brick.load(str(path))
    assert said in str(e.value)
    with pytest.raises(knowledge.KnowledgeError) as w:
        knowledge.load(path)
    assert said in str(w.value)
