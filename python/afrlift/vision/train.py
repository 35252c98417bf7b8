"""Training of a segmentation network as the article's Table 1.

Adam with a learning-rate schedule (:mod:`afrlift.vision.schedule`), binary cross entropy on
logits, mixed precision where it helps (:mod:`afrlift.vision.amp`: float16 autocast +
GradScaler on CUDA; bfloat16 autocast on CPUs with bf16 instructions), gradient-norm clipping,
early stopping on the test dice with a patience (article: 10), checkpoints written atomically
after every epoch (``last.pt``, and ``best.pt`` for the best test dice), resumable from
``last.pt`` with the same result as an uninterrupted run, tqdm progress bars, loss and dice
curves as PNG (Figures 14-17), and, with ``TrainConfig.tensorboard``, the same per-epoch
scalars as TensorBoard event files. One epoch's training is :mod:`afrlift.vision.train_loop`.

``train(config, train_set, test_set, out_dir)`` takes datasets of (image (3, H, W) in [0, 1],
mask (1, H, W)) pairs, e.g. :class:`afrlift.vision.dataset.SegmentationDataset`.
"""
from __future__ import annotations

import json
import logging
import math
import pathlib
import time
from dataclasses import dataclass

import torch
from torch import nn

from afrlift._atomic import write_text_atomic
from afrlift._cache_files import read_or_missing
from afrlift.scalar_log import ScalarLog
from afrlift.validation import require
from afrlift.vision.amp import autocast, choose_amp
from afrlift.vision.checkpoint import load_checkpoint, save_checkpoint
from afrlift.vision.data_parallel import DataParallel
from afrlift.vision.metrics import ScoreAccumulator, SegmentationScores
from afrlift.vision.models import build_model, count_parameters
from afrlift.vision.plots import plot_curves
from afrlift.vision.preprocess import to_network_layout, to_target
from afrlift.vision.schedule import make_scheduler, step_scheduler
from afrlift.vision.train_config import RESUMABLE_CHANGES, TrainConfig
from afrlift.vision.train_loop import (EpochRun, TrainState, random_crops, seconds_since,
                                       soft_dice_loss, train_epoch)

__all__ = ["TrainResult", "train", "evaluate", "random_crops", "soft_dice_loss"]

log = logging.getLogger(__name__)


@dataclass
class TrainResult:
    """What a run produced: best test dice and its epoch, the history (one dict per epoch),
    paths of the best and last checkpoints and of the plots, the mixed-precision decision, and
    the training time in wall seconds and in CPU seconds of this process, and the optimizer
    steps taken (``stopped_because``: "max_epochs", "step_budget", "early_stopping",
    "time_limit" or "interrupted")."""

    best_dice: float
    best_epoch: int
    epochs_run: int
    stopped_because: str
    history: list[dict]
    best_checkpoint: pathlib.Path
    last_checkpoint: pathlib.Path
    plots: tuple[str, str]
    amp: dict
    train_seconds: float
    n_parameters: int
    train_cpu_seconds: float = 0.0
    steps_done: int = 0


@dataclass(frozen=True)
class _Sets:
    """The training, test and extra evaluation sets as tensors (N, 3, H, W), (N, 1, H, W)."""

    x_train: torch.Tensor
    y_train: torch.Tensor
    x_test: torch.Tensor
    y_test: torch.Tensor
    extra: dict


def _device(config: TrainConfig) -> torch.device:
    if config.device == "cuda" or (config.device == "auto" and torch.cuda.is_available()):
        require(torch.cuda.is_available(), "TrainConfig", "device", config.device,
                "'cpu' or 'auto' here (no CUDA device is available)", sentence=True)
        return torch.device("cuda")
    return torch.device("cpu")


def _stack(dataset) -> tuple[torch.Tensor, torch.Tensor]:
    """All (image, mask) pairs of a dataset as two tensors (N, 3, H, W), (N, 1, H, W)."""
    if hasattr(dataset, "images") and hasattr(dataset, "masks"):
        return dataset.images, dataset.masks
    pairs = [dataset[i] for i in range(len(dataset))]
    return torch.stack([p[0] for p in pairs]), torch.stack([p[1] for p in pairs])


def _sets(train_set, test_set, extra_sets: dict | None) -> _Sets:
    x_train, y_train = _stack(train_set)
    x_test, y_test = _stack(test_set)
    if len(x_train) == 0 or len(x_test) == 0:
        raise ValueError(f"train_set and test_set must be non-empty, got {len(x_train)} and {len(x_test)} items")
    extra = {name: _stack(ds) for name, ds in (extra_sets or {}).items()}
    return _Sets(x_train, y_train, x_test, y_test, extra)


@torch.no_grad()
def evaluate(model: nn.Module, images: torch.Tensor, masks: torch.Tensor, *, batch_size: int,
             threshold: float, device: torch.device, amp_dtype: torch.dtype | None = None
             ) -> tuple[float, SegmentationScores]:
    """Mean BCE loss and pooled scores of ``model`` on a set (eval mode; restores the mode)."""
    was_training = model.training
    model.eval()
    loss_fn = nn.BCEWithLogitsLoss(reduction="sum")
    acc = ScoreAccumulator()
    total = 0.0
    logit_thr = math.log(threshold / (1 - threshold))
    for i in range(0, len(images), batch_size):
        x = to_network_layout(images[i:i + batch_size], device)
        y = to_target(masks[i:i + batch_size], device)
        with autocast(device, amp_dtype):
            logits = model(x)
        logits = logits.float()
        total += float(loss_fn(logits, y))
        acc.update(logits > logit_thr, y > 0.5)
    model.train(was_training)
    return total / max(1, masks.numel()), acc.result()


def _new_state(config: TrainConfig, sets: _Sets, device: torch.device) -> TrainState:
    """The network (initialised from ``config.seed``), Adam, the scheduler and the grad scaler."""
    torch.manual_seed(config.seed)
    kwargs = dict(config.model_kwargs)
    if config.model == "transunet" and "img_size" not in kwargs:
        kwargs["img_size"] = tuple(sets.x_train.shape[-2:])
    model = build_model(config.model, **kwargs).to(device, memory_format=torch.channels_last)
    opt = torch.optim.Adam(model.parameters(), lr=config.lr, weight_decay=config.weight_decay)
    scaler = torch.amp.GradScaler("cuda", enabled=device.type == "cuda" and config.amp in ("auto", "on"))
    parallel = (DataParallel(model, config.data_parallel, concurrent=device.type == "cpu")
                if config.data_parallel > 1 else None)
    return TrainState(model=model, opt=opt, sched=make_scheduler(opt, config), scaler=scaler,
                      parallel=parallel)


def _resume(state: TrainState, config: TrainConfig, out: pathlib.Path, device: torch.device) -> None:
    """Load ``out/last.pt`` into ``state`` where it is readable (and ``best.pt`` with it); its
    config must match but for :data:`RESUMABLE_CHANGES`."""
    last_path, best_path = out / "last.pt", out / "best.pt"
    # an unreadable last.pt, or a best.pt lost after it, is moved aside: training starts again
    # (every epoch is seeded by (seed, epoch), so the run repeats the one that was lost)
    saved = read_or_missing(last_path, lambda p: load_checkpoint(p, map_location=device), "training checkpoint")
    if saved is None or (saved["best_epoch"] >= 1
                         and read_or_missing(best_path, load_checkpoint, "best checkpoint") is None):
        return
    old = saved["train_config"]
    diff = [k for k, v in config.to_dict().items() if k not in RESUMABLE_CHANGES and old.get(k) != v]
    if diff:
        raise ValueError(f"cannot resume {str(last_path)!r}: config keys {diff} differ "
                         f"(checkpoint: {[old.get(k) for k in diff]}, now: "
                         f"{[getattr(config, k) for k in diff]})")
    state.model.load_state_dict(saved["model_state"])
    state.opt.load_state_dict(saved["optimizer_state"])
    state.sched.load_state_dict(saved["scheduler_state"])
    state.scaler.load_state_dict(saved["scaler_state"])
    state.history = list(saved["history"])
    state.start_epoch = int(saved["epoch"]) + 1
    state.best_dice, state.best_epoch = float(saved["best_dice"]), int(saved["best_epoch"])
    state.bad_epochs, state.train_seconds = int(saved["bad_epochs"]), float(saved["train_seconds"])
    state.cpu_seconds = float(saved.get("train_cpu_seconds", 0.0))
    state.steps_done = int(saved.get("steps_done", 0))
    state.amp_info = dict(saved["amp"])


def _checkpoint(state: TrainState, config: TrainConfig, epoch: int, image_size) -> dict:
    """What ``last.pt`` / ``best.pt`` hold after ``epoch``."""
    return {"model_name": config.model, "model_config": state.model.config,
            "model_state": state.model.state_dict(), "optimizer_state": state.opt.state_dict(),
            "scheduler_state": state.sched.state_dict(), "scaler_state": state.scaler.state_dict(),
            "epoch": epoch, "best_dice": state.best_dice, "best_epoch": state.best_epoch,
            "bad_epochs": state.bad_epochs, "train_seconds": state.train_seconds,
            "train_cpu_seconds": state.cpu_seconds, "steps_done": state.steps_done, "history": state.history,
            "train_config": config.to_dict(), "preprocess": {"median_ksize": config.median_ksize},
            "threshold": config.threshold, "image_size": list(image_size), "amp": state.amp_info}


def _scored_row(state: TrainState, sets: _Sets, config: TrainConfig, epoch: int, run: EpochRun, *,
                device: torch.device, amp_dtype) -> tuple[dict, SegmentationScores]:
    """The epoch's history row before its timings: losses, test scores, extra sets' scores, lr."""
    lr_now = state.opt.param_groups[0]["lr"]
    batch = max(config.batch_size, 16)
    test_loss, scores = evaluate(state.model, sets.x_test, sets.y_test, batch_size=batch,
                                 threshold=config.threshold, device=device, amp_dtype=amp_dtype)
    row = {"epoch": epoch, "train_loss": run.loss, "test_loss": test_loss,
           "test_dice": scores.dice, "test_iou": scores.iou, "test_precision": scores.precision,
           "test_mean_dice": scores.mean_dice, "lr": lr_now}
    for name, (xe, ye) in sets.extra.items():
        _, s = evaluate(state.model, xe, ye, batch_size=batch, threshold=config.threshold, device=device,
                        amp_dtype=amp_dtype)
        row.update({f"{name}_dice": s.dice, f"{name}_iou": s.iou, f"{name}_precision": s.precision})
    return row, scores


def _log_epoch(row: dict, extra: dict, config: TrainConfig, scalars: ScalarLog) -> None:
    """The epoch's losses and dice to the log, the progress bar and the TensorBoard scalars."""
    extra_dice = {k.replace("_dice", ""): v for k, v in row.items() if k.endswith("_dice") and k.split("_")[0] in extra}
    wall_s, cpu_s = row["epoch_seconds"], row["epoch_cpu_seconds"]
    log.info("epoch %d: losses/train %.4f losses/test %.4f test/dice %.4f%s steps %d lr %.2e "
             "(%.1f s, %.1f CPU s per thread)", row["epoch"], row["train_loss"], row["test_loss"], row["test_dice"],
             "".join(f" {k}/dice {v:.4f}" for k, v in extra_dice.items()), row["steps_done"], row["lr"], wall_s, cpu_s)
    if config.progress:
        from tqdm import tqdm
        tqdm.write(f"epoch {row['epoch']}: train loss {row['train_loss']:.4f} test loss {row['test_loss']:.4f} "
                   f"test dice {row['test_dice']:.4f}" + "".join(f" {k}_dice {v:.4f}" for k, v in extra_dice.items())
                   + f" ({wall_s:.1f} s, {cpu_s:.1f} CPU s)")
    for tag, key in (("losses/train", "train_loss"), ("losses/test", "test_loss"), ("test/dice", "test_dice"),
                     ("test/iou", "test_iou"), ("charts/lr", "lr")):
        scalars.add(tag, row[key], row["epoch"])
    for name, dice in extra_dice.items():
        scalars.add(f"{name}/dice", dice, row["epoch"])
    scalars.flush()


def _finish_epoch(state: TrainState, row: dict, scores: SegmentationScores, run: EpochRun,
                  config: TrainConfig, out: pathlib.Path, image_size, clock: tuple[float, float]) -> None:
    """Step the scheduler, add the epoch's timings to the clocks and the row, keep the best
    test dice, and write the checkpoints and history.json."""
    step_scheduler(state.sched, config, scores.dice)
    # CPU seconds per thread: on num_threads dedicated cores, about the wall time
    wall_s, cpu_s = time.perf_counter() - clock[0], (time.process_time() - clock[1]) / config.num_threads
    state.train_seconds += wall_s
    state.cpu_seconds += cpu_s
    state.last_epoch_s = cpu_s if config.time_clock == "cpu" else wall_s
    row.update({"epoch_images": run.seen, "steps_done": state.steps_done, "epoch_seconds": wall_s,
                "train_seconds": state.train_seconds, "epoch_cpu_seconds": cpu_s,
                "train_cpu_seconds": state.cpu_seconds})
    state.history.append(row)
    improved = scores.dice > state.best_dice + config.min_delta
    if improved:
        state.best_dice, state.best_epoch, state.bad_epochs = scores.dice, row["epoch"], 0
    else:
        state.bad_epochs += 1
    saved = _checkpoint(state, config, row["epoch"], image_size)
    if improved:
        save_checkpoint(out / "best.pt", saved)
    save_checkpoint(out / "last.pt", saved)
    write_text_atomic(out / "history.json", json.dumps(state.history, indent=1))


def _stop_before_epoch(state: TrainState, config: TrainConfig, epochs_this_call: int,
                       max_epochs_this_call: int | None) -> str | None:
    """Why the run ends before its next epoch, or None: an interruption, the step budget, or a
    time limit that the next epoch (as long as the last one) would pass."""
    if max_epochs_this_call is not None and epochs_this_call >= max_epochs_this_call:
        return "interrupted"
    if config.steps and state.steps_done >= config.steps:
        return "step_budget"
    spent = state.cpu_seconds if config.time_clock == "cpu" else state.train_seconds
    # "cosine_time" uses the whole budget: an epoch is cut short when the rest of the budget
    # only leaves time for its evaluation (which took last_eval_s the epoch before)
    needed = (state.last_eval_s + state.last_step_s if config.lr_schedule == "cosine_time"
              else state.last_epoch_s)
    if config.time_limit_s and spent + needed > config.time_limit_s:
        return "time_limit"
    return None


def _stop_after_epoch(state: TrainState, config: TrainConfig, run: EpochRun) -> str | None:
    """Why the run ends after this epoch, or None: early stopping, or a budget that cut it short."""
    if state.bad_epochs >= config.patience:
        return "early_stopping"
    if run.cut:
        return "step_budget" if config.steps and state.steps_done >= config.steps else "time_limit"
    return None


def _already_stopped(state: TrainState, config: TrainConfig) -> str | None:
    """Why a resumed run that ended has nothing left to do (None: it goes on)."""
    if state.start_epoch > 1 and state.bad_epochs >= config.patience:
        return "early_stopping"
    if config.steps and state.steps_done >= config.steps:
        return "step_budget"
    return None


def _epochs(state: TrainState, sets: _Sets, config: TrainConfig, out: pathlib.Path, *, device, amp_dtype,
            scalars: ScalarLog, max_epochs_this_call: int | None) -> str:
    """Train epoch after epoch until a stopping rule fires; returns which ("max_epochs" if none)."""
    for n_this_call, epoch in enumerate(range(state.start_epoch, config.epochs + 1)):
        stopped = _stop_before_epoch(state, config, n_this_call, max_epochs_this_call)
        if stopped:
            return stopped
        t0, c0 = time.perf_counter(), time.process_time()
        spent = state.cpu_seconds if config.time_clock == "cpu" else state.train_seconds
        run = train_epoch(state, sets.x_train, sets.y_train, config, epoch, device=device, amp_dtype=amp_dtype,
                          spent=spent, t0=t0, c0=c0)
        te0, tc0 = time.perf_counter(), time.process_time()
        row, scores = _scored_row(state, sets, config, epoch, run, device=device, amp_dtype=amp_dtype)
        state.last_eval_s = seconds_since(config, te0, tc0)
        _finish_epoch(state, row, scores, run, config, out, sets.x_train.shape[-2:], (t0, c0))
        _log_epoch(row, sets.extra, config, scalars)
        stopped = _stop_after_epoch(state, config, run)
        if stopped:
            return stopped
    return "max_epochs"


def train(config: TrainConfig, train_set, test_set, out_dir, *, extra_sets: dict | None = None,
          resume: bool = True, max_epochs_this_call: int | None = None) -> TrainResult:
    """Train ``config.model`` on ``train_set``, early-stopping on ``test_set`` dice.

    ``extra_sets``: more evaluation sets by name (e.g. ``{"shifted": ...}``), scored every
    epoch and recorded as ``<name>_dice``/``<name>_iou``/``<name>_precision`` in the history
    (never used for stopping). ``out_dir`` gets ``last.pt``, ``best.pt``, ``history.json``,
    ``loss.png`` and ``dice.png`` (and ``tensorboard/`` with ``config.tensorboard``). With
    ``resume`` and an existing ``last.pt`` the run continues from it (its config must match,
    apart from the keys in ``RESUMABLE_CHANGES``). ``max_epochs_this_call`` ends this call
    after that many epochs (an interruption: the next call resumes), e.g. to train in the time
    slots of a batch queue."""
    out = pathlib.Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    # with data_parallel shares each share's thread gets its part of the cores
    torch.set_num_threads(config.num_threads // config.data_parallel)
    device = _device(config)
    sets = _sets(train_set, test_set, extra_sets)
    state = _new_state(config, sets, device)
    if resume:
        _resume(state, config, out, device)
    amp_dtype, state.amp_info = choose_amp(config, device, state.amp_info)
    n_params = count_parameters(state.model)
    write_text_atomic(out / "config.json", json.dumps({"train_config": config.to_dict(),
                                                       "model_config": state.model.config,
                                                       "n_parameters": n_params, "amp": state.amp_info}, indent=1))
    log.info("train %s: %s", config.model, json.dumps({**config.to_dict(), "n_parameters": n_params,
                                                       "amp": state.amp_info.get("dtype")}))
    stopped = _already_stopped(state, config)
    if stopped is None:
        try:
            with ScalarLog(out / "tensorboard" if config.tensorboard else None) as scalars:
                stopped = _epochs(state, sets, config, out, device=device, amp_dtype=amp_dtype,
                                  scalars=scalars, max_epochs_this_call=max_epochs_this_call)
        finally:
            if state.parallel is not None:
                state.parallel.close()
    plots = plot_curves(state.history, out, config.model.upper()) if state.history else ("", "")
    return TrainResult(best_dice=state.best_dice, best_epoch=state.best_epoch, epochs_run=len(state.history),
                       stopped_because=stopped, history=state.history, best_checkpoint=out / "best.pt",
                       last_checkpoint=out / "last.pt", plots=plots, amp=state.amp_info,
                       train_seconds=state.train_seconds, n_parameters=n_params,
                       train_cpu_seconds=state.cpu_seconds, steps_done=state.steps_done)
