"""Cache files that a crash, a full disk or a stray copy may have damaged: read them, or treat
them as missing.

Everything in a cache can be rebuilt, so a cache file that cannot be read (truncated, not a
zip, another format version, the record of another key, ...) must not make every rerun fail.
:func:`read_or_missing` is the one reader for all of them: it returns what ``read`` returns, or
None when the file is absent or unreadable; an unreadable file is moved aside to
``<name>.corrupt-<n>`` (kept for inspection, never read again) and its path is logged, so the
caller rebuilds it exactly as if it had never been there.
"""
from __future__ import annotations

import glob
import json
import logging
import os
import pathlib
import pickle
import shutil
import zipfile
from typing import Callable, TypeVar

from afrlift._locks import file_lock

log = logging.getLogger("afrlift.cache")

T = TypeVar("T")

UNREADABLE = (OSError, EOFError, ValueError, KeyError, IndexError, TypeError, RuntimeError,
              zipfile.BadZipFile, pickle.UnpicklingError)
"""What readers raise for a damaged file: numpy / zipfile (BadZipFile, EOFError, ValueError,
KeyError), json (ValueError), torch.load (RuntimeError, UnpicklingError), the project's own
format errors (ValueError subclasses), and OS errors."""


def read_or_missing(path: str | os.PathLike, read: Callable[[pathlib.Path], T],
                    what: str = "cache file") -> T | None:
    """``read(path)``, or None if ``path`` does not exist or cannot be read.

    An unreadable file is moved aside (:func:`move_aside`) and logged as a warning naming
    ``what`` and the path. ``read`` signals a file it rejects (a wrong version, a wrong key) by
    raising one of :data:`UNREADABLE`.
    """
    path = pathlib.Path(path)
    try:
        before = os.stat(path)
    except FileNotFoundError:
        return None
    try:
        return read(path)
    except UNREADABLE as exc:
        if not path.exists():  # moved aside or replaced meanwhile by another process
            return None
        moved = move_aside(path, before)
        log.warning("%s %s is unreadable (%s: %s); moved aside to %s and rebuilt", what, path,
                    type(exc).__name__, exc, moved if moved is not None else "(already replaced)")
        return None


def move_aside(path: str | os.PathLike, expected: os.stat_result | None = None) -> pathlib.Path | None:
    """Rename the file or folder ``path`` to the first free ``<name>.corrupt-<n>`` (n = 1, 2, ...)
    and return that path. With ``expected`` (an ``os.stat`` of the damaged file), nothing is moved
    when ``path`` has been replaced since (another process rebuilt it): returns None."""
    path = pathlib.Path(path)
    try:
        now = os.stat(path)
    except FileNotFoundError:
        return None
    if expected is not None and (now.st_ino, now.st_dev, now.st_mtime_ns) != \
            (expected.st_ino, expected.st_dev, expected.st_mtime_ns):
        return None
    n = 1
    while True:
        target = path.with_name(f"{path.name}.corrupt-{n}")
        if not os.path.lexists(target):
            break
        n += 1
    try:
        os.replace(path, target)
    except FileNotFoundError:
        return None
    return target


def read_json(path: str | os.PathLike) -> dict:
    """A JSON object from ``path`` (a marker or summary file); ValueError if it is not one."""
    data = json.loads(pathlib.Path(path).read_text(encoding="utf-8"))
    if not isinstance(data, dict):
        raise ValueError(f"{os.fspath(path)!r} holds a JSON {type(data).__name__}, not an object")
    return data


def build_dir_once(root: str | os.PathLike, build: Callable[[pathlib.Path], object],
                   verify: Callable[[pathlib.Path], object], what: str = "cache folder") -> pathlib.Path:
    """A folder at ``root`` that ``verify`` accepts (returns something other than None); else
    built by ``build(tmp)`` into a temporary sibling ``<name>.tmp<pid>`` and renamed onto ``root``.

    The build runs under a lock (``<name>.lock`` beside it): concurrent processes wait for one
    build and use it, and every ``<name>.tmp*`` folder found under the lock is the leftover of a
    killed build and is removed. A folder that ``verify`` rejects is moved aside."""
    root = pathlib.Path(root)
    if read_or_missing(root, verify, what) is not None:
        return root
    root.parent.mkdir(parents=True, exist_ok=True)
    with file_lock(root.with_name(f"{root.name}.lock")):
        if read_or_missing(root, verify, what) is not None:
            return root               # built by another process while this one waited
        for stale in glob.glob(glob.escape(str(root)) + ".tmp*"):
            log.info("removing %s, the leftover of a killed build of %s", stale, root)
            shutil.rmtree(stale, ignore_errors=True)
        tmp = root.with_name(f"{root.name}.tmp{os.getpid()}")
        build(tmp)
        os.rename(tmp, root)
    return root
