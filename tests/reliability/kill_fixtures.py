"""What the kill tests run in a separate process (and again, in-process, for the rerun).

Module-level and picklable: spawned workers import this module by name. The records are made
by hand (``synthetic_record``: outlet share = speed / 2, so a record served for the wrong speed
shows), not simulated; the pool, the store, its locks and the parent watch are the real ones.
"""
from __future__ import annotations

import dataclasses
import multiprocessing as mp
import os
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import torch

from afrlift._parent_watch import watch_parent
from afrlift.elevator import MeasurementRequest, OutcomeStore, RunRecord, WindowFrame
from afrlift.elevator.geometry import window_geometry


def synthetic_record(req: MeasurementRequest) -> RunRecord:
    """A hand-made record whose outlet share is ``req.speed / 2``."""
    f = WindowFrame(u=np.array([0.1, 0.2]), w=np.array([0.3, 0.1]), depth=np.array([0.01, 0.05]),
                    radius=np.array([0.005, 0.03]), vu=np.zeros(2), vw=-np.ones(2),
                    material=req.material.name, bucket=0, phase=0.5, time=0.7)
    n = req.scene.buckets_measured
    inlet = np.full(n, 0.4)
    return RunRecord(speed=req.speed, inlet_mass=inlet, outlet_mass=inlet * req.speed / 2,
                     fallback_mass=inlet * (1 - req.speed / 2), hood_mass=np.zeros(n),
                     frames=[f], window=window_geometry(req.scene), config=req.to_dict(),
                     key=req.key())


def _progress(line: str) -> None:
    with open(os.environ["AFR_PROGRESS"], "a") as fh:
        fh.write(f"{line}\n")


def slow_runner(req: MeasurementRequest) -> RunRecord:
    """A measurement that takes ``AFR_SLEEP`` seconds and reports its start and end."""
    _progress(f"start {os.getpid()} {req.speed}")
    time.sleep(float(os.environ.get("AFR_SLEEP", "0")))
    _progress(f"end {os.getpid()} {req.speed}")
    return synthetic_record(req)


def measure(root: str, speed: float) -> str:
    return OutcomeStore(root, runner=slow_runner).get_or_run(MeasurementRequest(speed=speed)).key


def fill(root: str, speeds, workers: int = 2) -> list[str]:
    """The fill stage's pattern: a spawn pool whose workers watch their parent, one record
    per task, each served by the outcome store."""
    with ProcessPoolExecutor(workers, mp_context=mp.get_context("spawn"),
                             initializer=watch_parent) as pool:
        return list(pool.map(measure, [root] * len(speeds), speeds))


# ---- A3C ---------------------------------------------------------------------------------
@dataclasses.dataclass(frozen=True)
class SlowEnvFactory:
    """Env factory whose environments take ``delay`` seconds per step (a measurement's cost)."""

    base: object
    delay: float

    def __call__(self):
        return _SlowEnv(self.base(), self.delay)


class _SlowEnv:
    def __init__(self, env, delay):
        self.env, self.delay, self.unwrapped = env, delay, env

    def reset(self, **kw):
        return self.env.reset(**kw)

    def step(self, action):
        time.sleep(self.delay)
        return self.env.step(action)


def a3c(run_dir: str, episodes: int, delay: float = 0.0, start_method: str = "spawn",
        checkpoint_every: int = 3) -> dict:
    from afrlift.control.known_problem import DiscMasks, TableMeasure, contexts

    from afrlift.control import EnvFactory
    from afrlift.control.a3c import A3CConfig, A3CTrainer
    cfg = A3CConfig(processes=2, episodes_per_process=episodes, checkpoint_every=checkpoint_every, seed=1,
                     start_method=start_method)
    fac = SlowEnvFactory(EnvFactory(TableMeasure(), DiscMasks(), contexts()), delay)
    return A3CTrainer(cfg, fac, run_dir).train(resume=True)


# ---- segmenter ---------------------------------------------------------------------------
def discs(n: int, seed: int, size: int = 32) -> torch.utils.data.TensorDataset:
    """Bright discs on a noisy dark background (images (n, 3, size, size), masks (n, 1, ...))."""
    rng = np.random.default_rng(seed)
    yy, xx = np.mgrid[0:size, 0:size]
    m = np.zeros((n, size, size), bool)
    for k in range(n):
        for _ in range(rng.integers(1, 4)):
            cy, cx, r = rng.uniform(4, size - 4), rng.uniform(4, size - 4), rng.uniform(2, 7)
            m[k] |= (yy - cy) ** 2 + (xx - cx) ** 2 <= r * r
    img = np.clip(rng.normal(0.25, 0.08, (n, 3, size, size)) + 0.5 * m[:, None], 0, 1)
    return torch.utils.data.TensorDataset(torch.tensor(img, dtype=torch.float32),
                                          torch.tensor(m[:, None], dtype=torch.float32))


def segmenter(out_dir: str, epochs: int):
    from afrlift.vision.train import train
    from afrlift.vision.train_config import TrainConfig
    torch.set_num_threads(1)
    cfg = TrainConfig(model="unet", model_kwargs={"width": 4, "depth": 2}, epochs=epochs,
                      batch_size=4, lr=1e-2, amp="off", num_threads=1, progress=False, seed=0,
                      lr_schedule="cosine", patience=epochs)
    return train(cfg, discs(24, 0), discs(8, 1), out_dir, resume=True)
