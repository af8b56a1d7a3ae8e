"""``wisardq worlds generate``: seeded world files, byte for byte; bad input is exit 2 and writes nothing."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from wisardq.cli import main
from wisardq.files.manifest import NAME as MANIFEST
from wisardq.sim.world import load_world
from wisardq.sim.worldgen import world_yaml


def files_in(folder: Path) -> list[str]:
    """The folder's entries, its manifest aside (what wisardq wrote there is listed in it)."""
    return sorted(p.name for p in folder.iterdir() if p.name != MANIFEST)


def test_generate_writes_the_seeded_world_byte_for_byte(tmp_path, capsys):
    a, b = tmp_path / "a.yaml", tmp_path / "deeper" / "b.yaml"
    assert main(["worlds", "generate", "--seed", "42", "--kind", "rooms", "--out", str(a)]) == 0
    assert main(["worlds", "generate", "--kind", "rooms", "--out", str(b), "--seed", "42"]) == 0
    assert a.read_bytes() == b.read_bytes() == world_yaml(42, "rooms").encode("utf-8")
    out = capsys.readouterr().out
    assert f"wrote {a}: gen-rooms-42" in out and "start (" in out
    assert load_world(a).name == "gen-rooms-42"
    assert files_in(tmp_path) == ["a.yaml", "deeper"]  # no temporary files left behind


def test_generate_defaults_to_mixed_and_stdout(capsys):
    assert main(["worlds", "generate", "--seed", "3"]) == 0
    assert capsys.readouterr().out == world_yaml(3, "mixed")
    assert main(["worlds", "generate", "--seed", "3", "--kind", "corridors"]) == 0
    assert capsys.readouterr().out == world_yaml(3, "corridors") != world_yaml(3, "mixed")


def test_generate_json_describes_the_written_file(tmp_path, capsys):
    out = tmp_path / "w.yaml"
    assert main(["worlds", "generate", "--seed", "9", "--kind", "clutter", "--out", str(out), "--json"]) == 0
    row = json.loads(capsys.readouterr().out)
    assert row["name"] == "gen-clutter-9" and row["kind"] == "clutter" and row["seed"] == 9
    assert row["source"] == str(out)
    assert main(["worlds", str(out), "--json"]) == 0  # the listing reads it like any world file
    (listed,) = json.loads(capsys.readouterr().out)
    assert listed == {k: v for k, v in row.items() if k not in ("kind", "seed")}


def test_overwrite_is_explicit_and_replaces_only_a_world_wisardq_wrote(tmp_path, capsys):
    out = tmp_path / "w.yaml"
    assert main(["worlds", "generate", "--seed", "2", "--out", str(out)]) == 0
    assert main(["worlds", "generate", "--seed", "1", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert str(out) in err and "--overwrite" in err and "Traceback" not in err
    assert out.read_text() == world_yaml(2, "mixed")
    assert main(["worlds", "generate", "--seed", "1", "--out", str(out), "--overwrite"]) == 0
    assert out.read_text() == world_yaml(1, "mixed")
    assert files_in(tmp_path) == ["w.yaml"]
    mine = tmp_path / "mine.yaml"  # a world file of the user's own is never replaced, --overwrite or not
    mine.write_text("keep me\n")
    assert main(["worlds", "generate", "--seed", "1", "--out", str(mine), "--overwrite"]) == 2
    err = capsys.readouterr().err
    assert "mine.yaml" in err and "not written by wisardq" in err and "Traceback" not in err
    assert mine.read_text() == "keep me\n"


@pytest.mark.parametrize(
    ("args", "says"),
    [
        (["--seed", "1", "--kind", "maze"], ["'maze'", "rooms, clutter, corridors, mixed"]),
        ([], ["--seed S", "[0, 2**64)"]),
        (["env1", "--seed", "1"], ["unexpected argument 'env1'"]),
        (["--seed", "1", "--overwrite"], ["--overwrite needs --out"]),
    ],
)
def test_generate_bad_input_is_exit_2(capsys, args, says):
    assert main(["worlds", "generate", *args]) == 2
    err = capsys.readouterr().err
    assert err.startswith("wisardq worlds: error: ") and "Traceback" not in err
    for text in says:
        assert text in err


@pytest.mark.parametrize("seed", ["-1", "18446744073709551616", "x"])
def test_generate_bad_seed_is_exit_2(capsys, seed):
    with pytest.raises(SystemExit) as exc:
        main(["worlds", "generate", "--seed", seed])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "--seed" in err and "[0, 2**64)" in err and "Traceback" not in err


def test_out_under_a_file_or_at_a_folder_is_exit_2(tmp_path, capsys):
    blocker = tmp_path / "plain.txt"
    blocker.write_text("a file\n")
    assert main(["worlds", "generate", "--seed", "1", "--out", str(blocker / "sub" / "w.yaml")]) == 2
    err = capsys.readouterr().err
    assert f"{blocker} is a file, not a folder" in err
    assert main(["worlds", "generate", "--seed", "1", "--out", str(tmp_path)]) == 2
    assert "is a folder" in capsys.readouterr().err
    assert files_in(tmp_path) == ["plain.txt"] and blocker.read_text() == "a file\n"


def test_generate_options_need_generate(capsys):
    assert main(["worlds", "env1", "--seed", "3"]) == 2
    assert "--seed is for 'wisardq worlds generate" in capsys.readouterr().err
    assert main(["worlds", "env1", "--json"]) == 0  # describing worlds works as before
    assert json.loads(capsys.readouterr().out)[0]["name"] == "env1"


def test_a_world_file_named_generate_is_reached_by_its_path(tmp_path, capsys, monkeypatch):
    (tmp_path / "generate").write_text(world_yaml(5, "rooms"))
    monkeypatch.chdir(tmp_path)
    assert main(["worlds", "./generate", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)[0]["name"] == "gen-rooms-5"
