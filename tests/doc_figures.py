"""Helpers of the tests that check generated docs against their raw data (figures generated, never typed).

Importable from every test: pytest puts ``tests/`` on the path for its conftest.
"""

from __future__ import annotations

import importlib.util
import re
import sys
from pathlib import Path
from types import ModuleType

ROOT = Path(__file__).resolve().parents[1]
# a number as the docs write it: 1,234 or 0.5, not part of a word or of a longer number
NUMBER = re.compile(r"(?<![\w.])\d[\d,]*(?:\.\d+)?")


def benchmark_script(name: str) -> ModuleType:
    """``benchmarks/NAME.py`` loaded as the module ``NAME`` (the scripts are not a package)."""
    spec = importlib.util.spec_from_file_location(name, ROOT / "benchmarks" / f"{name}.py")
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod  # a dataclass of the script looks its module up there
    spec.loader.exec_module(mod)
    return mod


def json_numbers(node: object, skip: tuple[str, ...] = ()) -> list[float]:
    """Every number in a JSON document, those written inside its strings and keys too (a date, a
    command), except under the keys named in ``skip`` (a commit hash's digits are not figures)."""
    if isinstance(node, bool):
        return []
    if isinstance(node, int | float):
        return [float(node)]
    if isinstance(node, str):
        return [float(t) for t in re.findall(r"\d+(?:\.\d+)?", node)]
    if isinstance(node, dict):
        return [v for k, x in node.items() if k not in skip for v in json_numbers(k) + json_numbers(x, skip)]
    if isinstance(node, list):
        return [v for x in node for v in json_numbers(x, skip)]
    return []
