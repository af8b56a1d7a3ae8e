"""Nothing destroyed (issue 23): wisardq replaces or removes only what it wrote and recorded, never
through a symbolic link; a full or read-only disk is exit 74 with the knowledge kept; one writer per
target. Real processes and real file systems (a tmpfs mounted as root for full and read-only disks),
no mocks of ``os``."""

from __future__ import annotations

import json
import os
import resource
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from scratch_fs import read_only
from wisardq.cli import main
from wisardq.errors import EXIT_DISK
from wisardq.files import manifest, removal, target_lock
from wisardq.files.manifest import NAME as MANIFEST
from wisardq.sim.worldgen import world_yaml

RESULTS = ["hits.png", "knowledge.json", "metrics.json", "patterns.png", "states.png", "trace.png"]
ENV = {**os.environ, "SDL_VIDEODRIVER": "dummy"}


def tree(root: Path) -> dict[str, bytes | str]:
    """Every entry under ``root`` (links not followed): file bytes, link targets, folders as 'dir'."""
    out: dict[str, bytes | str] = {}
    for dirpath, dirs, files in os.walk(root, followlinks=False):
        for name in dirs + files:
            p = Path(dirpath) / name
            rel = str(p.relative_to(root))
            out[rel] = f"-> {os.readlink(p)}" if p.is_symlink() else ("dir" if p.is_dir() else p.read_bytes())
    return out


def precious(root: Path) -> Path:
    """A folder of the user's own: a file and a file in a subfolder."""
    root.mkdir(parents=True)
    (root / "precious.txt").write_text("years of work\n")
    (root / "sub").mkdir()
    (root / "sub" / "deep.txt").write_text("more\n")
    return root


def run(out: Path, *more: str, cycles: str = "60", seed: str = "0") -> int:
    return main(["run", "--cycles", cycles, "--seed", seed, "--out", str(out), "--quiet", *more])


def hidden(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if p.name.startswith("."))


# -- symbolic links ------------------------------------------------------------------------------


@pytest.mark.parametrize("overwrite", [False, True])
def test_out_as_a_link_to_a_folder_is_refused_and_nothing_behind_it_changes(tmp_path, capsys, overwrite):
    data = precious(tmp_path / "data")
    (tmp_path / "out").symlink_to(data)
    before, beside = tree(data), sorted(p.name for p in tmp_path.iterdir())
    assert run(tmp_path / "out", *(["--overwrite"] if overwrite else [])) == 2
    err = capsys.readouterr().err
    assert "is a symbolic link" in err and "Traceback" not in err
    assert tree(data) == before
    assert (tmp_path / "out").is_symlink() and os.readlink(tmp_path / "out") == str(data)
    assert sorted(p.name for p in tmp_path.iterdir()) == beside  # no .out.*.tmp left


@pytest.mark.parametrize("kind", ["file", "nothing", "run-folder"])
def test_out_as_a_link_to_a_file_to_nothing_or_to_a_wisardq_folder_is_refused(tmp_path, capsys, kind):
    target = tmp_path / "target"
    if kind == "file":
        target.write_text("mine\n")
    elif kind == "run-folder":
        assert run(target) == 0
    (tmp_path / "out").symlink_to(target)
    before = tree(tmp_path)
    assert run(tmp_path / "out", "--overwrite") == 2
    assert "is a symbolic link" in capsys.readouterr().err
    assert tree(tmp_path) == before


def test_a_link_among_the_parents_is_followed_as_the_user_chose(tmp_path):
    real = tmp_path / "big-disk"
    real.mkdir()
    (tmp_path / "runs").symlink_to(real)
    assert run(tmp_path / "runs" / "r") == 0
    assert run(tmp_path / "runs" / "r", "--overwrite", seed="1") == 0
    assert json.loads((real / "r" / "metrics.json").read_text())["seed"] == 1
    assert manifest.read(real / "r") == set(RESULTS) and manifest.foreign(real / "r") == []
    assert sorted(p.name for p in real.iterdir()) == ["r"]
    assert (tmp_path / "runs").is_symlink()


def test_a_folder_swapped_for_a_link_as_it_is_removed_is_not_followed(tmp_path, monkeypatch):
    """The old run folder, already swapped out by --overwrite, is replaced by a link to the user's
    files at the moment its removal opens it: the link is refused, the files stay."""
    data = precious(tmp_path / "data")
    before = tree(data)
    out = tmp_path / "run"
    assert run(out) == 0
    swapped = []

    def swap(path: Path) -> None:
        if path.name.startswith(".run.") and not swapped:  # the old folder, now hidden beside the new one
            shutil.move(path, tmp_path / "moved-away")
            path.symlink_to(data)
            swapped.append(path)

    monkeypatch.setattr(removal, "before_open", swap)
    assert run(out, "--overwrite", seed="2") == 0
    assert swapped and tree(data) == before
    assert json.loads((out / "metrics.json").read_text())["seed"] == 2


def test_removal_by_descriptor_never_enters_a_link_inside_and_refuses_one_on_top(tmp_path):
    data = precious(tmp_path / "data")
    before = tree(data)
    d = tmp_path / ".x.tmp"
    (d / "inner").mkdir(parents=True)
    (d / "inner" / "f").write_text("x")
    (d / "inner" / "to-data").symlink_to(data)
    (d / "to-data-file").symlink_to(data / "precious.txt")
    removal.remove_tree(d)
    assert not d.exists() and tree(data) == before
    (tmp_path / "link").symlink_to(data)
    with pytest.raises(removal.NotRemovable, match="symbolic link"):
        removal.remove_tree(tmp_path / "link")
    with pytest.raises(removal.NotRemovable, match="not a folder"):
        removal.remove_tree(data / "precious.txt")
    assert tree(data) == before


def test_remove_listed_takes_only_listed_regular_files(tmp_path):
    d = tmp_path / "run"
    (d / "trace").mkdir(parents=True)
    (d / "a.json").write_text("1")
    (d / "trace" / "t1.npz").write_text("2")
    (d / "theirs.txt").write_text("3")
    (d / "b.json").symlink_to(d / "theirs.txt")  # listed by name, but a link is never wisardq's
    left = removal.remove_listed(d, ["a.json", "b.json", "trace/t1.npz"])
    assert left == ["b.json", "theirs.txt"]
    assert sorted(p.name for p in d.iterdir()) == ["b.json", "theirs.txt"]


# -- foreign folders and files under every command that takes --out or --overwrite ------------------


def test_run_overwrite_refuses_a_folder_it_did_not_write_naming_a_few_entries(tmp_path, capsys):
    thesis = precious(tmp_path / "thesis")
    for i in range(5):
        (thesis / f"chapter{i}.tex").write_text("\\section{}")
    before = tree(thesis)
    assert run(thesis, "--overwrite") == 2
    err = capsys.readouterr().err
    assert "7 entries wisardq did not write (chapter0.tex, chapter1.tex, chapter2.tex and 4 more)" in err
    assert tree(thesis) == before and hidden(tmp_path) == []


def test_run_overwrite_refuses_a_run_folder_the_user_added_to_and_replaces_a_clean_one(tmp_path, capsys):
    out = tmp_path / "run"
    assert run(out) == 0
    assert manifest.read(out) == set(RESULTS) and manifest.foreign(out) == []
    (out / "notes.txt").write_text("my notes")
    before = tree(out)
    assert run(out, "--overwrite", seed="1") == 2
    assert "1 entry wisardq did not write (notes.txt)" in capsys.readouterr().err
    assert tree(out) == before
    (out / "notes.txt").unlink()
    assert run(out, "--overwrite", seed="1") == 0
    assert sorted(p.name for p in out.iterdir()) == sorted([MANIFEST, *RESULTS])


@pytest.mark.parametrize("damage", ["not json", '{"format": "wisardq-manifest", "version": 1, "files": ["../x"]}',
                                    '{"format": "other", "version": 1, "files": []}'])  # fmt: skip
def test_a_damaged_manifest_makes_the_folder_foreign(tmp_path, capsys, damage):
    out = tmp_path / "run"
    assert run(out) == 0
    (out / MANIFEST).write_text(damage)
    before = tree(out)
    assert run(out, "--overwrite") == 2
    assert "manifest is damaged" in capsys.readouterr().err
    assert tree(out) == before


def test_a_file_a_device_and_a_mount_point_as_out_are_refused(tmp_path, capsys, scratch_mount):
    f = tmp_path / "f"
    f.write_text("mine")
    for target in (f, Path("/dev/null")):
        assert run(target, "--overwrite") == 2
        assert "exists and is not a folder" in capsys.readouterr().err
    assert f.read_text() == "mine"
    with scratch_mount(tmp_path / "mnt") as mnt:
        assert run(mnt, "--overwrite") == 2
        assert "is a mount point" in capsys.readouterr().err
        assert list(mnt.iterdir()) == []


def test_reproduce_overwrite_refuses_a_foreign_folder(tmp_path, capsys):
    thesis = precious(tmp_path / "thesis")
    before = tree(thesis)
    assert main(["reproduce", "--seeds", "1", "--learning-seeds", "0", "--out", str(thesis), "--overwrite",
                 "--quiet"]) == 2  # fmt: skip
    assert "wisardq did not write" in capsys.readouterr().err
    assert tree(thesis) == before and hidden(tmp_path) == []


def test_export_overwrite_replaces_only_the_files_export_wrote(tmp_path, capsys):
    out = tmp_path / "brick"
    out.mkdir()
    (out / "knowledge.json").write_text('{"mine": "learned on the brick"}')
    (out / "other.txt").write_text("keep")
    assert main(["export", "--brick", "ev3dev", str(out), "--overwrite"]) == 2
    assert "knowledge.json in" in capsys.readouterr().err
    assert (out / "knowledge.json").read_text() == '{"mine": "learned on the brick"}'
    (out / "knowledge.json").rename(tmp_path / "saved.json")
    assert main(["export", "--brick", "ev3dev", str(out), "--seed", "1"]) == 0
    assert main(["export", "--brick", "ev3dev", str(out), "--seed", "2", "--overwrite"]) == 0
    assert (out / "other.txt").read_text() == "keep"
    assert json.loads((out / "knowledge.json").read_text())["rng"] != json.loads((tmp_path / "saved.json").read_text())
    (tmp_path / "link").symlink_to(out)
    assert main(["export", "--brick", "ev3dev", str(tmp_path / "link"), "--overwrite"]) == 2
    assert "symbolic link" in capsys.readouterr().err


def test_worlds_generate_overwrite_replaces_only_a_world_it_wrote(tmp_path, capsys):
    mine = tmp_path / "mine.yaml"
    mine.write_text("my hand-made world\n")
    assert main(["worlds", "generate", "--seed", "3", "--out", str(mine), "--overwrite"]) == 2
    assert "not written by wisardq" in capsys.readouterr().err
    assert mine.read_text() == "my hand-made world\n"
    (tmp_path / "link.yaml").symlink_to(mine)
    assert main(["worlds", "generate", "--seed", "3", "--out", str(tmp_path / "link.yaml"), "--overwrite"]) == 2
    assert "symbolic link" in capsys.readouterr().err and mine.read_text() == "my hand-made world\n"


SPEC = {"robot": "sonar13", "worlds": ["env1"], "cycles": 60, "seeds": 2, "grid": {"qlearning.alpha": [0.1, 0.3]}}


@pytest.mark.parametrize("fmt", ["parquet", "csv"])
def test_sweep_overwrite_removes_only_a_sweep_table(tmp_path, capsys, fmt):
    spec = tmp_path / "spec.yaml"
    spec.write_text(yaml.safe_dump(SPEC, sort_keys=False))
    theirs = tmp_path / f"theirs.{fmt}"
    if fmt == "parquet":
        precious(theirs)
    else:
        theirs.write_text("name,grade\nada,1\n")
    before = tree(tmp_path)
    assert main(["sweep", str(spec), "--out", str(theirs), "--format", fmt, "--overwrite", "--quiet"]) == 2
    assert "removes only a sweep table" in capsys.readouterr().err
    assert tree(tmp_path) == before
    table = tmp_path / f"t.{fmt}"
    assert main(["sweep", str(spec), "--out", str(table), "--format", fmt, "--quiet"]) == 0
    assert main(["sweep", str(spec), "--out", str(table), "--format", fmt, "--overwrite", "--quiet"]) == 0
    (tmp_path / f"link.{fmt}").symlink_to(table)
    assert main(["sweep", str(spec), "--out", str(tmp_path / f"link.{fmt}"), "--format", fmt, "--overwrite",
                 "--quiet"]) == 2  # fmt: skip
    assert "symbolic link" in capsys.readouterr().err and table.exists()


def test_sweep_report_and_compare_replace_only_their_own_files(tmp_path, capsys):
    spec = tmp_path / "spec.yaml"
    spec.write_text(yaml.safe_dump(SPEC, sort_keys=False))
    table = tmp_path / "t.parquet"
    assert main(["sweep", str(spec), "--out", str(table), "--quiet"]) == 0
    rep = tmp_path / "rep"
    rep.mkdir()
    (rep / "SWEEP.md").write_text("my own notes\n")
    assert main(["sweep", "report", str(table), "--out", str(rep), "--quiet"]) == 2
    assert "SWEEP.md in" in capsys.readouterr().err and (rep / "SWEEP.md").read_text() == "my own notes\n"
    (rep / "SWEEP.md").unlink()
    assert main(["sweep", "report", str(table), "--out", str(rep), "--quiet"]) == 0
    assert main(["sweep", "report", str(table), "--out", str(rep), "--quiet"]) == 0  # its own: replaced
    doc = tmp_path / "C.md"
    (tmp_path / "learning-curves.png").write_bytes(b"my plot")
    assert main(["compare", "--presets", "paper-sim", "--cycles", "60", "--seeds", "1", "--out", str(doc)]) == 2
    assert "learning-curves.png" in capsys.readouterr().err
    assert (tmp_path / "learning-curves.png").read_bytes() == b"my plot" and not doc.exists()


# -- a full disk loses no learning -------------------------------------------------------------------


def failing_file(err: str) -> str:
    """The name of the file the one-line message says could not be written ('' when the run was
    refused before it started, having written nothing)."""
    assert err.count("\n") == 1 and "Traceback" not in err, err
    if err.endswith("No space left on device; nothing was written\n"):
        return ""
    return err.split("cannot write ", 1)[1].split(":", 1)[0].rsplit("/", 1)[-1]


def test_each_output_file_in_turn_on_a_full_disk(tmp_path, capsys, scratch_mount):
    """A tmpfs a page bigger each time: each file the run writes is in turn the one that finds no room.
    Every time: exit 74, one line naming it, the old run folder unchanged, nothing hidden left, and
    the knowledge kept beside the folder whenever there was room for it."""
    failed: set[str] = set()
    with scratch_mount(tmp_path / "disk", size="512k") as disk:
        old = disk / "run"
        assert run(old) == 0
        before = tree(old)
        free = shutil.disk_usage(disk).free
        filler = disk / "filler"
        for room in range(0, 320 * 1024, 8192):  # the smallest file takes more than 8 KiB
            filler.write_bytes(b"\0" * max(0, free - room))
            code = run(old, "--overwrite", seed="1")
            err = capsys.readouterr().err
            filler.unlink()
            if code == 0:
                break
            assert code == EXIT_DISK, err
            name = failing_file(err)
            failed.add(name)
            assert tree(old) == before, f"the old run changed when {name} found no room"
            rescued = sorted(disk.glob("run.knowledge*.json"))
            assert hidden(disk) == []
            if not name:
                assert not rescued
            elif rescued:
                assert f"the learned knowledge is saved in {rescued[0]}" in err
                doc = json.loads(rescued[0].read_text())
                assert doc["qlearning"] and doc["autowisard"]
                rescued[0].unlink()
            else:
                assert "could not be written anywhere" in err
        else:
            pytest.fail("the run never fitted")
    assert set(RESULTS) <= failed, f"never the one that failed: {set(RESULTS) - failed}"


@pytest.mark.parametrize("limit_of", ["nothing", "knowledge", "largest"])
def test_a_file_size_limit_is_exit_74_with_the_knowledge_kept(tmp_path, limit_of):
    """``ulimit -f`` (RLIMIT_FSIZE) in a real process: the write past it fails with EFBIG."""
    ref = tmp_path / "ref"
    assert run(ref, cycles="3000", seed="4") == 0
    sizes = {f: (ref / f).stat().st_size for f in RESULTS}
    largest, second = sorted(sizes.values())[-1:-3:-1]  # metrics.json holds timings: its size varies a little
    limit = {"nothing": 0, "knowledge": sizes["knowledge.json"], "largest": (largest + second) // 2}[limit_of]
    out = tmp_path / "run"
    assert run(out, cycles="50") == 0
    before = tree(out)

    def limited() -> None:
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))

    p = subprocess.run([sys.executable, "-m", "wisardq", "run", "--cycles", "3000", "--seed", "4", "--out", str(out),
                        "--overwrite", "--quiet"], capture_output=True, text=True, env=ENV, preexec_fn=limited,
                       timeout=300)  # fmt: skip
    assert p.returncode == EXIT_DISK, p.stderr
    assert "File too large" in p.stderr and "Traceback" not in p.stderr and p.stderr.count("\n") == 1
    assert tree(out) == before
    rescued = tmp_path / "run.knowledge.json"
    if limit_of == "nothing":  # not even the run's temporary folder: refused before the run
        assert "nothing was written" in p.stderr and not rescued.exists()
    else:
        assert rescued.read_bytes() == (ref / "knowledge.json").read_bytes()  # the whole run's learning
    assert hidden(tmp_path) == []


def test_a_checkpointed_run_on_a_full_disk_keeps_its_checkpoint_and_resumes(tmp_path, capsys, scratch_mount):
    ref = tmp_path / "ref"
    assert run(ref, cycles="6000", seed="7") == 0
    with scratch_mount(tmp_path / "disk", size="16m") as disk:
        out = disk / "run"
        filler = disk / "filler"
        code, err = 0, ""
        for room in (int(64 * 1024 * 1.25**k) for k in range(30)):  # room for a checkpoint or two, not for the end
            shutil.rmtree(out, ignore_errors=True)
            for f in disk.glob("run.knowledge*"):
                f.unlink()
            filler.write_bytes(b"\0" * max(0, shutil.disk_usage(disk).free - room))
            code = run(out, "--checkpoint-every", "2000", cycles="6000", seed="7")
            filler.unlink()
            err = capsys.readouterr().err
            if code == EXIT_DISK and "checkpoint is kept" in err:
                break
        assert code == EXIT_DISK and f"wisardq run --resume {out}" in err, err
        assert hidden(disk) == []
        assert main(["run", "--resume", str(out), "--quiet"]) == 0
        assert (out / "knowledge.json").read_bytes() == (ref / "knowledge.json").read_bytes()


def test_a_read_only_disk_is_exit_74_before_the_run_and_nothing_changes(tmp_path, capsys, scratch_mount):
    with scratch_mount(tmp_path / "ro") as ro:
        assert run(ro / "run") == 0
        before = tree(ro)
        read_only(ro)
        assert run(ro / "run", "--overwrite", cycles=str(10**9)) == EXIT_DISK  # refused at once, not after
        err = capsys.readouterr().err
        assert "read-only file system" in err and "Traceback" not in err
        assert main(["worlds", "generate", "--seed", "1", "--out", str(ro / "w.yaml")]) == EXIT_DISK
        assert "Read-only file system" in capsys.readouterr().err
        assert tree(ro) == before


# -- one writer per folder ------------------------------------------------------------------------


def start(out: Path, seed: int, *more: str) -> subprocess.Popen[str]:
    return subprocess.Popen([sys.executable, "-m", "wisardq", "run", "--cycles", "40000", "--seed", str(seed),
                             "--out", str(out), "--quiet", *more], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, env=ENV)  # fmt: skip


@pytest.mark.parametrize("n", [2, 4])
def test_concurrent_runs_into_one_new_folder_never_replace_each_other(tmp_path, n):
    out = tmp_path / "same"
    procs = [start(out, seed) for seed in range(n)]
    done = [(p.returncode, p.communicate(timeout=600)[1]) for p in procs]
    done = [(p.returncode, err) for p, (_, err) in zip(procs, done, strict=True)]
    winners = [seed for seed, (code, _) in enumerate(done) if code == 0]
    assert len(winners) == 1, done
    for code, err in (d for seed, d in enumerate(done) if seed not in winners):
        assert code == 2 and ("is writing it" in err or "exists and is not empty" in err), err
        assert "Traceback" not in err
    assert json.loads((out / "metrics.json").read_text())["seed"] == winners[0]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["same"]


def test_a_second_writer_is_told_the_holders_pid_by_every_command(tmp_path, capsys):
    spec = tmp_path / "spec.yaml"
    spec.write_text(yaml.safe_dump(SPEC, sort_keys=False))
    commands = {
        "run": ["run", "--cycles", "50", "--quiet", "--out"],
        "resume": ["run", "--resume"],
        "reproduce": ["reproduce", "--seeds", "1", "--learning-seeds", "0", "--quiet", "--out"],
        "sweep": ["sweep", str(spec), "--quiet", "--out"],
        "export": ["export", "--brick", "ev3dev"],
        "worlds": ["worlds", "generate", "--seed", "1", "--out"],
    }
    for name, argv in commands.items():
        target = tmp_path / name
        if name == "resume":
            target.mkdir()
        with target_lock.exclusive(target):
            t0 = time.perf_counter()
            assert main([*argv, str(target)]) == 2, name
            assert time.perf_counter() - t0 < 30
        err = capsys.readouterr().err
        assert f"another wisardq process (pid {os.getpid()}) is writing it" in err, (name, err)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["resume", "spec.yaml"]


def test_a_lock_left_by_a_killed_process_is_taken_over(tmp_path):
    out = tmp_path / "run"
    p = start(out, 0, "--cycles", str(10**9))
    try:
        lock = target_lock.lock_path(out)
        for _ in range(600):
            if lock.exists() and lock.read_text().strip() == str(p.pid):
                break
            time.sleep(0.05)
    finally:
        p.kill()  # a run of 10^9 cycles must not outlive the test
        p.communicate()
    assert lock.exists()  # the file stays, the lock does not
    assert run(out) == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]


def test_generated_world_files_are_recorded_so_they_can_be_replaced(tmp_path):
    out = tmp_path / "w.yaml"
    assert main(["worlds", "generate", "--seed", "5", "--out", str(out)]) == 0
    assert manifest.read(tmp_path) == {"w.yaml"}
    assert main(["worlds", "generate", "--seed", "6", "--out", str(out), "--overwrite"]) == 0
    assert out.read_text() == world_yaml(6, "mixed")


# -- every command that replaces or removes, against links of every kind and a file-size limit ---------

SPEC_TEXT = yaml.safe_dump(SPEC, sort_keys=False)


def command_argv(name: str, target: Path, spec: Path) -> list[str]:
    """``name``'s command line writing (with --overwrite where it has one) into ``target``."""
    return {
        "run": ["run", "--cycles", "50", "--quiet", "--overwrite", "--out", str(target)],
        "reproduce": ["reproduce", "--seeds", "1", "--learning-seeds", "0", "--quiet", "--overwrite", "--out",
                      str(target)],
        "sweep": ["sweep", str(spec), "--quiet", "--overwrite", "--out", str(target)],
        "export": ["export", "--brick", "ev3dev", "--overwrite", str(target)],
        "worlds": ["worlds", "generate", "--seed", "1", "--overwrite", "--out", str(target)],
        "sweep report": ["sweep", "report", str(spec.with_name("t.parquet")), "--quiet", "--out", str(target)],
    }[name]  # fmt: skip


COMMANDS = ["run", "reproduce", "sweep", "export", "worlds", "sweep report"]


@pytest.mark.parametrize("kind", ["folder", "file", "nothing"])
@pytest.mark.parametrize("name", COMMANDS)
def test_no_command_writes_through_a_link_of_any_kind(tmp_path, capsys, name, kind):
    spec = tmp_path / "spec.yaml"
    spec.write_text(SPEC_TEXT)
    if name == "sweep report":
        assert main(["sweep", str(spec), "--out", str(tmp_path / "t.parquet"), "--quiet"]) == 0
    data = precious(tmp_path / "data")
    target = {"folder": data, "file": data / "precious.txt", "nothing": tmp_path / "gone"}[kind]
    (tmp_path / "link").symlink_to(target)
    before = tree(tmp_path)
    assert main(command_argv(name, tmp_path / "link", spec)) == 2
    err = capsys.readouterr().err
    assert "is a symbolic link" in err and "Traceback" not in err, err
    assert tree(tmp_path) == before  # the link, what it points to and everything beside it


@pytest.mark.parametrize("name", ["reproduce", "sweep", "export", "worlds"])
def test_every_command_under_a_file_size_limit_is_exit_74_and_changes_nothing(tmp_path, name):
    """``RLIMIT_FSIZE`` of 64 bytes in a real process: every output file fails with EFBIG (a lock's pid
    and numba's semaphores, a few bytes each, still fit)."""
    spec = tmp_path / "spec.yaml"
    spec.write_text(SPEC_TEXT)
    target = tmp_path / ("w.yaml" if name == "worlds" else "out")
    before = tree(tmp_path)

    def limited() -> None:
        resource.setrlimit(resource.RLIMIT_FSIZE, (64, 64))

    p = subprocess.run([sys.executable, "-m", "wisardq", *command_argv(name, target, spec)], capture_output=True,
                       text=True, env=ENV, preexec_fn=limited, timeout=300)  # fmt: skip
    assert p.returncode == EXIT_DISK, p.stderr
    assert "File too large" in p.stderr and "Traceback" not in p.stderr and p.stderr.count("\n") == 1, p.stderr
    assert str(target) in p.stderr  # the message names where the write failed
    after = tree(tmp_path)
    assert {k: v for k, v in after.items() if k != target.name and v != "dir"} == \
        {k: v for k, v in before.items() if v != "dir"}  # fmt: skip
