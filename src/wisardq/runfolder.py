"""Run folders that appear whole or not at all, and never outside the intended parent.

Everything is written into a hidden temporary folder beside the target (``.OUT.xxxx.tmp``), which is
renamed into place only when complete, so an error or a crash never leaves a half-written run folder
and an existing folder is only replaced when the user asked for it (``--overwrite``), and only once
the new one is complete. The temporary folder is made before the work starts: a target that cannot
be written (under a regular file, a read-only folder) fails then, not after the run.

A run that checkpoints (:class:`Place`) works in ``out`` itself when ``out`` is new or empty, and
in the hidden ``.OUT.replacing`` when it replaces an existing folder, which stays whole until the
new run is complete.

Each temporary folder records the process that owns it (:data:`OWNER`, its pid). A run that was
killed leaves its folder behind; the next run beside it removes the hidden folders whose owner is
provably gone (the file is there and that pid is not running), and no others.
"""

from __future__ import annotations

import ctypes
import errno
import json
import os
import re
import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager, suppress
from pathlib import Path

from wisardq.errors import UsageError

OWNER = ".wisardq-owner"  # {"pid": N}: which process writes this temporary folder
RUNS = Path("runs")  # the parent of default run folders
_UNSAFE = re.compile(r"[^A-Za-z0-9_.+-]+")


def safe_part(name: str) -> str:
    """A name fit to be one part of a folder name: no separators, no '..', no leading dot (hidden)."""
    part = _UNSAFE.sub("-", name).strip(".-") or "world"
    return part[:100]


def default_run_folder(world_name: str, robot: str, seed: int) -> Path:
    """``runs/WORLD-ROBOT-seedS`` from sanitised parts; a world named ``../../x`` stays under runs/."""
    out = RUNS / f"{safe_part(world_name)}-{safe_part(robot)}-seed{seed}"
    if out.resolve().parent != RUNS.resolve():  # cannot happen with safe parts; checked, not assumed
        raise UsageError(f"run folder {out}: not directly under {RUNS}/")
    return out


def check_target(out: Path, overwrite: bool) -> None:
    """Refuse, before any work, a target that exists and may not be replaced or cannot be written."""
    full = out.resolve()
    if full == Path.cwd().resolve() or full.parent == full or not out.name or out.name in (".", ".."):
        raise UsageError(f"--out {out}: a run needs a folder of its own (not the current folder, '..' or /)")
    if out.exists() and not out.is_dir():
        raise UsageError(f"--out {out}: exists and is not a folder")
    if out.exists() and any(out.iterdir()) and not overwrite:
        raise UsageError(f"--out {out}: folder exists and is not empty; choose another --out or pass --overwrite")
    for parent in out.absolute().parents:  # the nearest one that exists is where folders get made
        if parent.exists():
            if not parent.is_dir():
                raise UsageError(f"--out {out}: {parent} is not a folder, so nothing can be written under it")
            if not os.access(parent, os.W_OK | os.X_OK):
                raise UsageError(f"--out {out}: {parent} is not writable")
            break


def _owner_alive(folder: Path) -> bool | None:
    """True/False whether the process recorded in ``folder`` is running; None if it records none."""
    try:
        pid = json.loads((folder / OWNER).read_text(encoding="utf-8"))["pid"]
    except (OSError, ValueError, KeyError, TypeError):
        return None
    if isinstance(pid, bool) or not isinstance(pid, int) or pid <= 0:
        return None
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True  # someone else's live process
    return True


def clean_stale(out: Path) -> list[Path]:
    """Remove the hidden temporary folders of ``out`` (``.NAME.*``) left by runs that were killed.

    Only folders that hold an :data:`OWNER` file naming a process that no longer runs are removed.
    """
    removed: list[Path] = []
    parent = out.parent if str(out.parent) else Path(".")
    if not parent.is_dir():
        return removed
    for f in parent.glob(f".{out.name}.*"):
        if f.is_dir() and not f.is_symlink() and _owner_alive(f) is False:
            remove_owned(f)
            removed.append(f)
    return removed


def owned_folder(path: Path) -> Path:
    """Make (or take over) the hidden folder ``path`` and record this process as its owner."""
    path.mkdir(parents=True, exist_ok=True)
    (path / OWNER).write_text(json.dumps({"pid": os.getpid()}), encoding="utf-8")
    return path


def remove_owned(folder: Path) -> None:
    """Remove a temporary folder made by :func:`owned_folder`, its owner record last.

    ``shutil.rmtree`` deletes in directory order, so a kill midway could take the owner record first
    and leave a folder that no later run may remove. Here a kill leaves the folder still owned.
    """
    try:
        entries = list(folder.iterdir())
    except OSError:
        return
    for f in entries:
        if f.name == OWNER:
            continue
        if f.is_dir() and not f.is_symlink():
            shutil.rmtree(f, ignore_errors=True)
        else:
            f.unlink(missing_ok=True)
    (folder / OWNER).unlink(missing_ok=True)
    with suppress(OSError):
        folder.rmdir()


def prepare(out: Path, overwrite: bool) -> Path:
    """Check ``out``, clean stale temporary folders beside it and make the temporary folder to write."""
    check_target(out, overwrite)
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        clean_stale(out)
        tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.", suffix=".tmp", dir=out.parent))
    except OSError as e:
        raise UsageError(f"--out {out}: cannot write there ({e.strerror or e})") from None
    return owned_folder(tmp)


_RENAME_EXCHANGE = 2  # linux/fs.h


def exchange(a: Path, b: Path) -> bool:
    """Swap two paths in one atomic step (Linux renameat2 RENAME_EXCHANGE); False where unsupported."""
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        renameat2 = libc.renameat2
    except (OSError, AttributeError):
        return False
    at_cwd = -100  # AT_FDCWD
    if renameat2(at_cwd, os.fsencode(a), at_cwd, os.fsencode(b), _RENAME_EXCHANGE) == 0:
        return True
    err = ctypes.get_errno()
    if err in (errno.EINVAL, errno.ENOSYS, errno.EXDEV, errno.ENOTSUP):
        return False  # e.g. a filesystem without it: fall back to two renames
    raise OSError(err, os.strerror(err), str(a))


def commit(tmp: Path, out: Path) -> None:
    """Put the complete folder ``tmp`` in place of ``out`` (replacing an old ``out`` only now).

    Replacing swaps the two folders in one atomic step where the system can (so ``out`` is the
    old run or the new one at every moment), else renames the old one aside first.
    """
    (tmp / OWNER).unlink(missing_ok=True)
    os.chmod(tmp, 0o755)
    if out.exists() and exchange(tmp, out):
        owned_folder(tmp)  # now the old folder: if killed before it is removed, the next run removes it
        remove_owned(tmp)
        return
    if out.exists():
        trash = out.with_name(f".{out.name}.old-{os.getpid()}")
        os.replace(out, trash)
        owned_folder(trash)  # if killed before it is removed, the next run removes it
        os.replace(tmp, out)
        remove_owned(trash)
    else:
        os.replace(tmp, out)


class Place:
    """Where a run writes: its checkpoints (``work``) and its results, and how they reach ``out``.

    A run into a new or empty ``out`` checkpoints in ``out`` itself. A run that replaces an existing
    ``out`` (``--overwrite``) checkpoints in the hidden ``.OUT.replacing`` beside it, and the old
    folder is replaced only when the new one is complete. Results of a run without checkpoints are
    written into a hidden temporary folder made before the run, then renamed into place.
    """

    def __init__(self, out: Path, work: Path, tmp: Path | None) -> None:
        self.out, self.work, self.tmp = out, work, tmp
        self.staging = out.with_name(f".{out.name}.staging")  # atomic writes' temporary files

    @classmethod
    def fresh(cls, out: Path, overwrite: bool) -> Place:
        replacing = replacing_folder(out)
        if overwrite and replacing.exists():
            shutil.rmtree(replacing)  # an abandoned replacement of this folder: --overwrite replaces it too
        tmp = prepare(out, overwrite)  # made now: an unwritable target fails before the run
        return cls(out, replacing if out.exists() and any(out.iterdir()) else out, tmp)

    def begin_checkpoints(self) -> None:
        """Make the checkpoint folder and the staging folder (this process owns the latter)."""
        owned_folder(self.staging)
        self.work.mkdir(parents=True, exist_ok=True)

    def discard_tmp(self) -> None:
        if self.tmp is not None:
            remove_owned(self.tmp)
            self.tmp = None


def replacing_folder(out: Path) -> Path:
    return out.with_name(f".{out.name}.replacing")


@contextmanager
def run_folder(out: Path, overwrite: bool = False) -> Iterator[Path]:
    """Yield a temporary folder; on success it becomes ``out`` (replacing it if ``overwrite``)."""
    tmp = prepare(out, overwrite)
    try:
        yield tmp
        commit(tmp, out)
    except BaseException:
        remove_owned(tmp)
        raise
