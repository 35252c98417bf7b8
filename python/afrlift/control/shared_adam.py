"""Adam whose whole state lives in shared memory, step counter included (A3C, Section 2.2.5).

All state is allocated in ``__init__`` (before the workers start) and moved to shared memory,
so every worker process updates the same moments and the same step count. The update is written
out here with in-place tensor operations only, so no state tensor is ever replaced by a private
copy (which would silently un-share it). Callers serialise ``step()`` with a lock
(:mod:`afrlift.control.a3c` does); the update itself is the textbook Adam with bias correction.
"""
from __future__ import annotations

import math

import torch


class SharedAdam(torch.optim.Optimizer):
    """Adam (Kingma & Ba 2015) with shared ``step``, ``exp_avg`` and ``exp_avg_sq``.

    ``state[p]["step"]`` is a 0-d float64 tensor in shared memory; :attr:`steps` reads it.
    """

    def __init__(self, params, lr: float = 1e-3, betas: tuple[float, float] = (0.9, 0.999),
                 eps: float = 1e-8, weight_decay: float = 0.0) -> None:
        if not (0.0 < lr < 1.0):
            raise ValueError(f"SharedAdam.lr = {lr!r} is outside the allowed range (0, 1)")
        if not all(0.0 <= b < 1.0 for b in betas) or len(betas) != 2:
            raise ValueError(f"SharedAdam.betas = {betas!r} must be two numbers in [0, 1)")
        if not eps > 0.0:
            raise ValueError(f"SharedAdam.eps = {eps!r} must be > 0")
        if not weight_decay >= 0.0:
            raise ValueError(f"SharedAdam.weight_decay = {weight_decay!r} must be >= 0")
        super().__init__(params, dict(lr=lr, betas=betas, eps=eps, weight_decay=weight_decay))
        step = torch.zeros((), dtype=torch.float64).share_memory_()
        for group in self.param_groups:
            for p in group["params"]:
                st = self.state[p]
                st["step"] = step  # one counter for all parameters
                st["exp_avg"] = torch.zeros_like(p, memory_format=torch.preserve_format).share_memory_()
                st["exp_avg_sq"] = torch.zeros_like(p, memory_format=torch.preserve_format).share_memory_()

    @property
    def steps(self) -> int:
        """Optimizer steps taken by all processes together."""
        first = next(iter(self.state.values()))
        return int(first["step"].item())

    @torch.no_grad()
    def step(self, closure=None):
        loss = closure() if closure is not None else None
        first = next(iter(self.state.values()))
        first["step"].add_(1.0)
        t = float(first["step"].item())
        for group in self.param_groups:
            b1, b2 = group["betas"]
            bc1, bc2 = 1.0 - b1 ** t, 1.0 - b2 ** t
            for p in group["params"]:
                if p.grad is None:
                    continue
                g = p.grad
                if group["weight_decay"]:
                    g = g.add(p, alpha=group["weight_decay"])
                st = self.state[p]
                st["exp_avg"].mul_(b1).add_(g, alpha=1.0 - b1)
                st["exp_avg_sq"].mul_(b2).addcmul_(g, g, value=1.0 - b2)
                denom = (st["exp_avg_sq"].sqrt() / math.sqrt(bc2)).add_(group["eps"])
                p.addcdiv_(st["exp_avg"], denom, value=-group["lr"] / bc1)
        return loss

    def load_state_dict(self, state_dict: dict) -> None:
        """Load values *into* the existing shared tensors (sharing survives a resume)."""
        saved = state_dict["state"]
        params = [p for g in self.param_groups for p in g["params"]]
        if len(saved) != len(params):
            raise ValueError(f"optimizer state has {len(saved)} parameters, this model has "
                             f"{len(params)}")
        with torch.no_grad():
            for idx, p in enumerate(params):
                src = saved[idx]
                st = self.state[p]
                for k in ("exp_avg", "exp_avg_sq"):
                    if src[k].shape != st[k].shape:
                        raise ValueError(f"optimizer state {k} of parameter {idx} has shape "
                                         f"{tuple(src[k].shape)}, expected {tuple(st[k].shape)}")
                    st[k].copy_(src[k])
            next(iter(self.state.values()))["step"].fill_(float(saved[0]["step"]))
        for g, sg in zip(self.param_groups, state_dict["param_groups"]):
            for k in ("lr", "betas", "eps", "weight_decay"):
                g[k] = sg[k]
