"""Stage ``segmenter``: train the configured network (Table 1) on the dataset and score its
best checkpoint on the test and shifted sets (Table 3).

Cached by the training config (less what only changes how long or how verbosely it runs) and
the dataset's key; training resumes from its checkpoint after an interruption, and
``final.json`` marks a finished run. With ``vision.train.tensorboard=true`` the per-epoch
scalars are also TensorBoard event files in ``<training directory>/tensorboard``.
"""
from __future__ import annotations

import json
import logging
import pathlib
import time
from dataclasses import dataclass

from afrlift._cache_files import read_json, read_or_missing
from afrlift._locks import file_lock
from afrlift.hashing import sha256_file
from afrlift.pipeline.cache import Cache
from afrlift.pipeline.dataset import DatasetResult
from afrlift.pipeline.plan import Plan
from afrlift.pipeline.results import StageResult, write_json
from afrlift.vision import TrainConfig

NAME = "segmenter"
log = logging.getLogger("afrlift.pipeline")

RESUMABLE_TRAIN_KEYS = ("time_limit_s", "progress", "patience", "num_threads", "tensorboard")
"""TrainConfig fields that are not part of the segmenter's key."""

KEYED_UNLESS_DEFAULT = {"data_parallel": 1}
"""TrainConfig fields added after networks were cached under keys without them: part of the
key only where they differ from this value, so that those networks keep their keys."""


@dataclass(frozen=True)
class SegmenterInputs:
    dataset: DatasetResult


@dataclass(frozen=True)
class SegmenterResult(StageResult):
    key: str
    dir: str
    """The training directory (checkpoints, history.json, loss.png, dice.png, final.json)."""
    checkpoint: str
    """The best checkpoint (best.pt)."""
    checkpoint_sha256: str
    cached: bool
    wall_s: float
    model: str
    table3: dict
    """{'test' | 'shifted': {'dice', 'iou', 'precision', ...}} of the best checkpoint."""
    best_dice: float
    best_epoch: int
    epochs_run: int
    stopped_because: str
    train_seconds: float
    n_parameters: int
    amp: dict
    train_config: dict
    dataset_root: str


def _train_and_score(cfg: TrainConfig, root: pathlib.Path, out: pathlib.Path) -> dict:
    from afrlift.vision import SegmentationDataset, Segmenter, segmentation_scores, train
    from afrlift.vision.dataset import load_arrays, load_manifest
    k = cfg.median_ksize
    res = train(cfg, SegmentationDataset(root / "train", "train", median_ksize=k),
                SegmentationDataset(root / "test", "test", median_ksize=k), out,
                extra_sets={"shifted": SegmentationDataset(root / "shifted", "test", median_ksize=k)},
                resume=True)
    seg = Segmenter.from_checkpoint(res.best_checkpoint, num_threads=cfg.num_threads)
    table3 = {}
    for name in ("test", "shifted"):
        x, y = load_arrays(load_manifest(root / name), "test")
        table3[name] = segmentation_scores(seg.predict(x), y).to_dict()
    return {"table3": table3, "best_dice": res.best_dice, "best_epoch": res.best_epoch,
            "epochs_run": res.epochs_run, "stopped_because": res.stopped_because,
            "train_seconds": res.train_seconds, "n_parameters": res.n_parameters,
            "amp": res.amp, "model": cfg.model, "train_config": cfg.to_dict()}


def _finished_training(final: pathlib.Path, best: pathlib.Path) -> dict | None:
    """final.json of a finished training whose best.pt is readable, else None (retrained)."""
    from afrlift.vision.checkpoint import load_checkpoint
    info = read_or_missing(final, read_json, "segmenter marker")
    if info is not None and read_or_missing(best, load_checkpoint, "segmenter checkpoint") is None:
        return None
    return info


def keyed_train_config(config: TrainConfig) -> dict:
    """The training config as the segmenter's cache key sees it: less RESUMABLE_TRAIN_KEYS, and
    less the KEYED_UNLESS_DEFAULT fields that are at their default."""
    return {k: v for k, v in config.to_dict().items()
            if k not in RESUMABLE_TRAIN_KEYS and KEYED_UNLESS_DEFAULT.get(k, object()) != v}


def run(inputs: SegmenterInputs, config: TrainConfig, cache: Cache) -> SegmenterResult:
    root = pathlib.Path(inputs.dataset.root)
    key = cache.key({"train": keyed_train_config(config), "data": inputs.dataset.key, "v": 1})
    out = cache.dir("vision", "segmenter", key)
    final, best = out / "final.json", out / "best.pt"
    t0 = time.perf_counter()
    with file_lock(out.with_name(f"{key}.lock")):  # one multirun job trains, the others wait
        info = _finished_training(final, best)
        cached = info is not None
        if not cached:
            write_json(final, _train_and_score(config, root, out))
            info = read_json(final)
    names = SegmenterResult.__dataclass_fields__
    res = SegmenterResult(key=key, dir=str(out), checkpoint=str(best), checkpoint_sha256=sha256_file(best),
                          cached=cached, wall_s=time.perf_counter() - t0, dataset_root=str(root),
                          **{k: v for k, v in info.items() if k in names})
    log.info("segmenter %s: %s, test dice %.4f, shifted dice %.4f (%s, %.1f s)", key, config.model,
             res.table3["test"]["dice"], res.table3["shifted"]["dice"],
             "cached" if cached else "trained", res.wall_s)
    return res


def needs(plan: Plan) -> tuple[str, ...]:
    return ("dataset",)


def inputs_for(plan: Plan, done: dict) -> tuple[SegmenterInputs, TrainConfig]:
    return SegmenterInputs(done["dataset"]), plan.vision.train
