"""Property-based fuzzing of the two loaders users feed files to: worlds and knowledge.

Whatever the input, a loader either succeeds or raises its own clear error (WorldError,
KnowledgeError) - never another exception, never a hang, and nothing is executed.
"""

import copy
import json

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from wisardq import knowledge
from wisardq.agent import SelfLearningAgent
from wisardq.config.presets import preset
from wisardq.knowledge import KnowledgeError
from wisardq.sim.world import WorldError, load_world, world_from_dict

scalars = st.none() | st.booleans() | st.integers(-(2**70), 2**70) | st.floats() | st.text(max_size=6)
values = st.recursive(scalars, lambda c: st.lists(c, max_size=4) | st.dictionaries(st.text(max_size=8), c, max_size=4),
                      max_leaves=16)  # fmt: skip
points = st.lists(st.floats(-1, 7, allow_nan=False), min_size=2, max_size=2)
world_docs = st.fixed_dictionaries(
    {"name": st.text(max_size=5), "size": st.lists(st.floats(-1, 8), min_size=1, max_size=3)},
    optional={
        "walls": st.lists(st.lists(points, max_size=4), max_size=3),
        "boxes": st.lists(st.fixed_dictionaries({"center": points, "size": points, "angle": st.floats(-400, 400)}),
                          max_size=3),
        "circles": st.lists(st.fixed_dictionaries({"center": points, "radius": st.floats(-1, 3)}), max_size=3),
        "polygons": st.lists(st.lists(points, max_size=5), max_size=2),
        "start": st.lists(st.floats(-1, 7), min_size=0, max_size=4),
        "colour": values,
    },
)  # fmt: skip


@settings(max_examples=300, deadline=None)
@given(world_docs | values)
def test_world_documents(doc):
    try:
        world_from_dict(doc, source="fuzz.yaml")
    except WorldError as e:
        assert "fuzz.yaml" in str(e)


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.text(max_size=200))
def test_world_files_of_any_text(tmp_path, text):
    p = tmp_path / "w.yaml"
    p.write_text(text)
    try:
        load_world(p)
    except WorldError as e:
        assert str(p) in str(e)


def test_yaml_tags_are_not_executed(tmp_path):
    marker = tmp_path / "pwned"
    p = tmp_path / "evil.yaml"
    p.write_text(f"name: !!python/object/apply:os.system ['touch {marker}']\nsize: [2, 2]\n")
    with pytest.raises(WorldError) as e:
        load_world(p)
    assert str(p) in str(e.value)
    assert not marker.exists()


def valid_document():
    agent = SelfLearningAgent(preset("paper-ev3").with_seed(3))
    rng = np.random.default_rng(0)
    agent.start(rng.integers(0, 2, 30))
    for _ in range(100):
        agent.feedback(agent.act(), bool(rng.random() < 0.3), rng.integers(0, 2, 30))
    return knowledge.to_dict(agent)


VALID = valid_document()


def paths(doc, prefix=()):
    yield prefix
    if isinstance(doc, dict):
        for k, v in doc.items():
            yield from paths(v, (*prefix, k))
    elif isinstance(doc, list):
        for i, v in enumerate(doc[:3]):
            yield from paths(v, (*prefix, i))


ALL_PATHS = [p for p in paths(VALID) if p]


@settings(max_examples=400, deadline=None)
@given(st.sampled_from(ALL_PATHS), values)
def test_knowledge_with_one_value_replaced(path, value):
    doc = copy.deepcopy(VALID)
    node = doc
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    text = json.dumps(doc)  # NaN / Infinity become JSON tokens the loader must refuse
    try:
        agent = knowledge.from_dict(knowledge.parse(text, "fuzz.json"), "fuzz.json")
    except KnowledgeError as e:
        assert "fuzz.json" in str(e)
    else:
        assert np.all(np.isfinite(agent.q.q_values()))


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.integers(0, len(knowledge.dumps(VALID)) - 1))
def test_truncated_knowledge_files(tmp_path, cut):
    p = tmp_path / "k.json"
    p.write_text(knowledge.dumps(VALID)[:cut])
    try:
        knowledge.load(p)
    except KnowledgeError as e:
        assert str(p) in str(e)
