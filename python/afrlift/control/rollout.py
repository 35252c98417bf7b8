"""The A3C losses of one rollout (Section 2.2.5, Eqs. 2-4), as a pure function.

For a rollout of n steps with rewards r_t, values V(s_t) and bootstrap value V(s_n) (0 when
the episode terminated), the n-step returns are R_t = r_t + gamma R_{t+1}, R_n = V(s_n), and
the advantage is A_t = R_t - V(s_t); with n = 1 that is the article's r + gamma V(s') - V(s).

    policy_loss = -mean_t[log pi(a_t | s_t) * A_t.detach()] - entropy_coef * mean_t[H(pi(s_t))]
    value_loss  = mean_t[(R_t - V(s_t))^2] / 2
    total       = policy_loss + value_coef * value_loss
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import torch


def discounted_returns(rewards: Sequence[float], bootstrap: float, gamma: float) -> torch.Tensor:
    """R_t = r_t + gamma R_{t+1} with R_n = bootstrap; shape (n,)."""
    out = torch.empty(len(rewards), dtype=torch.float32)
    r = float(bootstrap)
    for t in range(len(rewards) - 1, -1, -1):
        r = float(rewards[t]) + gamma * r
        out[t] = r
    return out


@dataclass
class Losses:
    """Scalar tensors of one update, and the entropy for logging."""

    policy: torch.Tensor
    value: torch.Tensor
    total: torch.Tensor
    entropy: torch.Tensor


def a3c_losses(logits: torch.Tensor, values: torch.Tensor, actions: torch.Tensor,
               rewards: Sequence[float], bootstrap: float, gamma: float,
               entropy_coef: float, value_coef: float) -> Losses:
    """Losses from logits (n, A), values (n,), actions (n,) int64 and n rewards."""
    returns = discounted_returns(rewards, bootstrap, gamma)
    logp_all = torch.log_softmax(logits, dim=-1)
    logp = logp_all.gather(1, actions.view(-1, 1)).squeeze(1)
    entropy = -(logp_all.exp() * logp_all).sum(-1).mean()
    adv = returns - values
    policy = -(logp * adv.detach()).mean() - entropy_coef * entropy
    value = 0.5 * adv.pow(2).mean()
    return Losses(policy=policy, value=value, total=policy + value_coef * value, entropy=entropy)
