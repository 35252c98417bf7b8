"""Process helpers of the kill tests (Linux /proc; no psutil): the descendants of a process,
whether a pid is still running, and a bounded wait for a condition."""
from __future__ import annotations

import os
import pathlib
import subprocess
import sys
import time


def _stat(pid: int) -> tuple[str, int] | None:
    """(state letter, parent pid) of ``pid``, or None if there is no such process."""
    try:
        text = pathlib.Path(f"/proc/{pid}/stat").read_text()
    except (FileNotFoundError, ProcessLookupError):
        return None
    rest = text[text.rindex(")") + 2:].split()  # the name in parentheses may hold spaces
    return rest[0], int(rest[1])


def running(pid: int) -> bool:
    """True while ``pid`` exists and is not a zombie (a zombie has ended; only its exit status
    waits to be collected)."""
    st = _stat(pid)
    return st is not None and st[0] not in ("Z", "X")


def descendants(pid: int) -> set[int]:
    """Every live process below ``pid`` (children, their children, ...)."""
    parents = {}
    for d in os.listdir("/proc"):
        if d.isdigit():
            st = _stat(int(d))
            if st is not None:
                parents[int(d)] = st[1]
    found, frontier = set(), {pid}
    while frontier:
        frontier = {p for p, pp in parents.items() if pp in frontier and p not in found}
        found |= frontier
    return {p for p in found if running(p)}


def wait_for(condition, timeout: float, interval: float = 0.05, what: str = "condition"):
    """Poll ``condition()`` until it returns a true value (returned) or ``timeout`` s pass."""
    deadline = time.monotonic() + timeout
    while True:
        value = condition()
        if value:
            return value
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out after {timeout} s waiting for {what}")
        time.sleep(interval)


def start_python(code: str, env: dict | None = None, log: pathlib.Path | None = None) -> subprocess.Popen:
    """``python -c code`` in a new process with this process's sys.path."""
    full_env = dict(os.environ, PYTHONPATH=os.pathsep.join(p for p in sys.path if p), **(env or {}))
    out = open(log, "w") if log is not None else subprocess.DEVNULL
    return subprocess.Popen([sys.executable, "-c", code], env=full_env, stdout=out,
                            stderr=subprocess.STDOUT)


def kill_hard(proc: subprocess.Popen) -> set[int]:
    """``kill -9`` ``proc``; returns the pids of the processes it had started (still running
    at the moment of the kill), which the caller then expects to end on their own."""
    below = descendants(proc.pid)
    proc.kill()
    proc.wait(timeout=10)
    return below
