"""Worker processes that end with their parent, but never in the middle of a task.

A pool's workers wait for work on a queue that every worker holds open, so the parent's death
(``kill -9`` included) gives them no end-of-file: they would wait for ever. A worker that calls
:func:`watch_parent` (e.g. as the pool's initializer) starts a daemon thread that polls its
parent's pid; once the parent is gone the worker exits, at once when idle, else as soon as the
:func:`task` block in hand (simulating and storing a record) has ended, so that work is kept.
"""
from __future__ import annotations

import contextlib
import os
import threading
import time
from typing import Iterator

EXIT_PARENT_DIED = 75
"""Exit status of a worker that ended because its parent died."""

_task_lock = threading.RLock()
_watch: dict = {}
"""{"pid": this process, "parent": its parent's pid} once :func:`watch_parent` ran here."""


def watch_parent(interval: float = 0.5) -> None:
    """End this process once its parent has died (checked every ``interval`` seconds);
    a :func:`task` in progress is finished first. Idempotent within a process."""
    if _watch.get("pid") == os.getpid():
        return
    _watch.update(pid=os.getpid(), parent=os.getppid())
    if not parent_alive():
        os._exit(EXIT_PARENT_DIED)
    threading.Thread(target=_poll, args=(interval,), name="parent-watch", daemon=True).start()


def parent_alive() -> bool:
    """False once the parent of a watched process has died (always True when unwatched)."""
    if _watch.get("pid") != os.getpid():
        return True
    return os.getppid() == _watch["parent"]


@contextlib.contextmanager
def task() -> Iterator[None]:
    """A unit of work a watched process completes before it exits for a dead parent; in a
    watched process whose parent is already dead, no new task starts (the process exits)."""
    with _task_lock:
        if not parent_alive():
            os._exit(EXIT_PARENT_DIED)
        yield


def _poll(interval: float) -> None:
    while parent_alive():
        time.sleep(interval)
    with _task_lock:  # waits for the task in hand to end
        os._exit(EXIT_PARENT_DIED)
