"""Safe files: atomic, durable writes, stale temporary files cleaned, one writer per directory.

* :func:`atomic_path`: a reader sees the old file or the whole new one, never a partial write,
  and a finished write survives a power cut (file, then directory, are fsynced).
* :func:`clean_stale_temps`: removes the temporary files of writers that were killed.
* :func:`exclusive_dir`: an exclusive lock on a directory (``DIR/.lock``); a second holder is
  refused at once (not made to wait), with the pid of the first.
"""

from __future__ import annotations

import contextlib
import fcntl
import os
import re
import stat
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["atomic_path", "clean_stale_temps", "exclusive_dir", "fsync_dir", "write_parquet_atomic"]

_TEMP = re.compile(r"^\..+\.(\d+)\.[^.]+\.tmp$")
"""Temporary names of :func:`atomic_path`: ``.{name}.{pid}.{random}.tmp``."""


def fsync_dir(directory: str | os.PathLike[str]) -> None:
    """Flush a directory's entries (a rename or a new file in it) to disk."""
    fd = os.open(directory, os.O_RDONLY | os.O_DIRECTORY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


@contextmanager
def atomic_path(path: str | os.PathLike[str]) -> Iterator[Path]:
    """Yield a new, empty temporary file beside ``path``; on success it replaces ``path``.

    The temporary file is created exclusively with a unique name (:func:`tempfile.mkstemp`:
    never an existing file or a symlink planted at its name), and it must still be that file
    when the write ends; it is fsynced, renamed over ``path``, then the directory is fsynced.
    The parent folder is created if needed; on an exception the temporary file is removed
    (a failure to remove it never hides the exception) and ``path`` is left as it was.

    Raises:
        OSError: The temporary file was replaced (e.g. by a symlink) while it was written.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    prefix = f".{path.name}.{os.getpid()}."
    fd, name = tempfile.mkstemp(prefix=prefix, suffix=".tmp", dir=path.parent)
    created = os.fstat(fd)
    os.close(fd)
    tmp = Path(name)
    try:
        yield tmp
        now = os.lstat(tmp)
        if not stat.S_ISREG(now.st_mode) or (now.st_dev, now.st_ino) != (
            created.st_dev,
            created.st_ino,
        ):
            raise OSError(f"{tmp}: temporary file was replaced while writing {path}")
        fd = os.open(tmp, os.O_RDONLY | os.O_NOFOLLOW)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)
        os.replace(tmp, path)
        fsync_dir(path.parent)
    finally:
        with contextlib.suppress(OSError):
            tmp.unlink(missing_ok=True)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's live process
        return True
    return True


def clean_stale_temps(directory: str | os.PathLike[str]) -> list[Path]:
    """Remove the temporary files of :func:`atomic_path` whose writing process is dead.

    Args:
        directory: A folder written with :func:`atomic_path` (missing: nothing to do).

    Returns:
        The files removed.
    """
    removed = []
    directory = Path(directory)
    if not directory.is_dir():
        return removed
    for entry in directory.iterdir():
        match = _TEMP.match(entry.name)
        if match and not _alive(int(match.group(1))):
            with contextlib.suppress(FileNotFoundError):
                entry.unlink()
                removed.append(entry)
    return removed


@contextmanager
def exclusive_dir(directory: str | os.PathLike[str], what: str = "--out") -> Iterator[Path]:
    """Hold an exclusive lock on ``directory`` (created if needed) for the ``with`` block.

    The lock is :func:`fcntl.flock` on ``DIR/.lock``, released when the block ends or the
    process dies.

    Args:
        directory: The folder to lock.
        what: How error messages name it (e.g. the command-line option).

    Raises:
        ValueError: Another process (or another ``with`` block) holds the lock.
    """
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    lock = directory / ".lock"
    fd = os.open(lock, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW | os.O_CLOEXEC, 0o644)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.pread(fd, 32, 0).decode(errors="replace").strip() or "?"
            raise ValueError(
                f"{what} {directory}: in use by another run (pid {holder}); "
                "wait for it to finish or use another directory"
            ) from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        yield directory
    finally:
        os.close(fd)


def write_parquet_atomic(df: pd.DataFrame, path: str | os.PathLike[str]) -> None:
    """Write ``df`` to ``path`` (no index) so that readers see the old file or the whole new one."""
    with atomic_path(path) as tmp:
        df.to_parquet(tmp, index=False)
