"""Helpers for the sweep tests: write a spec file from a dict or YAML text."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
import yaml


@pytest.fixture
def write_spec(tmp_path: Path) -> Callable[..., Path]:
    def write(body: dict[str, Any] | str, name: str = "spec.yaml") -> Path:
        p = tmp_path / name
        p.write_text(body if isinstance(body, str) else yaml.safe_dump(body, sort_keys=False))
        return p

    return write
