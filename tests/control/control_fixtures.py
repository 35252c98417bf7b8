"""Test fixtures of the control tests beyond the known problem (afrlift.control.known_problem):
a measure that counts its calls across processes and an env factory that crashes once.
Module-level, picklable classes: A3C's spawned workers import this module by name.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from afrlift.elevator import RunRecord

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


def optimum_speed_2d(infeed_rate: float) -> float:
    """Known optimum belt speed [m/s] of the two-action table: rises with the infeed rate
    (0.9, 1.0, 1.1, 1.2 m/s at 0.25, 0.5, 0.75, 1.0 m/s of infeed)."""
    return 0.8 + 0.4 * float(infeed_rate)


@dataclass(frozen=True)
class TableMeasure2D:
    """``measure(context, speed) -> RunRecord`` over speed x infeed, with a real measurement
    request in ``config`` so the delivered mass flow is computed as for a simulated record.

    Bucket fill as the elevator's: min(capacity, m_dot * pitch / v) with the slice's feed mass
    flow m_dot = rho_bulk * v_f * feed_opening * width; outlet share 1 - 0.3 |v - v_opt(v_f)|
    (feasible, >= 0.95, within 1/6 m/s of v_opt). Best feasible point: the highest infeed
    (1.0 m/s) at v_opt = 1.2 m/s, delivering the whole feed, rho_bulk * 1.0 * 0.05 * 0.30 kg/s
    (5.4 kg/s for the default wood)."""

    capacity: float = 1.2
    slope: float = 0.3

    def __call__(self, context, speed: float) -> RunRecord:
        from afrlift.elevator import Infeed, MaterialConfig, SceneConfig
        from afrlift.elevator.request import MeasurementRequest
        sc, mat = SceneConfig(), MaterialConfig()
        req = MeasurementRequest(scene=sc, material=mat, infeed=Infeed(context.infeed_rate, "m/s"),
                                 speed=float(speed))
        m_dot = mat.bulk_density * context.infeed_rate * sc.feed_opening * sc.width
        m_i = min(self.capacity, m_dot * sc.pitch / float(speed))
        share = outlet_share_table(speed, optimum_speed_2d(context.infeed_rate), self.slope)
        base = TableMeasure(optimum={context.material: optimum_speed_2d(context.infeed_rate)},
                            n_buckets=1, m_bucket=m_i, slope=self.slope)(context, speed)
        return RunRecord(speed=float(speed), inlet_mass=np.array([m_i]),
                         outlet_mass=np.array([m_i * share]),
                         fallback_mass=np.array([m_i * (1 - share)]), hood_mass=np.zeros(1),
                         frames=base.frames, window=GEOMETRY, config=req.to_dict(),
                         key=f"table2d|{context.key}|{speed:.3f}")
