"""docs/gym.md's measured figures are what the committed raw JSON in docs/gym/ says (benchmarks/gym_docs.py)."""

from __future__ import annotations

import json
import shlex
from pathlib import Path

import pytest

from doc_figures import NUMBER, benchmark_script, json_numbers
from wisardq.cli.commands.gym import CURVE_WINDOW, _config, _pairs
from wisardq.output import docsection

ROOT = Path(__file__).parents[1]
DOC = ROOT / "docs" / "gym.md"
RAW = ROOT / "docs" / "gym"


GD = benchmark_script("gym_docs")
RAWS = GD.load(RAW)


@pytest.mark.parametrize("run", GD.RUNS, ids=lambda r: r.name)
def test_each_table_is_its_raw_json(run):
    body = docsection.body_of(DOC.read_text(), GD.section(run))
    assert body is not None, f"docs/gym.md has no generated section {GD.section(run)}"
    assert body == GD.render(RAWS[run.name]), f"run {GD.COMMAND}"


def test_the_presets_table_is_the_raw_configs():
    body = docsection.body_of(DOC.read_text(), GD.PRESETS_SECTION)
    assert body is not None and body == GD.presets(RAWS)
    assert "16 one-hot bits" in body and "6 × 3 = 18 thermometer cells" in body


@pytest.mark.parametrize("run", GD.RUNS, ids=lambda r: r.name)
def test_the_raw_json_measured_todays_presets_with_its_own_command(run):
    """A retuned preset or a changed command makes the figures stale: rerun benchmarks/gym_docs.py --out."""
    raw = RAWS[run.name]
    assert raw["command"] == "wisardq " + shlex.join(run.args(RAW / f"{run.name}.png"))
    now = json.loads(json.dumps(_config(run.env_id, _pairs(list(run.sets), "--set")).to_dict()))
    assert {k: now.get(k) for k in raw["output"]["config"]} == raw["output"]["config"]
    assert raw["curve_window"] == CURVE_WINDOW
    assert [s["seed"] for s in raw["output"]["seeds"]] == list(range(GD.SEEDS))
    assert (RAW / f"{run.name}.png").is_file()


def test_the_frozenlake_optimum_is_recomputed_the_same():
    assert GD.frozenlake_optimum() == RAWS["frozenlake"]["optimum"]
    assert 0.7 < RAWS["frozenlake"]["optimum"]["success"] < 0.8  # slippery 4x4: well below certainty


def raw_numbers() -> list[float]:
    """Every number in the raw files (in strings too: the commands), except the commit hash's digits."""
    return json_numbers(list(RAWS.values()), skip=("commit",))


def in_raw(token: str, values: list[float]) -> bool:
    plain = token.replace(",", "")
    if "." not in plain:
        return float(plain) in values  # a whole number must be one exactly, not a rounded one
    return any(f"{v:.{len(plain.split('.')[1])}f}" == plain for v in values)


def measured_prose() -> str:
    """The text around the generated sections, from the presets to the end of the measured runs."""
    text = DOC.read_text()
    part = text[text.index("Defaults per environment") : text.index("## Tests and full runs")]
    for name in docsection.sections(part):
        block = docsection.block_of(part, name)
        assert block is not None
        part = part.replace(block.rstrip("\n"), "")
    return part


def test_every_number_around_the_tables_is_in_the_raw_json():
    values = raw_numbers()
    prose = measured_prose()
    assert "generated:" not in prose and "Measured" in prose
    missing = [t for t in NUMBER.findall(prose) if not in_raw(t, values)]
    assert not missing, f"docs/gym.md states numbers without raw data in docs/gym/: {missing}"


def test_a_typed_number_would_be_caught():
    values = raw_numbers()
    assert in_raw("7,955", values) and in_raw("0.744", values)
    assert not in_raw("214", values)  # the old "9 of 10 seeds reach 500 or 214", never committed
    assert not in_raw("45.2", values)  # the old finer-thermometer seed 9


def test_a_doc_without_a_section_is_refused_and_left_as_it_was(tmp_path, capsys):
    doc = tmp_path / "doc.md"
    only_one = docsection.block(GD.section(GD.RUNS[0]), "old\n", "cmd")
    doc.write_text(f"# Gym\n\n{only_one}")
    assert GD.main(["--from-json", str(RAW), "--into", str(doc)]) == 2
    assert doc.read_text() == f"# Gym\n\n{only_one}"  # not even the section it has was rewritten
    err = capsys.readouterr().err
    assert "doc.md: no generated section 'gym-cartpole'" in err


def test_render_only_rewrites_the_sections_and_nothing_else(tmp_path):
    doc = tmp_path / "doc.md"
    marks = "".join(docsection.block(GD.section(r), "old 1.23\n", "cmd") for r in GD.RUNS)
    marks += docsection.block(GD.PRESETS_SECTION, "old\n", "cmd")
    doc.write_text(f"typed 9.99 stays\n{marks}tail\n")
    assert GD.main(["--from-json", str(RAW), "--into", str(doc)]) == 0
    text = doc.read_text()
    assert text.startswith("typed 9.99 stays\n") and text.endswith("tail\n") and "old 1.23" not in text
    assert docsection.body_of(text, "gym-frozenlake") == GD.render(RAWS["frozenlake"])


def test_run_or_render_must_be_chosen(capsys):
    assert GD.main(["--into", "x.md"]) == 2
    assert "expected one of --out DIR" in capsys.readouterr().err
