"""``--record FILE`` follows the rules of issue 23 (docs/reliability.md, "Nothing destroyed"): never through a
symbolic link, ``--overwrite`` replaces only a recording wisardq wrote (the folder's manifest lists it), and a
file-size limit is exit 74 with nothing of the user's changed. Scratch folders only; real processes for the limit."""

from __future__ import annotations

import os
import resource
import subprocess
import sys

import pytest

from wisardq.cli import main
from wisardq.errors import EXIT_DISK
from wisardq.files import manifest

ENV = {**os.environ, "SDL_VIDEODRIVER": "dummy"}


def record(tmp_path, target, *more: str) -> int:
    """A short run into a new folder of its own, recorded into ``target``."""
    out = tmp_path / f"run{len(list(tmp_path.glob('run*')))}"
    return main(["run", "--cycles", "40", "--out", str(out), "--quiet", "--record", str(target),
                 "--record-stride", "20", *more])  # fmt: skip


@pytest.mark.parametrize("kind", ["file", "folder", "nothing"])
def test_record_through_a_link_is_refused_and_its_target_untouched(tmp_path, capsys, kind):
    (tmp_path / "mine").mkdir()
    target = {"file": tmp_path / "mine" / "keep.gif", "folder": tmp_path / "mine", "nothing": tmp_path / "gone"}[kind]
    if kind == "file":
        target.write_bytes(b"the user's own")
    link = tmp_path / "run.gif"
    link.symlink_to(target)
    assert record(tmp_path, link, "--overwrite") == 2
    assert "symbolic link" in capsys.readouterr().err
    assert link.is_symlink() and os.readlink(link) == str(target)
    assert kind != "file" or target.read_bytes() == b"the user's own"
    assert sorted(p.name for p in (tmp_path / "mine").iterdir()) == (["keep.gif"] if kind == "file" else [])


def test_overwrite_replaces_only_a_recording_wisardq_wrote(tmp_path, capsys):
    theirs = tmp_path / "theirs.gif"
    theirs.write_bytes(b"GIF89a the user's own")
    assert record(tmp_path, theirs, "--overwrite") == 2
    assert "not written by wisardq" in capsys.readouterr().err and theirs.read_bytes() == b"GIF89a the user's own"
    ours = tmp_path / "ours.gif"
    assert record(tmp_path, ours) == 0 and "ours.gif" in manifest.read(tmp_path)
    first = ours.read_bytes()
    assert record(tmp_path, ours) == 2  # without --overwrite: kept
    assert record(tmp_path, ours, "--overwrite") == 0 and ours.read_bytes()[:6] == first[:6] == b"GIF89a"


def test_a_file_size_limit_while_recording_is_exit_74_and_the_old_recording_kept(tmp_path):
    ours = tmp_path / "ours.gif"
    assert record(tmp_path, ours) == 0
    before = ours.read_bytes()

    def limited() -> None:
        resource.setrlimit(resource.RLIMIT_FSIZE, (4096, 4096))  # the knowledge and metrics fit, not the frames

    p = subprocess.run([sys.executable, "-m", "wisardq", "run", "--cycles", "400", "--out", str(tmp_path / "run2"),
                        "--quiet", "--record", str(ours), "--record-stride", "1", "--overwrite"], capture_output=True,
                       text=True, env=ENV, preexec_fn=limited, timeout=300)  # fmt: skip
    assert p.returncode == EXIT_DISK, p.stderr
    assert "Traceback" not in p.stderr and "File too large" in p.stderr
    assert ours.read_bytes() == before  # the recording that was there is whole
    assert [n for n in os.listdir(tmp_path) if n.startswith(".")] == [".wisardq-manifest.json"]  # no stray temp
