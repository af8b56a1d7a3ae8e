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

Nothing that wisardq did not write is ever removed (issue 23). A finished folder holds a manifest
(:mod:`wisardq.files.manifest`) of its files, and ``--overwrite`` replaces only a folder whose every
entry is listed there; a link, a file, a device or a mount point as ``--out`` is refused. A folder
that is replaced loses only the files its manifest lists, by directory descriptor, never through a
link (:mod:`wisardq.files.removal`).
"""

from __future__ import annotations

import ctypes
import errno
import json
import logging
import os
import re
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager, suppress
from pathlib import Path

from wisardq.errors import UsageError
from wisardq.files import manifest, target_lock
from wisardq.files.disk import DiskError, cannot_write, is_disk_error
from wisardq.files.removal import NotRemovable, remove_listed, remove_tree

log = logging.getLogger(__name__)
OWNER = ".wisardq-owner"  # {"pid": N}: which process writes this temporary folder; "replaced": an old output
RUNS = Path("runs")  # the parent of default run folders
_UNSAFE = re.compile(r"[^A-Za-z0-9_.+-]+")


def safe_part(name: str) -> str:
    """A name fit to be one part of a folder name: no separators, no '..', no leading dot (hidden)."""
    part = _UNSAFE.sub("-", name).strip(".-") or "world"
    return part[:100]


def default_run_folder(world_name: str, robot: str, seed: int, preset: str, reward: str = "table",
                       pairing: tuple[str, str] = ("autowisard", "q")) -> Path:
    """``runs/WORLD-ROBOT-PRESET[-REWARD][-MAKER+LEARNER]-seedS`` from sanitised parts: the reward and the
    pairing only when they are not the paper's (the table; AutoWiSARD + Q-learning), so that two runs
    of the README that differ in what ran do not meet in one folder. A world named ``../../x`` stays
    under runs/."""
    parts = [world_name, robot, preset, *([reward] if reward != "table" else [])]
    parts += ["+".join(pairing)] if pairing != ("autowisard", "q") else []
    out = RUNS / f"{'-'.join(safe_part(p) for p in parts)}-seed{seed}"
    if out.resolve().parent != RUNS.resolve():  # cannot happen with safe parts; checked, not assumed
        raise UsageError(f"run folder {out}: not directly under {RUNS}/")
    return out


def check_target(out: Path, overwrite: bool) -> None:
    """Refuse, before any work, a target that exists and may not be replaced or cannot be written.

    ``--out LINK`` is refused, whatever the link points to (:func:`~wisardq.files.target_lock.refuse_link`).
    """
    full = out.absolute()
    target_lock.refuse_link(out, f"--out {out}")
    if full.resolve() == Path.cwd().resolve() or full.resolve().parent == full.resolve() or not out.name \
            or out.name in (".", ".."):  # fmt: skip
        raise UsageError(f"--out {out}: a run needs a folder of its own (not the current folder, '..' or /)")
    if out.exists() and not out.is_dir():
        raise UsageError(f"--out {out}: exists and is not a folder")
    if out.exists() and os.path.ismount(out):
        raise UsageError(f"--out {out}: is a mount point; wisardq writes a folder of its own, give a folder inside it")
    if out.exists() and any(out.iterdir()):
        if not overwrite:
            raise UsageError(f"--out {out}: folder exists and is not empty; choose another --out or pass --overwrite")
        manifest.check_replaceable(out, f"--out {out}")
    for parent in full.parents:  # the nearest one that exists is where folders get made
        if parent.exists():
            if not parent.is_dir():
                raise UsageError(f"--out {out}: {parent} is not a folder, so nothing can be written under it")
            if os.statvfs(parent).f_flag & os.ST_RDONLY:
                raise DiskError(f"--out {out}: {parent} is on a read-only file system ([Errno {errno.EROFS}] "
                                f"{os.strerror(errno.EROFS)}); nothing was written")  # fmt: skip
            if not os.access(parent, os.W_OK | os.X_OK):
                raise UsageError(f"--out {out}: {parent} is not writable")
            break


@contextmanager
def held(out: Path, overwrite: bool) -> Iterator[None]:
    """Make ``out``'s parent, take ``out``'s lock (:mod:`wisardq.files.target_lock`) and check it again.

    A second process aiming at the same folder stops here with exit 2, naming the holder.
    """
    check_target(out, overwrite)
    try:
        out.absolute().parent.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise cannot_write(e, f"--out {out}") from None
    with target_lock.exclusive(out):
        check_target(out, overwrite)  # what another process left there meanwhile
        yield


def _owner_record(folder: Path) -> dict[str, object] | None:
    try:
        record = json.loads((folder / OWNER).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return record if isinstance(record, dict) else None


def _owner_alive(folder: Path) -> bool | None:
    """True/False whether the process recorded in ``folder`` is running; None if it records none."""
    pid = (_owner_record(folder) or {}).get("pid")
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

    Only folders that hold an :data:`OWNER` file naming a process that no longer runs are removed;
    an old run folder that a killed run was replacing loses only what its manifest lists.
    """
    removed: list[Path] = []
    parent = out.parent if str(out.parent) else Path(".")
    if not parent.is_dir():
        return removed
    for f in parent.glob(f".{out.name}.*"):
        if f.is_dir() and not f.is_symlink() and _owner_alive(f) is False:
            if (_owner_record(f) or {}).get("replaced") is True:
                remove_old(f)
            else:
                remove_owned(f)
            removed.append(f)
    return removed


def owned_folder(path: Path, replaced: bool = False) -> Path:
    """Make (or take over) the hidden folder ``path`` and record this process as its owner.

    ``replaced``: ``path`` is an old output folder swapped out by --overwrite; only its listed files go.
    """
    path.mkdir(parents=True, exist_ok=True)
    record = {"pid": os.getpid(), **({"replaced": True} if replaced else {})}
    (path / OWNER).write_text(json.dumps(record), encoding="utf-8")
    return path


def remove_owned(folder: Path) -> None:
    """Remove a temporary folder made by :func:`owned_folder`, its owner record last.

    A kill midway leaves a folder that is still owned, so the next run may remove it. Removal is by
    directory descriptor and never follows a link: a link in ``folder``'s place is left alone.
    """
    with suppress(NotRemovable, OSError):
        remove_tree(folder, last=(OWNER,))


def remove_old(folder: Path) -> list[str]:
    """Remove the files an old output folder's manifest lists, then the manifest and the owner record.

    Returns what was left: entries wisardq did not write (one that appeared after the check), which
    stay where they are.
    """
    try:
        listed = manifest.read(folder) or set()
    except manifest.ManifestDamaged:
        listed = set()
    try:
        return remove_listed(folder, listed, last=(manifest.NAME, OWNER))
    except NotRemovable as e:
        return [str(e)]


def prepare(out: Path, overwrite: bool) -> Path:
    """Check ``out``, clean stale temporary folders beside it and make the temporary folder to write."""
    check_target(out, overwrite)
    try:
        out.absolute().parent.mkdir(parents=True, exist_ok=True)
        clean_stale(out)
        tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.", suffix=".tmp", dir=out.parent))
    except OSError as e:
        raise cannot_write(e, f"--out {out}") from None
    try:
        return owned_folder(tmp)
    except OSError as e:
        with suppress(OSError, NotRemovable):
            remove_tree(tmp)  # made a moment ago by this process, and nothing else is in it
        raise cannot_write(e, f"--out {out}") from None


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


def seal(folder: Path) -> None:
    """Write ``folder``'s manifest: every file and folder in it is wisardq's (a temporary folder it made)."""
    manifest.write(folder, manifest.listing(folder))


def commit(tmp: Path, out: Path) -> None:
    """Put the complete folder ``tmp`` in place of ``out`` (replacing an old ``out`` only now).

    ``tmp`` is sealed first (its manifest lists what it holds). Replacing swaps the two folders in
    one atomic step where the system can (so ``out`` is the old run or the new one at every moment),
    else renames the old one aside first; the old one then loses only what its manifest lists.
    """
    (tmp / OWNER).unlink(missing_ok=True)
    seal(tmp)
    os.chmod(tmp, 0o755)
    if os.path.lexists(out) and exchange(tmp, out):
        _discard_old(tmp, out)
        return
    if os.path.lexists(out):
        trash = out.with_name(f".{out.name}.old-{os.getpid()}")
        os.replace(out, trash)
        os.replace(tmp, out)
        _discard_old(trash, out)
    else:
        os.replace(tmp, out)


def _discard_old(old: Path, out: Path) -> None:
    """Remove the old folder swapped out of ``out``; say so if something it held was not wisardq's."""
    with suppress(OSError):
        owned_folder(old, replaced=True)  # if killed before it is removed, the next run removes it
    left = remove_old(old)
    if left:
        log.warning("kept %s: the folder %s replaced held %s (it appeared after the check)", old, out,
                    manifest.describe_foreign(left))


class Place:
    """Where a run writes: its checkpoints (``work``) and its results, and how they reach ``out``.

    A run into a new or empty ``out`` checkpoints in ``out`` itself. A run that replaces an existing
    ``out`` (``--overwrite``) checkpoints in the hidden ``.OUT.replacing`` beside it, and the old
    folder is replaced only when the new one is complete. Results of a run without checkpoints are
    written into a hidden temporary folder made before the run, then renamed into place.
    """

    def __init__(self, out: Path, work: Path, tmp: Path | None, created: bool = False) -> None:
        self.out, self.work, self.tmp = out, work, tmp
        self.created = created  # whether ``out`` is made by this run (it was not there before)
        self.staging = out.with_name(f".{out.name}.staging")  # atomic writes' temporary files

    @classmethod
    def fresh(cls, out: Path, overwrite: bool) -> Place:
        replacing = replacing_folder(out)
        if overwrite and os.path.lexists(replacing):  # an abandoned replacement of this folder: replaced too
            manifest.check_replaceable(replacing, f"--overwrite {out}: {replacing}")
            remove_old(replacing)
        created = not out.exists()
        tmp = prepare(out, overwrite)  # made now: an unwritable target fails before the run
        return cls(out, replacing if out.exists() and any(out.iterdir()) else out, tmp, created)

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
    """Yield a temporary folder; on success it becomes ``out`` (replacing it if ``overwrite``).

    ``out``'s lock is held throughout: a second process aiming at it stops with exit 2.
    """
    with held(out, overwrite):
        tmp = prepare(out, overwrite)
        try:
            yield tmp
            commit(tmp, out)
        except OSError as e:
            remove_owned(tmp)
            if is_disk_error(e):
                raise as_written(e, tmp, out) from e
            raise
        except BaseException:
            remove_owned(tmp)
            raise


def as_written(e: OSError, tmp: Path, out: Path) -> OSError:
    """``e`` naming the path as the user knows it: ``out/NAME`` for a file of the temporary folder
    ``tmp``, ``out`` itself for a write that named no file."""
    if not e.filename:
        return OSError(e.errno, e.strerror, str(out))
    path = Path(e.filename)
    if path.is_relative_to(tmp):
        return OSError(e.errno, e.strerror, str(out / path.relative_to(tmp)))
    return e
