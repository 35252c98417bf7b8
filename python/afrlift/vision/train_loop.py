"""One training epoch of :func:`afrlift.vision.train.train`: the seeded batch order, random
crops and flips, the per-step learning rate, the optimizer step, and the step and time budgets
that can end an epoch early.

Everything random in an epoch is drawn from (seed, epoch), so a run resumed from a checkpoint
repeats exactly what an uninterrupted one computes.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import torch
from torch import nn

from afrlift.vision.amp import autocast
from afrlift.vision.data_parallel import DataParallel
from afrlift.vision.preprocess import to_network_layout, to_target
from afrlift.vision.schedule import set_cosine_lr
from afrlift.vision.train_config import TrainConfig


@dataclass
class TrainState:
    """What a run carries from epoch to epoch (and, but for the timings of the last epoch, saves
    in ``last.pt``): the network and its optimizer, scheduler and grad scaler, the history, the
    early-stopping counters, the clocks and the optimizer steps taken."""

    model: nn.Module
    opt: torch.optim.Optimizer
    sched: object
    scaler: torch.amp.GradScaler
    history: list = field(default_factory=list)
    start_epoch: int = 1
    best_dice: float = -1.0
    best_epoch: int = 0
    bad_epochs: int = 0
    train_seconds: float = 0.0
    cpu_seconds: float = 0.0
    steps_done: int = 0
    amp_info: dict = field(default_factory=dict)
    parallel: DataParallel | None = None
    """The batch's shares on replicas of ``model`` (``data_parallel`` > 1), else None."""
    # the previous epoch's seconds (on the configured clock): the time limit looks ahead with them
    last_epoch_s: float = 0.0
    last_eval_s: float = 0.0
    last_step_s: float = 0.0


@dataclass(frozen=True)
class EpochRun:
    """The training half of an epoch: mean training loss over ``seen`` images, and whether a
    budget (steps or time) cut it short."""

    loss: float
    seen: int
    cut: bool


def soft_dice_loss(logits: torch.Tensor, target: torch.Tensor, eps: float = 1.0) -> torch.Tensor:
    """1 - soft dice of a batch, pooled over all its pixels like the reported dice:
    1 - (2 sum(p t) + eps) / (sum(p) + sum(t) + eps), p = sigmoid(logits)."""
    p = torch.sigmoid(logits)
    inter = (p * target).sum()
    return 1.0 - (2.0 * inter + eps) / (p.sum() + target.sum() + eps)


def random_crops(x: torch.Tensor, y: torch.Tensor, size: tuple[int, int], foreground: float,
                 gen: torch.Generator, index: torch.Tensor | None = None) -> tuple[torch.Tensor, torch.Tensor]:
    """One (h, w) crop of each image of a batch (N, C, H, W) and of its mask (with ``index``:
    of the images ``x[index]``, cropped in place, so that only the crops are copied): with
    probability ``foreground`` centred on one of the mask's material pixels (where it has any),
    else anywhere; crops are clamped inside the frame (a frame smaller than the crop is used whole)."""
    h, w = min(size[0], x.shape[-2]), min(size[1], x.shape[-1])
    rows = range(len(x)) if index is None else [int(i) for i in index]
    xs, ys = [], []
    for b in rows:
        pick = torch.rand(2, generator=gen)
        top = int(pick[0] * (x.shape[-2] - h + 1))
        left = int(pick[1] * (x.shape[-1] - w + 1))
        if float(torch.rand(1, generator=gen)) < foreground:
            fg = torch.nonzero(y[b, 0] > 0.5)
            if len(fg):
                r, c = fg[int(torch.randint(len(fg), (1,), generator=gen))].tolist()
                top = min(max(r - h // 2, 0), x.shape[-2] - h)
                left = min(max(c - w // 2, 0), x.shape[-1] - w)
        xs.append(x[b, :, top:top + h, left:left + w])
        ys.append(y[b, :, top:top + h, left:left + w])
    return torch.stack(xs), torch.stack(ys)


def seconds_since(config: TrainConfig, t_wall: float, t_cpu: float) -> float:
    """Seconds since (t_wall, t_cpu) on the configured clock (CPU seconds per thread for "cpu")."""
    if config.time_clock == "cpu":
        return (time.process_time() - t_cpu) / config.num_threads
    return time.perf_counter() - t_wall


def _augmented_batch(x: torch.Tensor, y: torch.Tensor, idx: torch.Tensor, config: TrainConfig,
                     gen: torch.Generator) -> tuple[torch.Tensor, torch.Tensor]:
    """The batch of images ``idx`` of (x, y) as the network trains on it: random crops, then
    random flips."""
    if config.crop_size is not None:
        x, y = random_crops(x, y, config.crop_size, config.crop_foreground, gen, index=idx)
    else:
        x, y = x[idx], y[idx]
    if config.augment_flips:
        flips = torch.rand(2, generator=gen)
        if flips[0] < 0.5:
            x, y = x.flip(-1), y.flip(-1)
        if flips[1] < 0.5:
            x, y = x.flip(-2), y.flip(-2)
    return x, y


def _loss(model: nn.Module, x: torch.Tensor, y: torch.Tensor, config: TrainConfig,
          device: torch.device, amp_dtype: torch.dtype | None) -> torch.Tensor:
    """BCE (+ soft dice if weighted) of ``model`` on one batch (autocast is per thread: here)."""
    with autocast(device, amp_dtype):
        logits = model(x)
    logits = logits.float()
    loss = nn.functional.binary_cross_entropy_with_logits(logits, y)
    if config.dice_weight:
        loss = loss + config.dice_weight * soft_dice_loss(logits, y)
    return loss


def _optimizer_step(state: TrainState, x: torch.Tensor, y: torch.Tensor, config: TrainConfig,
                    device: torch.device, amp_dtype: torch.dtype | None) -> torch.Tensor:
    """Forward, loss (BCE, + soft dice if weighted), backward, clipping and the step; the loss
    (with ``data_parallel`` shares: the mean of the shares' losses and of their gradients)."""
    x, y = to_network_layout(x, device), to_target(y, device)
    state.opt.zero_grad(set_to_none=True)
    if state.parallel is None:
        loss = _loss(state.model, x, y, config, device, amp_dtype)
        state.scaler.scale(loss).backward()
    else:
        xs, ys = x.chunk(state.parallel.shares), y.chunk(state.parallel.shares)
        grads, loss = state.parallel.gradients(
            lambda net, k: state.scaler.scale(_loss(net, xs[k], ys[k], config, device, amp_dtype)))
        for p, g in grads:
            p.grad = g
        if state.scaler.is_enabled():
            loss = loss / state.scaler.get_scale()
    if config.grad_clip > 0:
        state.scaler.unscale_(state.opt)
        nn.utils.clip_grad_norm_(state.model.parameters(), config.grad_clip)
    state.scaler.step(state.opt)
    state.scaler.update()
    return loss


def _batch_order(n_images: int, config: TrainConfig, epoch: int) -> tuple[torch.Tensor, torch.Generator]:
    """Seed the epoch from (seed, epoch): the global RNG (dropout) and the generator of the
    batch order, crops and flips; returns the image index of every sample and the generator."""
    torch.manual_seed(config.seed * 1_000_003 + epoch)
    gen = torch.Generator().manual_seed(config.seed * 7_919 + epoch)
    passes = config.crops_per_image if config.crop_size is not None else 1
    return torch.randperm(n_images * passes, generator=gen) % n_images, gen


def train_epoch(state: TrainState, x_train: torch.Tensor, y_train: torch.Tensor, config: TrainConfig,
                epoch: int, *, device: torch.device, amp_dtype: torch.dtype | None,
                spent: float, t0: float, c0: float) -> EpochRun:
    """Train one epoch from the state. ``spent``: seconds of training before this epoch, and
    (``t0``, ``c0``): when it began, for "cosine_time" (which ends the epoch when one more step
    and the evaluation would pass ``time_limit_s``). The step budget ends it after
    ``config.steps`` optimizer steps in all."""
    perm, gen = _batch_order(len(x_train), config, epoch)
    state.model.train()
    if state.parallel is not None:
        state.parallel.sync()
    time_sched = config.lr_schedule == "cosine_time"
    total, seen, prev_now = 0.0, 0, 0.0
    batches = range(0, len(perm), config.batch_size)
    if config.progress:
        from tqdm import tqdm
        batches = tqdm(batches, desc=f"epoch {epoch}/{config.epochs}", leave=False)
    for i in batches:
        if config.steps and state.steps_done >= config.steps:
            return EpochRun(total / seen, seen, True)
        if config.lr_schedule == "cosine_steps":
            set_cosine_lr(state.opt, config, state.steps_done / config.steps)
        if time_sched:
            now = seconds_since(config, t0, c0)
            if seen:
                state.last_step_s = now - prev_now
                # stop when one more step and the evaluation would not fit in the budget
                if spent + now + state.last_step_s + state.last_eval_s > config.time_limit_s:
                    return EpochRun(total / seen, seen, True)
            prev_now = now
            set_cosine_lr(state.opt, config, min(1.0, (spent + now) / config.time_limit_s))
        idx = perm[i:i + config.batch_size]
        x, y = _augmented_batch(x_train, y_train, idx, config, gen)
        loss = _optimizer_step(state, x, y, config, device, amp_dtype)
        total += float(loss.detach()) * len(idx)
        seen += len(idx)
        state.steps_done += 1
    return EpochRun(total / seen, seen, False)
