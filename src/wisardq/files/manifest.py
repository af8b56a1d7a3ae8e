"""The record of what wisardq wrote into a folder: ``.wisardq-manifest.json``.

wisardq replaces or removes only what it wrote and recorded. Every output folder it makes (a run
folder, a ``reproduce`` report, a ``sweep report``) holds a manifest listing its files, and a
folder that wisardq writes loose files into (``export``, ``compare``, ``worlds generate``) holds
one listing those files. ``--overwrite`` then replaces a folder only when every entry in it is
listed (:func:`foreign` is empty), and a loose file only when it is listed (:func:`check_claim`).

A listed name is a relative path of a regular file (``trace/trace-1.npz``) or, ending in ``/``,
of a folder (``trace/``). A folder is wisardq's when it is listed or holds listed files; a symbolic
link, a FIFO, a device or a mount point never is, whatever its name. Listing a name before the file
is written costs nothing: a listed file that is missing is not foreign. So every writer records a
name first and writes it second, and a kill in between leaves nothing unlisted.

The manifest is untrusted input like any other file: it is read through :mod:`wisardq.files.safe_read`
and validated by a pydantic schema; a damaged one makes the folder foreign (nothing is replaced).
"""

from __future__ import annotations

import json
import os
import stat
from collections.abc import Iterable
from pathlib import Path, PurePosixPath
from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from wisardq.errors import ManifestDamaged, UsageError
from wisardq.files import atomic, safe_read
from wisardq.files.removal import folders_of

NAME = ".wisardq-manifest.json"
FORMAT = "wisardq-manifest"
MAX_BYTES = 4 * 1024 * 1024
MAX_FILES = 100_000
SHOWN = 3  # foreign entries a message names


def _relative(name: str) -> str:
    """A listed name: ``a/b.json`` for a file, ``a/`` for a folder."""
    path = name.removesuffix("/")
    p = PurePosixPath(path)
    if not path or p.is_absolute() or ".." in p.parts or str(p) != path or "\\" in name:
        raise ValueError(f"expected a relative path inside the folder, got {name!r}")
    return name


_Name = Annotated[str, Field(min_length=1, max_length=4096)]


class Manifest(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, frozen=True)

    format: Literal["wisardq-manifest"]
    version: Literal[1]
    files: Annotated[list[_Name], Field(max_length=MAX_FILES)]

    def model_post_init(self, context: object) -> None:
        for f in self.files:
            _relative(f)


def read(folder: Path) -> set[str] | None:
    """The names ``folder``'s manifest lists; None if it has none. Raises :class:`ManifestDamaged`."""
    path = folder / NAME
    try:
        st = os.stat(path, follow_symlinks=False)
    except (FileNotFoundError, NotADirectoryError):
        return None
    if not stat.S_ISREG(st.st_mode):
        raise ManifestDamaged(f"{path}: is not a regular file")
    try:
        doc = safe_read.load_json(path, limit=MAX_BYTES, kind="manifest")
        return set(Manifest.model_validate(doc).files)
    except ValidationError as e:
        first = e.errors()[0]
        where = ".".join(str(k) for k in first["loc"]) or "document"
        raise ManifestDamaged(f"{path}: {where}: {first['msg']}") from None
    except (UsageError, ValueError) as e:
        raise ManifestDamaged(f"{path}: {e}") from None


def write(folder: Path, files: Iterable[str], staging: Path | None = None) -> None:
    """Write ``folder``'s manifest listing ``files`` (atomically; temporary file in ``staging`` if given)."""
    names = sorted({_relative(f) for f in files} - {NAME})
    doc = {"format": FORMAT, "version": 1, "files": names}
    atomic.write_text(folder / NAME, json.dumps(doc, indent=1) + "\n", staging)


def record(folder: Path, names: Iterable[str], staging: Path | None = None) -> None:
    """Add ``names`` to ``folder``'s manifest (made if missing); names listed before that are gone are dropped.

    Call it right before writing the files it names, with all the names of one step in one call
    (a name recorded by an earlier call and not yet written would be dropped). A damaged manifest
    is replaced only by one that keeps nothing of it: the files it listed become foreign, never
    wisardq's by accident.
    """
    try:
        have = read(folder) or set()
    except ManifestDamaged:
        have = set()
    kept = {f for f in have if os.path.lexists(folder / f.removesuffix("/"))}
    new = set(names)
    if new <= kept and kept == have:
        return
    write(folder, kept | new, staging)


def listing(folder: Path) -> list[str]:
    """The relative paths of every regular file and folder (``NAME/``) under ``folder``, links not followed
    (a link or a special file is never listed), its manifest aside."""
    found: list[str] = []
    for root, dirs, files in os.walk(folder, followlinks=False):
        base = Path(root).relative_to(folder).as_posix()
        prefix = "" if base == "." else base + "/"
        for name in files:
            if _is_regular(Path(root) / name):
                found.append(prefix + name)
        found.extend(prefix + name + "/" for name in dirs if not (Path(root) / name).is_symlink())
    return sorted(f for f in found if f != NAME)


def foreign(folder: Path) -> list[str]:
    """The entries of ``folder`` that wisardq did not write and record (relative paths, sorted).

    Every entry when the folder has no manifest. Raises :class:`ManifestDamaged` for a damaged one.
    """
    listed = read(folder)
    if listed is None:
        return sorted(e.name for e in os.scandir(folder))
    holders = folders_of(listed)
    device = os.stat(folder).st_dev
    found: list[str] = []

    def walk(path: Path, prefix: str) -> None:
        with os.scandir(path) as it:
            for entry in it:
                rel = prefix + entry.name
                st = entry.stat(follow_symlinks=False)
                if stat.S_ISDIR(st.st_mode) and rel in holders and st.st_dev == device:
                    walk(path / entry.name, rel + "/")
                elif not (stat.S_ISREG(st.st_mode) and (rel in listed or rel == NAME)):
                    found.append(rel)

    walk(folder, "")
    return sorted(found)


def describe_foreign(names: list[str]) -> str:
    """``3 entries it did not write (notes.txt, sub, thesis.tex)``, at most :data:`SHOWN` of them named."""
    shown = ", ".join(names[:SHOWN]) + (f" and {len(names) - SHOWN} more" if len(names) > SHOWN else "")
    return f"{len(names)} {'entry' if len(names) == 1 else 'entries'} wisardq did not write ({shown})"


def _is_regular(path: Path) -> bool:
    return stat.S_ISREG(os.stat(path, follow_symlinks=False).st_mode)


def check_replaceable(folder: Path, what: str) -> None:
    """Refuse (:class:`UsageError`) to replace ``folder`` unless it holds only what wisardq recorded.

    ``what`` starts the message, e.g. ``--out runs/x``.
    """
    if folder.is_symlink() or not folder.is_dir():
        raise UsageError(f"{what}: not replaced: it is a link or not a folder; nothing was touched")
    try:
        stray = foreign(folder)
    except ManifestDamaged as e:
        raise UsageError(f"{what}: not replaced: its manifest is damaged ({e}); nothing was touched") from None
    if stray:
        raise UsageError(
            f"{what}: --overwrite replaces only a folder that wisardq wrote, and this one holds "
            f"{describe_foreign(stray)}; nothing was touched (choose another folder, or remove it yourself)"
        )


def check_claim(folder: Path, names: list[str], *, overwrite: bool, what: str) -> None:
    """Refuse (:class:`UsageError`, naming the files) to write the files ``names`` in ``folder`` unless
    each that exists may be replaced: only with ``overwrite``, and only if ``folder``'s manifest lists
    it as a regular file wisardq wrote. A caller then :func:`record`s the names, then writes them.
    """
    there = [n for n in names if os.path.lexists(folder / n)]
    if there and not overwrite:
        raise UsageError(f"{what}: {', '.join(there)} already there; pass --overwrite to replace")
    try:
        listed = read(folder) or set()
    except ManifestDamaged as e:
        listed = set()
        if there:
            raise UsageError(f"{what}: {', '.join(there)} not replaced: the manifest is damaged ({e})") from None
    theirs = [n for n in there if n not in listed or not _is_regular(folder / n)]
    if theirs:
        raise UsageError(
            f"{what}: {', '.join(theirs)} in {folder} {'was' if len(theirs) == 1 else 'were'} not written by wisardq "
            "(not in its manifest), so it is not replaced; move it away or choose another place"
        )
