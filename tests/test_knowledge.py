"""Knowledge files: round trip continues exactly; bad files are refused with a clear message."""

import json
import os
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from wisardq import knowledge
from wisardq.agent import SelfLearningAgent
from wisardq.config.presets import preset
from wisardq.knowledge import KnowledgeError


def drive(agent, n, seed):
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        a = agent.act()
        x = rng.integers(0, 2, 30).astype(np.uint8) if rng.random() < 0.3 else np.roll(agent_bits(agent), 1)
        out.append((a, *agent.feedback(a, bool(rng.random() < 0.3), x)))
    return out


def agent_bits(agent):
    # A stable pseudo-pattern derived from the current state, so walks revisit states.
    return np.array([(agent.state >> (i % 5)) & 1 for i in range(30)], dtype=np.uint8)


@pytest.fixture
def trained():
    agent = SelfLearningAgent(preset("paper-sim").with_seed(5))
    agent.start(np.zeros(30, dtype=np.uint8))
    drive(agent, 300, 1)
    return agent


def test_round_trip_continues_exactly(tmp_path, trained):
    path = tmp_path / "k.json"
    knowledge.save(path, trained)
    loaded = knowledge.load(path)
    loaded.state = trained.state  # the loop's current state is not knowledge; carry it over
    assert drive(loaded, 200, 2) == drive(trained, 200, 2)
    assert knowledge.to_dict(loaded) == knowledge.to_dict(trained)


def test_relative_score_round_trips_and_the_paper_rule_writes_no_score_key(tmp_path):
    cfg = preset("paper-sim").with_seed(2)
    rel = SelfLearningAgent(replace(cfg, autowisard=replace(cfg.autowisard, score="relative")))
    rel.start(np.zeros(30, dtype=np.uint8))
    drive(rel, 300, 1)
    knowledge.save(tmp_path / "rel.json", rel)
    loaded = knowledge.load(tmp_path / "rel.json")
    assert loaded.config.autowisard.score == "relative"
    loaded.state = rel.state
    assert drive(loaded, 200, 2) == drive(rel, 200, 2)
    plain = SelfLearningAgent(cfg)
    assert "score" not in knowledge.to_dict(plain)["autowisard"]["config"]  # brick controllers read it


def test_bleaching_round_trips_and_is_written_only_when_on(tmp_path):
    cfg = preset("paper-sim").with_seed(2)
    bleached = SelfLearningAgent(replace(cfg, autowisard=replace(cfg.autowisard, bleaching=True)))
    bleached.start(np.zeros(30, dtype=np.uint8))
    drive(bleached, 300, 1)
    knowledge.save(tmp_path / "b.json", bleached)
    loaded = knowledge.load(tmp_path / "b.json")
    assert loaded.config.autowisard.bleaching is True
    loaded.state = bleached.state
    assert drive(loaded, 200, 2) == drive(bleached, 200, 2)
    assert "bleaching" not in knowledge.to_dict(SelfLearningAgent(cfg))["autowisard"]["config"]


def test_file_is_plain_json_with_the_documented_keys(tmp_path, trained):
    path = tmp_path / "k.json"
    knowledge.save(path, trained)
    data = json.loads(path.read_text())
    assert {"format", "version", "autowisard", "qlearning", "rng"} <= data.keys()
    assert set(data["autowisard"]) == {"config", "mapping", "classes", "counts", "cap_events"}
    assert set(data["qlearning"]) >= {"config", "actions", "table"}
    assert len(data["qlearning"]["table"]) == len(data["autowisard"]["classes"]) == trained.n_states
    assert oct(path.stat().st_mode & 0o777) != oct(0o600)


def corrupt(data, path, value):
    d = json.loads(json.dumps(data))
    node = d
    for key in path[:-1]:
        node = node[key]
    if value is KeyError:
        del node[path[-1]]
    else:
        node[path[-1]] = value
    return d


CASES = [
    (("version",), 99, "version"),
    (("format",), "pickle", "format"),
    (("robot",), "hexapod", "robot"),
    (("encoder", "kind"), "ev3", "encoder.kind"),
    (("encoder", "threshold"), 0, "encoder.threshold: expected a number > 0"),
    (("autowisard", "config", "tuple_size"), 40, "tuple_size"),
    (("autowisard", "config", "w_min_count"), 1, "w_min_count"),
    (("autowisard", "mapping", 0, 0), 31, "mapping[0][0]"),
    (("autowisard", "mapping", 0), [0, 0], "permutation"),  # paper presets: tuple size 2
    (("autowisard", "counts"), [1], "counts"),
    (("autowisard", "classes", 0, 0, 1), 8, "address"),
    (("autowisard", "classes", 0, 0, 2), 2**40, "value"),
    (("qlearning", "table", 0, 0), "x", "table[0][0]"),
    (("qlearning", "table", 0), [1.0, 2.0], "table[0]"),
    (("qlearning", "config", "alpha"), 3.0, "alpha"),
    (("qlearning", "actions"), ["a", "b", "c"], "actions"),
    (("rng", "qlearning"), "0x12", "rng.qlearning"),
    (("qlearning", "extra"), 1, "unknown: extra"),
    (("autowisard", "counts"), KeyError, "counts"),
    (("autowisard", "config", "score"), "loudest", "autowisard.config.score"),
    (("autowisard", "config", "bleaching"), "yes", "autowisard.config.bleaching: expected true or false"),
    (("autowisard", "config", "bleaching"), 1, "autowisard.config.bleaching: expected true or false"),
]


@pytest.mark.parametrize(("path", "value", "names"), CASES)
def test_bad_content_is_refused_with_the_key_named(tmp_path, trained, path, value, names):
    data = knowledge.to_dict(trained)
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(corrupt(data, path, value)))
    with pytest.raises(KnowledgeError) as e:
        knowledge.load(bad)
    assert names in str(e.value)
    assert str(bad) in str(e.value)


@pytest.mark.parametrize(
    ("text", "names"),
    [
        ('{"format": "wisardq-knowledge"', "not valid JSON"),
        ("[1, 2]", "JSON object"),
        ('{"a": NaN}', "not valid JSON"),
        ("[" * 100_000 + "]" * 100_000, "nested too deeply"),
        ("", "not valid JSON"),
    ],
)
def test_broken_files_are_refused(tmp_path, text, names):
    p = tmp_path / "k.json"
    p.write_text(text)
    with pytest.raises(KnowledgeError, match=names):
        knowledge.load(p)


def test_nan_in_table_is_refused(tmp_path, trained):
    text = knowledge.dumps(knowledge.to_dict(trained)).replace(
        '"table": [\n   [\n    ', '"table": [\n   [\n    NaN, ', 1
    )
    p = tmp_path / "k.json"
    p.write_text(text)
    with pytest.raises(KnowledgeError):
        knowledge.load(p)


def test_missing_file_and_wrong_robot(tmp_path, trained):
    with pytest.raises(KnowledgeError, match="no such knowledge file"):
        knowledge.load(tmp_path / "none.json")
    p = tmp_path / "k.json"
    knowledge.save(p, trained)
    with pytest.raises(KnowledgeError, match="robot: expected 'ev3'"):
        knowledge.load(p, robot="ev3")


def test_atomic_write_leaves_old_file_on_failure(tmp_path, trained, monkeypatch):
    p = tmp_path / "k.json"
    knowledge.save(p, trained)
    before = p.read_bytes()

    def boom(*args):
        raise OSError("disk full")

    monkeypatch.setattr(os, "fsync", boom)
    with pytest.raises(OSError, match="disk full"):
        knowledge.save(p, trained)
    assert p.read_bytes() == before
    assert [f.name for f in tmp_path.iterdir()] == ["k.json"]  # no temp file left behind


# -- mutation of a valid document: every change is refused naming the key, or loads faithfully --
def _valid_document() -> dict:
    agent = SelfLearningAgent(preset("paper-sim").with_seed(5))
    agent.start(np.zeros(30, dtype=np.uint8))
    drive(agent, 300, 1)
    return knowledge.to_dict(agent, "paper-sim", {"robot.spin_deg": 30})


VALID = _valid_document()
# Values near the loader's limits and of the wrong kinds, so mutants get past the first checks.
_EDGE = st.sampled_from([0, 1, -1, 2, 29, 30, 127, 128, 2**32 - 1, 2**32, 2**62, 2**62 + 1, 2**64, 0.5, -0.5, 1.5,
                         1e308, -1e308, True, False, None, "", "x", "0x0000000000000001", [], {}, [0], [0, 0, 1]])
_ANY = st.recursive(
    _EDGE | st.integers() | st.floats(allow_nan=False) | st.text(max_size=5),
    lambda c: st.lists(c, max_size=4) | st.dictionaries(st.text(max_size=8), c, max_size=4),
    max_leaves=8,
)


def _canonical(doc: object) -> object:
    """The document as the loader must preserve it: cells of a class in any order, config defaults as omitted."""
    if not isinstance(doc, dict):
        return doc
    out = json.loads(json.dumps(doc))
    aw = out.get("autowisard")
    if isinstance(aw, dict):
        if isinstance(aw.get("classes"), list):
            aw["classes"] = [sorted(c, key=repr) if isinstance(c, list) else c for c in aw["classes"]]
        if isinstance(aw.get("config"), dict) and aw["config"].get("score") == "fired":
            del aw["config"]["score"]  # the paper's rule is written without the key
    return out


class Mutant(dict):
    """A mutated document whose repr is where it was changed (a whole document is too long to print)."""

    where = ""

    def __repr__(self) -> str:
        return f"<VALID with {self.where}>"


@st.composite
def mutated(draw: st.DrawFn) -> tuple[dict, str]:
    """A deep copy of VALID with one value replaced, one key removed or one key added, at a random depth."""
    doc = json.loads(json.dumps(VALID))
    node: object = doc
    path: list[str] = []
    stop_at = 8 - draw(st.integers(0, 7))  # drawn this way round, the simplest example is the deepest
    while True:
        keys = list(node) if isinstance(node, dict) else list(range(len(node))) if isinstance(node, list) else []
        if not keys:
            break
        inner = [k for k in keys if isinstance(node[k], dict | list) and node[k]]  # type: ignore[index]
        deeper = bool(inner) and len(path) + 1 < stop_at
        k = draw(st.sampled_from(inner if deeper else keys))
        child = node[k]  # type: ignore[index]
        if not deeper:
            op = draw(st.sampled_from(["replace", "replace", "replace", "delete", "add"]))
            if op == "replace":
                node[k] = draw(_ANY)  # type: ignore[index]
            elif op == "delete":
                del node[k]  # type: ignore[arg-type,index]
            elif isinstance(node, dict):
                node[draw(st.text(min_size=1, max_size=6))] = draw(_ANY)
            else:
                node.insert(k, draw(_ANY))  # type: ignore[union-attr,arg-type]
            path.append(f"{op} {k}")
            break
        path.append(str(k))
        node = child
    out = Mutant(doc)
    out.where = "/".join(path)
    return out, out.where


@settings(max_examples=400, deadline=None)
@given(mutated())
def test_mutated_documents_are_refused_naming_the_key_or_load_faithfully(case):
    doc, where = case
    try:
        agent = knowledge.from_dict(dict(doc), "fuzz.json")
    except KnowledgeError as e:
        msg = str(e)
        assert msg.startswith("fuzz.json: ") and len(msg) > len("fuzz.json: ") + 5, (where, msg)
        return
    # Accepted: then it must mean exactly what it says - loading copies every field, nothing is dropped,
    # clipped or wrapped (a loosened range check, or a value silently reinterpreted, fails here).
    origin = {k: doc[k] for k in knowledge.ORIGIN_KEYS if k in doc}
    assert _canonical(knowledge.to_dict(agent) | origin) == _canonical(doc), where
    assert np.all(np.isfinite(agent.q.table))


def test_the_mutation_fuzz_reaches_deep_into_the_document():
    """The fuzz above is not stuck at the top-level key check: most examples change a nested value."""
    depths = []

    @settings(max_examples=400, deadline=None, database=None)
    @given(mutated())
    def collect(case):
        depths.append(case[1].count("/"))

    collect()
    assert sum(d >= 1 for d in depths) > 0.75 * len(depths)  # below the top-level keys
    assert sum(d >= 3 for d in depths) > 0.03 * len(depths)  # e.g. one cell of one class (about 12 % seen)
