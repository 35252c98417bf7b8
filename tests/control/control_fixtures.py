"""Test fixtures for the control tests: a hand-built outcome table and a disc rasteriser.

These are NOT simulation results. ``TableMeasure`` builds RunRecords by hand from a known
function of speed (an outlet share that peaks at a chosen optimum speed per material, and window
frames whose particles sit in the red region in a chosen proportion), so that the tests know the
right answer: the success band around ``optimum[material]``.
Module-level, picklable classes: A3C's spawned workers import this module by name.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from afrlift.elevator.frames import WindowFrame, WindowGeometry
from afrlift.elevator.record import RunRecord
from afrlift.vision.camera import WindowCamera

GEOMETRY = WindowGeometry(x_min=0.0, x_max=1.0, z_min=0.0, z_max=0.6, lip_x=0.45, lip_z=0.3,
                          reward_window=(0.1, 0.9, 0.05, 0.55),
                          fallback_region=(0.1, 0.45, 0.05, 0.3))


def outlet_share_table(speed: float, v_opt: float, slope: float = 0.3) -> float:
    """Known outlet share: 1 at v_opt, falling ``slope`` per m/s either side (success, share
    >= 0.95, within ±0.05/slope of v_opt: ±0.167 m/s at the default slope)."""
    return float(max(0.0, 1.0 - slope * abs(speed - v_opt)))


def red_fraction_table(speed: float, v_opt: float, above: float = 0.0) -> float:
    """Known share of window material in the red region: large below v_opt (falls back).
    Above v_opt it falls slowly (``above`` = 0: the window looks better and better at high
    speed, a trap for the shaped branch of Eq. 1) or rises at ``above`` per m/s (a bowl)."""
    if speed < v_opt:
        return float(min(0.9, 0.1 + 1.0 * (v_opt - speed)))
    if above > 0.0:
        return float(min(0.9, 0.1 + above * (speed - v_opt)))
    return float(max(0.02, 0.1 - 0.2 * (speed - v_opt)))


@dataclass(frozen=True)
class TableMeasure:
    """``measure(context, speed) -> RunRecord`` from the known tables above."""

    optimum: dict = field(default_factory=lambda: {"wood": 1.0, "paper": 1.5})
    n_particles: int = 120
    n_buckets: int = 3
    m_bucket: float = 2.0
    slope: float = 0.3
    above: float = 0.0

    def __call__(self, context, speed: float) -> RunRecord:
        v_opt = self.optimum[context.material]
        share = outlet_share_table(speed, v_opt, self.slope)
        n_red = int(round(red_fraction_table(speed, v_opt, self.above) * self.n_particles))
        rng = np.random.default_rng(int(round(speed * 1000)) + 7919 * len(context.material))
        rw, fr = GEOMETRY.reward_window, GEOMETRY.fallback_region
        x_red = rng.uniform(fr[0] + 0.02, fr[1] - 0.02, n_red)
        z_red = rng.uniform(fr[2] + 0.02, fr[3] - 0.02, n_red)
        n_out = self.n_particles - n_red
        x_out = rng.uniform(fr[1] + 0.02, rw[1] - 0.02, n_out)  # right of the red region
        z_out = rng.uniform(rw[2] + 0.02, rw[3] - 0.02, n_out)
        x = np.concatenate([x_red, x_out])
        z = np.concatenate([z_red, z_out])
        n = x.size
        frame = WindowFrame(u=x - GEOMETRY.x_min, w=z - GEOMETRY.z_min, depth=np.zeros(n),
                            radius=np.full(n, 0.02), vu=np.zeros(n), vw=np.zeros(n),
                            material=context.material, bucket=0, phase=0.5, time=0.0)
        inlet = np.full(self.n_buckets, self.m_bucket)
        outlet = inlet * share
        return RunRecord(speed=float(speed), inlet_mass=inlet, outlet_mass=outlet,
                         fallback_mass=inlet - outlet, hood_mass=np.zeros(self.n_buckets),
                         frames=[frame], window=GEOMETRY, config={"fixture": "table"},
                         key=f"table|{context.key}|{speed:.3f}")


@dataclass(frozen=True)
class DiscMasks:
    """``masks(record) -> [mask]``: each frame's particles drawn as discs (ground truth)."""

    width: int = 64
    height: int = 40

    def __call__(self, record: RunRecord) -> list[np.ndarray]:
        cam = WindowCamera(record.window, self.width, self.height)
        rows, cols = np.mgrid[0:self.height, 0:self.width]
        out = []
        for f in record.frames:
            m = np.zeros((self.height, self.width), dtype=bool)
            c, r = cam.window_to_pixels(f.u, f.w)
            rad = cam.metres_to_pixels(f.radius)
            for ci, ri, rr in zip(c, r, rad):
                m |= (cols + 0.5 - ci) ** 2 + (rows + 0.5 - ri) ** 2 <= max(rr, 0.5) ** 2
            out.append(m)
        return out




def contexts():
    """The two training contexts of the control tests."""
    from afrlift.control import DiscreteContexts, ElevatorContext
    return DiscreteContexts((ElevatorContext("wood", (1 / 3, 1 / 3, 1 / 3)),
                             ElevatorContext("paper", (0.43, 0.05, 0.52))))


def start_scenarios(starts=(0.5, 0.7, 1.25, 1.55, 1.8, 2.0)):
    """Greedy-evaluation scenarios: each training context from each start speed [m/s]."""
    from afrlift.control.evaluate import Scenario
    return [Scenario(f"{c.material}_{v}", c, v) for c in contexts().contexts for v in starts]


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
