"""Data parallelism over CPU cores inside one process: each share of a batch on its own thread.

A small network's operators are too short for torch's intra-op threads to pay: on two cores the
laptop UNET's step on 8 crops of 128 x 224 is only 1.15x faster on two threads than on one. Run
instead as many forward and backward passes at once as there are cores, one share of the batch
each on one thread (torch releases the GIL inside its operators): two shares of 8 train 1.56x
the crops per second (``tools/bench_vision_training.py``).

Every share runs on a *replica* of the network whose parameters are the master's own tensors
(an optimizer step updates all of them at once) and whose batch-norm buffers are its own: batch
norm normalises each share by its own statistics, and the master's running statistics (share
0's) are the ones kept, as in PyTorch's DistributedDataParallel. Each share returns its
gradients (``torch.autograd.grad``, nothing accumulated concurrently); they are averaged in
share order, so the result does not depend on how the threads were scheduled and a run is
bit-reproducible. Networks with dropout draw from one shared random generator: their shares
run one after another on the calling thread instead (same numbers, no speed-up).
"""
from __future__ import annotations

import copy
from concurrent.futures import ThreadPoolExecutor
from typing import Callable

import torch
from torch import nn


def replica(model: nn.Module) -> nn.Module:
    """A copy of ``model`` in training mode (it only ever trains a share) that shares its
    parameters (the same tensors) but owns its buffers."""
    twin = copy.deepcopy(model)
    for mine, theirs in zip(twin.modules(), model.modules()):
        for name, p in theirs._parameters.items():
            if p is not None:
                mine._parameters[name] = p
    return twin.train()


def has_dropout(model: nn.Module) -> bool:
    return any(isinstance(m, nn.modules.dropout._DropoutNd) and m.p > 0 for m in model.modules()) or any(
        isinstance(m, nn.MultiheadAttention) and m.dropout > 0 for m in model.modules())


class DataParallel:
    """``shares`` concurrent forward/backward passes of ``model`` (share 0 on the master, the
    others on :func:`replica`s, rebuilt by :meth:`sync` whenever the master's parameter tensors
    are replaced). ``concurrent=False`` runs the shares one after another (same numbers)."""

    def __init__(self, model: nn.Module, shares: int, *, concurrent: bool = True) -> None:
        self.model, self.shares = model, shares
        self.concurrent = concurrent and not has_dropout(model)
        self.replicas = [replica(model) for _ in range(shares - 1)]
        self._pool = ThreadPoolExecutor(max_workers=shares - 1) if self.concurrent and shares > 1 else None

    def sync(self) -> None:
        """Rebuild the replicas if the master's parameters are other tensors than theirs."""
        if self.replicas and any(a is not b for a, b in zip(self.model.parameters(), self.replicas[0].parameters())):
            self.replicas = [replica(self.model) for _ in range(self.shares - 1)]

    def gradients(self, loss_of: Callable[[nn.Module, int], torch.Tensor]) -> tuple[list, torch.Tensor]:
        """``loss_of(network, share)`` on every share (share k on network k); returns the
        parameters' gradients averaged over the shares, in share order, and the mean loss."""
        params = [p for p in self.model.parameters() if p.requires_grad]
        nets = [self.model, *self.replicas]

        def one(k: int):
            loss = loss_of(nets[k], k)
            return torch.autograd.grad(loss, params, allow_unused=True), loss.detach()

        if self._pool is None:
            results = [one(k) for k in range(self.shares)]
        else:
            futures = [self._pool.submit(one, k) for k in range(1, self.shares)]
            results = [one(0)] + [f.result() for f in futures]
        grads = []
        for i in range(len(params)):
            per_share = [r[0][i] for r in results if r[0][i] is not None]
            total = per_share[0].clone() if per_share else None
            for g in per_share[1:]:
                total.add_(g)
            grads.append(None if total is None else total.div_(self.shares))
        loss = torch.stack([r[1] for r in results]).mean()
        return list(zip(params, grads)), loss

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True)
            self._pool = None
