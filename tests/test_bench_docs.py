"""Figures generated, never typed (issue 17): README's and docs/benchmarks.md's speed figures come from
the raw JSON in docs/bench/, and the command that rewrites them keeps them so."""

import json
import shutil
from pathlib import Path

import pytest
from harness import report as benchreport

from doc_figures import NUMBER, json_numbers
from wisardq.cli import main

ROOT = Path(__file__).resolve().parent.parent
BENCH = ROOT / "docs" / "bench"


def appears_in(token: str, values: list[float]) -> bool:
    """Is the printed number ``token`` one of ``values`` printed to the same decimals?"""
    plain = token.replace(",", "")
    decimals = len(plain.split(".")[1]) if "." in plain else 0
    return any(f"{v:.{decimals}f}" == plain for v in values)


def speed_section(readme: str) -> str:
    return readme.split("## Speed", 1)[1].split("\n## ", 1)[0]


def test_every_speed_number_in_the_readme_is_in_the_latest_raw_json():
    values = json_numbers(json.loads((BENCH / benchreport.RAW).read_text()))
    section = speed_section((ROOT / "README.md").read_text())
    tokens = NUMBER.findall(section)
    assert len(tokens) >= 8, section
    missing = [t for t in tokens if not appears_in(t, values)]
    assert not missing, f"README's speed numbers without raw data in docs/bench/bench.json: {missing}"


def test_a_typed_number_would_be_caught():
    values = json_numbers(json.loads((BENCH / benchreport.RAW).read_text()))
    assert not appears_in("1,710,000", values)  # the old '1.71 M' with no raw data behind it
    assert not appears_in("704,411", values)


@pytest.mark.parametrize("doc", ["README.md", "docs/benchmarks.md"])
def test_generated_sections_are_up_to_date(doc):
    text = (ROOT / doc).read_text()
    found = benchreport.marked(text)
    assert found, f"{doc} has no generated section"
    assert benchreport.render(text, benchreport.sections(BENCH), doc) == text, (
        f"{doc} differs from its raw JSON: run wisardq bench --render docs/bench --into README.md docs/benchmarks.md"
    )


def test_render_rewrites_only_the_marked_sections(tmp_path):
    shutil.copy(BENCH / benchreport.RAW, tmp_path / benchreport.RAW)
    doc = tmp_path / "doc.md"
    doc.write_text(
        "# Title\n\ntyped 1.71 M stays outside\n\n<!-- generated:bench-speed -->\nold 1.71 M\n"
        "<!-- /generated:bench-speed -->\ntail\n"
    )
    assert main(["bench", "--render", str(tmp_path), "--into", str(doc)]) == 0
    text = doc.read_text()
    head = f"<!-- generated:bench-speed by `{benchreport.COMMAND}`; do not edit -->"
    assert text.startswith(f"# Title\n\ntyped 1.71 M stays outside\n\n{head}\nOn this ")
    assert "old 1.71 M" not in text and text.endswith("<!-- /generated:bench-speed -->\ntail\n")
    assert main(["bench", "--render", str(tmp_path), "--into", str(doc)]) == 0  # idempotent
    assert doc.read_text() == text


def test_render_refusals_change_nothing(tmp_path, capsys):
    good = tmp_path / "good.md"
    good.write_text("<!-- generated:bench-table -->\nx\n<!-- /generated:bench-table -->\n")
    bad = tmp_path / "bad.md"
    bad.write_text("<!-- generated:bench-nosuch -->\nx\n<!-- /generated:bench-nosuch -->\n")
    shutil.copy(BENCH / benchreport.RAW, tmp_path / benchreport.RAW)
    assert main(["bench", "--render", str(tmp_path), "--into", str(good), str(bad)]) == 2
    err = capsys.readouterr().err
    assert "bad.md" in err and "'nosuch'" in err and "Traceback" not in err
    assert good.read_text() == "<!-- generated:bench-table -->\nx\n<!-- /generated:bench-table -->\n"  # nothing written
    assert main(["bench", "--render", str(tmp_path / "empty"), "--into", str(good)]) == 2
    assert "bench.json: no such file" in capsys.readouterr().err
    plain = tmp_path / "plain.md"
    plain.write_text("no sections\n")
    assert main(["bench", "--render", str(tmp_path), "--into", str(plain)]) == 2
    assert "plain.md: no generated section" in capsys.readouterr().err
    assert main(["bench", "--into", str(plain)]) == 2
    assert "--into goes with --render" in capsys.readouterr().err


def test_write_run_moves_the_previous_run_to_history(tmp_path):
    res = json.loads((BENCH / benchreport.RAW).read_text())
    first = {**res, "date": "2026-01-02T03:04Z"}
    benchreport.write_run(first, tmp_path)
    benchreport.write_run({**res, "date": "2026-02-03T04:05Z"}, tmp_path)
    benchreport.write_run({**res, "date": "2026-03-04T05:06Z"}, tmp_path)
    hist = sorted(p.name for p in (tmp_path / "history").iterdir())
    assert hist == ["2026-01-02T0304Z.json", "2026-01-02T0304Z.md", "2026-02-03T0405Z.json", "2026-02-03T0405Z.md"]
    assert json.loads((tmp_path / "history" / "2026-01-02T0304Z.json").read_text()) == first
    assert json.loads((tmp_path / benchreport.RAW).read_text())["date"] == "2026-03-04T05:06Z"
    assert "| figure |" in (tmp_path / benchreport.TABLE).read_text()


def test_history_runs_keep_their_raw_data():
    hist = BENCH / "history"
    for md in hist.glob("*.md"):
        assert md.with_suffix(".json").exists(), f"{md} has no raw JSON beside it"


def test_the_perf_section_comes_from_perf_md_and_its_absence_is_named(tmp_path, capsys):
    doc = tmp_path / "doc.md"
    doc.write_text("<!-- generated:bench-perf -->\nold\n<!-- /generated:bench-perf -->\n")
    assert main(["bench", "--render", str(tmp_path), "--into", str(doc)]) == 2
    assert f"{tmp_path / benchreport.PERF}: no such file" in capsys.readouterr().err
    assert "old" in doc.read_text()  # nothing written
    shutil.copy(BENCH / benchreport.PERF, tmp_path / benchreport.PERF)
    assert main(["bench", "--render", str(tmp_path), "--into", str(doc)]) == 0
    assert (BENCH / benchreport.PERF).read_text() in doc.read_text()


@pytest.mark.parametrize(
    ("section", "raw", "writer", "row", "value"),
    [
        ("wheel-start", benchreport.WHEEL_START, "benchmarks/bench_wheel_start.py --out",
         "| first run (empty numba cache)", lambda res: res["cold_s"]["median"]),
        ("stack-chunks", benchreport.STACK_CHUNKS, "benchmarks/stack_chunks.py --out",
         "| 16 KiB anonymous mmaps", lambda res: res["off"]["chunk_maps"]["median"]),
    ],
)  # fmt: skip
def test_a_benchmark_script_section_comes_from_its_json_and_its_absence_names_the_script(
    tmp_path, capsys, section, raw, writer, row, value
):
    doc = tmp_path / "doc.md"
    doc.write_text(f"<!-- generated:bench-{section} -->\nold\n<!-- /generated:bench-{section} -->\n")
    assert main(["bench", "--render", str(tmp_path), "--into", str(doc)]) == 2
    err = capsys.readouterr().err
    assert f"{tmp_path / raw}: no such file" in err
    assert writer in err  # the script that writes it, not `wisardq bench`
    assert "old" in doc.read_text()  # nothing written
    res = json.loads((BENCH / raw).read_text())
    shutil.copy(BENCH / raw, tmp_path / raw)
    assert main(["bench", "--render", str(tmp_path), "--into", str(doc)]) == 0
    text = doc.read_text()
    line = next(ln for ln in text.splitlines() if ln.startswith(row))
    assert benchreport.fmt(value(res)) in line
    assert res["command"] in text
