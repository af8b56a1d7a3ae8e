"""The curated public API (issue 24, item 4): ``from wisardq import ...`` reaches every public name,
lazily, so importing the package loads none of the heavy modules."""

from __future__ import annotations

import subprocess
import sys

import wisardq


def test_every_exported_name_resolves_to_the_object_of_its_module():
    assert sorted(wisardq.__all__) == sorted([*wisardq._EXPORTS, "__version__"])
    for name, where in wisardq._EXPORTS.items():
        module, _, attribute = where.partition(":")
        assert getattr(wisardq, name) is getattr(__import__(module, fromlist=["_"]), attribute or name), name
    assert wisardq.load_knowledge is wisardq.knowledge.load and wisardq.save_knowledge is wisardq.knowledge.save


def test_importing_the_package_loads_no_heavy_module():
    code = ("import sys, wisardq; heavy = [m for m in ('numba', 'numpy', 'pydantic', 'wisardq.agent', "
            "'wisardq.loop.session') if m in sys.modules]; print(heavy)")  # fmt: skip
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


def test_an_unknown_name_is_an_attribute_error():
    try:
        wisardq.no_such_name  # noqa: B018
    except AttributeError as e:
        assert "no_such_name" in str(e)
    else:
        raise AssertionError("no AttributeError")
