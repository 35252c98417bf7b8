"""Actor-critic network of the article (Section 2.2.6, Fig. 13): a shared base of two hidden
layers (6 -> 32 -> 32, ReLU), a policy head (softmax over the 5 actions) and a value head."""
from __future__ import annotations

import torch
from torch import nn


class ActorCritic(nn.Module):
    """``forward(obs)`` with obs of shape (B, n_obs) or (n_obs,) returns (logits (B, n_actions),
    value (B,)); the policy is ``softmax(logits)``."""

    def __init__(self, n_obs: int = 6, n_actions: int = 5, hidden: int = 32) -> None:
        super().__init__()
        for name, v in (("n_obs", n_obs), ("n_actions", n_actions), ("hidden", hidden)):
            if not isinstance(v, int) or v < 1:
                raise ValueError(f"ActorCritic.{name} = {v!r} must be an integer >= 1")
        self.n_obs, self.n_actions, self.hidden = n_obs, n_actions, hidden
        self.base = nn.Sequential(nn.Linear(n_obs, hidden), nn.ReLU(),
                                  nn.Linear(hidden, hidden), nn.ReLU())
        self.policy = nn.Linear(hidden, n_actions)
        self.value = nn.Linear(hidden, 1)

    def forward(self, obs: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        x = torch.as_tensor(obs, dtype=torch.float32)
        if x.ndim == 1:
            x = x.unsqueeze(0)
        h = self.base(x)
        return self.policy(h), self.value(h).squeeze(-1)

    def probs(self, obs) -> torch.Tensor:
        """Action probabilities, shape (B, n_actions)."""
        return torch.softmax(self(obs)[0], dim=-1)

    @torch.no_grad()
    def greedy(self, obs) -> int:
        """The most probable action of one observation (evaluation, article Section 3.2.2)."""
        return int(torch.argmax(self(obs)[0][0]).item())
