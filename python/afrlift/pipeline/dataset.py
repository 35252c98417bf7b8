"""Stage ``dataset``: train / test / shifted segmentation sets rendered from window frames.

Records are split by record (``test_record_fraction``), their frames cycled to the configured
image counts and rendered by the compositor (Algorithm 2); the shifted set uses other sprites
and the shifted style. Cached by the records' keys, the render specs and the counts; each set
is built under a temporary name and renamed.
"""
from __future__ import annotations

import logging
import time
from dataclasses import dataclass

import numpy as np

from afrlift.elevator import RunRecord
from afrlift.pipeline.cache import Cache, build_once
from afrlift.pipeline.configs import DatasetConfig
from afrlift.pipeline.plan import Plan, measure, render_spec, train_states
from afrlift.pipeline.progress import bar
from afrlift.pipeline.results import StageResult
from afrlift.vision.record_frames import RenderSpec

NAME = "dataset"
log = logging.getLogger("afrlift.pipeline")


@dataclass(frozen=True)
class DatasetInputs:
    records: tuple[RunRecord, ...]
    render: RenderSpec
    """How the training and test frames are rendered."""
    shifted: RenderSpec
    """How the shifted set is rendered (unseen sprites, shifted style)."""
    progress: bool = False


@dataclass(frozen=True)
class DatasetResult(StageResult):
    key: str
    root: str
    """Holds ``train/``, ``test/`` and ``shifted/`` (each a vision dataset with its manifest)."""
    records_train: int
    records_test: int
    frames_train: int
    frames_test: int
    images: tuple[int, int, int]
    """Images of the train, test and shifted sets."""
    cached: bool
    wall_s: float


def _cycle(frames: list, n: int, seed: int) -> list:
    if not frames:
        raise ValueError("no window frames in the records: the dataset needs at least one")
    order = np.random.default_rng([seed, 7]).permutation(len(frames))
    return [frames[order[k % len(frames)]] for k in range(n)]


def _frames(records) -> list:
    return [(f, r.window) for r in records for f in r.frames]


def split(records, config: DatasetConfig) -> tuple[list, list]:
    """Training and test records, split by record (seeded)."""
    recs = sorted(records, key=lambda r: r.key)
    order = np.random.default_rng([config.seed, 3]).permutation(len(recs))
    n_test = max(1, int(round(config.test_record_fraction * len(recs)))) if len(recs) > 1 else 0
    test_ids = set(order[:n_test].tolist())
    train = [r for k, r in enumerate(recs) if k not in test_ids] or recs
    test = [r for k, r in enumerate(recs) if k in test_ids] or recs
    return train, test


def run(inputs: DatasetInputs, config: DatasetConfig, cache: Cache) -> DatasetResult:
    from afrlift.vision import build_dataset
    from afrlift.vision.dataset import DatasetError, load_manifest
    d, t0 = config, time.perf_counter()
    train_recs, test_recs = split(inputs.records, d)
    spec, sspec = inputs.render, inputs.shifted
    key = cache.key({"train": [r.key for r in train_recs], "test": [r.key for r in test_recs],
                     "render": spec.key_dict(), "shifted": sspec.key_dict(),
                     "n": [d.train_images, d.test_images, d.shifted_images], "v": 1})
    root = cache.dir("vision", "datasets", key)
    root.mkdir(parents=True, exist_ok=True)
    cached = (root / "train" / "manifest.json").exists() and (root / "shifted" / "manifest.json").exists()
    bank = spec.bank()

    def build(name: str, recs: list, n: int, offset: int, seed: int, style, bank_of) -> None:
        build_once(root / name, lambda out: build_dataset(
            _cycle(_frames(recs), n, d.seed + offset), out, bank=bank_of(), seed=seed,
            test_fraction=0.0 if name == "train" else 1.0, name=f"{name}-{key}", width=d.width,
            height=d.height, progress=inputs.progress, style=style), load_manifest, "dataset")
    build("train", train_recs, d.train_images, 0, d.seed, spec.ranges(), lambda: bank)
    build("test", test_recs, d.test_images, 1, d.seed + 1, spec.ranges(), lambda: bank)
    build("shifted", test_recs, d.shifted_images, 2, d.seed + 1000, sspec.ranges(), sspec.bank)
    out = DatasetResult(key=key, root=str(root), records_train=len(train_recs),
                        records_test=len(test_recs), frames_train=len(_frames(train_recs)),
                        frames_test=len(_frames(test_recs)),
                        images=(d.train_images, d.test_images, d.shifted_images), cached=cached,
                        wall_s=time.perf_counter() - t0)
    log.info("dataset %s: %d/%d/%d images from %d+%d records (%s, %.1f s)", key, *out.images,
             len(train_recs), len(test_recs), "cached" if cached else "built", out.wall_s)
    return out


def needs(plan: Plan) -> tuple[str, ...]:
    return ()


def inputs_for(plan: Plan, done: dict) -> tuple[DatasetInputs, DatasetConfig]:
    m = measure(plan)
    recs = tuple(m(c, v) for c, v in bar(train_states(plan), plan.progress, desc="load records",
                                          unit="record", leave=False))
    return (DatasetInputs(recs, render_spec(plan, plan.vision.data.train_style),
                          render_spec(plan, "shifted", shifted_bank=True, seed_offset=1000),
                          plan.progress), plan.vision.data)
