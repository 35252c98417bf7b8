"""An exclusive lock shared by processes on one machine: ``fcntl.flock`` on a lock file.

The kernel releases the lock when the holder's file is closed, including when the holder is
killed (``kill -9``), so a lock never outlives the process that took it (nor the children it
forked, which share its open file).
"""
from __future__ import annotations

import contextlib
import fcntl
import os
import pathlib
from typing import Iterator


@contextlib.contextmanager
def file_lock(path: str | os.PathLike) -> Iterator[None]:
    """Hold an exclusive lock on ``path`` (created, with its folder) for the block; another
    process asking for the same path waits until it is released."""
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "a") as fh:
        fcntl.flock(fh.fileno(), fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(fh.fileno(), fcntl.LOCK_UN)
