"""Test fixtures of the control tests beyond the known problem (afrlift.control.known_problem):
a measure that counts its calls across processes and an env factory that crashes once.
Module-level, picklable classes: A3C's spawned workers import this module by name.
"""
from __future__ import annotations

from dataclasses import dataclass, field

from afrlift.control.known_problem import (GEOMETRY, DiscMasks, TableMeasure, contexts,  # noqa: F401
                                           outlet_share_table, red_fraction_table, start_scenarios)


@dataclass(frozen=True)
class CountingMeasure:
    """TableMeasure that appends one line per call to a file (counts simulations across
    processes)."""

    path: str
    inner: TableMeasure = field(default_factory=TableMeasure)

    def __call__(self, context, speed):
        with open(self.path, "a") as fh:
            fh.write(f"{context.key}|{speed}\n")
        return self.inner(context, speed)


@dataclass(frozen=True)
class CrashOnceFactory:
    """Env factory whose first env (across all processes, via an O_EXCL marker file) kills its
    process with exit code 3 at its ``after``-th step: a hard crash, no Python exception."""

    base: object
    marker: str
    after: int = 3

    def __call__(self):
        import os
        env = self.base()
        try:
            fd = os.open(self.marker, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
        except FileExistsError:
            return env
        os.close(fd)
        return _Crashing(env, self.after)


class _Crashing:
    """Minimal env proxy that dies hard after n steps."""

    def __init__(self, env, after):
        self.env, self.after, self.n = env, after, 0
        self.unwrapped = env

    def reset(self, **kw):
        return self.env.reset(**kw)

    def step(self, action):
        import os
        self.n += 1
        if self.n >= self.after:
            os._exit(3)
        return self.env.step(action)
