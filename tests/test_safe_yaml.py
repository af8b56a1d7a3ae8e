"""wisardq.files.safe_yaml: aliases, nesting and node counts bounded before any node is built, with libyaml's
parser and with PyYAML's pure-Python one."""

import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from wisardq.files import safe_yaml
from wisardq.files.safe_read import FileRefused


@pytest.fixture(params=["libyaml", "pure-python"])
def parser(request, monkeypatch):
    if request.param == "libyaml" and not yaml.__with_libyaml__:
        pytest.skip("PyYAML without libyaml")
    monkeypatch.setattr(safe_yaml, "_FAST", request.param == "libyaml")
    return request.param


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("a: &a [1, 2]\nb: *a\n", "f.yaml:2: alias *a: aliases are not allowed"),
        ("a: &a {x: 1}\nb: {<<: *a}\n", "f.yaml:2: alias *a"),
        ("x:\n" + "".join(" " * i + "-\n" for i in range(1, 80)), "nested too deeply (more than 64 levels)"),
        ("[" + ", ".join(["1"] * 100_001) + "]", "more than 100000 YAML nodes"),
    ],
)
def test_bounds(parser, text, message):
    with pytest.raises(FileRefused, match=message.replace("*", r"\*").replace("(", r"\(").replace(")", r"\)")):
        safe_yaml.load(text, "f.yaml")


def test_limits_are_exact(parser):
    ok = "x: " + "[" * 63 + "]" * 63 + "\n"  # the mapping and 63 sequences: 64 levels
    assert safe_yaml.load(ok, "f")[1] == yaml.safe_load(ok)
    with pytest.raises(FileRefused, match="more than 10 YAML nodes"):
        safe_yaml.compose("[1, 2, 3, 4, 5, 6, 7, 8, 9, 10]", "f", max_nodes=10)
    assert safe_yaml.compose("[1, 2, 3, 4, 5, 6, 7, 8, 9]", "f", max_nodes=10) is not None


def test_an_anchor_without_alias_is_harmless(parser):
    assert safe_yaml.load("a: &x 1\nb: 2\n", "f")[1] == {"a": 1, "b": 2}


def test_empty_and_multiple_documents(parser):
    assert safe_yaml.load("", "f") == (None, None)
    assert safe_yaml.load("# only a comment\n", "f")[1] is None
    with pytest.raises(yaml.YAMLError):
        safe_yaml.load("a: 1\n---\nb: 2\n", "f")


def test_tags_are_not_constructed(parser):
    with pytest.raises(yaml.YAMLError):
        safe_yaml.load("a: !!python/object/apply:os.system ['true']\n", "f")


leaves = st.none() | st.booleans() | st.integers(-(10**6), 10**6) | st.text(alphabet="abc xyz:-[]{}#&*", max_size=8)


def _nest(c):
    return st.lists(c, max_size=4) | st.dictionaries(st.text("abcxyz", max_size=4), c, max_size=4)


documents = st.recursive(leaves, _nest, max_leaves=20)


@settings(max_examples=200, deadline=None)
@given(documents, st.booleans())
def test_same_value_as_safe_load(doc, flow):
    text = yaml.safe_dump(doc, default_flow_style=flow)
    assert safe_yaml.load(text, "f")[1] == yaml.safe_load(text)
