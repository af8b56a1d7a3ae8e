"""The house (issue 24): data flows one way, as Figure 7 does. Every module of the package imports only
from its own layer or a lower one (docs/architecture.md, "The layers, as folders"), and the library
never imports the benchmark harness."""

from __future__ import annotations

import ast
from pathlib import Path

import wisardq

SRC = Path(wisardq.__file__).resolve().parent

# lowest first; a module's layer is that of the longest prefix naming it
LAYERS = {
    "wisardq.errors": 0, "wisardq.rng": 0, "wisardq.files": 0,
    "wisardq.wnn": 1, "wisardq.rl": 1, "wisardq.encoding": 1, "wisardq.robot": 1,
    "wisardq.config.presets": 2, "wisardq.config.ignored": 2, "wisardq.agent": 2,
    "wisardq.sim": 3, "wisardq.knowledge": 3, "wisardq.bridge": 3, "wisardq.config.settings": 3,
    "wisardq.loop": 4,
    "wisardq.output": 5, "wisardq.envs": 5, "wisardq.hybrid": 5,
    "wisardq.baselines": 6, "wisardq.experiments": 6, "wisardq.sweep": 6,
    "wisardq.cli": 7,
}  # fmt: skip
# the curated API (imported for __version__ only: its names load lazily), the entry point and a folder
TOP = ("wisardq", "wisardq.__main__", "wisardq.config")


def layer(module: str) -> int | None:
    best = max((p for p in LAYERS if module == p or module.startswith(p + ".")), key=len, default=None)
    return None if best is None else LAYERS[best]


def modules() -> dict[str, Path]:
    found = {}
    for path in SRC.rglob("*.py"):
        if "bricks" in path.parts:
            continue  # the ev3dev controller, a stand-alone Python 3.5 file (package data)
        parts = path.relative_to(SRC.parent).with_suffix("").parts
        found[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    return found


def imported(path: Path, name: str) -> set[str]:
    """Every wisardq module ``path`` imports, at any depth (function-level imports too)."""
    out: set[str] = set()
    package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:  # a relative import: the package ``level - 1`` steps up
                parts = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*parts, base] if base else parts)
            out.add(base)
            out.update(f"{base}.{a.name}" for a in node.names)  # ``from wisardq.files import atomic``
    return {m for m in out if m.startswith("wisardq") and m in modules_cache}


modules_cache = modules()


def test_every_module_has_a_layer():
    assert [m for m in modules_cache if m not in TOP and layer(m) is None] == []


def test_no_import_runs_back_up():
    upward = []
    for name, path in sorted(modules_cache.items()):
        own = layer(name)
        if name in TOP or own is None:
            continue
        for dep in sorted(imported(path, name)):
            theirs = layer(dep)
            if dep not in TOP and theirs is not None and theirs > own:
                upward.append(f"{name} (layer {own}) imports {dep} (layer {theirs})")
    assert upward == []


def test_the_library_never_imports_the_benchmark_harness():
    offenders = []
    for name, path in modules_cache.items():
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else (
                [node.module or ""] if isinstance(node, ast.ImportFrom) else [])  # fmt: skip
            offenders += [f"{name}: {n}" for n in names if n == "harness" or n.startswith("harness.")]
    assert offenders == []


def test_the_root_lists_at_most_ten_modules():
    root = sorted(p.name for p in SRC.glob("*.py"))
    assert len(root) <= 10, root
