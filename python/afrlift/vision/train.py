"""Training of a segmentation network as the article's Table 1.

Adam with a learning-rate schedule, binary cross entropy on logits, mixed precision where it
helps (float16 autocast + GradScaler on CUDA; bfloat16 autocast on the CPU only when a short
measurement shows it faster), gradient-norm clipping, early stopping on the test dice with a
patience (article: 10), checkpoints written atomically after every epoch (``last.pt``, and
``best.pt`` for the best test dice), resumable from ``last.pt`` with the same result as an
uninterrupted run, tqdm progress bars, and loss and dice curves as PNG (Figures 14-17).

``train(config, train_set, test_set, out_dir)`` takes datasets of (image (3, H, W) in [0, 1],
mask (1, H, W)) pairs, e.g. :class:`afrlift.vision.dataset.SegmentationDataset`.
"""
from __future__ import annotations

import contextlib
import copy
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
from afrlift.vision.checkpoint import load_checkpoint, save_checkpoint
from afrlift.vision.metrics import ScoreAccumulator, SegmentationScores
from afrlift.vision.models import build_model, count_parameters
from afrlift.vision.plots import plot_curves
from afrlift.vision.preprocess import to_network_layout
from afrlift.vision.train_config import RESUMABLE_CHANGES, TrainConfig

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


def soft_dice_loss(logits: torch.Tensor, target: torch.Tensor, eps: float = 1.0) -> torch.Tensor:
    """1 - soft dice of a batch, pooled over all its pixels like the reported dice:
    1 - (2 sum(p t) + eps) / (sum(p) + sum(t) + eps), p = sigmoid(logits)."""
    p = torch.sigmoid(logits)
    inter = (p * target).sum()
    return 1.0 - (2.0 * inter + eps) / (p.sum() + target.sum() + eps)


def _device(config: TrainConfig) -> torch.device:
    if config.device == "cuda" or (config.device == "auto" and torch.cuda.is_available()):
        if not torch.cuda.is_available():
            raise ValueError("TrainConfig.device is 'cuda' but no CUDA device is available; allowed here: 'cpu', 'auto'")
        return torch.device("cuda")
    return torch.device("cpu")


def _autocast(device: torch.device, dtype: torch.dtype | None):
    if dtype is None:
        return contextlib.nullcontext()
    return torch.autocast(device_type=device.type, dtype=dtype)


def measure_cpu_bf16(model: nn.Module, images: torch.Tensor, masks: torch.Tensor, steps: int = 3) -> dict:
    """Seconds per training step (forward + backward) in float32 and under bfloat16 autocast on
    the CPU, on a copy of ``model`` (its weights and BN statistics are untouched)."""
    probe = copy.deepcopy(model).train()
    loss_fn = nn.BCEWithLogitsLoss()
    result = {}
    for name, dtype in (("fp32", None), ("bf16", torch.bfloat16)):
        times = []
        for k in range(steps + 1):  # the first step warms up and is not counted
            t0 = time.perf_counter()
            with _autocast(torch.device("cpu"), dtype):
                loss = loss_fn(probe(to_network_layout(images)).float(), masks)
            loss.backward()
            probe.zero_grad(set_to_none=True)
            if k:
                times.append(time.perf_counter() - t0)
        result[f"{name}_s_per_step"] = min(times)
    return result


def _make_scheduler(opt: torch.optim.Optimizer, config: TrainConfig):
    if config.lr_schedule == "cosine":
        return torch.optim.lr_scheduler.CosineAnnealingLR(opt, T_max=config.epochs, eta_min=config.lr_min)
    if config.lr_schedule == "step":
        return torch.optim.lr_scheduler.StepLR(opt, step_size=config.lr_step, gamma=config.lr_gamma)
    if config.lr_schedule == "plateau":
        return torch.optim.lr_scheduler.ReduceLROnPlateau(opt, mode="max", factor=config.lr_gamma,
                                                          patience=config.lr_step, min_lr=config.lr_min)
    return torch.optim.lr_scheduler.LambdaLR(opt, lambda _: 1.0)


def random_crops(x: torch.Tensor, y: torch.Tensor, size: tuple[int, int], foreground: float,
                 gen: torch.Generator) -> tuple[torch.Tensor, torch.Tensor]:
    """One (h, w) crop of each image of a batch (N, C, H, W) and of its mask: with probability
    ``foreground`` centred on one of the mask's material pixels (where it has any), else
    anywhere; crops are clamped inside the frame (a frame smaller than the crop is used whole)."""
    h, w = min(size[0], x.shape[-2]), min(size[1], x.shape[-1])
    xs, ys = [], []
    for b in range(len(x)):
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


def _stack(dataset) -> tuple[torch.Tensor, torch.Tensor]:
    """All (image, mask) pairs of a dataset as two tensors (N, 3, H, W), (N, 1, H, W)."""
    if hasattr(dataset, "images") and hasattr(dataset, "masks"):
        return dataset.images, dataset.masks
    pairs = [dataset[i] for i in range(len(dataset))]
    return torch.stack([p[0] for p in pairs]), torch.stack([p[1] for p in pairs])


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
        y = masks[i:i + batch_size].to(device)
        with _autocast(device, amp_dtype):
            logits = model(x)
        logits = logits.float()
        total += float(loss_fn(logits, y))
        acc.update(logits > logit_thr, y > 0.5)
    model.train(was_training)
    return total / max(1, masks.numel()), acc.result()


def train(config: TrainConfig, train_set, test_set, out_dir, *, extra_sets: dict | None = None,
          resume: bool = True, max_epochs_this_call: int | None = None) -> TrainResult:
    """Train ``config.model`` on ``train_set``, early-stopping on ``test_set`` dice.

    ``extra_sets``: more evaluation sets by name (e.g. ``{"shifted": ...}``), scored every
    epoch and recorded as ``<name>_dice``/``<name>_iou``/``<name>_precision`` in the history
    (never used for stopping). ``out_dir`` gets ``last.pt``, ``best.pt``, ``history.json``,
    ``loss.png`` and ``dice.png``. With ``resume`` and an existing ``last.pt`` the run continues
    from it (its config must match, apart from the keys in ``RESUMABLE_CHANGES``).
    ``max_epochs_this_call`` ends this call after that many epochs (an interruption: the next
    call resumes), e.g. to train in the time slots of a batch queue."""
    out = pathlib.Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    torch.set_num_threads(config.num_threads)
    device = _device(config)
    x_train, y_train = _stack(train_set)
    x_test, y_test = _stack(test_set)
    if len(x_train) == 0 or len(x_test) == 0:
        raise ValueError(f"train_set and test_set must be non-empty, got {len(x_train)} and {len(x_test)} items")
    extra = {name: _stack(ds) for name, ds in (extra_sets or {}).items()}

    torch.manual_seed(config.seed)
    kwargs = dict(config.model_kwargs)
    if config.model == "transunet" and "img_size" not in kwargs:
        kwargs["img_size"] = tuple(x_train.shape[-2:])
    model = build_model(config.model, **kwargs).to(device, memory_format=torch.channels_last)
    opt = torch.optim.Adam(model.parameters(), lr=config.lr, weight_decay=config.weight_decay)
    sched = _make_scheduler(opt, config)
    use_cuda_amp = device.type == "cuda" and config.amp in ("auto", "on")
    scaler = torch.amp.GradScaler("cuda", enabled=use_cuda_amp)
    history: list[dict] = []
    start_epoch, best_dice, best_epoch, bad_epochs, train_seconds = 1, -1.0, 0, 0, 0.0
    cpu_seconds = 0.0
    steps_done = 0
    amp_info: dict = {}

    last_path, best_path = out / "last.pt", out / "best.pt"
    # an unreadable last.pt, or a best.pt lost after it, is moved aside: training starts again
    # (every epoch is seeded by (seed, epoch), so the run repeats the one that was lost)
    state = read_or_missing(last_path, lambda p: load_checkpoint(p, map_location=device),
                            "training checkpoint") if resume else None
    if state is not None and state["best_epoch"] >= 1 and \
            read_or_missing(best_path, load_checkpoint, "best checkpoint") is None:
        state = None
    if state is not None:
        old = state["train_config"]
        diff = [k for k, v in config.to_dict().items() if k not in RESUMABLE_CHANGES and old.get(k) != v]
        if diff:
            raise ValueError(f"cannot resume {str(last_path)!r}: config keys {diff} differ "
                             f"(checkpoint: {[old.get(k) for k in diff]}, now: "
                             f"{[getattr(config, k) for k in diff]})")
        model.load_state_dict(state["model_state"])
        opt.load_state_dict(state["optimizer_state"])
        sched.load_state_dict(state["scheduler_state"])
        scaler.load_state_dict(state["scaler_state"])
        history = list(state["history"])
        start_epoch = int(state["epoch"]) + 1
        best_dice, best_epoch = float(state["best_dice"]), int(state["best_epoch"])
        bad_epochs, train_seconds = int(state["bad_epochs"]), float(state["train_seconds"])
        cpu_seconds = float(state.get("train_cpu_seconds", 0.0))
        steps_done = int(state.get("steps_done", 0))
        amp_info = dict(state["amp"])

    # mixed precision decision
    if device.type == "cuda":
        amp_dtype = torch.float16 if use_cuda_amp else None
        amp_info = {"device": "cuda", "dtype": "float16" if amp_dtype else "float32", "grad_scaler": use_cuda_amp}
    elif config.amp == "on":
        amp_dtype = torch.bfloat16
        amp_info = {"device": "cpu", "dtype": "bfloat16", "reason": "forced (amp='on')"}
    elif config.amp == "auto":
        if "dtype" not in amp_info:
            n = min(config.batch_size, len(x_train))
            t = measure_cpu_bf16(model, x_train[:n], y_train[:n])
            faster = t["bf16_s_per_step"] < 0.95 * t["fp32_s_per_step"]
            amp_info = {"device": "cpu", "dtype": "bfloat16" if faster else "float32",
                        "reason": "measured", **t}
        amp_dtype = torch.bfloat16 if amp_info["dtype"] == "bfloat16" else None
    else:
        amp_dtype = None
        amp_info = {"device": "cpu", "dtype": "float32", "reason": "amp='off'"}

    n_params = count_parameters(model)
    write_text_atomic(out / "config.json", json.dumps({"train_config": config.to_dict(),
                                                       "model_config": model.config,
                                                       "n_parameters": n_params, "amp": amp_info}, indent=1))
    loss_fn = nn.BCEWithLogitsLoss()
    stopped = "max_epochs"
    last_epoch_s = 0.0
    use_cpu_clock = config.time_clock == "cpu"
    # "cosine_time" uses the whole budget: an epoch is cut short when the rest of the budget
    # only leaves time for its evaluation (which took last_eval_s the epoch before)
    time_sched = config.lr_schedule == "cosine_time"
    last_eval_s = last_step_s = 0.0

    def clock(t_wall: float, t_cpu: float) -> float:
        """Seconds since (t_wall, t_cpu) on the configured clock."""
        if use_cpu_clock:
            return (time.process_time() - t_cpu) / config.num_threads
        return time.perf_counter() - t_wall
    epochs_iter = range(start_epoch, config.epochs + 1)
    if start_epoch > 1 and bad_epochs >= config.patience:
        epochs_iter, stopped = range(0), "early_stopping"
    elif config.steps and steps_done >= config.steps:
        epochs_iter, stopped = range(0), "step_budget"
    log.info("train %s: %s", config.model, json.dumps({**config.to_dict(), "n_parameters": n_params,
                                                       "amp": amp_info.get("dtype")}))
    epochs_this_call = 0
    for epoch in epochs_iter:
        if max_epochs_this_call is not None and epochs_this_call >= max_epochs_this_call:
            stopped = "interrupted"
            break
        if config.steps and steps_done >= config.steps:
            stopped = "step_budget"
            break
        epochs_this_call += 1
        spent = cpu_seconds if use_cpu_clock else train_seconds
        needed = last_eval_s + last_step_s if time_sched else last_epoch_s
        if config.time_limit_s and spent + needed > config.time_limit_s:
            stopped = "time_limit"
            break
        t0, c0 = time.perf_counter(), time.process_time()
        # everything random in an epoch comes from (seed, epoch): resuming gives the same run
        torch.manual_seed(config.seed * 1_000_003 + epoch)
        gen = torch.Generator().manual_seed(config.seed * 7_919 + epoch)
        passes = config.crops_per_image if config.crop_size is not None else 1
        perm = torch.randperm(len(x_train) * passes, generator=gen) % len(x_train)
        model.train()
        total, seen = 0.0, 0
        batches = range(0, len(perm), config.batch_size)
        if config.progress:
            from tqdm import tqdm
            batches = tqdm(batches, desc=f"epoch {epoch}/{config.epochs}", leave=False)
        cut = False
        for i in batches:
            if config.steps and steps_done >= config.steps:
                cut = True
                break
            if config.lr_schedule == "cosine_steps":
                frac = steps_done / config.steps
                for group in opt.param_groups:
                    group["lr"] = config.lr_min + (config.lr - config.lr_min) * 0.5 * (1 + math.cos(math.pi * frac))
            if time_sched:
                now = clock(t0, c0)
                if seen:
                    last_step_s = now - prev_now
                    # stop when one more step and the evaluation would not fit in the budget
                    if spent + now + last_step_s + last_eval_s > config.time_limit_s:
                        cut = True
                        break
                prev_now = now
                frac = min(1.0, (spent + now) / config.time_limit_s)
                for group in opt.param_groups:
                    group["lr"] = config.lr_min + (config.lr - config.lr_min) * 0.5 * (1 + math.cos(math.pi * frac))
            idx = perm[i:i + config.batch_size]
            x, y = x_train[idx], y_train[idx]
            if config.crop_size is not None:
                x, y = random_crops(x, y, config.crop_size, config.crop_foreground, gen)
            if config.augment_flips:
                flips = torch.rand(2, generator=gen)
                if flips[0] < 0.5:
                    x, y = x.flip(-1), y.flip(-1)
                if flips[1] < 0.5:
                    x, y = x.flip(-2), y.flip(-2)
            x, y = to_network_layout(x, device), y.to(device)
            opt.zero_grad(set_to_none=True)
            with _autocast(device, amp_dtype):
                logits = model(x)
            logits = logits.float()
            loss = loss_fn(logits, y)
            if config.dice_weight:
                loss = loss + config.dice_weight * soft_dice_loss(logits, y)
            scaler.scale(loss).backward()
            if config.grad_clip > 0:
                scaler.unscale_(opt)
                nn.utils.clip_grad_norm_(model.parameters(), config.grad_clip)
            scaler.step(opt)
            scaler.update()
            total += float(loss.detach()) * len(idx)
            seen += len(idx)
            steps_done += 1
        lr_now = opt.param_groups[0]["lr"]
        te0, tc0 = time.perf_counter(), time.process_time()
        test_loss, scores = evaluate(model, x_test, y_test, batch_size=max(config.batch_size, 16),
                                     threshold=config.threshold, device=device, amp_dtype=amp_dtype)
        row = {"epoch": epoch, "train_loss": total / seen, "test_loss": test_loss,
               "test_dice": scores.dice, "test_iou": scores.iou, "test_precision": scores.precision,
               "test_mean_dice": scores.mean_dice, "lr": lr_now}
        for name, (xe, ye) in extra.items():
            _, s = evaluate(model, xe, ye, batch_size=max(config.batch_size, 16),
                            threshold=config.threshold, device=device, amp_dtype=amp_dtype)
            row.update({f"{name}_dice": s.dice, f"{name}_iou": s.iou, f"{name}_precision": s.precision})
        last_eval_s = clock(te0, tc0)
        if config.lr_schedule == "plateau":
            sched.step(scores.dice)
        else:
            sched.step()
        # CPU seconds per thread: on num_threads dedicated cores, about the wall time
        wall_s, cpu_s = time.perf_counter() - t0, (time.process_time() - c0) / config.num_threads
        train_seconds += wall_s
        cpu_seconds += cpu_s
        last_epoch_s = cpu_s if use_cpu_clock else wall_s
        row["epoch_images"] = seen
        row["steps_done"] = steps_done
        row["epoch_seconds"] = wall_s
        row["train_seconds"] = train_seconds
        row["epoch_cpu_seconds"] = cpu_s
        row["train_cpu_seconds"] = cpu_seconds
        history.append(row)
        improved = scores.dice > best_dice + config.min_delta
        if improved:
            best_dice, best_epoch, bad_epochs = scores.dice, epoch, 0
        else:
            bad_epochs += 1
        state = {"model_name": config.model, "model_config": model.config,
                 "model_state": model.state_dict(), "optimizer_state": opt.state_dict(),
                 "scheduler_state": sched.state_dict(), "scaler_state": scaler.state_dict(),
                 "epoch": epoch, "best_dice": best_dice, "best_epoch": best_epoch,
                 "bad_epochs": bad_epochs, "train_seconds": train_seconds,
                 "train_cpu_seconds": cpu_seconds, "steps_done": steps_done, "history": history,
                 "train_config": config.to_dict(), "preprocess": {"median_ksize": config.median_ksize},
                 "threshold": config.threshold, "image_size": list(x_train.shape[-2:]), "amp": amp_info}
        if improved:
            save_checkpoint(best_path, state)
        save_checkpoint(last_path, state)
        write_text_atomic(out / "history.json", json.dumps(history, indent=1))
        log.info("epoch %d: losses/train %.4f losses/test %.4f test/dice %.4f%s steps %d lr %.2e "
                 "(%.1f s, %.1f CPU s per thread)", epoch, row["train_loss"], test_loss, scores.dice,
                 "".join(f" {k.replace('_dice', '')}/dice {v:.4f}" for k, v in row.items()
                         if k.endswith("_dice") and k.split("_")[0] in extra),
                 steps_done, lr_now, wall_s, cpu_s)
        if config.progress:
            from tqdm import tqdm
            tqdm.write(f"epoch {epoch}: train loss {row['train_loss']:.4f} test loss {test_loss:.4f} "
                       f"test dice {scores.dice:.4f}" + "".join(f" {k} {v:.4f}" for k, v in row.items()
                                                             if k.endswith("_dice") and k.split("_")[0] in extra)
                       + f" ({wall_s:.1f} s, {cpu_s:.1f} CPU s)")
        if bad_epochs >= config.patience:
            stopped = "early_stopping"
            break
        if cut:
            stopped = "step_budget" if config.steps and steps_done >= config.steps else "time_limit"
            break
    plots = plot_curves(history, out, config.model.upper()) if history else ("", "")
    return TrainResult(best_dice=best_dice, best_epoch=best_epoch, epochs_run=len(history),
                       stopped_because=stopped, history=history, best_checkpoint=best_path,
                       last_checkpoint=last_path, plots=plots, amp=amp_info,
                       train_seconds=train_seconds, n_parameters=n_params, train_cpu_seconds=cpu_seconds,
                       steps_done=steps_done)
