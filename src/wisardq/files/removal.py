"""Removal that never follows a symbolic link and never takes what it was not asked to.

Every folder is opened with ``O_NOFOLLOW | O_DIRECTORY`` relative to its parent's descriptor, and
its entries are removed with ``dir_fd=``: a folder swapped for a link between a check and the
removal fails to open (``ELOOP``/``ENOTDIR``) and is left alone, and no path is looked up again
once its folder is open. A link met inside a folder is never entered: :func:`remove_tree` unlinks
the link itself (the target is untouched), :func:`remove_listed` leaves it.

The path's own parents are looked up as given, so ``runs -> /big/disk`` as a parent works; only
the last component, the folder to remove, is held to ``O_NOFOLLOW``.
"""

from __future__ import annotations

import contextlib
import errno
import os
import stat
from collections.abc import Callable, Collection, Iterable, Sequence
from pathlib import Path

from wisardq.errors import NotRemovable

_OPEN_FOLDER = os.O_RDONLY | os.O_DIRECTORY | os.O_NOFOLLOW | os.O_CLOEXEC
_GONE = (errno.ENOENT,)

# Test hook: called with each folder's path just before it is opened, so a test can swap the folder
# for a symbolic link at the worst moment (tests/test_nothing_destroyed.py). None in normal runs.
before_open: Callable[[Path], None] | None = None


def _open(name: str, parent_fd: int | None, shown: Path) -> int | None:
    """A descriptor of the folder ``name`` (relative to ``parent_fd``), or None if it is gone or not a folder."""
    if before_open is not None:
        before_open(shown)
    try:
        return os.open(name, _OPEN_FOLDER, dir_fd=parent_fd)
    except FileNotFoundError:
        return None
    except OSError as e:
        if e.errno in (errno.ELOOP, errno.ENOTDIR):
            return None  # a link or a file now stands there: never followed, never removed as a folder
        raise


def _clear(fd: int, shown: Path, prefix: str, take: Callable[[str, int], bool], last: Sequence[str]) -> list[str]:
    """Remove the entries of the open folder ``fd`` that ``take(relative path, st_mode)`` accepts.

    Returns what was left (relative paths). The names ``last`` (in this folder) go after every other
    entry, in their order, and only once everything else went: a folder that keeps something keeps
    them too (its owner record, its manifest), so it stays one that wisardq knows as its own.
    """
    left: list[str] = []
    with os.scandir(fd) as it:
        entries = sorted(it, key=lambda e: (last.index(e.name) if e.name in last else -1, e.name))
    for entry in entries:
        rel = prefix + entry.name
        mode = entry.stat(follow_symlinks=False).st_mode
        if not take(rel, mode) or (entry.name in last and left):  # a record that names a folder not yet empty stays
            left.append(rel)
        elif stat.S_ISDIR(mode):
            sub = _open(entry.name, fd, shown / entry.name)
            if sub is None:
                left.append(rel)
                continue
            try:
                if os.fstat(sub).st_dev != os.fstat(fd).st_dev:
                    left.append(rel)  # another file system mounted here: not ours to empty
                    continue
                inner = _clear(sub, shown / entry.name, rel + "/", take, ())
            finally:
                os.close(sub)
            left.extend(inner)
            if not inner:
                try:
                    os.rmdir(entry.name, dir_fd=fd)
                except OSError as e:
                    if e.errno not in _GONE:
                        left.append(rel)  # e.g. a file that appeared meanwhile
        else:
            with contextlib.suppress(FileNotFoundError):
                os.unlink(entry.name, dir_fd=fd)  # a link is removed itself, never its target
    return left


def _remove(path: Path, take: Callable[[str, int], bool], last: Sequence[str]) -> list[str]:
    parent = path.parent if str(path.parent) else Path(".")
    try:
        parent_fd = os.open(parent, os.O_RDONLY | os.O_DIRECTORY | os.O_CLOEXEC)
    except FileNotFoundError:
        return []
    try:
        try:
            st = os.stat(path.name, dir_fd=parent_fd, follow_symlinks=False)
        except FileNotFoundError:
            return []
        if stat.S_ISLNK(st.st_mode):
            raise NotRemovable(f"{path}: is a symbolic link; wisardq removes no folder through a link")
        if not stat.S_ISDIR(st.st_mode):
            raise NotRemovable(f"{path}: is not a folder; nothing was removed")
        fd = _open(path.name, parent_fd, path)
        if fd is None:
            raise NotRemovable(f"{path}: was replaced by a link or a file as it was removed; nothing there was removed")
        try:
            opened = os.fstat(fd)
            if not os.path.samestat(st, opened):
                raise NotRemovable(f"{path}: changed while it was removed; nothing there was removed")
            if opened.st_dev != os.fstat(parent_fd).st_dev:
                raise NotRemovable(f"{path}: is a mount point; wisardq removes nothing there")
            left = _clear(fd, path, "", take, last)
        finally:
            os.close(fd)
        if not left:
            try:
                os.rmdir(path.name, dir_fd=parent_fd)  # a link swapped in now: ENOTDIR, not followed
            except OSError as e:
                if e.errno not in _GONE:
                    left.append(".")
        return sorted(left)
    finally:
        os.close(parent_fd)


def folders_of(names: Iterable[str]) -> set[str]:
    """The folders (without the trailing ``/``) that listed names make wisardq's: those listed, and every
    parent of a listed name."""
    out: set[str] = set()
    for name in names:
        path = name.removesuffix("/")
        if name.endswith("/"):
            out.add(path)
        out.update(path.rsplit("/", i)[0] for i in range(1, path.count("/") + 1))
    return out


def remove_tree(path: Path, last: Sequence[str] = ()) -> None:
    """Remove the folder ``path`` and all it holds, the names ``last`` (in it) after everything else.

    For folders wisardq made itself (its hidden temporary folders). A link inside is unlinked, not
    followed. Raises :class:`NotRemovable` if ``path`` is a link, a file or a mount point.
    """
    _remove(path, lambda rel, mode: True, last)


def remove_listed(path: Path, files: Collection[str], last: Sequence[str] = ()) -> list[str]:
    """Remove from the folder ``path`` the regular files named in ``files`` (relative paths; a name
    ending in ``/`` is a folder), then the folders left empty that are named or hold named files,
    then the names ``last``, then ``path`` itself if nothing is left.

    Returns the relative paths of what was left (entries not listed, links, special files): an
    empty list means the folder is gone. Raises :class:`NotRemovable` as :func:`remove_tree` does.
    """
    listed = {f for f in files if not f.endswith("/")} | set(last)
    folders = folders_of(files)

    def take(rel: str, mode: int) -> bool:
        if stat.S_ISDIR(mode):
            return rel in folders
        return stat.S_ISREG(mode) and rel in listed  # a link or a FIFO is never wisardq's, whatever its name

    return _remove(path, take, last)
