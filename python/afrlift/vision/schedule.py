"""Learning-rate schedules of a training run: torch's per-epoch schedulers ("cosine", "step",
"plateau", "constant") and the cosine set before every optimizer step ("cosine_steps" over the
step budget, "cosine_time" over the time budget)."""
from __future__ import annotations

import math

import torch

from afrlift.vision.train_config import TrainConfig


def make_scheduler(opt: torch.optim.Optimizer, config: TrainConfig):
    """The per-epoch scheduler of ``config.lr_schedule`` (a constant one for the per-step
    schedules, which :func:`set_cosine_lr` drives)."""
    if config.lr_schedule == "cosine":
        return torch.optim.lr_scheduler.CosineAnnealingLR(opt, T_max=config.epochs, eta_min=config.lr_min)
    if config.lr_schedule == "step":
        return torch.optim.lr_scheduler.StepLR(opt, step_size=config.lr_step, gamma=config.lr_gamma)
    if config.lr_schedule == "plateau":
        return torch.optim.lr_scheduler.ReduceLROnPlateau(opt, mode="max", factor=config.lr_gamma,
                                                          patience=config.lr_step, min_lr=config.lr_min)
    return torch.optim.lr_scheduler.LambdaLR(opt, lambda _: 1.0)


def step_scheduler(sched, config: TrainConfig, test_dice: float) -> None:
    """Advance the per-epoch scheduler after an epoch ("plateau" watches the test dice)."""
    if config.lr_schedule == "plateau":
        sched.step(test_dice)
    else:
        sched.step()


def set_cosine_lr(opt: torch.optim.Optimizer, config: TrainConfig, frac: float) -> None:
    """Set every parameter group's lr to the cosine from ``lr`` to ``lr_min`` at ``frac`` of the way."""
    for group in opt.param_groups:
        group["lr"] = config.lr_min + (config.lr - config.lr_min) * 0.5 * (1 + math.cos(math.pi * frac))
